// The simulate report (include/idprtl/simulate.h): a few lines for people and the JSON report
// "idprtl-simulation/1".

#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "idprtl/simulate.h"

namespace idprtl {
namespace {

using Json = nlohmann::ordered_json;

Json ProportionJson(const Proportion& p) {
  return Json{{"successes", p.successes},
              {"trials", p.trials},
              {"fraction", p.fraction()},
              {"ci95", {p.low, p.high}}};
}

}  // namespace

std::string SimulationResult::BriefReport() const {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(4);
  auto prop = [&](const Proportion& p) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(4);
    s << p.successes << "/" << p.trials << " = " << p.fraction() << " [" << p.low << ", " << p.high
      << "]";
    return s.str();
  };
  if (interrupted)
    os << "interrupted: the figures below are over the " << runs << " of " << runs_requested
       << " runs that finished\n";
  os << "simulated " << runs << " runs (seed " << seed << ", " << threads << " thread"
     << (threads == 1 ? "" : "s") << ", " << std::setprecision(2) << wall_seconds
     << " s): " << positions << " positions";
  os.precision(4);
  if (loop_position)
    os << ", " << laps << " laps of the loop, last lap from position " << *loop_position;
  os << "\n";
  os << "  nominal plan: " << nominal_message << "\n";
  if (!controller_note.empty()) os << "  controller: " << controller_note << "\n";
  if (!diagnostic_note.empty()) os << "  " << diagnostic_note << "\n";
  os << "  formula on the filter's beliefs (chance atoms):    " << prop(on_belief) << "\n";
  os << "  formula on the true states (deterministic atoms): " << prop(on_true) << "\n";
  for (const ConjunctFigures& c : conjuncts)
    os << "    conjunct " << c.formula << ": true states " << c.on_true.fraction() << ", beliefs "
       << c.on_belief.fraction() << "\n";
  os << "  inputs projected onto the admissible set: " << prop(projected_inputs) << "\n";
  if (left_state_bounds.successes)
    os << "  runs whose filtered mean left state_bounds: " << prop(left_state_bounds) << "\n";
  os << "  required literals (" << required_source << "), held on the true state / belief:\n";
  for (const LiteralFigures& l : literals)
    os << "    " << l.name << ": " << l.on_true.fraction() << " / " << l.on_belief.fraction()
       << " vs " << l.target << " over " << l.positions << " position"
       << (l.positions == 1 ? "" : "s") << ", worst " << l.worst_fraction << " at position "
       << l.worst_position << "\n";
  if (!required.empty())
    os << "  required pairs below 1 - eps - 3 SE on the true state: " << pairs_below_3se << "/"
       << required.size() << " = " << static_cast<double>(pairs_below_3se) / required.size()
       << ", below 0.9: " << pairs_below_090 << ", worst " << worst_pair_fraction << "\n";
  if (certified_pairs > 0)
    os << "  every certified pair (each literal wherever the plan's beliefs certify it), true state: "
       << certified_below_3se << "/" << certified_pairs << " = "
       << static_cast<double>(certified_below_3se) / certified_pairs << " below 1 - eps - 3 SE, below 0.9: "
       << certified_below_090 << ", worst " << certified_worst_fraction << " (" << certified_worst_literal
       << " at position " << certified_worst_position << ")\n";
  if (!worst.empty()) {
    os << "  worst positions (true state):\n";
    for (const PositionFigures& w : worst)
      os << "    " << w.literal << " at step " << w.step
         << (w.lap ? " lap " + std::to_string(w.lap) : std::string()) << ": "
         << w.on_true.fraction() << " vs " << w.target << " (belief " << w.on_belief.fraction()
         << ")\n";
  }
  return os.str();
}

std::string SimulationResult::ToJson(const Problem& pb, bool timing) const {
  Json j;
  j["format"] = "idprtl-simulation/1";
  j["spec"] = pb.name;
  j["runs"] = runs;
  j["runs_requested"] = runs_requested;
  j["interrupted"] = interrupted;
  j["seed"] = seed;
  j["positions"] = positions;
  j["laps"] = laps;
  j["loop_position"] = loop_position ? Json(*loop_position) : Json(nullptr);
  j["nominal"] = {{"valid", nominal_valid}, {"message", nominal_message}};
  Json g = Json::array();
  for (Eigen::Index i = 0; i < gain.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index k = 0; k < gain.cols(); ++k) row.push_back(gain(i, k));
    g.push_back(row);
  }
  j["controller"] = {{"gain", g}, {"certified", certified_controller}, {"note", controller_note}};
  if (!diagnostic_note.empty()) j["diagnostic"] = diagnostic_note;
  j["satisfied"] = {{"belief", ProportionJson(on_belief)}, {"true_state", ProportionJson(on_true)}};
  Json conj = Json::array();
  for (const ConjunctFigures& c : conjuncts)
    conj.push_back({{"formula", c.formula},
                    {"true_state", ProportionJson(c.on_true)},
                    {"belief", ProportionJson(c.on_belief)}});
  j["conjuncts"] = conj;
  j["projected_inputs"] = ProportionJson(projected_inputs);
  j["left_state_bounds"] = ProportionJson(left_state_bounds);
  Json lits = Json::array();
  for (const LiteralFigures& l : literals)
    lits.push_back({{"literal", l.name},
                    {"target", l.target},
                    {"positions", l.positions},
                    {"true_state", ProportionJson(l.on_true)},
                    {"belief", ProportionJson(l.on_belief)},
                    {"worst_position", l.worst_position},
                    {"worst_fraction", l.worst_fraction}});
  j["required"] = {{"source", required_source},
                   {"pairs", required.size()},
                   {"pairs_below_3se", pairs_below_3se},
                   {"pairs_below_0.9", pairs_below_090},
                   {"worst_pair_fraction", worst_pair_fraction},
                   {"literals", lits}};
  j["certified"] = {{"pairs", certified_pairs},
                    {"pairs_below_3se", certified_below_3se},
                    {"pairs_below_0.9", certified_below_090},
                    {"worst_pair_fraction", certified_worst_fraction},
                    {"worst_literal", certified_worst_literal},
                    {"worst_position", certified_worst_position}};
  Json worst_j = Json::array();
  for (const PositionFigures& w : worst)
    worst_j.push_back({{"literal", w.literal},
                       {"position", w.position},
                       {"step", w.step},
                       {"lap", w.lap},
                       {"target", w.target},
                       {"true_state", ProportionJson(w.on_true)},
                       {"belief", ProportionJson(w.on_belief)}});
  j["worst_positions"] = worst_j;
  if (timing) {
    j["threads"] = threads;
    j["wall_seconds"] = wall_seconds;
  }
  return j.dump(2) + "\n";
}

}  // namespace idprtl

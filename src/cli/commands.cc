#include "cli/commands.h"

#include <iostream>

#include "idprtl/error.h"

#include "idprtl/plan.h"
#include "idprtl/plot.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"

namespace idprtl::cli {
namespace {

int Check(const std::string& spec_path) {
  Problem pb = LoadSpec(spec_path);
  std::ostream& o = std::cout;
  o << "spec " << spec_path << ": '" << pb.name << "' is valid\n";
  o << "  states  (n = " << pb.system.n() << "):";
  for (const auto& s : pb.system.state_names) o << " " << s;
  o << "\n  inputs  (m = " << pb.system.m() << "):";
  for (const auto& s : pb.system.input_names) o << " " << s;
  o << "\n  outputs (p = " << pb.system.p() << "), noise "
    << (pb.system.noise.state_dependent() ? "state-dependent" : "constant") << "\n";
  o << "  input bounds: " << (pb.input_bounds.is_box ? "box" : "polytope") << " ("
    << pb.input_bounds.H.rows() << " inequalities)\n";
  o << "  predicates (" << pb.predicates.size() << "), atoms (" << pb.atoms.size() << "):\n";
  for (const Predicate& p : pb.predicates) {
    o << "    " << p.name << " [" << (p.kind == Predicate::Kind::kBox ? "box" : "half-space")
      << ", eps " << p.eps << "]:";
    for (int a : p.atoms) o << " " << pb.atoms[a].name;
    o << "\n";
  }
  o << "  formula: " << pb.formula_text << "\n";
  o << "  NNF:     " << pb.ReadableFormula() << "\n";
  o << "  NNF over atoms: " << pb.FormulaString() << "\n";
  o << "  state subformulas (" << pb.formula.StateSubformulas().size() << "):";
  for (int s : pb.formula.StateSubformulas()) o << " [" << pb.NodeString(s) << "]";
  o << "\n";
  for (const auto& w : pb.warnings) o << "  warning: " << w << "\n";
  return 0;
}

int Verify(const std::string& spec_path, const std::string& plan_path) {
  Problem pb = LoadSpec(spec_path);
  PlanFile pf = ReadPlanFile(plan_path);
  if (!pf.plan) {
    std::cout << "invalid: " << plan_path << " has no plan (status '" << ToString(pf.status)
              << "'" << (pf.reason.empty() ? "" : ": " + pf.reason) << ")\n";
    return 1;
  }
  if (!pf.spec.empty() && pf.spec != pb.name)
    std::cerr << "warning: plan was made for spec '" << pf.spec << "', checking against '"
              << pb.name << "'\n";
  VerifyResult r = VerifyPlan(pb, *pf.plan);
  std::cout << (r.valid ? "" : "invalid: ") << r.message << "\n";
  return r.valid ? 0 : 1;
}

int Plot(const std::string& spec_path, const std::string& plan_path, const std::string& out,
         const std::string& dims) {
  Problem pb = LoadSpec(spec_path);
  PlanFile pf = ReadPlanFile(plan_path);
  PlotOptions opt;
  if (!dims.empty()) opt.views.push_back(ParseDims(pb, dims));
  if (pf.plan) {
    if (pf.plan->inputs.size() && pf.plan->inputs[0].size() != pb.system.m())
      throw SpecError(plan_path, "plan.inputs", "inputs do not match the spec's " +
                                                   std::to_string(pb.system.m()) + " inputs");
    if (!pf.plan->beliefs.empty() && pf.plan->beliefs[0].mean.size() != pb.system.n())
      throw SpecError(plan_path, "plan.means", "means do not match the spec's " +
                                                  std::to_string(pb.system.n()) + " states");
  }
  opt.title = pb.name + " (" + ToString(pf.status) + ")";
  WriteFileAtomically(out, PlotSvg(pb, pf.plan ? &*pf.plan : nullptr, opt));
  std::cout << "wrote " << out << "\n";
  return 0;
}

}  // namespace

void Commands::Register(CLI::App& app) {
  CLI::App* check = app.add_subcommand("check", "Validate a spec; print sizes, atoms and the NNF formula");
  check->add_option("SPEC", spec_, "problem spec (YAML)")->required();
  check->callback([this] { chosen_ = [this] { return Check(spec_); }; });

  CLI::App* verify = app.add_subcommand("verify", "Re-simulate a plan and check it against the spec");
  verify->add_option("SPEC", spec_, "problem spec (YAML)")->required();
  verify->add_option("PLAN", plan_, "plan file (JSON)")->required();
  verify->callback([this] { chosen_ = [this] { return Verify(spec_, plan_); }; });

  CLI::App* plot = app.add_subcommand("plot", "Draw regions, mean path and covariance ellipses (SVG)");
  plot->add_option("SPEC", spec_, "problem spec (YAML)")->required();
  plot->add_option("PLAN", plan_, "plan file (JSON)")->required();
  plot->add_option("-o,--output", out_, "SVG file to write")->required();
  plot->add_option("--dims", dims_, "two state names, e.g. px,py (default: top and side views)");
  plot->callback([this] { chosen_ = [this] { return Plot(spec_, plan_, out_, dims_); }; });
}

int Commands::Run() { return chosen_ ? chosen_() : 2; }

}  // namespace idprtl::cli

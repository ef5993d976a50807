// The statistical certificate (include/idprtl/certificate.h): the plan flown through the
// simulate engine, every relied pair tested with a one-sided Clopper-Pearson bound, and the
// check of a recorded certificate against a re-run from its seed.

#include "idprtl/certificate.h"

#include <algorithm>
#include <boost/math/special_functions/beta.hpp>
#include <climits>
#include <cmath>
#include <sstream>

#include "idprtl/error.h"
#include "idprtl/interrupt.h"
#include "idprtl/simulate.h"

namespace idprtl {

bool StatisticalCheckApplies(const Problem& pb) {
  return pb.execution.closed_loop() && pb.system.noise.state_dependent();
}

double ClopperPearsonUpper(long long k, long long n, double beta) {
  if (n <= 0 || k >= n) return 1.0;
  return boost::math::ibeta_inv(static_cast<double>(k + 1), static_cast<double>(n - k), 1.0 - beta);
}

double ClopperPearsonLower(long long k, long long n, double beta) {
  if (n <= 0 || k <= 0) return 0.0;
  return boost::math::ibeta_inv(static_cast<double>(k), static_cast<double>(n - k + 1), beta);
}

namespace {

SimulationResult Fly(const Problem& pb, const Plan& plan,
                     const std::vector<std::vector<std::string>>& cells, int runs,
                     std::uint64_t seed, int threads, const std::atomic<bool>* stop) {
  SimulateOptions so;
  so.runs = runs;
  so.seed = seed;
  so.threads = threads;
  so.sample_paths = 0;
  so.worst_positions = INT_MAX;
  so.stop = stop;
  so.belief_figures = false;  // the true state only
  so.first_lap_too = true;     // the one-lap task from the same runs
  SimulationResult r = Simulate(pb, plan, so, cells);
  if (r.interrupted) throw Interrupted();
  return r;
}

FlownTask Task(const Proportion& p) { return {p.successes, p.trials, p.low, p.high}; }

}  // namespace

StatisticalCheck RunStatisticalCheck(const Problem& pb, const Plan& plan,
                                     const std::vector<std::vector<std::string>>& cells, int runs,
                                     std::uint64_t seed, double beta, int threads,
                                     const std::atomic<bool>* stop) {
  StatisticalCheck out;
  StatisticalCertificateRecord& rec = out.record;
  rec.runs = runs;
  rec.seed = seed;
  rec.beta = beta;
  // All laps (the laps the nominal covariance needs to settle): the relied pairs and the task.
  const SimulationResult all = Fly(pb, plan, cells, runs, seed, threads, stop);
  rec.laps = all.laps;
  rec.all_laps = Task(all.on_true);
  rec.relied_pairs = static_cast<int>(all.worst.size());
  double worst_fraction = 2.0;
  for (const PositionFigures& f : all.worst) {  // every required pair (worst_positions unlimited)
    const long long k = f.on_true.successes;
    if (f.on_true.fraction() < worst_fraction) {
      worst_fraction = f.on_true.fraction();
      rec.worst_literal = f.literal;
      rec.worst_position = f.position;
      rec.worst_successes = k;
      rec.worst_pair_lower_bound = ClopperPearsonLower(k, runs, beta);
    }
    const double upper = ClopperPearsonUpper(k, runs, beta);
    if (upper < f.target) {
      FailingPair fp;
      fp.literal = f.literal;
      fp.negated = !f.literal.empty() && f.literal[0] == '!';
      const std::string atom_name = fp.negated ? f.literal.substr(1) : f.literal;
      for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a)
        if (pb.atoms[a].name == atom_name) fp.atom = a;
      fp.position = f.position;
      fp.successes = k;
      fp.target = f.target;
      fp.upper_bound = upper;
      fp.certified_z = f.certified_z;
      out.failing.push_back(fp);
    }
  }
  std::stable_sort(out.failing.begin(), out.failing.end(),
                   [](const FailingPair& a, const FailingPair& b) { return a.upper_bound < b.upper_bound; });
  // One lap of the loop (the same runs' first lap): the task as a user flying it once sees it.
  rec.one_lap = all.on_true_first_lap ? Task(*all.on_true_first_lap) : rec.all_laps;
  return out;
}

void CheckStatisticalCertificate(const Problem& pb, const PlanFile& file, const std::string& name) {
  if (!file.certificate) return;
  const StatisticalCertificateRecord& rec = *file.certificate;
  const std::string key = "statistical_certificate";
  if (!StatisticalCheckApplies(pb))
    throw SpecError(name, key, "present, but the spec has no statistical check (it needs chance: closed_loop "
                               "and state-dependent noise)");
  if (!file.plan) throw SpecError(name, key, "present without a plan");
  const StatisticalCheck re =
      RunStatisticalCheck(pb, *file.plan, file.discrete_cells, rec.runs, rec.seed, rec.beta);
  const StatisticalCertificateRecord& r = re.record;
  auto mismatch = [&](const std::string& k, const std::string& recorded, const std::string& rerun) {
    throw SpecError(name, key + "." + k,
                    "does not match a re-run from its seed (recorded " + recorded + ", re-run " + rerun + ")");
  };
  auto num = [](double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  };
  auto close = [](double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); };
  if (rec.relied_pairs != r.relied_pairs)
    mismatch("relied_pairs", std::to_string(rec.relied_pairs), std::to_string(r.relied_pairs));
  if (rec.worst_literal != r.worst_literal || rec.worst_position != r.worst_position ||
      rec.worst_successes != r.worst_successes)
    mismatch("worst_pair", rec.worst_literal + " at " + std::to_string(rec.worst_position) + ": " +
                               std::to_string(rec.worst_successes),
             r.worst_literal + " at " + std::to_string(r.worst_position) + ": " + std::to_string(r.worst_successes));
  if (!close(rec.worst_pair_lower_bound, r.worst_pair_lower_bound))
    mismatch("worst_pair_lower_bound", num(rec.worst_pair_lower_bound), num(r.worst_pair_lower_bound));
  if (rec.laps != r.laps) mismatch("task_success.laps", std::to_string(rec.laps), std::to_string(r.laps));
  auto task = [&](const std::string& k, const FlownTask& a, const FlownTask& b) {
    if (a.successes != b.successes || a.trials != b.trials)
      mismatch("task_success." + k, std::to_string(a.successes) + "/" + std::to_string(a.trials),
               std::to_string(b.successes) + "/" + std::to_string(b.trials));
    if (!close(a.low, b.low) || !close(a.high, b.high))
      mismatch("task_success." + k + ".ci95", "[" + num(a.low) + ", " + num(a.high) + "]",
               "[" + num(b.low) + ", " + num(b.high) + "]");
  };
  task("one_lap", rec.one_lap, r.one_lap);
  task("all_laps", rec.all_laps, r.all_laps);
  if (!re.passed())
    throw SpecError(name, key, "the re-run finds " + std::to_string(re.failing.size()) +
                                   " relied pair(s) below 1 - eps (first: " + re.failing[0].literal + " at " +
                                   std::to_string(re.failing[0].position) + ")");
}

}  // namespace idprtl

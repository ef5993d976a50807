#pragma once
// The simulate engine (include/idprtl/simulate.h): the executed run's layout, the nominal run,
// and one batch of closed-loop runs on worker threads (the true system, the executed Kalman
// filter with W at its own prediction, the LQR feedback, the input projection), tallied in
// integers. `Simulate` (simulator.cc) builds the figures and the report from a batch; the
// statistical certificate of a solve (synthesis/statistical_certificate.h) flies its runs
// through `Simulate` too.

#include <Eigen/Dense>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "idprtl/belief.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"
#include "idprtl/simulate.h"

namespace idprtl::internal {

// Square root L (L L' = M) of a symmetric positive semidefinite matrix, which may be singular.
Eigen::MatrixXd PsdSqrt(const Eigen::MatrixXd& M);

std::string LiteralName(const Problem& pb, const Literal& l);

// Plan step and lap of a run position (lap 0: before the loop or no loop).
struct Layout {
  int H = 0;
  std::optional<int> loop;
  int period = 0;
  int laps = 0;
  int positions = 0;
  std::optional<int> loop_position;  // start of the last lap
  std::pair<int, int> StepOf(int pos) const {
    if (!loop || pos < *loop) return {pos, 0};
    return {*loop + (pos - *loop) % period, 1 + (pos - *loop) / period};
  }
};

// The nominal MLO run over the layout: the plan's means, the covariance recursion going on
// lap after lap (W at the periodic means), as the verifier does. Fills layout.laps when unset.
std::vector<Belief> NominalRun(const Problem& pb, const Plan& plan,
                               const std::vector<Belief>& beliefs, const SimulateOptions& opt,
                               Layout* lay);

// What one worker accumulates; integers only, so that the sums do not depend on the split.
struct Tally {
  std::vector<long long> req_true, req_belief;
  std::vector<long long> cert_true;  // per certified pair (Shared::certified)
  std::vector<long long> conj_true, conj_belief;
  long long belief_ok = 0, true_ok = 0, projected = 0, steps = 0, left_bounds = 0;
  long long true_ok_first_lap = 0;  // SimulateOptions::first_lap_too
};

struct Shared {
  const Problem& pb;
  const Plan& plan;
  const SimulateOptions& opt;
  const Layout& lay;
  const std::vector<Belief>& nominal;  // the plan's MLO beliefs b[0..H]
  const std::vector<RequiredLiteral>& required;
  const std::vector<RequiredLiteral>& certified;  // every literal certified on the nominal run
  std::vector<int> nodes;  // the root, then its top-level conjuncts
  Eigen::MatrixXd gain;
  Eigen::MatrixXd sqrt_R, sqrt_S0;
  bool feedback = false;
  std::vector<char>* run_belief;
  std::vector<char>* run_true;
  std::vector<std::vector<Eigen::VectorXd>>* paths;
};

// SimulateOptions::first_lap_too applies: a loop flown for more than one lap.
bool FirstLapToo(const Shared& sh);

// A finished batch: the summed tallies (integers: the same whatever the split), the runs they
// cover (all, or when SimulateOptions::stop was raised those that finished) and the threads.
struct Batch {
  Tally total;
  int runs = 0;
  bool interrupted = false;
  int threads = 1;
};

// Flies runs 0..opt.runs-1 (run i from Rng(opt.seed, i)) and fills *run_belief, *run_true and
// *paths. Rethrows the first run's error (SpecError when the noise model fails at a state).
Batch FlyBatch(const Shared& sh);

}  // namespace idprtl::internal

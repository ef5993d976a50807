#pragma once
// Closed-loop execution of a plan under real noise (Monte Carlo), to measure how often the task
// is really achieved when the maximum-likelihood-observation (MLO) assumption of planning is
// dropped (paper section IV).
//
// Each run samples the true initial state x0 ~ N(m0, S0), the disturbance w ~ N(0, R) and each
// measurement y ~ N(C x, W(x)) at the true state. A Kalman filter (the planning equations, but
// with the measurement actually received and W evaluated at its own predicted mean) tracks the
// belief. The input is the nominal one plus LQR feedback on the deviation of the filtered mean
// from the nominal mean, projected onto the admissible inputs. The formula is then evaluated
// (a) on the filter's beliefs with the chance atoms and (b) on the true states with deterministic
// atoms (h'x < a, the contract's semantics at zero covariance), the last executed lap taken as
// the repeating loop. See docs/simulate.md.

#include <Eigen/Dense>
#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/formula.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"

namespace idprtl {

struct SimulateOptions {
  /// Number of independent runs (>= 1).
  int runs = 1000;
  /// Seed of the whole batch. Run i draws from its own generator, seeded by SplitMix64 from
  /// (seed, i), so the result depends on (seed, runs) only, never on `threads`.
  std::uint64_t seed = 0;
  /// Laps of the loop executed after the prefix (>= 1). Unset: the laps the nominal MLO
  /// covariance needs to settle (relative change of the lap-start covariance over one lap
  /// below `settle_tolerance`), at most `max_default_laps`. Ignored for a plan without loop.
  std::optional<int> laps;
  double settle_tolerance = 1e-6;
  int max_default_laps = 1000;
  /// Worker threads (>= 1); 0: std::thread::hardware_concurrency().
  int threads = 0;
  /// LQR feedback on the filtered-mean deviation. By default the spec's controller
  /// (problem.execution.gain, the one the plan is certified for). A weight given here overrides
  /// the spec's (Q = state_weight * I, R = input_weight * I, the other from the spec) and flies
  /// another controller (SolveLqr, control.h); the report says so. Without feedback the nominal
  /// inputs are applied open loop.
  bool feedback = true;
  std::optional<double> state_weight;
  std::optional<double> input_weight;
  /// Diagnostics that take one approximation of the certificate out of the execution (to
  /// measure how much each costs; the report says the run is not the real execution):
  /// `saturate = false` applies the executed input without projecting it onto the input
  /// bounds (projected_inputs then counts the inputs outside them); `noise_at_nominal = true`
  /// draws the measurement noise, and runs the filter, with W at the nominal mean of the
  /// position (as the certificate's S and D assume) instead of at the true state and at the
  /// filter's prediction. With both, a closed-loop plan's N(m, S + D) is exact.
  bool saturate = true;
  bool noise_at_nominal = false;
  /// False: nothing is evaluated on the filter's beliefs (every on_belief figure is then 0 of
  /// the runs); the true-state figures are the same. The statistical certificate needs those
  /// only (certificate.h), and skipping the belief evaluation saved 15% of the check's CPU time on
  /// closed-loop quadrotor plans.
  bool belief_figures = true;
  /// True: also the formula on the true states over the prefix and the first lap only
  /// (SimulationResult::on_true_first_lap), from the same runs. It is what a second batch
  /// with `laps = 1` and the same seed gives (a run's first lap is the same in both), at the
  /// cost of one more formula evaluation per run instead of a second flight: the statistical
  /// certificate reports both, and flew twice before.
  bool first_lap_too = false;
  /// True trajectories kept (runs 0..sample_paths-1), for plots.
  int sample_paths = 30;
  /// Positions listed in SimulationResult::worst.
  int worst_positions = 10;
  /// File name used in messages about the plan (SpecError keys "plan.inputs" etc.).
  std::string plan_source = "plan";
  /// Called now and then with (runs done, runs in total), from a worker thread, never from two
  /// threads at once.
  std::function<void(int done, int total)> progress;
  /// Raised from outside (e.g. by SIGINT; idprtl/interrupt.h) to stop the batch: no run starts
  /// after it, the runs under way finish, and the result covers the runs that finished
  /// (SimulationResult::interrupted). Null: none.
  const std::atomic<bool>* stop = nullptr;

  /// False, with the field and the rule broken in `why`, if an option is out of range.
  bool IsValid(std::string* why) const;
};

/// k successes out of n with the 95% Wilson score interval.
struct Proportion {
  long long successes = 0;
  long long trials = 0;
  double fraction() const { return trials ? static_cast<double>(successes) / trials : 0.0; }
  double low = 0.0, high = 1.0;
  static Proportion Wilson(long long successes, long long trials, double z = 1.959963984540054);
};

/// A literal the nominal plan needs at one position of the run (see RequiredLiterals).
struct RequiredLiteral {
  Literal literal;
  int position = 0;
};

/// How often one required literal held over all its required positions and runs.
struct LiteralFigures {
  std::string name;      // "home.px.hi" or "!line.py.lo"
  double target = 0.95;  // 1 - eps of its atom
  int positions = 0;     // required positions
  Proportion on_true;    // the deterministic literal on the true state
  Proportion on_belief;  // the chance literal on the filter's belief
  int worst_position = -1;
  double worst_fraction = 1.0;  // lowest per-position fraction on the true state
};

/// One required (literal, position) pair.
struct PositionFigures {
  std::string literal;
  int position = 0, step = 0, lap = 0;  // lap 0: the prefix; >= 1: lap of the loop
  double target = 0.95;
  Proportion on_true, on_belief;
  /// The literal's margin on the certified belief in its standard deviations, s (a - h'm) /
  /// sqrt(h' S h) with S the covariance the chances are certified on (S, S + D or S~ + D~):
  /// at least the atom's q where the literal is certified.
  double certified_z = 0.0;
};

/// How often one top-level conjunct of the formula held.
struct ConjunctFigures {
  std::string formula;  // as Problem::NodeString
  Proportion on_true, on_belief;
};

struct SimulationResult {
  /// The runs every figure below is over: SimulateOptions::runs, or when interrupted the runs
  /// that finished (which ones depends on the timing; run_on_* are 0 for the others).
  int runs = 0;
  int runs_requested = 0;    // SimulateOptions::runs
  bool interrupted = false;  // SimulateOptions::stop was raised before every run finished
  std::uint64_t seed = 0;
  int threads = 0;
  int laps = 0;                      // executed laps (0 without loop)
  int positions = 0;                 // positions of each executed run
  std::optional<int> loop_position;  // start of the repeating (last) lap
  /// The nominal plan under the spec semantics (VerifyPlan).
  bool nominal_valid = false;
  std::string nominal_message;
  /// Controller: u = u_nom + gain (m_filtered - m_nom), then projected.
  Eigen::MatrixXd gain;  // m x n (zero without feedback)
  bool certified_controller = false;  // the spec's controller, the one the plan is certified for
  std::string controller_note;  // e.g. why the feedback is off
  std::string diagnostic_note;  // set when SimulateOptions::saturate / noise_at_nominal change the execution
  /// Fractions of runs satisfying the formula.
  Proportion on_belief;  // (a) chance atoms on the executed beliefs
  Proportion on_true;    // (b) deterministic atoms on the true states
  /// (b) over the prefix and the first lap only (SimulateOptions::first_lap_too, a plan with a
  /// loop flown for more than one lap).
  std::optional<Proportion> on_true_first_lap;
  /// Per run (index = run): 1 if satisfied.
  std::vector<char> run_on_belief, run_on_true;
  /// The same per top-level conjunct of the formula (none if the root is no conjunction).
  std::vector<ConjunctFigures> conjuncts;
  /// Steps whose input had to be projected onto the admissible set, over all runs.
  Proportion projected_inputs;
  /// Runs whose filtered mean left state_bounds at some position.
  Proportion left_state_bounds;
  /// Where the required literals come from (plan cells, or the nominal run's witness).
  std::string required_source;
  std::vector<RequiredLiteral> required;
  std::vector<LiteralFigures> literals;  // by literal, in atom order
  std::vector<PositionFigures> worst;    // lowest true-state fraction first
  /// Over every required (literal, position) pair, on the true state: how many hold less often
  /// than 1 - eps - 3 standard errors (SE = sqrt(t (1 - t) / runs), t = 1 - eps), how many
  /// less often than 0.9, and the lowest fraction (the issue-12 acceptance figures).
  int pairs_below_3se = 0;
  int pairs_below_090 = 0;
  double worst_pair_fraction = 1.0;
  /// The same over *every* certified pair: each literal of each atom (h'x <= a and its
  /// negation) at each position where the nominal belief certifies it (on S, or on S + D under
  /// closed_loop), whether or not the formula needs it there -- the count of issue 12's
  /// statement ("the (atom, position) pairs that the plan certifies"). `certified_worst_*`: the
  /// lowest one (fraction, literal name, position; name empty and position -1 if there is no
  /// certified pair).
  int certified_pairs = 0;
  int certified_below_3se = 0;
  int certified_below_090 = 0;
  double certified_worst_fraction = 1.0;
  std::string certified_worst_literal;
  int certified_worst_position = -1;
  /// True trajectories of the first runs (positions 0..positions-1).
  std::vector<std::vector<Eigen::VectorXd>> sample_paths;
  double wall_seconds = 0.0;

  /// A few lines for people.
  std::string BriefReport() const;
  /// The JSON report (format "idprtl-simulation/1"); `timing` adds wall_seconds and threads,
  /// the only fields that depend on the machine and the thread count.
  std::string ToJson(const Problem& problem, bool timing = true) const;
};

/// The literals the nominal plan needs and where, over a run of `positions` positions with the
/// loop repeating from `loop_position`. With plan cells (`discrete_cells` non-empty and
/// plan.cells set), what each position's cell requires: the literals it names, and for the
/// propositional subformulas it names (the solver's cells) their literals at that position as
/// in a witness (names that are neither are skipped; if the run does not hold a named
/// subformula where its cell says, the plan's cells are not followed). Otherwise a witness of
/// the formula on the nominal MLO run: the literal positions a proof of the formula uses (for
/// a disjunction of literals, the one with the largest margin; for U, the first position where
/// the right side holds). `source` says which.
std::vector<RequiredLiteral> RequiredLiterals(
    const Problem& problem, const Plan& plan,
    const std::vector<std::vector<std::string>>& discrete_cells,
    const std::vector<Belief>& nominal_run, std::optional<int> loop_position, std::string* source);

/// Runs the batch. Throws SpecError (file options.plan_source or problem.source) when the plan
/// does not fit the problem (sizes, loop start, non-finite numbers) or the options are invalid
/// (file "simulate", key the option), and when the noise model fails at a sampled state.
SimulationResult Simulate(const Problem& problem, const Plan& plan,
                          const SimulateOptions& options = {},
                          const std::vector<std::vector<std::string>>& discrete_cells = {});

}  // namespace idprtl

#pragma once
// The execution controller and what it does to the chances (spec-format.md, "Execution").
//
// One place computes the infinite-horizon LQR gain (the discrete algebraic Riccati equation,
// DARE) and the closed-loop covariance recursion D of the filter mean around the nominal mean:
//
//   u[k]   = u_nom[k] + F (mhat[k] - m[k]),     F = -(R_u + B'PB)^-1 B'PA
//   D[0]   = 0
//   D[k+1] = (A + B F) D[k] (A + B F)' + (G - S[k+1]),   G = A S[k] A' + R
//
// Under `chance: closed_loop` the true state is N(m, S + D) and every chance atom is evaluated
// on S + D (the "chance covariance"); under `mlo` on S. The search, the verifier, the label of
// position 0, `simulate` and later stages all take the chance covariance from ChanceModel, and
// the run of a looping plan (laps until S and D converge, or the lap rule) from UnrollLaps.

#include <Eigen/Dense>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "idprtl/problem.h"

namespace idprtl {

/// Solves the discrete algebraic Riccati equation
///   P = A'PA - A'PB (R + B'PB)^-1 B'PA + Q
/// by the structured doubling algorithm (quadratic convergence). Q symmetric PSD, R symmetric
/// positive definite, (A, B) stabilizable. Returns nullopt if the iteration does not converge
/// to relative change `tolerance` within `max_iterations` doublings.
std::optional<Eigen::MatrixXd> SolveDiscreteRiccati(
    const Eigen::MatrixXd& A, const Eigen::MatrixXd& B, const Eigen::MatrixXd& Q,
    const Eigen::MatrixXd& R, int max_iterations = 100, double tolerance = 1e-13);

/// The LQR gain (R + B'PB)^-1 B'PA for the control law u = -(that) x.
Eigen::MatrixXd LqrGain(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                        const Eigen::MatrixXd& R, const Eigen::MatrixXd& P);

/// The infinite-horizon LQR controller u = gain x of (A, B, Q, R).
struct LqrController {
  Eigen::MatrixXd riccati;      // P, the stabilizing DARE solution
  Eigen::MatrixXd gain;         // F = -(R + B'PB)^-1 B'PA (m x n)
  Eigen::MatrixXd closed_loop;  // A + B F, spectral radius < 1
};

/// The stabilizing LQR controller, or nullopt when the DARE has no stabilizing solution for
/// these weights (the doubling does not converge, or A + B F is not Schur stable).
std::optional<LqrController> SolveLqr(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                      const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

/// The Riccati solution the search's steering uses (LQR of (A, B, Q, R)): the stabilizing DARE
/// solution when there is one; otherwise (allowed under `mlo`: a state the inputs cannot move,
/// e.g. one that is never controlled) the solution of the discounted problem (gamma A, gamma B)
/// with gamma below 1 / |lambda| of every mode the inputs cannot move, so that the gain steers
/// what can be steered. `discount` (optional) gets gamma (1 without a discount). nullopt only if
/// the doubling fails on the discounted problems too.
std::optional<Eigen::MatrixXd> SteeringRiccati(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                                               const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R,
                                               double* discount = nullptr);

/// Popov-Belevitch-Hautus test: rank [A - lambda I, B] = n for every eigenvalue |lambda| >= 1.
/// On failure `why` names the mode.
bool IsStabilizable(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                    std::string* why = nullptr);

/// The covariances the chance constraints of a Problem are evaluated on, and the executed
/// input bounds: S under `mlo`, S + D under `closed_loop` (problem.execution). Holds copies of
/// the matrices it needs; copyable, const methods are thread-safe.
class ChanceModel {
 public:
  explicit ChanceModel(const Problem& problem);

  bool closed_loop() const { return closed_loop_; }
  /// True iff the chances are closed-loop on the expected noise (execution.noise: expected) and
  /// the noise is state-dependent: then the atoms are evaluated on S~ + D~ and the back-offs on
  /// D~ of ExpectedNoiseCovariances, not on S + D. (With constant noise the two recursions are
  /// the same, and this is false.)
  bool expected_noise() const { return expected_noise_; }
  /// F (m x n); zero when the spec's (A, B) has no stabilizing LQR (allowed under mlo only).
  const Eigen::MatrixXd& gain() const { return gain_; }
  /// A + B F.
  const Eigen::MatrixXd& closed_loop_matrix() const { return closed_loop_matrix_; }

  /// D[k+1] from D[k], S[k] and S[k+1]: (A+BF) D (A+BF)' + (A S A' + R - S[k+1]), symmetrized.
  /// `out` may alias D. Under mlo it still computes the recursion (informative D).
  void EstimateStep(const Eigen::MatrixXd& D, const Eigen::MatrixXd& S,
                    const Eigen::MatrixXd& S_next, Eigen::MatrixXd* out) const;
  /// D[0..H] along beliefs b[0..H] (D[0] = 0).
  std::vector<Eigen::MatrixXd> EstimateCovariances(const std::vector<Belief>& beliefs) const;

  /// The covariance the atoms are evaluated on: S (mlo) or S + D (closed_loop).
  void Covariance(const Eigen::MatrixXd& S, const Eigen::MatrixXd& D, Eigen::MatrixXd* out) const;
  Eigen::MatrixXd Covariance(const Eigen::MatrixXd& S, const Eigen::MatrixXd& D) const;

  /// Executed input bounds: min over rows r of c_r - H_r u - backoff_r(D), backoff_r =
  /// q sqrt(H_r F D F' H_r') under closed_loop (q from the spec's eps), 0 under mlo. The input
  /// keeps its bounds iff the result is >= -InputBounds::kTolerance (1 + |c_r|) for that row;
  /// InputsHold applies exactly that test. `row` gets the worst row.
  double InputMargin(const Eigen::VectorXd& u, const Eigen::MatrixXd& D, int* row = nullptr) const;
  bool InputsHold(const Eigen::VectorXd& u, const Eigen::MatrixXd& D, int* row = nullptr,
                  double* violation = nullptr) const;
  /// backoff_r(D) per row (zeros under mlo).
  Eigen::VectorXd InputBackoff(const Eigen::MatrixXd& D) const;

 private:
  bool closed_loop_ = false, expected_noise_ = false;
  Eigen::MatrixXd A_, R_, gain_, closed_loop_matrix_, input_H_, HF_;
  Eigen::VectorXd input_c_;
  double q_ = 0.0;
};

/// One position of the run of a looping plan, handed to UnrollLaps' visitor.
struct LapPosition {
  int step = 0;  // plan step l..H-1
  int lap = 1;   // 1: the plan's own lap
  bool bound = false;  // the covariances are upper bounds (closed-loop lap rule), not exact
  const Eigen::VectorXd* mean = nullptr;
  const Eigen::MatrixXd* covariance = nullptr;  // S
  const Eigen::MatrixXd* estimate = nullptr;    // D
  const Eigen::MatrixXd* chance = nullptr;      // ChanceModel::Covariance(S, D)
};

/// How the laps of a looping plan were unrolled.
struct LapUnrolling {
  enum class Rule {
    kConverged,    // lap-start S (and D under closed_loop) converged: the last lap repeats
    kFirstLap,     // S[H] <= S[l]: the first lap repeats (later laps are no less certain)
    kBoundedLaps,  // closed_loop, S[H] <= S[l]: later laps bounded above (see UnrollLaps)
    kNotConverged, // max_laps reached
    kStopped,      // the visitor returned false
  };
  Rule rule = Rule::kNotConverged;
  int laps = 0;           // laps visited
  int repeating_lap = 0;  // the lap taken as repeating forever (1-based)
  bool complete() const { return rule != Rule::kNotConverged && rule != Rule::kStopped; }
};

struct LapOptions {
  int max_laps = 10000;
  double convergence_tolerance = 1e-13;
  /// Try the lap rule (kFirstLap / kBoundedLaps) when S[H] <= S[l]; false: exact laps only.
  bool use_lap_rule = true;
  /// The recursion of the laps after the first: (S, D) at a step and the next mean give (S, D)
  /// at the next step. Empty: the contract's (BeliefDynamics::CovarianceStep, then
  /// ChanceModel::EstimateStep). Set, e.g. to ExpectedNoiseLapStep under execution.noise:
  /// expected, the laps are exact (no lap rule) until S and D both converge.
  std::function<void(const Eigen::MatrixXd& S, const Eigen::MatrixXd& D, const Eigen::VectorXd& next_mean,
                     Eigen::MatrixXd* S_next, Eigen::MatrixXd* D_next)>
      step;
};

/// True iff S[H] <= S[l] in the PSD order, tested scale-free (covariance_tests.h,
/// PsdOrderScaled): the smallest eigenvalue of D (S[l] - S[H]) D >= -1e-12 with
/// D = diag(1 / sqrt(max(S[l]_ii, S[H]_ii))).
bool LapStartsNoLessCertain(const Eigen::MatrixXd& S_l, const Eigen::MatrixXd& S_H);

/// Upper bounds (k = l..H-1; entries below l empty) on the correction covariance G - S' at
/// step k of every lap after the first when S[H] <= S[l]: min(1, |C'W^-1 C| |G_1|) G_1 with
/// G_1 = A S[k] A' + R of the first lap (W at the periodic mean k+1).
std::vector<Eigen::MatrixXd> BoundedCorrections(const class BeliefDynamics& dynamics,
                                                const std::vector<Belief>& beliefs, int loop_start);

/// Visits the positions l..H-1 of the laps of a looping plan (beliefs b[0..H], estimate
/// covariances D[0..H] from ChanceModel::EstimateCovariances, or empty under mlo for zeros;
/// means periodic), as the contract
/// defines the run:
///  - exact laps (S, D continued by the recursions, W at the periodic means) until the
///    lap-start S and, under closed_loop, D have both converged (relative change below the
///    tolerance); the last lap then repeats;
///  - the lap rule, when S[H] <= S[l] (PSD order) and use_lap_rule: later laps have S no larger
///    position by position (the Riccati map is monotone), so under mlo lap 1 repeats (kFirstLap,
///    one lap visited). Under closed_loop the correction covariance G C'(C G C' + W)^-1 C G of a
///    later lap is at most min(1, |C'W^-1 C| |G_1|) G_1 with lap 1's G_1 = A S A' + R, so D is
///    bounded above by the recursion Dbar' = (A+BF) Dbar (A+BF)' + that bound, continued from
///    D[H] until it converges (geometrically,
///    A + B F being stable); those laps (bound = true, chance covariance S_1 + Dbar) are visited
///    and the last repeats (kBoundedLaps). Chance atoms and back-offs are monotone in the
///    covariance, so what holds on the bound laps holds on the true ones.
/// The visitor returns false to stop (kStopped). `stop` is polled every 16 laps (may be null).
LapUnrolling UnrollLaps(const ChanceModel& chance, const class BeliefDynamics& dynamics,
                        const std::vector<Belief>& beliefs,
                        const std::vector<Eigen::MatrixXd>& estimates, int loop_start,
                        const LapOptions& options,
                        const std::function<bool(const LapPosition&)>& visit,
                        const std::function<bool()>& stop = nullptr);

/// The expected-noise covariances along beliefs b[0..H] (docs/closed_loop.md, "Expected
/// noise"): S~[0] = S[0], D~[0] = 0 and, with G~ = A S~ A' + R, T = (A+BF) D~ (A+BF)' + G~ and
/// W~ = max(E[W(x)], W(m[k+1])) for x ~ N(m[k+1], T) (Gauss-Hermite, entry by entry),
///   S~' = G~ - G~ C'(C G~ C' + W~)^-1 C G~,   D~' = T - S~'.
/// Empty unless ChanceModel(problem).expected_noise().
struct ExpectedNoiseCovariances {
  std::vector<Eigen::MatrixXd> S, D;
};
ExpectedNoiseCovariances ComputeExpectedNoiseCovariances(const Problem& problem,
                                                         const std::vector<Belief>& beliefs);
/// The same recursion as a LapOptions::step (one evaluator of the noise expressions per
/// function object: not to be called from two threads at once).
decltype(LapOptions::step) ExpectedNoiseLapStep(const Problem& problem);

}  // namespace idprtl

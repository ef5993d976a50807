#pragma once
// The plan verifier: re-simulates a plan and checks it against the contract's semantics.

#include <optional>
#include <string>

#include "idprtl/control.h"
#include "idprtl/plan.h"
#include "idprtl/problem.h"

namespace idprtl {

struct VerifyOptions {
  /// Laps of the loop unrolled at most while waiting for the lap-start covariance to converge.
  int max_laps = 10000;
  /// Relative change of the lap-start covariance below which it counts as converged.
  double convergence_tolerance = 1e-13;
  /// Relative tolerance on the beliefs stated in a plan against the recomputed ones.
  double belief_tolerance = 1e-6;
  /// Relative tolerance of the loop closure m[H] = m[l], per state against the larger of
  /// |m[l]_i| and the width of its state bounds (scale-free).
  double loop_tolerance = 1e-6;
};

struct Violation {
  enum class Kind {
    kNone,
    kMalformed,        // wrong sizes, loop start out of range, non-finite numbers
    kInputBounds,
    kStateBounds,
    kBeliefMismatch,   // stated means/covariances differ from the recomputed ones
    kLoopNotClosed,
    kNotConverged,     // covariance over laps did not converge
    kFormula,
  };
  Kind kind = Kind::kNone;
  int position = -1;    // step (for inputs/beliefs) or position in the run
  int lap = 0;          // 0: first pass; >= 1: the lap of the loop in which it happened
  std::string atom;     // offending atom, if any
  double amount = 0.0;  // by how much (margin or excess), if any
};

struct VerifyResult {
  bool valid = false;
  std::string message;  // "valid: ..." or the first violation in words
  Violation violation;
  int laps = 0;         // laps unrolled for the covariance to converge
  /// How the laps were decided: converged, the first lap (S[H] <= S[l]), bounded laps
  /// (closed_loop), ... (control.h, UnrollLaps).
  LapUnrolling::Rule lap_rule = LapUnrolling::Rule::kConverged;
  explicit operator bool() const { return valid; }
};

VerifyResult VerifyPlan(const Problem& problem, const Plan& plan,
                        const VerifyOptions& options = {});

}  // namespace idprtl

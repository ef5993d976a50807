#pragma once
// The statistical certificate (issue 24, docs/closed_loop.md "Statistical certificate"): under
// `execution.chance: closed_loop` with state-dependent noise, N(m, S + D) (or S~ + D~) is an
// approximation of the flown spread. A plan the verifier accepts is flown N times through the
// simulate engine (simulate.h: the true state, the measurement noise at it, the Kalman filter
// with W at its own prediction, the spec's LQR, the input projection), and every (atom,
// position) pair the plan relies on (its required literals, RequiredLiterals on the plan's
// cells) is tested: it fails when its one-sided Clopper-Pearson upper bound at confidence
// 1 - beta is below 1 - eps. A statistical test of each pair, not a proof.

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "idprtl/plan.h"
#include "idprtl/problem.h"

namespace idprtl {

/// True iff the check applies: `chance: closed_loop` and state-dependent noise. (With constant
/// noise the closed-loop atoms are exact and the check never runs; under `mlo` the chances are
/// the planned belief's.)
bool StatisticalCheckApplies(const Problem& problem);

/// One-sided Clopper-Pearson bounds of a binomial proportion (k successes of n) at confidence
/// 1 - beta: the upper bound is 1 for k = n, the lower bound 0 for k = 0 (Boost.Math ibeta_inv).
double ClopperPearsonUpper(long long k, long long n, double beta);
double ClopperPearsonLower(long long k, long long n, double beta);

/// A relied pair whose upper bound is below its target.
struct FailingPair {
  int atom = 0;
  bool negated = false;
  std::string literal;  // "target.px.hi", "!line.py.lo"
  int position = 0;
  long long successes = 0;
  double target = 0.95;       // 1 - eps of the spec's atom
  double upper_bound = 1.0;   // Clopper-Pearson at 1 - beta
  double certified_z = 0.0;   // the certified margin in certified sds (>= q)
};

struct StatisticalCheck {
  StatisticalCertificateRecord record;  // rounds and tightened are the caller's
  std::vector<FailingPair> failing;     // lowest upper bound first
  bool passed() const { return failing.empty(); }
};

/// Flies `plan` (valid for `problem`; its discrete-path cells name the relied literals)
/// `runs` times from `seed` on `threads` threads (0: all cores; the figures do not depend on
/// it) and tests every relied pair against the problem's own eps. Throws SpecError as
/// Simulate does, and Interrupted when `stop` is raised.
StatisticalCheck RunStatisticalCheck(const Problem& problem, const Plan& plan,
                                     const std::vector<std::vector<std::string>>& cells, int runs,
                                     std::uint64_t seed, double beta, int threads = 0,
                                     const std::atomic<bool>* stop = nullptr);

/// Bad input (SpecError naming `file` and `statistical_certificate.KEY`, exit 2) unless the
/// recorded certificate is what a re-run from its seed gives: the relied pairs, the worst
/// pair and its bound, the one-lap and all-lap task successes and the laps; and unless it says
/// the plan passed (no relied pair below its target). Without the check's conditions
/// (StatisticalCheckApplies false) a recorded certificate is also bad input.
void CheckStatisticalCertificate(const Problem& problem, const PlanFile& file,
                                 const std::string& file_name);

}  // namespace idprtl

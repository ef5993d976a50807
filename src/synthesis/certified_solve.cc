// Synthesizer::Solve with the statistical certificate (issue 24; include/idprtl/certificate.h,
// docs/closed_loop.md "Statistical certificate"): under `chance: closed_loop` with
// state-dependent noise every plan the verifier accepts is flown before it is reported; a
// relied pair that fails is a counterexample, and the search repeats on a problem whose failed
// atoms have a tighter eps.
//
// Why eps and not the covariance: every layer (the discrete layer's abstraction, the
// feasibility search, the convex stage, the verifier) evaluates a chance atom through its
// Atom::q, so a copy of the problem with a larger q for the failed atom makes the whole CEGIS
// loop certify the stricter chance consistently; inflating the covariance at one position
// would need a hook in every one of them. The price: the tighter eps holds at every position
// of that atom, not only where it failed. The measured ratio of true to certified spread sets
// it: the pair held at the fraction f on the true state with a certified margin of z
// certified standard deviations, so the flown spread is about z / Phi^-1(f) certified ones,
// and q becomes q0 times that ratio (at least 1.1 times the q it had, so that rounds progress),
// for the failed atom and the opposite face of its predicate (the spread along h is the
// spread along -h; a first version tightened one face, and the next plan failed the other).
// A plan valid for the tightened problem is valid for the spec (its atoms are only stricter);
// an infeasible verdict of a tightened problem is no proof for the spec (`unknown`).

#include <algorithm>
#include <boost/math/distributions/normal.hpp>
#include <chrono>
#include <cmath>
#include <map>
#include <sstream>

#include "idprtl/abstract_path.h"
#include "idprtl/belief.h"
#include "idprtl/certificate.h"
#include "idprtl/error.h"
#include "idprtl/interrupt.h"
#include "idprtl/synthesis.h"
#include "synthesis/deadline_stop.h"

namespace idprtl {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string Fixed(double v, int digits = 4) {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(digits);
  os << v;
  return os.str();
}

// The sums of two rounds' statistics (the times and counts of both).
void Add(const Synthesizer::Statistics& b, Synthesizer::Statistics* a) {
  a->iterations += b.iterations;
  a->blocked += b.blocked;
  a->tree_nodes += b.tree_nodes;
  a->bmc_seconds += b.bmc_seconds;
  a->emptiness_seconds += b.emptiness_seconds;
  a->proof_thread_seconds += b.proof_thread_seconds;
  a->search_seconds += b.search_seconds;
  a->convex_seconds += b.convex_seconds;
  a->convex_plans += b.convex_plans;
  a->convex_lp_solves += b.convex_lp_solves;
  a->convex_blocked += b.convex_blocked;
  a->refinements += b.refinements;
  a->restarts += b.restarts;
  a->retried_paths += b.retried_paths;
  a->certificate_seconds += b.certificate_seconds;
  a->bound = b.bound;
  a->stage = b.stage;
}

}  // namespace

Synthesizer::Result Synthesizer::Solve() {
  if (!options_.statistical_check || !StatisticalCheckApplies(problem_)) return SolveRound();
  const Clock::time_point start = Clock::now();
  Problem tightened = problem_;
  std::map<int, double> eps_of;  // atom -> the eps the search certifies (tightened atoms only)
  Statistics total;
  std::string last_failure;  // the failing pairs of the previous round's plan
  auto done = [&](Result r) {
    Add(r.statistics, &total);
    total.total_seconds = Since(start);
    total.other_seconds = std::max(0.0, total.total_seconds - total.StageSeconds());
    r.statistics = total;
    return r;
  };
  for (int round = 1;; ++round) {
    Result r;
    if (round == 1) {
      r = SolveRound();
    } else {
      Options o = options_;
      o.statistical_check = false;
      o.time_limit = options_.time_limit - Since(start);
      if (o.time_limit <= 0.0) {
        r.status = Status::kUnknown;
        r.message = "time limit of " + std::to_string(options_.time_limit) +
                    " s reached in the statistical check's round " + std::to_string(round);
        return done(r);
      }
      Synthesizer inner(tightened, o);
      inner.set_progress(progress_);
      r = inner.Solve();
      if (r.status == Status::kInfeasible) {
        // A proof for the tightened problem, not for the spec.
        r.status = Status::kUnknown;
        r.message = "the statistical check tightened the eps of " + std::to_string(eps_of.size()) +
                    " atom(s), and the tightened problem is infeasible (" + r.message + "): no proof for the spec";
        r.proof.clear();
        r.proof_detail.clear();
      } else if (!r.success()) {
        r.message = "statistical check, round " + std::to_string(round) + " (the previous plan failed " +
                    last_failure + "; eps tightened for " + std::to_string(eps_of.size()) + " atom(s)): " + r.message;
      }
    }
    if (!r.success()) return done(r);
    std::vector<std::vector<std::string>> cells;
    if (r.path)
      for (const auto& cell : r.path->required) cells.push_back(CellNames(problem_, cell));
    StatisticalCheck check;
    // The check is bounded by the time limit too: past it the plan is not reported (its
    // certificate is not known), `unknown` with that reason.
    const internal::DeadlineStop deadline(
        options_.stop, start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(options_.time_limit)));
    const Clock::time_point check_start = Clock::now();
    // The flights' time, on every way out of the check (a pass, a failure, or the limit).
    auto flown = [&] { r.statistics.certificate_seconds += Since(check_start); };
    try {
      check = RunStatisticalCheck(problem_, *r.plan, cells, options_.statistical_runs, options_.seed,
                                  options_.statistical_beta, threads_, deadline.flag());
    } catch (const Interrupted&) {
      flown();
      r.status = Status::kUnknown;
      r.message = deadline.caller_raised() ? "interrupted (in the statistical check)"
                                           : "time limit of " + std::to_string(options_.time_limit) +
                                                 " s reached in the statistical check of a verified plan";
      r.plan.reset();
      return done(r);
    } catch (const SpecError& e) {
      flown();
      r.status = Status::kUnknown;
      r.message = std::string("the statistical check cannot fly the plan: ") + e.what();
      r.plan.reset();
      return done(r);
    }
    flown();
    if (check.passed()) {
      check.record.rounds = round;
      for (const auto& [atom, eps] : eps_of) check.record.tightened.emplace_back(problem_.atoms[atom].name, eps);
      r.certificate = check.record;
      r.message += "; statistical check: " + std::to_string(check.record.relied_pairs) + " relied pairs pass (" +
                   std::to_string(check.record.runs) + " runs, round " + std::to_string(round) + ")";
      return done(r);
    }
    const FailingPair& worst = check.failing.front();
    const std::string failed = std::to_string(check.failing.size()) + " relied pair(s) fail (worst " + worst.literal +
                               " at position " + std::to_string(worst.position) + ": " +
                               std::to_string(worst.successes) + "/" + std::to_string(options_.statistical_runs) +
                               ", upper bound " + Fixed(worst.upper_bound) + " < " + Fixed(worst.target, 3) + ")";
    if (progress_) {
      Iteration it;
      it.index = total.iterations + r.statistics.iterations;
      it.bound = r.statistics.bound;
      it.outcome = "statistical check, round " + std::to_string(round) + ": " + failed + "; eps tightened, searched again";
      it.elapsed = Since(start);
      progress_(it);
    }
    if (round >= options_.statistical_rounds) {
      r.status = Status::kUnknown;
      r.message = "statistical check: after " + std::to_string(round) + " rounds (plans flown " +
                  std::to_string(options_.statistical_runs) + " times each) the last plan still has " + failed;
      r.plan.reset();
      r.path.reset();
      return done(r);
    }
    Add(r.statistics, &total);
    last_failure = failed;
    // Tighten each failed atom once per round, by its worst pair's ratio of spreads.
    std::map<int, double> q_new;
    const boost::math::normal normal;
    for (const FailingPair& f : check.failing) {
      const Atom& atom = tightened.atoms[f.atom];
      const double q0 = problem_.atoms[f.atom].q;
      const double n = options_.statistical_runs;
      const double frac = std::clamp(f.successes / n, 0.5 / n, 1.0 - 0.5 / n);
      const double z_true = boost::math::quantile(normal, frac);
      const double ratio = z_true > 0.05 * q0 ? std::max(1.0, f.certified_z) / z_true : 2.0;
      const double q = std::max(1.1 * atom.q, q0 * ratio);
      // The spread along h is the spread along -h: the opposite face of the same predicate
      // (a box's other side on that axis) gets the same q, else it fails in the next round.
      for (int b = 0; b < static_cast<int>(problem_.atoms.size()); ++b) {
        const Atom& other = problem_.atoms[b];
        if (b != f.atom && (other.predicate != problem_.atoms[f.atom].predicate ||
                            (other.h + problem_.atoms[f.atom].h).norm() > 1e-12 * other.h.norm()))
          continue;
        q_new[b] = std::max(q_new[b], std::max(q, 1.1 * tightened.atoms[b].q));
      }
    }
    for (const auto& [a, q] : q_new) {
      Atom& atom = tightened.atoms[a];
      atom.q = std::min(q, 37.0);  // eps stays above 1e-300
      atom.eps = boost::math::cdf(boost::math::complement(normal, atom.q));
      eps_of[a] = atom.eps;
    }
  }
}

}  // namespace idprtl

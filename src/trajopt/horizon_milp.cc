// The whole-horizon MILP of the convex stage (issue 27 item 4; trajopt.h, SolveHorizon): the
// problem's formula, time bounds included, unrolled over the positions of one plan shape
// (timed_unrolling.h) and solved with the convex stage's LP rows (dynamics, bounds, loop
// closure, back-offs) plus binaries over its (literal, position) rows.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <vector>

#include "trajopt/convex_stage_impl.h"
#include "trajopt/sparse_milp.h"
#include "trajopt/timed_unrolling.h"

namespace idprtl {

namespace {
// The enforced rows' tightening of the second try (relative to 1 + M; timed_unrolling.h).
constexpr double kTighten = 1e-6;
}  // namespace

ConvexStage::Result ConvexStage::SolveHorizon(int steps, std::optional<int> loop, const Options& options,
                                              const std::atomic<bool>* stop) {
  std::string why;
  if (!options.IsValid(&why)) throw std::invalid_argument("ConvexStage::Options: " + why);
  if (steps < 1) throw std::invalid_argument("SolveHorizon: steps must be at least 1");
  if (loop && (*loop < 0 || *loop >= steps))
    throw std::invalid_argument("SolveHorizon: loop " + std::to_string(*loop) + " out of range");
  Impl& im = *impl_;
  im.options = options;
  im.dynamics_slack.resize(0);
  if (options.horizon_relaxation > 0) {
    im.options.margin = -options.horizon_relaxation;  // loosened rows
    // The verifier closes a loop within loop_tolerance of max(|m_i|, width_i) per state
    // (verify.h): twice that of the largest bound or the width, on every dynamics row. Without
    // finite bounds on every state there is no such room, and no proof.
    const StateBounds& sb = im.problem.state_bounds;
    im.dynamics_slack.resize(im.n);
    for (int i = 0; i < im.n; ++i) {
      if (!std::isfinite(sb.lower(i)) || !std::isfinite(sb.upper(i))) {
        Result unbounded;
        unbounded.status = Status::kFailed;
        unbounded.message = "state " + std::to_string(i) +
                            " has no finite bounds: no room for the verifier's loop-closure tolerance, no proof";
        return unbounded;
      }
      const double scale = std::max({std::abs(sb.lower(i)), std::abs(sb.upper(i)), sb.upper(i) - sb.lower(i)});
      im.dynamics_slack(i) = 2.0 * VerifyOptions{}.loop_tolerance * scale;
    }
  }
  im.stop = stop;
  im.start = Clock::now();
  im.path = AbstractPath{};
  im.path.required.assign(1, {});
  im.path.loop = loop ? std::optional<int>(0) : std::nullopt;
  im.lp_solves = 0;
  im.milp_solves = 0;
  im.references.clear();
  im.floor_round = false;
  im.cells.assign(1, {});  // one cell with no required literals: the formula is the MILP's
  Layout L;
  L.H = steps;
  L.loop = loop;
  L.cell_of.assign(loop ? steps : steps + 1, 0);

  Result res;
  auto done = [&](Status s, std::string message) {
    res.status = s;
    res.message = std::move(message);
    im.Tally(&res);
    return res;
  };
  const std::optional<internal::PositionDag> dag =
      internal::UnrollOverPositions(im.problem.formula, L.positions(), loop);
  if (!dag) return done(Status::kFailed, "the formula unrolled over " + std::to_string(L.positions()) + " positions is too large");
  const int leaves = dag->Leaves();
  if (leaves > options.max_binaries)
    return done(Status::kFailed, "the horizon MILP would have " + std::to_string(leaves) + " binaries (max_binaries " +
                                     std::to_string(options.max_binaries) + ")");
  if (dag->root == 1) return done(Status::kInfeasible, "the formula is false on every plan of this shape");
  const std::string shape = std::to_string(steps) + " steps" + (loop ? ", loop from " + std::to_string(*loop) : ", no loop");
  // A repair (Options::horizon_reference): the reference's means at the positions it keeps.
  const bool repair = options.horizon_reference != nullptr;
  std::vector<Eigen::VectorXd> kept_means;
  if (repair) {
    const std::vector<Belief> b = SimulatePlan(im.problem, options.horizon_reference->inputs);
    const int keep = std::min({options.horizon_keep_until, static_cast<int>(b.size()), L.positions()});
    for (int k = 0; k < keep; ++k) kept_means.push_back(b[k].mean);
  }
  try {
    const int rounds = im.constant_noise ? 1 : options.noise_rounds;
    for (int round = 0; round < rounds; ++round) {  // (the floor round does not count)
      res.noise_rounds = round + 1;
      bool converged = true;
      const Impl::Backoffs backoffs = im.Sigmas(L, &converged);
      const Impl::Picks none(L.positions());
      const SparseLp base = im.BuildLp(L, backoffs, none);
      // A MIP point within CBC's integrality tolerance can leave the exact rows of its literals
      // infeasible by a hair (the deterministic stlpy specs): then once more with the enforced
      // rows tightened.
      internal::SparseLpResult p;
      bool polished = false, retry_floor = false;
      for (const double tighten : {0.0, kTighten}) {
        SparseLp milp = base;
        std::vector<int> binaries, columns;
        auto row_of = [&](const Literal& l, int k) { return im.LiteralRowAt(k, l, backoffs.sigma[k]); };
        if (!internal::EncodePositionDag(*dag, row_of, &milp, &binaries, &columns, tighten))
          return done(Status::kFailed, "a literal of the formula is over an unbounded state (no big-M for the horizon MILP)");
        if (repair) im.KeepReferenceLiterals(*dag, columns, kept_means, backoffs, &milp);
        double limit = -1.0;  // the time left (milp_time_limit does not apply)
        const internal::SparseMilpResult r = im.RunMilp(milp, binaries, &limit);
        if (r.status == internal::SparseMilpStatus::kTimeLimit) throw TimeUp{};
        if (r.status == internal::SparseMilpStatus::kInfeasible && tighten > 0)
          return done(Status::kFailed, "the horizon MILP with tightened rows is infeasible (numerics)");
        if (r.status == internal::SparseMilpStatus::kInfeasible && !im.constant_noise && im.references.empty() &&
            !im.floor_round && options.noise_floor_first && im.HasFloor()) {
          // As Solve: the first round's covariances (along the initial mean held still) exclude
          // it; one round from the proven noise floor's, which are below every plan's (mlo).
          im.floor_round = true;
          retry_floor = true;
          break;
        }
        if (r.status == internal::SparseMilpStatus::kInfeasible) {
          const std::string m = "the horizon MILP (" + std::to_string(binaries.size()) + " binaries, " + shape + ") is infeasible";
          // Exact only where the back-offs do not depend on the means.
          if (repair)
            return done(Status::kFailed, m + " where it keeps the reference's literals before position " +
                                             std::to_string(kept_means.size()));
          return done(im.constant_noise ? Status::kInfeasible : Status::kFailed,
                      im.constant_noise ? m : m + " at the covariances of round " + std::to_string(round + 1));
        }
        if (r.status != internal::SparseMilpStatus::kFeasible)
          return done(Status::kFailed, "the MIP solver failed on the horizon MILP (" + std::to_string(binaries.size()) + " binaries)");
        // Polish: the LP of the literals the MIP enforced (exact rows, no big-M).
        SparseLp polish = base;
        for (const auto& [lit, k] : internal::EnforcedLeaves(*dag, columns, r.x))
          im.AddLiteralRow(&polish, k, lit, backoffs.sigma[k]);
        p = im.RunLp(polish);
        if (p.status == SparseLpStatus::kOptimal) {
          polished = true;
          break;
        }
      }
      if (retry_floor) {
        --round;
        continue;
      }
      if (!polished) return done(Status::kFailed, "the LP of the horizon MILP's literals is infeasible (numerics)");
      Plan plan = im.MakePlan(L, p.x);
      plan.cells.clear();  // no abstract path
      VerifyResult v = VerifyPlan(im.problem, plan);
      if (v.valid) {
        res.plan = std::move(plan);
        res.verification = std::move(v);
        return done(Status::kFeasible, "horizon MILP plan of " + shape + " verified: " + res.verification->message);
      }
      res.message = v.message;
      im.references.push_back(im.MeansOf(L, p.x));
    }
    return done(Status::kFailed, "the horizon MILP's plan fails verification after " + std::to_string(res.noise_rounds) +
                                     " covariance round" + (res.noise_rounds == 1 ? "" : "s") + ": " + res.message);
  } catch (const TimeUp&) {
    return done(Status::kTimeout, "time budget of the horizon MILP ran out (" + shape + ")");
  }
}

}  // namespace idprtl

// The convex trajectory stage (include/idprtl/trajopt.h): abstract path -> durations -> LP
// over inputs and means -> plan -> VerifyPlan. The LP machinery is in convex_stage_impl.h; here
// the duration search over it (SolveWithDurations, Solve).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "idprtl/belief.h"
#include "idprtl/emptiness.h"
#include "idprtl/trajopt.h"
#include "trajopt/chance_covariances.h"
#include "trajopt/convex_stage_impl.h"
#include "trajopt/sparse_lp.h"

namespace idprtl {

const char* ToString(ConvexStage::Status status) {
  switch (status) {
    case ConvexStage::Status::kFeasible: return "feasible";
    case ConvexStage::Status::kInfeasible: return "infeasible";
    case ConvexStage::Status::kFailed: return "failed";
    case ConvexStage::Status::kTimeout: return "timeout";
  }
  return "failed";
}

bool ConvexStage::Options::IsValid(std::string* error) const {
  if (max_steps_per_cell < 1) return *error = "max_steps_per_cell must be at least 1", false;
  if (noise_rounds < 1) return *error = "noise_rounds must be at least 1", false;
  if (max_laps < 1) return *error = "max_laps must be at least 1", false;
  if (!(lap_tolerance > 0)) return *error = "lap_tolerance must be positive", false;
  if (max_disjuncts < 1) return *error = "max_disjuncts must be at least 1", false;
  if (max_binaries < 0) return *error = "max_binaries must be non-negative", false;
  if (!(milp_time_limit > 0)) return *error = "milp_time_limit must be positive", false;
  if (!(margin >= 0)) return *error = "margin must be non-negative", false;
  if (!(time_budget > 0)) return *error = "time_budget must be positive", false;
  if (window_after_positions < 0) return *error = "window_after_positions must be non-negative", false;
  if (horizon_keep_until < 0) return *error = "horizon_keep_until must be non-negative", false;
  if (!(horizon_relaxation >= 0)) return *error = "horizon_relaxation must be non-negative", false;
  return true;
}

ConvexStage::ConvexStage(const Problem& problem) : impl_(std::make_unique<Impl>(problem)) {}
ConvexStage::~ConvexStage() = default;

ConvexStage::Result ConvexStage::SolveWithDurations(const AbstractPath& path, const std::vector<int>& durations,
                                                    const Options& options, const std::atomic<bool>* stop) {
  Impl& im = *impl_;
  im.Prepare(path, options, stop);
  if (static_cast<int>(durations.size()) != path.size())
    throw std::invalid_argument("durations: one entry per cell needed");
  for (int d : durations)
    if (d < 1) throw std::invalid_argument("durations: every entry must be at least 1");
  Result res;
  res.durations = durations;
  const int K = path.size() - 1;
  try {
    const Layout L = MakeLayout(durations, path.size(), path.loop.has_value(), path.loop.value_or(0));
    Impl::ProbeOut out;
    for (int round = 0; round < (im.constant_noise ? 1 : options.noise_rounds); ++round) {
      bool converged = true;
      out = im.ProbeLayout(L, &converged);
      res.noise_rounds = round + 1;
      if (out.status != Impl::ProbeStatus::kFeasible) break;
      Plan plan = im.MakePlan(L, out.x);
      VerifyResult v = VerifyPlan(im.problem, plan);
      if (v.valid) {
        res.status = Status::kFeasible;
        res.message = "plan of " + std::to_string(plan.steps()) + " steps verified: " + v.message;
        res.plan = std::move(plan);
        res.verification = std::move(v);
        break;
      }
      res.status = Status::kFailed;
      res.message = "the LP plan fails verification: " + v.message;
      im.references.push_back(im.MeansOf(L, out.x));
    }
    if (out.status != Impl::ProbeStatus::kFeasible) {
      res.status = out.status == Impl::ProbeStatus::kRelaxedInfeasible ? Status::kInfeasible : Status::kFailed;
      res.message = out.why;
      if (out.status == Impl::ProbeStatus::kRelaxedInfeasible) {
        // The least prefix 0..j whose relaxation is infeasible (prefix feasibility is monotone).
        auto prefix_infeasible = [&](int j) {
          std::vector<int> d(durations.begin(), durations.begin() + j + 1);
          const Layout P = MakeLayout(d, j + 1, false, 0);
          bool conv = true;
          const Impl::Backoffs backoffs = im.Sigmas(P, &conv);
          Impl::Picks none(P.positions());
          for (int k = 0; k < P.positions(); ++k) none[k].assign(im.cells[P.cell_of[k]].items.size(), -1);
          bool milp = false;
          for (int c : P.cell_of) milp = milp || im.cells[c].milp || im.cells[c].milp_fallback;
          if (milp) return im.Probe(P, backoffs).status == Impl::ProbeStatus::kRelaxedInfeasible;
          return im.RunLp(im.BuildLp(P, backoffs, none)).status != SparseLpStatus::kOptimal;
        };
        int lo = 0, hi = K;  // find least j with prefix_infeasible(j)
        if (!prefix_infeasible(K)) {
          res.failed_cell = K;
          res.only_loop_failed = path.loop.has_value();
          res.message = "every cell is reached, but the loop cannot be closed (the LP with m[H] = m[l] is infeasible)";
        } else {
          while (lo < hi) {
            const int mid = (lo + hi) / 2;
            if (prefix_infeasible(mid)) hi = mid;
            else lo = mid + 1;
          }
          res.failed_cell = lo;
          res.message = "cell " + std::to_string(lo) + " cannot be reached with these durations (the LP over cells 0.." +
                        std::to_string(lo) + " is infeasible" + (out.why.find("MILP") != std::string::npos ? ", or its MILP" : "") + ")";
        }
      }
    }
  } catch (const TimeUp&) {
    res.status = Status::kTimeout;
    res.message = "time budget reached";
  }
  im.Tally(&res);
  return res;
}

ConvexStage::Result ConvexStage::Solve(const AbstractPath& path, const Options& options,
                                       const std::atomic<bool>* stop) {
  Impl& im = *impl_;
  im.Prepare(path, options, stop);
  Result res;
  const int K = path.size() - 1;
  const bool loop = path.loop.has_value();
  std::vector<int> d(path.size(), 1);
  auto finish = [&](Status status, std::string message) {
    res.status = status;
    res.message = std::move(message);
    res.durations = d;
    im.Tally(&res);
    return res;
  };
  // State-dependent noise: when the first round (covariances along the initial mean held
  // still) finds no LP, one more round starts from the covariances of the proven noise floor.
  auto floor_next = [&]() {
    if (im.constant_noise || !im.references.empty() || im.floor_round || !options.noise_floor_first ||
        !im.HasFloor())
      return false;
    im.floor_round = true;
    return true;
  };
  try {
    for (int round = 0; round < (im.constant_noise ? 1 : options.noise_rounds); ++round) {
      res.noise_rounds = round + 1;
      std::fill(d.begin(), d.end(), 1);
      bool next_round = false;
      Impl::ProbeOut best;
      Layout final_layout;
      // Long horizons (constant noise): the last accepted probe's solution, over cur_layout.
      // A probe then optimizes only a window at the end (WindowProbe), the cells before it fixed
      // to cur_x; where the window finds no duration, the whole prefix is probed as before.
      Layout cur_layout;
      Eigen::VectorXd cur_x;
      bool have_cur = false;
      // The first position of the window for probes that change cells >= `last_free` (first
      // position of cell `cell`: start(cell)); -1: no window. The window starts kWindowCells
      // cells before, earlier while it has fewer than kWindowMinPositions fixed-duration
      // positions, and is used once the positions before last_free are more than window_after_positions.
      auto window_start = [&](int last_free) {
        if (!im.constant_noise || !have_cur || last_free < 1 || options.window_after_positions <= 0) return -1;
        std::vector<int> start(last_free + 1, 0);
        for (int c = 1; c <= last_free; ++c) start[c] = start[c - 1] + d[c - 1];
        if (start[last_free] <= options.window_after_positions) return -1;
        int cs = std::max(0, last_free - kWindowCells + 1);
        while (cs > 0 && start[last_free] - start[cs] < kWindowMinPositions) --cs;
        return cs > 0 ? start[cs] : -1;
      };
      // Cells 1..K in turn: the least positions of cell j-1 before cell j is reached.
      for (int j = 1; j <= K; ++j) {
        auto probe = [&](int t) {
          std::vector<int> dd(d.begin(), d.begin() + j + 1);
          dd[j - 1] = t;
          dd[j] = 1;
          bool conv = true;
          return im.ProbeLayout(MakeLayout(dd, j + 1, false, 0), &conv);
        };
        bool relaxed_only = true;
        int t = -1;
        if (const int s = window_start(j - 1); s > 0) {
          auto window = [&](int t) {
            std::vector<int> dd(d.begin(), d.begin() + j + 1);
            dd[j - 1] = t;
            dd[j] = 1;
            return im.WindowProbe(MakeLayout(dd, j + 1, false, 0), s, cur_layout, cur_x);
          };
          im.pick_failure_limit = 0;
          bool unused = true;
          t = im.LeastFeasible(d[j - 1], options.max_steps_per_cell, window, &best, &unused);
        }
        const std::vector<int> d_before = d;
        for (const int limit : {kPickFailureLimit, 0}) {
          if (t >= 0) break;  // (the window found it)
          // First with the growth cut after a few disjunct failures in a row (a stretch that no
          // single disjunct fits is seldom cured by waiting longer, and the LPs grow with the
          // wait), so slower arrivals come sooner; then, if that was cut and failed, in full.
          im.pick_failure_limit = limit;
          im.growth_cut = false;
          d = d_before;
          relaxed_only = true;
          t = im.LeastFeasible(d[j - 1], options.max_steps_per_cell, probe, &best, &relaxed_only);
          for (int grow = 0; t < 0 && grow < 2 && best.status != Impl::ProbeStatus::kBadCell && j >= 2; ++grow) {
            // Arriving slower may help (e.g. braking before a small cell): earlier cells longer.
            for (int i = 0; i + 1 < j; ++i) d[i] *= 2;
            bool relaxed_again = true;
            t = im.LeastFeasible(d[j - 1], options.max_steps_per_cell, probe, &best, &relaxed_again);
            relaxed_only = relaxed_only && relaxed_again;
          }
          if (t >= 0 || !im.growth_cut) break;
        }
        im.pick_failure_limit = 0;
        if (t < 0 && best.status != Impl::ProbeStatus::kBadCell && floor_next()) {
          next_round = true;
          break;
        }
        if (t < 0) {
          res.failed_cell = best.status == Impl::ProbeStatus::kBadCell ? -1 : j;
          if (best.status == Impl::ProbeStatus::kBadCell) {
            for (int c = 0; c <= j; ++c)
              if (im.cells[c].unsatisfiable || im.cells[c].too_many_disjuncts) res.failed_cell = c;
            return finish(Status::kFailed, best.why);
          }
          return finish(relaxed_only ? Status::kInfeasible : Status::kFailed,
                        "cell " + std::to_string(j) + " is not reached within " +
                            std::to_string(options.max_steps_per_cell) + " positions of cell " + std::to_string(j - 1) +
                            " (" + best.why + ")");
        }
        d[j - 1] = t;
        {
          std::vector<int> dd(d.begin(), d.begin() + j + 1);
          dd[j] = 1;
          cur_layout = MakeLayout(dd, j + 1, false, 0);
          cur_x = best.x;
          have_cur = true;
        }
      }
      if (next_round) continue;
      if (!loop) {
        d[K] = 1;
        final_layout = MakeLayout(d, K + 1, false, 0);
        if (K == 0) {
          bool conv = true;
          best = im.ProbeLayout(final_layout, &conv);
          if (best.status != Impl::ProbeStatus::kFeasible) {
            res.failed_cell = 0;
            return finish(best.status == Impl::ProbeStatus::kRelaxedInfeasible ? Status::kInfeasible : Status::kFailed,
                          "the initial belief misses cell 0 (" + best.why + ")");
          }
        }
      } else {
        bool relaxed_only = true;
        // Position H is position l again, so the last position of cell K is one step before the
        // loop's first position, whose mean the prefix must reach: the closing grows cell K and,
        // as much, the cell before the loop (which moves where the loop starts).
        const int L = *path.loop;
        auto close = [&](int t) {
          std::vector<int> dd = d;
          dd[K] = t;
          if (L >= 1) dd[L - 1] = d[L - 1] + t - 1;
          bool conv = true;
          return im.ProbeLayout(MakeLayout(dd, K + 1, true, *path.loop), &conv);
        };
        int t = -1;
        // A window first (as for the cells above; it must hold cell L - 1, which grows too).
        if (const int s = L >= 1 ? window_start(std::min(L - 1, K)) : -1; s > 0) {
          auto window = [&](int t) {
            std::vector<int> dd = d;
            dd[K] = t;
            if (L >= 1) dd[L - 1] = d[L - 1] + t - 1;
            return im.WindowProbe(MakeLayout(dd, K + 1, true, *path.loop), s, cur_layout, cur_x);
          };
          im.pick_failure_limit = 0;
          bool unused = true;
          t = im.LeastFeasible(1, options.max_steps_per_cell, window, &best, &unused);
        }
        const std::vector<int> d_before = d;
        for (const int limit : {kPickFailureLimit, 0}) {  // as for the cells above
          if (t >= 0) break;
          im.pick_failure_limit = limit;
          im.growth_cut = false;
          d = d_before;
          relaxed_only = true;
          t = im.LeastFeasible(1, options.max_steps_per_cell, close, &best, &relaxed_only);
          // The least durations arrive as fast as the inputs allow; a loop needs its state (velocity
          // included) again at m[H], so slower arrivals are tried: earlier durations doubled, thrice.
          for (int grow = 0; t < 0 && grow < 3 && best.status != Impl::ProbeStatus::kBadCell; ++grow) {
            for (int i = 0; i < K; ++i) d[i] *= 2;
            bool relaxed_again = true;
            t = im.LeastFeasible(1, options.max_steps_per_cell, close, &best, &relaxed_again);
            relaxed_only = relaxed_only && relaxed_again;
          }
          if (t >= 0 || !im.growth_cut) break;
        }
        im.pick_failure_limit = 0;
        if (t < 0 && best.status != Impl::ProbeStatus::kBadCell && floor_next()) continue;
        if (t < 0) {
          res.failed_cell = K;
          res.only_loop_failed = best.status != Impl::ProbeStatus::kBadCell;
          return finish(relaxed_only ? Status::kInfeasible : Status::kFailed,
                        "every cell is reached but the loop is not closed within " +
                            std::to_string(options.max_steps_per_cell) + " positions of cell " + std::to_string(K) +
                            " (" + best.why + ")");
        }
        d[K] = t;
        if (L >= 1) d[L - 1] += t - 1;
        final_layout = MakeLayout(d, K + 1, true, *path.loop);
      }
      // The plan of an LP solution at final_layout; true (res holds it) if it verifies, else
      // res.message says why not.
      auto verified = [&](const Eigen::VectorXd& x) {
        Plan plan = im.MakePlan(final_layout, x);
        VerifyResult v = VerifyPlan(im.problem, plan);
        if (!v.valid) {
          res.message = v.message;
          return false;
        }
        res.plan = std::move(plan);
        res.verification = std::move(v);
        return true;
      };
      auto feasible = [&] {
        return finish(Status::kFeasible, "plan of " + std::to_string(res.plan->steps()) + " steps verified");
      };
      // Verify; a loop whose covariance does not settle is lengthened (twice at most).
      for (int lengthen = 0;; ++lengthen) {
        if (verified(best.x)) return feasible();
        if (!im.constant_noise) {
          // The same durations again with the back-offs along these means as well (positions
          // then line up, and the largest back-off over the rounds settles); then, if that
          // fails, the next round grows the durations anew.
          im.references.push_back(im.MeansOf(final_layout, best.x));
          for (int again = 1; again < options.noise_rounds; ++again) {
            bool conv = true;
            const Impl::ProbeOut out = im.ProbeLayout(final_layout, &conv);
            if (out.status != Impl::ProbeStatus::kFeasible) break;
            if (verified(out.x)) return feasible();
            im.references.push_back(im.MeansOf(final_layout, out.x));
          }
          break;  // next noise round
        }
        if (!loop || lengthen >= 2) {
          res.failed_cell = loop ? K : -1;
          res.only_loop_failed = loop;
          return finish(Status::kFailed, "the LP plan fails verification: " + res.message);
        }
        d[K] *= 2;
        final_layout = MakeLayout(d, K + 1, true, *path.loop);
        bool conv = true;
        best = im.ProbeLayout(final_layout, &conv);
        if (best.status != Impl::ProbeStatus::kFeasible) {
          res.failed_cell = K;
          res.only_loop_failed = true;
          return finish(Status::kFailed, "a longer loop is infeasible after a failed verification: " + res.message);
        }
      }
    }
    return finish(Status::kFailed, "state-dependent noise: no plan verified after " +
                                       std::to_string(options.noise_rounds) + " rounds (" + res.message + ")");
  } catch (const TimeUp&) {
    return finish(Status::kTimeout, "time budget reached");
  }
}

}  // namespace idprtl

// Closed-loop Monte Carlo execution of a plan (include/idprtl/simulate.h, docs/simulate.md):
// the options, the certified pairs, the controller, and the figures of a batch flown by the
// engine (simulate/engine.h). The report is in report.cc, the required literals in
// required_literals.cc.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <thread>
#include <tuple>

#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/error.h"
#include "idprtl/simulate.h"
#include "idprtl/verify.h"
#include "simulate/engine.h"
#include "simulate/truth_table.h"

namespace idprtl {
namespace {

using internal::Layout;
using internal::Shared;
using internal::Tally;
using internal::TruthTable;

// The root, then the top-level conjuncts of the formula: its And tree, descended through
// temporal conjunctions only (a box's faces stay together).
std::vector<int> Conjuncts(const Problem& pb) {
  std::vector<int> out{pb.formula.root()}, stack{pb.formula.root()};
  while (!stack.empty()) {
    const int c = stack.back();
    stack.pop_back();
    const FormulaNode& n = pb.formula.node(c);
    if (n.kind == NodeKind::kAnd && !pb.formula.IsPropositional(c)) {
      stack.push_back(n.right);
      stack.push_back(n.left);
    } else if (c != pb.formula.root()) {
      out.push_back(c);
    }
  }
  return out;
}

}  // namespace

bool SimulateOptions::IsValid(std::string* why) const {
  auto fail = [&](const std::string& s) {
    if (why) *why = s;
    return false;
  };
  if (runs < 1) return fail("runs: must be at least 1, got " + std::to_string(runs));
  if (laps && *laps < 1) return fail("laps: must be at least 1, got " + std::to_string(*laps));
  if (threads < 0)
    return fail("threads: must be 0 (all cores) or more, got " + std::to_string(threads));
  if (!(settle_tolerance > 0.0)) return fail("settle_tolerance: must be positive");
  if (max_default_laps < 1) return fail("max_default_laps: must be at least 1");
  if (state_weight && (!(*state_weight > 0.0) || !std::isfinite(*state_weight)))
    return fail("state_weight: must be positive and finite");
  if (input_weight && (!(*input_weight > 0.0) || !std::isfinite(*input_weight)))
    return fail("input_weight: must be positive and finite");
  if (sample_paths < 0) return fail("sample_paths: must be 0 or more");
  if (worst_positions < 0) return fail("worst_positions: must be 0 or more");
  return true;
}

Proportion Proportion::Wilson(long long successes, long long trials, double z) {
  Proportion p;
  p.successes = successes;
  p.trials = trials;
  if (trials <= 0) return p;
  const double nn = static_cast<double>(trials), ph = successes / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double center = (ph + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(ph * (1.0 - ph) / nn + z2 / (4.0 * nn * nn));
  p.low = std::max(0.0, center - half);
  p.high = std::min(1.0, center + half);
  return p;
}

SimulationResult Simulate(const Problem& pb, const Plan& plan, const SimulateOptions& opt,
                          const std::vector<std::vector<std::string>>& cells) {
  const auto t0 = std::chrono::steady_clock::now();
  std::string why;
  if (!opt.IsValid(&why)) {
    const auto colon = why.find(':');
    std::string key = why.substr(0, colon);
    std::replace(key.begin(), key.end(), '_', '-');  // the command line's spelling
    throw SpecError("simulate", "--" + key, why.substr(colon + 2));
  }
  CheckPlanFitsProblem(pb, plan, opt.plan_source);
  if (plan.loop_start && (*plan.loop_start < 0 || *plan.loop_start >= plan.steps()))
    throw SpecError(opt.plan_source, "plan.loop_start",
                    std::to_string(*plan.loop_start) + " is out of range (the plan has " +
                        std::to_string(plan.steps()) + " steps)");
  SimulationResult res;
  res.runs = opt.runs;
  res.seed = opt.seed;

  VerifyResult vr = VerifyPlan(pb, plan);
  res.nominal_valid = vr.valid;
  res.nominal_message = vr.message;

  std::vector<Belief> beliefs;
  try {
    beliefs = SimulatePlan(pb, plan.inputs);
  } catch (const SpecError& e) {
    throw SpecError(opt.plan_source, "plan",
                    std::string("the belief dynamics fail along the plan: ") + e.what());
  }
  Layout lay;
  std::vector<Belief> nominal_run = internal::NominalRun(pb, plan, beliefs, opt, &lay);
  if (pb.execution.closed_loop()) {
    // The certified pairs are those of the closed-loop chances: the witness is taken on
    // S + D (D along the executed positions, control.h), under execution.noise: expected on
    // S~ + D~ of the expected noise.
    const ChanceModel chance(pb);
    if (chance.expected_noise()) {
      try {
        const ExpectedNoiseCovariances e = ComputeExpectedNoiseCovariances(pb, nominal_run);
        for (size_t k = 0; k < nominal_run.size(); ++k) nominal_run[k].covariance = e.S[k] + e.D[k];
      } catch (const SpecError& e) {
        throw SpecError(opt.plan_source, "plan",
                        std::string("the expected-noise covariances fail along the plan: ") + e.what());
      }
    } else {
      const std::vector<Eigen::MatrixXd> D = chance.EstimateCovariances(nominal_run);
      for (size_t k = 0; k < nominal_run.size(); ++k)
        nominal_run[k].covariance = chance.Covariance(nominal_run[k].covariance, D[k]);
    }
  }
  res.laps = lay.laps;
  res.positions = lay.positions;
  res.loop_position = lay.loop_position;
  res.required =
      RequiredLiterals(pb, plan, cells, nominal_run, lay.loop_position, &res.required_source);
  // Every literal certified anywhere on the nominal run (S + D under closed_loop, as above).
  std::vector<RequiredLiteral> certified;
  {
    TruthTable table(pb, lay.positions);
    for (int pos = 0; pos < lay.positions; ++pos) {
      table.SetBelief(pb, pos, nominal_run[pos].mean, nominal_run[pos].covariance);
      for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a)
        for (bool negated : {false, true})
          if (table.at(pos, {a, negated})) certified.push_back({{a, negated}, pos});
    }
  }

  const int n = pb.system.n(), m = pb.system.m();
  Shared sh{pb,
            plan,
            opt,
            lay,
            beliefs,
            res.required,
            certified,
            Conjuncts(pb),
            Eigen::MatrixXd::Zero(m, n),
            internal::PsdSqrt(pb.system.disturbance),
            internal::PsdSqrt(pb.initial.covariance),
            false,
            &res.run_on_belief,
            &res.run_on_true,
            &res.sample_paths};
  if (opt.feedback) {
    // The spec's controller (execution block, control.h) unless weights are given here.
    const ExecutionSettings& ex = pb.execution;
    if (!opt.state_weight && !opt.input_weight) {
      if (ex.gain) {
        sh.gain = *ex.gain;
        sh.feedback = true;
        res.certified_controller = true;
        res.controller_note = std::string("the spec's controller (execution: lqr") +
                              (ex.given ? "" : ", default weights") + "), the one certified" +
                              (ex.expected_noise() ? " (chance: closed_loop, noise: expected)"
                               : ex.closed_loop() ? " (chance: closed_loop)" : " (chance: mlo)");
      } else {
        res.controller_note =
            "the spec's (A, B) has no stabilizing LQR for its weights: nominal inputs open loop";
      }
    } else {
      const Eigen::MatrixXd Q = opt.state_weight
                                    ? Eigen::MatrixXd(*opt.state_weight * Eigen::MatrixXd::Identity(n, n))
                                    : ex.state_weight;
      const Eigen::MatrixXd R = opt.input_weight
                                    ? Eigen::MatrixXd(*opt.input_weight * Eigen::MatrixXd::Identity(m, m))
                                    : ex.input_weight;
      std::optional<LqrController> lqr = SolveLqr(pb.system.A, pb.system.B, Q, R);
      if (lqr) {
        sh.gain = lqr->gain;
        sh.feedback = true;
        res.controller_note =
            "LQR with the command-line weights: a different controller than the one certified";
      } else {
        res.controller_note =
            "the command-line weights give no stabilizing LQR ((A, B) not stabilizable?): nominal "
            "inputs open loop, not the controller certified";
      }
    }
  } else {
    res.controller_note =
        "feedback off: nominal inputs applied open loop, not the controller certified";
  }
  if (!opt.saturate || opt.noise_at_nominal) {
    res.diagnostic_note = "diagnostic run, not the real execution:";
    if (!opt.saturate) res.diagnostic_note += " executed inputs not projected onto the input bounds;";
    if (opt.noise_at_nominal) res.diagnostic_note += " measurement noise and filter with W at the nominal mean;";
    res.diagnostic_note.pop_back();
  }
  res.gain = sh.gain;
  res.run_on_belief.assign(opt.runs, 0);
  res.run_on_true.assign(opt.runs, 0);
  res.sample_paths.resize(std::min(opt.sample_paths, opt.runs));

  const internal::Batch batch = internal::FlyBatch(sh);
  const int runs = batch.runs;
  res.threads = batch.threads;
  res.interrupted = batch.interrupted;
  res.runs_requested = opt.runs;
  res.runs = runs;
  if (res.interrupted)
    res.sample_paths.erase(std::remove_if(res.sample_paths.begin(), res.sample_paths.end(),
                                          [](const std::vector<Eigen::VectorXd>& p) { return p.empty(); }),
                           res.sample_paths.end());
  const Tally& total = batch.total;
  for (size_t i = 1; i < sh.nodes.size(); ++i)
    res.conjuncts.push_back({pb.NodeString(sh.nodes[i]),
                             Proportion::Wilson(total.conj_true[i], runs),
                             Proportion::Wilson(total.conj_belief[i], runs)});
  res.on_belief = Proportion::Wilson(total.belief_ok, runs);
  res.on_true = Proportion::Wilson(total.true_ok, runs);
  if (FirstLapToo(sh)) res.on_true_first_lap = Proportion::Wilson(total.true_ok_first_lap, runs);
  res.projected_inputs = Proportion::Wilson(total.projected, total.steps);
  res.left_state_bounds = Proportion::Wilson(total.left_bounds, runs);

  // Per literal and per position.
  std::vector<PositionFigures> all;
  std::map<Literal, LiteralFigures> per_literal;
  std::map<Literal, std::pair<long long, long long>> sums;  // (true, belief) successes
  for (size_t i = 0; i < res.required.size(); ++i) {
    const RequiredLiteral& r = res.required[i];
    PositionFigures f;
    f.literal = internal::LiteralName(pb, r.literal);
    f.position = r.position;
    std::tie(f.step, f.lap) = lay.StepOf(r.position);
    f.target = 1.0 - pb.atoms[r.literal.atom].eps;
    f.on_true = Proportion::Wilson(total.req_true[i], runs);
    f.on_belief = Proportion::Wilson(total.req_belief[i], runs);
    {
      const Atom& atom = pb.atoms[r.literal.atom];
      const Belief& b = nominal_run[r.position];
      const double hm = atom.h.dot(b.mean);
      const double sd = std::sqrt(std::max(0.0, atom.h.dot(b.covariance * atom.h)));
      const double margin = r.literal.negated ? hm - atom.a : atom.a - hm;
      f.certified_z = sd > 0.0 ? margin / sd : (margin > 0.0 ? 1e300 : -1e300);
    }
    LiteralFigures& lf = per_literal[r.literal];
    lf.name = f.literal;
    lf.target = f.target;
    ++lf.positions;
    if (lf.worst_position < 0 || f.on_true.fraction() < lf.worst_fraction) {
      lf.worst_position = r.position;
      lf.worst_fraction = f.on_true.fraction();
    }
    sums[r.literal].first += total.req_true[i];
    sums[r.literal].second += total.req_belief[i];
    all.push_back(std::move(f));
  }
  for (auto& [lit, lf] : per_literal) {
    const long long trials = static_cast<long long>(lf.positions) * runs;
    lf.on_true = Proportion::Wilson(sums[lit].first, trials);
    lf.on_belief = Proportion::Wilson(sums[lit].second, trials);
    res.literals.push_back(lf);
  }
  std::stable_sort(all.begin(), all.end(), [](const PositionFigures& a, const PositionFigures& b) {
    return a.on_true.successes < b.on_true.successes;
  });
  // The issue-12 figures of one (literal, position) pair: below 1 - eps - 3 SE (SE of the
  // target at runs runs), below 0.9.
  auto count_pair = [&](double fraction, double target, int* below_3se, int* below_090) {
    const double se = std::sqrt(target * (1.0 - target) / std::max(1, runs));
    if (fraction < target - 3.0 * se) ++*below_3se;
    if (fraction < 0.9) ++*below_090;
  };
  for (const PositionFigures& f : all) {
    count_pair(f.on_true.fraction(), f.target, &res.pairs_below_3se, &res.pairs_below_090);
    res.worst_pair_fraction = std::min(res.worst_pair_fraction, f.on_true.fraction());
  }
  if (static_cast<int>(all.size()) > opt.worst_positions) all.resize(opt.worst_positions);
  res.worst = std::move(all);
  res.certified_pairs = static_cast<int>(certified.size());
  for (size_t i = 0; i < certified.size(); ++i) {
    const RequiredLiteral& c = certified[i];
    const double fraction = static_cast<double>(total.cert_true[i]) / std::max(1, runs);
    count_pair(fraction, 1.0 - pb.atoms[c.literal.atom].eps, &res.certified_below_3se, &res.certified_below_090);
    if (fraction < res.certified_worst_fraction || res.certified_worst_position < 0) {
      res.certified_worst_fraction = fraction;
      res.certified_worst_literal = internal::LiteralName(pb, c.literal);
      res.certified_worst_position = c.position;
    }
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace idprtl

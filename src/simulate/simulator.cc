// Closed-loop Monte Carlo execution of a plan (include/idprtl/simulate.h, docs/simulate.md).
//
// The executed run has the positions of the verifier's run with `laps` laps: 0..l-1, then
// laps of l..H-1 (without loop: 0..H). A run of P positions executes P - 1 inputs: the input
// at the last position only leads out of the run, whose last lap is the repeating loop.

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <iomanip>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>
#include <tuple>

#include "common/lp.h"
#include "idprtl/belief.h"
#include "idprtl/control.h"
#include "idprtl/error.h"
#include "idprtl/interrupt.h"
#include "idprtl/ltl.h"
#include "idprtl/simulate.h"
#include "idprtl/verify.h"

namespace idprtl {
namespace {

// ---------------------------------------------------------------------------------------------
// Random numbers: xoshiro256++ seeded by SplitMix64, Box-Muller normals. Written out so that a
// seed gives the same runs with every standard library.

std::uint64_t SplitMix64(std::uint64_t* state) {
  std::uint64_t z = (*state += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

class Rng {
 public:
  // The generator of run `index` of the batch `seed`.
  Rng(std::uint64_t seed, std::uint64_t index) {
    std::uint64_t st = seed;
    std::uint64_t mixed = SplitMix64(&st) ^ (index * 0xd1b54a32d192ed03ULL + 0x632be59bd9b4e019ULL);
    for (auto& s : s_) s = SplitMix64(&mixed);
  }
  std::uint64_t Next() {
    const std::uint64_t result = Rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }
  double Normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    const double u1 = 1.0 - static_cast<double>(Next() >> 11) * 0x1.0p-53;  // (0, 1]
    const double u2 = static_cast<double>(Next() >> 11) * 0x1.0p-53;
    const double r = std::sqrt(-2.0 * std::log(u1));
    const double theta = 2.0 * M_PI * u2;
    spare_ = r * std::sin(theta);
    has_spare_ = true;
    return r * std::cos(theta);
  }
  void Fill(Eigen::VectorXd* z) {
    for (Eigen::Index i = 0; i < z->size(); ++i) (*z)(i) = Normal();
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Square root L (L L' = M) of a symmetric positive semidefinite matrix, which may be singular:
// V diag(sqrt(max(lambda, 0))) from the eigendecomposition.
Eigen::MatrixXd PsdSqrt(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return M;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (M + M.transpose()));
  Eigen::VectorXd d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * d.asDiagonal();
}

std::string LiteralName(const Problem& pb, const Literal& l) {
  return (l.negated ? "!" : "") + pb.atoms[l.atom].name;
}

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
                               Layout* lay) {
  lay->H = plan.steps();
  lay->loop = plan.loop_start;
  std::vector<Belief> run;
  if (!plan.loop_start) {
    run = beliefs;
    lay->laps = 0;
    lay->positions = static_cast<int>(run.size());
    return run;
  }
  const int l = *plan.loop_start, H = lay->H;
  lay->period = H - l;
  BeliefDynamics dyn(pb);
  for (int k = 0; k < l; ++k) run.push_back(beliefs[k]);
  Eigen::MatrixXd P = beliefs[l].covariance, S, S2;
  for (int lap = 1;; ++lap) {
    S = P;
    for (int k = l; k < H; ++k) {
      run.push_back({beliefs[k].mean, S});
      const Eigen::VectorXd& next = k + 1 < H ? beliefs[k + 1].mean : beliefs[l].mean;
      dyn.CovarianceStep(S, next, &S2);
      S.swap(S2);
    }
    const double change = (S - P).norm() / std::max(P.norm(), 1e-300);
    const bool done = opt.laps ? lap >= *opt.laps
                               : (change < opt.settle_tolerance || lap >= opt.max_default_laps);
    if (done) {
      lay->laps = lap;
      break;
    }
    P = S;
  }
  lay->positions = static_cast<int>(run.size());
  lay->loop_position = l + (lay->laps - 1) * lay->period;
  return run;
}

// Robustness of a propositional node at a belief: a literal's margin, min over a conjunction,
// max over a disjunction (> 0 iff it holds).
double Robustness(const Problem& pb, int node, const Belief& b) {
  const FormulaNode& n = pb.formula.node(node);
  switch (n.kind) {
    case NodeKind::kTrue:
      return std::numeric_limits<double>::infinity();
    case NodeKind::kLiteral:
      return LiteralMargin(pb.atoms[n.literal.atom], n.literal.negated, b.mean, b.covariance);
    case NodeKind::kAnd:
      return std::min(Robustness(pb, n.left, b), Robustness(pb, n.right, b));
    case NodeKind::kOr:
      return std::max(Robustness(pb, n.left, b), Robustness(pb, n.right, b));
    default:
      return -std::numeric_limits<double>::infinity();
  }
}

// A witness of the formula on a lasso: the (literal, position) pairs a proof uses.
class Witness {
 public:
  Witness(const Problem& pb, const std::vector<Belief>& run, const LassoEvaluation& ev)
      : pb_(pb), run_(run), ev_(ev), P_(ev.length()) {
    seen_.assign(static_cast<size_t>(pb.formula.size()) * (P_ + 1), 0);
  }
  void Collect(int node, int pos) {
    if (pos >= P_) return;  // the sink: only the constant true can hold there
    char& s = seen_[static_cast<size_t>(node) * (P_ + 1) + pos];
    if (s) return;
    s = 1;
    const FormulaNode& n = pb_.formula.node(node);
    switch (n.kind) {
      case NodeKind::kTrue:
      case NodeKind::kFalse:
        return;
      case NodeKind::kLiteral:
        out_.push_back({n.literal, pos});
        return;
      case NodeKind::kAnd:
        Collect(n.left, pos);
        Collect(n.right, pos);
        return;
      case NodeKind::kOr: {
        const bool l = ev_.Holds(n.left, pos), r = ev_.Holds(n.right, pos);
        if (l && r && pb_.formula.IsPropositional(node)) {
          const Belief& b = run_[pos];
          Collect(Robustness(pb_, n.left, b) >= Robustness(pb_, n.right, b) ? n.left : n.right,
                  pos);
        } else {
          Collect(l ? n.left : n.right, pos);
        }
        return;
      }
      case NodeKind::kUntil:
      case NodeKind::kRelease:
        if (n.timed()) {
          // The window walked along the run (spec v1.2): U up to its witness, R up to its
          // release or the window's end (a loop repeats: two laps past the window's start).
          const long long last = std::min<long long>(n.hi, static_cast<long long>(n.lo) + 2LL * P_ + 2);
          int q = pos;
          for (long long j = 0; j <= last && q < P_; ++j, q = ev_.Next(q)) {
            if (n.kind == NodeKind::kUntil) {
              if (j >= n.lo && ev_.Holds(n.right, q)) {
                Collect(n.right, q);
                return;
              }
              Collect(n.left, q);
            } else {
              if (j >= n.lo) Collect(n.right, q);
              if (j < n.hi && ev_.Holds(n.left, q)) {
                Collect(n.left, q);
                return;
              }
            }
          }
          return;
        }
        {
          std::vector<char> visited(P_ + 1, 0);
          if (n.kind == NodeKind::kUntil) {
            for (int q = pos; q < P_ && !visited[q]; q = ev_.Next(q)) {
              visited[q] = 1;
              if (ev_.Holds(n.right, q)) {
                Collect(n.right, q);
                return;
              }
              Collect(n.left, q);
            }
            return;
          }
          for (int q = pos; q < P_ && !visited[q]; q = ev_.Next(q)) {
            visited[q] = 1;
            Collect(n.right, q);
            if (ev_.Holds(n.left, q)) {
              Collect(n.left, q);
              return;
            }
          }
          return;
        }
    }
  }
  std::vector<RequiredLiteral> Take() {
    std::sort(out_.begin(), out_.end(), [](const RequiredLiteral& a, const RequiredLiteral& b) {
      return std::tie(a.literal, a.position) < std::tie(b.literal, b.position);
    });
    return std::move(out_);
  }

 private:
  const Problem& pb_;
  const std::vector<Belief>& run_;
  const LassoEvaluation& ev_;
  int P_;
  std::vector<char> seen_;
  std::vector<RequiredLiteral> out_;
};

// Truth of every literal at every position: [pos * 2 * atoms + 2 * atom + negated].
class TruthTable {
 public:
  TruthTable(const Problem& pb, int positions)
      : lits_(2 * static_cast<int>(pb.atoms.size())), t_(lits_ * positions, 0) {
    // Box faces have h = +-e_i: their variance h'Sh is S(i, i).
    for (const Atom& a : pb.atoms) {
      Eigen::Index i = 0;
      const bool unit = a.h.cwiseAbs().maxCoeff(&i) == 1.0 && a.h.cwiseAbs().sum() == 1.0;
      axis_.push_back(unit ? static_cast<int>(i) : -1);
    }
  }
  char at(int pos, const Literal& l) const {
    return t_[pos * lits_ + 2 * l.atom + (l.negated ? 1 : 0)];
  }
  void SetBelief(const Problem& pb, int pos, const Eigen::VectorXd& m, const Eigen::MatrixXd& S) {
    for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a) {
      const Atom& atom = pb.atoms[a];
      const double hm = atom.h.dot(m);
      double var;
      if (axis_[a] >= 0) {
        var = S(axis_[a], axis_[a]);
      } else {
        Sh_.noalias() = S * atom.h;
        var = atom.h.dot(Sh_);
      }
      const double sd = std::sqrt(std::max(0.0, var));
      // As LiteralMargin: s (a - h'm) - q sd > 0.
      t_[pos * lits_ + 2 * a] = (atom.a - hm) - atom.q * sd > 0.0;
      t_[pos * lits_ + 2 * a + 1] = (hm - atom.a) - atom.q * sd > 0.0;
    }
  }
  // Deterministic atoms: the chance literal at zero covariance.
  void SetState(const Problem& pb, int pos, const Eigen::VectorXd& x) {
    for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a) {
      const double hx = pb.atoms[a].h.dot(x);
      t_[pos * lits_ + 2 * a] = pb.atoms[a].a - hx > 0.0;
      t_[pos * lits_ + 2 * a + 1] = hx - pb.atoms[a].a > 0.0;
    }
  }
  // Truth at position 0 of each node in `nodes` (the root first).
  void Evaluate(const Problem& pb, int positions, std::optional<int> loop,
                const std::vector<int>& nodes, std::vector<char>* holds) const {
    LassoEvaluation ev(pb.formula, positions, loop, LeafLevel::kLiterals, [&](int node, int pos) {
      return at(pos, pb.formula.node(node).literal) != 0;
    });
    holds->resize(nodes.size());
    for (size_t i = 0; i < nodes.size(); ++i) (*holds)[i] = ev.Holds(nodes[i], 0);
  }

 private:
  int lits_;
  std::vector<char> t_;
  std::vector<int> axis_;
  Eigen::VectorXd Sh_;
};

std::mutex g_lp_mutex;  // GLPK is not known to be thread-safe

// Admissible-input projection: clip to a box; L1-nearest point of a polytope by LP.
bool Project(const InputBounds& ib, Eigen::VectorXd* u) {
  if (ib.is_box) {
    const Eigen::VectorXd before = *u;
    *u = u->cwiseMax(ib.lower).cwiseMin(ib.upper);
    return (*u - before).cwiseAbs().maxCoeff() > 0.0;
  }
  if (ib.Contains(*u)) return false;
  // min sum t  s.t.  u' - t <= u,  -u' - t <= -u,  H u' <= c;  variables (u', t), t >= 0.
  const int m = static_cast<int>(u->size()), r = static_cast<int>(ib.H.rows());
  Eigen::VectorXd cost(2 * m);
  cost << Eigen::VectorXd::Zero(m), Eigen::VectorXd::Ones(m);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(2 * m + r, 2 * m);
  Eigen::VectorXd b(2 * m + r);
  const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(m, m);
  A.block(0, 0, m, m) = I;
  A.block(0, m, m, m) = -I;
  A.block(m, 0, m, m) = -I;
  A.block(m, m, m, m) = -I;
  A.block(2 * m, 0, r, m) = ib.H;
  b << *u, -*u, ib.c;
  const double inf = std::numeric_limits<double>::infinity();
  Eigen::VectorXd lower(2 * m), upper = Eigen::VectorXd::Constant(2 * m, inf);
  lower << Eigen::VectorXd::Constant(m, -inf), Eigen::VectorXd::Zero(m);
  internal::LpResult res;
  {
    std::lock_guard<std::mutex> lock(g_lp_mutex);
    res = internal::SolveLp(cost, A, b, lower, upper);
  }
  if (res.status == internal::LpStatus::kOptimal) *u = res.x.head(m);
  return true;
}

// What one worker accumulates; integers only, so that the sums do not depend on the split.
struct Tally {
  std::vector<long long> req_true, req_belief;
  std::vector<long long> cert_true;  // per certified pair (Shared::certified)
  std::vector<long long> conj_true, conj_belief;
  long long belief_ok = 0, true_ok = 0, projected = 0, steps = 0, left_bounds = 0;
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

// One worker: its own copy of the system (and so of the noise model) and its workspace.
class Executor {
 public:
  explicit Executor(const Shared& sh)
      : sh_(sh),
        sys_(sh.pb.system),
        truth_belief_(sh.pb, sh.lay.positions),
        truth_true_(sh.pb, sh.lay.positions) {
    tally_.req_true.assign(sh.required.size(), 0);
    tally_.req_belief.assign(sh.required.size(), 0);
    tally_.cert_true.assign(sh.certified.size(), 0);
    tally_.conj_true.assign(sh.nodes.size(), 0);
    tally_.conj_belief.assign(sh.nodes.size(), 0);
  }

  void Run(int index) {
    const Problem& pb = sh_.pb;
    const LinearSystem& s = sys_;
    const int n = s.n(), p = s.p(), P = sh_.lay.positions;
    Rng rng(sh_.opt.seed, static_cast<std::uint64_t>(index));
    zn_.resize(n);
    zp_.resize(p);
    rng.Fill(&zn_);
    x_ = pb.initial.mean + sh_.sqrt_S0 * zn_;
    m_ = pb.initial.mean;
    S_ = pb.initial.covariance;
    std::vector<Eigen::VectorXd>* path =
        index < static_cast<int>(sh_.paths->size()) ? &(*sh_.paths)[index] : nullptr;
    bool left = false;
    for (int pos = 0;; ++pos) {
      truth_true_.SetState(pb, pos, x_);
      truth_belief_.SetBelief(pb, pos, m_, S_);
      if (path) path->push_back(x_);
      if (!pb.state_bounds.Contains(m_)) left = true;
      if (pos + 1 == P) break;
      const int step = sh_.lay.StepOf(pos).first;
      u_ = sh_.plan.inputs[step];
      if (sh_.feedback) u_.noalias() += sh_.gain * (m_ - sh_.nominal[step].mean);
      if (sh_.opt.saturate) tally_.projected += Project(pb.input_bounds, &u_) ? 1 : 0;
      else tally_.projected += pb.input_bounds.Contains(u_) ? 0 : 1;
      // W at the nominal mean of the next position (diagnostic), else at the true state.
      const Eigen::VectorXd* nominal_next =
          sh_.opt.noise_at_nominal ? &sh_.nominal[sh_.lay.StepOf(pos + 1).first].mean : nullptr;
      ++tally_.steps;
      // True system.
      rng.Fill(&zn_);
      xn_.noalias() = s.A * x_;
      xn_.noalias() += s.B * u_;
      xn_.noalias() += sh_.sqrt_R * zn_;
      x_.swap(xn_);
      s.noise.Evaluate(nominal_next ? *nominal_next : x_, &W_true_);
      Eigen::LLT<Eigen::MatrixXd> wl(W_true_);
      if (wl.info() != Eigen::Success)
        throw SpecError(pb.source, "system.noise", "W is not positive definite at a true state");
      rng.Fill(&zp_);
      y_.noalias() = s.C * x_;
      y_.noalias() += wl.matrixL() * zp_;
      // Kalman filter: the planning equations with the received y, W at the prediction.
      mp_.noalias() = s.A * m_;
      mp_.noalias() += s.B * u_;
      tmp_.noalias() = s.A * S_;
      G_.noalias() = tmp_ * s.A.transpose();
      G_ += s.disturbance;
      s.noise.Evaluate(nominal_next ? *nominal_next : mp_, &W_filter_);
      CG_.noalias() = s.C * G_;
      innovation_ = W_filter_;
      innovation_.noalias() += CG_ * s.C.transpose();
      Eigen::LLT<Eigen::MatrixXd> llt(0.5 * (innovation_ + innovation_.transpose()));
      if (llt.info() != Eigen::Success)
        throw SpecError(pb.source, "system.noise",
                        "innovation covariance is not positive definite");
      M_ = llt.solve(CG_);  // p x n; the Kalman gain is M'
      r_.noalias() = y_ - s.C * mp_;
      m_ = mp_;
      m_.noalias() += M_.transpose() * r_;
      IKC_.noalias() = -M_.transpose() * s.C;
      IKC_.diagonal().array() += 1.0;
      tmp_.noalias() = IKC_ * G_;
      S_.noalias() = tmp_ * IKC_.transpose();
      tmp2_.noalias() = M_.transpose() * W_filter_;
      S_.noalias() += tmp2_ * M_;
      S_ = (0.5 * (S_ + S_.transpose())).eval();
    }
    truth_belief_.Evaluate(pb, P, sh_.lay.loop_position, sh_.nodes, &holds_belief_);
    truth_true_.Evaluate(pb, P, sh_.lay.loop_position, sh_.nodes, &holds_true_);
    for (size_t i = 0; i < sh_.nodes.size(); ++i) {
      tally_.conj_belief[i] += holds_belief_[i];
      tally_.conj_true[i] += holds_true_[i];
    }
    const bool ok_belief = holds_belief_[0], ok_true = holds_true_[0];
    (*sh_.run_belief)[index] = ok_belief;
    (*sh_.run_true)[index] = ok_true;
    tally_.belief_ok += ok_belief;
    tally_.true_ok += ok_true;
    tally_.left_bounds += left;
    for (size_t i = 0; i < sh_.required.size(); ++i) {
      const RequiredLiteral& r = sh_.required[i];
      tally_.req_true[i] += truth_true_.at(r.position, r.literal);
      tally_.req_belief[i] += truth_belief_.at(r.position, r.literal);
    }
    for (size_t i = 0; i < sh_.certified.size(); ++i)
      tally_.cert_true[i] += truth_true_.at(sh_.certified[i].position, sh_.certified[i].literal);
  }

  const Tally& tally() const { return tally_; }

 private:
  const Shared& sh_;
  LinearSystem sys_;
  TruthTable truth_belief_, truth_true_;
  std::vector<char> holds_belief_, holds_true_;
  Tally tally_;
  Eigen::VectorXd zn_, zp_, x_, xn_, m_, mp_, u_, y_, r_;
  Eigen::MatrixXd S_, G_, W_true_, W_filter_, CG_, innovation_, M_, IKC_, tmp_, tmp2_;
};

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

using Json = nlohmann::ordered_json;

Json ProportionJson(const Proportion& p) {
  return Json{{"successes", p.successes},
              {"trials", p.trials},
              {"fraction", p.fraction()},
              {"ci95", {p.low, p.high}}};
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

std::vector<RequiredLiteral> RequiredLiterals(const Problem& pb, const Plan& plan,
                                              const std::vector<std::vector<std::string>>& cells,
                                              const std::vector<Belief>& run,
                                              std::optional<int> loop_position,
                                              std::string* source) {
  const int P = static_cast<int>(run.size());
  std::vector<RequiredLiteral> out;
  TruthTable table(pb, P);
  for (int pos = 0; pos < P; ++pos) table.SetBelief(pb, pos, run[pos].mean, run[pos].covariance);
  LassoEvaluation ev(pb.formula, P, loop_position, LeafLevel::kLiterals, [&](int node, int pos) {
    return table.at(pos, pb.formula.node(node).literal) != 0;
  });
  auto sorted = [](std::vector<RequiredLiteral> v) {
    std::sort(v.begin(), v.end(), [](const RequiredLiteral& a, const RequiredLiteral& b) {
      return std::tie(a.literal, a.position) < std::tie(b.literal, b.position);
    });
    v.erase(std::unique(v.begin(), v.end(),
                        [](const RequiredLiteral& a, const RequiredLiteral& b) {
                          return a.literal == b.literal && a.position == b.position;
                        }),
            v.end());
    return v;
  };
  if (!cells.empty() && static_cast<int>(plan.cells.size()) == plan.steps() + 1) {
    // The plan's own certificate: at each position, what its discrete-path cell requires. A
    // cell names atoms' literals or propositional subformulas (the solver's `!line`, `pole1`,
    // `pole1 | pline`); a subformula gives its literals at that position as in a witness (both
    // sides of a conjunction, the more robust side of a disjunction that holds).
    std::map<std::string, Literal> by_name;
    for (int a = 0; a < static_cast<int>(pb.atoms.size()); ++a) {
      by_name[pb.atoms[a].name] = {a, false};
      by_name["!" + pb.atoms[a].name] = {a, true};
    }
    std::map<std::string, int> node_by_name;
    for (int node = 0; node < pb.formula.size(); ++node)
      if (pb.formula.IsPropositional(node)) node_by_name.emplace(pb.NodeString(node), node);
    Witness w(pb, run, ev);
    bool complete = true;
    Layout lay;
    lay.loop = plan.loop_start;
    lay.period = plan.loop_start ? plan.steps() - *plan.loop_start : 0;
    for (int pos = 0; pos < P && complete; ++pos) {
      const int cell = plan.cells[lay.StepOf(pos).first];
      if (cell < 0 || cell >= static_cast<int>(cells.size())) continue;
      for (const std::string& name : cells[cell]) {
        if (auto it = by_name.find(name); it != by_name.end()) {
          out.push_back({it->second, pos});
        } else if (auto nt = node_by_name.find(name); nt != node_by_name.end()) {
          if (!ev.Holds(nt->second, pos)) {
            complete = false;  // the run does not hold its cell here: no certificate to follow
            break;
          }
          w.Collect(nt->second, pos);
        }  // a name that is neither is skipped
      }
    }
    if (complete) {
      std::vector<RequiredLiteral> taken = w.Take();
      out.insert(out.end(), taken.begin(), taken.end());
      out = sorted(std::move(out));
      if (!out.empty()) {
        if (source) *source = "the literals of the plan's discrete-path cells";
        return out;
      }
    }
    out.clear();
  }
  if (!ev.Holds()) {
    // No witness: every formula literal wherever it holds on the nominal run.
    for (const Literal& l : pb.formula.LiteralsUnder(pb.formula.root()))
      for (int pos = 0; pos < P; ++pos)
        if (table.at(pos, l)) out.push_back({l, pos});
    if (source)
      *source = "the formula fails on the nominal run: every formula literal where it holds there";
    return out;
  }
  Witness w(pb, run, ev);
  w.Collect(pb.formula.root(), 0);
  if (source) *source = "a witness of the formula on the nominal MLO run";
  return w.Take();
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
  std::vector<Belief> nominal_run = NominalRun(pb, plan, beliefs, opt, &lay);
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
            PsdSqrt(pb.system.disturbance),
            PsdSqrt(pb.initial.covariance),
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

  int threads = opt.threads > 0
                    ? opt.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, opt.runs);
  res.threads = threads;
  std::vector<Executor> workers;
  workers.reserve(threads);
  for (int t = 0; t < threads; ++t) workers.emplace_back(sh);
  std::atomic<int> next{0}, done{0};
  std::atomic<bool> stop{false}, interrupted{false};
  std::mutex progress_mutex, error_mutex;
  std::exception_ptr error;
  int error_run = std::numeric_limits<int>::max();
  const int report_every = std::max(1, opt.runs / 100);
  constexpr int kChunk = 8;
  auto work = [&](int t) {
    // GLPK (the polytope projection) keeps an environment per thread: free it on the way out.
    struct LpCleanup {
      ~LpCleanup() { internal::ReleaseLpThreadResources(); }
    } cleanup;
    for (;;) {
      const int begin = next.fetch_add(kChunk);
      if (begin >= opt.runs || stop.load()) return;
      const int end = std::min(opt.runs, begin + kChunk);
      for (int i = begin; i < end; ++i) {
        if (StopRaised(opt.stop)) {  // between runs: every run counted is a whole one
          interrupted.store(true);
          stop.store(true);
          return;
        }
        try {
          workers[t].Run(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(error_mutex);
          if (i < error_run) error_run = i, error = std::current_exception();
          stop.store(true);
          return;
        }
        const int d = done.fetch_add(1) + 1;
        if (opt.progress && (d % report_every == 0 || d == opt.runs)) {
          std::lock_guard<std::mutex> lock(progress_mutex);
          opt.progress(d, opt.runs);
        }
      }
    }
  };
  if (threads == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }
  if (error) std::rethrow_exception(error);
  // Interrupted: the figures are over the runs that finished (which ones depends on the timing).
  const int runs = interrupted.load() ? done.load() : opt.runs;
  res.interrupted = interrupted.load();
  res.runs_requested = opt.runs;
  res.runs = runs;
  if (res.interrupted)
    res.sample_paths.erase(std::remove_if(res.sample_paths.begin(), res.sample_paths.end(),
                                          [](const std::vector<Eigen::VectorXd>& p) { return p.empty(); }),
                           res.sample_paths.end());

  // Sum the tallies (integers: the same whatever the split).
  Tally total;
  total.req_true.assign(res.required.size(), 0);
  total.req_belief.assign(res.required.size(), 0);
  total.cert_true.assign(certified.size(), 0);
  for (const Executor& w : workers) {
    const Tally& t = w.tally();
    total.belief_ok += t.belief_ok;
    total.true_ok += t.true_ok;
    total.projected += t.projected;
    total.steps += t.steps;
    total.left_bounds += t.left_bounds;
    for (size_t i = 0; i < res.required.size(); ++i) {
      total.req_true[i] += t.req_true[i];
      total.req_belief[i] += t.req_belief[i];
    }
    for (size_t i = 0; i < certified.size(); ++i) total.cert_true[i] += t.cert_true[i];
    total.conj_true.resize(sh.nodes.size(), 0);
    total.conj_belief.resize(sh.nodes.size(), 0);
    for (size_t i = 0; i < sh.nodes.size(); ++i) {
      total.conj_true[i] += t.conj_true[i];
      total.conj_belief[i] += t.conj_belief[i];
    }
  }
  for (size_t i = 1; i < sh.nodes.size(); ++i)
    res.conjuncts.push_back({pb.NodeString(sh.nodes[i]),
                             Proportion::Wilson(total.conj_true[i], runs),
                             Proportion::Wilson(total.conj_belief[i], runs)});
  res.on_belief = Proportion::Wilson(total.belief_ok, runs);
  res.on_true = Proportion::Wilson(total.true_ok, runs);
  res.projected_inputs = Proportion::Wilson(total.projected, total.steps);
  res.left_state_bounds = Proportion::Wilson(total.left_bounds, runs);

  // Per literal and per position.
  std::vector<PositionFigures> all;
  std::map<Literal, LiteralFigures> per_literal;
  std::map<Literal, std::pair<long long, long long>> sums;  // (true, belief) successes
  for (size_t i = 0; i < res.required.size(); ++i) {
    const RequiredLiteral& r = res.required[i];
    PositionFigures f;
    f.literal = LiteralName(pb, r.literal);
    f.position = r.position;
    std::tie(f.step, f.lap) = lay.StepOf(r.position);
    f.target = 1.0 - pb.atoms[r.literal.atom].eps;
    f.on_true = Proportion::Wilson(total.req_true[i], runs);
    f.on_belief = Proportion::Wilson(total.req_belief[i], runs);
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
      res.certified_worst_literal = LiteralName(pb, c.literal);
      res.certified_worst_position = c.position;
    }
  }
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

std::string SimulationResult::BriefReport() const {
  std::ostringstream os;
  os.setf(std::ios::fixed);
  os.precision(4);
  auto prop = [&](const Proportion& p) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(4);
    s << p.successes << "/" << p.trials << " = " << p.fraction() << " [" << p.low << ", " << p.high
      << "]";
    return s.str();
  };
  if (interrupted)
    os << "interrupted: the figures below are over the " << runs << " of " << runs_requested
       << " runs that finished\n";
  os << "simulated " << runs << " runs (seed " << seed << ", " << threads << " thread"
     << (threads == 1 ? "" : "s") << ", " << std::setprecision(2) << wall_seconds
     << " s): " << positions << " positions";
  os.precision(4);
  if (loop_position)
    os << ", " << laps << " laps of the loop, last lap from position " << *loop_position;
  os << "\n";
  os << "  nominal plan: " << nominal_message << "\n";
  if (!controller_note.empty()) os << "  controller: " << controller_note << "\n";
  if (!diagnostic_note.empty()) os << "  " << diagnostic_note << "\n";
  os << "  formula on the filter's beliefs (chance atoms):    " << prop(on_belief) << "\n";
  os << "  formula on the true states (deterministic atoms): " << prop(on_true) << "\n";
  for (const ConjunctFigures& c : conjuncts)
    os << "    conjunct " << c.formula << ": true states " << c.on_true.fraction() << ", beliefs "
       << c.on_belief.fraction() << "\n";
  os << "  inputs projected onto the admissible set: " << prop(projected_inputs) << "\n";
  if (left_state_bounds.successes)
    os << "  runs whose filtered mean left state_bounds: " << prop(left_state_bounds) << "\n";
  os << "  required literals (" << required_source << "), held on the true state / belief:\n";
  for (const LiteralFigures& l : literals)
    os << "    " << l.name << ": " << l.on_true.fraction() << " / " << l.on_belief.fraction()
       << " vs " << l.target << " over " << l.positions << " position"
       << (l.positions == 1 ? "" : "s") << ", worst " << l.worst_fraction << " at position "
       << l.worst_position << "\n";
  if (!required.empty())
    os << "  required pairs below 1 - eps - 3 SE on the true state: " << pairs_below_3se << "/"
       << required.size() << " = " << static_cast<double>(pairs_below_3se) / required.size()
       << ", below 0.9: " << pairs_below_090 << ", worst " << worst_pair_fraction << "\n";
  if (certified_pairs > 0)
    os << "  every certified pair (each literal wherever the plan's beliefs certify it), true state: "
       << certified_below_3se << "/" << certified_pairs << " = "
       << static_cast<double>(certified_below_3se) / certified_pairs << " below 1 - eps - 3 SE, below 0.9: "
       << certified_below_090 << ", worst " << certified_worst_fraction << " (" << certified_worst_literal
       << " at position " << certified_worst_position << ")\n";
  if (!worst.empty()) {
    os << "  worst positions (true state):\n";
    for (const PositionFigures& w : worst)
      os << "    " << w.literal << " at step " << w.step
         << (w.lap ? " lap " + std::to_string(w.lap) : std::string()) << ": "
         << w.on_true.fraction() << " vs " << w.target << " (belief " << w.on_belief.fraction()
         << ")\n";
  }
  return os.str();
}

std::string SimulationResult::ToJson(const Problem& pb, bool timing) const {
  Json j;
  j["format"] = "idprtl-simulation/1";
  j["spec"] = pb.name;
  j["runs"] = runs;
  j["runs_requested"] = runs_requested;
  j["interrupted"] = interrupted;
  j["seed"] = seed;
  j["positions"] = positions;
  j["laps"] = laps;
  j["loop_position"] = loop_position ? Json(*loop_position) : Json(nullptr);
  j["nominal"] = {{"valid", nominal_valid}, {"message", nominal_message}};
  Json g = Json::array();
  for (Eigen::Index i = 0; i < gain.rows(); ++i) {
    Json row = Json::array();
    for (Eigen::Index k = 0; k < gain.cols(); ++k) row.push_back(gain(i, k));
    g.push_back(row);
  }
  j["controller"] = {{"gain", g}, {"certified", certified_controller}, {"note", controller_note}};
  if (!diagnostic_note.empty()) j["diagnostic"] = diagnostic_note;
  j["satisfied"] = {{"belief", ProportionJson(on_belief)}, {"true_state", ProportionJson(on_true)}};
  Json conj = Json::array();
  for (const ConjunctFigures& c : conjuncts)
    conj.push_back({{"formula", c.formula},
                    {"true_state", ProportionJson(c.on_true)},
                    {"belief", ProportionJson(c.on_belief)}});
  j["conjuncts"] = conj;
  j["projected_inputs"] = ProportionJson(projected_inputs);
  j["left_state_bounds"] = ProportionJson(left_state_bounds);
  Json lits = Json::array();
  for (const LiteralFigures& l : literals)
    lits.push_back({{"literal", l.name},
                    {"target", l.target},
                    {"positions", l.positions},
                    {"true_state", ProportionJson(l.on_true)},
                    {"belief", ProportionJson(l.on_belief)},
                    {"worst_position", l.worst_position},
                    {"worst_fraction", l.worst_fraction}});
  j["required"] = {{"source", required_source},
                   {"pairs", required.size()},
                   {"pairs_below_3se", pairs_below_3se},
                   {"pairs_below_0.9", pairs_below_090},
                   {"worst_pair_fraction", worst_pair_fraction},
                   {"literals", lits}};
  j["certified"] = {{"pairs", certified_pairs},
                    {"pairs_below_3se", certified_below_3se},
                    {"pairs_below_0.9", certified_below_090},
                    {"worst_pair_fraction", certified_worst_fraction},
                    {"worst_literal", certified_worst_literal},
                    {"worst_position", certified_worst_position}};
  Json worst_j = Json::array();
  for (const PositionFigures& w : worst)
    worst_j.push_back({{"literal", w.literal},
                       {"position", w.position},
                       {"step", w.step},
                       {"lap", w.lap},
                       {"target", w.target},
                       {"true_state", ProportionJson(w.on_true)},
                       {"belief", ProportionJson(w.on_belief)}});
  j["worst_positions"] = worst_j;
  if (timing) {
    j["threads"] = threads;
    j["wall_seconds"] = wall_seconds;
  }
  return j.dump(2) + "\n";
}

}  // namespace idprtl

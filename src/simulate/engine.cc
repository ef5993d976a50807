// The simulate engine (engine.h): the layout of the executed run, the nominal run, the
// admissible-input projection, one run (Executor) and a batch of runs on worker threads.
//
// The executed run has the positions of the verifier's run with `laps` laps: 0..l-1, then
// laps of l..H-1 (without loop: 0..H). A run of P positions executes P - 1 inputs: the input
// at the last position only leads out of the run, whose last lap is the repeating loop.

#include "simulate/engine.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>

#include "common/lp.h"
#include "idprtl/error.h"
#include "idprtl/interrupt.h"
#include "abstraction/interval_expr.h"
#include "simulate/rng.h"
#include "simulate/truth_table.h"

namespace idprtl::internal {

Eigen::MatrixXd PsdSqrt(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return M;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (M + M.transpose()));
  Eigen::VectorXd d = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * d.asDiagonal();
}

std::string LiteralName(const Problem& pb, const Literal& l) {
  return (l.negated ? "!" : "") + pb.atoms[l.atom].name;
}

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

namespace {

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

}  // namespace

bool FirstLapToo(const Shared& sh) { return sh.opt.first_lap_too && sh.lay.loop && sh.lay.laps > 1; }

namespace {

// One worker: its own copy of the system (and so of the noise model) and its workspace. The
// filter's covariance algebra is done on N x N and P x P matrices of fixed size where the
// system has common sizes (MakeExecutor: about half of a flight's time went into dynamic-size
// 6 x 6 products on the closed-loop quadrotor), of dynamic size otherwise; the same formulas.
class ExecutorBase {
 public:
  virtual ~ExecutorBase() = default;
  virtual void Run(int index) = 0;
  virtual const Tally& tally() const = 0;
};

// The measurement noise's diagonal by the interval module's point evaluation (integer powers
// by multiplication, muParser's tree otherwise: the same values to rounding, tested in
// emptiness_noise_bound_test), each distinct expression once; muParser (NoiseModel::Evaluate)
// where an expression is outside that evaluator, and for the error message of a variance that
// is not positive and finite.
class DiagonalNoise {
 public:
  explicit DiagonalNoise(const LinearSystem& s) {
    if (!s.noise.state_dependent()) return;
    const std::vector<std::string>& texts = s.noise.expressions();
    std::vector<std::string> distinct;
    for (const std::string& t : texts) {
      const auto at = std::find(distinct.begin(), distinct.end(), t);
      entry_.push_back(static_cast<int>(at - distinct.begin()));
      if (at != distinct.end()) continue;
      distinct.push_back(t);
      auto e = IntervalExpression::Parse(t, s.state_names);
      if (!e) return;  // entry_ incomplete: not usable
      exprs_.push_back(std::move(*e));
    }
    values_.resize(exprs_.size());
    usable_ = true;
  }
  bool usable() const { return usable_; }
  // The diagonal of W at x (x: n contiguous doubles); false if some variance is not positive
  // and finite (the caller then asks NoiseModel::Evaluate, which throws the spec's error).
  template <typename Vec, typename Out>
  bool Evaluate(const Vec& x, Out* w) {
    const int n = static_cast<int>(x.size());
    for (size_t j = 0; j < exprs_.size(); ++j) exprs_[j].EvaluatePoints(x.data(), n, 1, &values_[j], &work_);
    for (size_t i = 0; i < entry_.size(); ++i) {
      const double v = values_[static_cast<size_t>(entry_[i])];
      if (!(std::isfinite(v) && v > 0.0)) return false;
      (*w)(static_cast<Eigen::Index>(i)) = v;
    }
    return true;
  }

 private:
  bool usable_ = false;
  std::vector<int> entry_;
  std::vector<IntervalExpression> exprs_;
  std::vector<double> values_, work_;
};

template <int N, int P>
class Executor final : public ExecutorBase {
  using MatNN = Eigen::Matrix<double, N, N>;
  using MatPN = Eigen::Matrix<double, P, N>;
  using MatNP = Eigen::Matrix<double, N, P>;
  using MatPP = Eigen::Matrix<double, P, P>;
  using MatNM = Eigen::Matrix<double, N, Eigen::Dynamic>;
  using VecN = Eigen::Matrix<double, N, 1>;
  using VecP = Eigen::Matrix<double, P, 1>;

 public:
  explicit Executor(const Shared& sh)
      : sh_(sh),
        sys_(sh.pb.system),
        truth_belief_(sh.pb, sh.lay.positions),
        truth_true_(sh.pb, sh.lay.positions),
        A_(sys_.A),
        B_(sys_.B),
        C_(sys_.C),
        R_(sys_.disturbance),
        sqrt_R_(sh.sqrt_R),
        noise_(sys_) {
    tally_.req_true.assign(sh.required.size(), 0);
    tally_.req_belief.assign(sh.required.size(), 0);
    tally_.cert_true.assign(sh.certified.size(), 0);
    tally_.conj_true.assign(sh.nodes.size(), 0);
    tally_.conj_belief.assign(sh.nodes.size(), 0);
    const int n = sys_.n(), p = sys_.p();
    zn_.resize(n), x_.resize(n), xn_.resize(n), m_.resize(n), mp_.resize(n);
    zp_.resize(p), y_.resize(p), r_.resize(p), w_true_.resize(p), w_filter_.resize(p);
    xd_.resize(n), md_.resize(n);
    if (!sys_.noise.state_dependent()) {
      // Constant W: its factor and its filter matrix once (the same doubles every step).
      W_const_ = sys_.noise.Evaluate(Eigen::VectorXd::Zero(n));
      const Eigen::LLT<Eigen::MatrixXd> factor(W_const_);
      if (factor.info() != Eigen::Success)
        throw SpecError(sh.pb.source, "system.noise", "W is not positive definite at a true state");
      L_const_ = factor.matrixL();
    }
  }

  void Run(int index) override {
    const Problem& pb = sh_.pb;
    const LinearSystem& s = sys_;
    const int positions = sh_.lay.positions;
    Rng rng(sh_.opt.seed, static_cast<std::uint64_t>(index));
    const bool beliefs = sh_.opt.belief_figures;
    const bool dependent = s.noise.state_dependent();
    rng.Fill(&zn_);
    x_ = pb.initial.mean + sh_.sqrt_S0 * zn_;
    m_ = pb.initial.mean;
    S_ = pb.initial.covariance;
    std::vector<Eigen::VectorXd>* path =
        index < static_cast<int>(sh_.paths->size()) ? &(*sh_.paths)[index] : nullptr;
    bool left = false;
    for (int pos = 0;; ++pos) {
      truth_true_.SetState(pb, pos, x_);
      if (beliefs) truth_belief_.SetBelief(pb, pos, m_, S_);
      if (path) path->push_back(x_);
      md_ = m_;
      if (!pb.state_bounds.Contains(md_)) left = true;
      if (pos + 1 == positions) break;
      const int step = sh_.lay.StepOf(pos).first;
      u_ = sh_.plan.inputs[step];
      if (sh_.feedback) u_.noalias() += sh_.gain * (md_ - sh_.nominal[step].mean);
      if (sh_.opt.saturate) tally_.projected += Project(pb.input_bounds, &u_) ? 1 : 0;
      else tally_.projected += pb.input_bounds.Contains(u_) ? 0 : 1;
      // W at the nominal mean of the next position (diagnostic), else at the true state.
      const Eigen::VectorXd* nominal_next =
          sh_.opt.noise_at_nominal ? &sh_.nominal[sh_.lay.StepOf(pos + 1).first].mean : nullptr;
      ++tally_.steps;
      // True system.
      rng.Fill(&zn_);
      xn_.noalias() = A_ * x_;
      xn_.noalias() += B_ * u_;
      xn_.noalias() += sqrt_R_ * zn_;
      x_.swap(xn_);
      rng.Fill(&zp_);
      y_.noalias() = C_ * x_;
      if (!dependent) {
        y_.noalias() += L_const_ * zp_;
      } else {
        // W is diagonal: its Cholesky factor is diag(sqrt w), the factor LLT computes.
        if (nominal_next) xd_ = *nominal_next;
        else xd_ = x_;
        DiagonalAt(xd_, &w_true_);
        y_.array() += w_true_.array().sqrt() * zp_.array();
      }
      // Kalman filter: the planning equations with the received y, W at the prediction.
      mp_.noalias() = A_ * m_;
      mp_.noalias() += B_ * u_;
      tmp_.noalias() = A_ * S_;
      G_.noalias() = tmp_ * A_.transpose();
      G_ += R_;
      if (!dependent) {
        W_filter_ = W_const_;
      } else {
        if (nominal_next) xd_ = *nominal_next;
        else xd_ = mp_;
        DiagonalAt(xd_, &w_filter_);
        W_filter_.setZero(w_filter_.size(), w_filter_.size());
        W_filter_.diagonal() = w_filter_;
      }
      CG_.noalias() = C_ * G_;
      innovation_ = W_filter_;
      innovation_.noalias() += CG_ * C_.transpose();
      sym_ = 0.5 * (innovation_ + innovation_.transpose());
      llt_.compute(sym_);
      if (llt_.info() != Eigen::Success)
        throw SpecError(pb.source, "system.noise",
                        "innovation covariance is not positive definite");
      M_ = llt_.solve(CG_);  // p x n; the Kalman gain is M'
      r_.noalias() = y_ - C_ * mp_;
      m_ = mp_;
      m_.noalias() += M_.transpose() * r_;
      IKC_.noalias() = -M_.transpose() * C_;
      IKC_.diagonal().array() += 1.0;
      tmp_.noalias() = IKC_ * G_;
      S_.noalias() = tmp_ * IKC_.transpose();
      tmp2_.noalias() = M_.transpose() * W_filter_;
      S_.noalias() += tmp2_ * M_;
      tmp_ = S_.transpose();
      S_ = 0.5 * (S_ + tmp_);
    }
    if (beliefs) truth_belief_.Evaluate(pb, positions, sh_.lay.loop_position, sh_.nodes, &holds_belief_);
    else holds_belief_.assign(sh_.nodes.size(), 0);
    truth_true_.Evaluate(pb, positions, sh_.lay.loop_position, sh_.nodes, &holds_true_);
    if (FirstLapToo(sh_)) {  // positions 0..l+period-1 are the run a one-lap batch flies
      truth_true_.Evaluate(pb, *sh_.lay.loop + sh_.lay.period, sh_.lay.loop, root_, &holds_first_lap_);
      tally_.true_ok_first_lap += holds_first_lap_[0];
    }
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
      if (beliefs) tally_.req_belief[i] += truth_belief_.at(r.position, r.literal);
    }
    for (size_t i = 0; i < sh_.certified.size(); ++i)
      tally_.cert_true[i] += truth_true_.at(sh_.certified[i].position, sh_.certified[i].literal);
  }

  const Tally& tally() const override { return tally_; }

 private:
  // The noise's diagonal at x; where it is not a positive finite variance (or the fast
  // evaluator does not cover the expressions) NoiseModel::Evaluate decides, and throws the
  // spec's error naming the expression and the state (so every value it returns is positive).
  void DiagonalAt(const Eigen::VectorXd& x, VecP* w) {
    if (noise_.usable() && noise_.Evaluate(x, w)) return;
    sys_.noise.Evaluate(x, &W_dynamic_);
    *w = W_dynamic_.diagonal();
  }

  const Shared& sh_;
  LinearSystem sys_;
  TruthTable truth_belief_, truth_true_;
  std::vector<char> holds_belief_, holds_true_, holds_first_lap_;
  const std::vector<int> root_{sh_.nodes.empty() ? 0 : sh_.nodes[0]};
  Tally tally_;
  const MatNN A_;
  const MatNM B_;
  const MatPN C_;
  const MatNN R_;
  const MatNN sqrt_R_;
  DiagonalNoise noise_;
  VecN zn_, x_, xn_, m_, mp_;
  VecP zp_, y_, r_, w_true_, w_filter_;
  Eigen::VectorXd u_, xd_, md_;
  Eigen::MatrixXd W_dynamic_, W_const_, L_const_;
  MatNN S_, G_, IKC_, tmp_;
  MatPN CG_, M_;
  MatNP tmp2_;
  MatPP W_filter_, innovation_, sym_;
  Eigen::LLT<MatPP> llt_;
};

// The worker for the system's sizes: fixed sizes for the common ones.
std::unique_ptr<ExecutorBase> MakeExecutor(const Shared& sh) {
  const int n = sh.pb.system.n(), p = sh.pb.system.p();
  if (n == 6 && p == 3) return std::make_unique<Executor<6, 3>>(sh);
  if (n == 4 && p == 2) return std::make_unique<Executor<4, 2>>(sh);
  if (n == 2 && p == 1) return std::make_unique<Executor<2, 1>>(sh);
  if (n == 2 && p == 2) return std::make_unique<Executor<2, 2>>(sh);
  return std::make_unique<Executor<Eigen::Dynamic, Eigen::Dynamic>>(sh);
}

}  // namespace

Batch FlyBatch(const Shared& sh) {
  const SimulateOptions& opt = sh.opt;
  Batch batch;
  int threads = opt.threads > 0
                    ? opt.threads
                    : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = std::min(threads, opt.runs);
  batch.threads = threads;
  std::vector<std::unique_ptr<ExecutorBase>> workers;
  workers.reserve(threads);
  for (int t = 0; t < threads; ++t) workers.push_back(MakeExecutor(sh));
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
      ~LpCleanup() { ReleaseLpThreadResources(); }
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
          workers[t]->Run(i);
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
  batch.interrupted = interrupted.load();
  batch.runs = batch.interrupted ? done.load() : opt.runs;
  Tally& total = batch.total;
  total.req_true.assign(sh.required.size(), 0);
  total.req_belief.assign(sh.required.size(), 0);
  total.cert_true.assign(sh.certified.size(), 0);
  total.conj_true.assign(sh.nodes.size(), 0);
  total.conj_belief.assign(sh.nodes.size(), 0);
  for (const auto& w : workers) {
    const Tally& t = w->tally();
    total.belief_ok += t.belief_ok;
    total.true_ok += t.true_ok;
    total.true_ok_first_lap += t.true_ok_first_lap;
    total.projected += t.projected;
    total.steps += t.steps;
    total.left_bounds += t.left_bounds;
    for (size_t i = 0; i < sh.required.size(); ++i) {
      total.req_true[i] += t.req_true[i];
      total.req_belief[i] += t.req_belief[i];
    }
    for (size_t i = 0; i < sh.certified.size(); ++i) total.cert_true[i] += t.cert_true[i];
    for (size_t i = 0; i < sh.nodes.size(); ++i) {
      total.conj_true[i] += t.conj_true[i];
      total.conj_belief[i] += t.conj_belief[i];
    }
  }
  return batch;
}

}  // namespace idprtl::internal

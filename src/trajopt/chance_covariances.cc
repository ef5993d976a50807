#include "trajopt/chance_covariances.h"

#include "idprtl/covariance_tests.h"

namespace idprtl::internal {
ChanceCovarianceRun VisitChanceCovariances(
    const BeliefDynamics& dynamics, const ChanceModel& model, const Belief& initial,
    const std::vector<Eigen::VectorXd>& means, std::optional<int> loop_start, int max_laps,
    double tolerance,
    const std::function<void(int, const Eigen::MatrixXd&, const Eigen::MatrixXd&)>& visit,
    const decltype(LapOptions::step)& chance_step) {
  ChanceCovarianceRun run;
  const int H = static_cast<int>(means.size()) - 1;
  const bool closed = model.closed_loop();
  const Eigen::Index n = initial.covariance.rows();
  Eigen::MatrixXd S = initial.covariance, next, D = Eigen::MatrixXd::Zero(n, n), C, next_D;
  // One step of S (and of D under closed_loop) to the mean of position k + 1.
  auto step = [&](int k) {
    if (chance_step) {
      chance_step(S, D, means[k + 1], &next, &next_D);
      S.swap(next);
      D.swap(next_D);
      return;
    }
    dynamics.CovarianceStep(S, means[k + 1], &next);
    if (closed) model.EstimateStep(D, S, next, &D);
    S.swap(next);
  };
  model.Covariance(S, D, &C);
  visit(0, C, D);
  for (int k = 0; k < H; ++k) {
    step(k);
    model.Covariance(S, D, &C);
    visit(loop_start && k + 1 == H ? *loop_start : k + 1, C, D);
  }
  if (!loop_start || H <= *loop_start) return run;
  const int l = *loop_start;
  Eigen::MatrixXd lap_S = S, lap_D = D;
  run.converged = false;
  for (int lap = 1; lap <= max_laps; ++lap) {
    for (int k = l; k < H; ++k) {
      step(k);
      model.Covariance(S, D, &C);
      visit(k + 1 == H ? l : k + 1, C, D);
    }
    run.laps = lap;
    const bool settled = ScaledChange(S, lap_S) <= tolerance &&
                         (!closed || ScaledChange(D, lap_D) <= tolerance ||
                          D.cwiseAbs().maxCoeff() <= 1e-300);
    lap_S = S;
    lap_D = D;
    if (settled) {
      run.converged = true;
      break;
    }
  }
  return run;
}

}  // namespace idprtl::internal

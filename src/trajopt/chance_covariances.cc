#include "trajopt/chance_covariances.h"

namespace idprtl::internal {

ChanceCovarianceRun VisitChanceCovariances(const BeliefDynamics& dynamics, const Belief& initial,
                                           const std::vector<Eigen::VectorXd>& means,
                                           std::optional<int> loop_start, int max_laps,
                                           double tolerance,
                                           const std::function<void(int, const Eigen::MatrixXd&)>& visit) {
  ChanceCovarianceRun run;
  const int H = static_cast<int>(means.size()) - 1;
  Eigen::MatrixXd S = initial.covariance, next;
  visit(0, S);
  for (int k = 0; k < H; ++k) {
    dynamics.CovarianceStep(S, means[k + 1], &next);
    S.swap(next);
    visit(loop_start && k + 1 == H ? *loop_start : k + 1, S);
  }
  if (!loop_start || H <= *loop_start) return run;
  const int l = *loop_start;
  Eigen::MatrixXd lap_start = S;
  run.converged = false;
  for (int lap = 1; lap <= max_laps; ++lap) {
    for (int k = l; k < H; ++k) {
      dynamics.CovarianceStep(S, means[k + 1], &next);
      S.swap(next);
      visit(k + 1 == H ? l : k + 1, S);
    }
    run.laps = lap;
    const double change = (S - lap_start).cwiseAbs().maxCoeff();
    const double scale = std::max(1e-300, lap_start.cwiseAbs().maxCoeff());
    lap_start = S;
    if (change <= tolerance * scale) {
      run.converged = true;
      break;
    }
  }
  return run;
}

}  // namespace idprtl::internal

// Builds the hand-made reference plans shipped in specs/plans/ for the quadrotor examples:
// minimum-norm steering between waypoints (rest to rest) and hovering, with the beliefs
// filled in by the library. Usage: make_reference_plans SPEC OUT.json [variant]
//   variant "both" (default): home -> high -> over pole1 (hover low, camera) -> along the
//     line to pole2 (hover) -> high -> home, then hover forever (loop of one step).
//   variant "skip_pole1": the same without pole1 (fails the _both formula).
//   variant "too_high": climbs above the workspace (fails the state bounds).
#include <cmath>
#include <iostream>

#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"

using Eigen::MatrixXd;
using Eigen::VectorXd;

namespace {

// Inputs u_0..u_{T-1} of least norm taking x0 to x1 in T steps.
std::vector<VectorXd> Steer(const MatrixXd& A, const MatrixXd& B, const VectorXd& x0,
                            const VectorXd& x1, int T) {
  const int n = A.rows(), m = B.cols();
  MatrixXd Ct(n, m * T);
  MatrixXd Ak = MatrixXd::Identity(n, n);
  for (int k = T - 1; k >= 0; --k) {  // column block k multiplies u_k: A^{T-1-k} B
    Ct.block(0, m * k, n, m) = Ak * B;
    Ak = A * Ak;
  }
  VectorXd d = x1 - Ak * x0;  // Ak = A^T now
  VectorXd u = Ct.transpose() * (Ct * Ct.transpose()).ldlt().solve(d);
  std::vector<VectorXd> out;
  for (int k = 0; k < T; ++k) out.push_back(u.segment(m * k, m));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: make_reference_plans SPEC OUT.json [both|skip_pole1|too_high]\n";
    return 2;
  }
  const std::string variant = argc > 3 ? argv[3] : "both";
  idprtl::Problem pb = idprtl::LoadSpec(argv[1]);
  const MatrixXd& A = pb.system.A;
  const MatrixXd& B = pb.system.B;
  auto state = [](double x, double y, double z) {
    VectorXd s = VectorXd::Zero(6);
    s << x, y, z, 0, 0, 0;
    return s;
  };
  std::vector<std::pair<VectorXd, int>> legs;  // waypoint, hover steps after arriving
  if (variant == "too_high") {
    legs = {{state(0.75, 0.75, 6.5), 0}};
  } else {
    legs.push_back({state(0.75, 0.75, 4.5), 0});
    if (variant != "skip_pole1") {
      legs.push_back({state(2.0, 5.0, 4.5), 0});
      legs.push_back({state(2.0, 5.0, 3.3), 25});  // camera: covariance drops, pole1 holds
    } else {
      legs.push_back({state(8.0, 5.0, 4.5), 0});
    }
    legs.push_back({state(8.0, 5.0, 3.3), 25});  // along the line to pole2
    legs.push_back({state(8.0, 5.0, 4.5), 0});
    legs.push_back({state(0.75, 0.75, 4.5), 0});
    legs.push_back({state(0.75, 0.75, 0.75), 10});
  }
  idprtl::Plan plan;
  VectorXd x = pb.initial.mean;
  for (const auto& [target, hover] : legs) {
    const double d = (target - x).head(3).norm();
    // Rest-to-rest minimum-energy profile: peak acceleration about 6 d / T^2 (T in seconds).
    int T = std::max(6, static_cast<int>(std::ceil(std::sqrt(6.0 * d / 0.8) / pb.system.dt)));
    for (const VectorXd& u : Steer(A, B, x, target, T)) {
      plan.inputs.push_back(u);
      x = A * x + B * u;
    }
    for (int k = 0; k < hover; ++k) {
      plan.inputs.push_back(VectorXd::Zero(3));
      x = A * x;
    }
  }
  plan.inputs.push_back(VectorXd::Zero(3));  // the hover loop: one step, repeated forever
  plan.loop_start = static_cast<int>(plan.inputs.size()) - 1;
  plan.beliefs = idprtl::SimulatePlan(pb, plan.inputs);
  idprtl::PlanFile pf;
  pf.spec = pb.name;
  pf.status = idprtl::PlanStatus::kFeasible;
  pf.reason = "hand-made reference plan (tests/tools/make_reference_plans.cc, variant " + variant + ")";
  pf.formula = pb.FormulaString();
  pf.plan = plan;
  idprtl::WritePlanFile(pf, argv[2]);
  idprtl::VerifyResult r = idprtl::VerifyPlan(pb, plan);
  std::cout << argv[2] << ": " << plan.steps() << " steps; " << r.message << "\n";
  return 0;
}

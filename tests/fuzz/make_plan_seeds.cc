// Writes the seed plan files of fuzz_plan for its fixed spec (plan_spec.yaml):
//   make_plan_seeds SPEC OUT_DIR
// A solved plan (the synthesizer, seed 0) and hand-made ones: a patrol a -> b -> a with a loop
// from step 0 and one with a prefix, the patrol without its loop, a hover in a (never reaches
// b), and files without a plan (infeasible, unknown). All carry the F, D, S~ and D~ that
// closed_loop under expected noise requires, so that mutations start from files that load.
#include <Eigen/Dense>
#include <cstdio>
#include <string>
#include <vector>

#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/synthesis.h"
#include "idprtl/verify.h"

namespace {

using idprtl::Plan;
using idprtl::PlanFile;

Plan FromMoves(const std::vector<std::pair<double, double>>& moves, std::optional<int> loop) {
  Plan p;
  for (auto [x, y] : moves) p.inputs.push_back(Eigen::Vector2d(x, y));
  p.loop_start = loop;
  return p;
}

void Write(const idprtl::Problem& pb, const std::string& dir, const std::string& name,
           std::optional<Plan> plan, idprtl::PlanStatus status, const std::string& reason) {
  PlanFile f;
  f.spec = pb.name;
  f.status = status;
  f.reason = reason;
  f.formula = pb.FormulaString();
  if (plan) {
    idprtl::AttachEstimates(pb, &*plan);
    const idprtl::VerifyResult r = idprtl::VerifyPlan(pb, *plan);
    std::printf("%s: %s\n", name.c_str(), r.message.c_str());
    f.plan = std::move(plan);
  }
  idprtl::WritePlanFile(f, dir + "/" + name + ".json");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_plan_seeds SPEC OUT_DIR\n");
    return 2;
  }
  const idprtl::Problem pb = idprtl::LoadSpec(argv[1]);
  const std::string dir = argv[2];
  using S = idprtl::PlanStatus;
  const std::vector<std::pair<double, double>> patrol = {
      {0.8, 0}, {0.8, 0}, {0.8, 0}, {0, 0}, {-0.8, 0}, {-0.8, 0}, {-0.8, 0}, {0, 0}};
  Write(pb, dir, "patrol_loop", FromMoves(patrol, 0), S::kFeasible, "");
  std::vector<std::pair<double, double>> prefixed = {{0, 0.5}, {0, -0.5}};
  prefixed.insert(prefixed.end(), patrol.begin(), patrol.end());
  Write(pb, dir, "patrol_prefix", FromMoves(prefixed, 2), S::kFeasible, "");
  Write(pb, dir, "patrol_no_loop", FromMoves(patrol, std::nullopt), S::kFeasible, "");
  Write(pb, dir, "hover", FromMoves({{0, 0}}, 0), S::kFeasible, "");
  Write(pb, dir, "infeasible", std::nullopt, S::kInfeasible, "no abstract path");
  Write(pb, dir, "unknown", std::nullopt, S::kUnknown, "time limit");

  idprtl::Synthesizer::Options opt = idprtl::Synthesizer::Options::FromProblem(pb);
  opt.seed = 0;
  opt.time_limit = 120;
  idprtl::Synthesizer synth(pb, opt);
  const idprtl::Synthesizer::Result r = synth.Solve();
  std::printf("solve: %s\n", r.BriefReport().c_str());
  if (r.plan) {
    Plan plan = *r.plan;
    std::printf("solved: %s\n", idprtl::VerifyPlan(pb, plan).message.c_str());
    idprtl::WritePlanFile(r.ToPlanFile(pb), dir + "/solved.json");
  }
  return 0;
}

// libFuzzer target: a plan file (JSON text) against a fixed spec (plan_spec.yaml: closed-loop
// chances under the expected noise, state-dependent noise, a patrol that needs a loop), through
// what `idprtl verify` does: ParsePlanFile, CheckPlanFitsProblem, VerifyPlan. Every input must
// end in a verdict (valid, or invalid with a message) or in one SpecError, the CLI's exit 2,
// whose message is one line naming the file. Any other exception (uncaught: an abort), crash,
// sanitizer report, out-of-memory or hang (libFuzzer's -timeout, 10 s in the scripts) is a bug.
// A second pass verifies the file's inputs with recomputed beliefs and estimates (SecondPass).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>

#include "idprtl/error.h"
#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"

namespace {

const idprtl::Problem* g_problem = nullptr;

[[noreturn]] void Bug(const std::string& what) {
  std::fprintf(stderr, "fuzz_plan: %s\n", what.c_str());
  std::abort();
}

}  // namespace

// The spec: IDPRTL_FUZZ_PLAN_SPEC in the environment, else the one in the source tree.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* env = std::getenv("IDPRTL_FUZZ_PLAN_SPEC");
  const std::string path = env && *env ? env : IDPRTL_FUZZ_PLAN_SPEC;
  static const idprtl::Problem problem = idprtl::LoadSpec(path);  // a bad spec: uncaught, abort
  if (!problem.execution.closed_loop()) Bug(path + " is not closed_loop");
  g_problem = &problem;
  return 0;
}

namespace {

const std::string kFile = "fuzz.json";

void CheckVerdict(const idprtl::VerifyResult& r) {
  if (r.message.empty()) Bug("a verdict without a message");
  if (r.valid != (r.violation.kind == idprtl::Violation::Kind::kNone))
    Bug("verdict and violation disagree: " + r.message);
}

void CheckError(const idprtl::SpecError& e) {
  const std::string what = e.what();
  if (what.rfind(kFile, 0) != 0) Bug("error does not name the file: " + what);
  if (what.find('\n') != std::string::npos) Bug("error of more than one line: " + what);
}

// The second pass: the plan's inputs and loop start as `solve` would write them, with the
// beliefs, F, D, S~ and D~ recomputed (AttachEstimates). Mutated inputs rarely come with a
// matching D, so without this pass the verifier would mostly see the seeds' own inputs. Such a
// plan must fit the problem (CheckPlanFitsProblem is the reader-side check of what
// AttachEstimates writes; it may refuse non-finite beliefs) and verify to a verdict. Only plans
// of at most kMaxSecondPassSteps steps: the verifier's cost grows with steps times laps (up
// to 10,000), and the time bound is per input.
constexpr int kMaxSecondPassSteps = 100;

void SecondPass(const idprtl::Plan& read) {
  const idprtl::Problem& pb = *g_problem;
  if (read.steps() > kMaxSecondPassSteps) return;
  for (const auto& u : read.inputs)
    if (u.size() != pb.system.m() || !u.allFinite()) return;  // the first pass rejected these
  idprtl::Plan plan;
  plan.inputs = read.inputs;
  plan.loop_start = read.loop_start;
  try {
    idprtl::AttachEstimates(pb, &plan);
  } catch (const idprtl::SpecError& e) {
    // The belief dynamics fail along the plan (`verify` reports that through
    // CheckPlanFitsProblem, naming the plan file); here only the one line is checked.
    if (std::string(e.what()).find('\n') != std::string::npos)
      Bug(std::string("error of more than one line: ") + e.what());
    return;
  }
  bool finite = true;  // inputs far out of bounds can drive the beliefs to inf / NaN
  for (const auto& b : plan.beliefs) finite = finite && b.mean.allFinite() && b.covariance.allFinite();
  for (const auto* list : {&plan.estimates, &plan.expected_covariances, &plan.expected_estimates})
    for (const auto& d : *list) finite = finite && d.allFinite();
  try {
    idprtl::CheckPlanFitsProblem(pb, plan, kFile);
  } catch (const idprtl::SpecError& e) {
    if (finite) Bug(std::string("a plan with the recomputed F, D, S~, D~ does not fit: ") + e.what());
    CheckError(e);
  }
  CheckVerdict(idprtl::VerifyPlan(pb, plan));  // the library call, also on non-finite beliefs
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::optional<idprtl::Plan> read;
  try {
    idprtl::PlanFile pf = idprtl::ParsePlanFile(text, kFile);
    (void)idprtl::PlanFileToJson(pf);  // what `solve` writes must not fail on what was read
    if (!pf.plan) return 0;            // verdict: no plan (`verify` says invalid, exit 1)
    read = pf.plan;
    idprtl::CheckPlanFitsProblem(*g_problem, *pf.plan, kFile);
    CheckVerdict(idprtl::VerifyPlan(*g_problem, *pf.plan));
  } catch (const idprtl::SpecError& e) {
    CheckError(e);
  }
  if (read) SecondPass(*read);
  return 0;
}

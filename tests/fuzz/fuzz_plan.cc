// libFuzzer target: a plan file (JSON text) against a fixed spec (plan_spec.yaml: closed-loop
// chances under the expected noise, state-dependent noise, a patrol that needs a loop), through
// what `idprtl verify` does: ParsePlanFile, CheckPlanFitsProblem, VerifyPlan. Every input must
// end in a verdict (valid, or invalid with a message) or in one SpecError, the CLI's exit 2,
// whose message is one line naming the file. Any other exception (uncaught: an abort), crash,
// sanitizer report, out-of-memory or hang (libFuzzer's -timeout, 10 s in the scripts) is a bug.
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

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string file = "fuzz.json";
  try {
    idprtl::PlanFile pf = idprtl::ParsePlanFile(text, file);
    (void)idprtl::PlanFileToJson(pf);  // what `solve` writes must not fail on what was read
    if (!pf.plan) return 0;            // verdict: no plan (`verify` says invalid, exit 1)
    idprtl::CheckPlanFitsProblem(*g_problem, *pf.plan, file);
    const idprtl::VerifyResult r = idprtl::VerifyPlan(*g_problem, *pf.plan);
    if (r.message.empty()) Bug("a verdict without a message");
    if (r.valid != (r.violation.kind == idprtl::Violation::Kind::kNone))
      Bug("verdict and violation disagree: " + r.message);
  } catch (const idprtl::SpecError& e) {
    const std::string what = e.what();
    if (what.rfind(file, 0) != 0) Bug("error does not name the file: " + what);
    if (what.find('\n') != std::string::npos) Bug("error of more than one line: " + what);
  }
  return 0;
}

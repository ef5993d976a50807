// The stlpy family with its time bounds (issue 27 item 6; scripts/make_stlpy_specs.py): every
// spec of specs/examples/stlpy_*.yaml and benchmarks/specs/stlpy/untuned/ has a plan, the one
// that the independent whole-horizon MILP of benchmarks/stlpy_reference_milp.py (scipy's HiGHS,
// written apart from idprtl) found, committed in tests/data/stlpy_plans/. The verifier accepts
// each of them: so these specs are feasible, and a solver must never call one `infeasible`
// (benchmarks/run_examples.py checks that on its runs). The same inputs cut one step short
// (the formula needs position H) must be rejected, so the check is not vacuous.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "idprtl/plan.h"
#include "idprtl/spec.h"
#include "idprtl/verify.h"
#include "test_util.h"

namespace idprtl {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> StlpySpecs() {
  std::vector<std::string> out;
  for (const char* dir : {"specs/examples", "benchmarks/specs/stlpy/untuned"})
    for (const auto& e : fs::directory_iterator(testing::SourcePath(dir))) {
      const std::string name = e.path().filename().string();
      if (e.path().extension() == ".yaml" && name.rfind("stlpy_", 0) == 0)
        out.push_back(fs::relative(e.path(), testing::SourcePath("")).string());
    }
  std::sort(out.begin(), out.end());
  return out;
}

TEST(StlpyFamily, HasTwelveExamplesAndHeldOutVariants) {
  const std::vector<std::string> specs = StlpySpecs();
  const auto examples = std::count_if(specs.begin(), specs.end(),
                                      [](const std::string& s) { return s.rfind("specs/examples/", 0) == 0; });
  EXPECT_EQ(examples, 12);  // six scenarios, deterministic and belief
  EXPECT_GE(static_cast<long>(specs.size()) - examples, 4);
}

class StlpyReferencePlan : public ::testing::TestWithParam<std::string> {};

TEST_P(StlpyReferencePlan, VerifiesAndNotOneStepShorter) {
  const Problem pb = LoadSpec(testing::SourcePath(GetParam()));
  const std::string plan_path =
      testing::SourcePath("tests/data/stlpy_plans/" + fs::path(GetParam()).stem().string() + ".json");
  ASSERT_TRUE(fs::exists(plan_path)) << plan_path;
  const PlanFile f = ReadPlanFile(plan_path);
  ASSERT_TRUE(f.plan);
  const VerifyResult v = VerifyPlan(pb, *f.plan);
  EXPECT_TRUE(v.valid) << v.message;
  Plan shorter;
  shorter.inputs.assign(f.plan->inputs.begin(), f.plan->inputs.end() - 1);
  EXPECT_FALSE(VerifyPlan(pb, shorter).valid);
}

INSTANTIATE_TEST_SUITE_P(Specs, StlpyReferencePlan, ::testing::ValuesIn(StlpySpecs()), [](const auto& info) {
  std::string name = fs::path(info.param).stem().string();
  for (char& c : name)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return name;
});

}  // namespace
}  // namespace idprtl

// Embedding idprtl: load a spec, synthesize a plan, check it with the verifier, report.
#include <idprtl/allocator.h>
#include <idprtl/error.h>
#include <idprtl/spec.h>
#include <idprtl/synthesis.h>
#include <idprtl/verify.h>

#include <iostream>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: solve_spec SPEC\n";
    return 2;
  }
  // Optional: glibc settings that keep Z3's context tables in the heap (see allocator.h).
  idprtl::TuneProcessAllocator();
  try {
    idprtl::Problem problem = idprtl::LoadSpec(argv[1]);
    idprtl::Synthesizer::Options options = idprtl::Synthesizer::Options::FromProblem(problem);
    options.time_limit = 60;
    idprtl::Synthesizer synthesizer(problem, options);
    idprtl::Synthesizer::Result result = synthesizer.Solve();
    std::cout << result.BriefReport() << "\n";
    if (!result.success()) return 1;
    idprtl::VerifyResult check = idprtl::VerifyPlan(problem, *result.plan);
    std::cout << check.message << "\n";
    return check.valid ? 0 : 1;
  } catch (const idprtl::SpecError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}

// libFuzzer target: spec text -> ParseSpec. Bad input must end in SpecError, whose message is
// one line (the contract's bad-input message); any other exception, crash, sanitizer report or
// hang is a bug. A spec that loads is also printed and
// its noise model evaluated, as `idprtl check` and the planners would.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "idprtl/error.h"
#include "idprtl/spec.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    idprtl::Problem pb = idprtl::ParseSpec(text, "fuzz.yaml");
    (void)pb.FormulaString();
    (void)pb.ReadableFormula();
    for (int node : pb.formula.StateSubformulas()) (void)pb.NodeString(node);
    pb.system.noise.Evaluate(pb.initial.mean);
    idprtl::Problem copy = pb;  // NoiseModel copies recompile their parsers
    copy.system.noise.Evaluate(pb.state_bounds.lower);
  } catch (const idprtl::SpecError& e) {
    // Rejected with a message: fine, if it is one line.
    if (std::string(e.what()).find('\n') != std::string::npos) {
      std::fprintf(stderr, "fuzz_spec: error of more than one line: %s\n", e.what());
      std::abort();
    }
  }
  return 0;
}

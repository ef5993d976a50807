// libFuzzer target: formula text -> ParseFormula over a fixed predicate table. Checks that
// bad text fails with a message and a column inside the text, never throws, and that a
// parsed formula prints to text that parses back to an equivalent formula.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "idprtl/formula.h"

namespace {

const std::vector<std::string> kAtomNames = {"a", "b", "c", "pole1", "home"};

// Predicates a, b, c, pole1 (one atom each) and home, a box of two faces (atoms 4, 5).
int Lookup(const std::string& name, bool negated, idprtl::Formula& f) {
  for (int i = 0; i < 4; ++i)
    if (name == kAtomNames[i]) return f.Lit({i, negated});
  if (name == "home")
    return negated ? f.Or(f.Lit({4, true}), f.Lit({5, true}))
                   : f.And(f.Lit({4, false}), f.Lit({5, false}));
  return -1;
}

[[noreturn]] void Fail(const char* what) {
  std::fprintf(stderr, "fuzz_formula: %s\n", what);
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  idprtl::Formula f;
  idprtl::FormulaParseError err;
  if (!idprtl::ParseFormula(text, Lookup, &f, &err)) {
    if (err.message.empty()) Fail("failure without a message");
    if (err.column < 1 || err.column > static_cast<int>(size) + 1) Fail("column outside the text");
    return 0;
  }
  if (f.root() < 0 || f.root() >= f.size()) Fail("root out of range");
  // Print with the box faces named `home.lo`/`home.hi`... those are not predicates, so print
  // atoms 4 and 5 under names that are: the box's conjunction prints as `d & e`.
  const std::vector<std::string> names = {"a", "b", "c", "pole1", "d", "e"};
  const std::string printed = f.ToString(names);
  auto lookup2 = [](const std::string& name, bool negated, idprtl::Formula& g) -> int {
    const std::vector<std::string> n = {"a", "b", "c", "pole1", "d", "e"};
    for (int i = 0; i < 6; ++i)
      if (name == n[i]) return g.Lit({i, negated});
    return -1;
  };
  idprtl::Formula g;
  idprtl::FormulaParseError err2;
  if (!idprtl::ParseFormula(printed, lookup2, &g, &err2)) {
    // Printing may add parentheses; only the nesting bound may reject the printed text.
    if (err2.message.find("nested deeper than") == std::string::npos) Fail("printed formula does not parse");
  } else {
    // The same formula up to the association of & and | (the DAG does not flatten them):
    // the same literals, and for propositional formulas the same truth table on samples.
    if (f.LiteralsUnder(f.root()) != g.LiteralsUnder(g.root())) Fail("printing changed the literals");
    if (f.IsPropositional(f.root()) != g.IsPropositional(g.root())) Fail("printing changed U/R");
    if (f.IsPropositional(f.root())) {
      uint32_t state = 12345u + static_cast<uint32_t>(size);
      for (int sample = 0; sample < 32; ++sample) {
        state = state * 1664525u + 1013904223u;
        const uint32_t bits = state >> 8;
        auto value = [bits](const idprtl::Literal& l) { return ((bits >> (2 * l.atom + l.negated)) & 1u) != 0; };
        if (f.EvaluatePropositional(f.root(), value) != g.EvaluatePropositional(g.root(), value))
          Fail("printed formula has a different truth table");
      }
    }
  }
  for (int node : f.StateSubformulas()) {
    (void)f.LiteralsUnder(node);
    (void)f.HoldsWithAllLiteralsFalse(node);
  }
  (void)f.Reachable();
  return 0;
}

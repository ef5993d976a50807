#pragma once
// Implications between subformulas, for the chain search's obligations (private to the library;
// explicit_chain_search.cc, docs/discrete_layer.md "The chain search").
//
// Sound, not complete: Implies(x, y) is true only if every run on which x holds at a position
// satisfies y there; false may be either. State subformulas are compared by identity only (the
// rules never look inside one), so the answers hold for any labelling of them. The rules:
//   - Boolean structure: f & g implies h if f or g does; f implies g & h iff it implies both;
//     f | g implies h if both do; f implies g | h if it implies g or h;
//   - g implies f U g, and f U g implies f' U g' if f implies f' and g implies f' U g' (so
//     F(b1 & F(b2 & ...)) implies F(b2 & ...));
//   - f' & g' implies f' R g', f R g implies f' R g' if f implies f' and g implies g', and
//     f R g implies g.

#include <cstdint>
#include <unordered_map>

#include "idprtl/formula.h"

namespace idprtl::internal {

class SubformulaImplication {
 public:
  explicit SubformulaImplication(const Formula& formula) : formula_(formula) {}
  /// x and y are node ids of the formula; memoized.
  bool Implies(int x, int y);

 private:
  bool Uncached(int x, int y);
  const Formula& formula_;
  std::unordered_map<std::uint64_t, bool> memo_;
};

}  // namespace idprtl::internal

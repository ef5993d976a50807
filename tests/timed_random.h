#pragma once
// Random timed formulas over atoms 0..2 and random lassos of literal valuations, shared by the
// time-bound tests (logic_timed_test.cc, trajopt_timed_milp_test.cc).

#include <optional>
#include <random>
#include <vector>

#include "idprtl/formula.h"
#include "idprtl/ltl.h"

namespace idprtl::testing {

inline int RandomFormula(Formula& f, std::mt19937& rng, int depth) {
  std::uniform_int_distribution<int> pick(0, 99);
  auto interval = [&](int* lo, int* hi) {
    const int r = pick(rng);
    if (r < 25) {  // unbounded (v1.1)
      *lo = 0, *hi = kInfiniteBound;
      return;
    }
    *lo = std::uniform_int_distribution<int>(0, 6)(rng);
    *hi = r < 40 ? kInfiniteBound : *lo + std::uniform_int_distribution<int>(0, 7)(rng);
  };
  if (depth == 0 || pick(rng) < 20) {
    const int r = pick(rng);
    if (r < 4) return f.True();
    if (r < 8) return f.False();
    return f.Lit({std::uniform_int_distribution<int>(0, 2)(rng), pick(rng) < 30});
  }
  int lo = 0, hi = kInfiniteBound;
  const int op = std::uniform_int_distribution<int>(0, 5)(rng);
  const int x = RandomFormula(f, rng, depth - 1);
  if (op == 4 || op == 5) {  // F, G
    interval(&lo, &hi);
    return op == 4 ? f.Until(f.True(), x, lo, hi) : f.Release(f.False(), x, lo, hi);
  }
  const int y = RandomFormula(f, rng, depth - 1);
  switch (op) {
    case 0: return f.And(x, y);
    case 1: return f.Or(x, y);
    case 2: interval(&lo, &hi); return f.Until(x, y, lo, hi);
    default: interval(&lo, &hi); return f.Release(x, y, lo, hi);
  }
}

struct Lasso {
  int length = 1;
  std::optional<int> loop;
  std::vector<std::vector<char>> val;  // [position][atom]
};

inline Lasso RandomLasso(std::mt19937& rng) {
  Lasso l;
  l.length = std::uniform_int_distribution<int>(1, 7)(rng);
  if (std::uniform_int_distribution<int>(0, 2)(rng) > 0)
    l.loop = std::uniform_int_distribution<int>(0, l.length - 1)(rng);
  std::uniform_int_distribution<int> coin(0, 99);
  const int bias = std::uniform_int_distribution<int>(20, 80)(rng);
  l.val.assign(l.length, std::vector<char>(3, 0));
  for (auto& v : l.val)
    for (auto& x : v) x = coin(rng) < bias;
  return l;
}

inline LassoEvaluation Evaluate(const Formula& f, const Lasso& l) {
  return LassoEvaluation(f, l.length, l.loop, LeafLevel::kLiterals, [&](int node, int pos) {
    const Literal& lit = f.node(node).literal;
    return (l.val[pos][lit.atom] != 0) != lit.negated;
  });
}

}  // namespace idprtl::testing

// Formula parser: grammar and precedence, NNF by the dualities, error messages with columns,
// `X`, and deeply nested input. Expected formulas are built in the same hash-consed Formula,
// so equal structure means equal node index.

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "idprtl/formula.h"
#include "idprtl/spec.h"
#include "test_util.h"

namespace idprtl {
namespace {

// Parses TEXT first, then builds EXPECTED in the same formula (the order matters: parsing
// starts a fresh formula).
#define EXPECT_PARSES(text, expected)            \
  do {                                           \
    const int parsed_root = Root(text);          \
    EXPECT_EQ(parsed_root, (expected)) << (text); \
  } while (0)

// Predicates a, b, c, d are single atoms 0..3; `box` is the conjunction of atoms 4 and 5
// (like a box with two finite faces), its negation the disjunction of their negations.
class FormulaParser : public ::testing::Test {
 protected:
  bool Parse(const std::string& text) {
    auto lookup = [](const std::string& name, bool negated, Formula& f) -> int {
      if (name.size() == 1 && name[0] >= 'a' && name[0] <= 'd')
        return f.Lit({name[0] - 'a', negated});
      if (name == "box")
        return negated ? f.Or(f.Lit({4, true}), f.Lit({5, true}))
                       : f.And(f.Lit({4, false}), f.Lit({5, false}));
      return -1;
    };
    f = Formula();
    error = {};
    return ParseFormula(text, lookup, &f, &error);
  }
  // The root of `text`, or -1 (with a test failure) if it does not parse.
  int Root(const std::string& text) {
    if (!Parse(text)) {
      ADD_FAILURE() << "'" << text << "': " << error.message;
      return -1;
    }
    return f.root();
  }
  // The error message for `text`, which must not parse.
  std::string Error(const std::string& text) {
    if (Parse(text)) {
      ADD_FAILURE() << "'" << text << "' parsed";
      return "";
    }
    return error.message;
  }
  int A(bool neg = false) { return f.Lit({0, neg}); }
  int B(bool neg = false) { return f.Lit({1, neg}); }
  int C(bool neg = false) { return f.Lit({2, neg}); }
  int D(bool neg = false) { return f.Lit({3, neg}); }
  int Fin(int x) { return f.Until(f.True(), x); }
  int Glob(int x) { return f.Release(f.False(), x); }
  std::string Text() { return f.ToString({"a", "b", "c", "d", "box.lo", "box.hi"}); }

  Formula f;
  FormulaParseError error;
};

TEST_F(FormulaParser, ParsesNamesAndConstants) {
  EXPECT_PARSES("a", A());
  EXPECT_PARSES("true", f.True());
  EXPECT_PARSES("false", f.False());
  EXPECT_PARSES("  (( b ))  ", B());
  EXPECT_PARSES("box", f.And(f.Lit({4, false}), f.Lit({5, false})));
  EXPECT_PARSES("a&b|c", f.Or(f.And(A(), B()), C()));
}

TEST_F(FormulaParser, ImplicationIsLowestAndRightAssociative) {
  EXPECT_PARSES("a -> b -> c", f.Or(A(true), f.Or(B(true), C())));
  EXPECT_PARSES("a | b -> c", f.Or(f.And(A(true), B(true)), C()));
  EXPECT_PARSES("a -> b | c", f.Or(A(true), f.Or(B(), C())));
  EXPECT_PARSES("a & b -> c U d", f.Or(f.Or(A(true), B(true)), f.Until(C(), D())));
  EXPECT_PARSES("(a -> b) -> c", f.Or(f.And(A(), B(true)), C()));
}

TEST_F(FormulaParser, AndBindsTighterThanOr) {
  EXPECT_PARSES("a | b & c", f.Or(A(), f.And(B(), C())));
  EXPECT_PARSES("a & b | c & d", f.Or(f.And(A(), B()), f.And(C(), D())));
  EXPECT_PARSES("(a | b) & c", f.And(f.Or(A(), B()), C()));
  EXPECT_PARSES("a | b | c", f.Or(f.Or(A(), B()), C()));
}

TEST_F(FormulaParser, UntilAndReleaseBindTighterThanAndAndAreRightAssociative) {
  EXPECT_PARSES("a & b U c", f.And(A(), f.Until(B(), C())));
  EXPECT_PARSES("a U b | c", f.Or(f.Until(A(), B()), C()));
  EXPECT_PARSES("a U b U c", f.Until(A(), f.Until(B(), C())));
  EXPECT_PARSES("a R b U c", f.Release(A(), f.Until(B(), C())));
  EXPECT_PARSES("a U b R c", f.Until(A(), f.Release(B(), C())));
  EXPECT_PARSES("(a U b) U c", f.Until(f.Until(A(), B()), C()));
}

TEST_F(FormulaParser, UnaryOperatorsBindTightest) {
  EXPECT_PARSES("!a U b", f.Until(A(true), B()));
  EXPECT_PARSES("F a U b", f.Until(Fin(A()), B()));
  EXPECT_PARSES("G a & b", f.And(Glob(A()), B()));
  EXPECT_PARSES("F G a", Fin(Glob(A())));
  EXPECT_PARSES("G !F a", Glob(Glob(A(true))));
  EXPECT_PARSES("!a & b", f.And(A(true), B()));
}

TEST_F(FormulaParser, FAndGAreUntilAndReleaseWithConstants) {
  EXPECT_PARSES("F a", f.Until(f.True(), A()));
  EXPECT_PARSES("G a", f.Release(f.False(), A()));
  EXPECT_PARSES("true U a", Fin(A()));
  EXPECT_EQ(Text(), "F a");
  EXPECT_PARSES("false R a", Glob(A()));
  EXPECT_EQ(Text(), "G a");
}

TEST_F(FormulaParser, NegationOfConjunctionAndDisjunction) {
  EXPECT_PARSES("!(a & b)", f.Or(A(true), B(true)));
  EXPECT_PARSES("!(a | b)", f.And(A(true), B(true)));
}

TEST_F(FormulaParser, NegationOfUntilIsReleaseOfNegations) {
  EXPECT_PARSES("!(a U b)", f.Release(A(true), B(true)));
  EXPECT_PARSES("!(a R b)", f.Until(A(true), B(true)));
}

TEST_F(FormulaParser, NegationOfEventuallyAndAlways) {
  EXPECT_PARSES("!F a", Glob(A(true)));
  EXPECT_PARSES("!G a", Fin(A(true)));
  EXPECT_PARSES("!F G a", Glob(Fin(A(true))));
}

TEST_F(FormulaParser, DoubleNegationCancels) {
  EXPECT_PARSES("!!a", A());
  EXPECT_PARSES("!!!a", A(true));
  EXPECT_PARSES("!(!a & !b)", f.Or(A(), B()));
  EXPECT_PARSES("!true", f.False());
  EXPECT_PARSES("!false", f.True());
}

TEST_F(FormulaParser, NegationOfImplication) {
  EXPECT_PARSES("!(a -> b)", f.And(A(), B(true)));
}

TEST_F(FormulaParser, NegatedBoxIsTheDisjunctionOfItsNegatedFaces) {
  EXPECT_PARSES("!box", f.Or(f.Lit({4, true}), f.Lit({5, true})));
  EXPECT_EQ(Text(), "!box.lo | !box.hi");
  EXPECT_PARSES("G !box", Glob(f.Or(f.Lit({4, true}), f.Lit({5, true}))));
  EXPECT_PARSES("!(box & a)", f.Or(f.Or(f.Lit({4, true}), f.Lit({5, true})), A(true)));
}

TEST_F(FormulaParser, NestedNegationsArePushedDownToTheLiterals) {
  // !(F (a & !G b) | (c R !(d -> box)))  =  G (!a | G b) & (!c U (!d | box))
  ASSERT_GE(Root("!(F (a & !G b) | (c R !(d -> box)))"), 0);
  const int box = f.And(f.Lit({4, false}), f.Lit({5, false}));
  EXPECT_EQ(f.root(), f.And(Glob(f.Or(A(true), Glob(B()))), f.Until(C(true), f.Or(D(true), box))));
  EXPECT_EQ(Text(), "G (!a | G b) & !c U (!d | box.lo & box.hi)");
}

TEST_F(FormulaParser, IdenticalSubformulasShareOneNode) {
  ASSERT_GE(Root("(a U b) & (a U b) | F (a U b)"), 0);
  EXPECT_EQ(f.root(), f.Or(f.Until(A(), B()), Fin(f.Until(A(), B()))));
}

TEST_F(FormulaParser, ErrorsNameTheColumn) {
  EXPECT_EQ(Error("a &"), "unexpected end of formula at column 4");
  EXPECT_EQ(Error("a & & b"), "unexpected '&' at column 5");
  EXPECT_EQ(Error("a && b"), "unexpected '&' at column 4");
  EXPECT_EQ(Error("(a | b"), "expected ')' to close '(' at column 1, found end of formula at column 7");
  EXPECT_EQ(Error("(a | b c)"), "expected ')' to close '(' at column 1, found 'c' at column 8");
  EXPECT_EQ(Error("a | b)"), "unexpected ')' at column 6");
  EXPECT_EQ(Error("a b"), "unexpected 'b' at column 3");
  EXPECT_EQ(Error("a $ b"), "unexpected character '$' at column 3");
  EXPECT_EQ(Error("a - b"), "unexpected character '-' at column 3");
  EXPECT_EQ(Error("a\x01"), "unexpected non-printable character at column 2");
  EXPECT_EQ(Error("a & \xc3\xa9"), "unexpected non-ASCII character at column 5");
  EXPECT_EQ(Error("-> a"), "unexpected '->' at column 1");
  EXPECT_EQ(Error("a ->"), "unexpected end of formula at column 5");
  EXPECT_EQ(Error("F"), "unexpected end of formula at column 2");
  EXPECT_EQ(Error("a U"), "unexpected end of formula at column 4");
  EXPECT_EQ(Error("U a"), "'U' needs a left operand at column 1");
  EXPECT_EQ(Error("a & R b"), "'R' needs a left operand at column 5");
  EXPECT_EQ(error.column, 5);
}

TEST_F(FormulaParser, UnknownPredicatesAreReportedWithTheirColumn) {
  EXPECT_EQ(Error("pole3"), "unknown predicate 'pole3' at column 1");
  EXPECT_EQ(Error("a & !(b | zz)"), "unknown predicate 'zz' at column 11");
  EXPECT_EQ(error.column, 11);
  // A prefix operator needs a space: `Fa` is one name.
  EXPECT_EQ(Error("Fa"), "unknown predicate 'Fa' at column 1");
  // Syntax is checked before names.
  EXPECT_EQ(Error("zz & a)"), "unexpected ')' at column 7");
}

TEST_F(FormulaParser, NextIsRejectedBecausePrtlIsStutterInvariant) {
  EXPECT_EQ(Error("X a"), "'X' (next) is not allowed: PRTL formulas are stutter-invariant at column 1");
  EXPECT_EQ(Error("F a & G X b"),
            "'X' (next) is not allowed: PRTL formulas are stutter-invariant at column 9");
}

TEST_F(FormulaParser, EmptyFormulaIsRejected) {
  EXPECT_EQ(Error(""), "formula is empty");
  EXPECT_EQ(Error(" \t\n "), "formula is empty");
  EXPECT_EQ(Error("()"), "unexpected ')' at column 2");
}

TEST_F(FormulaParser, NestingUpToTheBoundParses) {
  const int n = kMaxFormulaDepth;
  EXPECT_PARSES(std::string(n, '(') + "a" + std::string(n, ')'), A());
  EXPECT_PARSES(std::string(n - 1, '!') + "a", A((n - 1) % 2 == 1));
  std::string chain = "a";
  for (int i = 1; i < n; ++i) chain += " & a";
  EXPECT_PARSES(chain, A());
}

TEST_F(FormulaParser, NestingBeyondTheBoundFailsWithTheDepthMessage) {
  const int n = kMaxFormulaDepth;
  const std::string depth = "formula nested deeper than " + std::to_string(n) + " levels";
  // Parenthesis n + 1 is at column n + 1.
  EXPECT_EQ(Error(std::string(n + 1, '(') + "a" + std::string(n + 1, ')')),
            depth + " at column " + std::to_string(n + 1));
  // n negations over an atom make a tree of height n + 1; the outermost '!' is at column 1.
  EXPECT_EQ(Error(std::string(n, '!') + "a"), depth + " at column 1");
  // The n-th '&' of "a & a & ..." (column 4n - 1) makes the tree n + 1 high.
  std::string chain = "a";
  for (int i = 0; i < n; ++i) chain += " & a";
  EXPECT_EQ(Error(chain), depth + " at column " + std::to_string(4 * n - 1));
}

TEST_F(FormulaParser, HugeNestingFailsCleanlyWithoutCrashing) {
  const int big = 100000;
  const std::string depth = "formula nested deeper than " + std::to_string(kMaxFormulaDepth) + " levels";
  auto starts_with_depth = [&](const std::string& text) {
    EXPECT_FALSE(Parse(text));
    EXPECT_EQ(error.message.rfind(depth + " at column ", 0), 0u) << error.message;
  };
  starts_with_depth(std::string(big, '(') + "a" + std::string(big, ')'));
  starts_with_depth(std::string(big, '('));
  starts_with_depth(std::string(big, '!') + "a");
  starts_with_depth(std::string(big, '!'));
  std::string g;
  for (int i = 0; i < big; ++i) g += "G F ";
  starts_with_depth(g + "a");
  std::string until;
  for (int i = 0; i < big; ++i) until += "a U ";
  starts_with_depth(until + "b");
  std::string chain = "a";
  for (int i = 1; i < big; ++i) chain += "&b";
  starts_with_depth(chain);
  std::string implies;
  for (int i = 0; i < big; ++i) implies += "a->";
  starts_with_depth(implies + "b");
  std::string ors = "a";
  for (int i = 1; i < big; ++i) ors += "|(b";
  starts_with_depth(ors + std::string(big - 1, ')'));
}

// The paper's formula over the quadrotor spec: its state subformulas (paper Def. 3) are
// !line, pole1 | pline, pole2, home, and the constants of F and G.
TEST(FormulaOfTheQuadrotorSpec, StateSubformulasAreThoseOfThePaper) {
  Problem pb = LoadSpec(testing::SourcePath("specs/quadrotor_inspection.yaml"));
  Formula f = pb.formula;  // a copy, to look nodes up by building them (hash-consed)
  auto node = [&](const char* name) { return pb.predicates[pb.PredicateIndex(name)].node; };
  const int not_line = pb.predicates[pb.PredicateIndex("line")].negated_node;
  const int pole1_or_pline = f.Or(node("pole1"), node("pline"));
  std::vector<int> expected = {f.True(), f.False(), not_line, pole1_or_pline, node("pole2"),
                               node("home")};
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(f.size(), pb.formula.size()) << "building the expected nodes added new ones";
  EXPECT_EQ(pb.formula.StateSubformulas(), expected);
  // And the root is G !line & F((pole1 | pline) U pole2) & F G home.
  const int root = f.And(f.And(f.Release(f.False(), not_line),
                               f.Until(f.True(), f.Until(pole1_or_pline, node("pole2")))),
                         f.Until(f.True(), f.Release(f.False(), node("home"))));
  EXPECT_EQ(pb.formula.root(), root);
  EXPECT_EQ(f.size(), pb.formula.size());
  // !line is the disjunction of the six negated faces of the box.
  std::vector<Literal> lits = pb.formula.LiteralsUnder(not_line);
  ASSERT_EQ(lits.size(), 6u);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(lits[i], (Literal{i, true}));
  EXPECT_TRUE(pb.formula.IsPropositional(not_line));
  EXPECT_FALSE(pb.formula.IsPropositional(pb.formula.root()));
}

}  // namespace
// The truth of a node on the constant all-literals-false sequence (ltl.h's sink).
TEST(Formula, HoldsWithAllLiteralsFalseOnTheConstantSequence) {
  Formula f;
  const int a = f.Lit({0, false}), not_b = f.Lit({1, true});
  EXPECT_FALSE(f.HoldsWithAllLiteralsFalse(a));
  EXPECT_FALSE(f.HoldsWithAllLiteralsFalse(not_b));  // a negated literal is a literal too
  EXPECT_TRUE(f.HoldsWithAllLiteralsFalse(f.True()));
  EXPECT_TRUE(f.HoldsWithAllLiteralsFalse(f.Or(a, f.True())));
  EXPECT_FALSE(f.HoldsWithAllLiteralsFalse(f.And(a, f.True())));
  // U and R: the right operand decides.
  EXPECT_FALSE(f.HoldsWithAllLiteralsFalse(f.Until(f.True(), a)));    // F a
  EXPECT_TRUE(f.HoldsWithAllLiteralsFalse(f.Until(a, f.True())));
  EXPECT_FALSE(f.HoldsWithAllLiteralsFalse(f.Release(f.False(), a)));  // G a
  EXPECT_TRUE(f.HoldsWithAllLiteralsFalse(f.Release(a, f.Or(a, f.True()))));
  EXPECT_TRUE(f.HoldsWithAllLiteralsFalse(
      f.Or(f.Until(f.True(), a), f.Release(f.False(), f.True()))));  // F a | G true
}

// Dnf: terms sorted and unique, a duplicate term once, the cap honoured, U / R refused, and
// contradictory terms kept (IsContradictory names them; proofs must not drop them).
TEST(FormulaDnf, DistributesDeduplicatesAndCaps) {
  Formula f;
  const Literal a{0, false}, na{0, true}, b{1, false}, c{2, false};
  // (a | b) & (!a | c) | (b & a)
  const int node = f.Or(f.And(f.Or(f.Lit(a), f.Lit(b)), f.Or(f.Lit(na), f.Lit(c))), f.And(f.Lit(b), f.Lit(a)));
  std::vector<std::vector<Literal>> terms;
  ASSERT_TRUE(f.Dnf(node, 64, &terms));
  std::sort(terms.begin(), terms.end());
  const std::vector<std::vector<Literal>> expected = {{a, na}, {a, b}, {a, c}, {na, b}, {b, c}};
  EXPECT_EQ(terms, expected);
  EXPECT_TRUE(Formula::IsContradictory(terms[0]));
  for (std::size_t i = 1; i < terms.size(); ++i) EXPECT_FALSE(Formula::IsContradictory(terms[i]));
  EXPECT_FALSE(f.Dnf(node, 4, &terms));  // 5 terms > 4
  ASSERT_TRUE(f.Dnf(f.True(), 1, &terms));
  EXPECT_EQ(terms, std::vector<std::vector<Literal>>{{}});
  ASSERT_TRUE(f.Dnf(f.False(), 1, &terms));
  EXPECT_TRUE(terms.empty());
  EXPECT_FALSE(f.Dnf(f.Until(f.True(), f.Lit(a)), 64, &terms));
}

}  // namespace idprtl

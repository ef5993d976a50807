"""A thin builder of predicates and formulas that renders to the spec's formula syntax
(spec-format.md, "Formula grammar"); the C++ parser stays the one parser, so a formula built
here is checked exactly as one written in a YAML file.

    from idprtl.formula import box, halfspace, F, G, U
    goal = box(px=(7, 8), py=(8, 9))
    obstacle = box(px=(3, 5), py=(4, 6))
    spec["predicates"] = {"goal": goal, "obstacle": obstacle}
    spec["formula"] = U(~obstacle, goal)          # "(!obstacle U goal)"
    problem = idprtl.Problem.from_dict(spec)

Operators: ``a & b``, ``a | b``, ``~a`` (the spec's ``!``), ``a >> b`` (``->``), ``F(f)``,
``G(f)``, ``U(f, g)``, ``R(f, g)``, ``TRUE``, ``FALSE`` (time intervals, F[a,b], are not
offered: the parser does not take them yet). A predicate's name is its key in the problem's
``predicates``, or given with ``box(..., name=...)``; an unnamed predicate used only in the
formula is named p1, p2, ... by Problem.from_dict.
"""
import math
import numbers
import re

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_.]*$")
_KEYWORDS = {"U", "R", "F", "G", "X", "true", "false"}


def _check_name(name, func):
    if not isinstance(name, str):
        raise TypeError("%s: name must be a str, not %s" % (func, type(name).__name__))
    if not _NAME.match(name) or name in _KEYWORDS:
        raise ValueError("%s: name %r is not a predicate name (letters, digits, '_', '.'; not a keyword)"
                         % (func, name))
    return name


class Formula:
    """A formula: a tree rendered to the spec's syntax by ``str()`` (fully parenthesized)."""
    __slots__ = ("op", "args")

    def __init__(self, op, *args):
        self.op, self.args = op, args

    def _render(self, name_of):
        op, a = self.op, self.args
        if op == "const":
            return a[0]
        if op == "!":
            return "!" + a[0]._render(name_of)
        if op in ("F", "G"):
            return "%s(%s)" % (op, a[0]._render(name_of))
        sep = {"&": " & ", "|": " | ", "->": " -> ", "U": " U ", "R": " R "}[op]
        return "(%s%s%s)" % (a[0]._render(name_of), sep, a[1]._render(name_of))

    def __str__(self):
        return self._render(lambda p: p._own_name())

    def __repr__(self):
        try:
            return "<idprtl.formula %s>" % self
        except ValueError:
            return "<idprtl.formula with unnamed predicates>"

    def predicates(self):
        """The Predicate leaves, in order of first use."""
        out, seen = [], set()

        def walk(f):
            if isinstance(f, Predicate):
                if id(f) not in seen:
                    seen.add(id(f))
                    out.append(f)
                return
            for x in f.args:
                if isinstance(x, Formula):
                    walk(x)
        walk(self)
        return out

    def __and__(self, other):
        return Formula("&", self, _formula(other, "&"))

    def __rand__(self, other):
        return Formula("&", _formula(other, "&"), self)

    def __or__(self, other):
        return Formula("|", self, _formula(other, "|"))

    def __ror__(self, other):
        return Formula("|", _formula(other, "|"), self)

    def __invert__(self):
        return Formula("!", self)

    def __rshift__(self, other):  # implication
        return Formula("->", self, _formula(other, "->"))

    def __bool__(self):
        raise TypeError("a formula has no truth value: use &, |, ~ (not and, or, not)")


class Predicate(Formula):
    """A predicate of the spec (``box`` or ``halfspace``): ``spec`` is its YAML structure."""
    __slots__ = ("spec", "name")

    def __init__(self, spec, name=None):
        super().__init__("pred")
        self.spec, self.name = spec, name

    def _own_name(self):
        if self.name is None:
            raise ValueError("formula: an unnamed predicate (give it name=..., or build the problem "
                             "with Problem.from_dict, which names it)")
        return self.name

    def _render(self, name_of):
        return name_of(self)


def _formula(value, where):
    if isinstance(value, Formula):
        return value
    if isinstance(value, bool):
        return TRUE if value else FALSE
    if isinstance(value, str):
        return ap(value)
    raise TypeError("formula %s: expected a formula, a predicate name or a bool, not %s"
                    % (where, type(value).__name__))


def ap(name):
    """A predicate by its name in the problem's ``predicates``."""
    return Predicate(None, _check_name(name, "ap"))


TRUE = Formula("const", "true")
FALSE = Formula("const", "false")


def F(f):
    """Eventually f."""
    return Formula("F", _formula(f, "F"))


def G(f):
    """Always f."""
    return Formula("G", _formula(f, "G"))


def U(f, g):
    """f until g."""
    return Formula("U", _formula(f, "U"), _formula(g, "U"))


def R(f, g):
    """f releases g: !(!f U !g)."""
    return Formula("R", _formula(f, "R"), _formula(g, "R"))


def _number(value, what, infinite=False):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise TypeError("%s must be a number, not %s" % (what, type(value).__name__))
    value = float(value)
    if math.isnan(value) or (math.isinf(value) and not infinite):
        raise ValueError("%s must be %s, got %r" % (what, "a number" if infinite else "finite", value))
    return value


def box(name=None, eps=None, **bounds):
    """An axis-aligned box: ``box(px=(0, 1), py=(2, 3))``, one (lower, upper) pair per state it
    bounds (the spec's ``{box: {px: [0, 1], ...}}``; +-math.inf for an open side)."""
    if name is not None:
        _check_name(name, "box")
    if not bounds:
        raise ValueError("box: give at least one state's (lower, upper), e.g. box(px=(0, 1))")
    spec = {}
    for state, pair in bounds.items():
        if not isinstance(pair, (tuple, list)) or len(pair) != 2:
            raise TypeError("box: %s must be a pair (lower, upper), not %r" % (state, pair))
        spec[state] = [_number(pair[0], "box: %s lower" % state, True),
                       _number(pair[1], "box: %s upper" % state, True)]
    out = {"box": spec}
    if eps is not None:
        out["eps"] = _number(eps, "box: eps")
    return Predicate(out, name)


def halfspace(h, a, name=None, eps=None):
    """The half-space h'x < a (the spec's ``{h: [...], a: ...}``); h may be a numpy vector."""
    if name is not None:
        _check_name(name, "halfspace")
    try:
        hs = [_number(v, "halfspace: h entries") for v in list(h)]
    except TypeError as e:
        if "number" in str(e):
            raise
        raise TypeError("halfspace: h must be a sequence of numbers, not %s" % type(h).__name__) from None
    out = {"h": hs, "a": _number(a, "halfspace: a")}
    if eps is not None:
        out["eps"] = _number(eps, "halfspace: eps")
    return Predicate(out, name)

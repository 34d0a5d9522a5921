"""The restricted formula parser (pathinvariant.formula) against sympy built by hand, the
math module, and the sizes sympy actually produces."""

import math
import random
import subprocess
import sys

import pytest
import sympy as sp

from pathinvariant.formula import (
    FUNCTIONS,
    FormulaError,
    FormulaLimits,
    differentiate,
    expression_size,
    parse_formula,
)

t = sp.Symbol("t", real=True)
lam = sp.Symbol("lam", real=True)
y1, y2 = sp.Symbol("y1", real=True), sp.Symbol("y2", real=True)


@pytest.mark.parametrize("text, expected", [
    ("2*t^2 + sin(t)", 2 * t**2 + sp.sin(t)),
    ("-t**2", -(t**2)),                      # power binds tighter than unary minus
    ("2^3^2", sp.Integer(512)),              # right-associative, as ** is
    ("t/2 - 3", t / 2 - 3),
    ("0.5*tanh(lam - 5)", None),
    ("atan2(y2, y1) + pi*E", sp.atan2(y2, y1) + sp.pi * sp.E),
    (".5 + 1e-3*t", sp.Float(0.5) + sp.Float(1e-3) * t),
])
def test_parses_to_the_expression_written_by_hand(text, expected):
    variables = ("t", "lam", "y1", "y2")
    got = parse_formula(text, variables)
    if expected is None:
        expected = sp.Float(0.5) * sp.tanh(lam - 5)
    assert sp.simplify(got - expected) == 0


@pytest.mark.parametrize("name", sorted(FUNCTIONS))
def test_every_function_is_the_math_one(name):
    args = ("0.3", "0.7") if FUNCTIONS[name] == 2 else ("1.3",) if name == "acosh" else ("0.3",)
    expr = parse_formula(f"{name}({', '.join(args)})", ())
    assert float(expr) == pytest.approx(getattr(math, name)(*map(float, args)), rel=1e-14)


@pytest.mark.parametrize("text, message", [
    ("open('/tmp/x')", r"calling 'open' is not allowed; allowed: numbers, t, pi, E"),
    ("t.real", r"attribute access \(.name\) is not allowed"),
    ("t[0]", r"subscripts \(\[...\]\) are not allowed"),
    ("'t'", r"strings are not allowed"),
    ("t if t > 0 else 0", r"conditional expressions are not allowed"),
    ("t > 0", r"comparisons and and/or are not allowed"),
    ("(lambda: t)()", r"calling anything but a named function is not allowed"),
    ("sin(*t)", r"keyword or starred arguments are not allowed"),
    ("t % 2", r"the operator % is not allowed"),
    ("x", r"the name 'x' is not allowed"),
    ("sin(t, t)", r"sin takes 1 argument\(s\), got 2"),
    ("sqrt(-1)", r"not a real number \(a function outside its domain\)"),
    ("(-8)**(1/3)", r"not a real number \(1\+1\.73205j\)"),
    ("1/(2 - 2)", r"division by zero"),
    ("exp(1000) * t", r"a constant overflows the float range"),
    ("log(-1) * t", r"not a real number \(a function outside its domain\)"),
    ("1e400", r"a constant overflows the float range"),
    ("10**200 * 10**200", r"exponent 200 exceeds 100 \(raise limits.formula_exponent\)"),
    ("(10**100)**4", r"1e\+100\*\*4 overflows the float range"),
    ("", r"empty; expected a formula in t"),
    ("sin(", r"not a formula \('\(' was never closed\)"),
])
def test_refusals_name_the_field_and_what_is_allowed(text, message):
    with pytest.raises(FormulaError, match=r"^speed = .*: " + message):
        parse_formula(text, ("t",), field="speed")


def test_a_non_string_is_a_type_error():
    with pytest.raises(TypeError, match=r"r = 3: expected a formula \(a string\) in t"):
        parse_formula(3, ("t",), field="r")


def test_bounds_are_enforced_and_raisable():
    long = "+".join(["t"] * 600)  # 1199 characters
    with pytest.raises(FormulaError, match=r"1199 characters; expected at most 1000 "
                                           r"\(raise limits.formula_length\)"):
        parse_formula(long, ("t",))
    assert parse_formula(long, ("t",), limits=FormulaLimits(length=2000)) == 600 * t
    deep = "sin(" * 40 + "t" + ")" * 40
    with pytest.raises(FormulaError, match=r"nested deeper than 32 levels \(raise "
                                           r"limits.formula_depth\)"):
        parse_formula(deep, ("t",))
    assert parse_formula(deep, ("t",), limits=FormulaLimits(depth=50)).has(t)
    assert parse_formula("t**150", ("t",), limits=FormulaLimits(exponent=200)) == t**150
    with pytest.raises(ValueError, match=r"depth = 0: expected an integer >= 1"):
        FormulaLimits(depth=0)


def _random_expression(rng: random.Random, depth: int) -> str:
    if depth == 0 or rng.random() < 0.2:
        return rng.choice(["lam", "2", "0.5", "lam", "pi"])
    kind = rng.random()
    if kind < 0.5:
        op = rng.choice(["+", "-", "*", "/"])
        return f"({_random_expression(rng, depth - 1)} {op} {_random_expression(rng, depth - 1)})"
    if kind < 0.6:
        return f"({_random_expression(rng, depth - 1)})^{rng.choice(['2', '3', '0.5'])}"
    name = rng.choice(["sin", "cos", "exp", "tanh", "atan", "sinh"])
    return f"{name}({_random_expression(rng, depth - 1)})"


def test_the_derivative_estimate_bounds_what_sympy_builds():
    rng = random.Random(3)
    limits = FormulaLimits(derivative_size=10**9)
    checked = 0
    for _ in range(80):
        try:
            expr = parse_formula(_random_expression(rng, 5), ("lam",))
        except FormulaError:  # e.g. sinh(exp(exp(pi))) overflows as a float: refused
            continue
        for _ in range(3):
            from pathinvariant.formula import _derivative_size

            estimate = _derivative_size(expr, lam, {}, {})
            expr = differentiate(expr, lam, limits=limits)
            assert expression_size(expr) <= estimate
            checked += 1
    assert checked >= 150


def test_a_derivative_beyond_the_budget_is_refused_before_sympy_works():
    product = parse_formula("*".join(f"sin({i}*lam)" for i in range(1, 60)), ("lam",),
                            limits=FormulaLimits(length=2000))
    first = differentiate(product, lam)
    with pytest.raises(FormulaError, match=r"^sigma\[0\]: its derivative in lam would have "
                                           r"about [0-9,]+ nodes; expected at most 20,000 "
                                           r"\(raise limits.formula_derivative_size\)"):
        differentiate(first, lam, field="sigma[0]")


def test_expression_size_counts_the_tree_not_the_dag():
    shared = sp.sin(lam) + 1
    assert expression_size(shared) == 4  # Add(1, sin(lam)) -> Add, 1, sin, lam
    assert expression_size(shared * sp.cos(shared)) == 1 + 4 + 1 + 4


def test_a_constant_speed_does_not_import_sympy():
    code = ("import sys; from pathinvariant.scenarios import load_scenario; "
            "s = load_scenario('paper-sinusoid'); s.local_controller.reference(); "
            "print('sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"

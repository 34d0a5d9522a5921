"""The one parser of every formula a scenario holds (path expressions, speed references).

A formula is data, never code: the text is parsed by Python's :mod:`ast` and the tree is
checked against a whitelist before a sympy expression is built from it node by node.
Nothing of the user's text is ever evaluated (no ``eval``, no ``sympy.parse_expr``).

Allowed: numbers, the formula's variables (``lam``, ``t``, ``y1``, ...), the constants
``pi`` and ``E``, ``+ - * /``, ``^`` or ``**`` for powers, parentheses and the elementary
functions of :data:`FUNCTIONS`. Everything else (other names, attributes, strings,
subscripts, lambdas, comprehensions, comparisons, keyword arguments, ...) is refused with
one line naming the field and what is allowed.

Bounds (:class:`FormulaLimits`, raised in a scenario's ``limits`` section): the length of
the text, the nesting depth, the size of constant exponents (``9**9**9**9``), and the size
of every derivative (:func:`differentiate` estimates it before sympy computes it, so the
symbolic work is bounded by a budget that gives the same verdict on every machine).

sympy is imported only when a formula is parsed. Depends on nothing else in the package.
"""

from __future__ import annotations

import ast
import math
from dataclasses import dataclass

__all__ = ["FormulaLimits", "FormulaError", "FUNCTIONS", "CONSTANTS", "parse_formula",
           "check_formula", "differentiate", "derivatives", "expression_size"]

#: function name -> number of arguments (smooth elementary functions only)
FUNCTIONS = {
    "sin": 1, "cos": 1, "tan": 1, "asin": 1, "acos": 1, "atan": 1, "atan2": 2,
    "sinh": 1, "cosh": 1, "tanh": 1, "asinh": 1, "acosh": 1, "atanh": 1,
    "exp": 1, "log": 1, "sqrt": 1,
}
#: constant names (sympy attributes of the same name)
CONSTANTS = ("pi", "E")

class FormulaError(ValueError):
    """A formula that is not allowed or exceeds a bound; the message is one line,
    ``<field> = <text>: <problem>``; ``problem`` holds the part after the value."""

    def __init__(self, where: str, problem: str):
        self.problem = problem
        super().__init__(f"{where}: {problem}")


@dataclass(frozen=True)
class FormulaLimits:
    """Bounds on a formula and on the symbolic work done with it.

    Parameters
    ----------
    length : int
        Characters of the text (``limits.formula_length`` in a scenario).
    depth : int
        Nesting depth of operations and calls (``limits.formula_depth``).
    exponent : float
        Largest magnitude of a constant exponent (``limits.formula_exponent``).
    derivative_size : int
        Largest number of nodes of one derivative, estimated before it is computed
        (``limits.formula_derivative_size``).
    """

    length: int = 1000
    depth: int = 32
    exponent: float = 100.0
    derivative_size: int = 20_000

    def __post_init__(self):
        for name in ("length", "depth", "derivative_size"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name} = {value!r}: expected an integer >= 1")
        if (isinstance(self.exponent, bool) or not isinstance(self.exponent, int | float)
                or not math.isfinite(self.exponent) or self.exponent <= 0):
            raise ValueError(f"exponent = {self.exponent!r}: expected a finite number > 0")


def _allowed(variables) -> str:
    return (f"numbers, {', '.join(variables)}, {', '.join(CONSTANTS)}, + - * / ^ **, "
            f"parentheses and {', '.join(FUNCTIONS)}")


def _show(text: str) -> str:
    shown = repr(text)
    return shown if len(shown) <= 80 else shown[:60] + "...' (" + f"{len(text)} characters)"


def parse_formula(text, variables, *, field: str = "formula",
                  limits: FormulaLimits | None = None):
    """The sympy expression of ``text``, a formula in ``variables``.

    Parameters
    ----------
    text : str
        The formula, e.g. ``"0.5*tanh(lam - 5)"``.
    variables : sequence of str
        The names it may use, e.g. ``("lam",)``; each becomes a real sympy Symbol.
    field : str
        Named in every message (e.g. ``"sigma[0]"``).
    limits : FormulaLimits, optional
        Bounds; default :class:`FormulaLimits()`.

    Returns
    -------
    sympy.Expr
        A real scalar expression whose free symbols are among ``variables``.

    Raises
    ------
    TypeError
        ``text`` is not a string.
    FormulaError
        Anything not allowed, or a bound exceeded; one line naming ``field``.

    Examples
    --------
    >>> parse_formula("2*t^2 + sin(t)", ("t",))
    2*t**2 + sin(t)
    """
    tree, where = _checked_tree(text, tuple(variables), field, limits)
    return _Builder(tuple(variables), where).build(tree)


def check_formula(text, variables, *, field: str = "formula",
                  limits: FormulaLimits | None = None) -> None:
    """The checks of :func:`parse_formula` that need no sympy (whitelist, length, depth,
    exponents, constants): refuse a formula without importing sympy.

    Raises TypeError or FormulaError as :func:`parse_formula` does.
    """
    _checked_tree(text, tuple(variables), field, limits)


def _checked_tree(text, variables: tuple, field: str, limits: FormulaLimits | None):
    """(ast body, where) of a formula the checker accepts."""
    limits = FormulaLimits() if limits is None else limits
    if not isinstance(text, str):
        raise TypeError(f"{field} = {text!r}: expected a formula (a string) in "
                        f"{', '.join(variables)}")
    where = f"{field} = {_show(text)}"
    if len(text) > limits.length:
        raise FormulaError(where, f"{len(text)} characters; expected at most "
                           f"{limits.length} (raise limits.formula_length)")
    if not text.strip():
        raise FormulaError(where, f"empty; expected a formula in {', '.join(variables)}")
    try:
        # ^ is the power, as users write it (it has no other meaning in a formula)
        tree = ast.parse(text.replace("^", "**").strip(), mode="eval")
    except (SyntaxError, ValueError, MemoryError, RecursionError) as exc:
        reason = getattr(exc, "msg", None) or str(exc) or type(exc).__name__
        raise FormulaError(where, f"not a formula ({reason}); allowed: "
                           f"{_allowed(variables)}") from None
    _Checker(variables, limits, where).value(tree.body, 1)  # everything but sympy's part
    return tree.body, where


def _chain(node: ast.BinOp) -> tuple[str, list]:
    """a + b - c + ... or a * b / c * ... as (group, [(operator, operand node), ...]) from
    the left: one level of nesting however long (Python's ast nests it to the left),
    walked without recursion along the chain."""
    group = _GROUPS[_OPERATORS[type(node.op)]]
    steps = []
    while (isinstance(node, ast.BinOp) and type(node.op) in _OPERATORS
           and _GROUPS.get(_OPERATORS[type(node.op)]) == group):
        steps.append((_OPERATORS[type(node.op)], node.right))
        node = node.left
    steps.append(("add" if group == "sum" else "mul", node))
    return group, steps[::-1]


class _Checker:
    """Checks an ast against the whitelist and the bounds without sympy (a refusal costs
    no import), computing the float value of every constant subexpression: exponents
    are bounded, constants must stay finite and real as a run would evaluate them."""

    def __init__(self, variables, limits: FormulaLimits, where: str):
        self.variables = variables
        self.limits = limits
        self.where = where

    def refuse(self, what: str) -> FormulaError:
        return FormulaError(self.where, f"{what} not allowed; allowed: "
                            f"{_allowed(self.variables)}")

    def value(self, node, depth: int) -> float | None:
        """The float value of a constant ``node``, None where it depends on a variable."""
        if depth > self.limits.depth:
            raise FormulaError(self.where, f"nested deeper than {self.limits.depth} levels "
                               "(raise limits.formula_depth)")
        if isinstance(node, ast.Constant):
            value = node.value
            if isinstance(value, bool) or not isinstance(value, int | float):
                kind = "strings are" if isinstance(value, str | bytes) else (
                    f"the constant {value!r} is")
                raise self.refuse(kind)
            if isinstance(value, int) and value.bit_length() > 1024:
                raise FormulaError(self.where, f"the integer with {len(str(value))} digits "
                                   "overflows the float range")
            return self.finite(float(value))
        if isinstance(node, ast.Name):
            if node.id in self.variables:
                return None
            if node.id in CONSTANTS:
                return {"pi": math.pi, "E": math.e}[node.id]
            raise self.refuse(f"the name {node.id!r} is")
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            operand = self.value(node.operand, depth + 1)
            return None if operand is None else (
                -operand if isinstance(node.op, ast.USub) else operand)
        if isinstance(node, ast.BinOp):
            operator = _OPERATORS.get(type(node.op))
            if operator is None:
                raise self.refuse(f"the operator {_OPERATOR_SIGNS.get(type(node.op), '?')} is")
            if operator == "pow":
                return self.power(self.value(node.left, depth + 1),
                                  self.value(node.right, depth + 1))
            group, steps = _chain(node)
            values = [(op, self.value(operand, depth + 1)) for op, operand in steps]
            if any(v is None for _, v in values):
                return None
            return self.evaluate(lambda: _fold(values))
        if isinstance(node, ast.Call):
            name = node.func.id if isinstance(node.func, ast.Name) else None
            if name not in FUNCTIONS:
                raise self.refuse(f"calling {name!r} is" if name else
                                  "calling anything but a named function is")
            if node.keywords or any(isinstance(a, ast.Starred) for a in node.args):
                raise self.refuse("keyword or starred arguments are")
            if len(node.args) != FUNCTIONS[name]:
                raise FormulaError(self.where, f"{name} takes {FUNCTIONS[name]} "
                                   f"argument(s), got {len(node.args)}")
            args = [self.value(a, depth + 1) for a in node.args]
            if any(a is None for a in args):
                return None
            return self.evaluate(lambda: getattr(math, name)(*args))
        raise self.refuse(_describe(node))

    def power(self, base: float | None, exponent: float | None) -> float | None:
        if exponent is not None and abs(exponent) > self.limits.exponent:
            raise FormulaError(self.where, f"exponent {exponent:.6g} exceeds "
                               f"{self.limits.exponent:g} (raise limits.formula_exponent)")
        if base is None or exponent is None:
            return None
        try:
            return self.evaluate(lambda: base**exponent)
        except FormulaError as exc:
            if "overflows" in exc.problem:
                raise FormulaError(self.where, f"{base:.6g}**{exponent:.6g} overflows the "
                                   "float range (|c| > 1.8e308); expected finite "
                                   "numbers") from None
            raise

    def evaluate(self, compute) -> float:
        try:
            value = compute()
        except OverflowError:
            value = math.inf
        except ZeroDivisionError:
            raise FormulaError(self.where, "division by zero; expected a finite "
                               "formula") from None
        except ValueError:  # math domain error: log(-1), sqrt(-1), acos(2)
            raise FormulaError(self.where, "not a real number (a function outside its "
                               "domain); expected a real formula") from None
        if isinstance(value, complex):  # (-8) ** (1/3)
            raise FormulaError(self.where, f"not a real number ({value:.6g}); expected a "
                               "real formula")
        return self.finite(value)

    def finite(self, value: float) -> float:
        if not math.isfinite(value):
            raise FormulaError(self.where, "a constant overflows the float range "
                               "(|c| > 1.8e308); expected finite numbers")
        return value


def _fold(values) -> float:
    total = None
    for operator, value in values:
        if total is None:
            total = value
        elif operator == "add":
            total += value
        elif operator == "sub":
            total -= value
        elif operator == "mul":
            total *= value
        else:
            total /= value
    return total


class _Builder:
    """Builds the sympy expression of a tree :class:`_Checker` accepted."""

    def __init__(self, variables, where: str):
        import sympy

        self.sp = sympy
        self.symbols = {name: sympy.Symbol(name, real=True) for name in variables}
        self.where = where

    def build(self, node):
        expr = self._node(node)
        sp = self.sp
        if not isinstance(expr, sp.Expr) or expr.has(sp.I) or expr.has(sp.zoo) or any(
            p.base.is_number and p.base.is_negative and not p.exp.is_integer
            for p in expr.atoms(sp.Pow)
        ):
            raise FormulaError(self.where, f"not a real number ({expr}); expected a real "
                               "formula")
        for number in expr.atoms(sp.Number):  # constants sympy folded: 1e300*t*1e300
            if number.is_finite is False or not math.isfinite(float(abs(number))):
                raise FormulaError(self.where, "a constant overflows the float range "
                                   "(|c| > 1.8e308); expected finite numbers")
        return expr

    def _node(self, node):
        sp = self.sp
        if isinstance(node, ast.Constant):
            value = node.value
            return sp.Integer(value) if isinstance(value, int) else sp.Float(value)
        if isinstance(node, ast.Name):
            return self.symbols[node.id] if node.id in self.symbols else getattr(sp, node.id)
        if isinstance(node, ast.UnaryOp):
            operand = self._node(node.operand)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.BinOp):
            if isinstance(node.op, ast.Pow):
                return sp.Pow(self._node(node.left), self._node(node.right))
            group, steps = _chain(node)
            parts = []
            for operator, operand in steps:
                term = self._node(operand)
                parts.append(-term if operator == "sub" else
                             1 / term if operator == "div" else term)
            return sp.Add(*parts) if group == "sum" else sp.Mul(*parts)
        args = [self._node(a) for a in node.args]  # a call of a FUNCTIONS name
        return getattr(sp, node.func.id)(*args)


_OPERATORS = {ast.Add: "add", ast.Sub: "sub", ast.Mult: "mul", ast.Div: "div",
              ast.Pow: "pow"}
_GROUPS = {"add": "sum", "sub": "sum", "mul": "product", "div": "product"}
_OPERATOR_SIGNS = {ast.Mod: "%", ast.FloorDiv: "//", ast.MatMult: "@", ast.LShift: "<<",
                   ast.RShift: ">>", ast.BitOr: "|", ast.BitAnd: "&", ast.BitXor: "^"}
_DESCRIPTIONS = (
    (ast.Attribute, "attribute access (.name) is"),
    (ast.Subscript, "subscripts ([...]) are"),
    (ast.Lambda, "lambda is"),
    ((ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp), "comprehensions are"),
    ((ast.Compare, ast.BoolOp), "comparisons and and/or are"),
    (ast.IfExp, "conditional expressions are"),
    ((ast.Tuple, ast.List, ast.Set, ast.Dict), "tuples, lists, sets and dicts are"),
    (ast.NamedExpr, "assignments (:=) are"),
    (ast.JoinedStr, "strings are"),
    (ast.Starred, "starred expressions are"),
)


def _describe(node) -> str:
    for kinds, text in _DESCRIPTIONS:
        if isinstance(node, kinds):
            return text
    if isinstance(node, ast.UnaryOp):
        return "the operators not and ~ are"
    return f"{type(node).__name__} is"


# -- symbolic work within a budget ---------------------------------------------------------


def expression_size(expr, _cache: dict | None = None) -> int:
    """Nodes of ``expr`` as a tree (what ``lambdify`` prints), counted in DAG time."""
    cache = {} if _cache is None else _cache
    stack = [(expr, False)]
    while stack:
        node, ready = stack.pop()
        if node in cache:
            continue
        if ready or not node.args:
            cache[node] = 1 + sum(cache[a] for a in node.args)
        else:
            stack.append((node, True))
            stack.extend((a, False) for a in node.args if a not in cache)
    return cache[expr]


def _derivative_size(expr, symbol, sizes: dict, cache: dict) -> int:
    """Upper estimate of the nodes of sympy's d(expr)/d(symbol) before simplification.

    Sum rule: the terms' derivatives; product rule: one copy of the product per factor;
    ``b**e``: the power times (e' log b + e b'/b); a function: f'(a) times a'.
    """
    if expr in cache:
        return cache[expr]
    if symbol not in expr.free_symbols or not expr.args:
        size = 1
    else:
        total = expression_size(expr, sizes)
        parts = [_derivative_size(a, symbol, sizes, cache) for a in expr.args]
        if expr.is_Add:
            size = 1 + sum(parts)
        elif expr.is_Mul:
            size = 1 + sum(total + p for p in parts)
        else:  # Pow and functions: the whole again, its arguments, their derivatives
            size = 2 * total + sum(parts) + 8
    cache[expr] = size
    return size


def differentiate(expr, symbol, *, field: str = "formula",
                  limits: FormulaLimits | None = None):
    """d(expr)/d(symbol), refused before sympy computes it when it would be too large.

    Parameters
    ----------
    expr : sympy.Expr
    symbol : sympy.Symbol
    field : str
        Named in the message.
    limits : FormulaLimits, optional
        ``derivative_size`` bounds the estimated nodes of the result.

    Raises
    ------
    FormulaError
        The estimate exceeds ``limits.derivative_size``.
    """
    limits = FormulaLimits() if limits is None else limits
    estimate = _derivative_size(expr, symbol, {}, {})
    if estimate > limits.derivative_size:
        raise FormulaError(
            field, f"its derivative in {symbol} would have about {estimate:,} nodes; "
            f"expected at most {limits.derivative_size:,} (raise "
            "limits.formula_derivative_size)")
    return expr.diff(symbol)


def derivatives(expr, symbol, order: int, *, field: str = "formula",
                limits: FormulaLimits | None = None) -> list:
    """[expr, d expr, ..., d^order expr] in ``symbol``, each within the budget of
    :func:`differentiate`."""
    out = [expr]
    for _ in range(order):
        out.append(differentiate(out[-1], symbol, field=field, limits=limits))
    return out

"""A corpus of hostile formulas, one test each, through the command line in-process: each
is refused with exit 2 and one line, no code runs (the marker file is never created) and
nothing is written. Refusals happen while parsing, before any symbolic work; the time
each takes is printed by benchmarks/hostile_inputs.py (well under a second), and a
watchdog turns a hang into a failure here instead of a stuck suite."""

import re
import signal

import pytest
import yaml

from pathinvariant.cli import main

MARKER = "MARKER"  # replaced by a path in the test's tmp folder

#: name -> (formula in lam, what the one line says)
CORPUS = {
    "file-write": (f"lam + 0*len(open('{MARKER}', 'w').name)", "calling 'len' is not allowed"),
    "import": (f"__import__('os').system('touch {MARKER}')",
               "calling anything but a named function is not allowed"),
    "import-module": ("__import__('os')", "calling '__import__' is not allowed"),
    "eval": (f"eval(\"open('{MARKER}', 'w')\")", "calling 'eval' is not allowed"),
    "exec": (f"exec(\"open('{MARKER}', 'w')\")", "calling 'exec' is not allowed"),
    "getattr": ("getattr(lam, '__class__')", "calling 'getattr' is not allowed"),
    "attribute": ("lam.__class__.__mro__", "attribute access (.name) is not allowed"),
    "dunder-subclasses": ("().__class__.__bases__[0].__subclasses__()",
                          "calling anything but a named function is not allowed"),
    "dunder-name": ("__builtins__", "the name '__builtins__' is not allowed"),
    "lambda": (f"(lambda: open('{MARKER}', 'w'))()",
               "calling anything but a named function is not allowed"),
    "comprehension": (f"[open('{MARKER}', 'w') for i in (1,)][0]", "subscripts"),
    "generator": (f"next(open('{MARKER}', 'w') for i in (1,))",
                  "calling 'next' is not allowed"),
    "subscript": ("lam[0]", "subscripts ([...]) are not allowed"),
    "string-bomb": ("'a' * 10**9", "strings are not allowed"),
    "f-string": (f"f'{{open(\"{MARKER}\", \"w\")}}'", "strings are not allowed"),
    "walrus": ("(x := lam)", "assignments (:=) are not allowed"),
    "keyword-argument": ("sin(lam, evaluate=False)", "keyword or starred arguments"),
    "sympy-names": ("sympify('lam')", "calling 'sympify' is not allowed"),
    "sympy-integral": ("Integral(exp(lam**2), lam)", "calling 'Integral' is not allowed"),
    "factorial": ("factorial(10**6)", "calling 'factorial' is not allowed"),
    "unicode-lookalike": (f"\uff4f\uff50\uff45\uff4e('{MARKER}', 'w')",  # fullwidth open
                          "calling 'open' is not allowed"),
    "null-byte": ("lam\x00", "not a formula"),
    "exponent-tower": ("9**9**9**9", "exponent 3.8742e+08 exceeds 100"),
    "exponent-caret": ("2^2^2^2^2^2", "exponent 65536 exceeds 100"),
    "exponent-nested": ("((10**100)**100)**100", "1e+100**100 overflows the float range"),
    "exponent-symbolic": ("lam**(10**9)", "exponent 1e+09 exceeds 100"),
    "float-overflow": ("1e308 * 1e308", "a constant overflows the float range"),
    "huge-integer": ("9" * 400, "digits overflows the float range"),
    "nested-parentheses": ("(" * 300 + "lam" + ")" * 300, "too many nested parentheses"),
    "nested-calls": ("sin(" * 100 + "lam" + ")" * 100, "nested deeper than 32 levels"),
    "unary-chain": ("-" * 900 + "lam", "nested deeper than 32 levels"),
    "power-chain": ("lam" + "**lam" * 180, "nested deeper than 32 levels"),
    "derivative-bomb": ("*".join(f"sin({i}*lam)" for i in range(1, 80)),
                        "its derivative in {var} would have about"),
    "long": ("lam" + "+lam" * 100_000, "characters; expected at most 1000"),
    "complex": ("lam + 1j", "the constant 1j is not allowed"),
    "not-real": ("(-8)**(1/3) + lam", "not a real number"),
}


@pytest.fixture
def watchdog():
    """Fail (instead of hanging the suite) if a case runs for more than 20 s."""
    def alarm(signum, frame):
        raise TimeoutError("the case did not finish within 20 s")

    previous = signal.signal(signal.SIGALRM, alarm)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def _scenario(tmp_path, formula: str, where: str):
    formula = formula.replace(MARKER, str(tmp_path / "marker"))
    data = {"initial_state": {"position": [0.0, 0.0]}}
    if where == "path":
        data["path"] = {"type": "expression", "sigma": ["lam", formula], "domain": [0, 5]}
    else:
        data["path"] = {"type": "circle", "radius": 1.0}
        data["local_controller"] = {"eta2_reference": re.sub(r"\blam\b", "t", formula)}
    file = tmp_path / "hostile.yaml"
    file.write_text(yaml.safe_dump(data), encoding="utf-8")
    return file


@pytest.mark.parametrize("where", ["path", "speed"])
@pytest.mark.parametrize("name", list(CORPUS))
def test_hostile_formula_is_refused_and_runs_nothing(name, where, tmp_path, capsys, watchdog):
    formula, reason = CORPUS[name]
    file = _scenario(tmp_path, formula, where)
    out = tmp_path / "out"
    for argv in (["check", str(file)], ["run", str(file), "--out", str(out), "--duration",
                                        "0.1", "--no-figures"]):
        code = main(argv)
        stdout, stderr = capsys.readouterr()
        lines = stderr.splitlines()
        assert code == 2, (name, stdout, stderr)
        assert len(lines) == 1 and "Traceback" not in stderr, stderr
        field = ("path.sigma[1] = " if where == "path"
                 else "local_controller.eta2_reference = ")
        # the derivatives of a path are taken when it is built: "path (expression): ..."
        assert (f"error: {file}: {field}" in lines[0]
                or f"error: {file}: path (expression): sigma[1]: " in lines[0]), lines[0]
        assert reason.format(var="lam" if where == "path" else "t") in lines[0], lines[0]
    assert not (tmp_path / "marker").exists()
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["hostile.yaml"]


def test_a_refusal_does_no_symbolic_work(tmp_path):
    """The whitelist and bounds are checked before sympy is imported, for every formula
    of the scenario (sigma[0] is fine, sigma[1] is the tower)."""
    import subprocess
    import sys

    file = tmp_path / "s.yaml"
    file.write_text(yaml.safe_dump({
        "path": {"type": "expression", "sigma": ["lam", "9**9**9**9"], "domain": [0, 20]},
        "initial_state": {"position": [0, 0]}}))
    code = ("import sys; from pathinvariant.cli import main; "
            f"rc = main(['check', {str(file)!r}]); print(rc, 'sympy' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.stdout.split() == ["2", "False"], out.stderr


@pytest.mark.parametrize(("sections", "line"), [
    ({"path": {"type": "expression", "sigma": ["lam", "sin(lam"], "domain": [0, 5]}},
     "path.sigma[1] = 'sin(lam': not a formula ('(' was never closed); allowed: numbers, "
     "lam, pi, E, + - * / ^ **, parentheses and sin, "),
    ({"path": {"type": "expression", "sigma": ["2 *", "lam"], "domain": [0, 5]}},
     "path.sigma[0] = '2 *': not a formula (invalid syntax); allowed: numbers, lam, "),
    ({"path": {"type": "expression", "sigma": ["lam", "lam"], "implicit": "y1 -",
               "domain": [0, 5]}},
     "path.implicit = 'y1 -': not a formula (invalid syntax); allowed: numbers, y1, y2, "),
    ({"local_controller": {"speed_reference": "1 + (t"}},
     "local_controller.speed_reference = '1 + (t': not a formula ('(' was never closed); "
     "allowed: numbers, t, "),
    ({"local_controller": {"eta2_reference": "t t"}},
     "local_controller.eta2_reference = 't t': not a formula (invalid syntax); allowed: "),
])
def test_an_unparsable_formula_names_its_field_and_the_parsers_reason(sections, line, tmp_path,
                                                                      capsys):
    data = {"path": {"type": "circle", "radius": 1.0},
            "initial_state": {"position": [1.0, 0.0], "heading": 1.6}, **sections}
    file = tmp_path / "s.yaml"
    file.write_text(yaml.safe_dump(data), encoding="utf-8")
    assert main(["check", str(file)]) == 2
    assert capsys.readouterr().err.startswith(f"pathinvariant check: error: {file}: {line}")


def test_an_unparsable_formula_from_the_command_line_is_named_too(capsys):
    assert main(["check", "paper-local-circle", "--set",
                 "local_controller.eta2_reference=sin(t"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith(
        "pathinvariant check: error: command line: local_controller.eta2_reference = "
        "'sin(t': not a formula ('(' was never closed); allowed: numbers, t, "), err

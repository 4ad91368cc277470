"""The restricted expression parser (``liecontrol.symbolic._parse``): user text is never evaluated as Python.

References: the grammar in the module notes; SymPy's own reading of the same well-formed text (``sympy.sympify`` on
trusted literals in this test only) as the second method for the accepted expressions.
"""

from __future__ import annotations

import sympy as sp
import pytest

from liecontrol import SymbolicError
from liecontrol.cli import main
from liecontrol.symbolic._parse import MAX_DEPTH, MAX_LENGTH, parse_expression

y, r = sp.symbols("y r", real=True)
NAMES = {"y": y, "r": r}


@pytest.mark.parametrize("text, expected", [
    ("log(2*y/r)", sp.log(2 * y / r)),
    ("-y**2", -(y**2)),
    ("2^3^2", sp.Integer(2) ** 9),  # right-associative
    ("0.1", sp.Rational(1, 10)),  # decimals exactly
    ("1e-3*y", y / 1000),
    ("sqrt(1 - r^2/y^2)", sp.sqrt(1 - r**2 / y**2)),
    ("atan2(y, r) + pi", sp.atan2(y, r) + sp.pi),
    ("(y + r)*(y - r)", (y + r) * (y - r)),
    ("  3 * ell  ", 3 * sp.Symbol("ell", real=True)),
    ("1/(2*y)**3", 1 / (2 * y) ** 3),
    ("-+-y", y),
])
def test_accepts_the_grammar(text, expected):
    assert sp.simplify(parse_expression(text, names=NAMES) - expected) == 0


@pytest.mark.parametrize("text", ["log(2*y/r)", "y**2 - 3*r/7", "sin(y)*cos(r) + exp(-y)", "(y+1)**-2"])
def test_agrees_with_sympy_on_trusted_text(text):
    assert sp.simplify(parse_expression(text, names=NAMES) - sp.sympify(text, locals=NAMES)) == 0


INJECTIONS = [
    '__import__("os").system("echo PWNED")',
    "__import__('os')",
    "y.__class__",
    "(1).__class__.__bases__",
    "lambda: 0",
    "exec('1')",
    "eval('1')",
    "open('/etc/passwd')",
    "y[0]",
    "y if 1 else 2",
    "[y for y in ()]",
    "'text'",
    "globals()",
    "Symbol('y')",
    "y; import os",
    "y\nimport os",
    "_private",
    "a__b",
    "x.real",
    "y @ y",
    "y % 2",
    "y == 2",
    "2**10**10",
    "9" * 500,
    "1e100000",
    "(" * (MAX_DEPTH + 5) + "y" + ")" * (MAX_DEPTH + 5),
    "-" * (MAX_DEPTH + 5) + "y",
    "y+" * (MAX_LENGTH // 2 + 1) + "y",
    "",
    "   ",
    "y +",
    "log(",
    "log y",
    "sin",
    "unknown_function(y)",
    "1/0",
    "0**-1",
    "sqrt(1, 2)",
]


@pytest.mark.parametrize("text", INJECTIONS)
def test_refuses_everything_else(text, capfd):
    with pytest.raises(SymbolicError, match="`keep`"):
        parse_expression(text, "`keep`", names=NAMES)
    assert "PWNED" not in capfd.readouterr().out


def test_cli_keep_injection_is_refused_and_runs_nothing(capfd, tmp_path):
    """The issue's command: the shell command must not run; exit 2 with the parser's message."""
    marker = tmp_path / "PWNED"
    payload = f'ell=__import__("os").system("touch {marker}")'
    code = main(["brackets", "purcell-wall", "--closed-form", "--keep", payload])
    err = capfd.readouterr().err
    assert code == 2 and not marker.exists()
    assert "cannot parse" in err and "allowed" in err


@pytest.mark.parametrize("option", ["--at", "--param"])
def test_cli_at_and_param_injection_is_refused(option, capfd, tmp_path):
    marker = tmp_path / "PWNED"
    name = "y" if option == "--at" else "r"
    code = main(["brackets", "purcell-wall", "--closed-form", "--keep", "y", option,
                 f'{name}=__import__("os").system("touch {marker}")'])
    capfd.readouterr()
    assert code == 2 and not marker.exists()

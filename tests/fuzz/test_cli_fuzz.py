"""Property-based fuzzing of the ``liecontrol`` command line.

Hypothesis builds command lines for every subcommand from well-formed and malformed parts: bracket words
(words of the system's fields, unknown names, unbalanced or deeply nested brackets, unicode, empty), points
(``--at`` with unknown names, non-numbers, inf/nan/1e308/-0, long lists), parameters (``--param`` unknown,
negative, zero, conflicting, builder options), strokes (JSON files of wrong shapes, negative, huge or NaN
durations, not JSON at all), grids (``--vary`` with 0, 1 or huge counts, reversed ranges, unknown names),
options (``--depth``, ``--size``, ``--max-step``, ``--timeout``, ``--tol``, ``--format``, ``-o`` into missing
directories...).  Cheap systems (heisenberg, unicycle, martinet, chained, three-sphere) carry most cases, the
Purcell swimmers near a wall a few; the mix leans to input validation.

Property, for every command line (``tests/fuzz/_harness.py``, :func:`cli_problem`): ``liecontrol.cli.main``
returns an exit status in {0, 2, 3}, within the per-case time budget (``LIECONTROL_FUZZ_TIMEOUT``, 20 s) and
memory budget (3 GB of address space beyond the test process, ``LIECONTROL_FUZZ_MEMORY_GB``); no traceback,
no MemoryError; on 2 exactly one stderr line starting ``liecontrol: error:``, nothing on stdout and no file
created in the case's directory; on 3 the result printed and one ``liecontrol: error:`` line, the last (before
it only the command's one-line ``liecontrol: warning:`` notes); on 0 no error line.  Each case runs
in a child forked from the test process, in its own temporary directory, so that a case breaking a limit is a
failure naming its argv.  Failures are raised as classes named after their cause, so that hypothesis reports
distinct bugs separately (``report_multiple_bugs``).

``test_found_by_fuzzing`` keeps the minimal failing command lines hypothesis found as fixed cases of the same
property (separate from the generated examples, which a failing explicit example would stop).

Profiles (``fuzz_settings``): by default and with ``CI=true`` each test runs a fixed, derandomized set of
examples (the module under a minute on two cores; ``CI=true`` does not shrink failures, so a failing run stays
short); ``LIECONTROL_FUZZ=long`` runs ten times as many random examples with the example database;
``LIECONTROL_FUZZ_EXAMPLES=N`` sets the number per test.
"""

from __future__ import annotations

import json
import tempfile
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from tests.fuzz._harness import chance, check_cli, fuzz_settings, run_cli

# ---------------------------------------------------------------------------------------------------------
# the systems, as the command line names them


SYSTEMS = {
    "heisenberg": (("x", "y", "z"), ("f", "g"), (), ()),
    "unicycle": (("x", "y", "theta"), ("drive", "turn"), (), ()),
    "martinet": (("x", "y", "z"), ("f", "g"), (), ()),
    "chained": (("x1", "x2", "x3", "x4"), ("g1", "g2"), (), ("n",)),
    "three-sphere": (("x", "L1", "L2"), ("h1", "h2"), ("a", "mu"), ("L1", "L2", "a", "mu")),
    "purcell-wall-linearized": (("x", "y", "theta", "alpha_m", "alpha_p"), ("h_m", "h_p"),
                                ("L_m", "L_0", "L_p", "r", "mu"), ("L", "lam", "ratio", "nodes")),
}
SYSTEMS["purcell-wall"] = SYSTEMS["purcell-wall-linearized"]
"""name -> (state names, field names, parameter names, builder options)."""

CHEAP = ("heisenberg", "unicycle", "martinet", "chained", "three-sphere")
SYMBOLIC = ("heisenberg", "unicycle", "martinet", "chained", "three-sphere")
"""Systems whose closed forms take seconds at most; three-sphere's (the solve of a 4 x 4 system) only with a
``--timeout`` below the case's budget (the default is 60 s)."""
EXPENSIVE = ("purcell-wall-linearized", "purcell-wall")

BAD_SYSTEMS = ["", "nope", "Heisenberg", "heisenberg ", " heisenberg", "héisenberg", "heisen\u200bberg", "../heisenberg",
               "purcell", "chained-4", "-", "--", "systems", "💥"]

# ---------------------------------------------------------------------------------------------------------
# pieces of text


_CHARS = st.characters(blacklist_characters="\x00", blacklist_categories=("Cs",))
junk = st.text(_CHARS, max_size=12)
"""Any short text (no NUL: no operating system passes one in an argument)."""

NUMBERS = ["0", "-0", "0.0", "-0.0", "1", "-1", "2", "3", "0.5", "-0.5", "0.1", "1e-3", "-1e-3", "1e-9", "1e-20",
           "1e-300", "-1e-300", "5e-324", "1e-320", "1e6", "1e9", "1e300", "-1e300", "1e308", "-1e308", "1.8e308",
           "1e309", "inf", "-inf", "+inf", "Infinity", "nan", "NaN", "-nan", "1e", "e1", ".", "-", "+", "", " ", "abc",
           "1,5", "1..2", "0x1f", "1_0", "+1", ".5", "5.", "٣", "１", "½", "1/2", "--1", "3.14159", "True", "None",
           "9" * 400, "1" + "0" * 400, "0." + "0" * 400 + "1", "1e-" + "9" * 30, "(1)", "2*3", "1j"]

number = st.one_of(
    st.sampled_from(NUMBERS),
    st.integers(-(10**6), 10**6).map(str),
    st.floats(-10, 10, allow_nan=False).map(lambda v: f"{v:.4g}"),
    st.floats().map(repr),
)
"""A number as written on the command line, well-formed or not."""

small_int = st.one_of(st.sampled_from(["-1", "0", "1", "2", "3", "4", "100", "1e3", "1.5", "abc", "", "-0",
                                       "99999999999999999999"]), st.integers(-3, 6).map(str))


def names(valid, extra=()):
    """A name from ``valid`` (mostly), one of ``extra``, or junk."""
    return st.one_of(st.sampled_from(tuple(valid) or ("x",)), st.sampled_from(("q", "X", "x ", " x", "é", "", "__class__",
                                                                            "alpha", *extra)), junk)


def opt(flag, value):
    """``[flag, value]`` or ``[flag=value]``."""
    return st.tuples(st.booleans(), value).map(lambda t: [f"{flag}={t[1]}"] if t[0] else [flag, t[1]])


@st.composite
def assignments(draw, keys, values=number, max_parts=4):
    """``NAME=VALUE[,NAME=VALUE...]``, with malformed parts now and then; rarely a very long list."""
    if draw(st.integers(0, 30)) == 0:
        key = draw(keys)
        n = draw(st.sampled_from([200, 5000]))
        return ",".join(f"{key}{i if draw(st.booleans()) else ''}=1" for i in range(n))
    parts = []
    for _ in range(draw(st.integers(0, max_parts))):
        kind = draw(st.integers(0, 9))
        if kind <= 6:
            parts.append(f"{draw(keys)}={draw(values)}")
        elif kind == 7:
            parts.append(draw(keys))
        elif kind == 8:
            parts.append(f"={draw(values)}")
        else:
            parts.append(f"{draw(keys)}={draw(values)}={draw(values)}")
    return ",".join(parts)


# ---------------------------------------------------------------------------------------------------------
# bracket words


def well_formed_words(fields, max_leaves):
    leaf = st.sampled_from(fields)
    tree = st.recursive(leaf, lambda inner: st.tuples(inner, inner), max_leaves=max_leaves)
    return tree.map(_format)


def _format(tree):
    return tree if isinstance(tree, str) else f"[{_format(tree[0])},{_format(tree[1])}]"


@st.composite
def words(draw, fields, max_leaves=5):
    """A bracket word: mostly of the system's fields, sometimes malformed, unknown, unicode or deeply nested."""
    kind = draw(st.integers(0, 19))
    if kind <= 9:
        return draw(well_formed_words(fields, max_leaves))
    if kind == 10:  # unknown field
        return draw(well_formed_words((*fields, "q"), max_leaves).filter(lambda w: "q" in w))
    if kind == 11:  # right-nested, long
        n = draw(st.sampled_from([8, 12, 20]))
        return "[" * (n - 1) + fields[0] + "".join(f",{fields[-1]}]" for _ in range(n - 1))
    if kind == 12:  # huge nesting, unbalanced or balanced
        n = draw(st.sampled_from([100, 1000, 5000, 50000]))
        close = draw(st.sampled_from(["", "]" * n, "," + fields[-1] + "]" * n]))
        return "[" * n + fields[0] + close
    if kind == 13:  # whitespace and separators
        w = draw(well_formed_words(fields, 3))
        return draw(st.sampled_from([f" {w} ", w.replace(",", " , "), w.replace(",", ";"), w.replace("[", "("),
                                     w + ",", w + "]", "[" + w, w.replace(",", ",,"), w.replace(",", "\t,\n")]))
    if kind == 14:
        return draw(st.sampled_from(["", " ", "[]", "[,]", "[f]", "[f,g,h]", "[[f,g]]", "f g", "[f,[g]]", "]", "[",
                                     ",", "[f,g", "f,g]", "1", "[1,2]", "[f,-g]", "[f,g]]", "λ", "[ƒ,g]", "[f,\u200bg]",
                                     "[f,g]\x7f", "\\[f,g]"]))
    if kind == 15:  # a tuple-like literal (the API reads nested tuples, the command line only strings)
        return "(" + ", ".join(repr(f) for f in fields) + ")"
    return draw(junk)


# ---------------------------------------------------------------------------------------------------------
# files


PATHS = ["out.txt", "sub/out.txt", "missing/out.txt", "missing/deeper/out.txt", "sub", ".", "", " ", "existing.txt",
         "/nonexistent-liecontrol-dir/x.txt", "/proc/version", "/dev/null", "sub/", "out.png", "sub/plot.png",
         "missing/plot.png", "ünïcode.txt", "-", "a" * 300 + ".txt"]


def stroke_json():
    """The text of a ``--stroke`` file: stroke-like JSON of every shape, or not JSON at all."""
    dur = st.one_of(st.floats(-1e3, 1e3), st.sampled_from([0.0, -1.0, 1e300, -0.0, 1e-300, float("nan"), float("inf")]),
                    st.sampled_from(["1", None, [1], {}, True]))
    ctrl = st.one_of(st.floats(-10, 10), st.sampled_from([float("nan"), float("inf"), 1e300, "x", None, []]))
    row = st.lists(ctrl, min_size=0, max_size=4)
    obj = st.fixed_dictionaries(
        {"durations": st.one_of(st.lists(dur, max_size=5), dur), "controls": st.one_of(st.lists(row, max_size=5), row, ctrl)},
        optional={"inputs": st.one_of(st.lists(st.sampled_from(["f", "g", "drive", "turn", "g1", "g2", "h1", "h2",
                                                                 "q", "", "f"]), max_size=4), junk, st.none())},
    )
    text = obj.map(lambda d: json.dumps(d))
    return st.one_of(
        text, text, text,
        st.sampled_from(["", "{", "[]", "null", "1", '"x"', "{}", '{"durations": [1]}', '{"controls": [[1, 0]]}',
                         "NaN", "\xff\xfe", '{"durations": [1e999], "controls": [[1, 0]]}']),
        st.integers(1, 3).map(lambda k: json.dumps({"durations": [1.0] * (10**k * 30),
                                                    "controls": [[1.0, 0.0]] * (10**k * 30)})),
        junk,
    )


def _prepare(tmp: Path, files: dict[str, str]) -> None:
    (tmp / "sub").mkdir()
    (tmp / "existing.txt").write_text("old\n")
    for name, text in files.items():
        (tmp / name).write_text(text, encoding="utf-8", errors="surrogateescape")


def _run(argv, files=None):
    with tempfile.TemporaryDirectory(prefix="lcfuzz-") as tmp:
        _prepare(Path(tmp), files or {})
        out = run_cli(argv, cwd=Path(tmp))
        check_cli(out)


# ---------------------------------------------------------------------------------------------------------
# well-formed values, per system


def _fmt(v):
    return f"{v:.6g}"


def _range(lo, hi):
    return st.one_of(st.floats(lo, hi).map(_fmt), st.sampled_from([_fmt(lo), _fmt(hi), _fmt(0.5 * (lo + hi))]))


_ANY = st.one_of(st.sampled_from(["0", "-0", "1", "-1", "0.5", "-0.25", "2", "1e-300", "-1e-3", "0.1"]),
                 _range(-3.0, 3.0))
GOOD_AT = {
    "heisenberg": dict.fromkeys(("x", "y", "z"), _ANY),
    "unicycle": {"x": _ANY, "y": _ANY, "theta": _range(-7.0, 7.0)},
    "martinet": {"x": _ANY, "y": st.one_of(st.just("0"), _ANY), "z": _ANY},
    "chained": dict.fromkeys(("x1", "x2", "x3", "x4"), _ANY),
    "three-sphere": {"x": _ANY, "L1": _range(0.5, 3.0), "L2": _range(0.5, 3.0)},
    "purcell-wall-linearized": {"x": _ANY, "y": _range(0.3, 3.0), "theta": _range(-0.3, 0.3),
                                "alpha_m": _range(-1.2, 1.2), "alpha_p": _range(-1.2, 1.2)},
}
GOOD_AT["purcell-wall"] = GOOD_AT["purcell-wall-linearized"]
"""Coordinates, mostly inside each model's validity."""

GOOD_PARAM = {
    "chained": {"n": st.sampled_from(["4", "4", "5", "6", "4.0"])},
    "three-sphere": {"a": _range(0.01, 0.2), "mu": _range(0.1, 10.0)},
    "purcell-wall-linearized": {"r": _range(0.002, 0.05), "mu": _range(0.1, 10.0), "L_0": _range(0.5, 2.0),
                                "L_m": _range(0.5, 2.0), "L_p": _range(0.5, 2.0), "lam": _range(0.5, 2.0),
                                "L": _range(0.5, 2.0)},
}
GOOD_PARAM["purcell-wall"] = GOOD_PARAM["purcell-wall-linearized"]
"""Parameters and builder options, mostly meaningful values."""


@st.composite
def good_assignments(draw, table, max_parts=3):
    """``NAME=VALUE,...`` of distinct names of ``table``, each with one of its well-formed values."""
    if not table:
        return None
    keys = draw(st.lists(st.sampled_from(sorted(table)), min_size=1, max_size=max_parts, unique=True))
    return ",".join(f"{k}={draw(table[k])}" for k in keys)


# ---------------------------------------------------------------------------------------------------------
# a case: a system, and parts each well-formed or (at the case's rate) malformed


class Case:
    """Draws the parts of one command line; a part is malformed with the probability of the case's mode.

    Modes: clean (every part well-formed: the computation runs), one (one part in eight malformed: the
    validation of one option among valid others), chaos (half the parts malformed).
    """

    def __init__(self, draw, allow_expensive=True):
        self.draw = draw
        self.rate = draw(st.sampled_from([0, 0, 0, 0.125, 0.125, 0.5]))
        pool = [*CHEAP, *CHEAP, *CHEAP] + ([*EXPENSIVE] if allow_expensive else [])
        if self.bad():
            self.name = draw(st.one_of(st.sampled_from(BAD_SYSTEMS), junk))
        else:
            self.name = draw(st.sampled_from(pool))
        self.cheap = self.name not in EXPENSIVE
        self.states, self.fields, self.params, self.options = SYSTEMS.get(self.name, (("x", "y"), ("f", "g"), (), ()))
        self.groups: list[list[str]] = []

    def bad(self):
        return self.rate > 0 and chance(self.draw, self.rate)

    def part(self, good, bad):
        """Draw from ``bad`` at the case's rate, else from ``good``."""
        return self.draw(bad if self.bad() else good)

    def maybe(self, p=0.5):
        return chance(self.draw, p)

    def add(self, tokens):
        self.groups.append(list(tokens))

    def option(self, flag, good, bad=None):
        """``flag VALUE`` or ``flag=VALUE`` with a well-formed or malformed value."""
        value = self.part(good, bad if bad is not None else number)
        self.add(self.draw(opt(flag, st.just(value))))

    def common(self, formats, exclude=()):
        """``--at`` (well-formed: not naming ``exclude``), ``--param``, ``--format``, ``-o``, ``--quiet``."""
        at_good = {k: v for k, v in GOOD_AT.get(self.name, {}).items() if k not in exclude}
        bad_at = assignments(names(self.states, self.params))
        if self.maybe():
            self.add(["--at", self.part(good_assignments(at_good) if at_good else st.just("x=0"), bad_at)])
        if self.bad():  # a second --at, perhaps naming a coordinate again
            self.add(["--at", self.draw(st.one_of(bad_at, good_assignments(at_good) if at_good else bad_at))])
        param_good = GOOD_PARAM.get(self.name, {})
        pvals = st.one_of(number, st.sampled_from(["0", "-1", "1e-9", "2", "4", "12", "1e6", "100000"]))
        bad_param = assignments(names((*self.params, *self.options), self.states), pvals, max_parts=3)
        if param_good and self.maybe():
            self.add(["--param", self.part(good_assignments(param_good, 2), bad_param)])
        if self.bad():
            self.add(["--param", self.draw(bad_param)])
        if self.maybe(0.4):
            self.option("--format", st.sampled_from(formats), st.sampled_from(["pdf", "", "TEXT", "jsonl", "html5"]))
        if self.maybe(0.2):
            self.option("-o", st.sampled_from(["out.txt", "sub/out.txt"]), st.sampled_from(PATHS))
        if self.maybe(0.5):
            self.add(["--quiet"])

    def depth(self, flag="--depth", cap=None):
        cap = cap or (4 if self.cheap else 3)
        self.option(flag, st.integers(1, cap).map(str), st.one_of(small_int, st.sampled_from(["100", "7"])))

    def word(self, flag="--word", leaves=None):
        leaves = leaves or (5 if self.cheap else 3)
        self.add(self.draw(opt(flag, st.just(self.part(well_formed_words(self.fields, leaves), words(self.fields, leaves))))))

    def argv(self, command):
        groups = self.draw(st.permutations(self.groups)) if self.groups else []
        return [command, self.name, *(tok for g in groups for tok in g)]


# ---------------------------------------------------------------------------------------------------------
# subcommands


@st.composite
def rank_argv(draw):
    c = Case(draw)
    c.common(["text", "markdown", "html", "json"])
    if c.maybe():
        c.depth()
    if c.maybe(0.25):
        c.depth("--max-depth", cap=8 if c.cheap else 3)
    if c.maybe(0.25):
        c.option("--tol", st.sampled_from(["1e-8", "1e-6", "1e-10", "0.1"]))
    if c.cheap and c.maybe(0.15):
        c.add(["--exact"])
    if c.maybe(0.1):
        c.option("--figures", st.sampled_from(["figs", "sub/figs"]),
                 st.sampled_from(["sub", "missing/deeper/figs", "existing.txt", "/proc/x", ""]))
    if c.maybe(0.15):
        if c.name in SYMBOLIC:
            c.add(["--closed-form"])
        c.option("--keep", st.sampled_from(c.states), st.one_of(junk, st.sampled_from(["ell=log(2*y)", "ell=", "=y", "y,y",
                                                                                          "ell=1/0", "q"])))
        if c.maybe(0.3) or c.name == "three-sphere":
            c.option("--timeout", st.sampled_from(["5", "2"]), st.sampled_from(["-1", "nan", "inf", "1e-9", "abc"]))
    return c.argv("rank")


KEEP_EXPRESSIONS = ["ell=log(2*y)", "ell=x*y", "ell=" + "(" * 200 + "x" + ")" * 200, "ell=x**99999", "ell=1e999999",
                    "ell=exp(exp(exp(x)))", "x,y", "q", "", "ell=x;y", "ell=lambda: 0", "ell=[x]", "ell=x.real",
                    "ell=" + "x*" * 3000 + "x", "ell=9" + "9" * 5000, "ell=2**2**2**2**2", "ell=x^y^z", "ell=sin()"]


@st.composite
def brackets_argv(draw):
    c = Case(draw)
    closed = c.name in SYMBOLIC and c.maybe(0.3)
    c.common(["text", "markdown", "json"] + (["latex"] if closed else []))
    for _ in range(draw(st.integers(0, 3))):
        c.word()
    if c.maybe():
        c.depth()
    if closed:
        c.add(["--closed-form"])
        if c.maybe():
            good = st.sampled_from([*c.states, *c.params, "ell=x*y", "ell=log(2 + x**2)"]) if c.name != "chained" else \
                st.sampled_from(["x1", "x2", "x3,x4"])
            c.option("--keep", good, st.one_of(st.sampled_from(KEEP_EXPRESSIONS), junk))
        if c.maybe(0.3):
            c.add(["--det"])
        if c.maybe(0.3) or c.name == "three-sphere":
            c.option("--timeout", st.sampled_from(["5", "2"]), st.sampled_from(["-1", "nan", "inf", "1e-9", "1e300", "abc"]))
        if c.maybe(0.3):
            bad = assignments(names(c.states), st.one_of(number, st.sampled_from(
                ["a*b", "sin(t)", "x+", "2**1000", "1/0", "exp(1000)", "sqrt(-1)", "t**t**t"])))
            c.add(["--at", c.part(st.sampled_from([f"{c.states[0]}=a", f"{c.states[0]}=2*t", f"{c.states[-1]}=1/3"]), bad)])
        if c.maybe(0.3) and GOOD_PARAM.get(c.name):
            c.add(["--param", c.part(st.just("n=4"), st.sampled_from(["n=k", "n=", "n=1/0", "q=1", "n=4.5"]))])
    elif c.maybe(0.1):
        c.add(draw(st.sampled_from([["--det"], ["--keep", "x"], ["--timeout", "1"], ["--format", "latex"]])))
    return c.argv("brackets")


@st.composite
def stroke_argv(draw):
    c = Case(draw)
    c.common(["text", "markdown", "html", "json"])
    files = {}
    if c.maybe(0.5):
        c.word(leaves=4 if c.cheap else 2)
    else:
        m = len(c.fields)
        good = st.integers(1, 4).flatmap(lambda k: st.tuples(
            st.lists(st.floats(0.01, 2.0), min_size=k, max_size=k),
            st.lists(st.lists(st.floats(-1, 1), min_size=m, max_size=m), min_size=k, max_size=k))).map(
            lambda dc: json.dumps({"durations": dc[0], "controls": dc[1], **({"inputs": list(c.fields)} if dc[0][0] > 1 else {})}))
        files["stroke.json"] = c.part(good, stroke_json())
        c.add(["--stroke", c.part(st.just("stroke.json"), st.sampled_from(["missing.json", "sub", "", "existing.txt"]))])
        if c.maybe(0.05):
            c.add(["--word", c.fields[0]])
    if c.maybe(0.4):
        c.option("--amplitude", st.sampled_from(["0.1", "0.01", "0.3", "-0.1"]))
    if c.maybe(0.4):
        c.option("--order", st.integers(1, 3 if c.cheap else 2).map(str), st.sampled_from(["-1", "0", "abc", "1.5", "100"]))
    return c.argv("stroke"), files


@st.composite
def direction(draw, n):
    kind = draw(st.integers(0, 6))
    if kind <= 3:
        return ",".join(draw(st.lists(st.sampled_from(["0", "1", "-1", "0.5", "-0", "2"]), min_size=n, max_size=n)))
    if kind == 4:
        return ",".join(draw(st.lists(number, min_size=0, max_size=n + 2)))
    if kind == 5:
        return ",".join(["1"] * draw(st.sampled_from([0, 1, n - 1, n + 1, 10000])))
    return draw(st.sampled_from(["", ",", "0,0,0,0,0,0", ",".join(["0"] * n), "1;0;0", "(1,0,0)", "[1,0,0]", "nan,0,0"]))


def good_direction(n):
    return st.lists(st.sampled_from(["0", "1", "-1", "0.5", "-0", "2", "-0.3"]), min_size=n, max_size=n).filter(
        lambda v: any(float(x) for x in v)).map(",".join)


@st.composite
def synthesize_argv(draw):
    c = Case(draw)
    c.common(["text", "markdown", "json"])
    n = len(c.states)
    c.add(draw(opt("--direction", st.just(c.part(good_direction(n), direction(n))))))
    if c.maybe():
        c.option("--size", st.sampled_from(["1e-3", "0.01", "0.05", "-1e-3", "1e-4"]),
                 st.one_of(number, st.sampled_from(["1e6", "1e-300", "0", "1"])))
    if c.maybe(0.25):
        c.add(["--no-refine"])
    return c.argv("synthesize")


@st.composite
def steer_argv(draw):
    c = Case(draw, allow_expensive=False)
    c.common(["text", "markdown", "json"])
    table = GOOD_AT.get(c.name, {})
    target = {k: st.sampled_from(["0.05", "-0.05", "0.1", "0", "0.02"]) for k in table}
    for _ in range(1 if not c.bad() else draw(st.integers(0, 2))):
        bad = assignments(names(c.states), st.one_of(st.sampled_from(["1000", "1e300", "nan", "1e-9"]), number), max_parts=2)
        c.add(["--to", c.part(good_assignments(target, 2) if target else st.just("x=0.1"), bad)])
    if c.maybe():
        c.option("--max-step", st.sampled_from(["0.05", "0.1", "0.02"]), st.one_of(number, st.sampled_from(["1e-9", "1e-300"])))
    return c.argv("steer")


@st.composite
def vary(draw, keys):
    key = draw(keys)
    kind = draw(st.integers(0, 9))
    if kind <= 3:
        a, b = draw(st.sampled_from(["-1", "0", "0.1", "0.5", "1", "-0", "2"])), draw(st.sampled_from(["-1", "0", "0.2", "1", "3"]))
        count = draw(st.sampled_from(["", ":0", ":1", ":2", ":3", ":5", ":-1", ":1.5", ":abc", ":21"]))
        return f"{key}={a}:{b}{count}"
    if kind <= 5:
        return f"{key}=0:1:{draw(st.sampled_from(['10000000', '1000000000', '1e15', '99999999999999999999', '3000', '1e6']))}"
    if kind == 6:
        return f"{key}={draw(number)}:{draw(number)}:{draw(small_int)}"
    return draw(st.sampled_from([f"{key}", f"{key}=", f"{key}=1", f"{key}=1:2:3:4", f"={key}", f"{key}=1:", f"{key}=:1",
                                 f"{key}=1::3", f"{key}=0:1:3,{key}=0:1:3", "x=0:1:3 y=0:1:3", f"{key}=1:0:5",
                                 f"{key}=1:1:5"]))


def good_vary(c, axes):
    """``--vary`` over distinct state variables or parameters of ``c``'s system, inside its validity."""
    table = {**GOOD_AT.get(c.name, {}), **{k: v for k, v in GOOD_PARAM.get(c.name, {}).items() if k in c.params}}
    keys = sorted(table) or ["x"]
    return st.lists(st.sampled_from(keys), min_size=axes, max_size=axes, unique=True).flatmap(
        lambda ks: st.tuples(*[st.tuples(table.get(k, _ANY), table.get(k, _ANY),
                                         st.sampled_from(["", ":1", ":2", ":5", ":11"])).map(
            lambda t, k=k: f"{k}={t[0]}:{t[1]}{t[2]}") for k in ks]))


def _axes(c, count, keys):
    """``count`` well-formed ``--vary`` specs of ``c``'s system (each malformed at the case's rate); their names."""
    specs = c.draw(good_vary(c, min(count, len(GOOD_AT.get(c.name, {"x": 0})))))
    used = [sp.partition("=")[0] for sp in specs]
    for spec_ in specs:
        if c.bad():
            spec_ = c.draw(vary(keys))
        c.add(c.draw(opt("--vary", st.just(spec_))))
    if c.bad():
        c.add(c.draw(opt("--vary", vary(keys))))
    return used


@st.composite
def sweep_argv(draw):
    c = Case(draw)
    used = _axes(c, draw(st.integers(1, 3 if c.cheap else 2)), names((*c.states, *c.params), ("amplitude",)))
    c.common(["text", "json", "csv"], exclude=used)
    if c.maybe(0.25):
        c.word(leaves=3 if c.cheap else 2)
        if c.maybe():
            c.option("--amplitude", st.sampled_from(["0.1", "0.05", "-0.2"]))
        if c.maybe(0.2):
            c.add(["--vary", "amplitude=0.01:0.1:3"])
        if c.bad():
            c.depth()
    elif c.maybe(0.4):
        c.depth()
    if c.maybe(0.15):
        c.option("--plot", st.sampled_from(["plot.png", "sub/p.png"]),
                 st.sampled_from(["sub", "missing/plot.png", "p.pdf", "existing.txt", "", "/proc/p.png", "p", "."]))
    if c.maybe(0.1):
        c.option("--workers", st.sampled_from(["0"]), st.sampled_from(["-1", "-5", "abc", "1.5", "1e9"]))
    return c.argv("sweep")


LOCUS_DEPTH = {"chained": 3, "purcell-wall-linearized": 3, "purcell-wall": 3}
"""The least depth whose Hall basis has as many words as states (2 for the three-state systems)."""


@st.composite
def locus_argv(draw):
    c = Case(draw)
    used = _axes(c, 1 if not c.maybe(0.2) else 2, names((*c.states, *c.params)))
    c.common(["text", "json"], exclude=used)
    least = LOCUS_DEPTH.get(c.name, 2)
    if not c.bad():
        c.option("--depth", st.sampled_from([str(least), str(least + 1)]))
    elif c.maybe():
        c.option("--depth", st.just(str(least)), small_int)
    return c.argv("singular-locus")


@st.composite
def optimize_argv(draw):
    c = Case(draw, allow_expensive=False)
    c.common(["text", "markdown", "json"] + (["html"] if c.maybe(0.1) else []))
    n = len(c.states)
    table = GOOD_AT.get(c.name, {})
    if c.maybe():
        target = {k: st.sampled_from(["0.1", "-0.1", "0.05", "0"]) for k in table}
        c.add(["--to", c.part(good_assignments(target, 2) if target else st.just("x=0.1"),
                              assignments(names(c.states), st.sampled_from(["0.1", "nan", "1e300", "x"]), max_parts=2))])
        if c.bad():
            c.add(["--direction", draw(direction(n))])
    else:
        c.add(["--direction", c.part(good_direction(n), direction(n))])
        if not c.bad():
            c.option("--size", st.sampled_from(["0.1", "0.05", "-0.1"]), st.sampled_from(["0", "1e-300", "1e300", "nan", "abc"]))
    c.option("--segments", st.sampled_from(["2", "3", "4"]), st.sampled_from(["-1", "0", "1", "abc", "1e9", "100000"]))
    if c.maybe():
        c.option("--cost", st.sampled_from(["length", "effort", "metric"]), st.sampled_from(["time", "energy", ""]))
    if c.maybe(0.25):
        c.add(["--closed"])
    if c.maybe(0.25):
        s0 = c.states[0]
        c.add(["--bound", c.part(st.just(f"{s0}=-1:1"), st.one_of(st.sampled_from(
            [f"{s0}=1:-1", f"{s0}=0:0", "q=-1:1", f"{s0}=-1", f"{s0}=nan:1", f"{s0}=-inf:inf", f"{s0}=-1:1:2"]), junk))])
    for flag, good in (("--input-bound", ["1", "2", "0.5"]), ("--margin", ["0", "0.01"]), ("--total-time", ["1", "3", "0.5"])):
        if c.maybe(0.2):
            c.option(flag, st.sampled_from(good), st.sampled_from(["0", "-1", "1e-300", "1e300", "nan", "inf", "abc"]))
    if c.maybe(0.25):
        c.option("--durations", st.sampled_from(["equal", "free"]), st.sampled_from(["random", ""]))
    if c.maybe(0.25):
        c.option("--starts", st.sampled_from(["1", "2"]), st.sampled_from(["-1", "0", "1000000"]))
    if c.maybe(0.25):
        c.option("--substeps", st.sampled_from(["1", "2", "4"]), st.sampled_from(["-1", "0", "1000000000"]))
    if c.maybe(0.1):
        c.option("--figures", st.sampled_from(["figs"]), st.sampled_from(["missing/figs", "existing.txt", "/proc/f"]))
    return c.argv("optimize")


TOKENS = ["rank", "brackets", "stroke", "synthesize", "steer", "optimize", "sweep", "singular-locus", "paper", "systems",
          "heisenberg", "--at", "--param", "--word", "--depth", "--format", "-o", "--quiet", "--debug-not", "-h", "--",
          "-", "--help", "x=1", "[f,g]", "--vary", "x=0:1:3", "--closed-form", "--jit-not", "--to", "--direction",
          "1,0,0", "--size", "-1", "--stroke", "--keep", "--timeout", "--max-step", "-x", "--unknown", "="]


@st.composite
def loose_argv(draw):
    """Tokens in any order: unknown commands, options without values, stray arguments, help."""
    return draw(st.lists(st.one_of(st.sampled_from(TOKENS), junk), min_size=0, max_size=6))


# ---------------------------------------------------------------------------------------------------------
# the tests


@fuzz_settings(50)
@given(rank_argv())
def test_rank(argv):
    _run(argv)


@fuzz_settings(60)
@given(brackets_argv())
def test_brackets(argv):
    _run(argv)


@fuzz_settings(30)
@given(stroke_argv())
def test_stroke(case):
    argv, files = case
    _run(argv, files)


@fuzz_settings(30)
@given(synthesize_argv())
def test_synthesize(argv):
    _run(argv)


@fuzz_settings(30)
@given(steer_argv())
def test_steer(argv):
    _run(argv)


@fuzz_settings(50)
@given(sweep_argv())
def test_sweep(argv):
    _run(argv)


@fuzz_settings(30)
@given(locus_argv())
def test_singular_locus(argv):
    _run(argv)


@fuzz_settings(15)
@given(optimize_argv())
def test_optimize(argv):
    _run(argv)


@fuzz_settings(40)
@given(loose_argv())
def test_loose_tokens(argv):
    if "paper" in argv and not {"-h", "--help"} & set(argv) and "-o" in argv:
        argv = [t for t in argv if t != "paper"]  # reproducing a paper is minutes of work, not a fuzz case
    _run(argv)


# ---------------------------------------------------------------------------------------------------------
# minimal failures hypothesis found, kept as fixed cases of the same property


FOUND = [
    # exit 3 with nothing printed: the closed form that failed its check is not shown (and the parameter `a`
    # doubles as the new symbol of --at x=a)
    pytest.param(["brackets", "three-sphere", "--word", "h1", "--at", "x=a", "--closed-form"], id="closed-form-exit-3-no-result"),
    # exit 2, but the --figures directory was created before the arguments were checked
    pytest.param(["optimize", "heisenberg", "--to", "z=0.1", "--figures", "figs", "--segments", "0"], id="optimize-figures-dir-left"),
    # exit 1: ValueError (NaN axis limits) drawing the figures
    pytest.param(["optimize", "three-sphere", "--at", "L2=3", "--to", "L1=-0.1", "--segments", "4", "--substeps", "1",
                  "--figures", "figs"], id="optimize-figures-nan-limits"),
    # over the case's time budget: a tolerance that keeps the rank below full climbs to depth 6, which the
    # instructions budget admits (27 s on two cores; depth 6 alone 20 s)
    pytest.param(["rank", "purcell-wall-linearized", "--tol", "0.1"], id="rank-loose-tol-depth-6-slow"),
]


@pytest.mark.parametrize("argv", FOUND)
def test_found_by_fuzzing(argv):
    _run(argv)

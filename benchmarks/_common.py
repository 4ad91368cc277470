"""Helpers shared by the benchmark scripts: machine note, timing medians, memory, subprocess scenarios, tables.

Nothing here is specific to one benchmark. The scripts import it as a sibling
module (``benchmarks/`` is put on ``sys.path`` by each script), so they run as
``python benchmarks/<script>.py`` from the repository root, or are imported
(``main(argv) -> int``) by ``benchmarks/run.py`` and the tests.

* machine: :func:`machine_lines` (CPU model, cores, Python, library versions,
  load average);
* timing: :func:`timed`, :func:`median_min_time`, :func:`time_per_call`
  (blocks long enough for the clock, median over repeats), :func:`time_once`;
* memory: :func:`rss_kib`, :func:`peak_rss_kib` (``VmRSS`` / ``VmHWM`` of
  ``/proc/self/status``, ``getrusage`` elsewhere);
* scenarios in a fresh process: :func:`run_scenario` runs
  ``module.function(**kwargs)`` in a new Python interpreter (so no cache of
  this process helps it, and its peak RSS is its own) with a time budget, and
  returns its JSON result with the child's peak RSS;
* output: :class:`Table` (fixed-width text and Markdown), :class:`Target`
  (measured against a goal, with ratios to peers), and :data:`RECORDER`, which
  collects every table and target printed so that ``run.py`` can write the
  final summary and the Markdown file.
"""

from __future__ import annotations

import importlib
import inspect
import json
import os
import platform
import resource
import signal
import statistics
import subprocess
import sys
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np

BENCH_DIR = Path(__file__).resolve().parent
ROOT = BENCH_DIR.parent

PACKAGES: tuple[str, ...] = ("liecontrol", "casadi", "numpy", "scipy", "sympy")

# --------------------------------------------------------------------------- machine


def cpu_model() -> str:
    """The CPU model from ``/proc/cpuinfo`` (``platform.processor()`` elsewhere)."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown CPU"


def cores() -> int:
    """CPUs this process may run on (the affinity mask where known)."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def load_average() -> tuple[float, float, float] | None:
    """The 1, 5 and 15 minute load averages, or None where unknown."""
    try:
        return os.getloadavg()
    except (AttributeError, OSError):
        return None


def load_text() -> str:
    """``"1.02, 0.87, 0.55 (1/5/15 min) on 2 CPUs"``."""
    load = load_average()
    head = "n/a" if load is None else ", ".join(f"{v:.2f}" for v in load) + " (1/5/15 min)"
    return f"{head} on {cores()} CPUs"


def version(package: str) -> str:
    """Installed version of ``package`` (distribution metadata, else the module's ``__version__``)."""
    try:
        return metadata.version(package)
    except metadata.PackageNotFoundError:
        pass
    mod = sys.modules.get(package)
    return str(getattr(mod, "__version__", "not installed")) if mod else "not installed"


def machine_lines(packages: Sequence[str] = PACKAGES) -> list[str]:
    """The machine note: platform, CPU model, cores, load average; Python and library versions."""
    vers = " | ".join(f"{p} {version(p)}" for p in packages)
    return [
        f"machine : {platform.platform()} | {cpu_model()} | {cores()} CPUs | load avg {load_text().split(' on ')[0]}",
        f"versions: Python {platform.python_version()} | {vers}",
    ]


def print_header(title: str) -> None:
    """Print a script's title, underlined, and the machine note."""
    print(title)
    print("=" * len(title))
    for line in machine_lines():
        print(line)


def machine_info(packages: Sequence[str] = PACKAGES) -> dict[str, Any]:
    """The machine note as a dictionary (for the Markdown output)."""
    return {
        "date": time.strftime("%Y-%m-%d %H:%M %Z"),
        "platform": platform.platform(),
        "cpu": cpu_model(),
        "cores": cores(),
        "python": platform.python_version(),
        "versions": {p: version(p) for p in packages},
        "load": load_average(),
    }


def supports(func: Callable[..., Any], name: str = "jit") -> bool:
    """Whether ``func`` takes a keyword ``name`` (e.g. ``jit``): the suite passes it only then."""
    try:
        return name in inspect.signature(func).parameters
    except (TypeError, ValueError):
        return False


def c_compiler() -> str | None:
    """The C compiler liecontrol's native compilation would use, or None (read-only use of liecontrol._compile)."""
    try:
        from liecontrol import _compile

        return _compile.compiler()
    except Exception:  # noqa: BLE001 - a benchmark note, never an error
        return None


# --------------------------------------------------------------------------- timing


def timed(fn: Callable[[], Any]) -> tuple[float, Any]:
    """Wall time of one call of ``fn`` (seconds) and its result."""
    t = time.perf_counter()
    out = fn()
    return time.perf_counter() - t, out


def median_min_time(fn: Callable[[], Any], repeat: int) -> tuple[float, float, Any]:
    """Median and minimum wall time of ``repeat`` calls (the caller warms up), and the last result."""
    times, out = [], None
    for _ in range(max(1, repeat)):
        dt, out = timed(fn)
        times.append(dt)
    return statistics.median(times), min(times), out


def median_time(fn: Callable[[], Any], repeat: int) -> tuple[float, Any]:
    """Median wall time of ``repeat`` calls (the caller warms up), and the last result."""
    t, _, out = median_min_time(fn, repeat)
    return t, out


def time_per_call(fn: Callable[[], Any], repeat: int, min_block: float = 0.005) -> float:
    """Median wall time of one call of ``fn``, in seconds.

    Calls are timed in blocks long enough for the clock (at least
    ``min_block`` seconds, as ``timeit`` does); the median over ``repeat``
    blocks, divided by the block size, is returned. One warm-up call first.
    """
    fn()
    number = 1
    while True:
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        elapsed = time.perf_counter() - t0
        if elapsed >= min_block or number >= 1 << 20:
            break
        number *= 2 if elapsed <= 0 else max(2, min(10, int(1.2 * min_block / elapsed) + 1))
    samples = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        samples.append((time.perf_counter() - t0) / number)
    return statistics.median(samples)


def time_once(fn: Callable[[], Any], repeat: int) -> float:
    """Median wall time of ``repeat`` single calls of ``fn`` (after one warm-up call), seconds."""
    fn()
    samples = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


# --------------------------------------------------------------------------- memory


def _status_kib(key: str) -> int | None:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith(key + ":"):
                    return int(line.split()[1])
    except (OSError, ValueError, IndexError):
        pass
    return None


def _maxrss_kib(who: int) -> int | None:
    try:
        value = resource.getrusage(who).ru_maxrss
    except (OSError, ValueError):
        return None
    return value // 1024 if sys.platform == "darwin" else value  # bytes on macOS, KiB on Linux


def rss_kib() -> int | None:
    """Resident set size of this process now, KiB (``VmRSS``)."""
    return _status_kib("VmRSS")


def peak_rss_kib() -> int | None:
    """Peak resident set size of this process, KiB (``VmHWM``, else ``getrusage``)."""
    value = _status_kib("VmHWM")
    return value if value is not None else _maxrss_kib(resource.RUSAGE_SELF)


def children_peak_rss_kib() -> int | None:
    """Largest peak RSS of the terminated, waited-for child processes (e.g. a process pool's workers), KiB."""
    return _maxrss_kib(resource.RUSAGE_CHILDREN)


def fmt_mib(kib: float | None) -> str:
    """KiB as ``"123.4 MiB"`` (``"-"`` for None)."""
    return "-" if kib is None else f"{kib / 1024:.1f} MiB"


# --------------------------------------------------------------------------- scenarios in a fresh process

_MARKER = "@@BENCH-RESULT@@ "

_BOOT = (
    "import sys; sys.path.insert(0, sys.argv[1]); import _common; "
    "sys.exit(_common._child_main(sys.argv[2], sys.argv[3], sys.argv[4]))"
)


@dataclass
class ScenarioResult:
    """Outcome of :func:`run_scenario`.

    ``status`` is ``"ok"``, ``"timeout"`` (the budget was exceeded; the child
    was killed) or ``"error"`` (``error`` has the end of its stderr).
    ``value`` is the dictionary the scenario function returned. Memory in KiB:
    ``baseline_rss`` after the imports, ``peak_rss`` the child's peak
    (``VmHWM``), ``children_peak_rss`` its largest own child (a pool worker).
    """

    status: str
    wall: float
    value: dict[str, Any] = field(default_factory=dict)
    error: str = ""
    import_time: float | None = None
    baseline_rss: int | None = None
    peak_rss: int | None = None
    children_peak_rss: int | None = None

    @property
    def ok(self) -> bool:
        return self.status == "ok"


def run_scenario(
    module: str,
    function: str,
    kwargs: Mapping[str, Any] | None = None,
    *,
    timeout: float,
    env: Mapping[str, str] | None = None,
) -> ScenarioResult:
    """Run ``module.function(**kwargs)`` in a fresh Python process and return its result.

    ``module`` is a module of ``benchmarks/`` (e.g. ``"bench_rank"``);
    ``function`` returns a JSON-serialisable dictionary. The child imports the
    module first (timed as ``import_time``), records its RSS, calls the
    function, and reports the dictionary with its peak RSS. After ``timeout``
    seconds the child and everything it started (its process group) is
    killed and the status is ``"timeout"``.
    """
    child_env = {**os.environ, "MPLBACKEND": "Agg", **(env or {})}
    cmd = [sys.executable, "-c", _BOOT, str(BENCH_DIR), module, function, json.dumps(dict(kwargs or {}))]
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=child_env,
        cwd=str(ROOT),
        start_new_session=True,  # its own process group, so that a timeout ends its compilers too
    )
    try:
        out, err = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            proc.kill()
        proc.communicate()
        return ScenarioResult("timeout", time.perf_counter() - t0)
    wall = time.perf_counter() - t0
    payload = None
    for line in out.splitlines():
        if line.startswith(_MARKER):
            payload = json.loads(line[len(_MARKER):])
    if proc.returncode != 0 or payload is None:
        tail = (err or out).strip().splitlines()[-6:]
        return ScenarioResult("error", wall, error=" | ".join(tail) or f"exit code {proc.returncode}")
    return ScenarioResult(
        "ok",
        wall,
        value=payload["value"],
        import_time=payload["import_time"],
        baseline_rss=payload["baseline_rss"],
        peak_rss=payload["peak_rss"],
        children_peak_rss=payload["children_peak_rss"],
    )


def _child_main(module: str, function: str, kwargs_json: str) -> int:
    """Entry point of the child process of :func:`run_scenario`."""
    t0 = time.perf_counter()
    mod = importlib.import_module(module)
    import_time = time.perf_counter() - t0
    baseline = rss_kib()
    value = getattr(mod, function)(**json.loads(kwargs_json))
    payload = {
        "value": value,
        "import_time": import_time,
        "baseline_rss": baseline,
        "peak_rss": peak_rss_kib(),
        "children_peak_rss": children_peak_rss_kib(),
    }
    sys.stdout.flush()
    print(_MARKER + json.dumps(payload, default=float), flush=True)
    return 0


# --------------------------------------------------------------------------- progress


def progress(iterable: Iterable[Any], desc: str, total: int | None = None) -> Iterable[Any]:
    """A tqdm progress bar on stderr, shown only on a terminal (runs in tests and logs stay quiet)."""
    from tqdm import tqdm

    return tqdm(iterable, desc=desc, total=total, file=sys.stderr, disable=None, leave=False, dynamic_ncols=True)


# --------------------------------------------------------------------------- formatting


def fmt_time(seconds: float | None) -> str:
    """Seconds in a readable unit: ``"812 µs"``, ``"3.05 ms"``, ``"1.42 s"``, ``"-"`` for None."""
    if seconds is None:
        return "-"
    if seconds != seconds:  # NaN
        return "n/a"
    a = abs(seconds)
    if a >= 100:
        return f"{seconds:,.0f} s"
    if a >= 1:
        return f"{_sig3(seconds)} s"
    if a >= 1e-3:
        return f"{_sig3(seconds * 1e3)} ms"
    return f"{_sig3(seconds * 1e6)} µs"


def _sig3(value: float) -> str:
    """Three significant digits, trailing zeros kept (``1.00``, ``35.8``, ``622``)."""
    if value == 0:
        return "0"
    text = f"{value:.3g}"
    if "e" in text:
        return text
    digits = sum(ch.isdigit() for ch in text.lstrip("-0.").replace(".", ""))
    if digits >= 3 or abs(value) >= 100:
        return text
    return f"{value:.{len(text.split('.')[1]) + 3 - digits if '.' in text else 3 - digits}f}"


def fmt_ratio(ratio: float | None) -> str:
    """``"0.42x"`` (``"-"`` for None)."""
    if ratio is None or ratio != ratio:
        return "-"
    return f"{ratio:.3g}x" if ratio < 1000 else f"{ratio:,.0f}x"


@dataclass
class Table:
    """A table printed as fixed-width text and written as Markdown.

    The first column is left-aligned, the others right-aligned; ``notes`` are
    printed below the table.
    """

    title: str
    headers: Sequence[str]
    rows: list[Sequence[str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)

    def add(self, *cells: Any) -> None:
        self.rows.append([str(c) for c in cells])

    def text(self) -> str:
        cells = [list(map(str, self.headers)), *[list(map(str, r)) for r in self.rows]]
        ncol = len(self.headers)
        widths = [max(len(r[i]) if i < len(r) else 0 for r in cells) for i in range(ncol)]

        def fmt(row: Sequence[str]) -> str:
            row = list(row) + [""] * (ncol - len(row))
            return " | ".join(f"{v:<{w}}" if i == 0 else f"{v:>{w}}" for i, (v, w) in enumerate(zip(row, widths)))

        line = "-" * (sum(widths) + 3 * (ncol - 1))
        out = [self.title, line, fmt(self.headers), line, *(fmt(r) for r in self.rows), line]
        out.extend(self.notes)
        return "\n".join(out)

    def markdown(self) -> str:
        def esc(v: str) -> str:
            return str(v).replace("|", "\\|")

        out = [f"**{self.title}**", "", "| " + " | ".join(esc(h) for h in self.headers) + " |"]
        out.append("|" + "|".join([":---"] + ["---:"] * (len(self.headers) - 1)) + "|")
        for r in self.rows:
            out.append("| " + " | ".join(esc(c) for c in r) + " |")
        if self.notes:
            out.append("")
            out.extend(f"- {esc(n).strip()}" for n in self.notes)
        return "\n".join(out)


@dataclass
class Target:
    """A target of the performance issue: a measured time against a goal, with ratios to peers.

    ``measured`` and ``goal`` in seconds (or, with ``unit`` other than
    ``"s"``, in that unit); lower is better. ``peers`` maps a peer's label to
    the ratio ours / peer (< 1: liecontrol is faster). ``extrapolated`` marks a
    value scaled from a smaller run (``--quick``).
    """

    name: str
    measured: float | None
    goal: float
    peers: dict[str, float | None] = field(default_factory=dict)
    note: str = ""
    unit: str = "s"
    extrapolated: bool = False
    source: str = ""

    @property
    def status(self) -> str:
        if self.measured is None or self.measured != self.measured:
            return "not measured"
        return "MET" if self.measured <= self.goal else "NOT MET"

    def fmt_value(self, value: float | None) -> str:
        if self.unit == "s":
            return fmt_time(value)
        return "-" if value is None else f"{value:.3g} {self.unit}"


class Recorder:
    """Everything the scripts printed, for ``run.py``: tables (by script) and targets."""

    def __init__(self) -> None:
        self.tables: list[tuple[str, Table]] = []
        self.targets: list[Target] = []
        self.values: dict[str, Any] = {}
        self.script = ""

    def clear(self) -> None:
        self.__init__()


RECORDER = Recorder()


def emit(table: Table, *, show: bool = True) -> None:
    """Print ``table`` (unless ``show`` is False: the script prints its own format) and record it."""
    if show:
        print(table.text(), flush=True)
    RECORDER.tables.append((RECORDER.script, table))


def record_target(target: Target) -> Target:
    """Record a target for the final summary."""
    target.source = target.source or RECORDER.script
    RECORDER.targets.append(target)
    return target


def target_table(targets: Sequence[Target], title: str = "Targets") -> Table:
    """The table of targets: measured, target, MET / NOT MET, ratios to the peers."""
    table = Table(title, ["target", "measured", "goal", "status", "ours / peer", "note"])
    for t in targets:
        peers = "; ".join(f"{fmt_ratio(r)} vs {label}" for label, r in t.peers.items()) or "-"
        measured = t.fmt_value(t.measured) + (" (extrapolated)" if t.extrapolated and t.measured is not None else "")
        table.add(t.name, measured, "<= " + t.fmt_value(t.goal), t.status, peers, t.note)
    table.notes.append(
        "ours / peer: < 1 means liecontrol is faster; times are medians over repeats; 'extrapolated' values are "
        "scaled from a smaller --quick run"
    )
    return table


def ensure_path() -> None:
    """Put ``benchmarks/`` on ``sys.path`` (for sibling imports such as ``numpy_purcell``)."""
    if str(BENCH_DIR) not in sys.path:
        sys.path.insert(0, str(BENCH_DIR))


def swimmer_states(n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` valid states ``(x, y, theta, alpha_m, alpha_p)`` of the Purcell swimmer, every point well above the wall.

    With unit links the lowest tip is at least 0.4 above the wall (≫ r = 0.01).
    """
    return np.column_stack(
        [
            rng.uniform(-1, 1, n),
            rng.uniform(1.5, 3.0, n),
            rng.uniform(-0.3, 0.3, n),
            rng.uniform(-0.8, 0.8, n),
            rng.uniform(-0.8, 0.8, n),
        ]
    )

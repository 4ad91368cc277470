"""Running one fuzz case in a forked child under a wall-clock and a memory bound, and judging its outcome.

Every case (a command line for ``liecontrol.cli.main`` or a call of the public API) runs in a child forked
from the test process: the child inherits the imported, warmed-up modules (fast: no interpreter start), sets
``RLIMIT_AS`` to its current address space plus :data:`MEMORY_BYTES`, moves into the case's own directory,
sends its file descriptors 1 and 2 to capture files (so output written by C code is seen too), restores
Python's default warning filters (a user sees warnings on stderr; pytest would record them), runs the case
and sends back a summary.  The parent waits at most the case's time budget, then kills the child's process
group.  A case that runs out of time or memory, dies of a signal or cannot report is therefore a failure
naming its argv, never a crash or hang of the test runner.

The properties themselves (:func:`check_cli`, :func:`check_api`) and the hypothesis profiles
(:func:`fuzz_settings`) are shared by the fuzz modules; the regression corpus uses the same runner.
"""

from __future__ import annotations

import dataclasses
import faulthandler
import io
import math
import os
import pickle
import re
import resource
import shutil
import signal
import sys
import tempfile
import time
import traceback
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

CASE_TIMEOUT = float(os.environ.get("LIECONTROL_FUZZ_TIMEOUT", "20"))
"""Wall-clock budget of one case, in seconds."""

WORK_BUDGET = os.environ.get("LIECONTROL_FUZZ_BUDGET", "instructions=2e6")
"""The library's budget of work inside a case (``$LIECONTROL_BUDGET`` of the child, unless that is set): the
default 1e7 SX instructions admits legitimate computations of tens of seconds (a depth-6 rank test of the
swimmer, reached by ``rank purcell-wall-linearized --tol 0.1``), longer than :data:`CASE_TIMEOUT`; with 2e6
they are refused by the budget, which is the bound this suite checks, instead of running out of time."""

MEMORY_BYTES = int(float(os.environ.get("LIECONTROL_FUZZ_MEMORY_GB", "3")) * 2**30)
"""Address space a case may add to what the test process already has (``RLIMIT_AS`` of its child)."""

TRACEBACK = re.compile(r"Traceback \(most recent call last\)|^\s+File \"", re.MULTILINE)
ERROR_PREFIX = "liecontrol: error:"
WARNING_PREFIX = "liecontrol: warning:"


def _prewarm() -> None:
    """Import once in the parent what many cases need, so that children do not pay for it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot  # noqa: F401
    import sympy  # noqa: F401

    import liecontrol  # noqa: F401
    import liecontrol.cli  # noqa: F401
    import liecontrol.report  # noqa: F401
    import liecontrol.symbolic  # noqa: F401
    import swimmers  # noqa: F401


_prewarm()


# --------------------------------------------------------------------------------------------------------
# the outcome of one case


@dataclasses.dataclass
class Outcome:
    """What one case did, as seen from outside."""

    label: str
    value: Any = None
    exception: str | None = None
    exception_module: str | None = None
    message: str = ""
    traceback: str = ""
    where: str = ""
    warnings: list[tuple[str, str]] = dataclasses.field(default_factory=list)
    stdout: str = ""
    stderr: str = ""
    elapsed: float = 0.0
    timed_out: bool = False
    signal: int | None = None
    lost: str | None = None
    hang: str = ""
    created: list[str] = dataclasses.field(default_factory=list)
    exc_object: BaseException | None = None
    argv: list[str] | None = None
    cwd: str | None = None

    def describe(self) -> str:
        parts = [self.label, f"after {self.elapsed:.2f} s"]
        if self.timed_out:
            parts.append(f"TIMED OUT (budget {CASE_TIMEOUT:g} s)")
        if self.signal is not None:
            parts.append(f"killed by signal {self.signal} ({signal.Signals(self.signal).name})")
        if self.lost:
            parts.append(f"no report from the child: {self.lost}")
        if self.exception:
            parts.append(f"raised {self.exception}: {self.message[:500]}")
            if self.where:
                parts.append(f"at {self.where}")
        elif not (self.timed_out or self.signal or self.lost):
            parts.append(f"returned {self.value!r}"[:300])
        if self.created:
            parts.append(f"files created: {self.created}")
        if self.stderr:
            parts.append("stderr:\n" + _clip(self.stderr))
        if self.hang:
            parts.append("where it hung:\n" + _clip(self.hang, 3000))
        if self.traceback:
            parts.append("traceback:\n" + _clip(self.traceback, 3000))
        return "\n".join(parts)


def _clip(text: str, n: int = 1500) -> str:
    return text if len(text) <= n else text[: n // 2] + "\n[...]\n" + text[-n // 2:]


def _vm_bytes() -> int:
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmSize:"):
                return int(line.split()[1]) * 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def _show_warning(message, category, filename, lineno, file=None, line=None):  # noqa: ANN001
    sys.stderr.write(warnings.formatwarning(message, category, filename, lineno, line))


def _default_warnings() -> None:
    """Python's own warning filters and printing, as a user running ``liecontrol`` has them."""
    warnings.resetwarnings()
    for action, category in (("ignore", ResourceWarning), ("ignore", ImportWarning),
                             ("ignore", PendingDeprecationWarning), ("ignore", DeprecationWarning)):
        warnings.filterwarnings(action, category=category)
    warnings.filterwarnings("default", category=DeprecationWarning, module="__main__")
    warnings.showwarning = _show_warning


def _library_frame(tb: Any) -> str:
    """The innermost frame of the traceback inside liecontrol or swimmers (else the innermost one)."""
    frames = traceback.extract_tb(tb)
    for fr in reversed(frames):
        if f"{os.sep}liecontrol{os.sep}" in fr.filename or f"{os.sep}swimmers{os.sep}" in fr.filename:
            return f"{Path(fr.filename).parent.name}/{Path(fr.filename).name}:{fr.lineno} in {fr.name}"
    if frames:
        fr = frames[-1]
        return f"{Path(fr.filename).name}:{fr.lineno} in {fr.name}"
    return ""


def _summarise(value: Any) -> Any:
    """A picklable summary of a returned value (the value itself when small and picklable)."""
    try:
        data = pickle.dumps(value)
    except Exception:  # noqa: BLE001 - a summary only
        return repr(value)[:2000]
    return value if len(data) < 2_000_000 else repr(value)[:2000]


def _child(fn: Callable[[], Any], cwd: Path, capture: Path, memory: int, timeout: float,
           record_warnings: bool) -> None:
    """Body of the forked child; never returns."""
    code = 0
    try:
        os.setpgid(0, 0)
        hang = open(capture / "hang", "w")  # noqa: SIM115
        faulthandler.dump_traceback_later(timeout, exit=True, file=hang)
        out = os.open(capture / "stdout", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        err = os.open(capture / "stderr", os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        os.dup2(out, 1)
        os.dup2(err, 2)
        sys.stdin = open(0, encoding="utf-8", closefd=False)  # noqa: SIM115
        sys.stdout = io.TextIOWrapper(open(1, "wb", buffering=0, closefd=False), encoding="utf-8",
                                      write_through=True)
        sys.stderr = io.TextIOWrapper(open(2, "wb", buffering=0, closefd=False), encoding="utf-8",
                                      write_through=True, errors="backslashreplace")
        sys.__stdout__, sys.__stderr__ = sys.stdout, sys.stderr
        os.chdir(cwd)
        os.environ.setdefault("LIECONTROL_BUDGET", WORK_BUDGET)
        _default_warnings()
        limit = _vm_bytes() + memory
        hard = resource.getrlimit(resource.RLIMIT_AS)[1]
        if hard == resource.RLIM_INFINITY or hard > limit:
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        report: dict[str, Any] = {}
        caught: list[warnings.WarningMessage] = []
        start = time.perf_counter()
        try:
            if record_warnings:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always")
                    value = fn()
            else:
                value = fn()
            report["value"] = _summarise(value)
        except BaseException as exc:  # noqa: BLE001 - everything is reported to the parent
            report["exception"] = type(exc).__qualname__
            report["exception_module"] = type(exc).__module__
            try:
                report["message"] = str(exc)[:5000]
            except Exception:  # noqa: BLE001
                report["message"] = "<str() failed>"
            report["traceback"] = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))[-20000:]
            report["where"] = _library_frame(exc.__traceback__)
            try:
                report["exc_object"] = pickle.dumps(exc)
            except Exception:  # noqa: BLE001 - the class is still known by name
                pass
        report["elapsed"] = time.perf_counter() - start
        report["warnings"] = [(w.category.__name__, str(w.message)[:1000]) for w in caught]
        faulthandler.cancel_dump_traceback_later()
        sys.stdout.flush()
        sys.stderr.flush()
        try:
            data = pickle.dumps(report)
        except Exception:  # noqa: BLE001 - the value may not pickle after all
            report["value"] = repr(report.get("value"))[:2000]
            data = pickle.dumps(report)
        (capture / "report.tmp").write_bytes(data)
        os.replace(capture / "report.tmp", capture / "report")
    except BaseException:  # noqa: BLE001
        code = 70
        try:
            os.write(2, traceback.format_exc().encode())
        except Exception:  # noqa: BLE001
            pass
    finally:
        os._exit(code)


def _listing(root: Path) -> set[str]:
    out = set()
    for dirpath, dirnames, filenames in os.walk(root):
        rel = os.path.relpath(dirpath, root)
        for name in [*dirnames, *filenames]:
            out.add(os.path.normpath(os.path.join(rel, name)))
    return out


def run_isolated(fn: Callable[[], Any], label: str, *, cwd: Path | None = None, timeout: float | None = None,
                 memory: int | None = None, record_warnings: bool = False) -> Outcome:
    """Run ``fn()`` in a forked child (in ``cwd``, a fresh temporary directory by default) and describe it.

    The files that appear in ``cwd`` while the case runs are listed in :attr:`Outcome.created`.
    """
    timeout = CASE_TIMEOUT if timeout is None else timeout
    memory = MEMORY_BYTES if memory is None else memory
    own_cwd = cwd is None
    work = Path(tempfile.mkdtemp(prefix="lcfuzz-")) if own_cwd else Path(cwd)
    capture = Path(tempfile.mkdtemp(prefix="lcfuzz-capture-"))
    before = _listing(work)
    sys.stdout.flush()
    sys.stderr.flush()
    start = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # "fork() in a multi-threaded process"
        pid = os.fork()
    if pid == 0:  # pragma: no cover - the child
        _child(fn, work, capture, memory, timeout, record_warnings)
    outcome = Outcome(label=label)
    deadline = start + timeout + 5.0
    try:
        # wait without reaping: while the child is a zombie its pid (and process group id) cannot be reused,
        # so the group killed below is the child's own (its grandchildren, e.g. symbolic time-limit workers)
        while os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is None:
            if time.perf_counter() > deadline:
                outcome.timed_out = True
                break
            time.sleep(0.002)
    finally:
        _kill_group(pid)
        _, status = os.waitpid(pid, 0)
    outcome.elapsed = time.perf_counter() - start
    if status is not None and os.WIFSIGNALED(status):
        outcome.signal = os.WTERMSIG(status)
    outcome.stdout = _read(capture / "stdout")
    outcome.stderr = _read(capture / "stderr")
    outcome.hang = _read(capture / "hang")
    if outcome.hang.strip():
        outcome.timed_out = True
    report_file = capture / "report"
    if report_file.exists():
        try:
            report = pickle.loads(report_file.read_bytes())
        except Exception as exc:  # noqa: BLE001
            outcome.lost = f"unreadable report ({exc!r})"
        else:
            for key in ("value", "exception", "exception_module", "message", "traceback", "where", "warnings"):
                if key in report:
                    setattr(outcome, key, report[key])
            outcome.elapsed = report.get("elapsed", outcome.elapsed)
            if "exc_object" in report:
                try:
                    outcome.exc_object = pickle.loads(report["exc_object"])
                except Exception:  # noqa: BLE001 - judged by its class name then
                    outcome.exc_object = None
    elif not outcome.timed_out and outcome.signal is None:
        code = os.WEXITSTATUS(status) if status is not None and os.WIFEXITED(status) else status
        outcome.lost = f"the child exited with {code} without a report"
    outcome.created = sorted(_listing(work) - before)
    shutil.rmtree(capture, ignore_errors=True)
    if own_cwd:
        shutil.rmtree(work, ignore_errors=True)
    return outcome


def _kill_group(pid: int) -> None:
    """SIGKILL the child ``pid`` (not yet reaped) and its process group."""
    for kill in (os.killpg, os.kill):
        try:
            kill(pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass


def _read(path: Path) -> str:
    try:
        return path.read_bytes().decode("utf-8", errors="backslashreplace")
    except OSError:
        return ""


# --------------------------------------------------------------------------------------------------------
# the command line


def run_cli(argv: Sequence[str], *, cwd: Path | None = None, timeout: float | None = None) -> Outcome:
    """``liecontrol.cli.main(argv)`` in an isolated child; :attr:`Outcome.value` is the exit status.

    A ``SystemExit`` (argparse's ``--help``) counts as the exit status it carries, as for the console script.
    """
    argv = list(argv)
    out = run_isolated(lambda: _main(argv), f"liecontrol {_shell(argv)}", cwd=cwd, timeout=timeout)
    out.argv, out.cwd = argv, None if cwd is None else str(cwd)
    return out


def _main(argv: list[str]) -> Any:
    from liecontrol.cli import main

    try:
        return main(argv)
    except SystemExit as exc:
        return 0 if exc.code is None else exc.code


def _shell(argv: Sequence[str]) -> str:
    import shlex

    return " ".join(shlex.quote(a) for a in argv)


def stderr_lines(text: str) -> list[str]:
    """The non-blank lines of ``text``, split where a terminal breaks them (at newlines only: a message may
    quote a name holding other characters that ``str.splitlines`` counts as line ends)."""
    return [ln for ln in text.replace("\r\n", "\n").split("\n") if ln.strip()]


class CaseFailure(AssertionError):
    """A fuzz case broke a property (subclassed per cause, so that hypothesis reports distinct bugs apart)."""


_FAILURE_CLASSES: dict[str, type[CaseFailure]] = {}


def failure(cause: str, detail: str) -> CaseFailure:
    """A :class:`CaseFailure` of a class named after ``cause`` (one class per distinct cause)."""
    name = "Fuzz_" + re.sub(r"\W+", "_", cause).strip("_")[:120]
    cls = _FAILURE_CLASSES.get(name)
    if cls is None:
        cls = _FAILURE_CLASSES[name] = type(name, (CaseFailure,), {"__module__": __name__})
    return cls(f"[{cause}]\n{detail}")


def cli_problem(out: Outcome, allowed: Sequence[int] = (0, 2, 3)) -> tuple[str, str] | None:
    """The first property of the command line that ``out`` breaks, as (cause, explanation), or None.

    Properties: the case finishes within its time and memory budget; ``main`` returns (never raises) an exit
    status in ``allowed``; no traceback and no MemoryError on stderr.  Status 2: nothing on stdout, exactly one
    stderr line, which starts with ``liecontrol: error:``, and no file created.  Status 3: the result printed
    (stdout or the output file) and exactly one ``liecontrol: error:`` line on stderr, the last one; other lines
    only the command's one-line ``liecontrol: warning:`` notes.  Status 0: no ``liecontrol: error:`` line.
    """
    if out.timed_out:
        where = hang_where(out.hang)
        return f"timeout{' in ' + where if where else ''}", "the case ran over its time budget"
    if out.signal is not None:
        return f"signal {out.signal}", "the case died of a signal"
    if out.lost:
        return "lost", out.lost
    if out.exception:
        return f"raised {out.exception} at {out.where}", "main() raised instead of returning a status"
    status = out.value
    err = stderr_lines(out.stderr)
    if "MemoryError" in out.stderr:
        return "MemoryError", "MemoryError reported"
    if status == 1:
        first = err[0] if err else ""
        m = re.search(r"(?:internal )?error: (\w+)", first)
        return f"exit 1 {m.group(1) if m else first[:60]}", "exit status 1 (a bug)"
    if status not in allowed:
        return f"exit {status}", f"exit status {status} not in {tuple(allowed)}"
    if TRACEBACK.search(out.stderr):
        return f"traceback with exit {status}", "a traceback on stderr"
    errors = [ln for ln in err if ln.startswith(ERROR_PREFIX)]
    if status == 2:
        if out.stdout.strip():
            return "exit 2 with stdout", "exit status 2 but something on stdout"
        if len(err) != 1:
            return f"exit 2 with {len(err)} stderr lines", f"exit status 2 needs exactly one stderr line, got {len(err)}"
        if not err[0].startswith(ERROR_PREFIX):
            return "exit 2 bad stderr line", f"the stderr line does not start with {ERROR_PREFIX!r}"
        if out.created:
            return "exit 2 created files", f"files written on failure: {out.created}"
    if status == 3:
        others = [ln for ln in err[:-1] if not ln.startswith(WARNING_PREFIX)]
        if len(errors) != 1 or not err[-1].startswith(ERROR_PREFIX) or others:
            return (f"exit 3 with {len(errors)} error lines", f"exit status 3 needs exactly one stderr line "
                    f"starting with {ERROR_PREFIX!r}, the last (before it only {WARNING_PREFIX!r} lines)")
        if not out.stdout.strip() and not out.created:
            return "exit 3 without a result", "exit status 3 but no result printed"
    if status == 0 and errors:
        return "exit 0 with an error line", f"exit status 0 but stderr has {ERROR_PREFIX!r} lines"
    return None


def check_cli(out: Outcome, allowed: Sequence[int] = (0, 2, 3)) -> None:
    """Raise a :func:`failure` (named after the cause) when ``out`` breaks a property of :func:`cli_problem`.

    An internal error (status 1) is run again with ``--debug``, so that the failure shows the traceback and is
    named after the exception and the line of liecontrol or swimmers it came from.
    """
    problem = cli_problem(out, allowed)
    if problem is None:
        return
    cause, why = problem
    detail = f"{why}\n{out.describe()}"
    if out.value == 1 and out.argv is not None:
        again = run_cli(["--debug", *out.argv], cwd=Path(out.cwd) if out.cwd and Path(out.cwd).is_dir() else None)
        if again.exception:
            cause = f"exit 1 {again.exception} at {again.where}"
            detail += f"\n\nwith --debug:\n{again.traceback[-4000:]}"
    raise failure(cause, detail)


def hang_where(dump: str) -> str:
    """The innermost liecontrol or swimmers frame of the first thread of a faulthandler dump, e.g.
    ``liecontrol/_words.py:123 in word_depth`` (the whole innermost frame when none is the project's)."""
    frames = re.findall(r'File "([^"]+)", line (\S+) in (\S+)', dump.split("\n\n")[0])
    for path, line, func in frames:
        if f"{os.sep}liecontrol{os.sep}" in path or f"{os.sep}swimmers{os.sep}" in path:
            return f"{Path(path).parent.name}/{Path(path).name}:{line} in {func}"
    return f"{Path(frames[0][0]).name}:{frames[0][1]} in {frames[0][2]}" if frames else ""


# --------------------------------------------------------------------------------------------------------
# the Python API


def _nonfinite(value: Any, depth: int = 0) -> str | None:
    """Where a returned value holds NaN (or inf), e.g. ``'.x_final'``, or None."""
    if depth > 6:
        return None
    if isinstance(value, float):
        return "" if not math.isfinite(value) else None
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "fc" and value.size and not np.all(np.isfinite(value)):
            return ""
        return None
    if isinstance(value, (list, tuple)):
        for i, v in enumerate(value[:1000]):
            w = _nonfinite(v, depth + 1)
            if w is not None:
                return f"[{i}]{w}"
        return None
    if isinstance(value, dict):
        for k, v in list(value.items())[:1000]:
            w = _nonfinite(v, depth + 1)
            if w is not None:
                return f"[{k!r}]{w}"
        return None
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        for f in dataclasses.fields(value):
            w = _nonfinite(getattr(value, f.name, None), depth + 1)
            if w is not None:
                return f".{f.name}{w}"
    return None


def api_problem(out: Outcome, allowed_errors: tuple[type, ...], *, nan_ok: Callable[[Any], bool] | None = None
                ) -> tuple[str, str] | None:
    """The first property of a public API call that ``out`` breaks, as (cause, explanation), or None.

    Properties: the call finishes within the time and memory budget; it returns, or raises an instance of
    ``allowed_errors`` (by default the documented classes: ``InvalidInputError`` and the computation errors);
    a returned value holds no NaN or inf unless it is flagged (``nan_ok(value)`` true, e.g. not converged).
    """
    if out.timed_out:
        where = hang_where(out.hang)
        return f"timeout{' in ' + where if where else ''}", f"the call ran over its {CASE_TIMEOUT:g} s budget"
    if out.signal is not None:
        return f"signal {out.signal}", "the call died of a signal"
    if out.lost:
        return "lost", out.lost
    if out.exception:
        exc = getattr(out, "exc_object", None)
        if exc is not None and isinstance(exc, allowed_errors):
            return None
        if exc is None and out.exception in {c.__name__ for c in allowed_errors}:
            return None
        return (f"{out.exception} at {out.where}",
                f"raised {out.exception_module}.{out.exception}, not one of "
                f"{', '.join(c.__name__ for c in allowed_errors)}")
    where = _nonfinite(out.value)
    if where is not None and not (nan_ok and nan_ok(out.value)):
        return f"non-finite result of {out.label.split('(')[0]}", f"a non-finite number in the result at {where!r}"
    return None


def check_api(out: Outcome, allowed_errors: tuple[type, ...] | None = None, *,
              nan_ok: Callable[[Any], bool] | None = None) -> None:
    """Raise a :func:`failure` when ``out`` breaks a property of :func:`api_problem`."""
    if allowed_errors is None:
        allowed_errors = DOCUMENTED_ERRORS
    problem = api_problem(out, allowed_errors, nan_ok=nan_ok)
    if problem is not None:
        cause, why = problem
        raise failure(cause, f"{why}\n{out.describe()}")


def _documented() -> tuple[type, ...]:
    import liecontrol as lc

    return (lc.InvalidInputError, lc.SimulationError, lc.SteeringError, lc.ConvergenceError,
            lc.SimplificationTimeout)


DOCUMENTED_ERRORS = _documented()
"""What the public API may raise: bad input, failed computations, missed tolerances, symbolic time-outs."""


# --------------------------------------------------------------------------------------------------------
# hypothesis profiles and drawing


def chance(draw, p):
    """True with probability about ``p`` (a power of 1/2 at or above it): all of ``log2(1/p)`` booleans true.

    Booleans, because hypothesis draws integers with a bias to small values (``integers(0, 999) >= 900`` is true
    about 4 % of the time, not 10 %); like booleans, this shrinks towards False.
    """
    from hypothesis import strategies as st

    return all(draw(st.booleans()) for _ in range(max(1, math.floor(math.log2(1 / p) + 1e-9))))


def fuzz_settings(ci_examples: int, long_examples: int | None = None) -> Any:
    """The hypothesis settings of one fuzz test, from the profile the environment chooses.

    - ``CI=true``: ``ci_examples`` derandomized examples (the same on every run, reproducible locally), no
      database, no shrinking (a failure is reported as generated, so that a failing run stays short: shrinking
      examples that run into the per-case time budget can take hypothesis' own limit of five minutes).
    - default (a local run): the same examples, shrunk to a minimal argv when they fail.
    - ``LIECONTROL_FUZZ=long``: ``long_examples`` (default ten times ``ci_examples``) random examples, with
      the example database (``.hypothesis/``) and shrinking.

    ``LIECONTROL_FUZZ_EXAMPLES=N`` sets the number of examples of every test.  There is no deadline: the
    per-case budget is :data:`CASE_TIMEOUT`.
    """
    from hypothesis import HealthCheck, Phase, settings

    long = os.environ.get("LIECONTROL_FUZZ", "").lower() == "long"
    ci = os.environ.get("CI", "").lower() in ("1", "true", "yes") and not long
    n = (long_examples if long_examples is not None else 10 * ci_examples) if long else ci_examples
    if os.environ.get("LIECONTROL_FUZZ_EXAMPLES"):
        n = int(os.environ["LIECONTROL_FUZZ_EXAMPLES"])
    phases = [Phase.explicit, Phase.reuse, Phase.generate, Phase.target]
    if not ci:
        phases.append(Phase.shrink)
    return settings(
        max_examples=n,
        deadline=None,
        derandomize=not long,
        database=settings.default.database if long else None,
        phases=phases,
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much,
                               HealthCheck.function_scoped_fixture, HealthCheck.large_base_example],
        report_multiple_bugs=True,
        print_blob=long,
    )

"""Paper reproductions: the plugin contract, its records, and the registry ``liecontrol.papers``.

A package that reproduces a paper on ``liecontrol`` models registers an entry point in the group
``liecontrol.papers`` whose object is an instance of a :class:`PaperPlugin` subclass::

    [project.entry-points."liecontrol.papers"]
    my-paper = "mypkg.paper:PAPER"

``liecontrol paper [NAME] -o DIR [--quick]`` loads it with :func:`load_paper`, calls its
:meth:`~PaperPlugin.reproduce` and prints the claims' verdict and the files of the returned
:class:`PaperResult`; it knows nothing else about the plugin.
"""

from __future__ import annotations

import abc
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from functools import lru_cache
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path
from typing import Any, overload

from ._errors import InvalidInputError, UnknownPaperError

__all__ = ["Claim", "PaperResult", "PaperPlugin", "available_papers", "load_paper", "ENTRY_POINT_GROUP"]

ENTRY_POINT_GROUP = "liecontrol.papers"
"""The entry-point group of paper reproductions."""


@dataclass(frozen=True)
class Claim:
    """One claim of a paper and what the model says about it.

    Attributes
    ----------
    id : str
        Short identifier, unique within the paper (e.g. ``"h3"``, ``"theorem"``).
    claim : str
        The claim, in words.
    paper : str
        The printed value or formula (text).
    model : str or float
        The model's value (text or number).
    agrees : bool
        Whether the claim, as printed, holds on the model.
    evidence : str
        What was computed, on which model, the numbers and the independent check.
    """

    id: str
    claim: str
    paper: str
    model: str | float
    agrees: bool
    evidence: str

    def to_dict(self) -> dict[str, Any]:
        """The record as a JSON-serialisable dict.

        Returns
        -------
        dict
            ``{"id", "claim", "paper", "model", "agrees", "evidence"}``; ``model`` a ``str`` or a ``float``,
            ``agrees`` a ``bool``.
        """
        model = self.model if isinstance(self.model, str) else float(self.model)
        return {"id": self.id, "claim": self.claim, "paper": self.paper, "model": model,
                "agrees": bool(self.agrees), "evidence": self.evidence}


@dataclass(frozen=True, eq=False)
class PaperResult(Sequence):
    """What :meth:`PaperPlugin.reproduce` returns: the claims checked and the files written.

    A ``PaperResult`` is also the sequence of its claims (``len``, iteration, indexing, and equality with
    a list or tuple of :class:`Claim`), so code written for a ``reproduce`` that returned the list of
    claims keeps working.

    Attributes
    ----------
    claims : sequence of Claim
        The claims, in the paper's order (stored as a tuple).
    files : sequence of path
        Every file written, in the order written (stored as a tuple of :class:`pathlib.Path`).
    """

    claims: tuple[Claim, ...]
    files: tuple[Path, ...] = ()

    def __post_init__(self) -> None:
        claims = tuple(self.claims)
        bad = [type(c).__name__ for c in claims if not isinstance(c, Claim)]
        if bad:
            raise InvalidInputError(f"`claims` must be liecontrol.Claim records, got {', '.join(sorted(set(bad)))}")
        object.__setattr__(self, "claims", claims)
        object.__setattr__(self, "files", tuple(Path(f) for f in self.files))

    @property
    def agreeing(self) -> int:
        """The number of claims that agree with the model."""
        return sum(1 for c in self.claims if c.agrees)

    def to_dict(self) -> dict[str, Any]:
        """The result as a JSON-serialisable dict.

        Returns
        -------
        dict
            ``{"claims": [claim dicts], "files": [paths as str]}``.
        """
        return {"claims": [c.to_dict() for c in self.claims], "files": [str(f) for f in self.files]}

    # the sequence of claims
    def __len__(self) -> int:
        return len(self.claims)

    @overload
    def __getitem__(self, index: int) -> Claim: ...

    @overload
    def __getitem__(self, index: slice) -> tuple[Claim, ...]: ...

    def __getitem__(self, index):
        return self.claims[index]

    def __iter__(self) -> Iterator[Claim]:
        return iter(self.claims)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, PaperResult):
            return self.claims == other.claims and self.files == other.files
        if isinstance(other, (list, tuple)):
            return list(self.claims) == list(other)
        return NotImplemented

    def __hash__(self) -> int:
        return hash((self.claims, self.files))


class PaperPlugin(abc.ABC):
    """Base class of a paper reproduction found through the entry-point group ``liecontrol.papers``.

    A subclass states which paper it reproduces and implements :meth:`reproduce`. The rules a subclass
    follows (the command ``liecontrol paper`` and :func:`load_paper` rely on them):

    1. ``name`` is the entry point's name: lower case, words joined by ``-`` (``"purcell-wall"``).
       ``title`` names the paper (title and authors, one line); ``description`` says in one line what
       is reproduced (listed by :func:`available_papers`). All three are ``str``, as class attributes
       or set by ``__init__``.
    2. The entry point names an *instance* of the subclass (or the subclass itself, which must then be
       constructible without arguments). Loading it must be cheap: no computation at import time.
    3. ``reproduce(out_dir, *, grid="default")`` creates ``out_dir`` if needed, writes every output file
       into it (no other place) and returns a :class:`PaperResult` with the claims checked, in the
       paper's order, and the paths of all files written. It may be a method or a ``staticmethod``.
    4. ``grid`` names the size of the computation. ``"default"`` and ``"quick"`` (coarse, for tests and
       ``liecontrol paper --quick``) are always accepted; other names are the plugin's own. An unknown
       grid raises :class:`~liecontrol.InvalidInputError` before anything is written.
    5. Every claim is a :class:`Claim`; ``id`` is unique within the paper and ``agrees`` says whether the
       claim *as printed* holds on the model — a reproduction that finds a printed formula wrong
       reports ``agrees=False`` with the evidence, it does not raise.
    6. Errors the caller can fix (bad ``grid``, an output directory that cannot be written) are
       :class:`~liecontrol.InvalidInputError`; other failures raise what they raise (the command line
       reports them as internal errors).
    7. The outputs are reproducible: the same package versions and ``grid`` give the same files (no
       dates or timings in them).
    8. ``requires`` names the importable modules that ``reproduce`` needs beyond liecontrol's own
       dependencies' core (default ``("matplotlib",)``: a paper's figures). ``liecontrol paper`` imports
       them before anything is computed or written, and stops with an
       :class:`~liecontrol.OptionalDependencyError` (exit status 2) naming the one that is missing.

    Examples
    --------
    >>> import liecontrol as lc
    >>> class Tiny(lc.PaperPlugin):
    ...     name, title, description = "tiny", "A tiny paper (A. Author)", "one claim"
    ...     def reproduce(self, out_dir, *, grid="default"):
    ...         claim = lc.Claim("one", "1 + 1 = 2", "2", 2.0, True, "computed 1 + 1 = 2")
    ...         return lc.PaperResult([claim], [])
    >>> Tiny().reproduce("out").agreeing
    1
    """

    name: str = ""
    title: str = ""
    description: str = ""
    requires: tuple[str, ...] = ("matplotlib",)

    @abc.abstractmethod
    def reproduce(self, out_dir: str | Path, *, grid: str = "default") -> PaperResult:
        """Check the paper's claims and write the outputs into ``out_dir``.

        Parameters
        ----------
        out_dir : str or path
            The output directory, created if needed.
        grid : str, optional
            Size of the computation: ``"default"``, ``"quick"`` or a name of the plugin's own.

        Returns
        -------
        PaperResult
            The claims and the files written.
        """

    def __repr__(self) -> str:
        return f"<{type(self).__name__} {self.name!r}: {self.title}>"


@lru_cache(maxsize=1)
def _entry_points() -> dict[str, EntryPoint]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def _names() -> list[str]:
    return sorted(_entry_points())


def _load(name: str) -> PaperPlugin:
    obj = _entry_points()[name].load()
    if isinstance(obj, type) and issubclass(obj, PaperPlugin):
        obj = obj()
    if not isinstance(obj, PaperPlugin):
        raise InvalidInputError(
            f"the entry point {name!r} of group {ENTRY_POINT_GROUP!r} must point to a liecontrol.PaperPlugin "
            f"instance, got {type(obj).__name__}"
        )
    return obj


def available_papers() -> dict[str, str]:
    """Registered paper reproductions with their one-line descriptions, sorted by name.

    Returns
    -------
    dict of str to str
        ``{name: description}``; a plugin that cannot be loaded is listed with the reason instead.
    """
    out = {}
    for name in _names():
        try:
            out[name] = _load(name).description
        except Exception as exc:  # a broken plugin must not hide the others
            out[name] = f"(cannot be loaded: {exc})"
    return out


def load_paper(name: str | None = None) -> PaperPlugin:
    """The registered paper reproduction ``name``.

    Parameters
    ----------
    name : str, optional
        A name listed by :func:`available_papers`; by default the only registered one.

    Returns
    -------
    PaperPlugin

    Raises
    ------
    UnknownPaperError
        If no paper has that name (the message lists the registered ones), if none is registered, or if
        ``name`` is omitted and several are.
    InvalidInputError
        If the entry point does not name a :class:`PaperPlugin`.
    """
    names = _names()
    if not names:
        raise UnknownPaperError(f"no paper reproduction is registered (entry-point group {ENTRY_POINT_GROUP!r})")
    if name is None:
        if len(names) > 1:
            raise UnknownPaperError(f"several papers are registered; name one of: {', '.join(names)}")
        name = names[0]
    if name not in names:
        raise UnknownPaperError(f"unknown paper {name!r}; the registered papers are: {', '.join(names)}")
    return _load(name)


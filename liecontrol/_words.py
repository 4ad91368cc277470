"""Bracket words: parsing, formatting and simple queries.

A *word* names an iterated Lie bracket of the fields of a system. It is written
either as a string, ``"[f,[f,g]]"`` (white space is ignored), or as nested
2-tuples, ``("f", ("f", "g"))``; a bare name ``"f"`` is the field itself.
Internally a word is its canonical tree: a field name (``str``) or a 2-tuple of
trees. A word has at most :data:`~liecontrol._budget.MAX_LETTERS` (200) letters;
a longer one is a :class:`~liecontrol.WordError` (its brackets would be far
beyond any budget of work for all but polynomial fields).
"""

from __future__ import annotations

import re
from collections.abc import Iterable
from functools import lru_cache
from typing import Union

from ._budget import MAX_LETTERS
from ._errors import WordError

__all__ = ["Word", "Tree", "parse_word", "format_word", "word_depth", "word_letters"]

Tree = Union[str, tuple]
"""Canonical form of a word: a field name or a pair ``(left, right)`` of trees."""

Word = Union[str, tuple]
"""A word as users write it: a string such as ``"[f,[f,g]]"`` or nested tuples."""

_TOKEN = re.compile(r"\s*(?:(\[)|(\])|(,)|([A-Za-z_][A-Za-z0-9_]*))")


@lru_cache(maxsize=4096)
def _parse_string(text: str) -> Tree:
    tokens: list[str] = []
    pos = 0
    stripped = text.rstrip()
    while pos < len(stripped):
        m = _TOKEN.match(stripped, pos)
        if m is None or m.end() == pos:
            raise WordError(
                f"malformed word {text!r}: unexpected character {stripped[pos:].lstrip()[:1]!r} "
                f"at position {pos}; write brackets like '[f,[f,g]]' with field names as identifiers"
            )
        tokens.append(next(g for g in m.groups() if g is not None))
        pos = m.end()
    if not tokens:
        raise WordError("malformed word '': a word needs at least one field name, e.g. 'f' or '[f,g]'")
    letters = sum(1 for tok in tokens if tok not in "[],")
    if letters > MAX_LETTERS:
        raise WordError(_too_long(letters))

    index = 0

    def parse() -> Tree:
        nonlocal index
        if index >= len(tokens):
            raise WordError(f"malformed word {text!r}: it ends too early; close every '[' with ']'")
        tok = tokens[index]
        index += 1
        if tok == "[":
            left = parse()
            if index >= len(tokens):
                raise WordError(f"malformed word {text!r}: it ends too early; close every '[' with ']'")
            if tokens[index] != ",":
                raise WordError(f"malformed word {text!r}: expected ',' between the two entries of a bracket")
            index += 1
            right = parse()
            if index >= len(tokens):
                raise WordError(f"malformed word {text!r}: it ends too early; close every '[' with ']'")
            if tokens[index] != "]":
                raise WordError(
                    f"malformed word {text!r}: expected ']' after the second entry of a bracket "
                    "(a bracket has exactly two entries)"
                )
            index += 1
            return (left, right)
        if tok in "],":
            raise WordError(f"malformed word {text!r}: unexpected {tok!r}; expected a field name or '['")
        return tok

    tree = parse()
    if index != len(tokens):
        raise WordError(f"malformed word {text!r}: unexpected text after the end of the word")
    return tree


def parse_word(word: Word, names: Iterable[str] | None = None) -> Tree:
    """Return the canonical tree of ``word``.

    Parameters
    ----------
    word : str or tuple
        ``"[f,[f,g]]"``, ``("f", ("f", "g"))`` or a bare field name.
    names : iterable of str, optional
        The allowed field names; an unknown name is an error listing them.

    Returns
    -------
    tree : str or tuple
        A field name or a nested pair of trees.

    Raises
    ------
    WordError
        If the word is malformed, has more than 200 letters, or names an unknown field.
    """
    if isinstance(word, str):
        tree = _parse_string(word)
    elif isinstance(word, tuple):
        tree = _tree_from_tuple(word, word, 0)
        letters = word_depth(tree)
        if letters > MAX_LETTERS:
            raise WordError(_too_long(letters))
    else:
        raise WordError(
            f"a word must be a string like '[f,[f,g]]' or nested 2-tuples like ('f', ('f', 'g')), "
            f"got {type(word).__name__}"
        )
    if names is not None:
        if isinstance(names, str) or not isinstance(names, Iterable):
            raise WordError(f"`names` must be a sequence of field names (strings), got {names!r}")
        allowed = list(names)
        if not all(isinstance(n, str) for n in allowed):
            raise WordError(f"`names` must be a sequence of field names (strings), got {allowed!r}")
        unknown = sorted(set(word_letters(tree)) - set(allowed))
        if unknown:
            raise WordError(
                f"word {format_word(tree)!r} names unknown field(s) {', '.join(unknown)}; "
                f"the system's fields are: {', '.join(allowed)}"
            )
    return tree


def _too_long(letters: int | str) -> str:
    return (f"a word has at most {MAX_LETTERS} letters, got {letters}; its bracket would be far beyond any "
            "budget of work (ask for a shorter word)")


def _tree_from_tuple(item: object, whole: object, level: int) -> Tree:
    if level > MAX_LETTERS:
        raise WordError(_too_long(f"more than {MAX_LETTERS}"))
    if isinstance(item, str):
        if len(item.strip()) == 0:
            raise WordError(f"malformed word {whole!r}: empty field name")
        if "[" in item or "," in item:
            return _parse_string(item)
        if not item.strip().isidentifier():
            raise WordError(f"malformed word {whole!r}: {item!r} is not a field name")
        return item.strip()
    if isinstance(item, tuple):
        if len(item) != 2:
            raise WordError(
                f"malformed word {whole!r}: a bracket is a pair (left, right), got a tuple of length {len(item)}"
            )
        return (_tree_from_tuple(item[0], whole, level + 1), _tree_from_tuple(item[1], whole, level + 1))
    raise WordError(f"malformed word {whole!r}: entries must be field names or pairs, got {type(item).__name__}")


def format_word(tree: Tree) -> str:
    """Write a canonical tree as a string ``"[f,[f,g]]"`` (no spaces).

    Parameters
    ----------
    tree : str or tuple
        A field name or a nested pair of trees (as :func:`parse_word` returns).
    """
    if isinstance(tree, str):
        return tree
    return f"[{format_word(tree[0])},{format_word(tree[1])}]"


def word_depth(tree: Tree) -> int:
    """Number of letters of a word: 1 for a field, 2 for ``[f,g]``, 3 for ``[f,[f,g]]``.

    Parameters
    ----------
    tree : str or tuple
        A parsed word (:func:`parse_word`).
    """
    if isinstance(tree, str):
        return 1
    return word_depth(tree[0]) + word_depth(tree[1])


def word_letters(tree: Tree) -> list[str]:
    """The field names of a word from left to right, e.g. ``['f', 'f', 'g']`` for ``[f,[f,g]]``."""
    if isinstance(tree, str):
        return [tree]
    return word_letters(tree[0]) + word_letters(tree[1])

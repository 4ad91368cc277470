"""Parsing and formatting of bracket words."""

import pytest

from liecontrol import WordError, format_word, parse_word, word_depth


@pytest.mark.parametrize(
    "text, tree",
    [
        ("f", "f"),
        ("[f,g]", ("f", "g")),
        (" [ f , [ f, g ] ] ", ("f", ("f", "g"))),
        ("[[h_m,h_p],[h_m,[h_m,h_p]]]", (("h_m", "h_p"), ("h_m", ("h_m", "h_p")))),
    ],
)
def test_parse_string(text, tree):
    assert parse_word(text) == tree


def test_tuple_and_string_forms_agree_and_round_trip():
    tree = parse_word(("f", ("f", "g")))
    assert tree == parse_word("[f,[f,g]]")
    assert format_word(tree) == "[f,[f,g]]"
    assert parse_word(format_word(tree)) == tree
    # strings inside tuples may themselves be bracket words
    assert parse_word(("f", "[f,g]")) == tree


def test_depth():
    assert word_depth(parse_word("f")) == 1
    assert word_depth(parse_word("[[a,b],[a,[a,b]]]")) == 5


@pytest.mark.parametrize(
    "bad, match",
    [
        ("", "at least one field"),
        ("[f,g", "ends too early"),
        ("[f g]", "expected ','"),
        ("[f,g,h]", "exactly two entries"),
        ("[f,g]]", "after the end"),
        ("f-g", "unexpected character"),
        ("[,g]", "unexpected ','"),
        ("1f", "unexpected character"),
    ],
)
def test_malformed_strings(bad, match):
    with pytest.raises(WordError, match=match):
        parse_word(bad)


@pytest.mark.parametrize("bad", [("f",), ("f", "g", "h"), ("f", 3), 42, ["f", "g"], ("f", "")])
def test_malformed_tuples_and_types(bad):
    with pytest.raises(WordError):
        parse_word(bad)


def test_unknown_names_are_listed():
    with pytest.raises(WordError, match=r"unknown field\(s\) q.*fields are: f, g"):
        parse_word("[f,[q,g]]", names=["f", "g"])


def test_words_have_at_most_200_letters():
    """A longer word is refused as such, never a RecursionError (nested strings or tuples alike)."""
    from liecontrol._budget import MAX_LETTERS

    def nested(k: int) -> str:
        word = "g"
        for _ in range(k - 1):
            word = f"[f,{word}]"
        return word

    assert word_depth(parse_word(nested(MAX_LETTERS))) == MAX_LETTERS == 200
    with pytest.raises(WordError, match="at most 200 letters, got 201"):
        parse_word(nested(MAX_LETTERS + 1))
    deep: object = "g"
    for _ in range(5000):
        deep = ("f", deep)
    with pytest.raises(WordError, match="at most 200 letters"):
        parse_word(deep)
    with pytest.raises(WordError, match="at most 200 letters"):
        parse_word("[f," * 3000 + "g" + "]" * 3000)

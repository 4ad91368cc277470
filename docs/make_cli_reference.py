"""Write docs/cli.md from the command line's own help texts (``python docs/make_cli_reference.py``).

The test suite checks that the committed page is what this script writes.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from liecontrol.cli import _build_parser

PAGE = Path(__file__).with_name("cli.md")


def render() -> str:
    os.environ["COLUMNS"] = "100"  # argparse wraps help to the terminal width: fix it
    parser = _build_parser()
    parser.prog = "liecontrol"
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    out = [
        "# Command line",
        "",
        "One command, `liecontrol`, with subcommands. Exit statuses: 0 done; 2 bad input (unknown names, malformed",
        "words or values, states outside a model's validity, work above a budget, files that cannot be written):",
        "one line on stderr naming the option and the fix; 3 the result missed its tolerance (printed all the same,",
        "stderr says what was missed); 1 an internal error, a bug (`--debug` shows the traceback); 130 interrupted.",
        "See [limits and errors](limits.md) for every error and budget.",
        "",
        "This page is generated from the help texts by `docs/make_cli_reference.py`.",
        "",
        "```text",
        parser.format_help().rstrip(),
        "```",
    ]
    for name, p in sub.choices.items():
        p.prog = f"liecontrol {name}"
        out += ["", f"## `liecontrol {name}`", "", "```text", p.format_help().rstrip(), "```"]
    return "\n".join(out) + "\n"


if __name__ == "__main__":
    PAGE.write_text(render(), encoding="utf-8")
    print(f"wrote {PAGE}", file=sys.stderr)

"""Terminal-safe and HTML-safe text: the one helper for every text judderlab shows.

A material name, a TOML key or a channel label comes from a file the user may not have
written. Printed raw, ``\\x1b]0;...\\x07\\x1b[2J`` retitles and clears the terminal, and a
right-to-left override (U+202E) makes ``exe.txt`` read as ``txt.exe``. Every such
character is shown as a visible escape instead:

* C0 controls (U+0000-U+001F except tab and newline), DEL (U+007F) and C1 controls
  (U+0080-U+009F): ``\\x1b``, ``\\x07``, ``\\x9b`` ...;
* bidirectional embeddings, overrides and isolates (U+202A-U+202E, U+2066-U+2069), the
  marks U+200E, U+200F, U+061C, and the line / paragraph separators U+2028, U+2029:
  ``\\u202e`` ...

Only stdlib is imported here (the CLI imports it at start-up).
"""

from __future__ import annotations

import re

__all__ = ["UNSAFE", "terminal_safe", "markup_safe", "html_safe"]

_BIDI = "\u061c\u200e\u200f\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u2028\u2029"
#: Characters never written raw to a terminal or a report.
UNSAFE = re.compile("[\x00-\x08\x0b-\x1f\x7f-\x9f" + _BIDI + "]")
_UNSAFE_MULTILINE = UNSAFE


def _escape(match: re.Match) -> str:
    c = match.group()
    code = ord(c)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def terminal_safe(text: object, *, newlines: bool = True) -> str:
    """``text`` with every control and bidi-override character shown as an escape.

    Parameters
    ----------
    text : object
        Converted with ``str``.
    newlines : bool
        Keep newlines and tabs (messages of several lines); with False they are escaped
        too (a table cell, a one-line label).

    Returns
    -------
    str
        Text that cannot move the cursor, change the terminal or reorder what is shown:
        ``"a\\x1b[2Jb"`` becomes ``"a\\\\x1b[2Jb"`` (a backslash, ``x1b``).

    Examples
    --------
    >>> terminal_safe("F8\\x1b]0;pwned\\x07")
    'F8\\\\x1b]0;pwned\\\\x07'
    >>> terminal_safe("abc\\u202edef")
    'abc\\\\u202edef'
    """
    s = str(text)
    out = _UNSAFE_MULTILINE.sub(_escape, s)
    if not newlines:
        out = out.replace("\n", "\\n").replace("\t", "\\t")
    return out


def markup_safe(text: object) -> str:
    """:func:`terminal_safe` (one line) and rich's markup escape: for a rich table cell or title."""
    from rich.markup import escape

    return escape(terminal_safe(text, newlines=False))


def html_safe(text: object) -> str:
    """HTML-escaped text (``&``, ``<``, ``>``, quotes) with controls and bidi characters as escapes."""
    import html

    return html.escape(terminal_safe(text), quote=True)

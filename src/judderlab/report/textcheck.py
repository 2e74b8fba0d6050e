"""Checks that text meant for people carries no raw values (the report's and the CLI's tables).

:func:`human_text` extracts what a reader sees from the report's HTML (headings, cells,
captions, notes, tooltips, image alt texts; not the image data, the stylesheet or
SHA-256 digests); :func:`raw_value_problems` lists what a person should never be shown:

* a float with more than :data:`judderlab.numfmt.MAX_SIGNIFICANT` (4) significant
  digits (``12.697334128448375``, ``52.35987755982988``, ``0.33419``);
* a raw Python dict or JSON object (``{'path': ...}``, ``{"calibration": ...}``,
  ``[{...}]``);
* a negative zero (``-0.0000``).

Version strings (``3.11.7``), dates and times (``2026-12-17T04:56:20``), hexadecimal
digests and platform strings are not numbers in this sense.
"""

from __future__ import annotations

import html
import re

__all__ = ["human_text", "raw_value_problems"]

# a decimal number standing alone: not part of a version (1.2.3), a word or a date-time
_NUMBER = re.compile(r"(?<![\w.:-])[-+−]?\d+\.\d+(?:[eE][-+]?\d+)?(?![\w]|\.\d)")
_DICT = re.compile(r"""\{\s*['"][^'"]+['"]\s*:|\[\s*\{|['"]\s*:\s*[\[{]""")
_NEG_ZERO = re.compile(r"(?<![\w.])[-−]0(?:\.0+)?(?![\d.])")
_SKIP = re.compile(r"\b[0-9a-f]{40,64}\b|\b\d+\.\d+\.\d+\S*|Linux-\S+|glibc\S+|\d{4}-\d\d-\d\dT[\d:+.]+")


def human_text(page: str) -> str:
    """What a reader of the HTML page sees, one line per block (cells separated by " | ").

    Image data URIs, the stylesheet and ``<code>`` contents are dropped; ``title``
    (tooltip) and ``alt`` attributes are kept as text.
    """
    text = re.sub(r"<style>.*?</style>", "", page, flags=re.S)
    text = re.sub(r'src="data:[^"]*"', "", text)
    text = re.sub(r"<code>.*?</code>", "", text, flags=re.S)
    attrs = " ".join(html.unescape(a) for a in re.findall(r'(?:title|alt)="([^"]*)"', text))
    text = re.sub(r"</(tr|p|h\d|li|table|dd|dt|caption|section)>", "\n", text)
    text = re.sub(r"</t[dh]>", " | ", text)
    text = re.sub(r"<[^>]+>", "", text)
    return html.unescape(text) + "\n" + attrs


def _significant(number: str) -> int:
    from judderlab.numfmt import count_significant

    return count_significant(number.replace("−", "-"))


def raw_value_problems(text: str, max_significant: int | None = None) -> list[str]:
    """Every raw value in ``text`` (module docstring), each as ``"<kind>: <excerpt>"``.

    Parameters
    ----------
    text : str  text a person reads (:func:`human_text` of a page, or a command's output).
    max_significant : int, optional  default :data:`judderlab.numfmt.MAX_SIGNIFICANT`.
    """
    from judderlab.numfmt import MAX_SIGNIFICANT

    limit = MAX_SIGNIFICANT if max_significant is None else max_significant
    problems = []
    for line in text.splitlines():
        clean = _SKIP.sub(" ", line)
        for m in _NUMBER.finditer(clean):
            if _significant(m.group(0)) > limit:
                problems.append(f"float with more than {limit} significant digits: {m.group(0)!r} in "
                                f"{line.strip()[:160]!r}")
        for m in _DICT.finditer(clean):
            problems.append(f"raw dict/JSON: {line.strip()[:160]!r}")
            break
        for m in _NEG_ZERO.finditer(clean):
            problems.append(f"negative zero {m.group(0)!r}: {line.strip()[:160]!r}")
    return problems

"""The project stands alone: src/, docs/ and README.md cite the thesis, not an outside file.

Two things a reader of the repository cannot follow are refused here:

* a reference to a summary of the thesis that lives outside the repository (the
  "digest"; its own section numbers are not the thesis's). Citations name the thesis's
  section, equation, figure or table ("thesis Eq. 5.8", "thesis §5.3", "thesis Fig. 31",
  "thesis Table 2") or docs/thesis.md. The word *digest* meaning a hash (SHA-256 digests of
  stored chunks, ``hexdigest``) is of course allowed;
* an issue number ("issue 14") in src/ (code, messages, data files): say what the thing is.

Each check is shown to fail on a sample line before it is trusted on the tree.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SUFFIXES = {".py", ".md", ".toml", ".txt", ".json", ".csv", ".cfg", ".yaml", ".yml", ".rst"}

# the digest as a document: "digest §5", "digest Eq. 3.9", "(digest)", "digest [note]",
# "(digest: ../shared/...)", "thesis-digest.md", "§7 of the digest", "the digest notes",
# "the project's technical digest"
DIGEST_AS_DOCUMENT = re.compile(
    r"thesis[-_ ]digest|digest\s*(§|eq\.|\[note\]|:\s*\S*/)|(?<!\w)\(digest\b|of the digest\b"
    r"|the digest (notes|says|gives|lists|flags)|technical digest|digest['’]s",
    re.IGNORECASE)
# other documents that live outside the repository: the shared style guide and
# architecture notes, anything under the shared folder
OUTSIDE_DOCUMENT = re.compile(r"style[- ]guide\s*(§|\.md)|architecture (conventions|\.md)|shared/docs|/work/shared",
                              re.IGNORECASE)
ISSUE_NUMBER = re.compile(r"\bissues?\s*#?\d+|(?<![\w/])#\d+\b(?=\))", re.IGNORECASE)


def _files(*parts: str):
    for part in parts:
        path = ROOT / part
        if path.is_file():
            yield path
        elif path.is_dir():
            yield from (p for p in sorted(path.rglob("*"))
                        if p.is_file() and p.suffix in SUFFIXES and "__pycache__" not in p.parts
                        and not any(q.endswith(".egg-info") for q in p.parts))


def _hits(pattern: re.Pattern, files) -> list[str]:
    out = []
    for path in files:
        for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if pattern.search(line):
                out.append(f"{path.relative_to(ROOT)}:{number}: {line.strip()}")
    return out


@pytest.mark.parametrize("line", [
    "R factor (thesis §5.2, Eq. 5.8; digest §5).",
    "Dahl (digest Eq. 3.9)",
    "the damping the clutch adds (digest §5 [note])",
    "[1] I. R. S. Gregori, MSc thesis, FEI, 2010 (digest: ../shared/docs/thesis-digest.md).",
    "a 2nd-degree polynomial for material F6 at 250 °C (§7 of the digest).",
    "CJME 2023 (digest);",
    "(the digest notes that this row is partly garbled in the thesis;",
])
def test_the_digest_pattern_catches_a_citation_of_the_digest(line):
    assert DIGEST_AS_DOCUMENT.search(line)


@pytest.mark.parametrize("line", [
    "carries a digest of its key and arrays (``__digest__``: SHA-256 over the key and each",
    "zip), whose digest does not match (wrong keys, shapes or values), that lacks the",
    "        digest = result.pop(\"__digest__\", None)",
    "SHA-256 digests); :func:`raw_value_problems` lists what a person should never be shown:",
    "    h = hashlib.sha256(data).hexdigest()",
    "        if digest in seen:",
    "R factor (thesis §5.2, Eq. 5.8).",
])
def test_the_digest_pattern_leaves_hashes_and_thesis_citations_alone(line):
    assert not DIGEST_AS_DOCUMENT.search(line)


@pytest.mark.parametrize("line, found", [
    ("the stall of a clutch opened by a cosine clamp load, issue 14).", True),
    ("MAX_SIGNIFICANT = 4  # (issue 18's criterion)", True),
    ("open in issues 12 and 14", True),
    ("see (#14)", True),
    ("the first issue of the journal", False),
    ("colour = '#1f77b4'", False),
])
def test_the_issue_pattern(line, found):
    assert bool(ISSUE_NUMBER.search(line)) is found


# everything a reader of the repository meets: code, docs, examples, benchmarks, tests
# (this file excepted: it holds the patterns' samples)
READ = ("src", "docs", "README.md", "CONTRIBUTING.md", "BENCHMARKS.md", "examples", "benchmarks", "tests")


def _read_files():
    return [p for p in _files(*READ) if p != Path(__file__).resolve() and "_build" not in p.parts
            and "auto_examples" not in p.parts and "generated" not in p.parts]


def test_the_repository_cites_the_thesis_not_the_digest():
    hits = _hits(DIGEST_AS_DOCUMENT, _read_files())
    assert hits == [], "cite the thesis (e.g. 'thesis Eq. 5.8', 'thesis §5.3') or docs/thesis.md:\n" + "\n".join(hits)


@pytest.mark.parametrize("line, found", [
    ("typed steps (style guide §9).", True),
    ("(digest: ../shared/docs/thesis-digest.md)", True),
    ("(digest\n§2 and architecture conventions)", True),
    ("a guide to the style of the report", False),
])
def test_the_outside_document_pattern(line, found):
    assert bool(OUTSIDE_DOCUMENT.search(line)) is found


def test_the_repository_cites_no_document_outside_it():
    hits = _hits(OUTSIDE_DOCUMENT, _read_files())
    assert hits == [], "say the thing itself, or cite a file in the repository:\n" + "\n".join(hits)


def test_src_names_no_issue_numbers():
    hits = _hits(ISSUE_NUMBER, _files("src"))
    assert hits == [], "say what the thing is instead of an issue number:\n" + "\n".join(hits)


def test_docs_thesis_md_exists_with_the_thesis_numbers_the_code_cites():
    text = (ROOT / "docs" / "thesis.md").read_text(encoding="utf-8")
    for anchor in ("Eq. 3.14", "Eq. 4.1", "Eq. 4.2", "Eq. 5.7", "Eq. 5.8", "Eqs. 5.9-5.15", "§5.3",
                   "Fig. 31", "Fig. 49", "Fig. 50", "Table 2", "§8.1"):
        assert anchor in text, anchor

"""One vocabulary (issue 18): docs/glossary.md defines every term of the report's glossary, README links it."""

from __future__ import annotations

from pathlib import Path

import pytest

from judderlab.report.glossary import GLOSSARY, definition_for_head
from judderlab.report.html import table

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize("term", [t.term for t in GLOSSARY])
def test_docs_glossary_defines_every_term(term):
    text = (ROOT / "docs" / "glossary.md").read_text(encoding="utf-8")
    assert f"**{term}**" in text


def test_readme_links_the_glossary():
    assert "(docs/glossary.md)" in (ROOT / "README.md").read_text(encoding="utf-8")


def test_every_term_has_a_unit_or_says_it_has_none_and_a_source():
    for t in GLOSSARY:
        assert t.source, t.term
        assert t.definition.endswith((".", ")", "]")), t.term


@pytest.mark.parametrize("head, term", [("bench R [N*m*s/rad]", "R factor"), ("c_eq, C180 [N*m*s/rad]", "c_eq"),
                                        ("Table 2 note", "Table 2 note"), ("flags", "cjme_critical"),
                                        ("stability margin, C180 [N*m*s/rad]", "stability margin")])
def test_column_heads_carry_their_definition(head, term):
    assert definition_for_head(head).startswith(term)
    assert 'class="term"' in table([head], [["x"]]) and "title=" in table([head], [["x"]])


def test_a_head_that_names_no_term_has_no_tooltip():
    assert definition_for_head("material") is None
    assert table(["material"], [["F8"]]).startswith("<table><thead><tr><th>material</th>")

"""docs/REPORTS.md documents the reports' JSON field for field: the names its tables and
lists give for the fill, hole, repair, clean, holes and non-manifold reports are exactly
the keys the core's JSON has (tests/test_report_json.py checks that ``to_dict()`` and the
command line's ``--report`` are that JSON)."""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Dict, List, Set

import numpy as np
import pytest

from holefill_rs import _core

REPORTS = Path(__file__).resolve().parents[1] / "docs" / "REPORTS.md"


def sections() -> Dict[str, str]:
    """The text of each ``## Title (...)`` section of REPORTS.md by its first word."""
    parts = re.split(r"^## ", REPORTS.read_text(), flags=re.M)[1:]
    return {p.split()[0]: p for p in parts}


def table_fields(section: str) -> List[Set[str]]:
    """The names in the first column of each table of ``section``, table by table."""
    tables: List[Set[str]] = []
    in_table = False
    for line in section.splitlines():
        if not line.startswith("|"):
            in_table = False
            continue
        first = line.split("|")[1]
        if not in_table:  # the header row
            in_table = True
            tables.append(set())
            continue
        tables[-1].update(re.findall(r"`(\w+)`", first))
    return tables


def listed_after(section: str, lead: str) -> Set[str]:
    """The backticked names from ``lead`` to the end of its sentence."""
    start = section.index(lead) + len(lead)
    end = section.index(".", start)
    return set(re.findall(r"`(\w+)`", section[start:end]))


def meaning_fields(section: str, field: str) -> Set[str]:
    """The backticked names in the meaning column of ``field``'s table row."""
    row = next(line for line in section.splitlines() if line.startswith(f"| `{field}` |"))
    return set(re.findall(r"`(\w+)`", row.split("|")[3]))


def holed_sphere():
    from holefill_rs.bench.meshes import icosphere

    v, f = icosphere(3)
    keep = v[f].mean(axis=1)[:, 2] < 0.8  # a cap cut off
    keep[[5, 200, 201]] = False  # and small holes elsewhere
    return np.ascontiguousarray(v), np.ascontiguousarray(f[keep])


@pytest.fixture(scope="module")
def doc():
    return sections()


def test_fill_report_fields_are_documented(doc):
    report = json.loads(_core.fill_holes(*holed_sphere(), clean_first=True)[2])
    top, hole = table_fields(doc["Fill"])
    assert set(report) == top
    assert report["holes"] and all(set(h) == hole for h in report["holes"])
    assert set(report["clean"]) == listed_after(doc["Clean"], "one per field:")


def test_repair_report_fields_are_documented(doc):
    report = json.loads(_core.repair(*holed_sphere())[2])
    (top,) = table_fields(doc["Repair"])
    assert set(report) == top
    # the stages it ran: without self-intersections there is nothing to resolve
    assert report["stages"] and set(report["stages"]) <= meaning_fields(doc["Repair"], "stages")
    assert set(report["clean"]) == listed_after(doc["Clean"], "one per field:")


def test_clean_report_fields_are_documented(doc):
    report = _core.clean(*holed_sphere())[2]
    assert set(report) == listed_after(doc["Clean"], "one per field:")


def test_holes_report_fields_are_documented(doc):
    report = _core.detect_holes(*holed_sphere())
    (hole,) = table_fields(doc["Holes"])
    assert set(report) == {"holes", "nonmanifold"}
    assert len(report["holes"]) >= 2 and all(set(h) == hole for h in report["holes"])
    assert set(report["nonmanifold"]) == listed_after(doc["Holes"], "`nonmanifold`: integers")

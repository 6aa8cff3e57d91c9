"""The benchmark report keeps its hand-written sections across runs."""

from holefill_rs.bench.report import KEPT_HEADING, kept_sections


def test_hand_written_sections_are_kept_and_generated_ones_are_not():
    old = "\n".join([
        "# Benchmarks",
        "",
        "## Time (ms)",
        "generated",
        "",
        f"## Fidelity (issue 11): {KEPT_HEADING}",
        "",
        "by hand, one",
        "### a subsection stays with it",
        "",
        "## Repair (real scans)",
        "generated again",
        f"## Speed (issue 13): {KEPT_HEADING}",
        "by hand, two",
    ])
    assert kept_sections(old) == [
        f"## Fidelity (issue 11): {KEPT_HEADING}",
        "",
        "by hand, one",
        "### a subsection stays with it",
        "",
        f"## Speed (issue 13): {KEPT_HEADING}",
        "by hand, two",
        "",
    ]


def test_a_report_without_hand_written_sections_keeps_nothing():
    assert kept_sections("") == []
    assert kept_sections("# Benchmarks\n\n## Time (ms)\n\nrows\n") == []

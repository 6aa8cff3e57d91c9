"""The benchmark's load-and-save section runs every format for holefill (its times are
measured by `make bench`; here only that every cell is filled and the table is complete)."""

from __future__ import annotations

from holefill_rs.bench import io_speed as bench_io
from mesh_files import icosahedron


def test_run_io_fills_every_format_for_holefill():
    v, f = icosahedron()
    rows = bench_io.run_io([("ico", v, f)], repeats=1, log=lambda _: None)
    ours = [r for r in rows if r["tool"] == "holefill"]
    assert [r["format"] for r in ours] == [label for label, _, _ in bench_io.FORMATS]
    assert all(r["load_s"] is not None and r["save_s"] is not None and "error" not in r for r in ours)
    lines = bench_io.section(rows, {"import holefill_rs": 0.001})
    assert lines[0] == "## Load and save"
    table = [ln for ln in lines if ln.startswith("| ico |")]
    assert len(table) == len(bench_io.FORMATS)

"""A 200-mesh slice of the soak (python -m holefill_rs.soak): hostile generated meshes
through fill, clean and repair with the invariants checked on every output."""

from __future__ import annotations

import numpy as np
import pytest

from holefill_rs import soak
from conftest import run_cli


@pytest.fixture(scope="module")
def slice_summary():
    return soak.soak(200, seed=2026)


def test_a_slice_of_the_soak_covers_every_kind(slice_summary):
    assert set(slice_summary["kinds"]) == {name for name, _ in soak.KINDS}


def test_clean_and_repair_keep_every_invariant_on_the_slice(slice_summary):
    failures = [f for f in slice_summary["failures"] if f["stage"] != "fill"]
    assert failures == [], failures[:5]


def test_fill_keeps_every_invariant_on_the_slice(slice_summary):
    failures = [f for f in slice_summary["failures"] if f["stage"] == "fill"]
    assert failures == [], failures[:5]


def test_the_generator_is_reproducible_and_hostile():
    kind, (v, f) = soak.hostile_mesh(7, 3)
    kind2, (v2, f2) = soak.hostile_mesh(7, 3)
    assert kind == kind2 and np.array_equal(v, v2) and np.array_equal(f, f2)
    _, (v, _) = soak.hostile_mesh(0, soak.KINDS.index(("huge_scale", soak.huge_scale)))
    assert np.abs(v).max() > 1e8
    kind, (v, f) = soak.hostile_mesh(0, soak.MILLION_EVERY - 1)
    assert kind == "million_faces" and len(f) > 990_000


def test_the_command_runs_a_few_and_reports_each_failure(tmp_path):
    log = tmp_path / "soak.log"
    done = run_cli("soak", "12", "--seed", "5", "--log", log)
    assert "12 meshes" in done.stdout, done.stdout + done.stderr
    failures = [line for line in done.stdout.splitlines() if line.startswith("FAIL seed=5 number=")]
    assert f"{len(failures)} failure(s)" in done.stdout
    assert done.returncode == (1 if failures else 0), done.stderr
    assert len([line for line in log.read_text().splitlines() if line.startswith("{")]) == len(failures)


def test_workers_check_the_same_meshes_as_one_process():
    one = soak.soak(12, seed=11, start=40)
    two = soak.soak(12, seed=11, start=40, workers=2)
    for key in ("kinds", "faces", "failures", "refusals"):
        assert one[key] == two[key], key

"""The accuracy run's background measuring gives what measuring in the process gives, and the
holes cut in worker processes are the holes cut here."""

import numpy as np

import holefill_rs as hf
from holefill_rs.bench.accuracy import MetricPool
from holefill_rs.bench.cases import cut_case, make_cases
from holefill_rs.bench.meshes import icosphere
from holefill_rs.bench.profile import QUICK, Profile


def test_metrics_in_background_processes_equal_those_measured_here(tmp_path):
    profile = Profile(**{**QUICK.__dict__, "closed_models": ("icosphere",), "open_models": (), "ratios": (0.05,),
                         "seeds": 1, "n_samples": 256, "emd_samples": 64})
    here, _ = make_cases(profile, tmp_path, lambda _: None)
    pool = MetricPool(1)
    there, _ = make_cases(profile, tmp_path, lambda _: None, pool.executor)
    assert len(here) == len(there) == 1
    for a, b in zip(here, there):
        assert np.array_equal(a.vertices, b.vertices) and np.array_equal(a.faces, b.faces)
        assert np.array_equal(a.removed, b.removed) and a.info["seed"] == b.info["seed"]
    case = here[0]
    (ov, of), _ = hf.fill_holes((case.vertices[: int(case.faces.max()) + 1], case.faces))
    rows, done = [], []
    for jobs_pool in (MetricPool(0), pool):
        row = dict(status="ok")
        jobs_pool.submit(row, case, ov, of, profile, done.append)
        jobs_pool.close()
        rows.append(row)
    assert len(done) == 2 and rows[0]["status"] == rows[1]["status"] == "ok"
    assert rows[0]["closed"] and rows[0]["chamfer"] > 0
    assert rows[0] == rows[1]


def test_a_broken_output_is_recorded_not_raised():
    profile = Profile(**{**QUICK.__dict__, "n_samples": 64, "emd_samples": 16})
    v, f = icosphere(2)
    case = cut_case("icosphere", v, f, 0.05, 5)
    row = dict(status="ok")
    pool = MetricPool(0)
    pool.submit(row, case, np.zeros((2, 2)), np.array([[0, 1, 7]]), profile, lambda r: None)
    pool.close()
    assert row["status"] == "bad output" and row["error"].startswith("evaluation failed")


class _TimingOut:
    """A stand-in for a tool's worker process whose every call runs past the limit."""

    def __init__(self):
        self.calls = 0

    def call(self, name, vertices, faces, timeout):
        self.calls += 1
        return dict(status="timeout", error=f"no result in {timeout:.0f} s")


def test_a_tool_that_timed_out_is_not_run_on_the_models_later_cases(tmp_path):
    from holefill_rs import evaluate
    from holefill_rs.bench.accuracy import run_accuracy

    profile = Profile(**{**QUICK.__dict__, "closed_models": ("icosphere",), "open_models": (), "ratios": (0.03, 0.05),
                         "seeds": 1, "timeout_s": 1.0})
    cases, _ = make_cases(profile, tmp_path, lambda _: None)
    assert len(cases) == 2
    worker = _TimingOut()
    name = "MeshFix repair"
    rows = run_accuracy(cases, [name], profile, {evaluate.get_tool(name).group: worker}, lambda _: None)
    assert worker.calls == 1
    assert [r["status"] for r in rows] == ["timeout", "not run"]
    assert "timed out (1 s) on icosphere 3% seed" in rows[1]["error"]
    assert "chamfer" not in rows[1] and "seconds" not in rows[1]

"""The peers' result cache of the benchmark: a row is found again only under the same key,
comes back marked with when and where it was measured, survives a reload, and timeouts are
measured again rather than kept."""

import json

import numpy as np
import pytest

from holefill_rs.bench.cache import PeerCache
from holefill_rs.bench.cases import case_key, cut_case
from holefill_rs.bench.meshes import icosphere
from holefill_rs.bench.profile import QUICK


@pytest.fixture(scope="module")
def case():
    v, f = icosphere(3)
    return cut_case("icosphere", v, f, 0.05, 5)


def test_a_kept_row_comes_back_marked_after_a_reload(tmp_path, case):
    path = tmp_path / "peers.json"
    cache = PeerCache(path, "2 cores (test)")
    key = cache.key(case_key(case), "MeshLib fillHoleNicely", "3.1", "defaults", QUICK)
    assert cache.get(key) is None
    row = dict(tool="MeshLib fillHoleNicely", status="ok", seconds=0.01, chamfer=np.float64(0.5), closed=np.bool_(True))
    cache.put(key, row)
    cache.save()
    again = PeerCache(path, "another machine")
    found = again.get(key)
    assert found is not None
    assert {k: found[k] for k in row} == {"tool": "MeshLib fillHoleNicely", "status": "ok", "seconds": 0.01,
                                          "chamfer": 0.5, "closed": True}
    assert found["cached_on"] == "2 cores (test)" and found["cached_at"].endswith("UTC")
    assert again.used == [found]


def test_the_key_changes_with_version_settings_profile_and_mesh(case):
    cache = PeerCache(None, "test")
    base = cache.key(case_key(case), "CGAL", "6.0", "defaults", QUICK)
    assert cache.key(case_key(case), "CGAL", "6.1", "defaults", QUICK) != base
    assert cache.key(case_key(case), "CGAL", "6.0", "other settings", QUICK) != base
    wider = type(QUICK)(**{**QUICK.__dict__, "n_samples": QUICK.n_samples * 2})
    assert cache.key(case_key(case), "CGAL", "6.0", "defaults", wider) != base
    moved = type(case)(**{**case.__dict__, "vertices": case.vertices + 1e-9})
    assert case_key(moved) != case_key(case)


def test_timeouts_are_not_kept_and_no_file_without_a_path(tmp_path, case):
    path = tmp_path / "peers.json"
    cache = PeerCache(path, "test")
    key = cache.key(case_key(case), "MeshFix repair", "0.18", "defaults", QUICK)
    cache.put(key, dict(status="timeout", error="no result in 60 s"))
    cache.save()
    assert not path.exists()
    cache.put(key, dict(status="error", error="refused"))
    cache.save()
    assert list(json.loads(path.read_text())) == [key]
    nowhere = PeerCache(None, "test")
    nowhere.put(key, dict(status="ok"))
    assert nowhere.get(key) is None

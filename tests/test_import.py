"""A lean import: ``import holefill_rs`` and ``holefill --help`` load neither trimesh, scipy
nor matplotlib (they are imported on first use)."""

from __future__ import annotations

import json
import subprocess
import sys

HEAVY = ("trimesh", "scipy", "matplotlib")

PROBE = """
import json, runpy, sys
{body}
print(json.dumps(sorted({{m.split('.')[0] for m in sys.modules}} & {heavy})))
"""


def loaded_after(body: str):
    code = PROBE.format(body=body, heavy=set(HEAVY))
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_import_loads_no_heavy_module():
    assert loaded_after("import holefill_rs") == []


def test_help_loads_no_heavy_module():
    body = (
        "sys.argv = ['holefill', '--help']\n"
        "try:\n    runpy.run_module('holefill_rs.cli', run_name='__main__')\n"
        "except SystemExit:\n    pass"
    )
    assert loaded_after(body) == []


def test_load_and_fill_arrays_load_no_heavy_module(tmp_path):
    path = tmp_path / "t.off"
    path.write_text("OFF\n4 2 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n")
    body = f"import holefill_rs as hf\nv, f = hf.load_mesh({str(path)!r})\nhf.fill_holes((v, f))"
    assert loaded_after(body) == []


def test_trimesh_in_gives_trimesh_out():
    body = (
        "import trimesh, holefill_rs as hf\n"
        "m = trimesh.creation.icosphere()\n"
        "out, _ = hf.fill_holes(m)\n"
        "assert isinstance(out, trimesh.Trimesh)"
    )
    assert "trimesh" in loaded_after(body)


def test_every_public_name_resolves():
    import holefill_rs

    for name in holefill_rs.__all__:
        assert getattr(holefill_rs, name) is not None, name
    assert set(holefill_rs.__all__) <= set(dir(holefill_rs))
    try:
        holefill_rs.no_such_name
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("an unknown name must raise AttributeError")

"""The add-on's one geometry path for F12 and the viewport (issue 9 item 4), in background
Blender (helpers/geometry_sync.py): a mesh datablock drawn by three objects is exported and
uploaded once; after a move nothing is exported or uploaded but instance matrices; a geometry
edit of one object exports and uploads that mesh alone (also when three objects share it); a
material edit touches no mesh. Each edited viewport frame is compared with the same scene
exported and rendered from scratch (F12's path, a renderer of its own): the expected image."""

import os

import pytest

from blender_util import HELPERS, requires_blender, requires_native, run_blender

pytestmark = [requires_blender, requires_native]


@pytest.fixture(scope="module")
def steps(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("geometry_sync")
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1",
                       "--python", os.path.join(HELPERS, "geometry_sync.py")],
                      env={"TMPDIR": str(tmp)}, timeout=300)
    run.assert_clean()
    out = {s["step"]: s for s in run.json_lines("VCT_GEOMETRY")}
    assert set(out) == {"f12", "move", "edit_sphere", "edit_cube", "edit_material"}, run.output
    return out


def test_f12_exports_and_uploads_one_mesh_per_datablock(steps):
    s = steps["f12"]
    # floor, the cube mesh (three objects), the sphere
    assert s["counters"]["exports"] == 3 and s["counters"]["mesh_uploads"] == 3, s
    assert s["stats"]["instances"] == 5 and s["stats"]["mesh_uploads"] == 3, s


def test_moving_an_object_exports_and_uploads_no_mesh(steps):
    s = steps["move"]
    d = s["delta"]
    assert d["exports"] == 0 and d["mesh_sends"] == 0 and d["mesh_uploads"] == 0, s
    assert d["scene_builds"] == 0 and d["transform_syncs"] == 1, s
    assert s["stats"]["transform_updates"] == 5 and not s["stats"]["uploaded"], s
    assert s["stats"]["uploaded_bytes"] == 5 * 128, s   # the five instance matrices
    assert s["stats"]["rasterized"], s                  # the voxels follow the object
    assert s["finite"] and s["relmse_vs_fresh"] <= 1e-6, s


@pytest.mark.parametrize("name", ["edit_sphere", "edit_cube"])
def test_a_geometry_edit_exports_and_uploads_that_mesh_alone(steps, name):
    s = steps[name]
    d = s["delta"]
    assert d["exports"] == 1 and d["mesh_sends"] == 1 and d["mesh_uploads"] == 1, s
    assert d["scene_builds"] == 0 and d["transform_updates"] == 0, s
    assert s["finite"] and s["relmse_vs_fresh"] <= 1e-6, s


def test_a_material_edit_touches_no_mesh(steps):
    s = steps["edit_material"]
    d = s["delta"]
    assert d["exports"] == 0 and d["mesh_uploads"] == 0 and d["scene_builds"] == 0, s
    assert d["material_syncs"] == 1, s
    assert s["relmse_vs_fresh"] <= 1e-6, s

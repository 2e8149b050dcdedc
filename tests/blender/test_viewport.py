"""The interactive viewport (Rendered shading with VCT) in a Blender window under Xvfb.

One Blender session (helpers/viewport_session.py) runs every step on the showcase scene and
prints what it measured; each test checks one behaviour. Resolution scale 0.25, 32 voxels.
"""

import os
import shutil

import pytest

from blender_util import HELPERS, requires_blender, requires_native, run_blender

requires_xvfb = pytest.mark.skipif(shutil.which("xvfb-run") is None,
                                   reason="xvfb-run is not installed (apt install xvfb)")

EDITS = 200


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("viewport")
    blend = str(tmp / "showcase.blend")
    run_blender(["-b", "--factory-startup", "--python", os.path.join(HELPERS, "make_scene.py"),
                 "--", "showcase", blend]).assert_clean()
    run = run_blender(["--factory-startup", blend, "--python",
                       os.path.join(HELPERS, "viewport_session.py")],
                      env={"TMPDIR": str(tmp), "VCT_VIEWPORT_OUT": str(tmp),
                           "VCT_VIEWPORT_EDITS": str(EDITS)},
                      timeout=400, prefix=["xvfb-run", "-a", "-s", "-screen 0 1280x720x24"])
    run.assert_clean()
    steps = {s["step"]: s for s in run.json_lines("VCT_VIEWPORT")}
    return steps, run.output


pytestmark = [requires_blender, requires_native, requires_xvfb]


def step(session, name):
    steps, output = session
    assert name in steps, output
    return steps[name]


def test_rendered_viewport_is_not_empty(session):
    s = step(session, "rendered")
    assert s["counters"]["renders"] >= 1 and s["counters"]["voxelizations"] >= 1
    assert s["std"] > 0.05, s          # an image, not a flat colour
    assert step(session, "ortho")["std"] > 0.05


def test_camera_view_matches_final_render(session):
    """Camera view fitted to the region vs F12 of the same camera, both through the Standard
    view transform, compared as 16 x 9 block means (display values 0..1)."""
    s = step(session, "final_match")
    assert s["mean_abs"] < 0.02 and s["max_abs"] < 0.12, s


def test_view_draw_does_not_wait_for_the_frame(session):
    """The draw after a view change starts the frame on the render thread and returns with the
    last image (docs/viewport.md "Not blocking Blender"); a later draw takes the frame."""
    s = step(session, "nonblocking")
    assert s["in_flight_after_draw"] and s["renders_after_draw"] == s["renders_before"], s
    assert s["renders_after_settle"] > s["renders_before"], s


def test_red_light_makes_the_viewport_redder(session):
    s = step(session, "red")
    assert s["after"]["redness"] > s["before"]["redness"] + 0.03, s
    # a light change re-voxelizes but re-exports and re-uploads no mesh
    assert s["counters_after"]["exports"] == s["counters_before"]["exports"]
    assert s["counters_after"]["uploads"] == s["counters_before"]["uploads"]
    assert s["counters_after"]["voxelizations"] > s["counters_before"]["voxelizations"]


def test_moving_an_object_revoxelizes_without_reexport(session):
    s = step(session, "move")
    assert s["after"]["voxelizations"] > s["before"]["voxelizations"], s
    assert s["after"]["exports"] == s["before"]["exports"], s  # transform only: cached mesh
    # ... and without a new scene or any mesh upload: the instance matrices alone (issue 9 item 4)
    for key in ("scene_builds", "mesh_sends", "mesh_uploads", "uploads"):
        assert s["after"][key] == s["before"][key], (key, s)
    assert s["after"]["transform_updates"] > s["before"]["transform_updates"], s


def test_orbiting_only_redraws(session):
    s = step(session, "orbit")
    before, after = s["before"], s["after"]
    assert after["renders"] >= before["renders"] + 3, s
    for key in ("exports", "scene_builds", "voxelizations", "uploads", "light_syncs", "mesh_uploads",
                "transform_updates"):
        assert after[key] == before[key], (key, s)


def test_hud_toggles(session):
    s = step(session, "hud")
    assert s["on_changed"] > 0.05, s
    assert s["off_changed"] < 0.01, s


def test_editing_session_memory_is_flat(session):
    s = step(session, "memory")
    assert s["edits"] == EDITS
    growth = s["rss_end_mib"] - s["rss_start_mib"]
    print("RSS growth over %d edits: %.1f MiB (%.0f -> %.0f MiB), %.1f s" % (
        EDITS - 20, growth, s["rss_start_mib"], s["rss_end_mib"], s["seconds"]))
    assert growth < 40.0, s
    assert s["counters"]["renders"] >= EDITS


def test_viewport_without_meshes_settles():
    """No mesh: nothing to voxelize, so the first frame is final; an idle viewport must not
    re-render (it did every frame, at 100 % CPU)."""
    run = run_blender(["--factory-startup", "--python", os.path.join(HELPERS, "viewport_idle.py")],
                      timeout=120, prefix=["xvfb-run", "-a", "-s", "-screen 0 1280x720x24"])
    run.assert_clean()
    s, = run.json_lines("VCT_VIEWPORT_IDLE")
    assert s["before"]["renders"] >= 1, s   # it did draw
    assert s["after"]["renders"] == s["before"]["renders"], s
    assert s["after"]["draws"] - s["before"]["draws"] <= 2, s

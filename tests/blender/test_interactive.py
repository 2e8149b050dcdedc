"""F12 in an interactive Blender (under Xvfb) renders the same image as `blender -b`."""

import os
import shutil

import pytest

from blender_util import HELPERS, image_info, requires_blender, requires_native, run_blender

requires_xvfb = pytest.mark.skipif(shutil.which("xvfb-run") is None,
                                   reason="xvfb-run is not installed (apt install xvfb)")


@requires_blender
@requires_native
@requires_xvfb
def test_f12_render_matches_background_render(tmp_path):
    blend = str(tmp_path / "showcase.blend")
    run_blender(["-b", "--factory-startup", "--python", os.path.join(HELPERS, "make_scene.py"),
                 "--", "showcase", blend]).assert_clean()

    env = {"TMPDIR": str(tmp_path)}
    batch = run_blender(["-b", "--factory-startup", blend, "-E", "VCT",
                         "-o", str(tmp_path / "batch_####"), "-F", "OPEN_EXR", "-f", "1"], env=env)
    batch.assert_clean()
    batch_path = str(tmp_path / "batch_0001.exr")

    ui_path = str(tmp_path / "f12.exr")
    env["VCT_F12_OUTPUT"] = ui_path
    ui = run_blender(["--factory-startup", blend, "--python", os.path.join(HELPERS, "f12.py")],
                     env=env, timeout=300,
                     prefix=["xvfb-run", "-a", "-s", "-screen 0 1280x720x24"])
    ui.assert_clean()
    assert "VCT_F12 background=False engine=VCT" in ui.output, ui.output
    assert "VCT_F12 result=['FINISHED']" in ui.output, ui.output

    info, = image_info([ui_path], reference=batch_path)
    assert (info["width"], info["height"]) == (320, 180)
    assert info["nan"] == 0
    assert info["diff"]["max"] < 1e-3 and info["diff"]["over_1e-3"] == 0, info["diff"]


@requires_blender
@requires_xvfb
def test_panels_draw_for_vct(tmp_path):
    """The Render, Light, Material, World and Camera tabs draw with VCT as engine, error-free."""
    run = run_blender(["--factory-startup", "--python", os.path.join(HELPERS, "ui_tour.py")],
                      env={"TMPDIR": str(tmp_path)}, timeout=300,
                      prefix=["xvfb-run", "-a", "-s", "-screen 0 1280x720x24"])
    run.assert_clean()
    drawn = run.json_lines("VCT_UI")
    assert drawn and [t[2] for t in drawn[0]] == ["RENDER", "DATA", "MATERIAL", "WORLD", "DATA"]
    assert "Error" not in run.output, run.output

"""The viewport's draw path on each Blender version: the builtin image shader that compat names
exists in that version's gpu.shader and draws viewport.region_batch's quad pixel for pixel.

Runs in background mode (also on the bpy wheels, which have no GUI): a tiny EEVEE render
initialises the GPU (Mesa llvmpipe on CI), then an offscreen buffer is drawn into.
"""
import os

import pytest

from blender_util import HELPERS, requires_blender, requires_native, run_blender

# Blender 3.4 in background mode draws nothing into the offscreen buffer (measured: all zeros
# after the same EEVEE initialisation); its viewport draw path is tested under Xvfb instead
# (test_viewport.py), so this test is for the bpy wheels, which have no GUI.
WHEEL = bool(os.environ.get("VCT_BLENDER")) and not os.environ["VCT_BLENDER"].startswith("3.")


@requires_blender
@requires_native
@pytest.mark.skipif(not WHEEL, reason="Blender 3.4's viewport drawing is tested under Xvfb "
                    "(test_viewport.py); in background mode it draws nothing offscreen")
def test_image_shader_exists_and_draws_the_region_quad(tmp_path):
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1", "--python",
                       os.path.join(HELPERS, "gpu_image_shader.py")],
                      env={"TMPDIR": str(tmp_path)}, timeout=300)
    run.assert_clean()
    out, = run.json_lines("VCT_GPU")
    # The name is one of this version's builtin shaders (the ValueError lists them); 3.4 lists
    # only the new names but still accepts '2D_IMAGE', which draws below.
    if tuple(out["version"]) >= (4, 0, 0):
        assert "'%s'" % out["shader"] in out["builtins_error"], out["builtins_error"]
        assert "'2D_IMAGE'" not in out["builtins_error"]
    w, h = out["width"], out["height"]
    for y in range(h):
        for x in range(w):
            r, g, b, a = out["pixels"][y * w + x]
            # texel (x, y) lands on pixel (x, y): the quad covers the region exactly
            assert abs(r - x / w) < 0.01 and abs(g - y / h) < 0.01, (x, y, out["pixels"][y * w + x])
            assert abs(b - 0.5) < 0.01 and abs(a - 1.0) < 0.01

"""Cancelling a still from Blender (issue 10 item 3): Ctrl-C in `blender -b` (Blender's break
event, what Esc is in the UI) stops a 4K render within a second, and nothing is saved. Before
the native render checked a cancel flag, the frame ran to its end (37 s measured) first."""

import os
import signal
import subprocess
import time

import pytest

from blender_util import REPO, VCT_BLENDER, requires_blender, requires_native

_VERSION = os.environ.get("VCT_BLENDER", "").strip()
WHEEL = bool(_VERSION) and not _VERSION.startswith("3.")  # as tests/conftest.py

SLOW_4K = ("import bpy; s = bpy.context.scene; s.render.engine = 'VCT'; "
           "s.render.resolution_x, s.render.resolution_y, s.render.resolution_percentage = 3840, 2160, 100; "
           "v = s.vct; v.voxel_resolution = 32; v.diffuse_cones = '16'; v.gi_subsample = '1'; v.bounces = 2")


@requires_blender
@requires_native
@pytest.mark.skipif(WHEEL, reason="the bpy wheel has no command line to send Ctrl-C to")
def test_ctrl_c_stops_a_4k_render_within_a_second(tmp_path):
    out = str(tmp_path / "frame_####")
    proc = subprocess.Popen([VCT_BLENDER, "-b", "--factory-startup", "--python-expr", SLOW_4K, "-E", "VCT",
                             "-o", out, "-F", "PNG", "-f", "1"], cwd=REPO, text=True,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            env=dict(os.environ, PYTHONDONTWRITEBYTECODE="1"))
    lines = []
    try:
        for line in proc.stdout:  # wait until the native render is under way
            lines.append(line)
            if "VCT | Rendering" in line:
                break
        time.sleep(1.0)
        t0 = time.perf_counter()
        proc.send_signal(signal.SIGINT)
        rest, _ = proc.communicate(timeout=120)
        latency = time.perf_counter() - t0
    finally:
        if proc.poll() is None:
            proc.kill()
    output = "".join(lines) + rest
    assert "VCT | Rendering 3840 x 2160" in output, output
    assert "Cancelled" in output, output
    assert "Saved:" not in output and not list(tmp_path.glob("frame_*")), output
    assert "Traceback" not in output, output
    # within a second of the break, plus Blender's own exit (~0.1 s measured)
    assert latency < 1.5, (latency, output)

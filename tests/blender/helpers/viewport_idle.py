"""Leave VCT's Rendered viewport idle on a scene without meshes (under Xvfb) and count renders.

    xvfb-run vct-blender --factory-startup --python viewport_idle.py

The factory scene loses every mesh (camera and light stay). Once the viewport has drawn, nothing
changes for IDLE_S seconds: a settled viewport renders nothing more in that time. Prints one
'VCT_VIEWPORT_IDLE {json}' line, then quits.
"""

import json
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from viewport_session import counters, run_steps, view3d  # noqa: E402

IDLE_S = 2.0


def session():
    scene = bpy.context.scene
    for obj in [o for o in scene.objects if o.type == 'MESH']:
        bpy.data.objects.remove(obj)
    scene.render.engine = 'VCT'
    scene.vct.voxel_resolution = 16
    scene.vct.resolution_scale = 0.25
    scene.vct.progressive = True
    _window, area, _region = view3d()
    area.spaces.active.shading.type = 'RENDERED'
    area.tag_redraw()
    t0 = time.time()
    while counters()["renders"] == 0 and time.time() - t0 < 30.0:
        yield 0.1
    yield 0.5   # let a first unconverged frame or two pass, as a user would
    before = counters()
    t1 = time.time()
    while time.time() - t1 < IDLE_S:
        yield 0.1
    after = counters()
    print("VCT_VIEWPORT_IDLE " + json.dumps(dict(before=before, after=after, idle_s=IDLE_S)),
          flush=True)


if __name__ == "__main__":
    run_steps(session())

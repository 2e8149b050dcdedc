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
import traceback

import bpy

IDLE_S = 2.0


def counters():
    return dict(sys.modules["vct.viewport"].COUNTERS)


def view3d():
    window = bpy.context.window_manager.windows[0]
    area = max((a for a in window.screen.areas if a.type == 'VIEW_3D'),
               key=lambda a: a.width * a.height)
    return area


def session():
    scene = bpy.context.scene
    for obj in [o for o in scene.objects if o.type == 'MESH']:
        bpy.data.objects.remove(obj)
    scene.render.engine = 'VCT'
    scene.vct.voxel_resolution = 16
    scene.vct.resolution_scale = 0.25
    scene.vct.progressive = True
    area = view3d()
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


def driver():
    gen = session()

    def tick():
        try:
            return next(gen)
        except StopIteration:
            bpy.ops.wm.quit_blender()
        except Exception:
            traceback.print_exc()
            sys.stdout.flush()
            os._exit(1)
        return None

    bpy.app.timers.register(tick, first_interval=1.0)


if __name__ == "__main__":
    driver()

"""Drive VCT's interactive viewport in a Blender window (under Xvfb) and print what happened.

    xvfb-run vct-blender --factory-startup SCENE.blend --python viewport_session.py

Environment: VCT_VIEWPORT_OUT (directory for screenshots and the final render),
VCT_VIEWPORT_EDITS (edits of the memory session, default 200; 0 skips it).
Prints 'VCT_VIEWPORT {json}' lines, one per step, then quits. Steps run from a timer as a
generator: each action returns to Blender's event loop, which evaluates the depsgraph (calling
view_update) and redraws (view_draw), before the next step looks at the result.
"""

import json
import math
import os
import sys
import time
import traceback

import bpy
import numpy as np
from mathutils import Quaternion

OUT = os.environ.get("VCT_VIEWPORT_OUT", "/tmp")
EDITS = int(os.environ.get("VCT_VIEWPORT_EDITS", "200"))


def report(step, **values):
    print("VCT_VIEWPORT " + json.dumps(dict(step=step, **values)), flush=True)


def rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


def view3d():
    window = bpy.context.window_manager.windows[0]
    areas = [a for a in window.screen.areas if a.type == 'VIEW_3D']
    area = max(areas, key=lambda a: a.width * a.height)
    region = next(r for r in area.regions if r.type == 'WINDOW')
    return window, area, region


def counters():
    return dict(sys.modules["vct.viewport"].COUNTERS)


def viewport_stats():
    return dict(sys.modules["vct.viewport"].LAST_STATS)


def screenshot(name):
    """The viewport region of a window screenshot: float [H, W, 3] display values (0..1)."""
    window, area, region = view3d()
    path = os.path.join(OUT, name + ".png")
    with bpy.context.temp_override(window=window, area=area):
        bpy.ops.screen.screenshot(filepath=path)
    img = bpy.data.images.load(path)
    w, h = img.size
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    px = px.reshape(h, w, 4)[:, :, :3]
    return px[region.y:region.y + region.height, region.x:region.x + region.width]


def summary(px):
    mean = px.reshape(-1, 3).mean(axis=0)
    return {"mean": [float(c) for c in mean], "std": float(px.std()),
            "shape": list(px.shape[:2]), "redness": float(mean[0] - 0.5 * (mean[1] + mean[2]))}


def blocks(px, nx=16, ny=9):
    h, w = px.shape[:2]
    ys = np.linspace(0, h, ny + 1).astype(int)
    xs = np.linspace(0, w, nx + 1).astype(int)
    return np.array([[px[ys[j]:ys[j + 1], xs[i]:xs[i + 1]].mean(axis=(0, 1))
                      for i in range(nx)] for j in range(ny)])


def settle(timeout=60.0):
    """Yields until the viewport has drawn after the last change and light has converged."""
    _window, area, _region = view3d()
    area.tag_redraw()
    t0 = time.time()
    last = -1
    while time.time() - t0 < timeout:
        yield 0.2
        c = counters()
        stats = viewport_stats()  # (a frame still in flight shows up in a later draw)
        if c["renders"] == last and stats.get("converged", False) and not stats.get("in_flight", False):
            return
        last = c["renders"]
        area.tag_redraw()


def session():
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    scene.view_settings.view_transform = 'Standard'
    scene.view_settings.look = 'None'
    scene.render.dither_intensity = 0.0
    vct = scene.vct
    vct.voxel_resolution = 32
    vct.diffuse_cones = '5'
    vct.indirect_specular = False
    vct.bounces = 1
    vct.shadow_map_size = 512
    vct.shadow_filter = 'PCF'
    vct.resolution_scale = 0.25
    vct.progressive = True

    window, area, region = view3d()
    space = area.spaces.active
    space.overlay.show_overlays = False
    space.show_gizmo = False
    for attr in ("show_region_toolbar", "show_region_ui", "show_region_header",
                 "show_region_tool_header"):
        if hasattr(space, attr):
            setattr(space, attr, False)
    rv3d = space.region_3d
    rv3d.view_perspective = 'PERSP'
    space.shading.type = 'RENDERED'
    yield from settle()

    # 1. the viewport is not empty
    first = screenshot("rendered")
    report("rendered", counters=counters(), stats_converged=viewport_stats().get("converged"),
           region=[region.width, region.height], **summary(first))

    # 2. orbit: redraws only
    before = counters()
    for k in range(3):
        rv3d.view_rotation = Quaternion((0, 0, 1), math.radians(10)) @ rv3d.view_rotation
        yield from settle()
    report("orbit", before=before, after=counters())

    # 2b. a draw does not wait for its frame: turn the view, draw once synchronously
    rv3d.view_rotation = Quaternion((0, 0, 1), math.radians(10)) @ rv3d.view_rotation
    before = counters()["renders"]
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.wm.redraw_timer(type='DRAW', iterations=1)
    after_draw = counters()["renders"]
    in_flight = bool(viewport_stats().get("in_flight", False))
    yield from settle()
    report("nonblocking", renders_before=before, renders_after_draw=after_draw,
           in_flight_after_draw=in_flight, renders_after_settle=counters()["renders"])

    # 3. orthographic view draws too
    rv3d.view_perspective = 'ORTHO'
    yield from settle()
    report("ortho", **summary(screenshot("ortho")))
    rv3d.view_perspective = 'PERSP'
    yield from settle()

    # 4. light colour -> red
    white = summary(screenshot("before_red"))
    before = counters()
    for light in bpy.data.lights:
        light.color = (1.0, 0.05, 0.05)
    yield from settle()
    report("red", before=white, after=summary(screenshot("red")), counters_before=before,
           counters_after=counters())

    # 5. move an object
    before = counters()
    bpy.data.objects["Cube"].location.x += 0.5
    yield from settle()
    report("move", before=before, after=counters())
    moved = screenshot("moved")

    # 6. HUD on / off
    vct.show_hud = True
    yield from settle()
    hud_on = screenshot("hud_on")
    vct.show_hud = False
    yield from settle()
    hud_off = screenshot("hud_off")
    h = hud_on.shape[0]
    # The HUD's panel sits in the top left corner of the image.
    corner = (slice(h - min(h, 120), h), slice(0, min(hud_on.shape[1], 200)))
    changed_on = float((np.abs(hud_on[corner] - hud_off[corner]).max(axis=2) > 0.1).mean())
    # HUD off again: the same image as before it was switched on.
    changed_off = float((np.abs(moved[corner] - hud_off[corner]).max(axis=2) > 0.1).mean())
    report("hud", on_changed=changed_on, off_changed=changed_off)

    # 7. camera view fitted to the region against a final render of the same camera
    for light in bpy.data.lights:
        light.color = (1.0, 1.0, 1.0)
    scene.render.resolution_x, scene.render.resolution_y = region.width, region.height
    scene.render.resolution_percentage = 25
    scene.camera.data.show_passepartout = False
    rv3d.view_perspective = 'CAMERA'
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_center_camera()
    yield from settle()
    view = screenshot("camera_view")
    scene.render.filepath = os.path.join(OUT, "final.png")
    scene.render.image_settings.file_format = 'PNG'
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(os.path.join(OUT, "final.png"))
    w, hh = img.size
    px = np.empty(w * hh * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    final = px.reshape(hh, w, 4)[:, :, :3]
    # view_center_camera leaves a 2-pixel margin around the camera frame
    diff = np.abs(blocks(view[2:-2, 2:-2]) - blocks(final))
    report("final_match", mean_abs=float(diff.mean()), max_abs=float(diff.max()),
           view=summary(view), final=summary(final))
    rv3d.view_perspective = 'PERSP'
    yield from settle()

    # 8. memory over a scripted editing session
    if EDITS:
        cube = bpy.data.objects["Cube"]
        light = bpy.data.lights[0]
        start_rss = None
        t0 = time.time()
        for i in range(EDITS):
            kind = i % 4
            if kind == 0:
                cube.location.z = 0.2 * math.sin(i)
            elif kind == 1:
                light.color = (1.0, 0.5 + 0.5 * math.sin(i), 1.0)
            elif kind == 2:
                light.energy *= 1.01
            else:
                rv3d.view_rotation = Quaternion((0, 0, 1), math.radians(3)) @ rv3d.view_rotation
            area.tag_redraw()
            renders = counters()["renders"]
            for _ in range(50):
                yield 0.01
                if counters()["renders"] > renders:
                    break
            if i == 19:
                start_rss = rss_mib()
        report("memory", edits=EDITS, rss_start_mib=start_rss, rss_end_mib=rss_mib(),
               seconds=time.time() - t0, counters=counters())


def run_steps(gen):
    """Runs the generator `gen` from Blender's timer (each yield: seconds until the next step),
    then quits Blender; an exception prints its traceback and exits with status 1."""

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
    run_steps(session())

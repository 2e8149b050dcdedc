"""Viewport benchmark (docs/performance.md), not a test: run in a Blender window under Xvfb.

    xvfb-run -s "-screen 0 1280x720x24" vct-blender --factory-startup ATRIUM.blend \
        --python viewport_bench.py

Preview preset (VCT_BENCH_PRESET=DRAFT|PREVIEW|FINAL for another), resolution scale chosen so
that the image is 640 pixels wide. Prints 'VCT_BENCH {json}': orbit frame times (view_draw through wm.redraw_timer, which
draws synchronously; view_draw no longer waits for the frame, so these are the draws' own time),
orbit latency (camera turned -> the new frame taken by a draw, through the event loop), latency from a light colour change to the updated frame (through the event
loop: view_update + voxelization + render), and EEVEE's viewport frame time on the same view.
"""

import json
import math
import statistics
import sys
import time

import bpy
from mathutils import Quaternion

sys.path.insert(0, __import__("os").path.dirname(__file__))
from viewport_session import counters, run_steps, view3d, viewport_stats  # noqa: E402


def draw_times(window, area, region, rv3d, frames, rotate=True):
    times = []
    for _ in range(frames):
        if rotate:
            rv3d.view_rotation = Quaternion((0, 0, 1), math.radians(2)) @ rv3d.view_rotation
        t0 = time.perf_counter()
        with bpy.context.temp_override(window=window, area=area, region=region):
            bpy.ops.wm.redraw_timer(type='DRAW', iterations=1)
        times.append(1000.0 * (time.perf_counter() - t0))
    return times


def bench():
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    bpy.ops.vct.apply_preset(preset=__import__('os').environ.get('VCT_BENCH_PRESET', 'PREVIEW'))
    window, area, region = view3d()
    space = area.spaces.active
    space.overlay.show_overlays = False
    rv3d = space.region_3d
    rv3d.view_perspective = 'CAMERA'
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_center_camera()
    rv3d.view_perspective = 'PERSP'
    scene.vct.resolution_scale = 640.0 / region.width
    space.shading.type = 'RENDERED'
    for _ in range(40):   # converge (progressive bounces)
        area.tag_redraw()
        yield 0.3
        if viewport_stats().get("converged") and counters()["renders"] > 0:
            break
    c0 = counters()
    vp = sys.modules["vct.viewport"]
    del vp.DRAW_MS[:]
    orbit = draw_times(window, area, region, rv3d, 20)
    c1 = counters()
    view_draw_ms = list(vp.DRAW_MS)  # (view_draw itself; the region's other drawing aside)
    # Pipelined view_draw (docs/viewport.md): the draws above return with the last finished
    # image; camera moved -> frame drawn is the frame's own time, measured from its start.
    frame_latencies = []
    for _ in range(5):
        rv3d.view_rotation = Quaternion((0, 0, 1), math.radians(2)) @ rv3d.view_rotation
        renders = counters()["renders"]
        t0 = time.perf_counter()
        area.tag_redraw()
        while counters()["renders"] == renders and time.perf_counter() - t0 < 30:
            yield 0.001
        frame_latencies.append(1000.0 * (time.perf_counter() - t0))
    size = viewport_stats().get("frame_ms"), [int(round(region.width * scene.vct.resolution_scale)),
                                               int(round(region.height * scene.vct.resolution_scale))]
    median_gpu = viewport_stats().get("median_gpu_ms", {})

    latencies = []
    light = next(o for o in scene.objects if o.type == 'LIGHT' and o.data.type == 'SPOT').data
    for k in range(5):
        renders = counters()["renders"]
        light.color = (1.0, 0.5 + 0.1 * k, 0.5)
        t0 = time.perf_counter()
        while counters()["renders"] == renders and time.perf_counter() - t0 < 30:
            yield 0.001
        latencies.append(1000.0 * (time.perf_counter() - t0))
        st = viewport_stats()
        print("LIGHT_EDIT", round(latencies[-1], 1), "frame_ms", round(st.get("frame_ms", -1), 1),
              "gpu", {k: round(v, 1) for k, v in st.get("gpu_ms", {}).items()}, "cpu", {k: round(v, 1) for k, v in st.get("cpu_ms", {}).items()},
              "relit", st.get("last_frame"), flush=True)
        while not viewport_stats().get("converged"):
            area.tag_redraw()
            yield 0.05

    space.shading.type = 'SOLID'
    scene.render.engine = 'BLENDER_EEVEE'
    space.shading.type = 'RENDERED'
    yield 1.0
    draw_times(window, area, region, rv3d, 3)  # shaders compile on first use
    eevee = draw_times(window, area, region, rv3d, 20)

    print("VCT_BENCH " + json.dumps({
        "region": [region.width, region.height], "image": size[1],
        "orbit_ms": orbit, "orbit_median_ms": statistics.median(orbit),
        "orbit_fps": 1000.0 / statistics.median(orbit),
        "orbit_counters": {k: c1[k] - c0[k] for k in c0},
        "view_draw_ms": view_draw_ms, "view_draw_median_ms": statistics.median(view_draw_ms),
        "orbit_latency_ms": frame_latencies, "orbit_latency_median_ms": statistics.median(frame_latencies),
        "median_gpu_ms": median_gpu,
        "light_latency_ms": latencies, "light_latency_median_ms": statistics.median(latencies),
        "eevee_ms": eevee, "eevee_median_ms": statistics.median(eevee),
        "eevee_region": [region.width, region.height]}), flush=True)


run_steps(bench())

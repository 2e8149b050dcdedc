"""Benchmark, run inside Blender: time from pressing render to the first frame, split into stages.

    bin/vct-blender -b SCENE.blend --python benchmarks/render_timing.py -- --width 1280 --height 720 \
        --snapshot /tmp/scene.vctb --json /tmp/timing.json

Stages are those of the engine's render(): export from the depsgraph, conversion to native
structs, renderer (context + shaders) start, first frame (upload + passes + read back), then a
full `bpy.ops.render.render()` end to end. --snapshot writes the exported scene for vct_bench,
which replays it on machines without Blender (the GPU server).
"""
import argparse
import json
import sys
import time

import bpy

from vct import _native, export
from vct.engine import native_renderer

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser()
ap.add_argument("--width", type=int, default=1280)
ap.add_argument("--height", type=int, default=720)
ap.add_argument("--snapshot")
ap.add_argument("--json")
args = ap.parse_args(argv)

scene = bpy.context.scene
scene.render.resolution_x = args.width
scene.render.resolution_y = args.height
scene.render.resolution_percentage = 100
scene.render.engine = "VCT"
depsgraph = bpy.context.evaluated_depsgraph_get()

vn = _native.load()
t0 = time.perf_counter()
exported = export.export_scene(depsgraph)
t1 = time.perf_counter()
native_scene, settings = export.to_native(vn, exported)
t2 = time.perf_counter()
renderer = native_renderer(vn)
t3 = time.perf_counter()
image, stats = renderer.render(native_scene, settings, args.width, args.height)
t4 = time.perf_counter()
image2, stats2 = renderer.render(native_scene, settings, args.width, args.height)
t5 = time.perf_counter()
if args.snapshot:
    native_scene.save(args.snapshot, settings)

t6 = time.perf_counter()
bpy.ops.render.render()
t7 = time.perf_counter()

result = {
    "triangles": stats["triangles"],
    "light_frusta": stats["lights"],
    "width": args.width,
    "height": args.height,
    "export_ms": 1000 * (t1 - t0),
    "to_native_ms": 1000 * (t2 - t1),
    "renderer_start_ms": 1000 * (t3 - t2),
    "first_frame_ms": 1000 * (t4 - t3),
    "first_frame_upload_ms": stats["cpu_ms"]["upload"],
    "first_frame_gpu_ms": stats["timings_ms"],
    "export_plus_upload_ms": 1000 * (t2 - t0) + stats["cpu_ms"]["upload"],
    "press_render_to_first_pass_ms": 1000 * (t3 - t0) + stats["cpu_ms"]["upload"],
    "press_render_to_image_ms": 1000 * (t4 - t0),
    "second_frame_ms": 1000 * (t5 - t4),
    "second_frame_gpu_ms": stats2["timings_ms"],
    "render_operator_total_ms": 1000 * (t7 - t6),
    "device": renderer.info()["renderer"],
}
print("VCT-BENCH " + json.dumps(result))
if args.json:
    with open(args.json, "w") as f:
        json.dump(result, f, indent=2)

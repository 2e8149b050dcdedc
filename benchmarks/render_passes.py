"""Benchmark, run inside Blender: what the render passes cost a final still.

    bin/vct-blender -b [SCENE.blend] --python benchmarks/render_passes.py -- --width 1280 --height 720

Renders the scene with the native renderer without passes and with every pass VCT fills, in turn
(`--repeat` times each, after one warm-up of each), and prints the medians of the wall time of
render(), of the deferred pass' GPU time and of the read-back, and the passes' memory; then one
bpy.ops.render.render() of each (Blender's own result handling included). --json writes them.
"""
import argparse
import json
import statistics
import sys
import time

import bpy

from vct import _native, export
from vct.engine import native_renderer
from vct.export import passes as render_passes

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
ap = argparse.ArgumentParser()
ap.add_argument("--width", type=int, default=1280)
ap.add_argument("--height", type=int, default=720)
ap.add_argument("--repeat", type=int, default=3)
ap.add_argument("--json")
args = ap.parse_args(argv)

scene = bpy.context.scene
scene.render.resolution_x = args.width
scene.render.resolution_y = args.height
scene.render.resolution_percentage = 100
scene.render.engine = "VCT"
vn = _native.load()
native_scene, settings = export.to_native(vn, export.export_scene(bpy.context.evaluated_depsgraph_get()))
renderer = native_renderer(vn)
ALL = [p.native for p in render_passes.PASSES]

runs = {"none": [], "all": []}
for i in range(args.repeat + 1):
    for key, names in (("none", []), ("all", ALL)):
        t0 = time.perf_counter()
        _, stats = renderer.render(native_scene, settings, args.width, args.height, names)
        wall = 1000.0 * (time.perf_counter() - t0)
        if i:  # the first of each compiles its shader variant
            runs[key].append({"wall_ms": wall, "deferred_gpu_ms": stats["timings_ms"].get("deferred", 0.0),
                              "readback_ms": stats["cpu_ms"]["readback"],
                              "pass_bytes": stats["memory_bytes"].get("render_passes", 0)})

result = {"width": args.width, "height": args.height, "device": renderer.info()["renderer"]}
for key, rows in runs.items():
    result[key] = {k: statistics.median(r[k] for r in rows) for k in rows[0]}


def f12(on):
    for p in render_passes.PASSES:
        setattr(bpy.context.view_layer, p.prop, on)
    t0 = time.perf_counter()
    bpy.ops.render.render()
    return 1000.0 * (time.perf_counter() - t0)


f12(False)
result["f12_none_ms"] = f12(False)
result["f12_all_ms"] = f12(True)
print("VCT_PASSES_BENCH " + json.dumps(result), flush=True)
if args.json:
    with open(args.json, "w") as f:
        json.dump(result, f, indent=1)

"""Soak benchmark (issue 10 item 7): many renders in one Blender process, RSS recorded.

    bin/vct-blender -b SCENE.blend --python benchmarks/soak.py -- [--renders 1000] \
        [--percentage 10] [--json OUT.json] [--edit]

Each iteration renders the scene with bpy.ops.render.render (F12's path: export, native render,
read-back into Blender's result); with --edit every iteration also moves a light and changes a
material colour first, so export and upload run each time. Records the process's resident set
(VmRSS, /proc/self/status) after each render: on llvmpipe the GPU's memory is in it too; on a GPU
`vct_native`'s memory_bytes (what it allocated) is the reference. Prints a summary and the growth
from the end of the first 10 % of renders (warm-up: caches, shaders) to the end. Edits in the
interactive viewport (a Blender window under Xvfb): benchmarks/soak_viewport.py.
"""
import argparse
import json
import sys
import time

import bpy


def rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("--renders", type=int, default=1000)
    p.add_argument("--percentage", type=int, default=10)
    p.add_argument("--json", default=None)
    p.add_argument("--edit", action="store_true")
    a = p.parse_args(argv)
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    scene.render.resolution_percentage = a.percentage
    light = next((o for o in scene.objects if o.type == 'LIGHT'), None)
    mat = next((m for m in bpy.data.materials if m.use_nodes), None)
    rss, times = [], []
    for i in range(a.renders):
        if a.edit:
            if light is not None:
                light.location.x += 0.01 if i % 2 == 0 else -0.01
            if mat is not None:
                node = mat.node_tree.nodes.get("Principled BSDF")
                if node is not None:
                    node.inputs[0].default_value = (0.5 + 0.3 * (i % 2), 0.5, 0.5, 1.0)
        t0 = time.perf_counter()
        bpy.ops.render.render()
        times.append(time.perf_counter() - t0)
        rss.append(rss_mib())
    warm = max(1, a.renders // 10)
    out = {"renders": a.renders, "edit": a.edit, "percentage": a.percentage,
           "rss_mib_first": rss[0], "rss_mib_after_warmup": rss[warm - 1], "rss_mib_last": rss[-1],
           "rss_mib_max": max(rss), "growth_after_warmup": rss[-1] / rss[warm - 1] - 1.0,
           "render_s_median": sorted(times)[len(times) // 2], "rss_mib": rss}
    print("VCT_SOAK %s" % json.dumps({k: v for k, v in out.items() if k != "rss_mib"}), flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


main()

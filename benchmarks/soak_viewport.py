"""Viewport soak (issue 10 item 7): many edits of a scene in one Blender window, RSS after each.

    xvfb-run -a -s "-screen 0 1280x720x24" bin/vct-blender --factory-startup SCENE.blend \
        --python benchmarks/soak_viewport.py -- [--edits 200] [--scale 0.25] [--preset DRAFT]
        [--json OUT.json]

Rendered shading with VCT in the largest 3D view (overlays off, the scene's own VCT settings or
a preset's, Resolution Scale --scale). Each edit is, in turn: a mesh object moved (re-voxelized, no mesh
export), a light's colour, a light's power, a material's base colour (materials re-uploaded),
the view turned (a render only). After each edit the script goes back to Blender's event loop
until the viewport has drawn a frame started after it (view_update, then view_draw; progressive
frames may still follow: the next edit does not wait for them), then
records the process's resident set (VmRSS; on llvmpipe the GPU's memory is in it) and the
renderer's memory_bytes (what it holds on the GPU). Prints 'VCT_SOAK_VIEWPORT {json}' with the
growth from the end of the warm-up (the first 10 % of edits) to the end and the slope of a
straight line through the edits after the warm-up, then quits.
"""
import argparse
import json
import math
import os
import sys
import time

import bpy
from mathutils import Quaternion

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(REPO, "tests", "blender", "helpers"))
from viewport_session import counters, rss_mib, run_steps, view3d, viewport_stats  # noqa: E402


def slope(ys):
    """Least-squares slope of ys against their index (per edit)."""
    n = len(ys)
    if n < 2:
        return 0.0
    mx, my = (n - 1) / 2.0, sum(ys) / n
    return sum((i - mx) * (y - my) for i, y in enumerate(ys)) / sum((i - mx) ** 2 for i in range(n))


def wait_for_render(area, timeout):
    """Yields to the event loop until a draw has taken a frame started after this call (one more
    render, or two if one was in flight), and returns True; False after ``timeout`` seconds."""
    need = counters()["renders"] + 1 + int(bool(viewport_stats().get("in_flight", False)))
    t0 = time.perf_counter()
    while time.perf_counter() - t0 < timeout:
        area.tag_redraw()
        yield 0.01
        if counters()["renders"] >= need:
            return True
    return False


def soak(args):
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    if args.preset:
        bpy.ops.vct.apply_preset(preset=args.preset)
    scene.vct.resolution_scale = args.scale
    window, area, region = view3d()
    space = area.spaces.active
    space.overlay.show_overlays = False
    space.show_gizmo = False
    rv3d = space.region_3d
    rv3d.view_perspective = 'CAMERA'
    with bpy.context.temp_override(window=window, area=area, region=region):
        bpy.ops.view3d.view_center_camera()
    rv3d.view_perspective = 'PERSP'
    space.shading.type = 'RENDERED'
    yield from wait_for_render(area, 300.0)

    meshes = sorted((o for o in scene.objects if o.type == 'MESH'), key=lambda o: len(o.data.vertices))
    obj = meshes[len(meshes) // 2] if meshes else None    # a middling one, not the whole shell
    lights = [o.data for o in scene.objects if o.type == 'LIGHT']
    light = lights[0] if lights else None
    node = next((m.node_tree.nodes.get("Principled BSDF") for m in bpy.data.materials
                 if m.use_nodes and m.users and m.node_tree.nodes.get("Principled BSDF")), None)
    x0 = obj.location.x if obj else 0.0
    energy0 = light.energy if light else 0.0
    color0 = tuple(node.inputs["Base Color"].default_value) if node else None

    rss, memory, seconds, missed, kinds = [], [], [], 0, []
    t_start = time.perf_counter()
    for i in range(args.edits):
        kind = ("move", "light colour", "light power", "material colour", "view")[i % 5]
        if kind == "move" and obj is not None:
            obj.location.x = x0 + 0.2 * math.sin(i)
        elif kind == "light colour" and light is not None:
            light.color = (1.0, 0.75 + 0.25 * math.sin(i), 0.9)
        elif kind == "light power" and light is not None:
            light.energy = energy0 * (1.0 + 0.05 * math.sin(i))
        elif kind == "material colour" and node is not None:
            c = color0
            blue = min(1.0, c[2] * (1.0 + 0.2 * math.sin(i)))
            node.inputs["Base Color"].default_value = (c[0], c[1], blue, c[3])
        else:
            kind = "view"
            rv3d.view_rotation = Quaternion((0, 0, 1), math.radians(3 * math.sin(i))) @ rv3d.view_rotation
        kinds.append(kind)
        t0 = time.perf_counter()
        ok = yield from wait_for_render(area, args.timeout)
        missed += not ok
        seconds.append(time.perf_counter() - t0)
        rss.append(rss_mib())
        memory.append(sum(viewport_stats().get("memory_bytes", {}).values()) / 2.0 ** 20)
        if (i + 1) % 20 == 0:
            print("VCT_SOAK_VIEWPORT_PROGRESS %d edits, RSS %.1f MiB, %.0f s" % (
                i + 1, rss[-1], time.perf_counter() - t_start), flush=True)
    warm = max(1, args.edits // 10)
    after = rss[warm - 1:]
    out = {"scene": os.path.basename(bpy.data.filepath), "edits": args.edits, "scale": args.scale,
           "preset": args.preset,
           "region": [region.width, region.height],
           "triangles": viewport_stats().get("triangles"), "missed": missed,
           "rss_mib_first": rss[0], "rss_mib_after_warmup": rss[warm - 1], "rss_mib_last": rss[-1],
           "rss_mib_max": max(rss), "growth_after_warmup": rss[-1] / rss[warm - 1] - 1.0,
           "slope_mib_per_edit": slope(after),
           "gpu_memory_mib_first": memory[0], "gpu_memory_mib_last": memory[-1],
           "gpu_memory_mib_max": max(memory),
           "edit_s_median": sorted(seconds)[len(seconds) // 2],
           "total_s": time.perf_counter() - t_start, "counters": counters()}
    print("VCT_SOAK_VIEWPORT %s" % json.dumps(out), flush=True)
    if args.json:
        out.update(rss_mib=rss, gpu_memory_mib=memory, edit_s=seconds, kinds=kinds)
        with open(args.json, "w") as f:
            json.dump(out, f, indent=1)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("--edits", type=int, default=200)
    p.add_argument("--scale", type=float, default=0.25)
    p.add_argument("--preset", default=None, help="a VCT preset first (DRAFT, PREVIEW, FINAL)")
    p.add_argument("--timeout", type=float, default=120.0, help="seconds to wait for a frame")
    p.add_argument("--json", default=None)
    run_steps(soak(p.parse_args(argv)))


main()

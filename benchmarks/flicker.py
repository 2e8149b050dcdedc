"""Temporal stability benchmark (issue 11 item 4): flicker of VCT's GI in an animation.

    bin/vct-blender -b ATRIUM.blend --python benchmarks/flicker.py -- \
        [--frames 48] [--resolution 96x54] [--preset PREVIEW] [--samples 64] \
        [--mode inside|bounds|static] [--animation] [--json OUT.json]

A 1.2 m sphere moves through the atrium over --frames frames:
  inside  across the nave at 1 m height, inside the scene's bounds (the voxel grid stays put);
  bounds  up through the open roof and out of the scene's bounding box (the grid refits each frame);
  static  not at all (the baseline: VCT's own frame-to-frame noise).
Every frame is rendered with VCT (the preset) and with Cycles (full GI, 8 bounces, fixed seed:
pixels whose light paths never meet the sphere come out identical from frame to frame). VCT
renders every frame as a still (F12), or with --animation as one animation render (-a: the
frames share a voxel grid with room to grow, docs/gi.md "Placing the grid").

flicker = mean over frame pairs of the mean |V_t - V_(t-1)| over the static pixels, divided by
their mean value; static pixels = those whose Cycles value changes by less than 1 % (relative,
+0.01 floor) over the whole animation. The same measure on Cycles itself is reported (its noise
floor on those pixels: ~0 with the fixed seed).
"""
import argparse
import json
import os
import sys
import tempfile
import time

import bpy
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "cycles"))
import cycles_setup  # noqa: E402


def scene_bounds(scene):
    import mathutils
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for obj in scene.objects:
        if obj.type != 'MESH':
            continue
        for corner in obj.bound_box:
            p = np.array(obj.matrix_world @ mathutils.Vector(corner))
            lo, hi = np.minimum(lo, p), np.maximum(hi, p)
    return lo, hi


def add_mover(scene, mode, frames):
    lo, hi = scene_bounds(scene)
    centre = 0.5 * (lo + hi)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.6, segments=24, ring_count=12,
                                         location=(float(centre[0]), float(centre[1]), 1.0))
    obj = bpy.context.active_object
    obj.name = "flicker_mover"
    mat = bpy.data.materials.new("flicker_mover")
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes.get("Principled BSDF")
    bsdf.inputs["Base Color"].default_value = (0.8, 0.2, 0.1, 1.0)
    obj.data.materials.append(mat)
    if mode == "inside":  # along the longest horizontal axis, 70 % of the way across
        axis = 0 if hi[0] - lo[0] >= hi[1] - lo[1] else 1
        a = centre.copy(); a[axis] = lo[axis] + 0.15 * (hi[axis] - lo[axis]); a[2] = lo[2] + 1.0
        b = a.copy(); b[axis] = lo[axis] + 0.85 * (hi[axis] - lo[axis])
    elif mode == "bounds":  # from under the roof up and out of the bounding box
        a = centre.copy(); a[2] = hi[2] - 1.0
        b = centre.copy(); b[2] = hi[2] + 4.0
    else:
        a = b = centre.copy(); a[2] = b[2] = lo[2] + 1.0
    for f, p in ((1, a), (frames, b)):
        obj.location = tuple(float(v) for v in p)
        obj.keyframe_insert("location", frame=f)
    for fc in obj.animation_data.action.fcurves:
        for k in fc.keyframe_points:
            k.interpolation = 'LINEAR'
    return obj


def render(scene, engine, path):
    scene.render.engine = engine
    t = cycles_setup.render_to_exr(scene, path)
    return cycles_setup.load_exr_pixels(path)[..., :3].astype(np.float64), t


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("--frames", type=int, default=48)
    p.add_argument("--resolution", default="96x54")
    p.add_argument("--preset", default="PREVIEW")
    p.add_argument("--samples", type=int, default=64)
    p.add_argument("--mode", default="inside", choices=("inside", "bounds", "static"))
    p.add_argument("--animation", action="store_true",
                   help="render VCT's frames as one animation render instead of stills")
    p.add_argument("--json", default=None)
    a = p.parse_args(argv)
    scene = bpy.context.scene
    w, h = (int(v) for v in a.resolution.lower().split("x"))
    cycles_setup.configure_full_gi(scene, samples=a.samples, width=w, height=h)
    bpy.ops.vct.apply_preset(preset=a.preset)
    scene.vct.progressive = False
    add_mover(scene, a.mode, a.frames)
    tmp = tempfile.mkdtemp(prefix="vct_flicker_")
    vct, cyc, t_vct, t_cyc = [], [], [], []
    if a.animation:
        scene.frame_start, scene.frame_end = 1, a.frames
        scene.render.engine = "VCT"
        scene.render.image_settings.file_format = 'OPEN_EXR'
        scene.render.filepath = os.path.join(tmp, "vct_####")
        scene.render.use_file_extension = True
        t0 = time.perf_counter()
        bpy.ops.render.render(animation=True, scene=scene.name)
        t_anim = (time.perf_counter() - t0) / a.frames
        for f in range(1, a.frames + 1):
            vct.append(cycles_setup.load_exr_pixels(os.path.join(tmp, "vct_%04d.exr" % f))[..., :3]
                       .astype(np.float64))
            t_vct.append(t_anim)
    for f in range(1, a.frames + 1):
        scene.frame_set(f)
        if not a.animation:
            img, t = render(scene, "VCT", os.path.join(tmp, "vct.exr"))
            vct.append(img); t_vct.append(t)
        img, t = render(scene, "CYCLES", os.path.join(tmp, "cycles.exr"))
        cyc.append(img); t_cyc.append(t)
        print("[flicker] frame %d/%d  VCT %.2f s  Cycles %.2f s" % (f, a.frames, t_vct[-1], t_cyc[-1]), flush=True)
    vct, cyc = np.array(vct), np.array(cyc)
    lum = lambda x: x.mean(axis=-1)  # noqa: E731
    c = lum(cyc)
    change = np.abs(c - c[0]).max(axis=0) / (c[0] + 0.01)
    static = change < 0.01

    def flicker(x):
        d = np.abs(np.diff(lum(x), axis=0))[:, static].mean(axis=1)
        return d / max(lum(x)[:, static].mean(), 1e-9)

    fv, fc = flicker(vct), flicker(cyc)
    out = {
        "mode": a.mode, "vct_animation": a.animation, "frames": a.frames, "width": w, "height": h, "preset": a.preset,
        "cycles_samples": a.samples, "static_pixels": int(static.sum()), "pixels": int(static.size),
        "vct_flicker_mean": float(fv.mean()), "vct_flicker_max": float(fv.max()),
        "cycles_flicker_mean": float(fc.mean()),
        "vct_flicker_per_pair": [round(float(v), 6) for v in fv],
        "vct_render_s_median": float(np.median(t_vct)), "cycles_render_s_median": float(np.median(t_cyc)),
        "blender": bpy.app.version_string, "date": time.strftime("%Y-%m-%d"),
    }
    print(json.dumps({k: v for k, v in out.items() if k != "vct_flicker_per_pair"}, indent=1))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


main()

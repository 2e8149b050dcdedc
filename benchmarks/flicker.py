"""Temporal stability benchmark (issue 11 item 4): flicker of VCT's GI in an animation.

    bin/vct-blender -b ATRIUM.blend --python benchmarks/flicker.py -- \
        [--frames 48] [--resolution 96x54] [--preset PREVIEW] [--samples 64] \
        [--mode inside|bounds|static] [--animation] [--json OUT.json] [--cycles-dir DIR]

A 1.2 m sphere moves through the atrium over --frames frames:
  inside  across the nave at 1 m height, inside the scene's bounds (the voxel grid stays put);
  bounds  up through the open roof and out of the scene's bounding box (a still's grid is fitted
          to the bounds of its frame, on the world lattice);
  static  not at all (the baseline: VCT's own frame-to-frame noise).
Every frame is rendered with VCT (the preset) and with Cycles (full GI, 8 bounces, fixed seed:
pixels whose light paths never meet the sphere come out identical from frame to frame). VCT
renders every frame as a still (F12: bpy.ops.render.render in this Blender), or with
--animation as one animation render: the scene, mover and all, is saved and a second Blender
renders it as `bin/vct-blender -b F.blend -a` does, so that the add-on takes its real `-a` path
(is_animation, engine._frames_from_command_line reading that Blender's command line; the frames
share a voxel grid with room to grow, docs/gi.md "Placing the grid"). The voxel grid of every
frame is recorded (vct_grids_distinct, vct_voxel_size_*).

flicker = mean over frame pairs of the mean |V_t - V_(t-1)| over the static pixels, divided by
their mean value; static pixels = those whose Cycles value changes by less than 1 % (relative,
+0.01 floor) over the whole animation. The same measure on Cycles itself is reported (its noise
floor on those pixels: ~0 with the fixed seed).

Against Cycles, per frame, over all pixels: relMSE, mean ratio (VCT / Cycles mean luminance) and
SSIM of tests/cycles/compare.py; vs_cycles_* are their mean / min / max over the frames.
"""
import argparse
import ast
import json
import os
import subprocess
import sys
import tempfile
import time

import bpy
import numpy as np

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
sys.path.insert(0, os.path.join(REPO, "tests", "cycles"))
import compare  # noqa: E402
import cycles_setup  # noqa: E402

# Run in the Blender that renders the animation (after the .blend loads, before -a): the time
# from render_pre to render_post and the native renderer's voxel grid, per frame.
ANIMATION_HOOK = r"""
import bpy, sys, time
_t0 = {}
def _vct_flicker_pre(scene, *_):
    _t0["t"] = time.perf_counter()
def _vct_flicker_post(scene, *_):
    g = sys.modules["vct_native"]._vct_process_renderer.voxel_grid()
    print("VCT_FLICKER_FRAME", repr((scene.frame_current, time.perf_counter() - _t0["t"],
          float(g["voxel_size"]), tuple(float(v) for v in g["origin"]),
          tuple(int(v) for v in g["dims"]))), flush=True)
bpy.app.handlers.render_pre.append(_vct_flicker_pre)
bpy.app.handlers.render_post.append(_vct_flicker_post)
"""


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


def voxel_grid():
    """(voxel_size, origin, dims) of the grid VCT's last render in this process used."""
    g = sys.modules["vct_native"]._vct_process_renderer.voxel_grid()
    return (float(g["voxel_size"]), tuple(float(v) for v in g["origin"]),
            tuple(int(v) for v in g["dims"]))


def render_animation(scene, frames, tmp):
    """VCT's frames 1..frames as ``blender -b F.blend -a`` renders them: the scene (mover and
    all) is saved and a second Blender renders it with -a on its command line, so the add-on
    takes its real animation path (RenderEngine.is_animation, engine.animation_grid reading
    sys.argv). Returns the per-frame (voxel_size, origin, dims) and render times; the frames
    are tmp/vct_NNNN.exr."""
    saved = (scene.frame_start, scene.frame_end, scene.render.engine, scene.render.filepath,
             scene.render.use_file_extension)
    scene.frame_start, scene.frame_end = 1, frames
    scene.render.engine = "VCT"
    scene.render.image_settings.file_format = 'OPEN_EXR'
    scene.render.filepath = os.path.join(tmp, "vct_####")
    scene.render.use_file_extension = True
    blend = os.path.join(tmp, "flicker_animation.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend, copy=True)
    (scene.frame_start, scene.frame_end, scene.render.engine, scene.render.filepath,
     scene.render.use_file_extension) = saved
    cmd = [os.path.join(REPO, "bin", "vct-blender"), "-b", "--factory-startup", blend,
           "--python-exit-code", "1", "--python-expr", ANIMATION_HOOK, "-a"]
    print("[flicker] " + " ".join(c if c != ANIMATION_HOOK else "<hook>" for c in cmd), flush=True)
    run = subprocess.run(cmd, env=dict(os.environ, BLENDER=bpy.app.binary_path),
                         stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    rows = [ast.literal_eval(line.split("VCT_FLICKER_FRAME", 1)[1])
            for line in run.stdout.splitlines() if line.startswith("VCT_FLICKER_FRAME")]
    missing = [f for f in range(1, frames + 1) if not os.path.exists(os.path.join(tmp, "vct_%04d.exr" % f))]
    if run.returncode or missing or [r[0] for r in rows] != list(range(1, frames + 1)) \
            or "Error: VCT" in run.stdout or "Traceback" in run.stdout:
        raise RuntimeError("the animation render failed (exit %d, frames missing: %s):\n%s"
                           % (run.returncode, missing, run.stdout[-4000:]))
    for r in rows:
        print("[flicker] frame %d/%d  VCT %.2f s (animation)" % (r[0], frames, r[1]), flush=True)
    return [r[2:] for r in rows], [r[1] for r in rows]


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
    p.add_argument("--cycles-dir", default=None,
                   help="keep the Cycles frames here and reuse them when the same mode, frames, "
                        "resolution and samples ask for them again, for the same .blend (a stills and "
                        "an --animation run share them: with the fixed seed they are the same)")
    a = p.parse_args(argv)
    if a.frames < 2:
        p.error("--frames must be at least 2 (flicker compares consecutive frames), not %d" % a.frames)
    try:
        w, h = (int(v) for v in a.resolution.lower().split("x"))
    except ValueError:
        p.error("--resolution must be WIDTHxHEIGHT, e.g. 96x54, not %r" % a.resolution)
    scene = bpy.context.scene
    cycles_setup.configure_full_gi(scene, samples=a.samples, width=w, height=h)
    bpy.ops.vct.apply_preset(preset=a.preset)
    scene.vct.progressive = False
    add_mover(scene, a.mode, a.frames)
    tmp = tempfile.mkdtemp(prefix="vct_flicker_")
    vct, cyc, t_vct, t_cyc, grids = [], [], [], [], []
    cycles_path = None
    if a.cycles_dir:
        os.makedirs(a.cycles_dir, exist_ok=True)
        cycles_path = os.path.join(os.path.abspath(a.cycles_dir), "cycles_%s_%d_%dx%d_%dspp_%%04d.exr" % (
            a.mode, a.frames, w, h, a.samples))
    if a.animation:
        grids, t_vct = render_animation(scene, a.frames, tmp)
        for f in range(1, a.frames + 1):
            vct.append(cycles_setup.load_exr_pixels(os.path.join(tmp, "vct_%04d.exr" % f))[..., :3]
                       .astype(np.float64))
    for f in range(1, a.frames + 1):
        scene.frame_set(f)
        if not a.animation:
            img, t = render(scene, "VCT", os.path.join(tmp, "vct.exr"))
            vct.append(img); t_vct.append(t); grids.append(voxel_grid())
        cached = cycles_path and os.path.exists(cycles_path % f)
        if cached:
            img, t = cycles_setup.load_exr_pixels(cycles_path % f)[..., :3].astype(np.float64), None
        else:
            img, t = render(scene, "CYCLES", cycles_path % f if cycles_path else os.path.join(tmp, "cycles.exr"))
        cyc.append(img); t_cyc.append(t)
        print("[flicker] frame %d/%d  VCT %.2f s  Cycles %s" % (
            f, a.frames, t_vct[f - 1], "%.2f s" % t if t is not None else "(kept)"), flush=True)
    vct, cyc = np.array(vct), np.array(cyc)
    lum = lambda x: x.mean(axis=-1)  # noqa: E731
    c = lum(cyc)
    change = np.abs(c - c[0]).max(axis=0) / (c[0] + 0.01)
    static = change < 0.01

    def flicker(x):
        d = np.abs(np.diff(lum(x), axis=0))[:, static].mean(axis=1)
        return d / max(lum(x)[:, static].mean(), 1e-9)

    fv, fc = flicker(vct), flicker(cyc)
    # Each VCT frame against that frame's Cycles render (tests/cycles/compare.py's metrics).
    vs = [compare.metrics(v, r) for v, r in zip(vct, cyc)]
    relmse = np.array([m["relmse"] for m in vs])
    ratio = np.array([m["mean_ratio"] for m in vs])
    ssim = np.array([m["ssim"] for m in vs])
    distinct = sorted(set(grids))
    rendered = [t for t in t_cyc if t is not None]
    out = {
        "mode": a.mode, "vct_animation": a.animation, "frames": a.frames, "width": w, "height": h, "preset": a.preset,
        "cycles_samples": a.samples, "static_pixels": int(static.sum()), "pixels": int(static.size),
        "vct_flicker_mean": float(fv.mean()), "vct_flicker_max": float(fv.max()),
        "cycles_flicker_mean": float(fc.mean()),
        "vs_cycles_relmse_mean": float(relmse.mean()), "vs_cycles_relmse_max": float(relmse.max()),
        "vs_cycles_mean_ratio_mean": float(ratio.mean()), "vs_cycles_mean_ratio_min": float(ratio.min()),
        "vs_cycles_mean_ratio_max": float(ratio.max()), "vs_cycles_ssim_mean": float(ssim.mean()),
        "vct_grids_distinct": len(distinct),
        "vct_voxel_size_min": min(g[0] for g in grids), "vct_voxel_size_max": max(g[0] for g in grids),
        "vct_grid_dims": sorted(set(g[2] for g in grids)),
        "vct_flicker_per_pair": [round(float(v), 6) for v in fv],
        "vs_cycles_relmse_per_frame": [round(float(v), 6) for v in relmse],
        "vs_cycles_mean_ratio_per_frame": [round(float(v), 5) for v in ratio],
        "vct_voxel_size_per_frame": [round(g[0], 6) for g in grids],
        "vct_grid_origin_per_frame": [[round(v, 4) for v in g[1]] for g in grids],
        "vct_render_s_median": float(np.median(t_vct)),
        "cycles_render_s_median": float(np.median(rendered)) if rendered else None,
        "cycles_frames_reused": len(t_cyc) - len(rendered),
        "blender": bpy.app.version_string, "date": time.strftime("%Y-%m-%d"),
    }
    print(json.dumps({k: v for k, v in out.items() if not k.endswith(("_per_pair", "_per_frame"))}, indent=1))
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


main()

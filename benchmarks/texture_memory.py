"""Peak memory and export time of one large texture: 4k, 8k and 16k RGBA8 PNGs.

    /usr/bin/python3 benchmarks/texture_memory.py [--sizes 4096 8192 16384] [--max 4096 16384]
        [--out results.json]

For each size a PNG (a smooth gradient, so the file stays small) is written with OpenImageIO;
then one Blender process per (size, Max Texture Size) builds a plane textured with it and
renders it with VCT at 32 x 32 px, voxel resolution 16. Reported per run: the process's peak RSS
(wait4's ru_maxrss, Blender's own start-up included), the export time (export_scene + to_native,
what an F12 does before rendering) and the texture that reached the renderer. Blender 3.4.1
(Debian) unless $BLENDER names another.
"""

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

INSIDE = r'''
import sys, time, json
import bpy
from vct import _native
from vct.export import export_scene, to_native
path, max_size = sys.argv[-2], int(sys.argv[-1])
bpy.ops.wm.read_homefile(use_factory_startup=True)
scene = bpy.context.scene
scene.render.engine = 'VCT'
for obj in [o for o in scene.objects if o.type == 'MESH']:
    bpy.data.objects.remove(obj)
bpy.ops.mesh.primitive_plane_add(size=2.0)
mat = bpy.data.materials.new("Textured")
mat.use_nodes = True
tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
tex.image = bpy.data.images.load(path)
mat.node_tree.links.new(tex.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
bpy.context.active_object.data.materials.append(mat)
scene.render.resolution_x = scene.render.resolution_y = 32
scene.vct.voxel_resolution = 16
if hasattr(scene.vct, "max_texture_size"):
    scene.vct.max_texture_size = max_size
vn = _native.load()
t0 = time.perf_counter()
exported = export_scene(bpy.context.evaluated_depsgraph_get())
native_scene, settings = to_native(vn, exported)
t_export = time.perf_counter() - t0
shape = list(exported.materials[1].base_color_texture.shape)
exported.release_pixels()  # as the F12 path does (addon/engine.py)
del exported
from vct.engine import native_renderer
t1 = time.perf_counter()
native_renderer(vn).render(native_scene, settings, 32, 32)
t_render = time.perf_counter() - t1
print("VCT_TEXBENCH " + json.dumps(dict(export_s=t_export, render_s=t_render, texture=shape)))
'''


def write_png(path, size):
    import OpenImageIO as oiio
    spec = oiio.ImageSpec(size, size, 4, oiio.UINT8)
    out = oiio.ImageOutput.create(path)
    out.open(path, spec)
    x = (np.arange(size, dtype=np.uint32) * 255 // max(size - 1, 1)).astype(np.uint8)
    band = 1024
    for y0 in range(0, size, band):
        rows = np.empty((min(band, size - y0), size, 4), dtype=np.uint8)
        rows[..., 0] = x
        rows[..., 1] = (np.arange(y0, y0 + rows.shape[0]) * 255 // (size - 1)).astype(np.uint8)[:, None]
        rows[..., 2] = 128
        rows[..., 3] = 255
        out.write_scanlines(y0, y0 + rows.shape[0], 0, rows)
    out.close()


def run(png, max_size, script):
    blender = os.environ.get("BLENDER", os.path.join(REPO, "bin", "vct-blender"))
    cmd = [blender, "-b", "--factory-startup", "--python", script, "--", png, str(max_size)]
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    out = proc.stdout.read()
    _pid, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - t0
    line = next((l for l in out.splitlines() if l.startswith("VCT_TEXBENCH ")), None)
    if status != 0 or line is None:
        sys.exit("Blender failed:\n" + out)
    result = json.loads(line[len("VCT_TEXBENCH "):])
    result.update(peak_rss_mib=usage.ru_maxrss / 1024.0, wall_s=wall)
    return result


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[4096, 8192, 16384])
    ap.add_argument("--max", type=int, nargs="+", default=[4096, 16384])
    ap.add_argument("--out")
    args = ap.parse_args()
    results = []
    with tempfile.TemporaryDirectory() as tmp:
        script = os.path.join(tmp, "inside.py")
        with open(script, "w") as f:
            f.write(INSIDE)
        for size in args.sizes:
            png = os.path.join(tmp, "tex_%d.png" % size)
            write_png(png, size)
            for max_size in args.max:
                r = run(png, max_size, script)
                r.update(size=size, max_texture_size=max_size)
                results.append(r)
                print("%5d px, max %5d: peak RSS %7.0f MiB, export %6.2f s, render %5.2f s, "
                      "texture %s" % (size, max_size, r["peak_rss_mib"], r["export_s"],
                                      r["render_s"], "x".join(map(str, r["texture"][:2]))),
                      flush=True)
            os.remove(png)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()

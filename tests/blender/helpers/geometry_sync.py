"""The add-on's one geometry path (export/geometry.py) under edits, in background Blender.

    vct-blender -b --factory-startup --python geometry_sync.py

A floor, a cube mesh drawn by three objects (linked duplicates), a sphere and a point light.
F12 first (bpy.ops.render.render), then the viewport's ViewportSync driven from
depsgraph_update_post (as view_update is) and rendered by the process renderer after each edit:
a move, a geometry edit of the sphere, one of the shared cube mesh, a material edit. Each edited
frame is also rendered from a scene exported from scratch (export_scene + to_native, F12's
path) for comparison. Prints 'VCT_GEOMETRY {json}' lines, one per step.
"""

import json
import math
import sys
import traceback

import bpy
import numpy as np

SIZE = 48


def report(step, **values):
    print("VCT_GEOMETRY " + json.dumps(dict(step=step, **values)), flush=True)


def relmse(a, b, eps=0.01):
    a, b = np.asarray(a)[..., :3].astype(np.float64), np.asarray(b)[..., :3].astype(np.float64)
    return float(np.mean((a - b) ** 2 / (b ** 2 + eps)))


def build():
    scene = bpy.context.scene
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    scene.render.engine = 'VCT'
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    vct = scene.vct
    vct.voxel_resolution = 32
    vct.bounces = 1
    vct.shadow_map_size = 256
    vct.progressive = False
    bpy.ops.mesh.primitive_plane_add(size=6.0, location=(0, 0, 0))
    bpy.context.active_object.name = "Floor"
    bpy.ops.mesh.primitive_cube_add(size=0.8, location=(-1.2, 0, 0.4))
    a = bpy.context.active_object
    a.name = "CubeA"
    mat = bpy.data.materials.new("Red")
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.8, 0.1, 0.1, 1.0)
    a.data.materials.append(mat)
    for name, x in (("CubeB", 0.0), ("CubeC", 1.2)):
        b = bpy.data.objects.new(name, a.data)  # a linked duplicate: the same mesh datablock
        b.location = (x, 0.3, 0.4)
        b.rotation_euler = (0.0, 0.0, math.radians(25.0 * (x + 1.5)))
        scene.collection.objects.link(b)
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, segments=16, ring_count=8, location=(0.2, -1.2, 0.6))
    bpy.context.active_object.name = "Sphere"
    light = bpy.data.lights.new("Lamp", 'POINT')
    light.energy = 300.0
    lo = bpy.data.objects.new("Lamp", light)
    lo.location = (0.5, -1.0, 3.0)
    scene.collection.objects.link(lo)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.location = (0.0, -6.0, 4.0)
    cam.rotation_euler = (math.radians(55.0), 0.0, 0.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    bpy.context.view_layer.update()


def main():
    viewport = sys.modules["vct.viewport"]
    engine = sys.modules["vct.engine"]
    export = sys.modules["vct.export"]
    geometry = sys.modules["vct.export.geometry"]
    vn = sys.modules["vct._native"].load()
    build()

    # -- F12: one mesh per datablock, however many objects draw it
    viewport.reset_counters()
    assert 'FINISHED' in bpy.ops.render.render()
    report("f12", counters=dict(viewport.COUNTERS), stats=dict(viewport.LAST_FINAL_STATS))

    # -- the viewport path, driven as view_update is
    renderer = engine.native_renderer(vn)
    sync = viewport.ViewportSync(vn)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    sync.update(depsgraph)

    # the fresh scenes render on a renderer of their own: the process renderer keeps the
    # viewport's scene (one renderer holds one scene's uploads)
    fresh_renderer = vn.Renderer()

    def render(scene, settings, on=None):
        camera = sync_camera(depsgraph)
        scene.camera = camera.to_native(vn)
        settings.progressive = False
        return (on or renderer).render(scene, settings, SIZE, SIZE)

    def sync_camera(dg):
        from vct.export import camera as camera_export
        cam, _ = camera_export.export_camera(bpy.context.scene.camera.evaluated_get(dg), dg,
                                             bpy.context.scene.render)
        return cam

    def frame():
        img, stats = render(sync.scene, sync.settings)
        viewport.count_render(stats)
        return img, stats

    def fresh_image():
        """The same depsgraph exported from scratch and rendered as a new scene (F12's path)."""
        dg = bpy.context.evaluated_depsgraph_get()
        exported = export.export_scene(dg, cache=geometry.GeometryCache())
        scene, _ = export.to_native(vn, exported)
        img, _ = render(scene, sync.settings, fresh_renderer)
        return img

    frame()
    pending = []

    def on_update(scene, dg):
        try:
            pending.append(sorted(sync.update(dg)))
        except Exception:
            traceback.print_exc()
            sys.stdout.flush()
            import os
            os._exit(1)

    bpy.app.handlers.depsgraph_update_post.append(on_update)

    def step(name, edit):
        before = dict(viewport.COUNTERS)
        pending.clear()
        edit()
        bpy.context.view_layer.update()
        img, stats = frame()
        after = dict(viewport.COUNTERS)
        delta = {k: after[k] - before.get(k, 0) for k in after}
        fresh = fresh_image()
        report(name, delta=delta, changed=pending[:], relmse_vs_fresh=relmse(img, fresh),
               finite=bool(np.isfinite(img).all()),
               stats={k: stats.get(k) for k in viewport.UPLOAD_STATS + ("rasterized",)})

    def move():
        bpy.data.objects["CubeB"].location.x += 0.35
        bpy.data.objects["CubeB"].rotation_euler.z += 0.4

    def edit_sphere():
        me = bpy.data.objects["Sphere"].data
        me.vertices[0].co.z += 0.3
        me.update()

    def edit_cube():
        me = bpy.data.objects["CubeA"].data
        for v in me.vertices:
            if v.co.z > 0:
                v.co.x *= 0.5
        me.update()

    def edit_material():
        bsdf = bpy.data.materials["Red"].node_tree.nodes["Principled BSDF"]
        bsdf.inputs["Base Color"].default_value = (0.1, 0.2, 0.8, 1.0)

    step("move", move)
    step("edit_sphere", edit_sphere)
    step("edit_cube", edit_cube)
    step("edit_material", edit_material)


try:
    main()
except Exception:
    traceback.print_exc()
    sys.stdout.flush()
    import os
    os._exit(1)

"""The add-on's side of an object move (issue 9 item 4): Python time from the depsgraph update to
the native scene being ready, in background Blender. Not a test.

    vct-blender -b ATRIUM.blend --python benchmarks/object_move_sync.py -- [OBJECT] [REPEAT]

  now     ViewportSync.update after OBJECT (default: the first drape) moved 0.2 m: the geometry
          path walks the instances and sets one instance matrix
  before  what ViewportSync._build_scene did for the same update before instances, replayed with
          the same functions on the same cached object-space meshes: a new MaterialTable (every
          material exported again), every instance baked to world space by numpy
          (mesh.to_world) and added to a new vn.Scene
Prints 'VCT_SYNC_BENCH {json}' with the median milliseconds of each.
"""

import json
import statistics
import sys
import time

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
viewport = sys.modules["vct.viewport"]
export = sys.modules["vct.export"]
material_export = sys.modules["vct.export.material"]
mesh_export = sys.modules["vct.export.mesh"]
geometry_export = sys.modules["vct.export.geometry"]
vn = sys.modules["vct._native"].load()

scene = bpy.context.scene
name = argv[0] if argv else next(o.name for o in scene.objects if o.type == 'MESH' and "rape" in o.name)
repeat = int(argv[1]) if len(argv) > 1 else 5
obj = bpy.data.objects[name]

sync = viewport.ViewportSync(vn)
sync.update(bpy.context.evaluated_depsgraph_get())
times = []


def on_update(_scene, depsgraph):
    t0 = time.perf_counter()
    sync.update(depsgraph)
    times.append(1000.0 * (time.perf_counter() - t0))


def old_build(depsgraph):
    """ViewportSync._build_scene before instances, on the cached local meshes."""
    issues = export.Issues()
    materials = material_export.MaterialTable(issues, int(depsgraph.scene.vct.max_texture_size))
    meshes = []
    for o, matrix, _is_instance in mesh_export.iter_geometry_instances(depsgraph):
        key = geometry_export.geometry_key(o)
        entry = sync.cache.local.get(key)
        if key is None or entry is None or entry[0] is None:
            continue
        data, _dropped = mesh_export.to_world(entry[0], matrix, materials.slot_lut(o), o.name)
        if data is not None:
            meshes.append(data)
    s = vn.Scene()
    for desc in materials.descs:
        s.add_material(desc.to_native(vn))
    for m in meshes:
        m.add_to(s)
    return s, sum(int(m.indices.shape[0]) for m in meshes)


bpy.app.handlers.depsgraph_update_post.append(on_update)
before = dict(viewport.COUNTERS)
for k in range(repeat):
    obj.location.x += 0.2
    bpy.context.view_layer.update()
after = dict(viewport.COUNTERS)
bpy.app.handlers.depsgraph_update_post.remove(on_update)

old_times = []
depsgraph = bpy.context.evaluated_depsgraph_get()
for k in range(repeat):
    t0 = time.perf_counter()
    _s, tris = old_build(depsgraph)
    old_times.append(1000.0 * (time.perf_counter() - t0))

print("VCT_SYNC_BENCH " + json.dumps({
    "object": name, "repeat": repeat, "now_ms": times, "now_median_ms": statistics.median(times),
    "before_ms": old_times, "before_median_ms": statistics.median(old_times), "triangles": tris,
    "instances": len(sync.native.instances),
    "counters_delta": {k: after[k] - before.get(k, 0) for k in after}}), flush=True)

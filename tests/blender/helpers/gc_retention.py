"""F12 (bpy.ops.render.render) WARMUP + RENDERS times in one process on a small scene; after
each render, gc.collect() and the number of objects the collector tracks. Prints one line
'VCT_GC_RETENTION {json}': the counts of the measured renders, and per type the growth from the
first measured render to the last.

    vct-blender -b --factory-startup --python gc_retention.py -- [ENGINE] [WARMUP] [RENDERS]

The scene: the factory cube (no modifier), three UV spheres with a Subdivision Surface modifier,
one with an Array modifier and a linked duplicate of it (their evaluated meshes are what Blender
3.4 never frees the Python object of, docs/performance.md "One small retention"), 32 x 18 px.
"""
import collections
import gc
import json
import sys
import time

import bpy

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
engine = argv[0] if argv else 'VCT'
warmup = int(argv[1]) if len(argv) > 1 else 2
renders = int(argv[2]) if len(argv) > 2 else 8

scene = bpy.context.scene
for i in range(4):
    bpy.ops.mesh.primitive_uv_sphere_add(location=(2.5 * i - 3.0, 3.0, 0.0), segments=12, ring_count=6)
    obj = bpy.context.active_object
    if i < 3:
        obj.modifiers.new("subsurf", 'SUBSURF').levels = 1
    else:
        obj.modifiers.new("array", 'ARRAY').count = 2
bpy.ops.object.duplicate(linked=True)
bpy.context.active_object.location.z += 2.0
scene.render.engine = engine
scene.render.resolution_x, scene.render.resolution_y = 32, 18
scene.render.resolution_percentage = 100
if engine == 'VCT':   # the cheapest settings: what is measured is the export, not the GI
    scene.vct.voxel_resolution, scene.vct.shadow_map_size, scene.vct.bounces = 32, 256, 0
if engine == 'CYCLES':
    scene.cycles.samples = 1
    scene.cycles.use_denoising = False


def by_type():
    gc.collect()
    return collections.Counter(type(o).__name__ for o in gc.get_objects())


# Nothing this loop keeps is a new tracked object after the first render (counts and seconds
# hold ints and floats, first_types is filled in place): the counts are Blender's and the add-on's.
counts, seconds, first_types = [], [], {}
for k in range(warmup + renders):
    t0 = time.perf_counter()
    assert 'FINISHED' in bpy.ops.render.render()
    seconds.append(round(time.perf_counter() - t0, 3))
    types = by_type()   # in the warm-up too: its first call fills caches of its own (abc's)
    if k >= warmup:
        counts.append(sum(types.values()))
        if not first_types:
            first_types.update(types)
    del types
types = by_type()
grown = {t: n - first_types.get(t, 0) for t, n in types.items() if n != first_types.get(t, 0)}
grown.update({t: -n for t, n in first_types.items() if t not in types})
print("VCT_GC_RETENTION " + json.dumps({
    "blender": bpy.app.version_string, "engine": engine, "warmup": warmup, "counts": counts, "seconds": seconds,
    "grown_by_type": grown}), flush=True)

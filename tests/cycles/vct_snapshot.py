"""Blender script (run through bin/vct-blender): export the open scene as a vct_native snapshot.

    bin/vct-blender -b --factory-startup SCENE.blend --python tests/cycles/vct_snapshot.py -- \
        --out SCENE.vctb --width 128 --height 128

Sets the render resolution (the camera's projection depends on the aspect ratio), exports the
evaluated depsgraph exactly as the VCT engine does (addon/export) and writes the snapshot that
`vct_native.Scene.load(path)` reads back as (scene, settings).  Nothing is rendered.
Prints 'VCT_SNAPSHOT {json}' (triangles, lights, export time, export issues).
"""
import argparse
import json
import sys
import time

import bpy

from vct import _native, export

argv = sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else []
p = argparse.ArgumentParser()
p.add_argument('--out', required=True)
p.add_argument('--width', type=int, required=True)
p.add_argument('--height', type=int, required=True)
p.add_argument('--sun-from-world', action='store_true', help='turn on Sun from World Image')
a = p.parse_args(argv)

scene = bpy.context.scene
scene.render.resolution_x = a.width
scene.render.resolution_y = a.height
scene.render.resolution_percentage = 100
scene.render.engine = 'VCT'
if a.sun_from_world:
    scene.vct.sun_from_world = True
depsgraph = bpy.context.evaluated_depsgraph_get()
vn = _native.load()
t0 = time.perf_counter()
exported = export.export_scene(depsgraph)
native_scene, settings = export.to_native(vn, exported)
t1 = time.perf_counter()
native_scene.save(a.out, settings)
print('VCT_SNAPSHOT ' + json.dumps({
    'out': a.out, 'width': a.width, 'height': a.height, 'triangles': exported.triangle_count,
    'lights': len(exported.lights), 'export_s': round(t1 - t0, 3),
    'issues': exported.issues.messages()}), flush=True)

"""Blender script run by crosscheck.py inside `bin/vct-blender -b FILE -E VCT --python THIS ...`
before the frame is rendered: sets the resolution and the VCT debug view from the environment.

    VCT_XCHECK_RESOLUTION=128x128   (default: the scene's)
    VCT_XCHECK_DEBUG_VIEW=DIRECT    (scene.vct.debug_view; default DIRECT: direct light only)
"""
import os

import bpy

scene = bpy.context.scene
res = os.environ.get('VCT_XCHECK_RESOLUTION')
if res:
    w, h = (int(v) for v in res.lower().split('x'))
    scene.render.resolution_x, scene.render.resolution_y = w, h
scene.render.resolution_percentage = 100
scene.render.use_compositing = False
scene.render.use_sequencer = False
scene.render.film_transparent = False
scene.view_settings.view_transform = 'Standard'
s = scene.render.image_settings
s.file_format = 'OPEN_EXR'
s.color_mode = 'RGBA'
s.color_depth = '32'
view = os.environ.get('VCT_XCHECK_DEBUG_VIEW', 'DIRECT')
if hasattr(scene, 'vct'):
    scene.vct.debug_view = view
    print('VCT_XCHECK scene.vct.debug_view = %s, resolution %dx%d, engine %s' % (
        scene.vct.debug_view, scene.render.resolution_x, scene.render.resolution_y,
        scene.render.engine))
else:
    print('VCT_XCHECK WARNING: scene.vct is missing (add-on not registered?)')

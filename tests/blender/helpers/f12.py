"""F12 from a running (interactive) Blender: once the UI is up, render the scene through
bpy.ops.render.render(write_still=True) into $VCT_F12_OUTPUT (OpenEXR), then quit."""

import os
import traceback

import bpy


def render_and_quit():
    code = 1
    try:
        scene = bpy.context.scene
        scene.render.filepath = os.environ["VCT_F12_OUTPUT"]
        scene.render.use_file_extension = False
        scene.render.image_settings.file_format = 'OPEN_EXR'
        print("VCT_F12 background=%s engine=%s" % (bpy.app.background, scene.render.engine),
              flush=True)
        result = bpy.ops.render.render(write_still=True)
        print("VCT_F12 result=%s" % sorted(result), flush=True)
        code = 0 if 'FINISHED' in result else 1
    except Exception:
        traceback.print_exc()
    finally:
        os._exit(code) if code else bpy.ops.wm.quit_blender()
    return None


bpy.app.timers.register(render_and_quit, first_interval=2.0)

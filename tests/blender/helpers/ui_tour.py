"""Draw VCT's panels in an interactive Blender: show the Render, Light, Material, World and
Camera tabs of the Properties editor with VCT as engine, redraw each, print what was drawn
('VCT_UI {json}'), optionally save a screenshot per tab into $VCT_UI_SCREENSHOTS, and quit."""

import json
import os
import traceback

import bpy

TABS = [("RENDER", None), ("DATA", "Light"), ("MATERIAL", "Cube"), ("WORLD", None),
        ("DATA", "Camera")]


def properties_area():
    for window in bpy.context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'PROPERTIES':
                return window, area
    return None, None


def tour():
    code = 1
    try:
        scene = bpy.context.scene
        scene.render.engine = 'VCT'
        window, area = properties_area()
        shots = os.environ.get("VCT_UI_SCREENSHOTS")
        drawn = []
        for tab, obj_name in TABS:
            with bpy.context.temp_override(window=window, area=area):
                if obj_name:
                    bpy.context.view_layer.objects.active = bpy.data.objects[obj_name]
                    # the tabs on offer follow the active object after a redraw
                    bpy.ops.wm.redraw_timer(type='DRAW_WIN_SWAP', iterations=1)
                area.spaces.active.context = tab
                bpy.ops.wm.redraw_timer(type='DRAW_WIN_SWAP', iterations=1)
                if shots:
                    bpy.ops.screen.screenshot(
                        filepath=os.path.join(shots, "%s_%s.png" % (tab, obj_name or "")))
            drawn.append([tab, obj_name, area.spaces.active.context])
        print("VCT_UI " + json.dumps(drawn), flush=True)
        code = 0
    except Exception:
        traceback.print_exc()
    finally:
        os._exit(code) if code else bpy.ops.wm.quit_blender()


bpy.app.timers.register(tour, first_interval=2.0)

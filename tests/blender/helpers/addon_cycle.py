"""Enable -> check -> disable -> check -> enable the add-on; print 'VCT_ADDON {json}' per state."""

import json
import sys

import addon_utils
import bpy


def engines():
    try:
        bpy.context.scene.render.engine = '__no_such_engine__'
    except TypeError as ex:  # the message lists the dynamic enum of render engines
        return str(ex).split(" not found in ")[1]
    return ""


def state(tag):
    print("VCT_ADDON " + json.dumps({
        "tag": tag,
        "enabled": addon_utils.check("vct")[1],
        "engines": engines(),
        "scene_vct": hasattr(bpy.types.Scene, "vct"),
        "engine_class": bool(sys.modules.get("vct.engine")
                             and sys.modules["vct.engine"].VCTRenderEngine.is_registered),
        "light_panel": 'VCT' in bpy.types.DATA_PT_EEVEE_light.COMPAT_ENGINES,
        "spot_panel": 'VCT' in bpy.types.DATA_PT_spot.COMPAT_ENGINES,
        "format_panel": 'VCT' in bpy.types.RENDER_PT_format.COMPAT_ENGINES,
        "material_panel": 'VCT' in bpy.types.EEVEE_MATERIAL_PT_surface.COMPAT_ENGINES,
        "world_panel": 'VCT' in bpy.types.EEVEE_WORLD_PT_surface.COMPAT_ENGINES,
        "camera_panel": 'VCT' in bpy.types.DATA_PT_lens.COMPAT_ENGINES,
        "own_panel": hasattr(bpy.types, "VCT_RENDER_PT_shadows"),
        "passes_panel": ('VCT' in bpy.types.VIEWLAYER_PT_layer_passes.COMPAT_ENGINES
                         and hasattr(bpy.types, "VCT_VIEWLAYER_PT_passes_light")),
    }), flush=True)


state("start")
bpy.context.scene.render.engine = 'VCT'
print("VCT_ADDON_DEFAULTS " + json.dumps({
    k: getattr(bpy.context.scene.vct, k) for k in (
        "shadow_map_size", "shadow_filter", "pcss_light_size_scale", "shadow_bias_constant",
        "shadow_bias_normal", "normal_mapping", "debug_view")}), flush=True)
import vct.compat  # noqa: E402
bpy.context.scene.render.engine = vct.compat.eevee_engine()
addon_utils.disable("vct", default_set=True)
state("disabled")
addon_utils.enable("vct", default_set=True)
state("enabled again")

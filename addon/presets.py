"""Draft / Preview / Final presets of the render settings (Render Properties header)."""

import bpy

from . import preset_table

# Each preset sets these properties of ``scene.vct``; everything else is left as it is.
PRESETS = {name: preset_table.addon_values(name) for name in preset_table.PRESETS}

PRESET_ITEMS = tuple((name, name.title(), preset_table.DESCRIPTIONS[name]) for name in preset_table.PRESETS)


def apply_preset(vct, name):
    for key, value in PRESETS[name].items():
        setattr(vct, key, value)


class VCT_OT_apply_preset(bpy.types.Operator):
    """Set the VCT render settings to a preset"""
    bl_idname = "vct.apply_preset"
    bl_label = "VCT Preset"
    bl_options = {'REGISTER', 'UNDO'}

    preset: bpy.props.EnumProperty(name="Preset", items=PRESET_ITEMS, default='PREVIEW')

    def execute(self, context):
        apply_preset(context.scene.vct, self.preset)
        return {'FINISHED'}


classes = (VCT_OT_apply_preset,)


def register():
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)

"""Draft / Preview / Final presets of the render settings (Render Properties header)."""

import bpy

# Each preset sets these properties of ``scene.vct``; everything else is left as it is.
PRESETS = {
    'DRAFT': dict(resolution_scale=0.25, voxel_resolution=32, diffuse_cones='1', gi_subsample='2',
                  indirect_specular=False, bounces=1, progressive=True, step_scale=1.0,
                  shadow_map_size=512, shadow_filter='PCF'),
    'PREVIEW': dict(resolution_scale=0.5, voxel_resolution=64, diffuse_cones='5', gi_subsample='2',
                    indirect_specular=False, bounces=2, progressive=True, step_scale=0.75,
                    shadow_map_size=1024, shadow_filter='PCF'),
    'FINAL': dict(resolution_scale=1.0, voxel_resolution=128, diffuse_cones='9', gi_subsample='1',
                  indirect_specular=True, bounces=2, progressive=True, step_scale=0.5,
                  shadow_map_size=2048, shadow_filter='PCSS'),
}

PRESET_ITEMS = (
    ('DRAFT', "Draft", "Fastest: quarter resolution viewport, 32 voxels, one diffuse cone"),
    ('PREVIEW', "Preview", "Interactive: half resolution viewport, 64 voxels, 5 diffuse cones, "
                           "no specular cones"),
    ('FINAL', "Final", "Quality: full resolution, 128 voxels, 9 diffuse cones, specular, PCSS"),
)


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

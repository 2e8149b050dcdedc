"""Panels: VCT's own render settings, plus Blender's panels opted in through COMPAT_ENGINES."""

import bpy
from bpy.types import Panel

from . import compat

ENGINE = 'VCT'


class VCTButtonsPanel:
    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {ENGINE}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES


def _split(layout):
    layout.use_property_split = True
    layout.use_property_decorate = False
    return layout


class VCT_RENDER_PT_presets(VCTButtonsPanel, Panel):
    """Draft / Preview / Final, and the viewport's own settings."""
    bl_label = "Presets and Viewport"
    bl_context = "render"

    def draw(self, context):
        layout = self.layout
        vct = context.scene.vct
        row = layout.row(align=True)
        for ident, label in (('DRAFT', "Draft"), ('PREVIEW', "Preview"), ('FINAL', "Final")):
            row.operator("vct.apply_preset", text=label).preset = ident
        col = _split(layout).column()
        col.prop(vct, "resolution_scale")
        col.prop(vct, "show_hud")


class VCT_RENDER_PT_voxels(VCTButtonsPanel, Panel):
    bl_label = "Voxels"
    bl_context = "render"

    def draw_header(self, context):
        self.layout.prop(context.scene.vct, "gi", text="")

    def draw(self, context):
        layout = _split(self.layout)
        vct = context.scene.vct
        layout.active = vct.gi
        col = layout.column()
        col.prop(vct, "voxel_resolution")
        col.prop(vct, "emittance_mode")
        col.prop(vct, "raster_mode")
        col.prop(vct, "voxel_lod_error")


class VCT_RENDER_PT_voxels_grid(VCTButtonsPanel, Panel):
    bl_label = "Manual Grid"
    bl_context = "render"
    bl_parent_id = "VCT_RENDER_PT_voxels"
    bl_options = {'DEFAULT_CLOSED'}

    def draw_header(self, context):
        self.layout.prop(context.scene.vct, "grid_override", text="")

    def draw(self, context):
        layout = _split(self.layout)
        vct = context.scene.vct
        layout.active = vct.gi and vct.grid_override
        col = layout.column()
        col.prop(vct, "grid_min")
        col.prop(vct, "grid_max")


class VCT_RENDER_PT_cones(VCTButtonsPanel, Panel):
    bl_label = "Cones"
    bl_context = "render"

    def draw(self, context):
        layout = _split(self.layout)
        vct = context.scene.vct
        layout.active = vct.gi
        col = layout.column(heading="Indirect", align=True)
        col.prop(vct, "indirect_diffuse", text="Diffuse")
        col.prop(vct, "indirect_specular", text="Specular")
        col.prop(vct, "ambient_occlusion")
        col.prop(vct, "near_field_occlusion")
        col = layout.column()
        col.prop(vct, "diffuse_cones")
        col.prop(vct, "gi_subsample")
        col.prop(vct, "gi_subsample_min_rows")
        col.prop(vct, "step_scale")
        col.prop(vct, "opacity_threshold")
        col.prop(vct, "mip_bias")
        col.prop(vct, "max_distance")
        col.prop(vct, "specular_aperture_max")
        col.prop(vct, "ao_distance_scale")


class VCT_RENDER_PT_bounces(VCTButtonsPanel, Panel):
    bl_label = "Bounces"
    bl_context = "render"

    def draw(self, context):
        layout = _split(self.layout)
        vct = context.scene.vct
        layout.active = vct.gi
        col = layout.column()
        col.prop(vct, "bounces")
        col.prop(vct, "progressive", text="Progressive Viewport")


class VCT_RENDER_PT_shadows(VCTButtonsPanel, Panel):
    bl_label = "Shadows"
    bl_context = "render"

    def draw(self, context):
        layout = _split(self.layout)
        vct = context.scene.vct
        col = layout.column()
        col.prop(vct, "sun_from_world")
        col = layout.column()
        col.prop(vct, "shadow_map_size")
        col.prop(vct, "shadow_filter")
        sub = col.column()
        sub.active = vct.shadow_filter == 'PCSS'
        sub.prop(vct, "pcss_light_size_scale")
        col = layout.column(align=True)
        col.prop(vct, "shadow_bias_constant", text="Bias Constant")
        col.prop(vct, "shadow_bias_normal", text="Slope")


class VCT_RENDER_PT_debug(VCTButtonsPanel, Panel):
    bl_label = "Debug"
    bl_context = "render"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = _split(self.layout)
        vct = context.scene.vct
        col = layout.column()
        col.prop(vct, "normal_mapping")
        col.prop(vct, "max_texture_size")
        col.prop(vct, "debug_view")
        sub = col.column()
        sub.active = vct.debug_view.startswith('VOXEL_')
        sub.prop(vct, "voxel_debug_mip")
        col.prop(vct, "show_hud")


class VCT_RENDER_PT_film(VCTButtonsPanel, Panel):
    bl_label = "Film"
    bl_context = "render"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = _split(self.layout)
        layout.prop(context.scene.render, "film_transparent", text="Transparent")


class VCT_VIEWLAYER_PT_passes_data(VCTButtonsPanel, Panel):
    """Under Blender's View Layer > Passes: the data passes VCT fills (export/passes.py)."""
    bl_label = "Data"
    bl_context = "view_layer"
    bl_parent_id = "VIEWLAYER_PT_layer_passes"

    def draw(self, context):
        layout = _split(self.layout)
        view_layer = context.view_layer
        col = layout.column(heading="Include", align=True)
        col.prop(view_layer, "use_pass_combined")
        col.prop(view_layer, "use_pass_z")
        col.prop(view_layer, "use_pass_normal")


class VCT_VIEWLAYER_PT_passes_light(VCTButtonsPanel, Panel):
    """Under Blender's View Layer > Passes: the light passes, as Cycles groups them."""
    bl_label = "Light"
    bl_context = "view_layer"
    bl_parent_id = "VIEWLAYER_PT_layer_passes"

    def draw(self, context):
        layout = _split(self.layout)
        view_layer = context.view_layer
        col = layout.column(heading="Diffuse", align=True)
        col.prop(view_layer, "use_pass_diffuse_direct", text="Direct")
        col.prop(view_layer, "use_pass_diffuse_indirect", text="Indirect")
        col.prop(view_layer, "use_pass_diffuse_color", text="Color")
        col = layout.column(heading="Glossy", align=True)
        col.prop(view_layer, "use_pass_glossy_direct", text="Direct")
        col.prop(view_layer, "use_pass_glossy_indirect", text="Indirect")
        col.prop(view_layer, "use_pass_glossy_color", text="Color")
        col = layout.column(heading="Other", align=True)
        col.prop(view_layer, "use_pass_emit", text="Emission")
        col.prop(view_layer, "use_pass_environment")
        col.prop(view_layer, "use_pass_ambient_occlusion", text="Ambient Occlusion")
        if context.scene.vct.debug_view != 'FULL':
            layout.label(text="Left empty under a Debug View", icon='INFO')


class VCT_LIGHT_PT_shadow(VCTButtonsPanel, Panel):
    bl_label = "Shadow"
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.light and super().poll(context)

    def draw_header(self, context):
        self.layout.prop(context.light, "use_shadow", text="")

    def draw(self, context):
        layout = self.layout
        layout.active = context.light.use_shadow
        layout.label(text="Shadow maps: Render Properties > Shadows")


classes = (
    VCT_RENDER_PT_presets,
    VCT_RENDER_PT_voxels,
    VCT_RENDER_PT_voxels_grid,
    VCT_RENDER_PT_cones,
    VCT_RENDER_PT_bounces,
    VCT_RENDER_PT_shadows,
    VCT_RENDER_PT_debug,
    VCT_RENDER_PT_film,
    VCT_VIEWLAYER_PT_passes_data,
    VCT_VIEWLAYER_PT_passes_light,
    VCT_LIGHT_PT_shadow,
)

# Blender panels for 'BLENDER_RENDER' that do not apply to VCT.
EXCLUDE_PANELS = {
    'DATA_PT_light',          # replaced by DATA_PT_EEVEE_light (colour, power, size in one panel)
    'DATA_PT_area',           # likewise
    'DATA_PT_preview',        # bl_use_preview is off
    'DATA_PT_falloff_curve',  # custom falloff is not supported
    'NODE_DATA_PT_light',
    'RENDER_PT_freestyle',    # no Freestyle
    'MATERIAL_PT_freestyle_line',
    'RENDER_PT_stereoscopy',  # one view
}

# Engine-specific panels that show exactly what VCT reads.
EXTRA_PANELS = {
    'DATA_PT_EEVEE_light',              # type, colour, power, radius / angle / area size
    'EEVEE_MATERIAL_PT_context_material',  # the material slot list
    'EEVEE_MATERIAL_PT_surface',        # the surface node tree
    'EEVEE_WORLD_PT_surface',           # background colour / node
}

# Blender's own panels that VCT fills with its own children (like Cycles' View Layer > Passes).
PARENT_PANELS = {
    'VIEWLAYER_PT_layer_passes',        # "Passes": VCT_VIEWLAYER_PT_passes_data / _light below it
}


def get_panels():
    eevee = compat.eevee_engine()  # EEVEE's id differs between versions
    panels = []
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, 'COMPAT_ENGINES', None)
        if engines is None:
            continue
        name = panel.__name__
        if (name in EXTRA_PANELS and eevee in engines) or name in PARENT_PANELS or (
                'BLENDER_RENDER' in engines and name not in EXCLUDE_PANELS
                and not name.startswith('VIEWLAYER_PT_freestyle')):
            panels.append(panel)
    return panels


def register():
    from bpy.utils import register_class

    for panel in get_panels():
        panel.COMPAT_ENGINES.add(ENGINE)

    for cls in classes:
        register_class(cls)


def unregister():
    from bpy.utils import unregister_class

    for panel in get_panels():
        panel.COMPAT_ENGINES.discard(ENGINE)

    for cls in reversed(classes):
        unregister_class(cls)

"""Scene-level settings of the VCT engine: ``scene.vct``.

One property per field of ``vct_native.Settings`` (docs/native-api.md, docs/gi.md), except
``film_transparent``, which is Blender's own ``scene.render.film_transparent``.
Defaults and ranges equal the native ones; enum identifiers are the native names upper-cased.
"""

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty,
                       IntProperty, PointerProperty)

SHADOW_FILTER_ITEMS = (
    ('NONE', "None", "Hard shadows: one shadow-map comparison per pixel"),
    ('PCF', "PCF", "Percentage-closer filtering with a fixed kernel"),
    ('PCSS', "PCSS", "Percentage-closer soft shadows: penumbra grows with the light's size"),
)

DEBUG_VIEW_ITEMS = (
    ('FULL', "Full", "Final image: direct and indirect light"),
    ('DIRECT', "Direct", "Direct light only"),
    ('AO', "Ambient Occlusion", "Cone-traced ambient occlusion"),
    ('INDIRECT_DIFFUSE', "Indirect Diffuse", "Indirect diffuse light (final gather) only"),
    ('INDIRECT_SPECULAR', "Indirect Specular", "Indirect specular light only"),
    ('ALBEDO', "Albedo", "Diffuse albedo of the G-buffer"),
    ('NORMAL', "Normal", "World-space shading normal of the G-buffer"),
    ('DEPTH', "Depth", "Linear depth of the G-buffer"),
    ('VOXEL_OPACITY', "Voxel Opacity", "The voxel grid's opacity at the Voxel Mip level"),
    ('VOXEL_EMITTANCE', "Voxel Emittance", "The voxel grid's emittance at the Voxel Mip level"),
    ('VOXEL_NORMAL', "Voxel Normal", "The voxel grid's averaged normals"),
)

EMITTANCE_MODE_ITEMS = (
    ('LDR', "LDR", "RGBA8 moving average of the voxel emittance: fast, clips at 1"),
    ('CHDR', "Compressed HDR", "Packed HDR maximum, expanded to half floats"),
    ('HDR', "HDR", "Fixed-point sums averaged into half floats: exact and deterministic"),
)

RASTER_MODE_ITEMS = (
    ('OFF', "Off", "Plain rasterization: thin triangles may leave holes in the voxels"),
    ('SOFTWARE', "Software", "Conservative rasterization by triangle expansion"),
    ('HARDWARE', "Hardware", "GL_NV_conservative_raster where the GPU has it, else Software"),
)

GI_SUBSAMPLE_ITEMS = (
    ('1', "Every Pixel", "Trace the final gather for every pixel"),
    ('2', "1 in 2x2", "Trace one pixel in 2x2 and upsample with depth and normal weights"),
    ('4', "1 in 4x4", "Trace one pixel in 4x4 and upsample with depth and normal weights"),
)

DIFFUSE_CONE_ITEMS = (
    ('1', "1", "One 120 degree cone"),
    ('5', "5", "Five 70 degree cones"),
    ('9', "9", "Nine 55 degree cones"),
    ('16', "16", "Sixteen 45 degree cones"),
)


class VCTRenderSettings(bpy.types.PropertyGroup):
    shadow_map_size: IntProperty(
        name="Shadow Map Size",
        description="Edge length in texels of every shadow map (one per light frustum)",
        default=1024, min=16, max=8192, soft_min=256, soft_max=4096,
    )
    shadow_filter: EnumProperty(
        name="Shadow Filter",
        description="How shadow maps are filtered",
        items=SHADOW_FILTER_ITEMS,
        default='PCSS',
    )
    pcss_light_size_scale: FloatProperty(
        name="Light Size Scale",
        description="Multiplies every light's radius when PCSS estimates the penumbra",
        default=1.0, min=0.0, soft_max=10.0,
    )
    shadow_bias_constant: FloatProperty(
        name="Constant Bias",
        description="Depth bias of shadow lookups, in shadow-map texels",
        default=1.0, min=0.0, soft_max=10.0,
    )
    shadow_bias_normal: FloatProperty(
        name="Slope Bias",
        description="Depth bias of shadow casters per unit of slope (tan of the angle between "
                    "surface and light), in shadow-map texels",
        default=1.0, min=0.0, soft_max=10.0,
    )
    max_texture_size: IntProperty(
        name="Max Texture Size",
        description="Image textures larger than this on a side are downscaled (box filter) "
                    "before upload, with a warning naming them: a 16k texture alone takes "
                    "1 GiB of GPU memory",
        default=4096, min=16, max=16384, soft_min=256,
    )
    sun_from_world: BoolProperty(
        name="Sun from World Image",
        description="Turn the brightest region of the world's Environment Texture (a sun disc) "
                    "into one distant light with shadows, aimed, sized and as bright as that "
                    "region, and take its light out of the sky the cones see (the background "
                    "still shows it). Costs one more shadow map per frame, a second copy of "
                    "the environment cube map, and a scan of the image when it changes",
        default=False,
    )
    normal_mapping: BoolProperty(
        name="Normal Mapping",
        description="Use the materials' normal maps",
        default=True,
    )
    debug_view: EnumProperty(
        name="Debug View",
        description="Which buffer the render shows",
        items=DEBUG_VIEW_ITEMS,
        default='FULL',
    )
    voxel_debug_mip: IntProperty(
        name="Voxel Mip",
        description="Mip level shown by the voxel debug views",
        default=0, min=0, max=12,
    )

    # Global illumination: voxel cone tracing (docs/gi.md)
    gi: BoolProperty(
        name="Global Illumination",
        description="Indirect light by voxel cone tracing; off: direct light only, no voxel work",
        default=True,
    )
    voxel_resolution: IntProperty(
        name="Voxel Resolution",
        description="Voxels along the grid's longest axis (a power of two: other values are rounded "
                    "down, with a warning)",
        default=64, min=16, max=512, soft_max=256,
    )
    grid_override: BoolProperty(
        name="Manual Grid",
        description="Voxelize the box Grid Min..Grid Max instead of the scene bounds",
        default=False,
    )
    grid_min: FloatVectorProperty(
        name="Grid Min", description="Lower corner of the manual voxel grid",
        size=3, default=(-1.0, -1.0, -1.0), subtype='TRANSLATION', unit='LENGTH',
    )
    grid_max: FloatVectorProperty(
        name="Grid Max", description="Upper corner of the manual voxel grid",
        size=3, default=(1.0, 1.0, 1.0), subtype='TRANSLATION', unit='LENGTH',
    )
    emittance_mode: EnumProperty(
        name="Emittance",
        description="How light injected into the voxels is stored",
        items=EMITTANCE_MODE_ITEMS,
        default='CHDR',  # measured: LDR clips and loses light at equal cost (docs/accuracy.md)
    )
    raster_mode: EnumProperty(
        name="Conservative Raster",
        description="Rasterization used to voxelize triangles",
        items=RASTER_MODE_ITEMS,
        default='SOFTWARE',
    )
    voxel_lod_error: FloatProperty(
        name="Voxelization LOD",
        description="Voxelize the scene simplified while no surface moves by more than this many "
                    "voxels (0: the full mesh). Images and shadows always use the full mesh",
        default=0.25, min=0.0, max=4.0, soft_max=1.0,
    )
    indirect_diffuse: BoolProperty(
        name="Indirect Diffuse", description="Cone-traced diffuse indirect light", default=True,
    )
    indirect_specular: BoolProperty(
        name="Indirect Specular", description="Cone-traced specular indirect light", default=True,
    )
    ambient_occlusion: BoolProperty(
        name="Ambient Occlusion",
        description="Darken the sky light by cone-traced occlusion",
        default=True,
    )
    near_field_occlusion: BoolProperty(
        name="Near Field",
        description="Find what lies closer to a surface than the cones start (a voxel) in the "
                    "depth buffer: contact shadows of indirect light in gaps and corners",
        default=True,
    )
    gi_subsample: EnumProperty(
        name="Gather Sub-sampling",
        description="Trace indirect light for one pixel in NxN and upsample it (spec 8.1.8): "
                    "fewer cone traces for softer detail",
        items=GI_SUBSAMPLE_ITEMS,
        default='1',
    )
    gi_subsample_min_rows: IntProperty(
        name="Sub-sample Above",
        description="Sub-sample the gather only while the sub-sampled gather keeps at least this "
                    "many rows; smaller images trace every pixel, where sub-sampling would blur "
                    "whole walls (0: always sub-sample)",
        default=0, min=0, max=65536,
    )
    diffuse_cones: EnumProperty(
        name="Diffuse Cones",
        description="Cones over the hemisphere for indirect diffuse light",
        items=DIFFUSE_CONE_ITEMS,
        default='9',
    )
    bounces: IntProperty(
        name="Bounces",
        description="Indirect bounces: 0 none, 1 the final gather, n adds n - 1 voxel bounce passes",
        default=3, min=0, max=16,  # two bounce passes: docs/accuracy.md
    )
    progressive: BoolProperty(
        name="Progressive",
        description="Viewport: one bounce pass per frame, converging over the following frames "
                    "(final renders always run every bounce)",
        default=False,
    )
    step_scale: FloatProperty(
        name="Step Scale",
        description="Cone step length as a fraction of the cone's sphere diameter",
        default=0.5, min=0.05, max=4.0,
    )
    opacity_threshold: FloatProperty(
        name="Opacity Threshold",
        description="A cone stops at this accumulated opacity",
        default=0.95, min=0.01, max=1.0,
    )
    mip_bias: FloatProperty(
        name="Mip Bias", description="Added to the mip level a cone samples",
        default=0.0, min=-8.0, max=8.0,
    )
    max_distance: FloatProperty(
        name="Max Distance",
        description="Cone length, in units of the grid's longest extent",
        default=1.0, min=0.01, max=4.0,
    )
    specular_aperture_max: FloatProperty(
        name="Max Specular Aperture",
        description="Widest indirect specular cone (for the roughest surfaces)",
        default=0.6, min=0.01, max=2.99, subtype='ANGLE',
    )
    ao_distance_scale: FloatProperty(
        name="AO Distance",
        description="Ambient occlusion falloff distance, in grid extents",
        default=1.0, min=0.001, soft_max=4.0,
    )

    # Interactive viewport (docs/viewport.md)
    resolution_scale: FloatProperty(
        name="Resolution Scale",
        description="Viewport: render at this fraction of the viewport's size (upscaled by Blender)",
        default=1.0, min=0.1, max=1.0, subtype='FACTOR',
    )
    show_hud: BoolProperty(
        name="Profiler HUD",
        description="Viewport: draw per-pass GPU times, memory and convergence into the image",
        default=False,
    )

    @classmethod
    def register(cls):
        bpy.types.Scene.vct = PointerProperty(
            name="VCT Render Settings",
            description="VCT render settings",
            type=cls,
        )

    @classmethod
    def unregister(cls):
        del bpy.types.Scene.vct


classes = (
    VCTRenderSettings,
)


def register():
    from bpy.utils import register_class
    for cls in classes:
        register_class(cls)


def unregister():
    from bpy.utils import unregister_class
    for cls in reversed(classes):
        unregister_class(cls)

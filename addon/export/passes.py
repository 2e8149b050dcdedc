"""View layer -> render passes: which of Blender's passes VCT fills (docs/mapping.md, "Render passes").

The checkboxes are Blender's own (``ViewLayer.use_pass_*``, the same in 3.4, 4.5 and 5.0); the
pass names, channels and types are Cycles' (its ``list_render_passes``), so compositor setups made
for Cycles find their sockets.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class RenderPass:
    prop: str        # ViewLayer property that turns it on
    name: str        # Blender's pass name
    chan_id: str     # channel ids (their count is the channel count)
    type: str        # 'VALUE', 'VECTOR' or 'COLOR'
    native: str      # vct_native's name (vn.RENDER_PASSES)

    @property
    def channels(self):
        return len(self.chan_id)


COMBINED = RenderPass('use_pass_combined', "Combined", "RGBA", 'COLOR', "combined")

# In the order of Cycles' View Layer > Passes panel.
PASSES = (
    RenderPass('use_pass_z', "Depth", "Z", 'VALUE', "depth"),
    RenderPass('use_pass_normal', "Normal", "XYZ", 'VECTOR', "normal"),
    RenderPass('use_pass_diffuse_direct', "DiffDir", "RGB", 'COLOR', "diffuse_direct"),
    RenderPass('use_pass_diffuse_indirect', "DiffInd", "RGB", 'COLOR', "diffuse_indirect"),
    RenderPass('use_pass_diffuse_color', "DiffCol", "RGB", 'COLOR', "diffuse_color"),
    RenderPass('use_pass_glossy_direct', "GlossDir", "RGB", 'COLOR', "glossy_direct"),
    RenderPass('use_pass_glossy_indirect', "GlossInd", "RGB", 'COLOR', "glossy_indirect"),
    RenderPass('use_pass_glossy_color', "GlossCol", "RGB", 'COLOR', "glossy_color"),
    RenderPass('use_pass_emit', "Emit", "RGB", 'COLOR', "emission"),
    RenderPass('use_pass_environment', "Env", "RGB", 'COLOR', "environment"),
    RenderPass('use_pass_ambient_occlusion', "AO", "RGB", 'COLOR', "ao"),
)

# Checkboxes of passes VCT does not render (a scene made for Cycles or EEVEE may have them on):
# (property, the name Blender's panel gives it).
UNSUPPORTED = (
    ('use_pass_mist', "Mist"),
    ('use_pass_position', "Position"),
    ('use_pass_vector', "Vector"),
    ('use_pass_uv', "UV"),
    ('use_pass_object_index', "Object Index"),
    ('use_pass_material_index', "Material Index"),
    ('use_pass_shadow', "Shadow"),
    ('use_pass_subsurface_direct', "Subsurface Direct"),
    ('use_pass_subsurface_indirect', "Subsurface Indirect"),
    ('use_pass_subsurface_color', "Subsurface Color"),
    ('use_pass_transmission_direct', "Transmission Direct"),
    ('use_pass_transmission_indirect', "Transmission Indirect"),
    ('use_pass_transmission_color', "Transmission Color"),
    ('use_pass_cryptomatte_object', "Cryptomatte Object"),
    ('use_pass_cryptomatte_material', "Cryptomatte Material"),
    ('use_pass_cryptomatte_asset', "Cryptomatte Asset"),
)


def registered(view_layer):
    """The passes to register for ``view_layer`` (``RenderEngine.update_render_passes``): Combined
    when it is on, then every supported pass that is on."""
    out = [COMBINED] if getattr(view_layer, COMBINED.prop, True) else []
    return out + [p for p in PASSES if getattr(view_layer, p.prop, False)]


def requested(view_layer):
    """The supported passes on in ``view_layer``, Combined excepted (the renderer's image)."""
    return [p for p in PASSES if getattr(view_layer, p.prop, False)]


def unsupported(view_layer):
    """Names of the passes on in ``view_layer`` that VCT leaves out."""
    return [label for prop, label in UNSUPPORTED if getattr(view_layer, prop, False)]

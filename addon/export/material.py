"""Materials: Blender material -> ``vct_native.Material`` fields (Phong/Schlick, see docs/mapping.md).

Supported surface shaders (linked to the material output's Surface socket, reroutes followed):
Principled BSDF, Diffuse BSDF, Emission. Materials without nodes use their viewport colours.
Any other shader falls back to ``DEFAULT_MATERIAL``; parts of a supported shader that VCT cannot
reproduce (a texture on Roughness, a Bump node, ...) are ignored. Both are reported back as
issues so that the engine warns once per render.
"""

from dataclasses import dataclass, fields
import math

import numpy as np

from .. import compat

HALF_MAX = 65504.0  # largest finite float16: the renderer may store textures and radiance as half

# Roughness -> Phong exponent. Blender's microfacet models use alpha = roughness^2; the Phong lobe
# with the same width as a Beckmann lobe of slope alpha has ns = 2 / alpha^2 - 2 (Walter et al.
# 2007, "Microfacet Models for Refraction", eq. 30). alpha^2 is floored at 1e-4 and ns clamped.
PHONG_MIN = 1.0
PHONG_MAX = 10000.0
ALPHA2_MIN = 1e-4


def phong_exponent(roughness):
    """Phong exponent ns for a Blender roughness in [0, 1]."""
    r = min(max(float(roughness), 0.0), 1.0)
    alpha2 = max(r ** 4, ALPHA2_MIN)
    return min(max(2.0 / alpha2 - 2.0, PHONG_MIN), PHONG_MAX)


# Schlick F0 of a dielectric: Blender 3.x's Principled "Specular" is F0 / 0.08 (0.5 -> F0 = 0.04);
# 4.0+ derives F0 from the IOR (compat.f0_per_specular). The default IOR 1.5 with Specular IOR
# Level 0.5 gives the same 0.04.
SPECULAR_TO_F0 = 0.08


@dataclass
class MaterialDesc:
    """Arguments of ``vct_native.Material``."""
    kd: tuple = (0.8, 0.8, 0.8)
    ks: tuple = (1.0, 1.0, 1.0)
    ns: float = 30.0
    f0: float = 0.04
    emission: tuple = (0.0, 0.0, 0.0)
    base_color_texture: np.ndarray = None
    base_color_srgb: bool = False     # base_color_texture is still sRGB-encoded: the GPU decodes it
    specular_texture: np.ndarray = None
    normal_texture: np.ndarray = None
    normal_strength: float = 1.0

    def kwargs(self):
        return {f.name: getattr(self, f.name) for f in fields(self)}

    def to_native(self, vn):
        return vn.Material(**self.kwargs())


# A Principled BSDF with Blender's default values: Base Color 0.8, Specular 0.5, Roughness 0.5.
# Used for unsupported shaders and for faces without a material.
DEFAULT_MATERIAL = MaterialDesc(kd=(0.8, 0.8, 0.8), ks=(1.0, 1.0, 1.0), ns=phong_exponent(0.5),
                                f0=0.5 * SPECULAR_TO_F0, emission=(0.0, 0.0, 0.0))

# Material Output with nothing linked to Surface: black, as in Cycles.
BLACK_MATERIAL = MaterialDesc(kd=(0.0, 0.0, 0.0), ks=(0.0, 0.0, 0.0), ns=1.0, f0=0.0)


def _rgb(value):
    return tuple(float(c) for c in value[:3])


def _mix(a, b, t):
    return tuple(x * (1.0 - t) + y * t for x, y in zip(a, b))


def _clamp_radiance(rgb):
    return tuple(min(max(c, 0.0), HALF_MAX) if math.isfinite(c) else 0.0 for c in rgb)


# --- images -------------------------------------------------------------------------------------

def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


# Colour spaces whose byte pixels are already linear (or data) and must not be decoded: their
# names depend on the Blender version.
_LINEAR_SPACES = compat.linear_colorspaces()


def image_pixels(image, keep_srgb=False):
    """(float32 [H, W, 4] RGBA of ``image``, row 0 = bottom, srgb) or (None, False) if it has no
    pixels. ``srgb`` tells whether the values are still sRGB-encoded.

    Blender keeps byte images undecoded: sRGB ones are decoded here, unless ``keep_srgb`` (the
    renderer then stores them in an sRGB texture format, which the GPU decodes). Float images are
    linear already. Values are clamped to the float16 range.
    """
    width, height = image.size
    if width == 0 or height == 0:
        return None, False
    channels = image.channels
    buf = np.empty(width * height * channels, dtype=np.float32)
    image.pixels.foreach_get(buf)
    buf = buf.reshape(height, width, channels)
    if channels >= 4:
        rgba = np.ascontiguousarray(buf[:, :, :4])
    else:
        rgba = np.ones((height, width, 4), dtype=np.float32)
        if channels == 3:
            rgba[:, :, :3] = buf
        elif channels == 2:
            rgba[:, :, :3] = buf[:, :, :1]
            rgba[:, :, 3] = buf[:, :, 1]
        else:
            rgba[:, :, :3] = buf[:, :, :1]
    srgb = not image.is_float and image.colorspace_settings.name not in _LINEAR_SPACES
    if srgb and not keep_srgb:
        rgba[:, :, :3] = srgb_to_linear(rgba[:, :, :3])
        srgb = False
    np.nan_to_num(rgba, copy=False, nan=0.0, posinf=HALF_MAX, neginf=-HALF_MAX)
    np.clip(rgba, -HALF_MAX, HALF_MAX, out=rgba)
    return rgba, srgb


class TextureCache:
    """Pixels of each image, read once per render."""

    def __init__(self):
        self._pixels = {}

    def pixels(self, image, keep_srgb=False):
        """``image_pixels(image, keep_srgb)``, cached."""
        key = (image.name_full, image.colorspace_settings.name, keep_srgb)
        if key not in self._pixels:
            self._pixels[key] = image_pixels(image, keep_srgb)
        return self._pixels[key]


# --- node graph helpers -------------------------------------------------------------------------

def _linked_from(socket):
    """(node, output socket) feeding ``socket``, reroutes followed; (None, None) if unlinked."""
    seen = 0
    while socket.is_linked and seen < 64:
        link = socket.links[0]
        if not link.is_valid or getattr(link, "is_muted", False):
            return None, None
        node = link.from_node
        if node.type == 'REROUTE':
            socket = node.inputs[0]
            seen += 1
            continue
        return node, link.from_socket
    return None, None


class _Inputs:
    """Reads node inputs as constants or image textures, collecting what it cannot read."""

    def __init__(self, textures, problems):
        self.textures = textures
        self.problems = problems

    def image(self, socket, keep_srgb=False):
        """(pixels, srgb) of an Image Texture whose Color output feeds ``socket``, else
        (None, False); see ``image_pixels``."""
        node, out = _linked_from(socket)
        if node is None or node.type != 'TEX_IMAGE' or out.name != 'Color':
            return None, False
        if node.image is None:
            self.problems.append("%s: Image Texture without an image" % socket.name)
            return None, False
        pixels, srgb = self.textures.pixels(node.image, keep_srgb)
        if pixels is None:
            self.problems.append("%s: image '%s' has no pixels" % (socket.name, node.image.name))
        return pixels, srgb

    def color(self, socket, keep_srgb=False):
        """(rgb, texture or None, srgb). With a texture, rgb is white: the texture is the colour."""
        if socket.is_linked:
            node, out = _linked_from(socket)
            if node is None:
                return _rgb(socket.default_value), None, False
            if node.type == 'RGB':
                return _rgb(out.default_value), None, False
            pixels, srgb = self.image(socket, keep_srgb)
            if pixels is not None:
                return (1.0, 1.0, 1.0), pixels, srgb
            if node.type != 'TEX_IMAGE':
                self.problems.append("%s: '%s' node ignored" % (socket.name, node.bl_label))
        return _rgb(socket.default_value), None, False

    def value(self, socket, texture_ok=False):
        """(float, texture or None); a texture is returned only if ``texture_ok``."""
        if socket.is_linked:
            node, out = _linked_from(socket)
            if node is None:
                return float(socket.default_value), None
            if node.type == 'VALUE':
                return float(out.default_value), None
            if texture_ok:
                pixels, _srgb = self.image(socket)
                if pixels is not None:
                    return 1.0, pixels
            if not (node.type == 'TEX_IMAGE' and texture_ok):
                self.problems.append("%s: '%s' node ignored" % (socket.name, node.bl_label))
        return float(socket.default_value), None

    def normal_map(self, socket):
        """(normal texture or None, strength) for a Normal socket fed by a Normal Map node."""
        node, _out = _linked_from(socket)
        if node is None:
            return None, 1.0
        if node.type != 'NORMAL_MAP':
            self.problems.append("Normal: '%s' node ignored" % node.bl_label)
            return None, 1.0
        if node.space != 'TANGENT':
            self.problems.append("Normal Map: %s space not supported" % node.space.title())
            return None, 1.0
        strength, _ = self.value(node.inputs['Strength'])
        pixels, _srgb = self.image(node.inputs['Color'])
        if pixels is None and node.inputs['Color'].is_linked:
            src, _ = _linked_from(node.inputs['Color'])
            if src is not None and src.type != 'TEX_IMAGE':
                self.problems.append("Normal Map: '%s' node ignored" % src.bl_label)
        return pixels, strength


# --- shaders ------------------------------------------------------------------------------------

def principled(node, inputs):
    sock = compat.principled_socket
    base, base_tex, base_srgb = inputs.color(node.inputs['Base Color'], keep_srgb=True)
    metallic, _ = inputs.value(node.inputs['Metallic'])
    specular, spec_tex = inputs.value(node.inputs[sock('specular')], texture_ok=True)
    roughness, _ = inputs.value(node.inputs['Roughness'])
    emission, _, _ = inputs.color(node.inputs[sock('emission')])
    strength, _ = inputs.value(node.inputs['Emission Strength'])
    normal_tex, normal_strength = inputs.normal_map(node.inputs['Normal'])
    if compat.principled_v2():
        ior, _ = inputs.value(node.inputs[sock('ior')])
        tint, _, _ = inputs.color(node.inputs[sock('specular_tint')])
    else:
        ior, tint = 1.5, (1.0, 1.0, 1.0)
    for socket_name, label, consequence in compat.principled_unsupported_layers():
        socket = node.inputs.get(socket_name)
        if socket is not None and (socket.is_linked or float(socket.default_value) != 0.0):
            inputs.problems.append("%s not supported: %s" % (label, consequence))
    alpha = node.inputs.get('Alpha')   # same name in 3.x and 4.x
    if alpha is not None and (alpha.is_linked or float(alpha.default_value) < 1.0):
        inputs.problems.append("Alpha not supported: renders opaque")

    metallic = min(max(metallic, 0.0), 1.0)
    specular = max(specular, 0.0)
    return MaterialDesc(
        kd=tuple(c * (1.0 - metallic) for c in base),
        ks=_mix(tint, base, metallic),
        ns=phong_exponent(roughness),
        # With a Specular texture the texture's R scales ks, so F0 is that of Specular = 1.
        f0=compat.f0_per_specular(ior) * specular * (1.0 - metallic) + metallic,
        emission=_clamp_radiance(tuple(c * strength for c in emission)),
        base_color_texture=base_tex,
        base_color_srgb=base_srgb,
        specular_texture=spec_tex,
        normal_texture=normal_tex,
        normal_strength=float(normal_strength),
    )


def diffuse(node, inputs):
    color, tex, srgb = inputs.color(node.inputs['Color'], keep_srgb=True)
    normal_tex, normal_strength = inputs.normal_map(node.inputs['Normal'])
    return MaterialDesc(kd=color, ks=(0.0, 0.0, 0.0), ns=1.0, f0=0.0, base_color_texture=tex,
                        base_color_srgb=srgb, normal_texture=normal_tex, normal_strength=float(normal_strength))


def emission(node, inputs):
    color, _, _ = inputs.color(node.inputs['Color'])
    strength, _ = inputs.value(node.inputs['Strength'])
    return MaterialDesc(kd=(0.0, 0.0, 0.0), ks=(0.0, 0.0, 0.0), ns=1.0, f0=0.0,
                        emission=_clamp_radiance(tuple(c * strength for c in color)))


SHADERS = {
    'BSDF_PRINCIPLED': principled,
    'BSDF_DIFFUSE': diffuse,
    'EMISSION': emission,
}


def nodeless(material):
    """A material with use_nodes off: its viewport (Solid mode) colours, read as a Principled."""
    base = _rgb(material.diffuse_color)
    metallic = min(max(float(material.metallic), 0.0), 1.0)
    spec = tuple(c * material.specular_intensity for c in _rgb(material.specular_color))
    return MaterialDesc(
        kd=tuple(c * (1.0 - metallic) for c in base),
        ks=_mix(spec, base, metallic),
        ns=phong_exponent(material.roughness),
        f0=SPECULAR_TO_F0 * (1.0 - metallic) + metallic,
    )


def output_node(node_tree):
    """The active Material Output for EEVEE (VCT is a rasteriser too), else the one for all."""
    return node_tree.get_output_node('EEVEE') or node_tree.get_output_node('ALL')


def export_material(material, textures=None):
    """(MaterialDesc, problems): ``problems`` lists what was ignored or replaced by the default.

    An unsupported surface shader gives ``DEFAULT_MATERIAL`` and a problem naming it.
    """
    if textures is None:
        textures = TextureCache()
    problems = []
    if material is None:
        return DEFAULT_MATERIAL, problems
    if not compat.uses_nodes(material):
        return nodeless(material), problems

    out = output_node(material.node_tree)
    if out is None:
        return BLACK_MATERIAL, problems
    node, _ = _linked_from(out.inputs['Surface'])
    volume, _ = _linked_from(out.inputs['Volume'])
    if node is None:
        if volume is not None:
            problems.append("'%s' volume shader not supported: renders as an opaque black "
                            "surface" % volume.bl_label)
        return BLACK_MATERIAL, problems
    if volume is not None:
        problems.append("'%s' volume shader not supported: ignored" % volume.bl_label)
    shader = SHADERS.get(node.type)
    if shader is None:
        problems.append("'%s' shader not supported: default grey" % node.bl_label)
        return DEFAULT_MATERIAL, problems
    return shader(node, _Inputs(textures, problems)), problems


class MaterialTable:
    """Scene materials in native order; each Blender material exported once per render."""

    def __init__(self, issues):
        self.descs = [DEFAULT_MATERIAL]   # index 0: faces without a material
        self.names = ["(default)"]
        self._index = {}
        self._issues = issues
        self._textures = TextureCache()

    DEFAULT_INDEX = 0

    def index(self, material):
        if material is None:
            return self.DEFAULT_INDEX
        key = material.name_full
        if key not in self._index:
            desc, problems = export_material(material, self._textures)
            for p in problems:
                self._issues.add("material", material.name, p)
            self._index[key] = len(self.descs)
            self.descs.append(desc)
            self.names.append(material.name)
        return self._index[key]

    def slot_lut(self, obj):
        """Scene material index of each of ``obj``'s material slots (an object without slots
        renders with the default material)."""
        return [self.index(slot.material) for slot in obj.material_slots] or [self.DEFAULT_INDEX]

"""What differs between the Blender versions VCT supports: one place per concept.

Supported: Blender 3.4 (Debian's ``blender``) and the bpy releases 4.5 LTS and 5.0 (see
docs/mapping.md, "Blender versions"). Everything here dispatches on ``bpy.app.version`` (or on an
explicit ``version`` argument, for tests); the exporters and the viewport ask this module instead
of testing the version themselves.

Imported without bpy (unit tests of the exporters outside Blender) it answers for Blender 3.4.
"""

import math

import numpy as np

try:
    import bpy
    VERSION = tuple(bpy.app.version)
except ImportError:  # outside Blender
    VERSION = (3, 4, 0)


def _v(version):
    return VERSION if version is None else tuple(version)


# --- Principled BSDF -----------------------------------------------------------------------------
# Blender 4.0 rewrote the node ("Principled v2"): sockets were renamed and the dielectric F0 comes
# from the IOR. Cycles 4.x, kernel/svm/closure.h: f0 = F0_from_ior(ior); if the Specular IOR Level
# is not 0.5, f0 *= 2 * level; F0_from_ior(ior) = ((ior - 1) / (ior + 1))^2; the dielectric
# specular is tinted by Specular Tint (a colour). Cycles 3.x: F0 = 0.08 * Specular.

# Concept -> socket name, per version.
_PRINCIPLED_3 = {'specular': 'Specular', 'emission': 'Emission', 'ior': 'IOR',
                 'specular_tint': None}
_PRINCIPLED_4 = {'specular': 'Specular IOR Level', 'emission': 'Emission Color', 'ior': 'IOR',
                 'specular_tint': 'Specular Tint'}

# Layers VCT does not render: (socket whose non-zero value turns the layer on, label, what the
# user gets instead), per version.
_UNSUPPORTED_3 = (('Clearcoat', 'Clearcoat', 'ignored'), ('Sheen', 'Sheen', 'ignored'),
                  ('Transmission', 'Transmission', 'renders opaque'),
                  ('Subsurface', 'Subsurface', 'ignored'))
_UNSUPPORTED_4 = (('Coat Weight', 'Coat', 'ignored'), ('Sheen Weight', 'Sheen', 'ignored'),
                  ('Transmission Weight', 'Transmission', 'renders opaque'),
                  ('Subsurface Weight', 'Subsurface', 'ignored'))


def principled_v2(version=None):
    """Whether the Principled BSDF is the 4.0+ node (IOR-based F0, renamed sockets)."""
    return _v(version) >= (4, 0, 0)


def principled_socket(concept, version=None):
    """Socket name of a Principled BSDF input: 'specular', 'emission', 'ior', 'specular_tint'
    (None where that version has no such socket)."""
    return (_PRINCIPLED_4 if principled_v2(version) else _PRINCIPLED_3)[concept]


def principled_unsupported_layers(version=None):
    """((socket name, label, consequence), ...) of the layers VCT reports as unsupported when
    non-zero (or linked)."""
    return _UNSUPPORTED_4 if principled_v2(version) else _UNSUPPORTED_3


def f0_from_ior(ior):
    """Normal-incidence Fresnel reflectance of a dielectric of index ``ior`` (in air)."""
    ior = float(ior)
    if not math.isfinite(ior) or ior <= 0.0:
        return 0.0
    return ((ior - 1.0) / (ior + 1.0)) ** 2


def f0_per_specular(ior=1.5, version=None):
    """Dielectric F0 per unit of the Principled 'specular' input (Specular / Specular IOR Level):
    the exporter's F0 is this times the input (or times its texture)."""
    if principled_v2(version):
        return 2.0 * f0_from_ior(ior)
    return 0.08


# --- alpha ---------------------------------------------------------------------------------------
# Cycles honours alpha whatever the blend mode (stochastic transparency); VCT alpha-tests it
# (docs/mapping.md, "Alpha"). Up to 4.1 a material's Blend Mode (blend_method) 'CLIP' has its own
# threshold (alpha_threshold), the others are approximated by a test at 0.5. EEVEE Next (4.2)
# replaced the blend modes by the Render Method ('DITHERED', 'BLENDED'; blend_method is kept but
# deprecated): both approximated at 0.5.

_BLEND_NAMES = {'OPAQUE': 'Blend Mode Opaque', 'HASHED': 'Blend Mode Alpha Hashed',
                'BLEND': 'Blend Mode Alpha Blend'}
_RENDER_METHOD_NAMES = {'DITHERED': 'Render Method Dithered', 'BLENDED': 'Render Method Blended'}


def alpha_mode(material, version=None):
    """(alpha-test threshold, None if the test is what Blender does, else the name of the mode
    it approximates) for a material with alpha below 1."""
    if _v(version) >= (4, 2, 0):
        method = getattr(material, 'surface_render_method', 'DITHERED')
        return 0.5, _RENDER_METHOD_NAMES.get(method, str(method))
    method = getattr(material, 'blend_method', 'OPAQUE')
    if method == 'CLIP':
        return min(max(float(material.alpha_threshold), 0.0), 1.0), None
    return 0.5, _BLEND_NAMES.get(method, str(method))


# --- node trees ----------------------------------------------------------------------------------

def uses_nodes(idblock, version=None):
    """Whether a material or world shades with its node tree. 5.0 always does ('use_nodes' is
    deprecated and ignored by the renderers; a new material or world comes with its tree);
    before, only with use_nodes on."""
    tree = idblock.node_tree
    if _v(version) >= (5, 0, 0):
        return tree is not None
    return bool(idblock.use_nodes) and tree is not None


# --- meshes --------------------------------------------------------------------------------------

def corner_normals(mesh, version=None):
    """float32 [loops, 3] of a Mesh's per-corner (split) normals: flat/smooth, sharp edges,
    auto smooth (3.x) or the Smooth by Angle modifier (4.1+) and custom normals honoured.

    3.x-4.0: ``calc_normals_split()`` fills ``loops[].normal``. 4.1 removed it (and auto smooth):
    ``Mesh.corner_normals`` is computed on demand. Call on a temporary mesh (``to_mesh()``).
    """
    n = len(mesh.loops)
    out = np.empty(n * 3, dtype=np.float32)
    if _v(version) >= (4, 1, 0):
        mesh.corner_normals.foreach_get("vector", out)
    else:
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", out)
    return out.reshape(-1, 3)


# --- render results ------------------------------------------------------------------------------

def set_pass_pixels(render_pass, pixels):
    """Write float32 [H, W, C] pixels into a RenderPass of C channels (Combined 4, Depth 1, the
    colour passes 3). 3.x takes one C-sequence per pixel; 4.x/5.0's ``rect.foreach_set`` wants
    the flat array (W * H * C floats)."""
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    if VERSION >= (4, 0, 0):
        render_pass.rect.foreach_set(pixels.reshape(-1))
    else:
        render_pass.rect.foreach_set(pixels.reshape(-1, pixels.shape[-1]))


# --- viewport ------------------------------------------------------------------------------------

def image_shader_name(version=None):
    """Builtin ``gpu.shader`` that draws a texture on a 2D quad ('pos', 'texCoord', 'image').
    4.0 dropped the 2D_/3D_ prefixes: '2D_IMAGE' became 'IMAGE' (which takes 2D positions)."""
    return 'IMAGE' if _v(version) >= (4, 0, 0) else '2D_IMAGE'


# --- engines -------------------------------------------------------------------------------------

def eevee_engine(version=None):
    """EEVEE's RenderEngine id: 'BLENDER_EEVEE_NEXT' from 4.2 (EEVEE Next) to 4.5, then
    'BLENDER_EEVEE' again from 5.0 (and before 4.2, the legacy EEVEE)."""
    v = _v(version)
    return 'BLENDER_EEVEE_NEXT' if (4, 2, 0) <= v < (5, 0, 0) else 'BLENDER_EEVEE'


# --- colour spaces -------------------------------------------------------------------------------
# Byte images in these spaces hold linear values or data: the exporter must not sRGB-decode them.
# 4.0 renamed the OpenColorIO config's spaces ('Linear' -> 'Linear Rec.709', 'XYZ' -> 'Linear
# CIE-XYZ D65', 'Linear ACES' -> 'ACES2065-1', ...); 5.0 added 'scene_linear' and ACEScc(t) (log).

_LINEAR_3 = frozenset({'Non-Color', 'Raw', 'Linear', 'Linear ACES', 'Linear ACEScg', 'XYZ'})
_LINEAR_4 = frozenset({'Non-Color', 'Linear Rec.709', 'Linear Rec.2020', 'ACES2065-1', 'ACEScg',
                       'Linear CIE-XYZ D65', 'Linear CIE-XYZ E', 'Linear DCI-P3 D65',
                       'Linear FilmLight E-Gamut'})
_LINEAR_5 = _LINEAR_4 | {'scene_linear'}


def linear_colorspaces(version=None):
    v = _v(version)
    if v >= (5, 0, 0):
        return _LINEAR_5
    return _LINEAR_4 if v >= (4, 0, 0) else _LINEAR_3


# --- light radiometry ----------------------------------------------------------------------------
# Measured against each version's own Cycles: tests/cycles/radiometry.py, the numbers in
# docs/cycles-comparison.md, asserted by tests/cycles/test_cycles_radiometry.py per version.

class Radiometry:
    """How one Blender version's Cycles turns light settings into intensity (see light.py).

    point_per_watt  point/spot intensity I per watt of power [W/sr / W]
    area_per_watt   area light on-axis intensity per watt (Lambertian emitter)
    spot_profile    exponent of the extra dot(axis, direction) factor of spot lights
    sphere_radius   whether a point/spot radius r acts as E = I cos / (d^2 + r^2) (True), or
                    as a sphere that lights like a point (E = I cos / d^2, False)
    """

    def __init__(self, point_per_watt, area_per_watt, spot_profile, soft_radius):
        self.point_per_watt = point_per_watt
        self.area_per_watt = area_per_watt
        self.spot_profile = spot_profile
        self.soft_radius = soft_radius


# Cycles 3.4: spot_attenuation() multiplies by dot(axis, direction) (an extra cosine); a point
# of radius r lights like a disk facing the shading point.
RADIOMETRY_3 = Radiometry(point_per_watt=1.0 / (4.0 * math.pi), area_per_watt=0.25,
                          spot_profile=1.0, soft_radius=True)
# Cycles 4.x/5.0 (measured on 4.5.17 and 5.0.1): no extra cosine on spots; an area light of
# power P emits radiance P / (pi A), i.e. on-axis intensity P / pi (3.x: P / 4). Point and spot
# lights are spheres, but with Soft Falloff (on by default) a radius r still lights as
# I cos / (d^2 + r^2), like 3.x.
RADIOMETRY_4 = Radiometry(point_per_watt=1.0 / (4.0 * math.pi), area_per_watt=1.0 / math.pi,
                          spot_profile=0.0, soft_radius=True)


def radiometry(version=None):
    return RADIOMETRY_4 if _v(version) >= (4, 0, 0) else RADIOMETRY_3

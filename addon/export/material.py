"""Materials: Blender material -> ``vct_native.Material`` fields (Phong/Schlick, see docs/mapping.md).

Supported surface shaders (linked to the material output's Surface socket, reroutes followed):
Principled BSDF, Diffuse BSDF, Emission. Materials without nodes use their viewport colours.
Any other shader falls back to ``DEFAULT_MATERIAL``; parts of a supported shader that VCT cannot
reproduce (a Math node on Roughness, a Bump node, ...) are ignored. Roughness, Metallic, Specular
and Alpha may come from Image Textures (their Color, Alpha or a Separate RGB/XYZ/Color channel),
through a Mapping and a UV Map node (docs/mapping.md, "Textured inputs"). Both are reported back as
issues so that the engine warns once per render.
"""

from dataclasses import dataclass, fields, replace
import math

import numpy as np

from .. import compat
from .unsupported import text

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
    # uint8 [H, W, 4]: R roughness, G metallic, A alpha, the channels in params_channels
    # (PARAM_*). With a metallic texture kd is the base colour, ks the dielectric specular colour
    # and f0 the dielectric F0: the renderer mixes them per texel.
    params_texture: np.ndarray = None
    params_channels: int = 0
    alpha: float = 1.0
    alpha_threshold: float = -1.0     # < 0: opaque; else alpha below it is cut out
    uv_transform: tuple = None        # ((a, b, tx), (c, d, ty)): every texture's Mapping
    uv_layer: str = None              # the UV Map node's layer (None: the active one); not native

    NOT_NATIVE = ("uv_layer",)

    def kwargs(self):
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name not in self.NOT_NATIVE}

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


DEFAULT_MAX_TEXTURE_SIZE = 4096   # scene.vct.max_texture_size's default

# sRGB byte -> linear float, and the byte whose decoded value is nearest to a linear one.
_SRGB_LUT = srgb_to_linear(np.arange(256, dtype=np.float32) / 255.0)
_SRGB_MIDPOINTS = 0.5 * (_SRGB_LUT[1:] + _SRGB_LUT[:-1])


def downscale_factor(width, height, max_size):
    """Integer box-filter factor k that brings the image within ``max_size`` (1: as it is)."""
    if not max_size or max(width, height) <= max_size:
        return 1
    return -(-max(width, height) // int(max_size))   # ceil


# linear -> the byte whose decoded value is nearest, without a binary search per texel: the count
# of midpoints below each 1/65536 step of [0, 1) (steps are finer than the smallest gap between
# midpoints, 3e-4, so at most one lies inside a step; one comparison settles it).
_FINE = 1 << 16
_FINE_COUNT = np.searchsorted(_SRGB_MIDPOINTS, np.arange(_FINE, dtype=np.float32) / _FINE).astype(np.uint8)
_MIDPOINTS_INF = np.append(_SRGB_MIDPOINTS, np.float32(np.inf)).astype(np.float32)


def _encode_srgb(linear):
    """float32 linear values -> uint8 sRGB bytes, as np.searchsorted(_SRGB_MIDPOINTS, linear)."""
    count = _FINE_COUNT[np.clip((linear * _FINE).astype(np.int32), 0, _FINE - 1)]
    return count + (_MIDPOINTS_INF[count] < linear)


def _block_sums(block, k, convert):
    """[n * k, w * k, C] -> [n, w, C]: the sums of ``convert``ed values over each k x k block, k
    rows, then k columns at a time (strided slices: numpy's sum over a short middle axis, a
    reshape's, is ~10 times slower)."""
    rows = convert(block[0::k])
    for j in range(1, k):
        rows += convert(block[j::k])
    sums = rows[:, 0::k].copy()
    for j in range(1, k):
        sums += rows[:, j::k]
    return sums


def _as_uint32(block):
    return block.astype(np.uint32)


def _decode_srgb(block):
    return _SRGB_LUT[block]


def _reduce_rows(block, k, srgb):
    """[n * k, W, C] rows -> [n, W // k, C]: the mean of each k x k block (of the decoded values
    of sRGB bytes, encoded again: averaging encoded values darkens). Bytes are summed as integers,
    sRGB colour through a lookup table into float32 (1 / k of the band at a time)."""
    rows, width, channels = block.shape
    n, w = rows // k, width // k
    block = block[:n * k, :w * k]
    if block.dtype != np.uint8:
        return block.reshape(n, k, w, k, channels).mean(axis=(1, 3), dtype=np.float32)
    area = k * k
    out = np.empty((n, w, channels), dtype=np.uint8)
    first = 0   # the first channel averaged as it is (alpha, data)
    if srgb:
        mean = _block_sums(block, k, _decode_srgb)[..., :3]   # (alpha's is left out)
        mean *= np.float32(1.0 / area)
        out[..., :3] = _encode_srgb(mean)
        first = 3
    if first < channels:
        sums = _block_sums(block[..., first:], k, _as_uint32)
        out[..., first:] = (2 * sums + area) // (2 * area)   # round half up: floor(mean + 0.5)
    return out


def _to_bytes(floats):
    """float 0..1 rows -> uint8 rows (rounded)."""
    out = np.empty(floats.shape, dtype=np.uint8)
    np.clip(floats * 255.0 + 0.5, 0.0, 255.0, out=out, casting='unsafe')
    return out


def _rgba(block):
    """[rows, W, C] with C in 1..4 -> [rows, W, 4] (grey + alpha for C = 2; opaque if no alpha)."""
    channels = block.shape[2]
    if channels == 4:
        return block
    one = 255 if block.dtype == np.uint8 else 1.0
    out = np.full(block.shape[:2] + (4,), one, dtype=block.dtype)
    out[..., :3] = block[..., :3] if channels >= 3 else block[..., :1]
    if channels == 2:
        out[..., 3] = block[..., 1]
    return out


def _assemble(strips, width, height, k, srgb, dtype, top_down=False):
    """The image from ``strips`` (an iterator of [rows, W, C] blocks, each row 0 = bottom and a
    multiple of k rows but the last), box-filtered by k: [height // k, width // k, 4]. The
    blocks come bottom first, or top first when ``top_down`` (then every one a multiple of k)."""
    out_h, out_w = max(height // k, 1), max(width // k, 1)
    out = np.empty((out_h, out_w, 4), dtype=dtype)
    y = 0   # output rows filled, from the bottom (from the top when top_down)
    for strip in strips:
        strip = _rgba(strip)
        reduced = (strip if k == 1 else _reduce_rows(strip, k, srgb))[:out_h - y]
        rows = reduced.shape[0]
        if top_down:
            out[out_h - y - rows:out_h - y] = reduced
        else:
            out[y:y + rows] = reduced
        y += rows
    if y < out_h:
        return out[out_h - y:] if top_down else out[:y]
    return out


def _file_strips(image):
    """(width, height, channels, strip iterator) reading an unedited 8-bit image file row band
    by row band with OpenImageIO, or None where that cannot stand in for Blender's own pixels
    (packed, generated, edited, float or missing files, no OpenImageIO)."""
    if image.source != 'FILE' or image.packed_file is not None or image.is_dirty:
        return None
    try:
        import OpenImageIO as oiio
        import bpy
    except ImportError:
        return None
    path = bpy.path.abspath(image.filepath, library=image.library)
    config = oiio.ImageSpec()
    config.attribute("oiio:UnassociatedAlpha", 1)   # Blender keeps byte images straight
    inp = oiio.ImageInput.open(path, config)
    if inp is None:
        return None
    spec = inp.spec()
    if spec.format != oiio.UINT8 or not 1 <= spec.nchannels <= 4 or spec.depth > 1:
        inp.close()
        return None
    width, height, channels = spec.width, spec.height, spec.nchannels

    def strips(band=256, skip=0):
        # In the file's order, top first, leaving out its first ``skip`` rows: PNG and other
        # sequential formats decode from the start again for a row above the last one read, so
        # bands read bottom up decoded the whole image once a band (a 16k PNG: 64 times, ~40 s).
        try:
            for top in range(skip, height, band):
                bottom = min(top + band, height)
                rows = inp.read_scanlines(0, 0, spec.y + top, spec.y + bottom, 0, 0, channels,
                                          oiio.UINT8)
                if rows is None:
                    raise RuntimeError(inp.geterror())
                # Blender's (and the renderer's) row 0 is the bottom.
                yield np.asarray(rows).reshape(bottom - top, width, channels)[::-1]
        finally:
            inp.close()
    return width, height, channels, strips


def image_pixels(image, keep_srgb=False, max_size=None):
    """(pixels [H, W, 4], row 0 = bottom, srgb, original (w, h) if downscaled else None), or
    (None, False, None) if the image has no pixels.

    8-bit images give uint8 pixels, float images float32; ``srgb`` tells whether the values are
    still sRGB-encoded. sRGB byte images stay encoded when ``keep_srgb`` (the renderer stores
    them in an sRGB texture format, which the GPU decodes), else they are decoded to linear
    float32. Larger than ``max_size`` on a side, the image is box-filtered down by an integer
    factor. Unedited 8-bit files are read from disk in row bands (never the whole image as
    floats); other images through ``Image.pixels``, the only pixel API of Blender 3.4 to 4.5,
    which is float: the byte copy is made band by band from it and the floats freed.
    """
    srgb_space = image.colorspace_settings.name not in _LINEAR_SPACES
    source = _file_strips(image)
    if source is not None:
        width, height, _channels, strips = source
        is_bytes = True
    else:
        width, height = image.size
        if width == 0 or height == 0:
            return None, False, None
        channels = image.channels
        is_bytes = not image.is_float
        buf = np.empty(width * height * channels, dtype=np.float32)
        image.pixels.foreach_get(buf)
        buf = buf.reshape(height, width, channels)

        def float_strips(band=256):
            for y in range(0, height, band):
                rows = buf[y:y + band]
                if is_bytes:
                    yield _to_bytes(rows)
                else:
                    rows = np.nan_to_num(rows, nan=0.0, posinf=HALF_MAX, neginf=-HALF_MAX)
                    yield np.clip(rows, -HALF_MAX, HALF_MAX)
    k = min(downscale_factor(width, height, max_size), width, height)
    srgb = is_bytes and srgb_space
    band = 256 - 256 % k if k <= 256 else k
    if source is not None:
        # the rows of the top that do not fill a k x k block are dropped, as in the bottom-up
        # blocks of Blender's pixels
        strip_iter = strips(band, skip=height % k)
    else:
        strip_iter = float_strips(band)
    rgba = _assemble(strip_iter, width, height, k, srgb, np.uint8 if is_bytes else np.float32,
                     top_down=source is not None)
    if source is None:
        del buf
    if srgb and not keep_srgb:
        rgba = np.concatenate([_SRGB_LUT[rgba[..., :3]], rgba[..., 3:] / np.float32(255.0)],
                              axis=2).astype(np.float32)
        srgb = False
    return np.ascontiguousarray(rgba), srgb, ((width, height) if k > 1 else None)


class TextureCache:
    """Pixels of each image, read once per render; downscaled images are recorded."""

    def __init__(self, max_size=DEFAULT_MAX_TEXTURE_SIZE):
        self.max_size = max_size
        self.downscaled = {}   # image name -> ((w, h) before, (w, h) after)
        self._pixels = {}

    def pixels(self, image, keep_srgb=False):
        """(pixels, srgb) of ``image_pixels(image, keep_srgb, max_size)``, cached."""
        key = (image.name_full, image.colorspace_settings.name, keep_srgb)
        if key not in self._pixels:
            px, srgb, before = image_pixels(image, keep_srgb, self.max_size)
            if before is not None:
                self.downscaled[image.name] = (before, (px.shape[1], px.shape[0]))
            self._pixels[key] = (px, srgb)
        return self._pixels[key]


# --- textured scalar inputs (docs/mapping.md, "Textured inputs") --------------------------------

PARAM_ROUGHNESS, PARAM_METALLIC, PARAM_ALPHA = 1, 2, 4

# Colour -> float socket conversion (Cycles' linear_rgb_to_gray, the scene-linear luminance of
# Blender's OpenColorIO configuration: Rec.709).
LUMINANCE = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)

_CHANNEL_INDEX = {'R': 0, 'G': 1, 'B': 2, 'A': 3, 'Red': 0, 'Green': 1, 'Blue': 2,
                  'X': 0, 'Y': 1, 'Z': 2}


def channel_values(pixels, channel):
    """float32 [H, W] of one channel of image pixels ([H, W, 4] uint8 or float): 'R', 'G', 'B',
    'A' or 'L' (the luminance: what a Color output gives a float socket)."""
    px = pixels.astype(np.float32) / np.float32(255.0) if pixels.dtype == np.uint8 else pixels
    if channel == 'L':
        return px[..., :3] @ LUMINANCE
    return np.ascontiguousarray(px[..., _CHANNEL_INDEX[channel]])


def _resample_nearest(values, height, width):
    h, w = values.shape
    if (h, w) == (height, width):
        return values
    rows = (np.arange(height) * h) // height
    cols = (np.arange(width) * w) // width
    return values[rows][:, cols]


def pack_channels(sources):
    """uint8 [H, W, 4] of {channel index: float [h, w] values in 0..1}, each resampled (nearest)
    to the largest size; missing colour channels 0, missing alpha 1."""
    height = max(v.shape[0] for v in sources.values())
    width = max(v.shape[1] for v in sources.values())
    out = np.zeros((height, width, 4), dtype=np.uint8)
    out[..., 3] = 255
    for index, values in sources.items():
        out[..., index] = _to_bytes(np.clip(_resample_nearest(values, height, width), 0.0, 1.0))
    return out


def _euler_xyz(rx, ry, rz):
    """Blender's XYZ Euler rotation matrix (Rz Ry Rx)."""
    cx, sx, cy, sy, cz, sz = (math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry),
                              math.cos(rz), math.sin(rz))
    x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return z @ y @ x


IDENTITY_UV = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0))


def mapping_uv_transform(vector_type, location, rotation, scale):
    """The Mapping node as a 2D affine map of UV coordinates (u, v, 0): ((a, b, tx), (c, d, ty)),
    or None for the Normal type (not affine). Blender: Point R (S v) + L; Texture
    R^T (v - L) / S (0 where S is 0); Vector R (S v)."""
    r = _euler_xyz(*(float(c) for c in rotation))
    s = np.array([float(c) for c in scale])
    loc = np.array([float(c) for c in location])
    if vector_type == 'POINT':
        m, t = r @ np.diag(s), loc
    elif vector_type == 'VECTOR':
        m, t = r @ np.diag(s), np.zeros(3)
    elif vector_type == 'TEXTURE':
        inv_s = np.where(s != 0.0, 1.0 / np.where(s != 0.0, s, 1.0), 0.0)
        m = np.diag(inv_s) @ r.T
        t = -(m @ loc)
    else:
        return None
    return ((float(m[0, 0]), float(m[0, 1]), float(t[0])), (float(m[1, 0]), float(m[1, 1]), float(t[1])))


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
        self.material = None
        self.coords = []   # (uv transform, uv layer or None, label) of every texture used

    def texture_coords(self, node, label):
        """Records the UV transform and UV layer of Image Texture ``node``: its Vector input
        unlinked (the active UV map), from a UV Map node or a Texture Coordinate's UV, possibly
        through a Mapping node; what is not expressible is reported (plain UVs used)."""
        transform, layer = IDENTITY_UV, None
        if getattr(node, 'projection', 'FLAT') != 'FLAT':
            self.problems.append(text('texture_projection', label, node.projection.title()))
        vector = node.inputs.get('Vector')
        src, out = _linked_from(vector) if vector is not None else (None, None)
        if src is not None and src.type == 'MAPPING':
            mapping = src
            linked = [n for n in ('Location', 'Rotation', 'Scale')
                      if n in mapping.inputs and mapping.inputs[n].is_linked]
            affine = None
            if linked:
                self.problems.append(text('mapping_linked', ", ".join(linked)))
            else:
                affine = mapping_uv_transform(
                    mapping.vector_type, mapping.inputs['Location'].default_value if 'Location' in mapping.inputs else (0, 0, 0),
                    mapping.inputs['Rotation'].default_value, mapping.inputs['Scale'].default_value)
                if affine is None:
                    self.problems.append(text('mapping_type', mapping.vector_type.title()))
            transform = affine or IDENTITY_UV
            src, out = _linked_from(mapping.inputs['Vector'])
            if src is None:
                self.problems.append(text('mapping_unlinked_vector'))
        if src is not None:
            if src.type == 'UVMAP':
                layer = src.uv_map or None
            elif not (src.type == 'TEX_COORD' and out.name == 'UV'):
                self.problems.append(text('texture_coordinates', label,
                                              src.bl_label if out is None else "%s %s" % (src.bl_label, out.name)))
        self.coords.append((transform, layer, label))

    def image(self, socket, keep_srgb=False):
        """(pixels, srgb) of an Image Texture whose Color output feeds ``socket``, else
        (None, False); see ``image_pixels``."""
        node, out = _linked_from(socket)
        if node is None or node.type != 'TEX_IMAGE' or out.name != 'Color':
            return None, False
        return self.node_image(node, socket.name, keep_srgb)

    def node_image(self, node, label, keep_srgb=False):
        """(pixels, srgb) of Image Texture ``node`` (its coordinates recorded), or (None, False)."""
        if node.image is None:
            self.problems.append(text('texture_no_image', label))
            return None, False
        pixels, srgb = self.textures.pixels(node.image, keep_srgb)
        if pixels is None:
            self.problems.append(text('texture_no_pixels', label, node.image.name))
            return None, False
        self.texture_coords(node, label)
        return pixels, srgb

    def scalar(self, socket):
        """(constant, float [H, W] texture values or None) of a float input: a constant, a Value
        node, an Image Texture's Color (luminance) or Alpha, or one channel of an Image Texture
        through Separate RGB / Separate XYZ / Separate Color (RGB mode). Anything else is
        reported and the socket's own value used."""
        default = float(socket.default_value)
        if not socket.is_linked:
            return default, None
        node, out = _linked_from(socket)
        if node is None:
            return default, None
        if node.type == 'VALUE':
            return float(out.default_value), None
        if node.type == 'TEX_IMAGE':
            pixels, _srgb = self.node_image(node, socket.name)
            if pixels is None:
                return default, None
            return default, channel_values(pixels, 'A' if out.name == 'Alpha' else 'L')
        if node.type in ('SEPRGB', 'SEPARATE_COLOR', 'SEPXYZ'):
            if node.type == 'SEPARATE_COLOR' and getattr(node, 'mode', 'RGB') != 'RGB':
                self.problems.append(text('separate_color_mode', socket.name, node.mode))
                return default, None
            index = _CHANNEL_INDEX.get(out.name)
            src, src_out = _linked_from(node.inputs[0])
            if src is None and index is not None:
                return float(node.inputs[0].default_value[index]), None
            if src is not None and src.type == 'TEX_IMAGE' and src_out.name == 'Color' and index is not None:
                pixels, _srgb = self.node_image(src, socket.name)
                if pixels is None:
                    return default, None
                return default, channel_values(pixels, 'RGB'[index])
            self.problems.append(text('node_ignored', socket.name, (src or node).bl_label))
            return default, None
        self.problems.append(text('node_ignored', socket.name, node.bl_label))
        return default, None

    def shared_coords(self):
        """(uv_transform or None, uv layer or None) shared by the material's textures; the
        first texture's where they differ (reported)."""
        if not self.coords:
            return None, None
        transform, layer, label = self.coords[0]
        if any((t, l) != (transform, layer) for t, l, _ in self.coords[1:]):
            self.problems.append(text('mixed_coordinates', label))
        return (None if transform == IDENTITY_UV else transform), layer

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
                self.problems.append(text('node_ignored', socket.name, node.bl_label))
        return _rgb(socket.default_value), None, False

    def value(self, socket):
        """(float, None) of a constant input (a Value node followed; anything else reported)."""
        if socket.is_linked:
            node, out = _linked_from(socket)
            if node is None:
                return float(socket.default_value), None
            if node.type == 'VALUE':
                return float(out.default_value), None
            self.problems.append(text('node_ignored', socket.name, node.bl_label))
        return float(socket.default_value), None

    def normal_map(self, socket):
        """(normal texture or None, strength) for a Normal socket fed by a Normal Map node."""
        node, _out = _linked_from(socket)
        if node is None:
            return None, 1.0
        if node.type != 'NORMAL_MAP':
            self.problems.append(text('node_ignored', "Normal", node.bl_label))
            return None, 1.0
        if node.space != 'TANGENT':
            self.problems.append(text('normal_map_space', node.space.title()))
            return None, 1.0
        strength, _ = self.value(node.inputs['Strength'])
        pixels, _srgb = self.image(node.inputs['Color'])
        if pixels is None and node.inputs['Color'].is_linked:
            src, _ = _linked_from(node.inputs['Color'])
            if src is not None and src.type != 'TEX_IMAGE':
                self.problems.append(text('node_ignored', "Normal Map", src.bl_label))
        return pixels, strength


# --- shaders ------------------------------------------------------------------------------------

def principled(node, inputs):
    sock = compat.principled_socket
    base, base_tex, base_srgb = inputs.color(node.inputs['Base Color'], keep_srgb=True)
    metallic, metallic_tex = inputs.scalar(node.inputs['Metallic'])
    specular, spec_values = inputs.scalar(node.inputs[sock('specular')])
    roughness, rough_tex = inputs.scalar(node.inputs['Roughness'])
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
            inputs.problems.append(text('principled_layer', label, consequence))
    alpha_socket = node.inputs.get('Alpha')   # same name in 3.x and 4.x
    alpha, alpha_tex = (1.0, None) if alpha_socket is None else inputs.scalar(alpha_socket)

    metallic = min(max(metallic, 0.0), 1.0)
    specular = max(specular, 0.0)
    spec_tex = None
    if spec_values is not None:
        # the texture scales ks (its R), so F0 is that of Specular = 1
        spec_tex = pack_channels({0: spec_values})
        specular = 1.0
    f0_dielectric = compat.f0_per_specular(ior) * specular
    channels, sources = 0, {}
    if rough_tex is not None:
        channels, sources[0] = channels | PARAM_ROUGHNESS, rough_tex
    if metallic_tex is not None:
        channels, sources[1] = channels | PARAM_METALLIC, metallic_tex
    uv_transform, uv_layer = inputs.shared_coords()
    if metallic_tex is not None:
        # per texel: kd = base (1 - m), ks = mix(ks, base, m), f0 = mix(f0, 1, m) (renderer)
        kd, ks, f0 = base, tint, f0_dielectric
    else:
        kd = tuple(c * (1.0 - metallic) for c in base)
        ks = _mix(tint, base, metallic)
        f0 = f0_dielectric * (1.0 - metallic) + metallic
    desc = MaterialDesc(
        kd=kd,
        ks=ks,
        ns=phong_exponent(roughness),
        f0=f0,
        emission=_clamp_radiance(tuple(c * strength for c in emission)),
        base_color_texture=base_tex,
        base_color_srgb=base_srgb,
        specular_texture=spec_tex,
        normal_texture=normal_tex,
        normal_strength=float(normal_strength),
        params_texture=pack_channels(sources) if sources else None,
        params_channels=channels,
        uv_transform=uv_transform,
        uv_layer=uv_layer,
    )
    return with_alpha(desc, alpha, alpha_tex, inputs)


def with_alpha(desc, alpha, values, inputs):
    """``desc`` with the alpha ``values`` (float [H, W] texture, replacing the constant) or the
    constant ``alpha`` (times any alpha it already has), alpha-tested at the material's threshold
    (compat.alpha_mode); a test that approximates the material's blend mode is reported when the
    alpha has values strictly between 0 and 1."""
    if values is not None:
        alpha = 1.0   # a linked socket's own value is not used
    alpha = min(max(float(alpha), 0.0), 1.0) if math.isfinite(alpha) else 1.0
    if values is None and alpha >= 1.0:
        return desc
    channels = desc.params_channels
    old = None
    if channels & PARAM_ALPHA:
        old = desc.params_texture[..., 3].astype(np.float32) / np.float32(255.0)
    if desc.alpha_threshold >= 0.0:
        alpha *= desc.alpha
    if values is not None and old is not None:
        h, w = max(values.shape[0], old.shape[0]), max(values.shape[1], old.shape[1])
        values = _resample_nearest(values, h, w) * _resample_nearest(old, h, w)
    elif values is None:
        values = old
    threshold, approximated = compat.alpha_mode(inputs.material)
    effective = values * np.float32(alpha) if values is not None else np.float32(alpha)
    if approximated and bool(np.any((effective > 1.0 / 255.0) & (effective < 254.0 / 255.0))):
        inputs.problems.append(text('alpha_approximated', approximated, threshold))
    params, sources = desc.params_texture, {}
    if values is not None:
        for bit, index in ((PARAM_ROUGHNESS, 0), (PARAM_METALLIC, 1)):
            if channels & bit:
                sources[index] = params[..., index].astype(np.float32) / np.float32(255.0)
        sources[3] = values
        params, channels = pack_channels(sources), channels | PARAM_ALPHA
    return replace(desc, alpha=alpha, alpha_threshold=threshold, params_texture=params,
                   params_channels=channels)


def diffuse(node, inputs):
    color, tex, srgb = inputs.color(node.inputs['Color'], keep_srgb=True)
    normal_tex, normal_strength = inputs.normal_map(node.inputs['Normal'])
    uv_transform, uv_layer = inputs.shared_coords()
    return MaterialDesc(kd=color, ks=(0.0, 0.0, 0.0), ns=1.0, f0=0.0, base_color_texture=tex,
                        base_color_srgb=srgb, normal_texture=normal_tex, normal_strength=float(normal_strength),
                        uv_transform=uv_transform, uv_layer=uv_layer)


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


def transparent_mix(node, inputs):
    """A Mix Shader of a Transparent BSDF and a supported shader (the older cut-out set-up): that
    shader with alpha = its share of the mix (Fac, or 1 - Fac). None for any other mix."""
    a, _ = _linked_from(node.inputs[1])
    b, _ = _linked_from(node.inputs[2])
    is_transparent = [n is not None and n.type == 'BSDF_TRANSPARENT' for n in (a, b)]
    if is_transparent[0] == is_transparent[1]:
        return None
    transparent, other = (a, b) if is_transparent[0] else (b, a)
    if other is None or other.type not in SHADERS:
        return None
    color = transparent.inputs['Color']
    if color.is_linked or any(abs(float(c) - 1.0) > 1e-3 for c in color.default_value[:3]):
        inputs.problems.append(text('transparent_tint'))
    fac, fac_values = inputs.scalar(node.inputs['Fac'])
    desc = SHADERS[other.type](other, inputs)
    if is_transparent[0]:   # (1 - Fac) transparent + Fac other
        return with_alpha(desc, fac, fac_values, inputs)
    return with_alpha(desc, 1.0 - fac, None if fac_values is None else 1.0 - fac_values, inputs)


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
            problems.append(text('volume_only', volume.bl_label))
        return BLACK_MATERIAL, problems
    if volume is not None:
        problems.append(text('volume_beside', volume.bl_label))
    inputs = _Inputs(textures, problems)
    inputs.material = material
    if node.type == 'MIX_SHADER':
        desc = transparent_mix(node, inputs)
        if desc is not None:
            return desc, problems
    shader = SHADERS.get(node.type)
    if shader is None:
        problems.append(text('shader', node.bl_label))
        return DEFAULT_MATERIAL, problems
    return shader(node, inputs), problems


class MaterialTable:
    """Scene materials in native order; each Blender material exported once per render."""

    def __init__(self, issues, max_texture_size=DEFAULT_MAX_TEXTURE_SIZE):
        self.descs = [DEFAULT_MATERIAL]   # index 0: faces without a material
        self.names = ["(default)"]
        self._index = {}
        self._issues = issues
        self._textures = TextureCache(max_texture_size)

    DEFAULT_INDEX = 0

    def index(self, material):
        if material is None:
            return self.DEFAULT_INDEX
        key = material.name_full
        if key not in self._index:
            desc, problems = export_material(material, self._textures)
            for p in problems:
                self._issues.add("material", material.name, p)
            for name, (before, after) in self._textures.downscaled.items():
                self._issues.add("texture", name, text('texture_downscaled', *(before + after)))
            self._index[key] = len(self.descs)
            self.descs.append(desc)
            self.names.append(material.name)
        return self._index[key]

    def uv_layer(self, lut):
        """The UV layer named by the materials of scene indices ``lut`` (a UV Map node), or None
        (the active one); (name, other names) where they name several."""
        names = []
        for i in lut:
            name = self.descs[i].uv_layer if 0 <= i < len(self.descs) else None
            if name and name not in names:
                names.append(name)
        return (names[0] if names else None), names[1:]

    def slot_lut(self, obj):
        """Scene material index of each of ``obj``'s material slots (an object without slots
        renders with the default material)."""
        return [self.index(slot.material) for slot in obj.material_slots] or [self.DEFAULT_INDEX]

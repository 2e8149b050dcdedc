"""World: the scene world -> ``Scene.world_color`` (uniform background radiance) and, where the
Background's Color comes from an Environment Texture, ``Scene.environment_*`` (World image
lighting: docs/mapping.md "World")."""

from dataclasses import dataclass, field
import math

import numpy as np

from .. import compat
from .material import LUMINANCE  # Rec.709, Blender's scene-linear luminance (Cycles' gray)
from .unsupported import text

HALF_MAX = 65504.0


def _clamp(rgb):
    return tuple(min(max(c, 0.0), HALF_MAX) if math.isfinite(c) else 0.0 for c in rgb)


@dataclass
class EnvironmentDesc:
    """An Environment Texture as the renderer takes it. ``image`` is the bpy Image; its pixels
    are read by ``environment_pixels`` only when ``key`` is not the one already sent."""
    image: object
    key: tuple                          # which pixels: image, file, colour space, size, edits
    rotation: np.ndarray = field(default_factory=lambda: np.eye(3))  # world dir -> image dir
    strength: float = 1.0


@dataclass
class WorldDesc:
    color: tuple = (0.0, 0.0, 0.0)
    environment: object = None          # EnvironmentDesc or None


def _from_node(socket):
    """The node feeding ``socket`` through reroutes, or None."""
    if not socket.is_linked:
        return None
    node = socket.links[0].from_node
    while node.type == 'REROUTE' and node.inputs[0].is_linked:
        node = node.inputs[0].links[0].from_node
    return None if node.type == 'REROUTE' else node


def _euler_xyz(rx, ry, rz):
    """Blender's XYZ Euler rotation matrix: Rz @ Ry @ Rx."""
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    rot_x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    rot_y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    rot_z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return rot_z @ rot_y @ rot_x


def mapping_matrix(vector_type, location, rotation, scale, problems):
    """World direction -> lookup direction of a Mapping node (Blender's node_mapping): Point and
    Vector R (v * S) (+ L), Texture R^-1 (v - L) / S, Normal R (v / S). A direction has no place:
    a Location is ignored (reported where it would have moved the lookup)."""
    r = _euler_xyz(*rotation)
    s = np.array(scale, dtype=np.float64)
    if not np.all(np.isfinite(s)) or np.any(np.abs(s) < 1e-12):
        problems.append(text('env_mapping_scale', tuple(round(float(v), 4) for v in s)))
        s = np.ones(3)
    if vector_type in ('POINT', 'TEXTURE') and any(abs(v) > 1e-9 for v in location):
        problems.append(text('env_mapping_location'))
    if vector_type == 'TEXTURE':
        return np.diag(1.0 / s) @ r.T
    if vector_type == 'NORMAL':
        return r @ np.diag(1.0 / s)
    return r @ np.diag(s)


def _socket_value(node, name, problems):
    socket = node.inputs[name]
    if socket.is_linked:
        problems.append(text('env_mapping_node', name, socket.links[0].from_node.bl_label))
    return tuple(float(v) for v in socket.default_value)


def _environment_rotation(env_node, problems):
    """The lookup matrix of what feeds the Environment Texture's Vector: nothing (the view
    direction), a Mapping of the Generated coordinates, or else (reported) the view direction."""
    node = _from_node(env_node.inputs['Vector'])
    if node is None:
        return np.eye(3)
    matrix = np.eye(3)
    if node.type == 'MAPPING':
        matrix = mapping_matrix(node.vector_type, _socket_value(node, 'Location', problems) if 'Location' in node.inputs else (0, 0, 0),
                                _socket_value(node, 'Rotation', problems),
                                _socket_value(node, 'Scale', problems) if 'Scale' in node.inputs else (1, 1, 1),
                                problems)
        source = _from_node(node.inputs['Vector'])
        if source is None:
            problems.append(text('env_mapping_no_vector'))
            return matrix
        node_in = node.inputs['Vector'].links[0].from_socket
    else:
        source, node_in = node, env_node.inputs['Vector'].links[0].from_socket
    if source.type == 'TEX_COORD' and node_in.name == 'Generated':
        return matrix
    problems.append(text('env_vector', source.bl_label if source.type != 'TEX_COORD'
                         else 'Texture Coordinate ' + node_in.name))
    return matrix


def image_key(image):
    return (image.name_full, image.filepath, image.source, image.colorspace_settings.name,
            tuple(image.size), bool(image.is_dirty), image.packed_file is not None)


def _environment(node, strength, problems):
    """EnvironmentDesc of an Environment Texture node, or None (reported) where it cannot be used."""
    if node.image is None:
        problems.append(text('env_no_image'))
        return None
    if node.projection != 'EQUIRECTANGULAR':
        problems.append(text('env_projection', node.image.name, node.projection.replace('_', ' ').title()))
        return None
    rotation = _environment_rotation(node, problems)
    return EnvironmentDesc(image=node.image, key=image_key(node.image), rotation=rotation,
                           strength=float(strength))


def environment_pixels(desc, max_size, problems):
    """float32 [H, W, 4] linear pixels of ``desc.image`` (row 0 = bottom), downscaled to
    ``max_size`` (Max Texture Size), or None (reported) where the image has none."""
    from . import material
    image = desc.image
    try:
        pixels, _srgb, before = material.image_pixels(image, keep_srgb=False, max_size=max_size)
    except (RuntimeError, OSError, ValueError) as ex:
        problems.append(text('env_unreadable', image.name, ex))
        return None
    if pixels is None or pixels.size == 0:
        problems.append(text('env_no_pixels', image.name))
        return None
    h, w = pixels.shape[:2]
    pixels = np.ascontiguousarray(pixels, dtype=np.float32)
    # Alpha tells the renderer what part of a texel the lighting keeps (take_out_sun): all of it.
    # (Blender's Background ignores the Environment Texture's alpha.)
    if pixels.shape[2] == 4:
        pixels[..., 3] = 1.0
    if before is not None:
        problems.append(text('env_downscaled', image.name, before[0], before[1], w, h))
    if abs(w - 2 * h) > 1:
        problems.append(text('env_aspect', image.name, w, h))
    return pixels


# --- Sun from World Image (docs/gi.md "Sun from the world image") ------------------------------

SUN_MEDIAN_FACTOR = 10.0    # a texel of the sun: brighter than this x the sky's median radiance
SUN_PEAK_FRACTION = 1e-4    # ... and than this x the peak (a black sky has median 0)
SUN_MAX_HALF_ANGLE = math.radians(30.0)  # a wider region is no sun: no light


@dataclass
class SunRegion:
    """The brightest region of an environment image, taken out of its lighting (image space,
    before the Mapping and Strength)."""
    direction: np.ndarray     # unit image direction: the removed radiance's weighted mean
    irradiance: tuple         # RGB: the removed radiance integrated over solid angle (W/m^2)
    half_angle: float         # radians: sqrt(2) x the weighted RMS angle from the direction
    solid_angle: float        # sr covered by the region's texels
    texels: int


def row_solid_angles(height, width):
    """float64 [height]: the solid angle of one texel of each row (row 0 = bottom); the rows'
    bands sum to 4 pi exactly."""
    edges = np.sin(np.pi * (np.arange(height + 1) / height - 0.5))
    return (2.0 * np.pi / width) * np.diff(edges)


def _directions(rows, cols, height, width):
    """float64 [n, 3] image directions of texel centres (Blender's equirect, row 0 = bottom)."""
    elev = np.pi * ((rows + 0.5) / height - 0.5)
    phi = np.pi * (1.0 - 2.0 * (cols + 0.5) / width)
    return np.stack([np.cos(elev) * np.cos(phi), np.cos(elev) * np.sin(phi), np.sin(elev)], axis=-1)


def _clean(rgb):
    """As the renderer stores a texel: finite, >= 0, at most half float's maximum."""
    return np.clip(np.nan_to_num(rgb, nan=0.0, posinf=HALF_MAX, neginf=0.0), 0.0, HALF_MAX)


def _luminance(pixels):
    """float32 [H, W] luminance of the cleaned RGB (one channel at a time: no RGB copy)."""
    lum = np.zeros(pixels.shape[:2], np.float32)
    for c, k in enumerate(LUMINANCE):
        lum += np.float32(k) * _clean(pixels[..., c])
    return lum


def _weighted_median(lum, omega_rows, band=64):
    """The solid-angle-weighted median of ``lum`` to 1/16 octave (a log histogram, built in
    bands of rows: no sorted copy of the image)."""
    lo, per_octave, octaves = -24.0, 16, 42
    bins = np.zeros(octaves * per_octave + 1)
    for y in range(0, lum.shape[0], band):
        rows = lum[y:y + band]
        idx = np.log2(np.maximum(rows, np.float32(2.0 ** lo)))
        idx = np.clip(((idx - lo) * per_octave).astype(np.int32), 0, len(bins) - 1)
        weights = np.broadcast_to(omega_rows[y:y + band, None], rows.shape)
        bins += np.bincount(idx.ravel(), weights=weights.ravel(), minlength=len(bins))
    k = int(np.searchsorted(np.cumsum(bins), 0.5 * bins.sum()))
    return 0.0 if k == 0 else 2.0 ** (lo + (k + 0.5) / per_octave)


def _grow(mask, y0, x0, max_rows):
    """The 8-connected region of ``mask`` (bool [H, W], wrapping in u) around (y0, x0), as
    (rows, cols), grown step by step inside its bounding window; None once it spans more than
    ``max_rows`` rows (or the whole width)."""
    h, w = mask.shape
    shift = w // 2 - x0              # centre the seed's column: the window needs no wrap
    mask = np.roll(mask, shift, axis=1)
    x0 = w // 2
    region = np.zeros_like(mask)
    region[y0, x0] = True
    ylo, yhi, xlo, xhi = y0, y0, x0, x0
    for _ in range(h + w):
        a, b = max(ylo - 1, 0), min(yhi + 2, h)
        c, d = max(xlo - 1, 0), min(xhi + 2, w)
        win = region[a:b, c:d]
        grown = win.copy()
        grown[1:] |= win[:-1]
        grown[:-1] |= win[1:]
        grown[:, 1:] |= grown[:, :-1].copy()
        grown[:, :-1] |= grown[:, 1:].copy()
        grown &= mask[a:b, c:d]
        if np.array_equal(grown, win):
            rows, cols = np.nonzero(region)
            return rows, (cols - shift) % w
        region[a:b, c:d] = grown
        ys, xs = np.nonzero(grown)
        ylo, yhi, xlo, xhi = a + ys.min(), a + ys.max(), c + xs.min(), c + xs.max()
        if yhi - ylo > max_rows or (xlo == 0 and xhi == w - 1):
            return None
    return None


def take_out_sun(pixels, problems=None, name=""):
    """Finds the brightest region of an environment image and takes it out of the lighting:
    ``pixels`` (float32 [H, W, 4], row 0 = bottom) gets, in place, alpha = the fraction of each
    region texel the renderer's cones keep (1 elsewhere; the camera background shows the whole
    image). Returns the SunRegion, or None (reported in ``problems``) where the image has no
    compact bright region.

    The region: the texels 8-connected to the brightest one whose luminance exceeds
    T = max(SUN_MEDIAN_FACTOR x the solid-angle-weighted median, SUN_PEAK_FRACTION x the peak).
    What stays of it is the level around it: the solid-angle-weighted mean luminance of the ring
    of texels bordering it (all at most T), each region texel scaled down to that luminance; the
    rest, integrated over the texels' solid angles, is the light's irradiance, so the image's
    energy is the lighting's plus the light's."""
    h, w = pixels.shape[:2]
    if pixels.ndim != 3 or pixels.shape[2] != 4 or h < 2 or w < 2:
        return None
    pixels[..., 3] = 1.0
    omega_rows = row_solid_angles(h, w)
    lum = _luminance(pixels)
    y0, x0 = np.unravel_index(int(np.argmax(lum)), lum.shape)
    peak = float(lum[y0, x0])
    median = _weighted_median(lum, omega_rows)
    threshold = max(SUN_MEDIAN_FACTOR * median, SUN_PEAK_FRACTION * peak)
    found = None
    if peak > threshold and peak > 0.0:
        found = _grow(lum > threshold, int(y0), int(x0), int(math.ceil(2.0 * SUN_MAX_HALF_ANGLE / math.pi * h)) + 2)

    def none():
        if problems is not None:
            problems.append(text('env_no_sun', name, SUN_MEDIAN_FACTOR, "%.3g" % median, "%.3g" % peak))
        return None

    if found is None:
        return none()
    rows, cols = found
    region = np.zeros((h, w), bool)
    region[rows, cols] = True
    # The ring around the region: its surrounding level.
    ring = region.copy()
    ring[1:] |= region[:-1]
    ring[:-1] |= region[1:]
    ring |= np.roll(ring, 1, axis=1) | np.roll(ring, -1, axis=1)
    ring &= ~region
    ring_rows, ring_cols = np.nonzero(ring)
    ring_omega = omega_rows[ring_rows]
    level = (float(np.dot(lum[ring_rows, ring_cols].astype(np.float64), ring_omega) / ring_omega.sum())
             if len(ring_rows) else 0.0)
    del ring, region

    texel_lum = lum[rows, cols].astype(np.float64)
    keep = np.minimum(level / np.maximum(texel_lum, 1e-30), 1.0)
    omega = omega_rows[rows]
    rgb = _clean(pixels[rows, cols, :3].astype(np.float64))
    removed = (1.0 - keep) * omega
    irradiance = removed @ rgb
    weight = removed * texel_lum
    dirs = _directions(rows, cols, h, w)
    mean = weight @ dirs
    norm = float(np.linalg.norm(mean))
    if not (norm > 0.0 and math.isfinite(norm)):
        return none()
    mean /= norm
    angle = np.arccos(np.clip(dirs @ mean, -1.0, 1.0))
    half_angle = math.sqrt(2.0 * float(weight @ angle ** 2) / float(weight.sum()))
    if half_angle > SUN_MAX_HALF_ANGLE:
        return none()
    pixels[rows, cols, 3] = keep.astype(np.float32)
    return SunRegion(direction=mean, irradiance=tuple(float(v) for v in irradiance),
                     half_angle=half_angle, solid_angle=float(omega.sum()),
                     texels=len(rows))


def sun_name(world):
    """The name the world's sun light goes by in messages."""
    return "%s (Sun from World Image)" % world.name


def sun_light(sun, env, scene_bounds, name=""):
    """The LightDesc list (one distant light, or none) of a SunRegion under the environment's
    Mapping (image direction = M world direction) and Strength."""
    from . import light as light_export
    strength = max(env.strength, 0.0) if math.isfinite(env.strength) else 0.0
    try:
        world_dir = np.linalg.solve(np.asarray(env.rotation, dtype=np.float64), sun.direction)
    except np.linalg.LinAlgError:
        return []
    n = float(np.linalg.norm(world_dir))
    if not (n > 0.0 and math.isfinite(n)):
        return []
    irradiance = tuple(min(v * strength, HALF_MAX) for v in sun.irradiance)
    if not max(irradiance) > 0.0:
        return []
    # The light travels from the sun towards the scene.
    return [light_export.distant_light(-world_dir / n, irradiance, sun.half_angle, scene_bounds,
                                       cast_shadow=True, name=name)]


def export_world_lighting(world):
    """(WorldDesc, problems). No world: black. Without nodes: ``world.color``. With nodes: the
    Background node on the active World Output, Color * Strength; Color from an Environment
    Texture (equirectangular, optionally through a Mapping of the Generated coordinates) is the
    environment image; other textures are not supported and their unlinked value is used."""
    problems = []
    if world is None:
        return WorldDesc(), problems
    if not compat.uses_nodes(world):
        return WorldDesc(_clamp(tuple(world.color[:3]))), problems

    tree = world.node_tree
    out = tree.get_output_node('EEVEE') or tree.get_output_node('ALL')
    if out is None or not out.inputs['Surface'].is_linked:
        return WorldDesc(), problems
    node = _from_node(out.inputs['Surface'])
    if node is None or node.type != 'BACKGROUND':
        problems.append(text('world_shader', node.bl_label if node is not None else 'Reroute'))
        return WorldDesc(_clamp(tuple(world.color[:3]))), problems

    color_socket, strength_socket = node.inputs['Color'], node.inputs['Strength']
    if strength_socket.is_linked:
        problems.append(text('world_strength_node', strength_socket.links[0].from_node.bl_label))
    strength = float(strength_socket.default_value)
    if not math.isfinite(strength):
        strength = 0.0
    environment = None
    if color_socket.is_linked:
        source = _from_node(color_socket)
        if source is not None and source.type == 'TEX_ENVIRONMENT':
            environment = _environment(source, strength, problems)
        elif source is not None and source.type == 'TEX_SKY':
            problems.append(text('sky_texture'))
        else:
            problems.append(text('world_color_node', color_socket.links[0].from_node.bl_label))
    color = _clamp(tuple(c * strength for c in color_socket.default_value[:3]))
    return WorldDesc(color, environment), problems


def export_world(world):
    """(rgb, problems): the uniform part of ``export_world_lighting``."""
    desc, problems = export_world_lighting(world)
    return desc.color, problems


class EnvironmentSync:
    """Sends a WorldDesc's environment to native scenes, reading the image's pixels only when it
    is another image than last time (or has been edited, or Sun from World Image was turned):
    a new rotation or strength is sent alone, and a new native scene (the viewport rebuilds it
    on geometry edits) gets the pixels already read. ``sun`` is the SunRegion taken out of
    them (Sun from World Image), ``lights(bounds)`` its light under the last rotation and
    strength."""

    def __init__(self):
        self.key = None
        self.pixels = None
        self.sun = None
        self.sun_wanted = False
        self.desc = None
        self.name = ""

    def lights(self, scene_bounds):
        if self.sun is None or self.desc is None or self.desc.environment is None:
            return []
        return sun_light(self.sun, self.desc.environment, scene_bounds, self.name)

    def send(self, vscene, desc, max_size, problems, sun=False, name=""):
        env = desc.environment
        self.desc, self.name, self.sun_wanted = desc, name, bool(sun)
        if env is None:
            if vscene.environment_image is not None:
                vscene.environment_image = None
            self.key = self.pixels = self.sun = None
            return False
        key = (env.key, max_size, bool(sun))
        if key != self.key:
            self.pixels = environment_pixels(env, max_size, problems)
            self.sun = None
            if sun and self.pixels is not None:
                self.sun = take_out_sun(self.pixels, problems, env.image.name)
            self.key = key
            self._sent_to = None
        if self.pixels is None:
            if vscene.environment_image is not None:
                vscene.environment_image = None
            return False
        if getattr(self, '_sent_to', None) is not vscene or vscene.environment_image is None:
            vscene.environment_image = self.pixels
            self._sent_to = vscene
        vscene.environment_rotation = env.rotation
        vscene.environment_strength = max(env.strength, 0.0) if math.isfinite(env.strength) else 0.0
        return True

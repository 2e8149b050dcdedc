"""Lights: Blender lights -> ``vct_native.Light`` list, radiometry matched to that version's Cycles.

Every native light is one shadow frustum; Blender lights that emit into more than one frustum's
worth of directions become several (see docs/mapping.md):

  POINT  power P [W]      -> 6 x 90 deg frusta (a cube map), isotropic,   I = P / (4 pi) [W/sr]
  SPOT   power P [W]      -> 1 frustum of fov = spot size (5 when wider than SPOT_MAX_FOV),
                             I = P / (4 pi) [W/sr] * cone * dot(axis, dir) ** SPOT_PROFILE_POWER
  AREA   power P [W]      -> 5 x 90 deg frusta (hemicube in front of the light),
                             I = P / 4 [W/sr] at normal incidence, Lambertian (cosine) profile
  SUN    strength E [W/m^2] -> 1 orthographic frustum over the scene bounds, E [W/m^2]
"""

from dataclasses import dataclass, fields
import math

import numpy as np

from .. import compat
from .unsupported import text

HALF_PI = 0.5 * math.pi

# The factors of the running Blender's Cycles (compat.radiometry, measured per version):
# Cycles 3.x spot lights: spot_attenuation() scales the emission by dot(light axis, direction)
# on top of the cone, i.e. a cosine profile; 4.x dropped it.
# Area lights: Cycles' eval_fac = 0.25 / area turns power into radiance L = P / (4 A), so a
# one-sided Lambertian emitter of area A has on-axis intensity L * A = P / 4.
RADIOMETRY = compat.radiometry()
SPOT_PROFILE_POWER = RADIOMETRY.spot_profile
AREA_INTENSITY_PER_WATT = RADIOMETRY.area_per_watt
POINT_INTENSITY_PER_WATT = RADIOMETRY.point_per_watt

# A single square frustum wider than this spreads its shadow map too thin; wider spots use the
# 5-frustum hemicube of an area light instead (native fov must stay below 3.05 rad).
SPOT_MAX_FOV = math.radians(150.0)

NO_CONE = -2.0  # cone_cos < -1: no cone, the square frustum alone bounds the light


@dataclass
class LightDesc:
    """Arguments of ``vct_native.Light``."""
    position: tuple = (0.0, 0.0, 0.0)
    direction: tuple = (0.0, 0.0, -1.0)
    intensity: tuple = (0.0, 0.0, 0.0)
    fov: float = HALF_PI
    cone_cos: float = NO_CONE
    cone_smooth: float = 0.0
    profile_axis: tuple = (0.0, 0.0, -1.0)
    profile_power: float = 0.0
    radius: float = 0.0
    distant: bool = False
    ortho_extent: float = 1.0
    cast_shadow: bool = True
    frame: tuple = None  # rows x, y, z: the frame shared by the faces of one cube / hemicube light
    name: str = ""   # Blender light object, for messages; not passed to the renderer

    def kwargs(self):
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "name"}

    def to_native(self, vn):
        return vn.Light(**self.kwargs())


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    n = np.linalg.norm(v)
    return v / n if n > 0.0 else np.array((0.0, 0.0, -1.0))


def _t(v):
    return tuple(float(x) for x in v)


def light_frame(matrix):
    """(position, x axis, y axis, emission direction = -z axis) of a light's 4x4 world matrix."""
    m = np.asarray(matrix, dtype=np.float64).reshape(4, 4)
    return m[:3, 3].copy(), _unit(m[:3, 0]), _unit(m[:3, 1]), _unit(-m[:3, 2])


def _hemicube(front, x, y):
    """The five 90-degree frustum axes covering the hemisphere around ``front``."""
    return [front, x, -x, y, -y]


def _face_frame(front, x):
    """An orthonormal frame (x, y, front) with ``front`` exact and x as near the light's x axis as
    a sheared matrix allows: the hemicube's axes and the frame all its faces share (each face then
    lights the directions whose dominant frame axis is its own, no overlap or gap on the seams)."""
    x = x - np.dot(x, front) * front
    if np.linalg.norm(x) < 1e-6:  # degenerate matrix: any axis across front
        x = np.cross(front, (0.0, 0.0, 1.0) if abs(front[2]) < 0.9 else (0.0, 1.0, 0.0))
    x = _unit(x)
    y = np.cross(front, x)
    return x, y, (_t(x), _t(y), _t(front))


CUBE_AXES = [np.array(a, dtype=np.float64) for a in
             ((1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1))]


def point_lights(light, matrix, name=""):
    pos, _x, _y, _front = light_frame(matrix)
    intensity = _t(np.array(light.color[:3]) * light.energy * POINT_INTENSITY_PER_WATT)
    world = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
    return [LightDesc(position=_t(pos), direction=_t(axis), intensity=intensity, fov=HALF_PI,
                      cone_cos=NO_CONE, profile_axis=_t(axis), profile_power=0.0,
                      radius=float(light.shadow_soft_size), cast_shadow=bool(light.use_shadow),
                      frame=world, name=name)
            for axis in CUBE_AXES]


def spot_lights(light, matrix, name=""):
    pos, x, y, front = light_frame(matrix)
    intensity = _t(np.array(light.color[:3]) * light.energy * POINT_INTENSITY_PER_WATT)
    size = float(light.spot_size)
    cone_cos = math.cos(0.5 * size)
    common = dict(position=_t(pos), intensity=intensity, cone_cos=cone_cos,
                  cone_smooth=(1.0 - cone_cos) * float(light.spot_blend),
                  profile_axis=_t(front), profile_power=SPOT_PROFILE_POWER,
                  radius=float(light.shadow_soft_size), cast_shadow=bool(light.use_shadow),
                  name=name)
    if size <= SPOT_MAX_FOV:
        return [LightDesc(direction=_t(front), fov=size, **common)]
    # Spot size is at most 180 degrees, so the cone lies within the front hemisphere. Each face
    # lights only its own frustum; all five share the cone and profile around `front`.
    x, y, frame = _face_frame(front, x)
    return [LightDesc(direction=_t(axis), fov=HALF_PI, frame=frame, **common)
            for axis in _hemicube(front, x, y)]


def area_lights(light, matrix, name=""):
    pos, x, y, front = light_frame(matrix)
    m = np.asarray(matrix, dtype=np.float64).reshape(4, 4)
    intensity = _t(np.array(light.color[:3]) * light.energy * AREA_INTENSITY_PER_WATT)
    x, y, frame = _face_frame(front, x)
    return [LightDesc(position=_t(pos), direction=_t(axis), intensity=intensity, fov=HALF_PI,
                      cone_cos=NO_CONE, profile_axis=_t(front), profile_power=1.0,
                      radius=area_radius(light, m), cast_shadow=bool(light.use_shadow),
                      frame=frame, name=name)
            for axis in _hemicube(front, x, y)]


def area_radius(light, matrix):
    """Radius of the disk with the area light's area: sqrt(A / pi).

    The renderer treats a light of radius r as a Lambertian disk: E = I cos / (d^2 + r^2) on its
    axis. With the equal-area disk this is exact both far away (1/d^2) and close up (pi L, the
    limit for any planar emitter); a 2 m square at 1 m gets 0.44 of the point value, Cycles 0.43
    (docs/cycles-comparison.md), where half the side would give 0.5. Cycles scales the extent
    with the object; the intensity P/4 does not depend on it.
    """
    m = np.asarray(matrix, dtype=np.float64).reshape(4, 4)
    size_x = float(light.size) * float(np.linalg.norm(m[:3, 0]))
    size_y = float(light.size_y) if light.shape in {'RECTANGLE', 'ELLIPSE'} else float(light.size)
    size_y *= float(np.linalg.norm(m[:3, 1]))
    area = size_x * size_y
    if light.shape in {'DISK', 'ELLIPSE'}:
        area *= 0.25 * math.pi
    return math.sqrt(area / math.pi)


def distant_light(front, irradiance, half_angle, scene_bounds, cast_shadow=True, name=""):
    """A distant light (one orthographic frustum over the scene's bounding sphere) travelling
    along ``front`` with RGB ``irradiance`` [W/m^2]; ``half_angle`` (the source's angular radius)
    gives the PCSS penumbra (radius = tan(half_angle))."""
    front = _unit(front)
    if scene_bounds is None:
        centre, extent = np.zeros(3), 1.0
    else:
        lo, hi = (np.asarray(b, dtype=np.float64) for b in scene_bounds)
        centre = 0.5 * (lo + hi)
        extent = max(0.5 * float(np.linalg.norm(hi - lo)), 1e-3)  # bounding-sphere radius
    half_angle = min(max(float(half_angle), 0.0), math.radians(89.0))
    return LightDesc(position=_t(centre), direction=_t(front), intensity=_t(irradiance),
                     fov=HALF_PI, cone_cos=NO_CONE, profile_axis=_t(front), profile_power=0.0,
                     radius=math.tan(half_angle), distant=True, ortho_extent=extent,
                     cast_shadow=bool(cast_shadow), name=name)


def sun_lights(light, matrix, scene_bounds, name=""):
    _pos, _x, _y, front = light_frame(matrix)
    intensity = np.array(light.color[:3]) * light.energy
    return [distant_light(front, intensity, 0.5 * float(light.angle), scene_bounds,
                          bool(light.use_shadow), name)]


def export_light(light, matrix, scene_bounds=None, name=""):
    """``LightDesc`` list of one Blender light (``bpy.types.Light``) under a 4x4 world matrix."""
    if light.type == 'POINT':
        descs = point_lights(light, matrix, name)
    elif light.type == 'SPOT':
        descs = spot_lights(light, matrix, name)
    elif light.type == 'AREA':
        descs = area_lights(light, matrix, name)
    elif light.type == 'SUN':
        descs = sun_lights(light, matrix, scene_bounds, name)
    else:
        return []
    # A light that emits nothing needs no shadow maps.
    return [d for d in descs if max(d.intensity) > 0.0 and all(map(math.isfinite, d.intensity))]


def export_lights(depsgraph, scene_bounds, check_break=None, issues=None):
    """``LightDesc`` list of every visible light instance in ``depsgraph``.

    A light of negative power (Cycles subtracts its light) is dropped: the renderer adds light
    only. With ``issues`` it is reported."""
    descs = []
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type != 'LIGHT':
            continue
        if check_break is not None:
            check_break()
        if obj.data.energy < 0.0:
            if issues is not None:
                unit = "W/m^2" if obj.data.type == 'SUN' else "W"
                issues.add("light", obj.name, text('negative_power', obj.data.energy, unit))
            continue
        descs.extend(export_light(obj.data, np.array(inst.matrix_world, dtype=np.float64),
                                  scene_bounds, obj.name))
    return descs

"""World: the scene world -> ``Scene.world_color`` (uniform background radiance) and, where the
Background's Color comes from an Environment Texture, ``Scene.environment_*`` (World image
lighting: docs/mapping.md "World")."""

from dataclasses import dataclass, field
import math

import numpy as np

from .. import compat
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
    if before is not None:
        problems.append(text('env_downscaled', image.name, before[0], before[1], w, h))
    if abs(w - 2 * h) > 1:
        problems.append(text('env_aspect', image.name, w, h))
    return np.ascontiguousarray(pixels, dtype=np.float32)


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
    is another image than last time (or has been edited): a new rotation or strength is sent
    alone, and a new native scene (the viewport rebuilds it on geometry edits) gets the pixels
    already read."""

    def __init__(self):
        self.key = None
        self.pixels = None

    def send(self, vscene, desc, max_size, problems):
        env = desc.environment
        if env is None:
            if vscene.environment_image is not None:
                vscene.environment_image = None
            self.key = self.pixels = None
            return False
        key = (env.key, max_size)
        if key != self.key:
            self.pixels = environment_pixels(env, max_size, problems)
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

"""World: the scene world -> ``Scene.world_color`` (uniform background radiance)."""

import math

from .. import compat

HALF_MAX = 65504.0


def _clamp(rgb):
    return tuple(min(max(c, 0.0), HALF_MAX) if math.isfinite(c) else 0.0 for c in rgb)


def export_world(world):
    """(rgb, problems). No world: black. Without nodes: ``world.color``. With nodes: the
    Background node on the active World Output, Color * Strength; a texture on either socket
    is not supported and its unlinked value is used instead."""
    problems = []
    if world is None:
        return (0.0, 0.0, 0.0), problems
    if not compat.uses_nodes(world):
        return _clamp(tuple(world.color[:3])), problems

    tree = world.node_tree
    out = tree.get_output_node('EEVEE') or tree.get_output_node('ALL')
    if out is None or not out.inputs['Surface'].is_linked:
        return (0.0, 0.0, 0.0), problems
    node = out.inputs['Surface'].links[0].from_node
    while node.type == 'REROUTE' and node.inputs[0].is_linked:
        node = node.inputs[0].links[0].from_node
    if node.type != 'BACKGROUND':
        problems.append("'%s' world shader not supported: world colour used" % node.bl_label)
        return _clamp(tuple(world.color[:3])), problems

    color_socket, strength_socket = node.inputs['Color'], node.inputs['Strength']
    for socket in (color_socket, strength_socket):
        if socket.is_linked:
            problems.append("world %s: '%s' node ignored" % (
                socket.name, socket.links[0].from_node.bl_label))
    strength = float(strength_socket.default_value)
    return _clamp(tuple(c * strength for c in color_socket.default_value[:3])), problems

"""Textured material inputs against Cycles (issue 11 item 3): a packed roughness/metallic texture,
an alpha-clipped card and a Mapping node, on a ground plane under a sun and a uniform sky.

  images       generated here with numpy and packed into the .blend (8-bit, Non-Color):
               orm   64 x 32: R 1 (unused occlusion), G roughness, B metallic: left half
                     roughness 0.35 / metallic 1, right half roughness 0.8 / metallic 0
               mask  32 x 32: alpha 1 except a centred square hole of half the side (alpha 0)
  world        uniform colour 0.25 (Strength 1)
  sun          strength 3 W/m^2, angle 1 deg, from azimuth 60 deg (behind the card, to the
               right), elevation 45 deg
  ground       z = 0, 8 m x 8 m, grey 0.8 (Principled, Specular 0, Roughness 0.5)
  slab         2.4 m x 1.2 m x 0.1 m box on the ground at y = -0.9; Principled Base Color
               (0.9, 0.6, 0.3), Specular 0.5; its orm texture through Separate Color: Green ->
               Roughness, Blue -> Metallic; the texture reads the UV layer 'orm' through a UV Map
               node (the mesh's active layer, 'UVMap', holds zeros: ignoring the node would give
               the slab one texel)
  card         1.6 m x 1.2 m vertical quad in the plane y = 0.6, from z = 0.05 to 1.25;
               Principled Base Color (0.7, 0.15, 0.1), Specular 0, Roughness 0.5; Alpha = the
               mask's Alpha through Mapping (Point, Scale (2, 1, 1): two holes across), Blend Mode
               Alpha Clip (threshold 0.5; Cycles honours the alpha whatever the mode)
  camera       perspective at (0.8, -6.5, 3.2) aimed at (0, 0, 0.4), 35 mm lens, 36 mm sensor
"""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (DEG, add_camera, add_light, black_world, clear_scene, finish,  # noqa: E402
                     look_at_rotation, mesh_object, orient_faces, parse_args, principled)


def packed_image(name, pixels):
    """An 8-bit Non-Color image of float pixels [H, W, 4] (row 0 = bottom), packed (PNG)."""
    h, w = pixels.shape[:2]
    img = bpy.data.images.new(name, w, h, alpha=True)
    img.colorspace_settings.name = 'Non-Color'
    img.alpha_mode = 'STRAIGHT'
    img.pixels.foreach_set(np.ascontiguousarray(pixels, dtype=np.float32).ravel())
    img.pack()
    return img


def orm_pixels():
    px = np.ones((32, 64, 4), np.float32)
    px[:, :32, 1], px[:, :32, 2] = 0.35, 1.0
    px[:, 32:, 1], px[:, 32:, 2] = 0.8, 0.0
    return px


def mask_pixels():
    px = np.ones((32, 32, 4), np.float32)
    px[8:24, 8:24, 3] = 0.0
    return px


def set_uvs(obj, name, uv_of_vertex):
    """A UV layer ``name`` with each loop's UV from its vertex position."""
    me = obj.data
    layer = me.uv_layers.get(name) or me.uv_layers.new(name=name)
    for loop in me.loops:
        layer.data[loop.index].uv = uv_of_vertex(me.vertices[loop.vertex_index].co)
    return layer


args = parse_args(__doc__)
scene = clear_scene()
black_world(scene, color=(0.25, 0.25, 0.25))
add_light(scene, 'Sun', 'SUN', (0.0, 0.0, 5.0),
          rotation=look_at_rotation((math.cos(60 * DEG), math.sin(60 * DEG), 1.0), (0.0, 0.0, 0.0)),
          energy=3.0, angle=1.0 * DEG)

ground = mesh_object('ground', [(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], [(0, 1, 2, 3)],
                     principled('grey_0.8', (0.8, 0.8, 0.8)))

# the slab
x0, x1, y0, y1, z1 = -1.2, 1.2, -1.5, -0.3, 0.1
v = [(x, y, z) for z in (0.0, z1) for y in (y0, y1) for x in (x0, x1)]
faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
faces = orient_faces(v, faces, (0.0, -0.9, 0.05), outward=True)
slab_mat = principled('orm_slab', (0.9, 0.6, 0.3), specular=0.5)
slab = mesh_object('slab', v, faces, slab_mat)
slab.data.uv_layers.new(name='UVMap')   # the active layer: all zeros
set_uvs(slab, 'orm', lambda co: ((co.x - x0) / (x1 - x0), (co.y - y0) / (y1 - y0)))
slab.data.uv_layers.active_index = 0
nodes, links = slab_mat.node_tree.nodes, slab_mat.node_tree.links
bsdf = nodes['Principled BSDF']
tex = nodes.new('ShaderNodeTexImage')
tex.image = packed_image('orm', orm_pixels())
uvmap = nodes.new('ShaderNodeUVMap')
uvmap.uv_map = 'orm'
links.new(uvmap.outputs['UV'], tex.inputs['Vector'])
sep = nodes.new('ShaderNodeSeparateColor')
links.new(tex.outputs['Color'], sep.inputs['Color'])
links.new(sep.outputs['Green'], bsdf.inputs['Roughness'])
links.new(sep.outputs['Blue'], bsdf.inputs['Metallic'])

# the card
card_mat = principled('alpha_card', (0.7, 0.15, 0.1))
card_mat.blend_method = 'CLIP'
card_mat.alpha_threshold = 0.5
if hasattr(card_mat, 'shadow_method'):
    card_mat.shadow_method = 'CLIP'
card = mesh_object('card', [(-0.8, 0.6, 0.05), (0.8, 0.6, 0.05), (0.8, 0.6, 1.25), (-0.8, 0.6, 1.25)],
                   [(0, 1, 2, 3)], card_mat)
card.data.uv_layers.new(name='UVMap')
set_uvs(card, 'UVMap', lambda co: ((co.x + 0.8) / 1.6, (co.z - 0.05) / 1.2))
nodes, links = card_mat.node_tree.nodes, card_mat.node_tree.links
bsdf = nodes['Principled BSDF']
tex = nodes.new('ShaderNodeTexImage')
tex.image = packed_image('mask', mask_pixels())
mapping = nodes.new('ShaderNodeMapping')
mapping.vector_type = 'POINT'
mapping.inputs['Scale'].default_value = (2.0, 1.0, 1.0)
coords = nodes.new('ShaderNodeTexCoord')
links.new(coords.outputs['UV'], mapping.inputs['Vector'])
links.new(mapping.outputs['Vector'], tex.inputs['Vector'])
links.new(tex.outputs['Alpha'], bsdf.inputs['Alpha'])

cam_loc = (0.8, -6.5, 3.2)
add_camera(scene, cam_loc, look_at_rotation(cam_loc, (0.0, 0.0, 0.4)), lens=35.0, sensor=36.0)
finish(scene, args.out, (640, 360))

"""Material test scene: a row of objects on a floor, each exercising one material feature.

Left to right (x = -5.25 ... 5.25, every object centred at y = 0, radius/half size 0.6 m):
  metal        sphere  Principled Metallic 1, gold base (1.0, 0.77, 0.34), Roughness 0.25
  rough        sphere  Principled red (0.8, 0.1, 0.1), Specular 0.5, Roughness 0.9
  glossy       sphere  Principled blue (0.1, 0.2, 0.8), Specular 0.5, Roughness 0.1
  emissive     sphere  Principled dark base, Emission (1.0, 0.6, 0.2) x Emission Strength 4
  textured     cube    Principled Base Color <- Image Texture "checker_tex" (generated in this
                       script: 256 x 256, 8 x 8 checker of two colours, packed in the .blend)
  normal_map   cube    Principled Normal <- Normal Map node (tangent space, strength 1) <- Image
                       Texture "bumps_normal" (Non-Color; generated: normals of a sine-bump height
                       field, 256 x 256, packed)
  nodeless     cube    a material with use_nodes = False (diffuse_color (0.2, 0.8, 0.3))
  glass        sphere  Glass BSDF (not supported by VCT: the add-on should fall back and warn)
Floor: 14 m x 6 m, grey 0.5 Principled.  Lights: one spot (above, front), one weak sun.
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (DEG, add_camera, add_light, black_world, clear_scene, finish,  # noqa: E402
                     look_at_rotation, mesh_object, parse_args, principled)
import bpy  # noqa: E402

TEX = 256


def checker_image():
    img = bpy.data.images.new('checker_tex', TEX, TEX, alpha=True, float_buffer=False)
    img.colorspace_settings.name = 'sRGB'
    px = []
    a, b = (0.9, 0.85, 0.2, 1.0), (0.1, 0.3, 0.7, 1.0)
    n = TEX // 8
    for j in range(TEX):
        for i in range(TEX):
            px.extend(a if ((i // n) + (j // n)) % 2 == 0 else b)
    img.pixels.foreach_set(px)
    img.update()
    img.pack()
    return img


def bump_normal_image():
    """Tangent-space normal map (OpenGL convention: +Y up in texture space) of the height field
    h(u, v) = A sin(2 pi k u) sin(2 pi k v), encoded 0..1 in RGB."""
    img = bpy.data.images.new('bumps_normal', TEX, TEX, alpha=True, float_buffer=False)
    img.colorspace_settings.name = 'Non-Color'
    k, amp = 4.0, 0.02          # 4 bumps across, amplitude relative to the texture's width
    w = 2.0 * math.pi * k
    px = []
    for j in range(TEX):
        v = (j + 0.5) / TEX
        for i in range(TEX):
            u = (i + 0.5) / TEX
            dhdu = amp * w * math.cos(w * u) * math.sin(w * v)
            dhdv = amp * w * math.sin(w * u) * math.cos(w * v)
            nx, ny, nz = -dhdu, -dhdv, 1.0
            inv = 1.0 / math.sqrt(nx * nx + ny * ny + nz * nz)
            px.extend((0.5 + 0.5 * nx * inv, 0.5 + 0.5 * ny * inv, 0.5 + 0.5 * nz * inv, 1.0))
    img.pixels.foreach_set(px)
    img.update()
    img.pack()
    return img


def textured_material(img):
    mat = principled('textured', (1, 1, 1), roughness=0.6, specular=0.3)
    nt = mat.node_tree
    tex = nt.nodes.new('ShaderNodeTexImage')
    tex.image = img
    tex.location = (-400, 300)
    nt.links.new(tex.outputs['Color'], nt.nodes['Principled BSDF'].inputs['Base Color'])
    return mat


def normal_map_material(img):
    mat = principled('normal_map', (0.75, 0.75, 0.75), roughness=0.35, specular=0.5)
    nt = mat.node_tree
    tex = nt.nodes.new('ShaderNodeTexImage')
    tex.image = img
    tex.interpolation = 'Linear'
    tex.location = (-600, -200)
    nm = nt.nodes.new('ShaderNodeNormalMap')
    nm.space = 'TANGENT'
    nm.inputs['Strength'].default_value = 1.0
    nm.location = (-300, -200)
    nt.links.new(tex.outputs['Color'], nm.inputs['Color'])
    nt.links.new(nm.outputs['Normal'], nt.nodes['Principled BSDF'].inputs['Normal'])
    return mat


def nodeless_material():
    mat = bpy.data.materials.new('nodeless')
    mat.use_nodes = False
    mat.diffuse_color = (0.2, 0.8, 0.3, 1.0)
    mat.roughness = 0.5
    mat.metallic = 0.0
    return mat


def glass_material():
    mat = bpy.data.materials.new('glass_unsupported')
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.remove(nt.nodes['Principled BSDF'])
    glass = nt.nodes.new('ShaderNodeBsdfGlass')
    glass.inputs['Color'].default_value = (0.9, 1.0, 0.95, 1.0)
    glass.inputs['Roughness'].default_value = 0.05
    glass.inputs['IOR'].default_value = 1.45
    nt.links.new(glass.outputs['BSDF'], nt.nodes['Material Output'].inputs['Surface'])
    mat.diffuse_color = (0.9, 1.0, 0.95, 1.0)
    return mat


def sphere(name, x, mat):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=0.6,
                                         location=(x, 0.0, 0.6))
    ob = bpy.context.active_object
    ob.name = name
    ob.data.name = name
    bpy.ops.object.shade_smooth()
    ob.data.materials.append(mat)
    return ob


def cube(name, x, mat):
    bpy.ops.mesh.primitive_cube_add(size=1.2, location=(x, 0.0, 0.6))
    ob = bpy.context.active_object
    ob.name = name
    ob.data.name = name
    ob.rotation_euler = (0.0, 0.0, 30.0 * DEG)
    ob.data.materials.append(mat)
    return ob


args = parse_args(__doc__)
scene = clear_scene()
mesh_object('floor', [(-7, -3, 0), (7, -3, 0), (7, 3, 0), (-7, 3, 0)], [(0, 1, 2, 3)],
            principled('floor_grey', (0.5, 0.5, 0.5), roughness=0.7, specular=0.3))
xs = [-5.25 + 1.5 * i for i in range(8)]
sphere('metal', xs[0], principled('metal_gold', (1.0, 0.77, 0.34), roughness=0.25, specular=0.5,
                                  metallic=1.0))
sphere('rough', xs[1], principled('rough_red', (0.8, 0.1, 0.1), roughness=0.9, specular=0.5))
sphere('glossy', xs[2], principled('glossy_blue', (0.1, 0.2, 0.8), roughness=0.1, specular=0.5))
sphere('emissive', xs[3], principled('emissive_orange', (0.05, 0.05, 0.05), roughness=0.5,
                                     specular=0.5, emission=(1.0, 0.6, 0.2), emission_strength=4.0))
cube('textured', xs[4], textured_material(checker_image()))
cube('normal_map', xs[5], normal_map_material(bump_normal_image()))
cube('nodeless', xs[6], nodeless_material())
sphere('glass', xs[7], glass_material())

spot_loc = (0.0, -4.0, 6.0)
add_light(scene, 'spot', 'SPOT', spot_loc, look_at_rotation(spot_loc, (0.0, 0.0, 0.5)),
          energy=2000.0, radius=0.15, spot_size=100.0 * DEG, spot_blend=0.2)
add_light(scene, 'sun', 'SUN', (0.0, 0.0, 8.0), look_at_rotation((-1.0, -1.5, 3.0), (0, 0, 0)),
          energy=1.0, radius=0.0, angle=2.0 * DEG)
cam_loc = (0.0, -13.5, 3.6)
add_camera(scene, cam_loc, look_at_rotation(cam_loc, (0.0, 0.0, 0.5)), lens=35.0, sensor=36.0)
black_world(scene)
finish(scene, args.out, (640, 360))

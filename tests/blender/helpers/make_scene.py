"""Build a test scene from the factory startup file and save it (run inside Blender).

    blender -b --factory-startup --python make_scene.py -- KIND OUT.blend

KIND: showcase          cube, plane, point/spot/area/sun lights, coloured materials, 320 x 180
      nan_vertex        the default cube with one vertex at NaN
      unsupported       two objects sharing a Glass BSDF material, one with a Mix Shader
      no_camera         the default scene without its camera
"""

import math
import sys

import bpy


def small(scene, pct=100):
    scene.render.resolution_x, scene.render.resolution_y = 320, 180
    scene.render.resolution_percentage = pct


def principled(name, color, **inputs):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = color
    for key, value in inputs.items():
        bsdf.inputs[key].default_value = value
    return mat


def light(scene, kind, name, energy, location, rotation=(0, 0, 0), **props):
    data = bpy.data.lights.new(name, kind)
    data.energy = energy
    for key, value in props.items():
        setattr(data, key, value)
    obj = bpy.data.objects.new(name, data)
    scene.collection.objects.link(obj)
    obj.location = location
    obj.rotation_euler = rotation
    return obj


def shader_material(name, idname):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    tree = mat.node_tree
    tree.nodes.remove(tree.nodes["Principled BSDF"])
    node = tree.nodes.new(idname)
    tree.links.new(node.outputs[0], tree.nodes["Material Output"].inputs["Surface"])
    return mat


def showcase(scene):
    small(scene)
    cube = bpy.data.objects["Cube"]
    cube.data.materials[0] = principled("Orange", (0.8, 0.3, 0.05, 1.0), Roughness=0.3)
    bpy.ops.mesh.primitive_plane_add(size=10, location=(0, 0, -1))
    plane = bpy.context.active_object
    plane.data.materials.append(principled("Floor", (0.5, 0.5, 0.5, 1.0), Roughness=0.8))
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(2.0, -1.0, -0.5))
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.data.materials.append(
        principled("Gold", (1.0, 0.8, 0.3, 1.0), Metallic=1.0, Roughness=0.2))
    light(scene, 'SUN', "Sun", 2.0, (0, 0, 5), (math.radians(40), 0, math.radians(30)),
          angle=math.radians(3))
    light(scene, 'SPOT', "Spot", 300.0, (-3, -3, 3), (math.radians(50), 0, math.radians(-45)),
          spot_size=math.radians(50), spot_blend=0.3, color=(0.3, 0.5, 1.0))
    light(scene, 'AREA', "Area", 100.0, (3, 2, 3), (math.radians(-30), math.radians(30), 0),
          size=1.0)


def nan_vertex(scene):
    small(scene)
    bpy.data.objects["Cube"].data.vertices[0].co = (float("nan"), 0.0, 0.0)


def unsupported(scene):
    small(scene)
    glass = shader_material("Glass", "ShaderNodeBsdfGlass")
    cube = bpy.data.objects["Cube"]
    cube.data.materials[0] = glass
    bpy.ops.mesh.primitive_cube_add(location=(3, 0, 0))
    other = bpy.context.active_object
    other.data.materials.append(glass)
    other.data.materials.append(shader_material("Mixed", "ShaderNodeMixShader"))
    other.data.polygons[0].material_index = 1


def no_camera(scene):
    small(scene)
    bpy.data.objects.remove(bpy.data.objects["Camera"])


def mesh_camera(scene):
    """The cube itself is the scene camera (Blender allows any object). It is hidden from the
    render: visible, it would enclose the view, and the image would be its unlit inside (black in
    Cycles; in VCT the sky through its one-sided walls, about the world's 0.05)."""
    small(scene)
    cube = bpy.data.objects["Cube"]
    cube.location = (0.0, -6.0, 1.0)
    cube.rotation_euler = (1.4, 0.0, 0.0)
    cube.hide_render = True
    bpy.ops.mesh.primitive_plane_add(size=4.0, location=(0.0, 0.0, 0.0))
    scene.camera = cube


def empty_camera(scene):
    small(scene)
    empty = bpy.data.objects.new("Viewpoint", None)
    scene.collection.objects.link(empty)
    empty.matrix_world = bpy.data.objects["Camera"].matrix_world.copy()
    scene.camera = empty


def zero_scale_camera(scene):
    small(scene)
    bpy.data.objects["Camera"].scale = (0.0, 0.0, 0.0)


def unsupported_features(scene):
    """Motion blur, a holdout object and a light of negative power."""
    small(scene, 10)
    scene.render.use_motion_blur = True
    bpy.data.objects["Cube"].is_holdout = True
    light(scene, 'POINT', "Darkness", -50.0, (2, 2, 2))


KINDS = {"showcase": showcase, "unsupported_features": unsupported_features, "nan_vertex": nan_vertex, "unsupported": unsupported,
         "no_camera": no_camera, "mesh_camera": mesh_camera, "empty_camera": empty_camera,
         "zero_scale_camera": zero_scale_camera}

kind, out = sys.argv[sys.argv.index("--") + 1:][:2]
bpy.ops.wm.read_homefile(use_factory_startup=True)
scene = bpy.context.scene
scene.render.engine = 'VCT'
KINDS[kind](scene)
bpy.ops.wm.save_as_mainfile(filepath=out)
print("VCT_SCENE_SAVED " + out)

"""Fixtures for export tests that run inside Blender (see ../test_export.py).

Each test starts from a fresh factory file; the VCT add-on is enabled by bin/vct-blender.
"""

import math

import bpy
import numpy as np
import pytest


@pytest.fixture
def empty_scene():
    bpy.ops.wm.read_homefile(use_factory_startup=True, use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    return scene


@pytest.fixture
def default_scene():
    """Blender's default cube scene: Cube (material 'Material'), Light (point, 1000 W), Camera."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    return scene


def depsgraph():
    dg = bpy.context.evaluated_depsgraph_get()
    dg.update()
    return dg


def link(scene, obj):
    scene.collection.objects.link(obj)
    return obj


def add_light(scene, light_type, name="Light", energy=10.0, color=(1.0, 1.0, 1.0),
              location=(0.0, 0.0, 0.0), rotation=(0.0, 0.0, 0.0), scale=(1.0, 1.0, 1.0), **props):
    data = bpy.data.lights.new(name, light_type)
    data.energy = energy
    data.color = color
    for key, value in props.items():
        setattr(data, key, value)
    obj = link(scene, bpy.data.objects.new(name, data))
    obj.location = location
    obj.rotation_euler = rotation
    obj.scale = scale
    return obj


def add_cube(scene, name="Cube", location=(0.0, 0.0, 0.0), size=2.0):
    bpy.ops.mesh.primitive_cube_add(size=size, location=location)
    obj = bpy.context.active_object
    obj.name = name
    return obj


# Principled inputs renamed in Blender 4.0 (at the default IOR 1.5 the same F0 per unit).
RENAMED_4 = {"Specular": "Specular IOR Level", "Emission": "Emission Color"}


def principled_input(node, key):
    """``node.inputs[key]`` with ``key`` a Blender 3.x name, renamed where this Blender has."""
    if bpy.app.version >= (4, 0, 0):
        key = RENAMED_4.get(key, key)
    return node.inputs[key]


def principled_material(name="Mat", **inputs):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    node = mat.node_tree.nodes["Principled BSDF"]
    for key, value in inputs.items():
        principled_input(node, key).default_value = value
    return mat, node


def shader_material(name, shader_idname):
    """A material whose output is fed by a new node of type ``shader_idname``."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    tree = mat.node_tree
    for node in list(tree.nodes):
        if node.type != 'OUTPUT_MATERIAL':
            tree.nodes.remove(node)
    out = tree.nodes["Material Output"]
    node = tree.nodes.new(shader_idname)
    tree.links.new(node.outputs[0], out.inputs["Surface"])
    return mat, node


def image(name, width, height, rgba, float_buffer=False, colorspace=None):
    img = bpy.data.images.new(name, width, height, alpha=True, float_buffer=float_buffer)
    if colorspace:
        img.colorspace_settings.name = colorspace
    px = np.empty((height, width, 4), dtype=np.float32)
    px[:] = rgba
    img.pixels.foreach_set(px.ravel())
    return img


def image_node(mat, img, to_socket):
    tree = mat.node_tree
    tex = tree.nodes.new("ShaderNodeTexImage")
    tex.image = img
    tree.links.new(tex.outputs["Color"], to_socket)
    return tex


def rad(deg):
    return math.radians(deg)


@pytest.fixture
def vn():
    """The native module; skipped only when it has not been built."""
    from vct import _native
    if _native.find() is None:
        pytest.skip("vct_native is not built (searched: %s)" % ", ".join(
            p for _label, p in _native.search_dirs()))
    return _native.load()

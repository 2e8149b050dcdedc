"""Helpers shared by the scene scripts in blender_scenes/ (run inside Blender).

Every scene script is run as
    blender -b --factory-startup --python blender_scenes/NAME.py -- --out PATH.blend
and builds its scene from nothing, deterministically (no randomness without a fixed seed).
Units: metres, Blender's Z-up world.
"""
import argparse
import math
import os
import sys

import bpy


def parse_args(description, extra=None):
    argv = sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else []
    p = argparse.ArgumentParser(prog=os.path.basename(sys.argv[0]) if sys.argv else 'scene',
                                description=description)
    p.add_argument('--out', required=True, help='path of the .blend to write')
    if extra:
        extra(p)
    return p.parse_args(argv)


def clear_scene():
    """Remove every object and orphan data block of the startup file; keep add-ons registered
    (read_factory_settings would re-initialise preferences and add-ons)."""
    scene = bpy.context.scene
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob, do_unlink=True)
    for coll in (bpy.data.meshes, bpy.data.materials, bpy.data.lights, bpy.data.cameras,
                 bpy.data.images, bpy.data.textures, bpy.data.node_groups, bpy.data.curves):
        for block in list(coll):
            coll.remove(block)
    for c in list(scene.collection.children):
        scene.collection.children.unlink(c)
        bpy.data.collections.remove(c)
    scene.frame_start = scene.frame_end = scene.frame_current = 1
    return scene


def black_world(scene, color=(0.0, 0.0, 0.0), strength=1.0):
    """World with a uniform colour (black by default: the cross-check compares direct light of
    the scene's lights only).  Both the node tree (Cycles) and world.color are set."""
    world = scene.world or bpy.data.worlds.new('World')
    scene.world = world
    world.color = color
    world.use_nodes = True
    bg = world.node_tree.nodes.get('Background')
    if bg is None:
        bg = world.node_tree.nodes.new('ShaderNodeBackground')
        out = world.node_tree.nodes.get('World Output') or world.node_tree.nodes.new('ShaderNodeOutputWorld')
        world.node_tree.links.new(bg.outputs[0], out.inputs['Surface'])
    bg.inputs['Color'].default_value = (color[0], color[1], color[2], 1.0)
    bg.inputs['Strength'].default_value = strength
    return world


def principled_input(bsdf, name):
    """A Principled BSDF input by its Blender 3.x name ('Specular', 'Emission'), renamed in 4.0
    ('Specular IOR Level', 'Emission Color'; at the default IOR 1.5 the same F0)."""
    new = {'Specular': 'Specular IOR Level', 'Emission': 'Emission Color'}.get(name)
    return bsdf.inputs[new] if new and new in bsdf.inputs else bsdf.inputs[name]


def principled(name, base_color, roughness=0.5, specular=0.0, metallic=0.0,
               emission=None, emission_strength=1.0):
    """A Principled BSDF material.  Defaults are a matte, pure-diffuse surface: Specular 0 (no
    glossy lobe) and Roughness 0.5, with which Cycles' principled diffuse is within ~1.5 % of
    Lambert for light incidence <= 65 deg at normal view (measured, docs/cycles-comparison.md)."""
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes['Principled BSDF']
    bsdf.inputs['Base Color'].default_value = (base_color[0], base_color[1], base_color[2], 1.0)
    bsdf.inputs['Roughness'].default_value = roughness
    principled_input(bsdf, 'Specular').default_value = specular
    bsdf.inputs['Metallic'].default_value = metallic
    if emission is not None:
        principled_input(bsdf, 'Emission').default_value = (emission[0], emission[1], emission[2], 1.0)
        bsdf.inputs['Emission Strength'].default_value = emission_strength
    mat.diffuse_color = (base_color[0], base_color[1], base_color[2], 1.0)  # viewport colour
    return mat


def mesh_object(name, verts, faces, material=None, collection=None):
    me = bpy.data.meshes.new(name)
    me.from_pydata([tuple(v) for v in verts], [], [tuple(f) for f in faces])
    me.validate(clean_customdata=False)
    me.update()
    ob = bpy.data.objects.new(name, me)
    (collection or bpy.context.scene.collection).objects.link(ob)
    if material is not None:
        me.materials.append(material)
    return ob


def orient_faces(verts, faces, reference, outward):
    """Flip the winding of each face so that its normal points away from (outward=True) or
    towards (outward=False) the reference point."""
    out = []
    for f in faces:
        p = [verts[i] for i in f]
        # Newell normal
        nx = ny = nz = 0.0
        for a, b in zip(p, p[1:] + p[:1]):
            nx += (a[1] - b[1]) * (a[2] + b[2])
            ny += (a[2] - b[2]) * (a[0] + b[0])
            nz += (a[0] - b[0]) * (a[1] + b[1])
        c = [sum(q[k] for q in p) / len(p) for k in range(3)]
        d = [c[k] - reference[k] for k in range(3)]
        dot = nx * d[0] + ny * d[1] + nz * d[2]
        if (dot < 0) == outward:
            f = tuple(reversed(f))
        out.append(tuple(f))
    return out


def add_camera(scene, location, rotation, lens=35.0, sensor=25.0, ortho_scale=None, clip=(0.05, 100.0)):
    cam = bpy.data.cameras.new('Camera')
    cam.sensor_fit = 'AUTO'
    cam.sensor_width = sensor
    cam.sensor_height = sensor
    cam.lens = lens
    cam.clip_start, cam.clip_end = clip
    if ortho_scale is not None:
        cam.type = 'ORTHO'
        cam.ortho_scale = ortho_scale
    ob = bpy.data.objects.new('Camera', cam)
    ob.location = location
    ob.rotation_euler = rotation
    scene.collection.objects.link(ob)
    scene.camera = ob
    return ob


def add_light(scene, name, ltype, location, rotation=(0.0, 0.0, 0.0), energy=10.0,
              color=(1.0, 1.0, 1.0), radius=0.0, **props):
    data = bpy.data.lights.new(name, ltype)
    data.energy = energy
    data.color = color
    data.shadow_soft_size = radius
    data.use_shadow = True
    for k, v in props.items():
        setattr(data, k, v)
    ob = bpy.data.objects.new(name, data)
    ob.location = location
    ob.rotation_euler = rotation
    scene.collection.objects.link(ob)
    return ob


def look_at_rotation(location, target, roll=0.0):
    """Euler rotation that points an object's -Z axis (cameras, lights) at target, +Y up."""
    from mathutils import Vector
    d = Vector(target) - Vector(location)
    q = d.to_track_quat('-Z', 'Y')
    e = q.to_euler()
    if roll:
        e.rotate_axis('Z', roll)
    return e


def engine_items():
    return [e.identifier for e in bpy.types.RenderSettings.bl_rna.properties['engine'].enum_items]


def finish(scene, out, resolution=(640, 360)):
    """Resolution, engine (VCT if that engine is registered, else Blender's default), save."""
    scene.render.resolution_x, scene.render.resolution_y = resolution
    scene.render.resolution_percentage = 100
    if 'VCT' in engine_items():
        scene.render.engine = 'VCT'
    scene.view_settings.view_transform = 'Standard'
    out = os.path.abspath(out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=out, check_existing=False, compress=False)
    tris = triangle_count(scene)
    print('SCENE_SAVED %s triangles=%d objects=%d lights=%d' % (
        out, tris, len(scene.objects), sum(1 for o in scene.objects if o.type == 'LIGHT')))
    return tris


def triangle_count(scene):
    """Triangles after modifiers (evaluated depsgraph)."""
    dg = bpy.context.evaluated_depsgraph_get()
    total = 0
    for ob in scene.objects:
        if ob.type != 'MESH':
            continue
        ev = ob.evaluated_get(dg)
        me = ev.to_mesh()
        me.calc_loop_triangles()
        total += len(me.loop_triangles)
        ev.to_mesh_clear()
    return total


DEG = math.pi / 180.0

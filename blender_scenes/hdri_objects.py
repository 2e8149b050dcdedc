"""A cube and a sphere on a ground plane lit only by an HDR environment image (no lamps): the
World image lighting cross-check (issue 11 item 1).

  environment  256 x 128 equirect, generated here with numpy and written as Radiance .hdr (then
               packed into the .blend; Blender reads .hdr as linear): a blue sky gradient (horizon (0.55, 0.62, 0.75) to zenith
               (0.16, 0.3, 0.65)), a brown ground below the horizon (0.12, 0.09, 0.06), and a warm
               disc of angular radius 10 deg, radiance (14, 11, 7.5), at image azimuth 150 deg,
               elevation 40 deg
  world        Texture Coordinate (Generated) -> Mapping (Point, rotation z 30 deg) -> Environment
               Texture (equirectangular) -> Background (Strength 1.5): the disc lights the scene
               from world azimuth 120 deg (image azimuth minus the mapping's 30 deg)
  plane        z = 0, 8 m x 8 m, grey 0.8 (Principled, Specular 0, Roughness 0.5)
  cube         1 m, centred at (0.9, 0.6, 0.5), grey 0.7, rotated 20 deg about z
  sphere       radius 0.5 m at (-0.9, -0.5, 0.5), 32 x 16 UV sphere, smooth, reddish (0.7, 0.35, 0.3)
  camera       perspective at (5, -6, 2.6) aimed at (0, 0, 0.6), 30 mm lens on a 36 mm sensor
"""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (DEG, add_camera, clear_scene, finish, look_at_rotation,  # noqa: E402
                     mesh_object, orient_faces, parse_args, principled)

WIDTH, HEIGHT = 256, 128
DISC_AZIMUTH, DISC_ELEVATION, DISC_RADIUS = 150.0 * DEG, 40.0 * DEG, 10.0 * DEG
DISC_RADIANCE = (14.0, 11.0, 7.5)
MAPPING_Z = 30.0 * DEG
STRENGTH = 1.5


def environment_pixels():
    """[H, W, 4] float32, row 0 = bottom, in Blender's equirect convention: column u looks along
    azimuth phi = pi (1 - 2u) (u = 0.5: +X, u = 0.25: +Y), row v at elevation pi (v - 1/2)."""
    u = (np.arange(WIDTH) + 0.5) / WIDTH
    v = (np.arange(HEIGHT) + 0.5) / HEIGHT
    phi = math.pi * (1.0 - 2.0 * u)[None, :]
    elev = (math.pi * (v - 0.5))[:, None]
    d = np.stack(np.broadcast_arrays(np.cos(elev) * np.cos(phi), np.cos(elev) * np.sin(phi),
                                     np.sin(elev)), axis=-1)
    t = np.clip(np.sin(elev), 0.0, 1.0)[..., None] ** 0.6
    horizon, zenith = np.array([0.55, 0.62, 0.75]), np.array([0.16, 0.3, 0.65])
    sky = horizon * (1.0 - t) + zenith * t
    ground = np.array([0.12, 0.09, 0.06])
    rgb = np.where((elev >= 0.0)[..., None], sky, ground) * np.ones_like(d)
    s = np.array([math.cos(DISC_ELEVATION) * math.cos(DISC_AZIMUTH),
                  math.cos(DISC_ELEVATION) * math.sin(DISC_AZIMUTH), math.sin(DISC_ELEVATION)])
    disc = (d @ s) >= math.cos(DISC_RADIUS)
    rgb[disc] = DISC_RADIANCE
    out = np.ones((HEIGHT, WIDTH, 4), dtype=np.float32)
    out[..., :3] = rgb
    return out


def write_radiance_hdr(path, rgb):
    """Radiance RGBE (.hdr), flat scanlines; rgb [H, W, 3], row 0 = bottom. (Image.save() would
    write the display-transformed pixels: sRGB-encoded, not the linear radiance.)"""
    top_down = np.ascontiguousarray(rgb[::-1], dtype=np.float64)
    m = top_down.max(axis=2)
    mantissa, exponent = np.frexp(m)
    scale = np.where(m > 1e-32, mantissa * 256.0 / np.maximum(m, 1e-32), 0.0)
    rgbe = np.zeros(top_down.shape[:2] + (4,), np.uint8)
    rgbe[..., :3] = np.clip(top_down * scale[..., None], 0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(m > 1e-32, exponent + 128, 0).astype(np.uint8)
    with open(path, 'wb') as f:
        f.write(b'#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n' % rgb.shape[:2])
        f.write(rgbe.tobytes())


def environment_image(directory):
    path = os.path.join(directory, 'hdri_objects_sky.hdr')
    write_radiance_hdr(path, environment_pixels()[..., :3])
    img = bpy.data.images.load(path)
    img.pack()
    return img


def hdri_world(scene, image):
    world = scene.world or bpy.data.worlds.new('World')
    scene.world = world
    world.color = (0.0, 0.0, 0.0)
    world.use_nodes = True
    nodes, links = world.node_tree.nodes, world.node_tree.links
    bg = nodes.get('Background') or nodes.new('ShaderNodeBackground')
    out = nodes.get('World Output') or nodes.new('ShaderNodeOutputWorld')
    links.new(bg.outputs[0], out.inputs['Surface'])
    coords = nodes.new('ShaderNodeTexCoord')
    mapping = nodes.new('ShaderNodeMapping')
    mapping.vector_type = 'POINT'
    mapping.inputs['Rotation'].default_value = (0.0, 0.0, MAPPING_Z)
    env = nodes.new('ShaderNodeTexEnvironment')
    env.image = image
    env.projection = 'EQUIRECTANGULAR'
    links.new(coords.outputs['Generated'], mapping.inputs['Vector'])
    links.new(mapping.outputs['Vector'], env.inputs['Vector'])
    links.new(env.outputs['Color'], bg.inputs['Color'])
    bg.inputs['Strength'].default_value = STRENGTH
    return world


def uv_sphere(center, radius, segments=32, rings=16):
    verts = [(center[0], center[1], center[2] - radius)]
    for i in range(1, rings):
        theta = math.pi * i / rings - 0.5 * math.pi
        for j in range(segments):
            phi = 2.0 * math.pi * j / segments
            verts.append((center[0] + radius * math.cos(theta) * math.cos(phi),
                          center[1] + radius * math.cos(theta) * math.sin(phi),
                          center[2] + radius * math.sin(theta)))
    verts.append((center[0], center[1], center[2] + radius))
    top = len(verts) - 1
    faces = []
    for j in range(segments):
        faces.append((0, 1 + (j + 1) % segments, 1 + j))
    for i in range(rings - 2):
        a, b = 1 + i * segments, 1 + (i + 1) * segments
        for j in range(segments):
            k = (j + 1) % segments
            faces.append((a + j, a + k, b + k, b + j))
    last = 1 + (rings - 2) * segments
    for j in range(segments):
        faces.append((last + j, last + (j + 1) % segments, top))
    return verts, orient_faces(verts, faces, center, outward=True)


args = parse_args(__doc__)
scene = clear_scene()
image = environment_image(os.path.dirname(os.path.abspath(args.out)))
hdri_world(scene, image)
mesh_object('plane', [(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], [(0, 1, 2, 3)],
            principled('grey_0.8', (0.8, 0.8, 0.8)))
c, s = math.cos(20.0 * DEG), math.sin(20.0 * DEG)
v = [(0.9 + c * x - s * y, 0.6 + s * x + c * y, z) for z in (0.0, 1.0) for y in (-0.5, 0.5)
     for x in (-0.5, 0.5)]
faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
faces = orient_faces(v, faces, (0.9, 0.6, 0.5), outward=True)
mesh_object('cube', v, faces, principled('grey_0.7', (0.7, 0.7, 0.7)))
sv, sf = uv_sphere((-0.9, -0.5, 0.5), 0.5)
sphere = mesh_object('sphere', sv, sf, principled('red_0.7', (0.7, 0.35, 0.3)))
for poly in sphere.data.polygons:
    poly.use_smooth = True
cam_loc = (5.0, -6.0, 2.6)
add_camera(scene, cam_loc, look_at_rotation(cam_loc, (0.0, 0.0, 0.6)), lens=30.0, sensor=36.0)
finish(scene, args.out, (640, 360))

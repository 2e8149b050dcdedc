"""A 1 m cube standing on a 10 m x 10 m plane, lit by one spot light from the side and above:
a scene for shadow (hard/soft, contact) and ambient-occlusion tests.

  plane  z = 0, grey 0.8 (Principled, Specular 0, Roughness 0.5)
  cube   1 m, x, y in [-0.5, 0.5], z in [0, 1], light grey 0.7 (Principled, Specular 0.5, Roughness 0.4)
  spot   at (3.5, -2.5, 3) aimed at (0, 0, 0.5), 1000 W, spot_size 60 deg, blend 0.2, radius 0.1 m
  camera perspective at (6, -7, 4.5) aimed at (0, 0, 0.4), 50 mm lens on a 36 mm sensor
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (DEG, add_camera, add_light, black_world, clear_scene, finish,  # noqa: E402
                     look_at_rotation, mesh_object, orient_faces, parse_args,
                     principled)

args = parse_args(__doc__)
scene = clear_scene()
mesh_object('plane', [(-5, -5, 0), (5, -5, 0), (5, 5, 0), (-5, 5, 0)], [(0, 1, 2, 3)],
            principled('grey_0.8', (0.8, 0.8, 0.8)))
v = [(x, y, z) for z in (0.0, 1.0) for y in (-0.5, 0.5) for x in (-0.5, 0.5)]
faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
faces = orient_faces(v, faces, (0.0, 0.0, 0.5), outward=True)
mesh_object('cube', v, faces, principled('grey_0.7', (0.7, 0.7, 0.7), roughness=0.4, specular=0.5))
spot_loc = (3.5, -2.5, 3.0)
add_light(scene, 'spot', 'SPOT', spot_loc, look_at_rotation(spot_loc, (0.0, 0.0, 0.5)),
          energy=1000.0, radius=0.1, spot_size=60.0 * DEG, spot_blend=0.2)
cam_loc = (6.0, -7.0, 4.5)
add_camera(scene, cam_loc, look_at_rotation(cam_loc, (0.0, 0.0, 0.4)), lens=50.0, sensor=36.0)
black_world(scene)
finish(scene, args.out, (640, 360))

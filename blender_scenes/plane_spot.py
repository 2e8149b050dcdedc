"""A 10 m x 10 m diffuse plane lit by one spot light pointing straight down; ortho camera above.

Known values, for analytic tests (Cycles 3.4 radiometry, docs/cycles-comparison.md):
  plane   z = 0, Principled Base Color 0.8 grey, Specular 0, Roughness 0.5 (at normal incidence
          and normal view Cycles' principled diffuse equals Lambert: radiance = 0.8 / pi * E)
  spot    at (0, 0, SPOT_HEIGHT = 4 m), pointing -Z, 1000 W, spot_size 90 deg, blend 0.15,
          radius 0 (hard shadows)
  => radiance at a plane point at distance d from the light, angle a from the axis (cos a = h/d):
       L = 0.8/pi * (1000 / (4 pi)) * cos(a) * smoothstep(0, (1 - cos 45deg) * 0.15, cos a - cos 45deg)
           * cos(a) / d^2
     at the foot point: 0.8/pi * 1000/(4 pi) / 16 = 1.2665
  camera  orthographic, at (0, 0, 10) looking -Z, ortho_scale 10 m (the plane fills the frame),
          512 x 512: pixel (i, j) centre = ((i + 0.5) / 512 * 10 - 5, (j + 0.5) / 512 * 10 - 5)
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (DEG, add_camera, add_light, black_world, clear_scene, finish,  # noqa: E402
                     mesh_object, parse_args, principled)

SPOT_HEIGHT = 4.0
SPOT_POWER = 1000.0
ALBEDO = 0.8

args = parse_args(__doc__)
scene = clear_scene()
mat = principled('grey_0.8', (ALBEDO, ALBEDO, ALBEDO), roughness=0.5, specular=0.0)
mesh_object('plane', [(-5, -5, 0), (5, -5, 0), (5, 5, 0), (-5, 5, 0)], [(0, 1, 2, 3)], mat)
add_light(scene, 'spot', 'SPOT', (0.0, 0.0, SPOT_HEIGHT), (0.0, 0.0, 0.0), energy=SPOT_POWER,
          radius=0.0, spot_size=90.0 * DEG, spot_blend=0.15)
add_camera(scene, (0.0, 0.0, 10.0), (0.0, 0.0, 0.0), ortho_scale=10.0, clip=(0.1, 50.0))
black_world(scene)
finish(scene, args.out, (512, 512))

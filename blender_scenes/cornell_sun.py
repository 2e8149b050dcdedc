"""Cornell box lit by a sun shining in through the box's open front (the camera side), from
above and a little from the left: elevation 35 deg, azimuth 25 deg, strength 4 W/m^2,
angle 0.5 deg.  The ceiling's front edge casts a shadow on the back wall, the blocks on the floor.

Cycles 3.4: a sun of strength S gives irradiance S cos(theta) (docs/cycles-comparison.md).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import DEG, add_light, finish, parse_args  # noqa: E402
import cornell  # noqa: E402
from mathutils import Vector  # noqa: E402

args = parse_args(__doc__)
scene = cornell.new_cornell_scene()
elev, azim = 35.0 * DEG, 25.0 * DEG
# direction the light travels: into the box (+Y), down, and towards +X (the green wall)
travel = Vector((math.sin(azim) * math.cos(elev), math.cos(azim) * math.cos(elev), -math.sin(elev)))
rot = travel.to_track_quat('-Z', 'Y').to_euler()
add_light(scene, 'sun', 'SUN', (0.0, -1.0, 1.2), rot, energy=4.0, radius=0.0, angle=0.5 * DEG)
finish(scene, args.out, cornell.CORNELL_RESOLUTION)

"""Cornell box lit by one point light 15 cm below the ceiling centre, 5 W, radius 1 cm.

Cycles 3.4: intensity P / (4 pi) W/sr; a radius r scales the irradiance at distance d by
d^2 / (d^2 + r^2) (0.1 % here at the floor; docs/cycles-comparison.md).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import add_light, finish, parse_args  # noqa: E402
import cornell  # noqa: E402

args = parse_args(__doc__)
scene = cornell.new_cornell_scene()
x, y, _ = cornell.LIGHT_CENTRE
add_light(scene, 'point', 'POINT', (x, y, cornell.CEILING_Z - 0.15), energy=5.0, radius=0.01)
finish(scene, args.out, cornell.CORNELL_RESOLUTION)

"""Cornell box lit by one spot light just under the ceiling, pointing straight down.

Spot: at the centre of the published ceiling light, 1 cm below the ceiling, 120 deg cone,
blend 0.15, radius 5 mm, 10 W (Cycles: intensity 10 / (4 pi) W/sr on the axis, times
cos(angle to axis) * smoothstep inside the cone; docs/cycles-comparison.md).
--spot-size DEG changes the cone (crosscheck.py kinds spotDEG, e.g. spot170: wide spots).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import DEG, add_light, finish, parse_args  # noqa: E402
import cornell  # noqa: E402

args = parse_args(__doc__, lambda p: p.add_argument('--spot-size', type=float, default=120.0,
                                                      help='full cone angle, degrees'))
scene = cornell.new_cornell_scene()
x, y, _ = cornell.LIGHT_CENTRE
add_light(scene, 'spot', 'SPOT', (x, y, cornell.CEILING_Z - 0.01), (0.0, 0.0, 0.0),
          energy=10.0, radius=0.005, spot_size=args.spot_size * DEG, spot_blend=0.15)
finish(scene, args.out, cornell.CORNELL_RESOLUTION)

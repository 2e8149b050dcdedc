"""Cornell box lit by a rectangular area light the size of the published ceiling light
(130 mm x 105 mm), facing down, 1 mm below the ceiling, 3 W.

Cycles 3.4: an area light of power P emits radiance P / (4 A) (intensity P/4 W/sr along its
normal, cosine profile; docs/cycles-comparison.md), so 3 W here is about as bright on the floor
as the 10 W spot/point (10 / (4 pi) = 0.80 W/sr vs 3/4 = 0.75 W/sr).
The light is not visible to camera rays (the cross-check compares light on surfaces).
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import add_light, finish, parse_args  # noqa: E402
import cornell  # noqa: E402

args = parse_args(__doc__)
scene = cornell.new_cornell_scene()
x, y, _ = cornell.LIGHT_CENTRE
sx, sy = cornell.LIGHT_SIZE
light = add_light(scene, 'area', 'AREA', (x, y, cornell.CEILING_Z - 0.001), (0.0, 0.0, 0.0),
                  energy=3.0, radius=0.0, shape='RECTANGLE', size=sx, size_y=sy)
light.visible_camera = False
finish(scene, args.out, cornell.CORNELL_RESOLUTION)

"""Shadow maps keep closed casters closed (issue 10 item 10): a point light inside a closed,
flat-shaded box standing on a floor lights nothing outside it, and a light outside casts a shadow
that starts at the box's base. Before, the caster-side normal offset moved each face of the box
along its own (split) normal, opening the box's edges: light leaked out along the four vertical
edges onto the floor, at the unshadowed irradiance (up to 8.9 W/m^2 here, 3.9 in the issue's
scene). Analytic expectations: zero where the box blocks every light ray, I cos / d^2 elsewhere."""
import math

import numpy as np
import pytest
import vct_native as vn
from native_scene import add_point_light, box, ortho_top_camera, plane_scene, settings, world_of

SIZE = 192
VIEW_HALF = 3.0


def box_on_floor(scale):
    scene, _ = plane_scene(6.0 * scale)
    wall = scene.add_material(vn.Material(kd=(0.8,) * 3, ks=(0, 0, 0), f0=0.0))
    box(scene, (-scale, -scale, 0.0), (scale, scale, 2.0 * scale), wall)
    scene.camera = ortho_top_camera(VIEW_HALF * scale, height=10.0 * scale)
    return scene


def floor_points():
    rows, cols = np.mgrid[0:SIZE, 0:SIZE]
    x, y = world_of(rows, cols, VIEW_HALF, SIZE)
    return x, y


@pytest.mark.parametrize("shadow_filter", ["pcf", "pcss"])
@pytest.mark.parametrize("scale", [0.01, 1.0, 100.0])
@pytest.mark.parametrize("height,radius", [(1.0, 0.0), (0.02, 0.0), (1.0, 0.1)])
def test_light_inside_a_closed_box_stays_inside(renderer, shadow_filter, scale, height, radius):
    scene = box_on_floor(scale)
    add_point_light(scene, (0.0, 0.0, height * scale), 100.0 * scale * scale, radius=radius * scale)
    img, _ = renderer.render(scene, settings(gi=False, shadow_filter=shadow_filter), SIZE, SIZE)
    x, y = floor_points()
    x, y = x * scale, y * scale
    cheb = np.maximum(np.abs(x), np.abs(y))
    # Floor points whose light ray passes the wall's base within one shadow-map texel (2/1024 rad)
    # are a texel-sized ambiguity of any shadow map: a light 2 cm above the floor sees 1 m of floor
    # per 0.02 rad, so one texel covers (d^2 + h^2) / h * 2/1024 = 10 cm of floor next to the wall
    # (for a light 1 m up: 4 mm, less than half a pixel).
    footprint = (1.0 + height ** 2) / height * 2.0 / 1024.0 * scale
    outside = cheb > scale * (1.0 + VIEW_HALF / SIZE) + footprint
    lum = img[..., :3].max(axis=2)
    assert np.isfinite(img).all()
    assert lum[outside].max() == 0.0, (
        "light leaks out of the box: %d floor pixels lit, up to %.3g (unshadowed: ~%.3g)"
        % ((lum[outside] > 0).sum(), lum[outside].max(), 0.8 / math.pi * 100.0 / 2.0 ** 1.5))
    inside_top = cheb < scale * (1.0 - VIEW_HALF / SIZE)
    assert lum[inside_top].max() == 0.0, "the box's top is lit from inside"


@pytest.mark.parametrize("shadow_filter", ["pcf", "pcss"])
def test_light_outside_shadows_from_the_base_and_lights_the_rest(renderer, shadow_filter):
    """The casters' bias pushes them away from the light by at most (constant + slope cap) texels
    (shadow.vert: 1 + 16 at the default biases): a floor point farther than that behind the box
    along its light ray is dark, every floor point the box does not block gets I cos / d^2."""
    scene = box_on_floor(1.0)
    # (not on a pixel-centre diagonal: a floor point exactly on the seam of two cube faces is lit
    # by both, a known tie noted in docs/accuracy.md)
    light = np.array((4.0, 0.51, 3.0))
    intensity = 50.0
    add_point_light(scene, light, intensity)
    img, _ = renderer.render(scene, settings(gi=False, shadow_filter=shadow_filter), SIZE, SIZE)
    x, y = floor_points()
    px = VIEW_HALF / SIZE * 2.0   # pixel width, m
    floor = np.maximum(np.abs(x), np.abs(y)) > 1.0 + px
    # march each floor point's light ray: where it first enters the box (t from the light)
    t = np.linspace(0.0, 1.0, 2001)[:, None, None]
    qx, qy = light[0] + t * (x - light[0]), light[1] + t * (y - light[1])
    qz = light[2] * (1.0 - t)
    inside = (np.abs(qx) < 1.0) & (np.abs(qy) < 1.0) & (qz < 2.0)
    hit = inside.any(axis=0)
    t_enter = np.where(hit, np.argmax(inside, axis=0) / 2000.0, 1.0)
    dist = np.sqrt((x - light[0]) ** 2 + (y - light[1]) ** 2 + light[2] ** 2)
    behind = (1.0 - t_enter) * dist               # metres from the box's surface to the point
    texel = 2.0 / 1024.0 * dist                   # a 90-degree, 1024^2 map at that distance
    from scipy import ndimage
    edge = ndimage.binary_dilation(hit, iterations=2) & ndimage.binary_dilation(~hit, iterations=2)
    expected = 0.8 / math.pi * intensity * light[2] / dist ** 3
    lum = img[..., 0]
    shadowed = floor & hit & ~edge & (behind > 17.0 * texel + px)
    lit = floor & ~hit & ~edge
    assert shadowed.sum() > 500 and lit.sum() > 5000
    assert lum[shadowed].max() == 0.0, "light in the box's shadow (%d px)" % (lum[shadowed] > 0).sum()
    band = floor & hit & ~edge & ~shadowed
    assert band.sum() < 0.1 * (floor & hit).sum(), "the bias band is a sliver along the base"
    rel = np.abs(lum[lit] - expected[lit]) / expected[lit]
    assert rel.max() < 0.01, "lit floor off the analytic irradiance by %.3f" % rel.max()

"""The voxel grid is fitted to the bulk of the scene, not to outliers (issue 10 item 4): a 1 m
cube at 10^6 m (or one triangle at 3e38, or a cube 100 m off) stretched the grid until the room
near the camera got a few voxels and no indirect light, silently. Expected image: the same room
without the outlier (which is out of view), rendered by the same renderer."""
import math

import numpy as np
import pytest
from native_scene import box, ortho_top_camera, plane_scene, quad, relmse, settings, vn, world_of
from test_gi import cornell

ST = dict(voxel_resolution=32, bounces=2, emittance_mode="hdr", diffuse_cones=9)


def with_outlier(kind):
    s = cornell()
    m = s.add_material(vn.Material(kd=(0.5,) * 3, ks=(0, 0, 0), f0=0.0))
    if kind == "cube_1e6":
        box(s, (1e6, 0, 0), (1e6 + 1, 1, 1), m)
    elif kind == "cube_100":
        box(s, (100, 0, 0), (101, 1, 1), m)
    elif kind == "triangle_3e38":
        s.add_mesh(np.array([[3e38, 0, 0], [3e38, 1, 0], [3e38, 0, 1]], np.float32),
                   np.array([[1, 0, 0]] * 3, np.float32), np.zeros((0, 2), np.float32),
                   np.array([[0, 1, 2]], np.uint32), np.array([m], np.int32))
    return s


@pytest.mark.parametrize("kind", ["cube_1e6", "cube_100", "triangle_3e38"])
def test_an_outlier_does_not_take_the_grid_from_the_room(renderer, kind):
    ref, rs = renderer.render(cornell(), settings(**ST), 64, 64)
    img, st = renderer.render(with_outlier(kind), settings(**ST), 64, 64)
    assert np.isfinite(img).all()
    assert st["voxel_size"] <= 1.1 * rs["voxel_size"], (st["voxel_size"], rs["voxel_size"])
    assert any("far from the rest of the scene" in w for w in st["warnings"]), st["warnings"]
    err = relmse(img, ref)
    assert err < 1e-3, err
    # a Manual Grid is the user's choice: no warning then
    _, man = renderer.render(with_outlier(kind), settings(grid_override=True, grid_min=(-1, -1, 0),
                                                          grid_max=(1, 1, 2), **ST), 16, 16)
    assert not any("far from the rest" in w for w in man["warnings"])


def test_a_scene_spread_out_for_real_keeps_its_whole_grid(renderer):
    """A 10 m floor with a small box 6 m beyond its edge: not an outlier, the grid covers both."""
    s, m = plane_scene(5.0)
    box(s, (11.0, 0.0, 0.0), (11.5, 0.5, 0.5), m)
    _, st = renderer.render(s, settings(**ST), 16, 16)
    assert not any("far from the rest" in w for w in st["warnings"]), st["warnings"]
    extent = np.array(st["voxel_dims"]) * st["voxel_size"]
    assert extent[0] >= 16.5 - 1e-3, extent


@pytest.mark.parametrize("camera_height", [3.0, 0.5])
def test_parallel_flat_parts_a_metre_apart_are_not_outliers(renderer, camera_height):
    """An 8 m floor and a 1 m board 1 m over it (a table top, a ceiling): both are flat, so along
    z each had zero extent and any gap between them looked 4x wider than the parts; the part
    nearer the camera was kept and the floor (98 % of the surface) dropped from the grid and from
    the shadow frusta: seen from above, the board cast no shadow at all. Expected: the floor point
    whose ray to the light crosses the board is dark, every other one at I cos / d^2."""
    s, m = plane_scene(4.0)
    quad(s, [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]], [0, 0, 1], m)
    light = np.array([0.3, -0.2, 2.0])
    s.add_light(vn.Light(position=tuple(light), direction=(0, 0, -1), intensity=(10,) * 3,
                         fov=math.radians(140), radius=0.0))
    s.camera = ortho_top_camera(2.0, height=camera_height)
    size = 48
    _, st = renderer.render(s, settings(voxel_resolution=16), 8, 8)
    assert not any("far from the rest" in w for w in st["warnings"]), st["warnings"]
    grid = renderer.voxel_grid()
    lo = np.array(grid["origin"])
    hi = lo + np.array(grid["dims"]) * grid["voxel_size"]
    assert (lo <= [-4.0, -4.0, 0.0]).all() and (hi >= [4.0, 4.0, 1.0]).all(), (lo, hi)
    # direct light only (the shadow frusta cover the same fitted box as the grid)
    img, _ = renderer.render(s, settings(gi=False, shadow_filter="pcf"), size, size)
    rows, cols = np.mgrid[0:size, 0:size]
    x, y = world_of(rows, cols, 2.0, size)
    on_board = (np.abs(x) < 0.5) & (np.abs(y) < 0.5)
    z = np.where(on_board & (camera_height > 1.0), 1.0, 0.0)
    # where the ray to the light crosses z = 1 (floor points only), inside the board: shadow
    t = (1.0 - z) / (light[2] - z)
    cx, cy = x + t * (light[0] - x), y + t * (light[1] - y)
    shadow = (z == 0.0) & (np.abs(cx) < 0.5) & (np.abs(cy) < 0.5)
    d2 = (x - light[0]) ** 2 + (y - light[1]) ** 2 + (light[2] - z) ** 2
    expected = np.where(shadow, 0.0, 0.8 / math.pi * 10.0 * (light[2] - z) / d2 ** 1.5)
    # one shadow-map texel of slack at the shadow's edge (1024 texels over 140 degrees)
    edge = (np.abs(np.abs(cx) - 0.5) < 0.03) | (np.abs(np.abs(cy) - 0.5) < 0.03)
    if camera_height > 1.0:
        edge |= (np.abs(np.abs(x) - 0.5) < 0.05) | (np.abs(np.abs(y) - 0.5) < 0.05)
    assert shadow[~edge].sum() > 100
    err = np.abs(img[..., 0] - expected)[~edge]
    assert err.max() < 0.01 * expected.max(), err.max()

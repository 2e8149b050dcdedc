"""The voxel grid is fitted to the bulk of the scene, not to outliers (issue 10 item 4): a 1 m
cube at 10^6 m (or one triangle at 3e38, or a cube 100 m off) stretched the grid until the room
near the camera got a few voxels and no indirect light, silently. Expected image: the same room
without the outlier (which is out of view), rendered by the same renderer."""
import numpy as np
import pytest
from native_scene import box, plane_scene, relmse, settings, vn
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

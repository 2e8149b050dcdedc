"""The near field of the final gather (docs/gi.md "Near field"): what lies within a voxel of a
surface, which the gather's cones (starting a voxel off the surface) pass, found in the depth
buffer. Expected values are closed forms, independent of the shader code:

- An open plane has nothing above it: the near field changes nothing, seen from any angle (a
  horizon estimator that measures the view's own foreshortening darkened oblique planes by 15 %).
- A floor beside a wall: the cosine-weighted share of the hemisphere that the wall blocks within
  a distance R of a floor point x from it is (acos(a) - a sqrt(1 - a^2)) / pi, a = x / R (the area
  of the projected hemisphere's disc beyond the chord at a). The near field reaches one voxel and
  fades out over its last quarter, so its share lies between that of R = 0.75 voxel and 1 voxel.
- A closed furnace (walls emitting L, albedo rho): the blocked directions see the walls, which
  hold L; the near field removes no energy, corners included.

Tolerance: 3 % (issue 7's closed-furnace goal).
"""
import numpy as np
import pytest
from native_scene import box, perspective_camera, quad, settings, vn

SKY = 0.5


def pixel_rays(view, proj, size):
    """World origin and unit direction of the ray through every pixel centre ([size, size, 3],
    row 0 = bottom)."""
    inv = np.linalg.inv(proj @ view)
    c = (np.arange(size) + 0.5) / size * 2.0 - 1.0
    x, y = np.meshgrid(c, c)
    pts = []
    for z in (-1.0, 1.0):
        h = np.stack([x, y, np.full_like(x, z), np.ones_like(x)], -1) @ inv.T
        pts.append(h[..., :3] / h[..., 3:])
    d = pts[1] - pts[0]
    return pts[0], d / np.linalg.norm(d, axis=-1, keepdims=True)


def wall_blocked_share(x, radius):
    """Cosine-weighted share of a floor point's hemisphere that an infinite wall at distance x
    blocks within `radius`."""
    a = np.clip(x / radius, 0.0, 1.0)
    return (np.arccos(a) - a * np.sqrt(1.0 - a * a)) / np.pi


def render(renderer, scene, size, **kw):
    img, _ = renderer.render(scene, settings(**kw), size, size)
    return np.asarray(img[:, :, :3], np.float64)


def test_an_open_plane_is_unchanged_from_any_angle(renderer):
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.8, 0.8, 0.8), ks=(0, 0, 0), f0=0.0))
    quad(s, [[-4, -4, 0], [4, -4, 0], [4, 4, 0], [-4, 4, 0]], [0, 0, 1], m)
    s.world_color = (SKY, SKY, SKY)
    for eye in ((0.0, -5.0, 1.0), (0.0, -3.0, 3.0), (2.0, 1.0, 4.0)):  # 11 to 60 degrees up
        s.camera, _, _ = perspective_camera(eye, (0.0, 0.0, 0.0), 50.0, 1.0, near=0.05, far=50.0)
        for view in ("ao", "indirect_diffuse"):
            on = render(renderer, s, 48, voxel_resolution=32, debug_view=view, indirect_specular=False)
            off = render(renderer, s, 48, voxel_resolution=32, debug_view=view, indirect_specular=False,
                         near_field_occlusion=False)
            seen = off.sum(axis=2) > 0.0
            assert seen.mean() > 0.3
            ratio = on[seen].sum(axis=1) / off[seen].sum(axis=1)
            assert np.abs(ratio - 1.0).max() <= 1e-3, (eye, view, ratio.min(), ratio.max())


def floor_and_wall():
    """A floor (z = 0) and a wall rising from it at y = 1, facing -y, under a uniform sky."""
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.5, 0.5, 0.5), ks=(0, 0, 0), f0=0.0))
    quad(s, [[-3, -3, 0], [3, -3, 0], [3, 1, 0], [-3, 1, 0]], [0, 0, 1], m)
    quad(s, [[-3, 1, 0], [3, 1, 0], [3, 1, 3], [-3, 1, 3]], [0, -1, 0], m)
    s.world_color = (SKY, SKY, SKY)
    return s


def test_a_floor_beside_a_wall_loses_the_walls_share_within_a_voxel(renderer):
    s = floor_and_wall()
    size = 96
    eye, target = (0.3, -1.0, 1.2), (0.0, 1.0, 0.2)
    s.camera, view, proj = perspective_camera(eye, target, 60.0, 1.0, near=0.05, far=50.0)
    kw = dict(voxel_resolution=32, debug_view="ao", indirect_specular=False)
    on = render(renderer, s, size, **kw)[..., 0]
    off = render(renderer, s, size, near_field_occlusion=False, **kw)[..., 0]
    v = renderer.voxel_grid()["voxel_size"]
    o, d = pixel_rays(view, proj, size)
    # pixels that see the floor before the wall, away from the image's border (the depth buffer
    # ends there) and from the floor's ends
    t_floor = -o[..., 2] / d[..., 2]
    hit = o + d * t_floor[..., None]
    t_wall = (1.0 - o[..., 1]) / d[..., 1]
    floor = (d[..., 2] < 0.0) & ((d[..., 1] <= 0.0) | (t_floor < t_wall)) & (np.abs(hit[..., 0]) < 2.0)
    floor[:8, :] = floor[-8:, :] = floor[:, :8] = floor[:, -8:] = False
    x = 1.0 - hit[..., 1]  # distance from the wall
    got = on / np.maximum(off, 1e-9)
    lo = 1.0 - wall_blocked_share(x, v) - 0.03          # the whole voxel
    hi = 1.0 - wall_blocked_share(x, 0.75 * v) + 0.03   # only the unfaded three quarters
    near = floor & (x < 0.5 * v) & (off > 0.05)
    far = floor & (x > 1.05 * v) & (off > 0.05)
    assert near.sum() >= 20 and far.sum() >= 100, (near.sum(), far.sum())
    bad = near & ((got < lo) | (got > hi))
    assert not bad.any(), list(zip(x[bad][:5] / v, got[bad][:5], lo[bad][:5], hi[bad][:5]))
    assert got[near].min() < 0.8, "the wall's share within half a voxel is at least 0.31"
    assert np.abs(got[far] - 1.0).max() <= 1e-3, "beyond a voxel the near field sees nothing"


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_the_near_field_keeps_a_furnace_s_energy_in_its_corners(renderer, rho):
    emission = 0.4
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(rho,) * 3, ks=(0, 0, 0), f0=0.0, emission=(emission,) * 3))
    box(s, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), m, inward=True)
    s.world_color = (0.0, 0.0, 0.0)
    s.camera, _, _ = perspective_camera((-0.5, -0.5, -0.3), (1.0, 1.0, 1.0), 70.0, 1.0, near=0.05, far=50.0)  # into a corner
    size = 64
    kw = dict(voxel_resolution=32, emittance_mode="hdr", bounces=1, indirect_specular=False)
    ind = render(renderer, s, size, debug_view="indirect_diffuse", **kw)
    ao_on = render(renderer, s, size, debug_view="ao", **kw)[..., 0]
    ao_off = render(renderer, s, size, debug_view="ao", near_field_occlusion=False, **kw)[..., 0]
    # one bounce: every wall holds its emission L, the gather returns L, the image rho L
    expected = rho * emission
    assert np.isfinite(ind).all()
    assert (ao_on < 0.7 * ao_off).any(), "the near field blocks much of the corner's hemisphere"
    err = np.abs(ind / expected - 1.0)
    assert err.max() <= 0.03, (err.max(), np.unravel_index(err.argmax(), err.shape))

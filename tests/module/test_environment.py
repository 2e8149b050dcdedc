"""World image lighting (issue 11 item 1): the environment image seen by escaping cones and as the
camera background, with answers from outside the renderer:

- Open furnace: a diffuse plane of albedo rho under a constant environment image of radiance L
  (times the Background's Strength) gathers rho * L * strength, as under a uniform world colour.
- Orientation: an image whose upper hemisphere is L1 and lower L2 (Blender's equirect: row 0 =
  bottom, v = 1/2 + elevation / pi) gives a surface facing up rho L1, facing down rho L2 and
  facing sideways rho (L1 + L2) / 2 (by symmetry); the camera background shows L1 above the
  horizon and L2 below.
- Azimuth: Blender's u = 1/2 - atan2(y, x) / 2 pi (Cycles' direction_to_equirectangular): an
  image bright where x > 0 lights a surface facing +X; a Mapping rotation of 90 deg about Z
  (world -> image direction) moves the bright half to -Y.

Tolerances: 2 % for the furnace (issue 7's open furnace); 5 % where the prefilter's blur reaches
across a hard edge of the image at the aperture of the cones (the ring cones of the 9-cone set
reach to 10 deg above the horizon: docs/gi.md "Environment").
"""
import math

import numpy as np
import pytest
from native_scene import ortho_camera, ortho_top_camera, plane_scene, quad, settings, vn

W, H = 64, 32


def constant_image(rgb):
    return np.tile(np.asarray(rgb, np.float32), (H, W, 1))


def hemispheres(upper, lower):
    """Rows of the upper half (elevation > 0: v > 1/2, row 0 = bottom) `upper`, the rest `lower`."""
    img = np.empty((H, W, 3), np.float32)
    img[H // 2:] = upper
    img[:H // 2] = lower
    return img


def bright_half_x(bright, dark):
    """`bright` where the image direction has x > 0: u in (1/4, 3/4)."""
    u = (np.arange(W) + 0.5) / W
    img = np.empty((H, W, 3), np.float32)
    img[:, :] = dark
    img[:, (u > 0.25) & (u < 0.75)] = bright
    return img


def rot_z(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def probe_scene(image, rotation=None, strength=1.0):
    """A small floor far below the probes (a grid needs geometry); probes in the open above it
    see nothing but the environment."""
    s, _ = plane_scene(0.5, z=-20.0)
    s.environment_image = image
    if rotation is not None:
        s.environment_rotation = rotation
    s.environment_strength = strength
    view = np.eye(4)
    view[2, 3] = 18.0  # at z = -18, looking down at the floor
    s.camera = ortho_camera(view, 0.5, 0.1, 10.0)
    return s


def gather(renderer, scene, normals, cones=9):
    st = settings(voxel_resolution=16, diffuse_cones=cones, indirect_specular=False)
    renderer.render(scene, st, 8, 8)
    n = np.asarray(normals, np.float32)
    pts = np.tile(np.array([[0.0, 0.0, 50.0]], np.float32), (len(n), 1))  # outside the grid
    return np.asarray(renderer.gather_diffuse(pts, n))[:, :3]


@pytest.mark.parametrize("cones", [1, 5, 9, 16])
def test_open_furnace_plane_under_a_constant_environment_image(renderer, cones):
    rho, sky, strength = 0.6, (0.3, 0.5, 0.7), 1.5
    scene, _ = plane_scene(4.0, kd=rho)
    scene.world_color = (5.0, 0.0, 5.0)  # not what is seen: the image replaces it
    scene.environment_image = constant_image(sky)
    scene.environment_strength = strength
    scene.camera = ortho_top_camera(3.0)
    st = settings(voxel_resolution=32, diffuse_cones=cones, indirect_specular=False, debug_view="indirect_diffuse")
    img, stats = renderer.render(scene, st, 32, 32)
    assert np.isfinite(img).all()
    expected = rho * strength * np.array(sky)
    assert np.allclose(img[..., :3], expected, rtol=0.02), (img[..., :3].min(), img[..., :3].max(), expected)
    assert stats["memory_bytes"]["environment"] > 0
    # The full image is the same (no lights, no specular): the final gather's path.
    img, _ = renderer.render(scene, settings(voxel_resolution=32, diffuse_cones=cones, indirect_specular=False), 32, 32)
    assert np.allclose(img[..., :3], expected, rtol=0.02)


def test_ao_only_gi_is_lit_by_the_environment_image(renderer):
    rho, sky = 0.5, (0.2, 0.4, 0.8)
    scene, _ = plane_scene(4.0, kd=rho)
    scene.world_color = (0.0, 0.0, 0.0)
    scene.environment_image = constant_image(sky)
    scene.camera = ortho_top_camera(3.0)
    st = settings(voxel_resolution=32, indirect_diffuse=False, indirect_specular=False)
    img, _ = renderer.render(scene, st, 16, 16)
    assert np.allclose(img[..., :3], rho * np.array(sky), rtol=0.02), img[..., :3].mean(axis=(0, 1))


@pytest.mark.parametrize("cones", [5, 9, 16])
def test_upper_and_lower_hemispheres_light_up_down_and_side_facing_surfaces(renderer, cones):
    l1, l2 = np.array([1.0, 0.8, 0.6]), np.array([0.1, 0.2, 0.05])
    got = gather(renderer, probe_scene(hemispheres(l1, l2)), [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0, -1, 0)], cones)
    expected = [l1, l2, 0.5 * (l1 + l2), 0.5 * (l1 + l2)]
    for g, e, what in zip(got, expected, ("up", "down", "+x", "-y")):
        assert np.allclose(g, e, rtol=0.05, atol=0.05 * 0.5 * (l1 + l2)), (what, g, e)


def test_azimuth_follows_blenders_equirect_and_the_mapping_rotation(renderer):
    bright, dark = 1.0, 0.1
    img = bright_half_x(bright, dark)
    half = 0.5 * (bright + dark)
    plain = gather(renderer, probe_scene(img), [(1, 0, 0), (-1, 0, 0), (0, -1, 0)])[:, 0]
    assert np.allclose(plain, [bright, dark, half], rtol=0.05), plain
    # Mapping rotation 90 deg about Z (image direction = R * world direction): the bright half
    # (image x > 0) is where R d has x > 0, d = R^T (+X) = -Y.
    rotated = gather(renderer, probe_scene(img, rot_z(90.0)), [(1, 0, 0), (-1, 0, 0), (0, -1, 0), (0, 1, 0)])[:, 0]
    assert np.allclose(rotated, [half, half, bright, dark], rtol=0.05), rotated


def perspective(fov_deg, aspect, near=0.1, far=100.0):
    f = 1.0 / math.tan(math.radians(fov_deg) / 2.0)
    p = np.zeros((4, 4))
    p[0, 0], p[1, 1] = f / aspect, f
    p[2, 2], p[2, 3] = -(far + near) / (far - near), -2.0 * far * near / (far - near)
    p[3, 2] = -1.0
    return p


def horizontal_camera_along_y(fov=90.0, size=32):
    """At the origin looking along +Y, +Z up (image right = +X)."""
    view = np.array([[1.0, 0, 0, 0], [0, 0, 1.0, 0], [0, -1.0, 0, 0], [0, 0, 0, 1.0]])
    return vn.Camera(view, perspective(fov, 1.0), 0.1, 100.0, False)


def test_camera_background_shows_the_environment_the_right_way_up_and_round(renderer):
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.5, 0.5, 0.5), ks=(0, 0, 0), f0=0.0))
    quad(s, [[-1, 50, -60], [1, 50, -60], [1, 52, -60], [-1, 52, -60]], [0, 0, 1], m)  # out of view
    s.camera = horizontal_camera_along_y()
    l1, l2 = np.array([1.0, 0.5, 0.25]), np.array([0.05, 0.1, 0.2])
    s.environment_image = hemispheres(l1, l2)
    s.environment_strength = 2.0
    img, _ = renderer.render(s, settings(gi=False), 32, 32)  # row 0 = bottom
    assert np.isfinite(img).all()
    assert np.allclose(img[28:, :, :3], 2.0 * l1, rtol=0.02), img[28:, :, :3].mean(axis=(0, 1))
    assert np.allclose(img[:4, :, :3], 2.0 * l2, rtol=0.02), img[:4, :, :3].mean(axis=(0, 1))
    # Right half of the view looks towards +X: the bright half of bright_half_x.
    s.environment_image = bright_half_x(1.0, 0.1)
    s.environment_strength = 1.0
    img, _ = renderer.render(s, settings(gi=False), 32, 32)
    assert np.allclose(img[:, 20:, 0], 1.0, rtol=0.02) and np.allclose(img[:, :12, 0], 0.1, rtol=0.05), (
        img[:, 20:, 0].mean(), img[:, :12, 0].mean())


def test_no_image_leaves_the_world_colour_and_frees_the_cube_map(renderer):
    scene, _ = plane_scene(4.0, kd=0.5)
    scene.camera = ortho_top_camera(3.0)
    scene.environment_image = constant_image((1.0, 1.0, 1.0))
    renderer.render(scene, settings(voxel_resolution=16), 8, 8)
    scene.environment_image = None
    scene.world_color = (0.2, 0.2, 0.2)
    img, stats = renderer.render(scene, settings(voxel_resolution=16, indirect_specular=False), 8, 8)
    assert "environment" not in stats["memory_bytes"]
    assert np.allclose(img[..., :3], 0.1, rtol=0.02)


def test_bad_environment_values_stay_finite(renderer):
    img = constant_image((0.5, 0.5, 0.5))
    img[3, 5] = np.nan
    img[7, 9] = np.inf
    img[9, 2] = -4.0
    scene, _ = plane_scene(4.0, kd=0.5)
    scene.camera = ortho_top_camera(3.0)
    scene.environment_image = img
    out, _ = renderer.render(scene, settings(voxel_resolution=16), 8, 8)
    assert np.isfinite(out).all()
    with pytest.raises(ValueError):
        scene.environment_strength = float("nan")
    with pytest.raises(ValueError):
        scene.environment_rotation = np.eye(4)
    with pytest.raises(ValueError):
        scene.environment_image = np.zeros((4, 4), np.float32)


def test_snapshot_keeps_the_environment(renderer, tmp_path):
    scene, _ = plane_scene(4.0, kd=0.6)
    scene.camera = ortho_top_camera(3.0)
    scene.environment_image = constant_image((0.3, 0.5, 0.7))
    scene.environment_rotation = rot_z(30.0)
    scene.environment_strength = 2.0
    st = settings(voxel_resolution=16, indirect_specular=False)
    path = str(tmp_path / "env.vctb")
    scene.save(path, st)
    loaded, st2 = vn.Scene.load(path)
    assert loaded.environment_image == (W, H)
    assert loaded.environment_strength == 2.0
    assert np.allclose(loaded.environment_rotation[:3, :3], rot_z(30.0), atol=1e-6)
    a, _ = renderer.render(scene, st, 8, 8)
    b, _ = renderer.render(loaded, st2, 8, 8)
    assert np.allclose(a, b, rtol=1e-4)

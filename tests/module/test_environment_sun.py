"""Sun from World Image (issue 11 item 1, addon/export/world.py ``take_out_sun``; docs/gi.md
"Sun from the world image"), against analytic answers:

- A synthetic equirect: a uniform dim sky L_s plus a disc of radiance L_d, angular radius R and
  known direction, its edge texels anti-aliased (value = the fraction of the texel inside the
  disc, supersampled). The light's direction is the disc's centre (within 1 deg), its irradiance
  the disc's excess (L_d - L_s) 2 pi (1 - cos R) (within 2 %: the sky level stays in the image),
  its angular radius R (within 10 %); the lighting's energy plus the light's is the image's.
- An image with no compact bright region (a smooth gradient) gives no light, reported.
- The renderer (alpha < 1: what the lighting keeps): cones see the image scaled by alpha, the
  camera background the whole image.

Runs without Blender: the add-on's export modules import without bpy.
"""
import math
import os
import sys
import types

import numpy as np
import pytest
from native_scene import plane_scene, quad, settings, vn

from test_environment import gather, horizontal_camera_along_y, probe_scene

ADDON = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "addon")
if "vct" not in sys.modules:
    _pkg = types.ModuleType("vct")
    _pkg.__path__ = [ADDON]
    sys.modules["vct"] = _pkg
from vct.export import world as world_export  # noqa: E402

W, H = 512, 256
SKY = np.array([0.2, 0.25, 0.3])
DISC = np.array([60.0, 45.0, 30.0])
RADIUS = math.radians(6.0)
AZIMUTH, ELEVATION = math.radians(60.0), math.radians(35.0)


def unit(azimuth, elevation):
    return np.array([math.cos(elevation) * math.cos(azimuth), math.cos(elevation) * math.sin(azimuth),
                     math.sin(elevation)])


def disc_image(centre, sub=4):
    """[H, W, 4] float32: SKY plus the disc around ``centre``, each texel's disc fraction from
    sub x sub samples (Blender's equirect: u = 1/2 - atan2(y, x) / 2 pi, row 0 = bottom)."""
    frac = np.zeros((H, W))
    for i in range(sub):
        for j in range(sub):
            u = (np.arange(W) + (j + 0.5) / sub) / W
            v = (np.arange(H) + (i + 0.5) / sub) / H
            phi = math.pi * (1.0 - 2.0 * u)[None, :]
            elev = (math.pi * (v - 0.5))[:, None]
            d = np.stack(np.broadcast_arrays(np.cos(elev) * np.cos(phi), np.cos(elev) * np.sin(phi),
                                             np.sin(elev)), axis=-1)
            frac += (d @ centre >= math.cos(RADIUS)) / sub ** 2
    img = np.ones((H, W, 4), np.float32)
    img[..., :3] = SKY + frac[..., None] * (DISC - SKY)
    return img


def energy(img, alpha=False):
    omega = world_export.row_solid_angles(H, W)
    rgb = img[..., :3].astype(np.float64) * (img[..., 3:4] if alpha else 1.0)
    return np.einsum('hwc,h->c', rgb, omega)


@pytest.mark.parametrize("elevation_deg", [35.0, 75.0])
def test_sun_region_of_a_disc_has_its_direction_irradiance_and_radius(elevation_deg):
    centre = unit(AZIMUTH, math.radians(elevation_deg))
    img = disc_image(centre)
    before = energy(img)
    problems = []
    sun = world_export.take_out_sun(img, problems, "disc")
    assert problems == [] and sun is not None
    angle = math.degrees(math.acos(min(1.0, float(sun.direction @ centre))))
    assert angle < 1.0, angle
    expected = (DISC - SKY) * 2.0 * math.pi * (1.0 - math.cos(RADIUS))
    assert np.allclose(sun.irradiance, expected, rtol=0.02), (sun.irradiance, expected)
    assert sun.half_angle == pytest.approx(RADIUS, rel=0.10), math.degrees(sun.half_angle)
    # Energy: what the lighting keeps (rgb x alpha) plus the light is the image's.
    assert np.allclose(energy(img, alpha=True) + np.array(sun.irradiance), before, rtol=1e-5)
    # Outside the disc nothing changed; inside, what is left is about the sky.
    assert (img[..., 3] == 1.0).mean() > 0.98
    left = img[..., :3] * img[..., 3:4]
    assert left[..., 0].max() < 3.0 * SKY[0] + 1e-3


def test_sun_light_follows_the_mapping_and_strength():
    centre = unit(AZIMUTH, ELEVATION)
    img = disc_image(centre)
    sun = world_export.take_out_sun(img)
    c, s = math.cos(math.radians(30.0)), math.sin(math.radians(30.0))
    rotation = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])  # world -> image
    env = world_export.EnvironmentDesc(image=None, key=(), rotation=rotation, strength=1.5)
    bounds = (np.array([-1.0, -2.0, 0.0]), np.array([3.0, 2.0, 2.0]))
    (light,) = world_export.sun_light(sun, env, bounds, "World sun")
    world_dir = rotation.T @ centre  # the sun's world direction: image azimuth minus 30 deg
    assert np.degrees(np.arccos(np.clip(-np.array(light.direction) @ world_dir, -1, 1))) < 1.0
    assert np.allclose(light.intensity, 1.5 * np.array(sun.irradiance), rtol=1e-6)
    assert light.distant and light.cast_shadow
    assert light.radius == pytest.approx(math.tan(sun.half_angle))
    assert np.allclose(light.position, (1.0, 0.0, 1.0)) and light.ortho_extent == pytest.approx(3.0)


def test_no_compact_bright_region_gives_no_light_and_says_so():
    img = np.ones((H, W, 4), np.float32)
    img[..., :3] = np.linspace(0.1, 1.0, H, dtype=np.float32)[:, None, None]  # a smooth sky
    img[..., 3] = 0.5
    problems = []
    assert world_export.take_out_sun(img, problems, "grey") is None
    assert len(problems) == 1 and "no light" in problems[0] and "'grey'" in problems[0]
    assert (img[..., 3] == 1.0).all()   # the lighting keeps all of it
    # A bright band all round the horizon is no sun either.
    img[H // 2 - 2:H // 2 + 2, :, :3] = 100.0
    assert world_export.take_out_sun(img, problems, "band") is None


def test_cones_see_what_alpha_keeps_and_the_camera_sees_the_whole(renderer):
    # Upper hemisphere 1 with alpha 0.25 (three quarters taken out as a light), lower 0.2.
    img = np.ones((32, 64, 4), np.float32)
    img[16:, :, :3] = 1.0
    img[16:, :, 3] = 0.25
    img[:16, :, :3] = 0.2
    up = gather(renderer, probe_scene(img), [(0, 0, 1)])[0]
    assert np.allclose(up, 0.25, rtol=0.05), up
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.5, 0.5, 0.5), ks=(0, 0, 0), f0=0.0))
    quad(s, [[-1, 50, -60], [1, 50, -60], [1, 52, -60], [-1, 52, -60]], [0, 0, 1], m)  # out of view
    s.camera = horizontal_camera_along_y()
    s.environment_image = img
    out, stats = renderer.render(s, settings(gi=False), 32, 32)
    assert np.allclose(out[28:, :, :3], 1.0, rtol=0.02), out[28:, :, :3].mean(axis=(0, 1))
    assert np.allclose(out[:4, :, :3], 0.2, rtol=0.02)
    with_two = stats["memory_bytes"]["environment"]
    img[..., 3] = 1.0
    s.environment_image = img
    _, stats = renderer.render(s, settings(gi=False), 32, 32)
    assert stats["memory_bytes"]["environment"] * 2 == with_two  # one cube map when nothing is taken out

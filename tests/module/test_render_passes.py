"""Render passes of the native renderer (docs/native-api.md "Render passes").

The expected values come from outside the renderer: Blender's composition rule
Combined = (DiffDir + DiffInd) DiffCol + (GlossDir + GlossInd) GlossCol + Emit + Env (the identity
Blender's own compositor uses to rebuild an image from Cycles' passes), the known geometry of the
test scenes (a plane's normal and its distance from the camera), the materials' inputs, the
irradiance of a point light, Schlick's Fresnel at normal incidence (F0).
"""
import math

import numpy as np
import pytest
from native_scene import (box, ortho_top_camera, perspective_camera, pixel_of, plane_scene, quad, relmse,
                          settings, vn, world_of)

ALL = [name for name, _ in vn.RENDER_PASSES]


def recompose(p):
    """Blender's composition rule for Cycles' light passes."""
    return ((p["diffuse_direct"] + p["diffuse_indirect"]) * p["diffuse_color"] +
            (p["glossy_direct"] + p["glossy_indirect"]) * p["glossy_color"] +
            p["emission"] + p["environment"])


def open_room():
    """A room without a ceiling (the sky lights it and is seen past its walls), a glossy floor, a
    metallic block, an emitting panel on a wall, one spot light."""
    s = vn.Scene()
    walls = s.add_material(vn.Material(kd=(0.7, 0.7, 0.7), ks=(1, 1, 1), ns=10.0, f0=0.04))
    floor = s.add_material(vn.Material(kd=(0.5, 0.4, 0.3), ks=(1, 1, 1), ns=60.0, f0=0.04))
    metal = s.add_material(vn.Material(kd=(0.05, 0.05, 0.05), ks=(0.9, 0.7, 0.3), ns=200.0, f0=0.9))
    glow = s.add_material(vn.Material(kd=(0.0, 0.0, 0.0), ks=(0, 0, 0), f0=0.0, emission=(3.0, 1.5, 0.5)))
    h = 2.0
    quad(s, [[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]], [0, 0, 1], floor)
    quad(s, [[-2, 2, 0], [2, 2, 0], [2, 2, h], [-2, 2, h]], [0, -1, 0], walls)
    quad(s, [[-2, -2, 0], [-2, 2, 0], [-2, 2, h], [-2, -2, h]], [1, 0, 0], walls)
    quad(s, [[2, 2, 0], [2, -2, 0], [2, -2, h], [2, 2, h]], [-1, 0, 0], walls)
    box(s, (-0.5, -0.3, 0.0), (0.3, 0.5, 0.8), metal)
    quad(s, [[1.99, -0.5, 0.6], [1.99, 0.5, 0.6], [1.99, 0.5, 1.4], [1.99, -0.5, 1.4]], [-1, 0, 0], glow)
    s.add_light(vn.Light(position=(0.5, -1.0, 3.0), direction=(0, 0, -1), intensity=(40, 40, 40),
                         fov=math.radians(120), cone_cos=math.cos(math.radians(55)), cone_smooth=0.1,
                         radius=0.1))
    s.world_color = (0.3, 0.4, 0.6)
    s.camera, _, _ = perspective_camera((0.5, -5.0, 3.2), (0.0, 0.5, 0.6), 60.0, 1.5)
    return s


def render(renderer, scene, passes=ALL, size=(96, 64), **kw):
    st = settings(voxel_resolution=32, **kw)
    img, stats = renderer.render(scene, st, size[0], size[1], passes)
    assert np.isfinite(img).all()
    for name, image in stats["passes"].items():
        assert np.isfinite(image).all(), name
    return img, stats


@pytest.mark.parametrize("gi", [
    dict(gi_subsample=1),
    dict(gi_subsample=2),
    dict(indirect_diffuse=False, indirect_specular=False, ambient_occlusion=True),  # AO-only GI
])
def test_passes_compose_to_combined(renderer, gi):
    scene = open_room()
    reference, _ = render(renderer, scene, passes=[], **gi)
    img, stats = render(renderer, scene, **gi)
    p = stats["passes"]
    assert sorted(p) == sorted(ALL)
    # Every term of the picture is in a pass: Diffuse, Glossy (direct and indirect), Emit, Env.
    for name in ("diffuse_direct", "glossy_direct", "emission", "environment", "glossy_color"):
        assert p[name].max() > 0.01, name
    if gi.get("indirect_diffuse", True):
        assert p["diffuse_indirect"].max() > 0.01 and p["glossy_indirect"].max() > 0.01
    assert relmse(recompose(p), img) < 1e-4
    # Asking for passes does not change the image.
    assert relmse(img, reference) < 1e-6


def test_data_passes_of_a_plane_facing_the_camera(renderer):
    # A perspective camera 7 m above a horizontal plane, looking straight down: Depth is the
    # distance along the view axis (7 m at every pixel, not the distance to the pixel's point),
    # Normal the plane's +Z, Diffuse Color its base colour, Emit its emission.
    kd, emission = (0.6, 0.3, 0.1), (0.25, 0.5, 1.0)
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=kd, ks=(1, 1, 1), ns=20.0, f0=0.04, emission=emission))
    quad(s, [[-3, -3, 1], [3, -3, 1], [3, 3, 1], [-3, 3, 1]], [0, 0, 1], m)
    s.world_color = (0.1, 0.2, 0.3)
    s.camera, _, _ = perspective_camera((0.2, 0.1, 8.0), (0.2, 0.1, 0.0), 60.0, 1.0)
    _, stats = render(renderer, s, passes=["depth", "normal", "diffuse_color", "emission", "environment",
                                           "glossy_color"], size=(64, 64), gi=False)
    p = stats["passes"]
    assert set(p) == {"depth", "normal", "diffuse_color", "emission", "environment", "glossy_color"}
    plane = p["depth"][..., 0] < 1e9
    # The 6 m plane fills the middle 3/4 of the view (60 degrees from 7 m: +-4.04 m).
    assert plane[12:52, 12:52].all() and not plane.all()
    np.testing.assert_allclose(p["depth"][plane], 7.0, rtol=1e-4)
    assert (p["depth"][~plane] == 1e10).all()  # Cycles' background depth
    np.testing.assert_allclose(p["normal"][plane], np.tile([0.0, 0.0, 1.0], (plane.sum(), 1)), atol=1e-4)
    assert (p["normal"][~plane] == 0.0).all()
    # The G-buffer keeps the base colour as 8-bit sRGB: within its quantisation.
    np.testing.assert_allclose(p["diffuse_color"][plane], np.tile(kd, (plane.sum(), 1)), atol=4e-3)
    np.testing.assert_allclose(p["emission"][plane], np.tile(emission, (plane.sum(), 1)), rtol=1e-6)
    np.testing.assert_allclose(p["environment"][~plane], np.tile((0.1, 0.2, 0.3), ((~plane).sum(), 1)), rtol=1e-6)
    assert (p["environment"][plane] == 0.0).all()
    # Glossy Color is F(n.v) Ks; looking straight down at the image centre F(1) = F0 (Schlick).
    np.testing.assert_allclose(p["glossy_color"][32, 32], 0.04, rtol=1e-3)


@pytest.mark.parametrize("gi_subsample", [1, 2])
def test_pixels_a_surface_left_read_as_background(renderer, gi_subsample):
    # The geometry pass clears only the G-buffer's depth (native/src/geometry_pass.cpp): the
    # colour targets keep what the last frame drew. A pixel that a plane covered in one frame and
    # nothing covers in the next must still read as background in the image and in every pass:
    # the world colour, Depth 1e10 (Cycles' background), Environment the world colour, every
    # other pass 0 — whatever the stale albedo, normal, material and roughness beneath it.
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.9, 0.8, 0.7), ks=(1, 1, 1), ns=20.0, f0=0.5, emission=(2.0, 1.0, 0.5)))
    quad(s, [[-3, -3, 1], [3, -3, 1], [3, 3, 1], [-3, 3, 1]], [0, 0, 1], m)
    s.add_light(vn.Light(position=(0.0, 0.0, 6.0), direction=(0, 0, -1), intensity=(30, 30, 30),
                         fov=math.radians(160)))
    world = (0.1, 0.2, 0.3)
    s.world_color = world
    s.camera, _, _ = perspective_camera((0.2, 0.1, 3.0), (0.2, 0.1, 0.0), 60.0, 1.0)  # the plane fills the view
    _, first = render(renderer, s, size=(64, 64), gi_subsample=gi_subsample)
    assert (first["passes"]["depth"][..., 0] < 1e9).all()
    assert first["passes"]["normal"][..., 2].min() > 0.99 and first["passes"]["emission"].min() > 0.4
    s.camera, _, _ = perspective_camera((0.2, 0.1, 20.0), (0.2, 0.1, 0.0), 60.0, 1.0)  # now the middle only
    img, stats = render(renderer, s, size=(64, 64), gi_subsample=gi_subsample)
    p = stats["passes"]
    bg = p["depth"][..., 0] > 1e9
    assert bg.sum() > 0.5 * bg.size and not bg.all()
    np.testing.assert_allclose(img[bg][:, :3], np.tile(world, (bg.sum(), 1)), rtol=1e-6)
    assert (p["depth"][bg] == 1e10).all()
    np.testing.assert_allclose(p["environment"][bg], np.tile(world, (bg.sum(), 1)), rtol=1e-6)
    for name in ALL:
        if name not in ("depth", "environment"):
            assert (p[name][bg] == 0.0).all(), name


def test_light_passes_of_a_plane_under_a_point_light(renderer):
    # Diffuse Direct = the irradiance / pi of an isotropic point light, I cos / d^2 / pi.
    half, size, intensity, light = 5.0, 65, 30.0, (0.0, 0.0, 2.0)
    scene, _ = plane_scene(half, kd=0.5)
    scene.add_light(vn.Light(position=light, direction=(0, 0, -1), intensity=(intensity,) * 3,
                             fov=math.radians(160)))
    scene.camera = ortho_top_camera(half)
    _, stats = render(renderer, scene, passes=["diffuse_direct", "glossy_direct", "glossy_color"],
                      size=(size, size), gi=False, shadow_filter="none")
    p = stats["passes"]
    for x in (0.0, 0.9, 1.7):
        row, col = pixel_of(x, 0.0, half, size)
        px, py = world_of(row, col, half, size)
        d2 = px * px + py * py + light[2] ** 2
        expected = intensity * (light[2] / math.sqrt(d2)) / d2 / math.pi
        np.testing.assert_allclose(p["diffuse_direct"][row, col], expected, rtol=0.01)
    # No specular layer (F0 = 0): no glossy colour, and no glossy light is made up.
    assert (p["glossy_color"] == 0.0).all() and (p["glossy_direct"] == 0.0).all()


def test_ao_pass_is_unoccluded_on_an_open_plane_and_occluded_inside_a_closed_box(renderer):
    half = 3.0
    scene, m = plane_scene(half)
    scene.camera = ortho_top_camera(half)
    _, stats = render(renderer, scene, passes=["ao"], size=(32, 32))
    ao = stats["passes"]["ao"]
    assert ao[8:24, 8:24].min() > 0.95  # nothing above the plane
    closed = vn.Scene()
    wall = closed.add_material(vn.Material(kd=(0.5, 0.5, 0.5), ks=(0, 0, 0), f0=0.0))
    box(closed, (-1, -1, 0), (1, 1, 0.5), wall, inward=True)
    closed.add_light(vn.Light(position=(0, 0, 0.4), direction=(0, 0, -1), intensity=(1, 1, 1),
                              fov=math.radians(160)))
    closed.camera = perspective_camera((0.0, 0.0, 0.45), (0.0, 0.0, 0.0), 90.0, 1.0, near=0.01)[0]
    _, stats = render(renderer, closed, passes=["ao"], size=(32, 32), ao_distance_scale=4.0)
    assert stats["passes"]["ao"][8:24, 8:24].max() < 0.5  # walls all round, closer than the AO distance


def test_no_passes_allocate_nothing_and_bad_requests_are_rejected(renderer):
    scene, _ = plane_scene(2.0)
    scene.camera = ortho_top_camera(2.0)
    _, stats = render(renderer, scene, passes=["normal"], size=(16, 16), gi=False)
    assert stats["memory_bytes"]["render_passes"] == 16 * 16 * 16
    _, stats = render(renderer, scene, passes=[], size=(16, 16), gi=False)
    assert stats["passes"] == {} and "render_passes" not in stats["memory_bytes"]
    with pytest.raises(ValueError, match="unknown render pass 'shadow'"):
        renderer.render(scene, settings(), 16, 16, ["shadow"])
    with pytest.raises(ValueError, match="need debug_view 'full'"):
        renderer.render(scene, settings(debug_view="albedo"), 16, 16, ["normal"])
    _, stats = render(renderer, scene, passes=["ao"], size=(16, 16), gi=False)
    assert any("AO pass" in w for w in stats["warnings"])

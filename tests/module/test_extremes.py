"""The extremes suite (issue 10 item 5): light power 1e-4...1e8 W in every emittance mode, settings
at their bounds, degenerate image sizes and clip ranges. Each case asserts a property from outside
the renderer: the analytic irradiance I cos / d^2, exact linearity in power (the ratio to the 1 W
image), the furnace series L (1 - rho^(n+1)) / (1 - rho), the image of the same scene with sane
settings, or where the storage format clips (RGBA8 at 1, CHDR's 8-bit colour x scale <= 127,
RGBA16F at 65504). docs/reliability.md has the table of what each case measured.

The other extremes of issue 10 have their own files: wide spots (test_direct_light.py), many
lights (test_shadow_budget.py), outliers (test_grid_fit.py), cancel (test_cancel.py), leaks
(test_shadow_leaks.py), grid 512 (test_gi.py), bad input (test_robustness.py, tests/blender)."""
import importlib.util
import math
import os
from types import SimpleNamespace

import numpy as np
import pytest
from native_scene import ROOT, add_point_light, box, ortho_top_camera, plane_scene, quad, settings, vn
from test_furnace import L, closed_box, interior_probes

HALF_MAX = 65504.0   # the largest RGBA16F value: lighting and voxel textures clamp there
KD = 0.8             # plane_scene's albedo
MODES = ["ldr", "chdr", "hdr"]


def pixel_grid(width, height, half):
    """World (x, y) of every pixel centre under ortho_top_camera(half) at width x height."""
    rows, cols = np.mgrid[0:height, 0:width]
    x = ((cols + 0.5) / width * 2.0 - 1.0) * half
    y = ((rows + 0.5) / height * 2.0 - 1.0) * half
    return x, y


def spot_over_floor(power, height=1.0, at=(0.3, -0.2), view_half=0.8, kind="spot"):
    """A floor under a downward spot of `power` W (I = P / 4 pi, no cone: its 120 degree frustum),
    or a point light (six 90-degree frusta, as the add-on exports it: the floor in view is lit by
    the -Z face and, past 45 degrees, the side faces)."""
    scene, _ = plane_scene(2.0)
    intensity = power / (4.0 * math.pi)
    light = (at[0], at[1], height)
    if kind == "point":
        add_point_light(scene, light, intensity)
    else:
        scene.add_light(vn.Light(position=light, direction=(0, 0, -1), intensity=(intensity,) * 3,
                                 fov=math.radians(120), radius=0.0))
    scene.camera = ortho_top_camera(view_half, height=0.5)
    return scene, light, intensity


def floor_irradiance(intensity, light, x, y):
    """Analytic outgoing radiance KD / pi * I cos / d^2 of the floor z = 0 at (x, y)."""
    d2 = (x - light[0]) ** 2 + (y - light[1]) ** 2 + light[2] ** 2
    return KD / math.pi * intensity * light[2] / d2 ** 1.5


# --- light power 1e-4 ... 1e8 W, every emittance mode -------------------------------------------

POWERS = [1e-4, 1e-2, 1.0, 1e2, 1e4, 1e6, 1e8]


@pytest.mark.parametrize("power", POWERS)
@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("kind", ["spot", "point"])
def test_direct_light_is_linear_in_power_and_analytic_until_half_float_max(renderer, kind, mode, power):
    """GI on, a floor alone under a black sky (no indirect light): every pixel is the analytic
    I cos / d^2, exactly P times the 1 W image, up to RGBA16F's 65504 where it clamps (1e8 W:
    2e6 analytic at the brightest pixel)."""
    st = settings(gi=True, emittance_mode=mode, voxel_resolution=16, shadow_filter="pcf")
    size = 24
    x, y = pixel_grid(size, size, 0.8)
    ref_scene, light, i1 = spot_over_floor(1.0, kind=kind)
    ref, _ = renderer.render(ref_scene, st, size, size)
    scene, _, intensity = spot_over_floor(power, kind=kind)
    img, _ = renderer.render(scene, st, size, size)
    assert np.isfinite(img).all() and img.min() >= 0.0
    expected = floor_irradiance(intensity, light, x, y)
    got = img[..., 0]
    fits = expected < HALF_MAX
    if fits.any():
        assert np.abs(got[fits] / expected[fits] - 1.0).max() < 0.01
        assert np.abs(got[fits] / (power * ref[..., 0][fits]) - 1.0).max() < 1e-5, "not linear in power"
    assert (got[~fits] == HALF_MAX).all(), "beyond half-float max the image clamps to 65504"
    assert (power < 1e7) == fits.all() and (power < 1e7 or (~fits).sum() > 0)


def room(power, mode, kd=0.5, light_z=0.5):
    """A closed 2 x 2 x 1 m room (seen from inside, the camera over the floor) with a spot at
    height light_z in its middle pointing up: the floor gets no direct light, only what the
    ceiling and walls reflect. The brightest voxel radiance is on the ceiling above the light:
    kd / pi * I / (1 - light_z)^2."""
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(kd,) * 3, ks=(0, 0, 0), f0=0.0))
    box(s, (-1, -1, 0), (1, 1, 1), m, inward=True)
    s.world_color = (0.0, 0.0, 0.0)
    intensity = power / (4.0 * math.pi)
    s.add_light(vn.Light(position=(0, 0, light_z), direction=(0, 0, 1), intensity=(intensity,) * 3,
                         fov=math.radians(120), radius=0.0))
    s.camera = ortho_top_camera(0.8, height=0.4)
    st = settings(gi=True, emittance_mode=mode, voxel_resolution=16, bounces=1, indirect_specular=False,
                  ambient_occlusion=False)
    return s, st, kd / math.pi * intensity / (1.0 - light_z) ** 2


def addon_emittance():
    """addon/export/emittance.py (numpy only), loaded without Blender."""
    spec = importlib.util.spec_from_file_location("vct_emittance", ROOT / "addon" / "export" / "emittance.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


# The voxel radiance each mode stores without loss (docs/reliability.md): LDR rounds to 8 bits of
# 1/255, so radiance under half a step is lost, and clamps at 1; CHDR keeps 7-bit mantissas of a
# shared scale from 2^-24 up and clamps at 127; HDR's fixed-point sums are exact; the RGBA16F
# textures all modes are traced from clamp at 65504 and lose relative precision under 6.1e-5
# (subnormals).
LIMIT = {"ldr": 1.0, "chdr": 127.0, "hdr": HALF_MAX}
INDIRECT_POWERS = [1e-4, 1e-2, 1.0, 10.0, 100.0, 1e3, 1e4, 1e6, 1e8]


@pytest.mark.parametrize("mode", MODES)
def test_indirect_light_is_linear_until_the_emittance_format_clips(renderer, mode):
    """Indirect light against HDR at the same power (HDR against itself at 1 W: exact linearity):
    equal where the brightest voxel radiance is within the mode's range, darker where it is
    beyond, and (LDR) lost where it is under the 8-bit step; the add-on's once-per-render warning
    (export/emittance.py) fires only where the mode does clip, and so does the renderer's own
    (stats["warnings"]: the brightest radiance a voxel face was given, within 10 % of the ceiling's
    analytic peak; the voxel faces sample the ceiling off the spot's axis)."""
    emittance = addon_emittance()
    s1, st1, _ = room(1.0, "hdr")
    hdr_1w = renderer.render(s1, st1, 16, 16)[0][..., 0]
    assert hdr_1w.min() > 0.0
    seen = set()
    for power in INDIRECT_POWERS:
        scene, st, peak = room(power, mode)
        img, stats = renderer.render(scene, st, 16, 16)
        img = img[..., 0]
        assert np.isfinite(img).all()
        ratio = img / (power * hdr_1w)
        clip = [w for w in stats["warnings"] if "clips radiance above" in w]
        if mode != "hdr" and peak > LIMIT[mode]:
            assert len(clip) == 1, (power, stats["warnings"])
            lit = float(clip[0].split("lit up to ")[1].split(" ")[0])
            assert 0.9 * min(peak, HALF_MAX) <= lit <= peak, (power, peak, clip)  # (lighting clamps at 65504)
        else:
            assert not clip, (power, peak, clip)
        # what the add-on would report for this scene (its estimate: the room's centre, >= a quarter
        # of the diagonal from the light)
        spot = SimpleNamespace(intensity=(power / (4 * math.pi),) * 3, position=(0, 0, 0.5), radius=0.0,
                               distant=False, name="Spot")
        white = SimpleNamespace(kd=(0.5,) * 3, emission=(0.0,) * 3)
        warned = emittance.emittance_clipping({"emittance_mode": mode, "gi": True, "indirect_diffuse": True},
                                              [white], ["White"], [spot], ((-1, -1, 0), (1, 1, 1)))
        if mode == "hdr":
            if 1e-2 <= power <= 1e6:   # voxel radiance 5e-4 ... 5e4: in RGBA16F's normal range
                assert np.abs(ratio - 1.0).max() < 0.005, (power, ratio.min(), ratio.max())
                seen.add("linear")
            elif power >= 1e8:         # 5e6 > 65504: clamped
                assert ratio.max() < 0.1, (power, ratio.max())
                seen.add("clipped")
            assert warned is None
            continue
        if mode == "ldr" and peak < 0.5 / 255.0:  # the whole room's radiance rounds to 0 in 8 bits
            assert img.max() == 0.0, (power, img.max())
            seen.add("lost")
        elif (0.05 if mode == "ldr" else 5e-4) <= peak <= LIMIT[mode]:
            assert np.abs(ratio - 1.0).max() < 0.03, (power, peak, ratio.min(), ratio.max())
            seen.add("linear")
        elif peak >= 2.0 * LIMIT[mode]:
            assert ratio.max() < 0.95, (power, peak, ratio.max())
            seen.add("clipped")
        if warned is not None:
            assert peak > LIMIT[mode], "warned where nothing clips"
            assert warned[2] == LIMIT[mode]
            seen.add("warned")
    expected = {"hdr": {"linear", "clipped"}, "chdr": {"linear", "clipped", "warned"},
                "ldr": {"lost", "linear", "clipped", "warned"}}[mode]
    assert seen >= expected, seen


@pytest.mark.parametrize("mode,power", [("ldr", 10.0), ("chdr", 1e3)])
def test_a_light_almost_touching_a_wall_is_warned_by_the_renderer(renderer, mode, power):
    """The add-on estimates the light at a typical receiver (the room's centre, at least a quarter
    of its diagonal away) and misses a light 10 cm under the ceiling: there the ceiling's voxels get
    kd / pi * I / d^2 far over the format's limit (12.7 at 10 W in LDR, 1270 at 1 kW in CHDR, on
    the axis; 5.3 and 533 where the voxel faces sample it). The renderer reports what it clipped."""
    scene, st, _ = room(power, mode, light_z=0.9)
    intensity = power / (4.0 * math.pi)
    spot = SimpleNamespace(intensity=(intensity,) * 3, position=(0, 0, 0.9), radius=0.0, distant=False, name="Spot")
    white = SimpleNamespace(kd=(0.5,) * 3, emission=(0.0,) * 3)
    assert addon_emittance().emittance_clipping({"emittance_mode": mode, "gi": True, "indirect_diffuse": True},
                                                [white], ["White"], [spot], ((-1, -1, 0), (1, 1, 1))) is None
    _img, stats = renderer.render(scene, st, 16, 16)
    clip = [w for w in stats["warnings"] if "clips radiance above %g" % LIMIT[mode] in w]
    assert len(clip) == 1, stats["warnings"]
    assert float(clip[0].split("lit up to ")[1].split(" ")[0]) > LIMIT[mode]
    # the same voxels, HDR: nothing to report
    st.emittance_mode = "hdr"
    assert not [w for w in renderer.render(scene, st, 16, 16)[1]["warnings"] if "clips" in w]


# --- settings at their bounds --------------------------------------------------------------------

@pytest.mark.parametrize("res", [16, 32])
@pytest.mark.parametrize("step", [0.05, 4.0])
def test_step_scale_at_its_bounds_keeps_the_closed_furnace(renderer, step, res):
    """step_scale 0.05 (20 samples a voxel) and 4: the closed furnace still gathers L within the
    3 % of issue 7 (test_furnace.py covers 0.25 ... 1)."""
    st = settings(voxel_resolution=res, diffuse_cones=9, step_scale=step, emittance_mode="hdr", bounces=1,
                  indirect_specular=False)
    renderer.render(closed_box(), st, 8, 8)
    points, normals = interior_probes(renderer.voxel_grid()["voxel_size"])
    ratio = renderer.gather_diffuse(points, normals)[:, :3] / L
    assert np.abs(ratio - 1.0).max() <= 0.03, (ratio.min(), ratio.max())


def series(emission, rho, n):
    return emission * (1.0 - rho ** (n + 1)) / (1.0 - rho)


@pytest.mark.parametrize("rho", [0.5, 0.8])
@pytest.mark.parametrize("bounces", [0, 16])
def test_bounces_at_their_bounds_follow_the_furnace_series_without_blowing_up(renderer, bounces, rho):
    """Bounce furnace (emission 0.1, albedo rho): 0 bounces show the emission alone, exactly;
    16 bounces stay below the series (nothing is gained) and within issue 7's 5 % at both albedos
    (each bounce gather loses < 0.3 % on this 16^3 grid; it lost 4.5 %, 13 % after 16 bounces at
    rho 0.8, while the voxels at the room's edges gathered from their centres, whose cones toward
    the wall beside them skipped past it: docs/gi.md "Content box")."""
    emission = 0.1
    st = settings(voxel_resolution=16, diffuse_cones=9, emittance_mode="hdr", bounces=bounces,
                  indirect_specular=False, ambient_occlusion=False)
    img, stats = renderer.render(closed_box(emission, rho), st, 16, 16)
    assert stats["bounces_done"] == bounces
    floor = img[2:-2, 2:-2, :3]
    assert np.isfinite(floor).all()
    expected = series(emission, rho, bounces)
    got = floor.mean()
    if bounces == 0:
        assert np.abs(floor / emission - 1.0).max() < 1e-5, (floor.min(), floor.max())
        return
    assert floor.max() <= 1.03 * expected, (floor.max(), expected)
    assert abs(got / expected - 1.0) <= 0.05, (got, expected)
    assert floor.max() / floor.min() < 1.05, "a furnace is uniform"


@pytest.mark.parametrize("width,height", [(1, 1), (1, 37), (37, 1), (3, 2), (1280, 720), (7680, 16), (16, 4320)])
def test_image_sizes_at_their_bounds_match_the_analytic_floor(renderer, width, height):
    """1 x 1, one column, one row, odd and non-square images, 8K's width and height: every pixel
    centre sees the floor point the projection puts there, at I cos / d^2 (the ortho view spans
    [-h, h] on both axes). The whole 8K image: the next test."""
    _check_image_size(renderer, width, height)


@pytest.mark.skipif("asan" in os.environ.get("LD_PRELOAD", ""),
                    reason="8K under AddressSanitizer takes minutes; the main suite runs it")
def test_an_8k_image_matches_the_analytic_floor(renderer):
    """7680 x 4320 (33 million pixels, 530 MB of float RGBA read back): ~20-30 s on llvmpipe with GI
    off (docs/reliability.md)."""
    _check_image_size(renderer, 7680, 4320)


def _check_image_size(renderer, width, height):
    scene, light, intensity = spot_over_floor(10.0)
    img, _ = renderer.render(scene, settings(gi=False, shadow_filter="pcf"), width, height)
    assert img.shape == (height, width, 4)
    x, y = pixel_grid(width, height, 0.8)
    expected = floor_irradiance(intensity, light, x, y)
    rel = np.abs(img[..., 0] / expected - 1.0)
    assert rel.max() < 0.01, rel.max()


def perspective(near, far, fov=math.radians(60.0), eye=(0.0, 0.0, 3.0)):
    """Blender's (OpenGL) perspective camera at `eye` looking down -Z."""
    view = np.eye(4)
    view[:3, 3] = -np.asarray(eye)
    f = 1.0 / math.tan(0.5 * fov)
    proj = np.zeros((4, 4))
    proj[0, 0] = proj[1, 1] = f
    proj[2, 2] = -(far + near) / (far - near)
    proj[2, 3] = -2.0 * far * near / (far - near)
    proj[3, 2] = -1.0
    return vn.Camera(view, proj, near, far, False)


def blocker_scene(camera):
    scene, m = plane_scene(4.0)
    quad(scene, [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]], [0, 0, 1], m)
    scene.add_light(vn.Light(position=(0.3, -0.2, 2.0), direction=(0, 0, -1), intensity=(10,) * 3,
                             fov=math.radians(140), radius=0.05))
    scene.camera = camera
    return scene


@pytest.mark.parametrize("kind,near,far", [
    ("perspective", 1e-6, 100.0), ("perspective", 0.1, 1e9), ("perspective", 1e-6, 1e9),
    ("ortho", 1e-6, 100.0), ("ortho", 0.1, 1e5)])
def test_clip_range_at_its_bounds_gives_the_sane_clip_image(renderer, kind, near, far):
    """Clip start 1e-6 and end 1e9 (Blender's bounds are 1e-6 and ~1e38; reversed-Z float depth):
    a floor with a blocker 3 m away renders as with clip 0.1-100 m, shadows included. An ortho
    camera's depth is linear: its step is (far - near) 2^-24, 6 mm at 1e5 m; at 1e9 m (60 m) the
    blocker 1 m over the floor z-fights (docs/reliability.md; not reported)."""
    make = perspective if kind == "perspective" else (
        lambda n, f: ortho_top_camera(2.0, height=3.0, near=n, far=f))
    st = settings(gi=False, shadow_filter="pcf")
    ref, _ = renderer.render(blocker_scene(make(0.1, 100.0)), st, 48, 48)
    img, _ = renderer.render(blocker_scene(make(near, far)), st, 48, 48)
    assert np.isfinite(img).all()
    assert (ref[..., 0] < 1e-4).sum() > 20, "the blocker's shadow is in view"
    # measured: 8.5e-6 of the maximum with near 1e-6 (the projection's tiny terms), 3e-7 with far 1e9
    assert np.abs(img[..., :3] - ref[..., :3]).max() <= 1e-4 * ref[..., :3].max()


@pytest.mark.parametrize("asked,used", [(17, 16), (100, 64), (48, 32)])
def test_a_voxel_resolution_that_is_not_a_power_of_two_is_rounded_down_with_a_message(renderer, asked, used):
    """Issue 10 item 11: the grid's axes are powers of two (its mips halve them). The render is
    the one at the power of two below, pixel for pixel, and says so."""
    scene = closed_box(0.1, 0.5)
    st = dict(diffuse_cones=5, emittance_mode="hdr", bounces=1, indirect_specular=False)
    img, stats = renderer.render(scene, settings(voxel_resolution=asked, **st), 16, 16)
    assert max(renderer.voxel_grid()["dims"]) == used
    assert any("voxel resolution %d is rounded down to %d" % (asked, used) in w for w in stats["warnings"]), \
        stats["warnings"]
    ref, ref_stats = renderer.render(scene, settings(voxel_resolution=used, **st), 16, 16)
    assert not any("rounded down" in w for w in ref_stats["warnings"])
    assert np.array_equal(img, ref)


def test_hdr_past_the_storage_buffer_limit_falls_back_to_chdr_with_a_message(renderer):
    """HDR's fixed-point sums are one storage buffer of 28 B per voxel face: a 128 x 128 x 64 grid
    needs 168 MiB, past llvmpipe's GL_MAX_SHADER_STORAGE_BLOCK_SIZE (128 MiB), where shaders
    cannot address it (llvmpipe crashed at 256^3). The render is the CHDR one and says so."""
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.5,) * 3, ks=(0, 0, 0), f0=0.0, emission=(0.1,) * 3))
    box(s, (-1, -1, 0), (1, 1, 1), m, inward=True)
    s.world_color = (0.0, 0.0, 0.0)
    s.camera = ortho_top_camera(0.8, height=0.4)
    st = dict(voxel_resolution=128, diffuse_cones=1, bounces=1, indirect_specular=False)
    img, stats = renderer.render(s, settings(emittance_mode="hdr", **st), 8, 8)
    need = 6 * 128 * 128 * 64 * 28
    limit = int(renderer.info()["max_storage_block_size"])
    assert max(renderer.voxel_grid()["dims"]) == 128
    warned = [w for w in stats["warnings"] if "HDR emittance needs" in w]
    if need <= limit:
        assert not warned, stats["warnings"]
        return
    assert warned and "using CHDR" in warned[0] and "168 MiB" in warned[0], stats["warnings"]
    ref, _ = renderer.render(s, settings(emittance_mode="chdr", **st), 8, 8)
    assert np.array_equal(img, ref)

"""Direct lighting of the native renderer against closed-form radiometry (spec 5.3.5)."""
import math

import numpy as np
import pytest
import vct_native as vn
from native_scene import ortho_top_camera, pixel_of, plane_scene, quad, world_of

SIZE = 129
HALF = 5.0


def render(renderer, scene, size=SIZE, **settings):
    st = vn.Settings()
    st.gi = False  # direct light only: these tests pin down spec 5.3.1-5.3.5
    for k, v in settings.items():
        setattr(st, k, v)
    img, stats = renderer.render(scene, st, size, size)
    assert np.isfinite(img).all()
    return img, stats


def analytic(kd, intensity, light_pos, point, normal=(0.0, 0.0, 1.0)):
    d = np.asarray(light_pos, float) - np.asarray(point, float)
    dist = np.linalg.norm(d)
    cos_theta = max(np.dot(d / dist, normal), 0.0)
    return kd / math.pi * intensity * cos_theta / dist**2


@pytest.mark.parametrize("height,offset", [(2.0, 0.0), (2.0, 1.15), (3.5, 2.0), (1.0, 0.4)])
def test_spot_on_plane_matches_analytic_radiance(renderer, height, offset):
    scene, _ = plane_scene(HALF)
    power = 1000.0
    intensity = power / (4.0 * math.pi)
    light = (0.0, 0.0, height)
    scene.add_light(vn.Light(position=light, direction=(0, 0, -1), intensity=(intensity,) * 3,
                             fov=math.radians(160), cone_cos=math.cos(math.radians(75)),
                             cone_smooth=0.0, radius=0.05))
    scene.camera = ortho_top_camera(HALF)
    img, _ = render(renderer, scene)
    # Sample the pixel whose centre lies nearest (offset, 0) and compare at that exact point.
    row, col = pixel_of(offset, 0.0, HALF, SIZE)
    x, y = world_of(row, col, HALF, SIZE)
    expected = analytic(0.8, intensity, light, (x, y, 0.0))
    got = img[row, col, :3]
    angle = math.degrees(math.atan2(math.hypot(x, y), height))
    assert np.allclose(got, expected, rtol=0.01), (
        f"at {angle:.1f} deg, {height} m: got {got[0]:.4f}, analytic {expected:.4f}")


def test_radiance_follows_inverse_square_and_cosine_over_the_whole_cone(renderer):
    scene, _ = plane_scene(HALF)
    intensity = 50.0
    light = (0.3, -0.2, 2.5)
    scene.add_light(vn.Light(position=light, direction=(0, 0, -1), intensity=(intensity,) * 3,
                             fov=math.radians(150), cone_cos=math.cos(math.radians(60)), radius=0.0))
    scene.camera = ortho_top_camera(HALF)
    img, _ = render(renderer, scene, shadow_filter="pcf")
    errs = []
    for row in range(4, SIZE - 4, 8):
        for col in range(4, SIZE - 4, 8):
            x, y = world_of(row, col, HALF, SIZE)
            d = np.array([x, y, 0.0]) - light
            cosang = -d[2] / np.linalg.norm(d)
            if cosang < math.cos(math.radians(58)):
                continue  # stay off the hard cone edge (pixel footprint)
            e = analytic(0.8, intensity, light, (x, y, 0.0))
            errs.append(abs(img[row, col, 0] - e) / e)
    assert len(errs) > 50
    assert max(errs) < 0.01, f"worst relative error {max(errs):.4f}"


def wide_spot_frusta(position, cone_deg, intensity, profile_power):
    """A spot wider than one square frustum as the add-on exports it (addon/export/light.py,
    docs/mapping.md): five 90-degree frusta (hemicube) around the axis -Z, each with the spot's
    cone and profile around that axis."""
    axes = [(0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)]
    return [vn.Light(position=position, direction=a, intensity=(intensity,) * 3, fov=math.pi / 2,
                     cone_cos=math.cos(math.radians(0.5 * cone_deg)), profile_axis=(0, 0, -1),
                     profile_power=profile_power, radius=0.0)
            for a in axes]


@pytest.mark.parametrize("cone_deg", [160.0, 170.0, 179.0])
@pytest.mark.parametrize("profile_power", [0.0, 1.0])
def test_wide_spot_lights_a_plane_once_without_seams(renderer, cone_deg, profile_power):
    """Irradiance under a hemicube spot: I cos^p(axis) cos / d^2 inside the cone, 0 outside, at
    every pixel of a 24 m plane 1 m below it, across the faces' seams (45 deg off the axis) too.
    Before the fix each side face lit its own cone around its own axis: up to 3x, seams."""
    half = 12.0
    size = 97
    scene, _ = plane_scene(half)
    light = np.array((0.3, -0.2, 1.0))
    intensity = 20.0
    for l in wide_spot_frusta(tuple(light), cone_deg, intensity, profile_power):
        scene.add_light(l)
    scene.camera = ortho_top_camera(half)
    img, _ = render(renderer, scene, size=size, shadow_filter="pcf")
    half_cone = math.radians(0.5 * cone_deg)
    inside = outside = 0
    worst = 0.0
    for row in range(size):
        for col in range(size):
            x, y = world_of(row, col, half, size)
            d = np.array([x, y, 0.0]) - light
            dist = np.linalg.norm(d)
            angle = math.acos(-d[2] / dist)
            got = img[row, col, 0]
            # off the hard cone edge by the pixel footprint (0.25 m at up to 12 m: > 0.9 deg)
            if angle > half_cone + math.radians(1.5):
                assert got == 0.0, f"lit outside the cone at {math.degrees(angle):.1f} deg: {got}"
                outside += 1
            elif angle < half_cone - math.radians(1.5):
                e = analytic(0.8, intensity * math.cos(angle) ** profile_power, light, (x, y, 0.0))
                worst = max(worst, abs(got - e) / e)
                inside += 1
    assert inside > 1000
    assert cone_deg > 175.0 or outside > 20
    assert worst < 0.01, f"worst relative error {worst:.4f} inside the cone"


def test_spot_cone_cuts_off_outside_and_blend_is_smooth(renderer):
    scene, _ = plane_scene(HALF)
    half_angle = math.radians(30)
    cone_cos = math.cos(half_angle)
    scene.add_light(vn.Light(position=(0, 0, 2), direction=(0, 0, -1), intensity=(100,) * 3,
                             fov=math.radians(70), cone_cos=cone_cos,
                             cone_smooth=(1 - cone_cos) * 0.3))
    scene.camera = ortho_top_camera(HALF)
    img, _ = render(renderer, scene)
    edge = 2.0 * math.tan(half_angle)  # 1.155 m
    r_out, c_out = pixel_of(edge + 0.3, 0.0, HALF, SIZE)
    assert img[r_out, c_out, 0] == 0.0
    line = img[SIZE // 2, SIZE // 2:, 0]
    assert (np.diff(line) <= 1e-6).all(), "radiance must fall monotonically towards the cone edge"


def test_shadowed_points_are_dark(renderer):
    scene, m = plane_scene(HALF)
    # An opaque 1 m square blocker 1 m above the plane, under a light at 3 m.
    quad(scene, [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]], [0, 0, 1], m)
    scene.add_light(vn.Light(position=(0, 0, 3), direction=(0, 0, -1), intensity=(100,) * 3,
                             fov=math.radians(150), radius=0.02))
    # Look at the floor only: camera below the blocker.
    scene.camera = ortho_top_camera(HALF, height=0.5)
    for mode in ("pcf", "pcss"):
        img, _ = render(renderer, scene, shadow_filter=mode)
        # umbra: the blocker's shadow spans |x| < 0.75 at z=0; sample well inside it
        r, c = pixel_of(0.2, 0.1, HALF, SIZE)
        lit_r, lit_c = pixel_of(2.5, 0.0, HALF, SIZE)
        assert img[r, c, 0] < 1e-3 * img[lit_r, lit_c, 0], mode
        assert img[lit_r, lit_c, 0] > 0.1
    img, _ = render(renderer, scene, shadow_filter="none")
    assert img[r, c, 0] > 0.1, "with shadows off the point under the blocker is lit"


def penumbra_width(img, threshold_lo=0.1, threshold_hi=0.9):
    """Width (in pixels) of the dark-to-lit transition along the middle row, right half."""
    line = img[SIZE // 2, SIZE // 2:, 0].astype(float)
    lit = np.median(line[-10:])
    v = line / lit
    lo = np.argmax(v > threshold_lo)
    hi = np.argmax(v > threshold_hi)
    return hi - lo


def blocker_scene(radius):
    scene, m = plane_scene(HALF)
    quad(scene, [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]], [0, 0, 1], m)
    scene.add_light(vn.Light(position=(0, 0, 3), direction=(0, 0, -1), intensity=(100,) * 3,
                             fov=math.radians(150), radius=radius))
    scene.camera = ortho_top_camera(2.0, height=0.5)
    return scene


def test_pcss_penumbra_widens_with_light_size(renderer):
    widths = []
    for radius in (0.02, 0.15, 0.4):
        img, _ = render(renderer, blocker_scene(radius), shadow_filter="pcss", shadow_map_size=2048)
        widths.append(penumbra_width(img))
    assert widths[0] < widths[1] < widths[2], widths
    # Geometry: full penumbra = 2 R (d_receiver - d_blocker) / d_blocker = 2R * (3-2)/2 m = R m,
    # 0.4 m = 12.9 px at 129 px over 4 m; a disc-shaped light's 10-90 % band is 0.69 of it: 8.9 px.
    expected = 0.69 * 0.4 * SIZE / 4.0
    assert 0.6 * expected < widths[2] < 1.4 * expected, (widths, expected)


def test_pcf_edge_is_hard(renderer):
    img, _ = render(renderer, blocker_scene(0.4), shadow_filter="pcf", shadow_map_size=2048)
    assert penumbra_width(img) <= 3


def test_background_is_world_color_and_transparent_film_has_zero_alpha(renderer):
    scene, _ = plane_scene(1.0)
    scene.world_color = (0.1, 0.2, 0.3)
    scene.camera = ortho_top_camera(3.0)
    img, _ = render(renderer, scene, size=32)
    assert np.allclose(img[0, 0], [0.1, 0.2, 0.3, 1.0], atol=1e-6)
    img, _ = render(renderer, scene, size=32, film_transparent=True)
    assert img[0, 0, 3] == 0.0
    assert img[16, 16, 3] == 1.0


def test_lights_only_change_does_not_reupload_geometry(renderer):
    scene, _ = plane_scene(HALF)
    scene.camera = ortho_top_camera(HALF)
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(10,) * 3, fov=2.0))
    _, first = render(renderer, scene, size=32)
    scene.clear_lights()
    scene.add_light(vn.Light(position=(1, 0, 2), intensity=(10,) * 3, fov=2.0))
    _, second = render(renderer, scene, size=32)
    assert first["uploaded"] and not second["uploaded"]
    assert second["shadow_maps"] == 1


def test_only_shadowed_lights_get_shadow_maps(renderer):
    scene, _ = plane_scene(HALF)
    scene.camera = ortho_top_camera(HALF)
    _, stats = render(renderer, scene, size=16)
    assert stats["shadow_maps"] == 0 and stats["memory_bytes"]["shadow_maps"] == 0
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(10,) * 3, fov=2.0, cast_shadow=False))
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(10,) * 3, fov=2.0))
    _, stats = render(renderer, scene, size=16, shadow_map_size=256)
    assert stats["shadow_maps"] == 1
    assert stats["memory_bytes"]["shadow_maps"] == 256 * 256 * 4


def cube_face_floor(renderer, light, frame_lights, size=64, view_half=2.0, **settings):
    """A floor seen from above at `size` pixels over 2 view_half, lit by `frame_lights` (the
    faces of one light); returns (image, x, y) of the pixel centres."""
    scene, _ = plane_scene(4.0)
    for l in frame_lights:
        scene.add_light(l)
    scene.camera = ortho_top_camera(view_half)
    img, _ = render(renderer, scene, size=size, **settings)
    rows, cols = np.mgrid[0:size, 0:size]
    x, y = world_of(rows, cols, view_half, size)
    return img, x, y


@pytest.mark.parametrize("light_xy", [(0.0, 0.0), (0.25, -0.5)])
@pytest.mark.parametrize("shadow_filter", ["none", "pcf"])
def test_point_light_cube_seams_light_each_point_once(renderer, light_xy, shadow_filter):
    """A point light is six 90-degree frusta (addon/export/light.py). A floor point on the seam of
    two faces (|dx| = |dy| exactly: pixel centres on a binary grid, the light at a grid offset)
    must be lit by exactly one of them: every floor pixel within 1 % of I cos / d^2. Before the
    tie-break both faces' inclusive frustum tests passed there: a one-pixel 2x diagonal."""
    intensity = 30.0
    light = (light_xy[0], light_xy[1], 1.0)
    lights = [vn.Light(position=light, direction=a, intensity=(intensity,) * 3, fov=math.pi / 2,
                       profile_axis=a, radius=0.0)
              for a in [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]]
    img, x, y = cube_face_floor(renderer, light, lights, shadow_filter=shadow_filter)
    dx, dy = x - light[0], y - light[1]
    assert (np.abs(dx) == np.abs(dy)).sum() >= 64, "the scene must put pixel centres on the seams"
    d2 = dx ** 2 + dy ** 2 + light[2] ** 2
    expected = 0.8 / math.pi * intensity * light[2] / d2 ** 1.5
    rel = np.abs(img[..., 0] / expected - 1.0)
    worst = np.unravel_index(np.argmax(rel), rel.shape)
    assert rel.max() < 0.01, (
        "worst %.3f at (%.4f, %.4f), %d pixels off by > 1 %%, %d of them on a seam"
        % (rel.max(), x[worst], y[worst], (rel > 0.01).sum(),
           ((rel > 0.01) & (np.abs(dx) == np.abs(dy))).sum()))


@pytest.mark.parametrize("turn_deg", [0.0, 30.0, 45.0])
@pytest.mark.parametrize("shadow_filter", ["none", "pcf"])
def test_area_light_hemicube_turned_about_its_axis_tiles_without_overlap(renderer, turn_deg,
                                                                          shadow_filter):
    """An area light is a hemicube around its frame (x, y, front) (addon/export/light.py); turned
    about its axis, its faces' frusta were squares around their own axes (lookAt with a world up):
    the front face's square no longer met the side faces', and 317 of 9216 floor pixels were lit
    twice or not at all at 30 degrees. With the shared frame every pixel is within 1 % of the
    Lambertian emitter's I cos(axis) cos / d^2."""
    t = math.radians(turn_deg)
    x = (math.cos(t), math.sin(t), 0.0)
    y = (-math.sin(t), math.cos(t), 0.0)
    front = (0.0, 0.0, -1.0)
    frame = (x, (-y[0], -y[1], -y[2]), front)  # (x, front x x, front): as the add-on builds it
    light = (0.1, 0.0, 1.0)
    intensity = 30.0
    neg = lambda v: tuple(-c for c in v)  # noqa: E731
    lights = [vn.Light(position=light, direction=a, intensity=(intensity,) * 3, fov=math.pi / 2,
                       profile_axis=front, profile_power=1.0, radius=0.0, frame=frame)
              for a in (front, x, neg(x), y, neg(y))]
    img, px, py = cube_face_floor(renderer, light, lights, size=96, view_half=3.0,
                                  shadow_filter=shadow_filter)
    d2 = (px - light[0]) ** 2 + (py - light[1]) ** 2 + light[2] ** 2
    cos = light[2] / np.sqrt(d2)
    expected = 0.8 / math.pi * intensity * cos * cos / d2
    rel = np.abs(img[..., 0] / expected - 1.0)
    assert rel.max() < 0.01, "worst %.3f, %d pixels off by > 1 %%" % (rel.max(), (rel > 0.01).sum())


def test_a_light_frame_must_hold_its_direction_and_be_orthonormal():
    with pytest.raises(ValueError, match="one of the frame's six axes"):
        vn.Light(direction=(1, 1, 0), fov=math.pi / 2, frame=np.eye(3))
    with pytest.raises(ValueError, match="orthonormal"):
        vn.Light(direction=(1, 0, 0), fov=math.pi / 2, frame=2 * np.eye(3))
    with pytest.raises(ValueError, match="90-degree"):
        vn.Light(direction=(1, 0, 0), fov=1.0, frame=np.eye(3))
    with pytest.raises(ValueError, match="3x3"):
        vn.Light(direction=(1, 0, 0), fov=math.pi / 2, frame=np.eye(4))
    assert vn.Light(direction=(0, -1, 0), fov=math.pi / 2, frame=np.eye(3)).frame[1] == (0, 1, 0)

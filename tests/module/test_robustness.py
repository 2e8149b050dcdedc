"""Bad input, numerical extremes and failure reporting of the native module."""
import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from native_scene import BUILD_PYTHON, ROOT, box, ortho_top_camera, plane_scene, quad, vn


def render(renderer, scene, size=48, **settings):
    st = vn.Settings()
    st.gi = False  # direct light only: these tests pin down spec 5.3.1-5.3.5
    for k, v in settings.items():
        setattr(st, k, v)
    img, stats = renderer.render(scene, st, size, size)
    return img, stats


@pytest.mark.parametrize("scale", [1e-4, 1e-3, 1.0, 1e3, 1e4, 1e5])
def test_scene_scale_does_not_change_the_image(renderer, scale):
    """Same scene at mm and km scale, light intensity scaled by scale^2: identical radiance, shadows
    included (the bias is measured in shadow-map texels, so it scales with the scene)."""
    def build(k):
        scene, m = plane_scene(5.0 * k)
        quad(scene, [[-0.5 * k, -0.5 * k, 1.0 * k], [0.5 * k, -0.5 * k, 1.0 * k],
                     [0.5 * k, 0.5 * k, 1.0 * k], [-0.5 * k, 0.5 * k, 1.0 * k]], [0, 0, 1], m)
        i = 100.0 * k * k
        scene.add_light(vn.Light(position=(0, 0, 3 * k), direction=(0, 0, -1), intensity=(i, i, i),
                                 fov=math.radians(150), radius=0.1 * k))
        view = np.eye(4)
        view[2, 3] = -0.5 * k
        near, far = 0.01 * k, 1.0 * k
        proj = np.diag([1 / (2.0 * k), 1 / (2.0 * k), -2 / (far - near), 1.0])
        proj[2, 3] = -(far + near) / (far - near)
        scene.camera = vn.Camera(view, proj, near, far, True)
        return scene
    ref, _ = render(renderer, build(1.0), shadow_filter="pcss")
    img, _ = render(renderer, build(scale), shadow_filter="pcss")
    assert np.isfinite(img).all()
    lit = ref[..., 0] > 0.5 * ref[..., 0].max()
    shadow = ref[..., 0] < 1e-4
    assert lit.sum() > 100 and shadow.sum() > 50
    # Penumbra pixels differ by their noise rotation (IGN hashes world positions), nothing else.
    rel = np.abs(img[lit, 0] - ref[lit, 0]) / ref[lit, 0]
    assert (rel < 2e-3).mean() > 0.95, np.sort(rel)[-10:]
    assert abs(img[..., 0].mean() - ref[..., 0].mean()) < 0.01 * ref[..., 0].mean()
    assert (img[shadow, 0] < 1e-3 * ref[..., 0].max()).mean() > 0.98


@pytest.mark.parametrize("intensity", [0.0, 1e-8, 1e12, 3.0e38])
def test_extreme_light_power_gives_finite_clamped_image(renderer, intensity):
    scene, _ = plane_scene(5.0)
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(intensity,) * 3, fov=2.0))
    scene.camera = ortho_top_camera(5.0)
    img, _ = render(renderer, scene)
    assert np.isfinite(img).all()
    assert img.max() <= 65504.0 and img.min() >= 0.0
    if intensity > 1e10:
        assert img[24, 24, 0] == 65504.0


@pytest.mark.parametrize("size", [16, 8192])
@pytest.mark.parametrize("mode", ["none", "pcf", "pcss"])
def test_shadow_settings_at_their_bounds(renderer, size, mode):
    scene, m = plane_scene(5.0)
    quad(scene, [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]], [0, 0, 1], m)
    scene.add_light(vn.Light(position=(0, 0, 3), intensity=(100,) * 3, fov=2.5, radius=1e3))
    scene.camera = ortho_top_camera(5.0)
    img, stats = render(renderer, scene, shadow_map_size=size, shadow_filter=mode,
                        pcss_light_size_scale=100.0, shadow_bias_constant=0.0, shadow_bias_normal=0.0)
    assert np.isfinite(img).all()
    assert stats["shadow_maps"] == (0 if mode == "none" else 1)


def test_settings_out_of_range_are_rejected_with_a_message(renderer):
    scene, _ = plane_scene(1.0)
    scene.camera = ortho_top_camera(1.0)
    st = vn.Settings()
    st.shadow_map_size = 4
    with pytest.raises(ValueError, match="shadow_map_size"):
        renderer.render(scene, st, 8, 8)
    with pytest.raises(ValueError, match="shadow_filter"):
        vn.Settings().shadow_filter = "soft"
    with pytest.raises(ValueError, match="image size"):
        renderer.render(scene, vn.Settings(), 0, 8)


def test_degenerate_geometry_is_skipped_not_crashed_on(renderer):
    scene, m = plane_scene(5.0)
    p = np.array([[0, 0, 1], [0, 0, 1], [1, 1, 1], [2, 2, 1]], np.float32)  # zero-area triangles
    n = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1]], np.float32)  # a zero-length normal
    scene.add_mesh(p, n, np.zeros((0, 2), np.float32), np.array([[0, 1, 2], [1, 2, 3]], np.uint32),
                   np.array([m, -1], np.int32))
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(10,) * 3, fov=2.0))
    scene.camera = ortho_top_camera(5.0)
    img, stats = render(renderer, scene)
    assert np.isfinite(img).all()
    assert stats["triangles"] == 2  # only the plane's two


def test_invalid_meshes_raise_value_errors():
    s = vn.Scene()
    p = np.zeros((3, 3), np.float32)
    n = np.tile(np.float32([[0, 0, 1]]), (3, 1))
    uv = np.zeros((0, 2), np.float32)
    tri = np.array([[0, 1, 2]], np.uint32)
    with pytest.raises(ValueError, match="outside"):
        s.add_mesh(p, n, uv, np.array([[0, 1, 3]], np.uint32), np.array([-1], np.int32))
    with pytest.raises(ValueError, match="material"):
        s.add_mesh(p, n, uv, tri, np.array([5], np.int32))
    bad = p.copy()
    bad[1, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        s.add_mesh(bad, n, uv, tri, np.array([-1], np.int32))
    with pytest.raises(ValueError, match="shape"):
        s.add_mesh(p[:, :2], n, uv, tri, np.array([-1], np.int32))
    with pytest.raises(ValueError):
        vn.Light(fov=3.14159)
    with pytest.raises(ValueError):
        vn.Light(intensity=(-1, 0, 0))
    with pytest.raises(ValueError):
        vn.Camera(np.eye(4), np.eye(4), 1.0, 0.5)
    with pytest.raises(ValueError):
        vn.Material(kd=(float("nan"), 0, 0))
    assert s.mesh_count == 0


def run_python(code, **env):
    e = dict(os.environ, PYTHONPATH=str(BUILD_PYTHON), **env)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=e,
                          capture_output=True, text=True, timeout=120)


def test_a_context_that_cannot_be_made_gives_one_clear_error():
    r = run_python("""
        import vct_native as vn
        try:
            vn.Renderer()
        except vn.ContextError as e:
            print("CONTEXT-ERROR", e)
    """, VCT_EGL_DEVICE="99")
    assert r.returncode == 0, r.stderr
    assert "CONTEXT-ERROR" in r.stdout
    assert "VCT_EGL_DEVICE=99" in r.stdout and "Tried" in r.stdout


@pytest.mark.parametrize("value", ["abc", "-1", "1x", " 0"])
def test_a_malformed_egl_device_is_refused_with_a_clear_message(value):
    """atoi read 'abc' as device 0 and '-1' as 'every device': a typo rendered on some GPU."""
    r = run_python("""
        import vct_native as vn
        try:
            vn.Renderer()
            print("RENDERER-MADE")
        except vn.ContextError as e:
            print("CONTEXT-ERROR", e)
    """, VCT_EGL_DEVICE=value)
    assert r.returncode == 0, r.stderr
    assert "RENDERER-MADE" not in r.stdout, r.stdout
    assert "CONTEXT-ERROR VCT_EGL_DEVICE='%s' is not valid" % value in r.stdout, r.stdout
    assert "surfaceless" in r.stdout


def test_surfaceless_platform_works_when_forced():
    r = run_python("""
        import vct_native as vn
        print(vn.Renderer().info()["device"])
    """, VCT_EGL_DEVICE="surfaceless")
    assert r.returncode == 0, r.stderr
    assert "surfaceless" in r.stdout


def test_shader_compile_error_names_file_and_line(tmp_path):
    src = ROOT / "shaders"
    for f in src.iterdir():
        (tmp_path / f.name).write_text(f.read_text())
    lines = (tmp_path / "shadows.glsl").read_text().splitlines()
    lines.insert(9, "this is not glsl;")  # becomes line 10 of shadows.glsl
    (tmp_path / "shadows.glsl").write_text("\n".join(lines) + "\n")
    r = run_python("""
        import vct_native as vn
        try:
            vn.Renderer()
        except RuntimeError as e:
            print("ERR", e)
    """, VCT_SHADER_DIR=str(tmp_path))
    assert r.returncode == 0, r.stderr
    assert "shadows.glsl:10" in r.stdout, r.stdout


def test_scene_snapshot_round_trips_and_rejects_foreign_files(renderer, tmp_path):
    scene, m = plane_scene(5.0)
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(10,) * 3, fov=2.0, radius=0.1))
    scene.camera = ortho_top_camera(5.0)
    st = vn.Settings()
    st.gi = False  # LDR moving averages depend on fragment order; direct light is exact
    st.shadow_filter = "pcf"
    path = tmp_path / "s.vctb"
    scene.save(str(path), st)
    loaded, st2 = vn.Scene.load(str(path))
    assert st2.shadow_filter == "pcf" and loaded.triangle_count == scene.triangle_count
    a, _ = renderer.render(scene, st, 32, 32)
    b, _ = renderer.render(loaded, st2, 32, 32)
    assert np.array_equal(a, b)
    (tmp_path / "bad.vctb").write_bytes(b"not a scene")
    with pytest.raises(RuntimeError, match="not a VCT scene"):
        vn.Scene.load(str(tmp_path / "bad.vctb"))
    bench = ROOT / "build" / "vct_bench"
    r = subprocess.run([str(bench), str(path), "--width", "64", "--height", "64", "--frames", "2"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert '"triangles": 2' in r.stdout


def test_truncated_or_corrupt_snapshots_raise_and_never_crash(tmp_path):
    """scene_io's loader on damaged copies of a real snapshot: every truncation, and bytes
    overwritten at random (counts, flags, enums, sizes), give an exception or a valid scene. The
    libFuzzer target (scripts/sanitize-and-fuzz.sh) searches further under ASan/UBSan."""
    scene, m = plane_scene(2.0)
    box(scene, (-0.5, -0.5, 0.0), (0.5, 0.5, 1.0), m)
    cut = scene.add_material(vn.Material(params_texture=np.full((2, 2, 4), 128, np.uint8), params_channels=7,
                                         alpha_threshold=0.5, uv_transform=((2, 0, 0.1), (0, 2, 0))))
    box(scene, (0.6, 0.6, 0.0), (0.9, 0.9, 0.3), cut)
    scene.add_light(vn.Light(position=(0, 0, 2), intensity=(10,) * 3, fov=2.0, radius=0.1))
    scene.camera = ortho_top_camera(2.0)
    good = tmp_path / "good.vctb"
    scene.save(str(good), vn.Settings())
    data = good.read_bytes()
    bad = tmp_path / "bad.vctb"
    for n in range(0, len(data), 5):
        bad.write_bytes(data[:n])
        with pytest.raises((RuntimeError, ValueError)):
            vn.Scene.load(str(bad))
    rng = np.random.default_rng(7)
    loaded = 0
    for _ in range(300):
        b = bytearray(data)
        for pos in rng.integers(8, len(b), size=int(rng.integers(1, 4))):
            b[pos] = int(rng.choice([0x00, 0x02, 0x7F, 0xFF, int(rng.integers(0, 256))]))
        bad.write_bytes(bytes(b))
        try:
            s, _ = vn.Scene.load(str(bad))
            loaded += 1
            assert s.triangle_count >= 0
        except (RuntimeError, ValueError):
            pass
    assert loaded < 300  # (most damage is caught; what loads is a valid scene)

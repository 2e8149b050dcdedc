"""Read-back of the image (docs/native-api.md "Read-back"): the non-finite clean-up on the GPU,
the half-float read-back and the pipelined render_async / poll / wait.

Expected values come from outside the code under test: IEEE float semantics (numpy's
isfinite, numpy's own float32 -> float16 rounding), the same render without the poison, and the
synchronous render() for the pipelined one.
"""
import numpy as np
import pytest
from native_scene import add_point_light, box, ortho_top_camera, plane_scene, quad, settings, vn

SIZE = 48


def lit_plane():
    s, m = plane_scene(half=2.0)
    box(s, (-0.5, -0.5, 0.0), (0.5, 0.5, 1.0), m)
    add_point_light(s, (1.0, -1.0, 3.0), 30.0)
    s.world_color = (0.1, 0.2, 0.3)
    s.camera = ortho_top_camera(2.5)
    return s


def fast(**kw):
    return settings(voxel_resolution=16, diffuse_cones=1, bounces=1, shadow_map_size=256, **kw)


# (x, y, w, h, value): NaN, +Inf and -Inf rectangles (the renderer's own shading clamps, so a
# test hook writes them after shading, where a broken pass or the HUD would leave them).
POISON = [(3, 5, 4, 2, float("nan")), (20, 30, 3, 3, float("inf")), (40, 0, 8, 1, float("-inf"))]


def poisoned_mask():
    mask = np.zeros((SIZE, SIZE), bool)
    for x, y, w, h, _v in POISON:
        mask[y:y + h, x:x + w] = True  # row 0 = bottom, as the image
    return mask


def test_nonfinite_cleaned_on_gpu_and_counted(renderer):
    scene, st = lit_plane(), fast()
    clean, clean_stats = renderer.render(scene, st, SIZE, SIZE)
    assert clean_stats["nonfinite_pixels"] == 0
    renderer.debug_poison = POISON
    try:
        img, stats = renderer.render(scene, st, SIZE, SIZE)
        half, half_stats = renderer.render(scene, st, SIZE, SIZE, half=True)
    finally:
        renderer.debug_poison = []
    mask = poisoned_mask()
    for image, s in ((img, stats), (half, half_stats)):
        assert np.isfinite(image).all()
        assert s["nonfinite_pixels"] == int(mask.sum())
        assert (image[mask] == 0).all()  # every channel of a poisoned pixel: NaN/Inf -> 0
    # Pixels that were finite are exactly as without the poison.
    np.testing.assert_array_equal(img[~mask], clean[~mask])
    again, again_stats = renderer.render(scene, st, SIZE, SIZE)
    assert again_stats["nonfinite_pixels"] == 0
    np.testing.assert_array_equal(again, clean)


def test_render_passes_stay_finite_with_poison(renderer):
    scene, st = lit_plane(), fast()
    renderer.debug_poison = POISON
    try:
        img, stats = renderer.render(scene, st, SIZE, SIZE, ["depth", "normal", "diffuse_direct", "ao"])
    finally:
        renderer.debug_poison = []
    assert np.isfinite(img).all()
    for name, p in stats["passes"].items():
        assert np.isfinite(p).all(), name
        assert p.shape[:2] == (SIZE, SIZE)


def test_half_readback_equals_float_within_rounding(renderer):
    scene, st = lit_plane(), fast()
    full, _ = renderer.render(scene, st, 64, 40)
    half, stats = renderer.render(scene, st, 64, 40, half=True)
    assert half.dtype == np.float16 and half.shape == (40, 64, 4) and full.dtype == np.float32
    assert stats["nonfinite_pixels"] == 0
    # The GL's float32 -> float16 conversion may round to nearest or towards zero: within one
    # float16 ulp of numpy's round-to-nearest of the same values (2^-10 relative, subnormals 2^-24).
    ref = full.astype(np.float16).astype(np.float64)
    got = half.astype(np.float64)
    ulp = np.maximum(np.abs(ref) * 2.0 ** -10, 2.0 ** -24)
    assert (np.abs(got - ref) <= ulp).all()
    assert np.ptp(got[..., :3]) > 0.1  # an image, not a constant


def test_half_readback_clamps_to_float16_range(renderer):
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0, 0, 0), ks=(0, 0, 0), f0=0.0, emission=(1e6, 1e6, 1e6)))
    quad(s, [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [0, 0, 1], m)
    s.world_color = (0, 0, 0)
    s.camera = ortho_top_camera(0.5)
    half, _ = renderer.render(s, fast(gi=False), 8, 8, half=True)
    assert np.isfinite(half).all()
    assert (half[..., :3] == np.float16(65504.0)).all()


def test_pipelined_frames_equal_synchronous(renderer):
    scene, st = lit_plane(), fast(progressive=True)
    cams = [ortho_top_camera(2.5, center=(dx, 0.0)) for dx in (0.0, 0.3, -0.2)]
    # Synchronous reference on a scene of its own (the same content).
    ref_scene = lit_plane()
    refs = []
    for cam in cams:
        ref_scene.camera = cam
        refs.append(renderer.render(ref_scene, st, SIZE, SIZE, half=True)[0])
    assert not renderer.in_flight
    got = []
    scene.camera = cams[0]
    renderer.render_async(scene, st, SIZE, SIZE, half=True)
    for cam in cams[1:] + [None]:
        assert renderer.in_flight
        with pytest.raises(RuntimeError):
            renderer.render_async(scene, st, SIZE, SIZE)  # one frame in flight at a time
        img, stats = renderer.wait()
        got.append(img)
        if cam is not None:
            scene.camera = cam
            renderer.render_async(scene, st, SIZE, SIZE, half=True)
    assert not renderer.in_flight and renderer.poll() is None
    for a, b in zip(got, refs):
        np.testing.assert_array_equal(a, b)


def test_async_frame_keeps_the_scene_it_started_with(renderer):
    """A change made while a frame is in flight (copy-on-write) reaches the next frame only."""
    scene, st = lit_plane(), fast()
    before, _ = renderer.render(scene, st, SIZE, SIZE)
    renderer.render_async(scene, st, SIZE, SIZE)
    scene.clear_lights()  # while it renders
    scene.world_color = (0.0, 0.0, 0.0)
    img = None
    while img is None:
        res = renderer.poll()
        img = None if res is None else res[0]
    np.testing.assert_array_equal(img, before)
    after, _ = renderer.render(scene, st, SIZE, SIZE)
    assert after[..., :3].max() < before[..., :3].max() * 0.5


def test_async_errors_raise_from_wait(renderer):
    scene = lit_plane()
    with pytest.raises(ValueError):
        renderer.render_async(scene, fast(), SIZE, SIZE, ["no_such_pass"])  # checked before it starts
    bad = fast(debug_view="albedo")
    renderer.render_async(scene, bad, SIZE, SIZE, ["depth"])  # passes need debug_view 'full'
    with pytest.raises(ValueError):
        renderer.wait()
    assert not renderer.in_flight


def test_sample_counts_follow_the_settings(renderer):
    """vct_bench's texel-rate count (VCT_COUNT_SAMPLES shaders): the image is the normal shaders'
    one, each anisotropic lookup is three samples (one per face, spec Listing 15; a cone that
    leaves through a closed side of the content box reads one more, the closing face), every
    traced surface pixel issues at least one lookup per cone, and passes that do not run count
    nothing."""
    scene = lit_plane()
    base = dict(voxel_resolution=16, shadow_map_size=256, diffuse_cones=5)
    st = settings(bounces=1, indirect_specular=False, **base)
    plain, plain_stats = renderer.render(scene, st, SIZE, SIZE, ["depth"])
    assert "samples" not in plain_stats
    renderer.count_samples = True
    try:
        img, stats = renderer.render(scene, st, SIZE, SIZE, ["depth"])
        spec = renderer.render(scene, settings(bounces=1, indirect_specular=True, **base), SIZE, SIZE)[1]
        bounce = renderer.render(scene, settings(bounces=2, **base), SIZE, SIZE)[1]  # voxels for 2 bounces
        reused = renderer.render(scene, settings(bounces=2, **base), SIZE, SIZE)[1]  # converged: reused
        sub = renderer.render(scene, settings(bounces=1, gi_subsample=2, **base), SIZE, SIZE)[1]
    finally:
        renderer.count_samples = False
    np.testing.assert_allclose(img, plain, rtol=1e-5, atol=1e-6)
    n = stats["samples"]
    surface_pixels = int((stats["passes"]["depth"][..., 0] < 1e9).sum())
    assert surface_pixels > 0
    assert n["deferred_diffuse"] >= 3 * 5 * surface_pixels
    assert n["deferred_specular"] == 0 and n["gather_diffuse"] == 0 and n["bounce"] == 0
    assert spec["samples"]["deferred_specular"] >= 3 * surface_pixels
    assert sub["samples"]["deferred_diffuse"] == 0 and sub["samples"]["gather_diffuse"] > 0
    # a still runs its bounce pass when its voxels are new, and none once they have converged
    assert bounce["voxelized"] and bounce["samples"]["bounce"] > 0
    assert not reused["voxelized"] and reused["samples"]["bounce"] == 0

"""Voxel cone traced global illumination (spec 5.3.6) on the real GL context. Grids stay small
(16-64 voxels) so the suite runs in seconds on llvmpipe."""
import math

import numpy as np
import pytest
from native_scene import box, ortho_camera, ortho_top_camera, pixel_of, plane_scene, quad, relmse, settings, vn

SIZE = 64


def cornell(red=(0.8, 0.05, 0.05), white=0.75, light_intensity=30.0):
    """A 2 m room open towards +y... closed on 5 sides: red wall at x = -1, white elsewhere; a spot
    under the ceiling pointing down. Camera: ortho, looking along +y through the open side."""
    s = vn.Scene()
    w = s.add_material(vn.Material(kd=(white,) * 3, ks=(0, 0, 0), f0=0.0))
    r = s.add_material(vn.Material(kd=red, ks=(0, 0, 0), f0=0.0))
    quad(s, [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [0, 0, 1], w)      # floor
    quad(s, [[-1, -1, 2], [-1, 1, 2], [1, 1, 2], [1, -1, 2]], [0, 0, -1], w)     # ceiling
    quad(s, [[-1, 1, 0], [1, 1, 0], [1, 1, 2], [-1, 1, 2]], [0, -1, 0], w)       # back wall
    quad(s, [[-1, -1, 0], [-1, 1, 0], [-1, 1, 2], [-1, -1, 2]], [1, 0, 0], r)    # red left wall
    quad(s, [[1, -1, 0], [1, -1, 2], [1, 1, 2], [1, 1, 0]], [-1, 0, 0], w)       # right wall
    s.add_light(vn.Light(position=(0, 0, 1.95), direction=(0, 0, -1), intensity=(light_intensity,) * 3,
                         fov=math.radians(150), cone_cos=math.cos(math.radians(70)), radius=0.05))
    s.world_color = (0.0, 0.0, 0.0)
    view = np.array([[1, 0, 0, 0], [0, 0, 1, -1], [0, -1, 0, -5], [0, 0, 0, 1]], float)  # eye (0,-5,1) looking +y
    s.camera = ortho_camera(view, 1.05, 0.1, 10.0)
    return s


def test_ao_floor_alone_is_unoccluded_and_darker_next_to_a_box(renderer):
    st = settings(debug_view="ao", indirect_diffuse=False, indirect_specular=False,
                  ambient_occlusion=True, voxel_resolution=32)
    scene, m = plane_scene(4.0)
    scene.camera = ortho_top_camera(4.0)
    img, stats = renderer.render(scene, st, SIZE, SIZE)
    assert stats["memory_bytes"].get("voxel_opacity", 0) > 0
    assert "voxel_radiance" not in stats["memory_bytes"], "AO-only needs no emittance grid"
    floor_ao = img[8:-8, 8:-8, 0]
    assert floor_ao.min() > 0.97, floor_ao.min()

    scene, m = plane_scene(4.0)
    box(scene, (-0.5, -0.5, 0.0), (0.5, 0.5, 1.0), m)
    scene.camera = ortho_top_camera(4.0)
    img, _ = renderer.render(scene, st, SIZE, SIZE)
    near = img[pixel_of(0.75, 0.0, 4.0, SIZE)][0]
    far = img[pixel_of(3.0, 0.0, 4.0, SIZE)][0]
    # measured on llvmpipe, 32 voxels: 0.90 at 0.25 m from the 1 m box, 1.0 at 2.5 m
    assert near < far - 0.05, (near, far)
    assert far > 0.95


def mean_brightness(renderer, scene, **kw):
    st = settings(voxel_resolution=32, diffuse_cones=9, **kw)
    img, stats = renderer.render(scene, st, SIZE, SIZE)
    assert np.isfinite(img).all()
    return img[..., :3].mean(), img, stats


def test_bounces_brighten_with_shrinking_increments_and_bounded_energy(renderer):
    scene = cornell()
    means = [mean_brightness(renderer, scene, bounces=b, indirect_specular=False)[0] for b in range(4)]
    inc = np.diff(means)
    assert (inc > 0).all(), means
    assert inc[1] < inc[0] and inc[2] < inc[1], means
    # Energy: with albedo <= 0.8 each bounce carries at most 0.8 of the one before (geometric bound),
    # so all indirect light together stays below direct * 0.8 / (1 - 0.8).
    assert inc[1] <= 0.8 * inc[0] * 1.05 and inc[2] <= 0.8 * inc[1] * 1.05, inc
    assert means[3] - means[0] < means[0] * 4.0


def test_colour_bleeding_reddens_the_white_wall_next_to_the_red_one(renderer):
    scene = cornell()
    _, off, _ = mean_brightness(renderer, scene, gi=False)
    # HDR: the directly lit walls exceed 1, which LDR emittance would clip.
    _, on, _ = mean_brightness(renderer, scene, bounces=1, indirect_specular=False, emittance_mode="hdr")
    # the white back wall next to the red wall (x = -0.9 .. -0.7 m), middle height
    region = (slice(SIZE // 2 - 8, SIZE // 2 + 8), slice(3, 10))
    ratio_off = off[region][..., 0].mean() / max(off[region][..., 1].mean(), 1e-6)
    ratio_on = on[region][..., 0].mean() / max(on[region][..., 1].mean(), 1e-6)
    assert abs(ratio_off - 1.0) < 1e-3
    # measured: 1.06-1.09 with direct light included (the indirect part alone is ~2x redder)
    assert ratio_on > 1.04, ratio_on


def test_debug_views_render_and_differ(renderer):
    scene = cornell()
    views = {}
    for view in ("full", "direct", "ao", "indirect_diffuse", "indirect_specular", "albedo", "normal"):
        _, img, _ = mean_brightness(renderer, scene, debug_view=view, bounces=1)
        views[view] = img
    full, direct = views["full"][..., :3], views["direct"][..., :3]
    ind = views["indirect_diffuse"][..., :3]
    assert full.mean() > direct.mean()
    assert ind.mean() > 0.0
    assert np.allclose(full, direct + ind + views["indirect_specular"][..., :3], atol=2e-3)
    assert 0.0 < views["ao"][..., 0].mean() <= 1.0


def test_emittance_modes_agree_in_range_and_hdr_keeps_bright_values(renderer):
    grids = {}
    for mode in ("ldr", "chdr", "hdr"):
        scene = cornell(light_intensity=3.0)  # in range: emittance well below 1
        # one bounce: the grid holds what voxelization injected (bounce passes are RGBA16F)
        renderer.render(scene, settings(emittance_mode=mode, voxel_resolution=16, bounces=1), 16, 16)
        grids[mode] = renderer.read_voxels("radiance", 0)
    occupied = grids["hdr"][..., 3] > 0
    assert occupied.sum() > 100
    for mode in ("ldr", "chdr"):
        assert (grids[mode][..., 3] > 0).sum() == occupied.sum(), mode
    hdr = grids["hdr"][occupied][:, :3]
    # HDR's exact integer sums are the reference mean of each face's fragments. LDR: an 8-bit
    # moving average; CHDR: a moving average of 7-bit mantissas with a shared scale (each step
    # rounds by <= 0.8 % of the face's brightest channel). Not Listing 9's max: that kept the
    # brightest fragment (the atrium's injected light +20 %; docs/gi.md "CHDR").
    for mode in ("ldr", "chdr"):
        got = grids[mode][occupied][:, :3]
        assert np.abs(got - hdr).max() < 0.03, mode
        assert np.abs(got.mean() - hdr.mean()) < 0.005 * hdr.mean() + 1e-4, (mode, got.mean(), hdr.mean())

    bright = {}
    for mode in ("ldr", "hdr"):
        renderer.render(cornell(light_intensity=3000.0),
                        settings(emittance_mode=mode, voxel_resolution=16, bounces=1), 16, 16)
        bright[mode] = renderer.read_voxels("radiance", 0)
    assert bright["ldr"][..., :3].max() <= 1.0
    assert bright["hdr"][..., :3].max() > 5.0


@pytest.mark.parametrize("mode", ["ldr", "chdr", "hdr"])
def test_a_voxel_face_holds_the_mean_of_its_surfaces_not_the_brightest(renderer, mode):
    """A floor of emissive and black strips, two to a voxel (emission 0.8 and 0, equal widths,
    the same fragments each): every floor voxel face emits their mean, 0.4 — what a cone sees
    of the floor from afar, and what Cycles' diffuse bounce off it averages. Listing 9's CHDR
    kept the brightest fragment (0.8)."""
    s = vn.Scene()
    hot = s.add_material(vn.Material(kd=(0, 0, 0), ks=(0, 0, 0), f0=0.0, emission=(0.8, 0.8, 0.8)))
    dark = s.add_material(vn.Material(kd=(0, 0, 0), ks=(0, 0, 0), f0=0.0))
    n_strips, half = 32, 1.0
    w = 2 * half / n_strips
    for i in range(n_strips):
        x0 = -half + i * w
        quad(s, [[x0, -half, 0], [x0 + w, -half, 0], [x0 + w, half, 0], [x0, half, 0]], [0, 0, 1],
             hot if i % 2 == 0 else dark)
    box(s, (-half, -half, 0.5), (-half + 0.1, -half + 0.1, 0.6), dark)  # gives the grid height
    s.world_color = (0.0, 0.0, 0.0)
    s.camera = ortho_top_camera(half)
    renderer.render(s, settings(emittance_mode=mode, voxel_resolution=16, bounces=1, ambient_occlusion=False), 8, 8)
    grid = renderer.read_voxels("radiance", 0)
    info = renderer.voxel_grid()
    assert info["voxel_size"] == pytest.approx(2 * w, rel=1e-3)  # two strips a voxel
    up = grid[5]  # the +z face: the floor's side
    z0 = int(round((0.0 - info["origin"][2]) / info["voxel_size"] - 0.5))
    floor = up[max(z0, 0):z0 + 2][..., 1:-1, 1:-1, :].reshape(-1, 4)  # the floor's voxels (inner part)
    floor = floor[floor[:, 3] > 0.5]
    assert len(floor) >= 100
    radiance = floor[:, :3] / floor[:, 3:4]
    assert np.abs(radiance - 0.4).max() < 0.02, (mode, radiance.min(), radiance.max())


def test_hdr_voxelization_is_deterministic(renderer):
    runs = []
    for _ in range(3):
        renderer.render(cornell(), settings(emittance_mode="hdr", voxel_resolution=32), 16, 16)
        runs.append(renderer.read_voxels("radiance", 0))
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[1], runs[2])


def thin_strip_scene(width):
    """A long strip `width` wide lying diagonally in the XY plane at z = 0 (a wall seen from above)."""
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.5,) * 3, ks=(0, 0, 0)))
    d = np.array([1.0, 1.0, 0.0]) / math.sqrt(2)
    n = np.array([-d[1], d[0], 0.0])
    a, b = -3.0 * d, 3.0 * d
    h = 0.5 * width * n
    quad(s, [a - h, b - h, b + h, a + h], [0, 0, 1], m)
    # a frame so the grid is 8 m wide whatever the strip is
    quad(s, [[-4, -4, -0.5], [-3.9, -4, -0.5], [-3.9, -3.9, -0.5], [-4, -3.9, -0.5]], [0, 0, 1], m)
    quad(s, [[3.9, 3.9, 0.5], [4, 3.9, 0.5], [4, 4, 0.5], [3.9, 4, 0.5]], [0, 0, 1], m)
    s.camera = ortho_top_camera(4.0)
    return s


def test_software_conservative_rasterization_closes_thin_walls(renderer):
    voxel = 8.0 / 32  # no margin on the longest axis
    counts, coverage = {}, {}
    for mode in ("off", "software"):
        st = settings(voxel_resolution=32, raster_mode=mode, debug_view="ao", indirect_diffuse=False,
                      indirect_specular=False)
        renderer.render(thin_strip_scene(0.1 * voxel), st, 16, 16)
        grid = renderer.read_voxels("opacity", 0)
        face = grid[5, :, :, :, 3]  # +z face: the strip's normal
        counts[mode] = int((face > 0).sum())
        coverage[mode] = float(face.sum())
    # The diagonal crosses ~2 * 6 m / (voxel * sqrt 2) voxels; conservatively all of them.
    expected = 6.0 * math.sqrt(2) / voxel
    assert counts["software"] >= expected, counts
    assert counts["off"] < 0.5 * counts["software"], counts
    # Each voxel holds the strip's exact area there (coverage is fractional, not 0/1): in all,
    # the strip's 6 m x 0.1 voxels and the two 0.1 m frame squares, in voxel faces.
    area = 6.0 * 0.1 / voxel + 2 * (0.1 / voxel) ** 2
    assert abs(coverage["software"] / area - 1.0) < 0.05, (coverage, area)


def test_hardware_conservative_falls_back_to_software_with_a_warning(renderer):
    st = settings(voxel_resolution=16, raster_mode="hardware")
    _, stats = renderer.render(cornell(), st, 16, 16)
    if renderer.info()["conservative_raster"] == "1":
        pytest.skip("this GPU has hardware conservative rasterization")
    assert any("conservative" in w for w in stats["warnings"]), stats["warnings"]


def test_only_needed_voxel_textures_are_allocated(renderer):
    scene = cornell()
    _, stats = renderer.render(scene, settings(gi=False), 16, 16)
    assert not any(k.startswith("voxel_") for k in stats["memory_bytes"])
    _, stats = renderer.render(scene, settings(bounces=1, emittance_mode="ldr", voxel_resolution=16), 16, 16)
    mem = stats["memory_bytes"]
    assert "voxel_radiance" in mem and "voxel_normal" not in mem and "voxel_emittance_hdr_sums" not in mem
    assert "voxel_opacity" not in mem, "the radiance grid's alpha is the opacity"
    _, stats = renderer.render(scene, settings(bounces=3, emittance_mode="hdr", voxel_resolution=16), 16, 16)
    mem = stats["memory_bytes"]
    assert {"voxel_normal", "voxel_albedo", "voxel_radiance_bounce", "voxel_emittance_hdr_sums"} <= set(mem)
    # 16^3 grid, 6 faces, RGBA16F with mips: 6 * 16^3 * 8 * (1 + 1/8 + 1/64 + ...)
    assert mem["voxel_radiance"] == sum(6 * (16 >> l) ** 3 * 8 for l in range(5))


def test_revoxelizes_only_when_inputs_change(renderer):
    scene = cornell()
    st = settings(voxel_resolution=16)
    _, a = renderer.render(scene, st, 16, 16)
    _, b = renderer.render(scene, st, 32, 32)   # another image size: same voxels
    assert a["voxelized"] and not b["voxelized"]
    scene.clear_lights()
    scene.add_light(vn.Light(position=(0, 0, 1.9), intensity=(10,) * 3, fov=2.0))
    _, c = renderer.render(scene, st, 16, 16)   # a light changed: re-voxelize
    assert c["voxelized"]
    st.voxel_resolution = 32
    _, d = renderer.render(scene, st, 16, 16)
    assert d["voxelized"] and d["voxel_dims"] == (32, 32, 32)


@pytest.mark.parametrize("scale", [1e-3, 1e3])
def test_gi_is_scale_invariant(renderer, scale):
    def scaled(k):
        s = vn.Scene()
        w = s.add_material(vn.Material(kd=(0.75,) * 3, ks=(0, 0, 0), f0=0.0))
        r = s.add_material(vn.Material(kd=(0.8, 0.05, 0.05), ks=(0, 0, 0), f0=0.0))
        quad(s, (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) * k).tolist(), [0, 0, 1], w)
        quad(s, (np.array([[-1, -1, 0], [-1, 1, 0], [-1, 1, 2], [-1, -1, 2]]) * k).tolist(), [1, 0, 0], r)
        s.add_light(vn.Light(position=(0, 0, 1.9 * k), intensity=(30 * k * k,) * 3, fov=2.5, radius=0.05 * k))
        s.camera = ortho_top_camera(1.0 * k, height=3.0 * k)
        return s
    st = settings(voxel_resolution=32, bounces=1, indirect_specular=False)
    ref, _ = renderer.render(scaled(1.0), st, 32, 32)
    img, _ = renderer.render(scaled(scale), st, 32, 32)
    assert np.isfinite(img).all()
    assert abs(img[..., :3].mean() - ref[..., :3].mean()) < 0.02 * ref[..., :3].mean()


def test_gi_settings_at_their_bounds_give_finite_images(renderer):
    scene = cornell(light_intensity=1e6)
    for kw in [dict(voxel_resolution=16, diffuse_cones=1, step_scale=4.0, opacity_threshold=1.0),
               dict(voxel_resolution=16, diffuse_cones=16, step_scale=0.05, mip_bias=8.0, max_distance=0.01),
               dict(voxel_resolution=16, emittance_mode="chdr", bounces=4, mip_bias=-8.0),
               dict(voxel_resolution=16, emittance_mode="hdr", bounces=2, specular_aperture_max=2.9)]:
        img, _ = renderer.render(scene, settings(**kw), 16, 16)
        assert np.isfinite(img).all() and img.max() <= 65504.0, kw
    with pytest.raises(ValueError, match="voxel_resolution"):
        renderer.render(scene, settings(voxel_resolution=8), 16, 16)
    with pytest.raises(ValueError, match="diffuse_cones"):
        renderer.render(scene, settings(diffuse_cones=7), 16, 16)


@pytest.mark.parametrize("view", ["voxel_opacity", "voxel_emittance", "voxel_normal"])
def test_voxel_visualization_draws_voxel_faces(renderer, view):
    scene = cornell()
    img, stats = renderer.render(scene, settings(voxel_resolution=16, debug_view=view, emittance_mode="hdr"), 32, 32)
    assert "voxel_debug" in stats["timings_ms"]
    assert np.isfinite(img).all()
    covered = (np.abs(img[..., :3] - 0.0).sum(-1) > 1e-4).mean()
    assert covered > 0.5, covered  # the back wall's voxels fill most of the view
    if view == "voxel_normal":
        # the back wall faces -y: encoded normal (0.5, 0, 0.5)
        assert np.allclose(img[16, 16, :3], [0.5, 0.0, 0.5], atol=0.02)
    if view != "voxel_emittance":
        return
    # coarser mips: bigger voxels with pre-filtered values
    img2, _ = renderer.render(scene, settings(voxel_resolution=16, debug_view=view, emittance_mode="hdr",
                                              voxel_debug_mip=2), 32, 32)
    assert not np.array_equal(img, img2)


def test_progressive_bounces_converge_one_pass_per_frame_without_dropping_back(renderer):
    scene = cornell()
    target = 3
    st = settings(voxel_resolution=16, bounces=target, emittance_mode="hdr", progressive=True,
                  indirect_specular=False)
    frames = [renderer.render(scene, st, 32, 32) for _ in range(4)]
    done = [f[1]["bounces_done"] for f in frames]
    conv = [f[1]["converged"] for f in frames]
    assert done == [1, 2, 3, 3] and conv == [False, False, True, True], (done, conv)
    means = [f[0][..., :3].mean() for f in frames]
    assert means[0] < means[1] < means[2] and means[3] == means[2]
    assert not frames[3][1]["voxelized"], "converged: no more voxel work"
    # The same light through the final-render path gives the same image.
    final, stats = renderer.render(scene, settings(voxel_resolution=16, bounces=target, emittance_mode="hdr",
                                                   indirect_specular=False), 32, 32)
    assert stats["converged"] and stats["bounces_done"] == target
    assert np.allclose(final, frames[3][0], rtol=1e-5, atol=1e-6)
    # A light change re-voxelizes, but the display keeps the last complete result (three grids)
    # until the new chain is complete: brightness does not fall back to one bounce.
    for _ in range(3):  # back on the progressive path (re-allocated for three grids): converge
        _, stats = renderer.render(scene, st, 32, 32)
    assert stats["converged"]
    scene.clear_lights()
    scene.add_light(vn.Light(position=(0.2, 0, 1.9), direction=(0, 0, -1), intensity=(30,) * 3,
                             fov=math.radians(150), cone_cos=math.cos(math.radians(70))))
    img, s1 = renderer.render(scene, st, 32, 32)
    assert s1["voxelized"] and not s1["converged"] and s1["bounces_done"] == target
    assert img[..., :3].mean() > 0.9 * means[2]
    _, s2 = renderer.render(scene, st, 32, 32)
    _, s3 = renderer.render(scene, st, 32, 32)
    assert s3["converged"]
    assert s1["memory_bytes"]["voxel_radiance_bounce"] == 2 * s1["memory_bytes"]["voxel_radiance"]


def cornell_with_block(x):
    """cornell() with a bright white block standing on the floor at x (0.5 m, under the spot)."""
    s = cornell(light_intensity=60.0)
    w = s.add_material(vn.Material(kd=(0.9,) * 3, ks=(0, 0, 0), f0=0.0))
    box(s, (x - 0.25, -0.25, 0.0), (x + 0.25, 0.25, 0.5), w)
    return s


def converged(r, scene, st, frames):
    """The image after `frames` renders of a 32 x 32 view, which must have converged by then."""
    for _ in range(frames):
        img, stats = r.render(scene, st, 32, 32)
    assert stats["converged"], stats
    return img


@pytest.mark.parametrize("progressive", [False, True])
def test_bounces_keep_nothing_of_the_last_voxelization(renderer, progressive):
    """The bounce passes write only the voxel faces that hold a surface (a list the fix-up
    builds); the faces without one must hold 0 in every grid a bounce writes, not the light of
    an earlier voxelization. Expected: a renderer that never saw the earlier scene (a new one),
    rendering the same scene by the same passes: relMSE <= 1e-6. The grid is fixed so that both
    scenes voxelize into the same grids (the renderer keeps them while their size is the same)."""
    st = settings(voxel_resolution=32, bounces=3, emittance_mode="hdr", progressive=progressive,
                  indirect_specular=False, grid_override=True, grid_min=(-1.1, -1.1, -0.1),
                  grid_max=(1.1, 1.1, 2.1))
    frames = 4 if progressive else 1  # (progressive: one bounce pass a frame, until converged)
    before = converged(renderer, cornell_with_block(-0.5), st, frames)
    converged(renderer, cornell_with_block(0.0), st, frames)  # (progressive: so that all three grids held light)
    moved = converged(renderer, cornell_with_block(0.5), st, frames)
    fresh = converged(vn.Renderer(), cornell_with_block(0.5), st, frames)
    err = relmse(moved, fresh)
    assert err <= 1e-6, err
    assert relmse(before, fresh) > 1e-3  # the move is visible


@pytest.mark.parametrize("mode,progressive", [("chdr", True), ("ldr", False), ("hdr", False)])
def test_voxelization_clears_every_attribute_of_the_last_one(monkeypatch, mode, progressive):
    """Each voxelization starts from zeroed attribute textures (coverage, emittance, normal,
    albedo; surface point and material when progressive), by glClearTexImage on llvmpipe and by
    a compute pass on GPUs (voxel_clear.comp: glClearTexImage of these 3D textures ran at ~55
    GB/s on an H200). VCT_COMPUTE_CLEARS=1 runs the compute path here: a block moved in a fixed
    grid must render as a new renderer (glClearTexImage) renders the moved scene alone,
    relMSE <= 1e-6; a clear that missed part of a texture would leave the block's old voxels."""
    st = settings(voxel_resolution=32, bounces=2, emittance_mode=mode, progressive=progressive,
                  indirect_specular=False, grid_override=True, grid_min=(-1.1, -1.1, -0.1),
                  grid_max=(1.1, 1.1, 2.1))
    frames = 3 if progressive else 1
    monkeypatch.setenv("VCT_COMPUTE_CLEARS", "1")
    compute = vn.Renderer()
    monkeypatch.setenv("VCT_COMPUTE_CLEARS", "0")
    before = converged(compute, cornell_with_block(-0.5), st, frames)
    moved = converged(compute, cornell_with_block(0.5), st, frames)
    fresh = converged(vn.Renderer(), cornell_with_block(0.5), st, frames)
    assert relmse(moved, fresh) <= 1e-6, relmse(moved, fresh)
    assert relmse(before, fresh) > 1e-3  # the move is visible


@pytest.mark.parametrize("cones", [5, 9])
def test_bounce_pass_per_cone_equals_per_face(monkeypatch, cones):
    """The bounce pass's two list variants (voxel_bounce.comp): one invocation per cone with
    the cones summed in shared memory (GPUs) and one per face (llvmpipe) gather the same light.
    VCT_BOUNCE_PER_CONE=1 runs the GPUs' variant here; it must render as the per-face one,
    relMSE <= 1e-6 (both sum the same cones in the same order). A work group that lost faces
    (a dispatch sized for the other variant's blocks per group, a round that skipped a face)
    leaves them without their bounce light, which the 2-bounce image shows."""
    def st(bounces=3):
        return settings(voxel_resolution=32, bounces=bounces, diffuse_cones=cones, emittance_mode="hdr",
                        indirect_specular=False)
    scene = cornell_with_block(0.3)
    monkeypatch.setenv("VCT_BOUNCE_PER_CONE", "1")
    per_cone = converged(vn.Renderer(), scene, st(), 1)
    monkeypatch.setenv("VCT_BOUNCE_PER_CONE", "0")
    per_face = converged(vn.Renderer(), scene, st(), 1)
    one_bounce = converged(vn.Renderer(), scene, st(1), 1)
    assert relmse(per_cone, per_face) <= 1e-6, relmse(per_cone, per_face)
    assert relmse(one_bounce, per_face) > 1e-3  # the bounce passes are visible


def test_a_grid_the_gpu_cannot_hold_is_reduced_with_a_warning(renderer):
    if int(renderer.info()["max_3d_texture_size"]) >= 6 * 512:
        pytest.skip("this GPU holds a 512 grid")
    img, stats = renderer.render(cornell(), settings(voxel_resolution=512, bounces=1, indirect_specular=False,
                                                     diffuse_cones=1), 8, 8)
    assert np.isfinite(img).all()
    assert any("using 256" in w for w in stats["warnings"]), stats["warnings"]
    assert max(stats["voxel_dims"]) == 256


def test_triangles_outside_an_override_grid_are_skipped(renderer):
    img, stats = renderer.render(cornell(), settings(voxel_resolution=16, grid_override=True,
                                                     grid_min=(-1, -1, 0), grid_max=(0, 1, 1)), 16, 16)
    assert np.isfinite(img).all()
    assert stats["voxel_dims"] == (16, 32, 16) or max(stats["voxel_dims"]) == 16


def test_shadow_maps_are_reused_until_geometry_lights_or_shadow_settings_change(renderer):
    scene = cornell()
    st = settings(voxel_resolution=16)
    _, a = renderer.render(scene, st, 16, 16)
    _, b = renderer.render(scene, st, 24, 24)  # a new view/size: same shadows
    assert a["shadows_drawn"] and not b["shadows_drawn"]
    st.shadow_bias_normal = 2.0
    _, c = renderer.render(scene, st, 16, 16)
    assert c["shadows_drawn"]
    scene.clear_lights()
    scene.add_light(vn.Light(position=(0.1, 0, 1.9), intensity=(10,) * 3, fov=2.0))
    _, d = renderer.render(scene, st, 16, 16)
    assert d["shadows_drawn"]


@pytest.mark.parametrize("factor", [2, 4])
def test_subsampled_gather_matches_the_full_gather(renderer, factor):
    scene = cornell()
    base = dict(voxel_resolution=32, bounces=1, emittance_mode="hdr")
    full, s1 = renderer.render(scene, settings(gi_subsample=1, **base), 64, 64)
    sub, s2 = renderer.render(scene, settings(gi_subsample=factor, **base), 64, 64)
    assert "indirect_subsampled" not in s1["memory_bytes"]
    assert s2["memory_bytes"]["indirect_subsampled"] == 16 * (64 // factor) ** 2
    assert np.isfinite(sub).all()
    ind_full = full[..., :3] - renderer.render(scene, settings(gi=False), 64, 64)[0][..., :3]
    # Upsampling keeps the mean (measured: 0.13 % off at 2x2, 0.26 % at 4x4). Per pixel, the full
    # gather's own voxel-plane stripes differ from the smoother upsampled result, so compare 4x4
    # block means: worst 16 % / 17 % of the indirect maximum, at the red wall's silhouette.
    assert abs(sub[..., :3].mean() - full[..., :3].mean()) < 0.01 * full[..., :3].mean()
    blocks = lambda im: im[..., :3].reshape(16, 4, 16, 4, 3).mean(axis=(1, 3))
    assert np.abs(blocks(sub) - blocks(full)).max() < 0.25 * ind_full.max()


def test_subsampling_only_where_the_gather_keeps_its_minimum_rows(renderer):
    """gi_subsample_min_rows: the factor halves until the sub-sampled gather keeps that many rows
    (Final preset: 360). 64 rows with factor 4 and a minimum of 24: 64 / 4 = 16 < 24, 64 / 2 = 32:
    the image is the factor-2 one, bit for bit; a minimum of 0 keeps factor 4."""
    scene = cornell()
    base = dict(voxel_resolution=32, bounces=1, emittance_mode="hdr")
    img2, s2 = renderer.render(scene, settings(gi_subsample=2, **base), 48, 64)
    img4, s4 = renderer.render(scene, settings(gi_subsample=4, **base), 48, 64)
    got, sg = renderer.render(scene, settings(gi_subsample=4, gi_subsample_min_rows=24, **base), 48, 64)
    assert not np.array_equal(img2, img4)
    assert np.array_equal(got, img2)
    assert sg["memory_bytes"]["indirect_subsampled"] == s2["memory_bytes"]["indirect_subsampled"]
    full, _ = renderer.render(scene, settings(gi_subsample=1, **base), 48, 64)
    got, _ = renderer.render(scene, settings(gi_subsample=2, gi_subsample_min_rows=65, **base), 48, 64)
    assert np.array_equal(got, full)  # 64 rows < 65 even at full rate: every pixel is traced
    got, _ = renderer.render(scene, settings(gi_subsample=4, gi_subsample_min_rows=0, **base), 48, 64)
    assert np.array_equal(got, img4)
    st = settings(**base)
    for bad in (-1, 70000):
        st.gi_subsample_min_rows = bad
        with pytest.raises(ValueError):
            renderer.render(scene, st, 8, 8)

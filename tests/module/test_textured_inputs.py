"""Textured material inputs (docs/mapping.md "Textured inputs"): roughness / metallic / alpha from a
material's params texture, alpha testing in the G-buffer, the shadow maps and the voxels, and the
UV transform of a Mapping node.

The expected values come from outside the code under test: a material whose texture holds one
value over half of a plane renders that half as the constant material of that value does (the
constant path, independent of the texture path, is the reference); an alpha-cut hole shows and
lights the ground exactly as the scene without the cut-out plane does; a texture under a Mapping
scale of 2 equals the texture tiled 2 x 2 by numpy.
"""
import math

import numpy as np
import pytest
from native_scene import ortho_top_camera, pixel_of, quad, relmse, settings, vn

SIZE = 64
HALF = 4.0


def phong_exponent(roughness):
    """addon/export/material.py's mapping, written out (Walter et al. 2007 eq. 30)."""
    return min(max(2.0 / max(roughness ** 4, 1e-4) - 2.0, 1.0), 1e4)


def uv_quad(scene, lo, hi, z, material, uv_scale=1.0):
    """Horizontal quad [lo, hi]^2 at height z, facing +Z, u along x and v along y (0..1)."""
    p = np.array([[lo, lo, z], [hi, lo, z], [hi, hi, z], [lo, hi, z]], np.float32)
    n = np.tile(np.array([[0, 0, 1]], np.float32), (4, 1))
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32) * uv_scale
    scene.add_mesh(p, n, uv, np.array([[0, 1, 2], [0, 2, 3]], np.uint32),
                   np.array([material, material], np.int32))


def render(scene, height=10.0, **kw):
    st = settings(**kw)
    scene.camera = ortho_top_camera(HALF, height=height)
    image, _stats = vn.Renderer().render(scene, st, SIZE, SIZE)
    return image[..., :3].astype(np.float64)


BASE = (0.8, 0.5, 0.2)
TINT = (1.0, 1.0, 1.0)
F0 = 0.04
# (roughness, metallic) of the left and right halves: bytes 102 and 204 are 0.4 and 0.8 exactly
LEFT, RIGHT = (0.4, 1.0), (0.8, 0.0)


def constant(roughness, metallic):
    """The exporter's constant Principled: base (1 - m) diffuse, mix(tint, base, m) specular."""
    return vn.Material(kd=tuple(c * (1 - metallic) for c in BASE),
                       ks=tuple(t * (1 - metallic) + c * metallic for t, c in zip(TINT, BASE)),
                       ns=phong_exponent(roughness), f0=F0 * (1 - metallic) + metallic)


def lit_plane(material):
    s = vn.Scene()
    m = s.add_material(material)
    uv_quad(s, -HALF, HALF, 0.0, m)
    s.world_color = (0.05, 0.05, 0.05)
    # one light over the middle of each half: a highlight on each
    for x in (-HALF / 2, HALF / 2):
        s.add_light(vn.Light(position=(x, 0.0, 2.0), direction=(0, 0, -1), intensity=(20.0,) * 3,
                             fov=2.5), "")
    return s


def halves_texture():
    px = np.zeros((4, 8, 4), np.uint8)
    px[..., 3] = 255
    px[:, :4, 0], px[:, :4, 1] = round(LEFT[0] * 255), round(LEFT[1] * 255)
    px[:, 4:, 0], px[:, 4:, 1] = round(RIGHT[0] * 255), round(RIGHT[1] * 255)
    return px


@pytest.mark.parametrize("gi", [False, True])
def test_roughness_metallic_texture_halves_render_as_the_constant_materials(gi):
    textured = vn.Material(kd=BASE, ks=TINT, ns=30.0, f0=F0, params_texture=halves_texture(),
                           params_channels=vn.PARAM_ROUGHNESS | vn.PARAM_METALLIC)
    kw = dict(gi=gi, voxel_resolution=32)
    img = render(lit_plane(textured), **kw)
    refs = [render(lit_plane(constant(*LEFT)), **kw), render(lit_plane(constant(*RIGHT)), **kw)]
    # each half away from the seam (bilinear filtering, mips); a margin at the border
    cols = [slice(4, SIZE // 2 - 4), slice(SIZE // 2 + 4, SIZE - 4)]
    for ref, c in zip(refs, cols):
        a, b = img[4:-4, c], ref[4:-4, c]
        assert np.isfinite(a).all()
        assert relmse(a, b) < 1e-3, relmse(a, b)
        assert a.mean() == pytest.approx(b.mean(), rel=0.01)
    # the halves differ: a metal and a rough dielectric (the texture is not ignored)
    assert relmse(refs[0][4:-4, cols[0]], refs[1][4:-4, cols[0]]) > 0.05


def test_roughness_texture_sets_the_highlight_like_the_constant():
    """A uniform roughness texture of 0.4 on a material whose own exponent is that of 0.9."""
    px = np.full((2, 2, 4), 255, np.uint8)
    px[..., 0] = 102
    textured = vn.Material(kd=(0.2, 0.2, 0.2), ks=(1, 1, 1), ns=phong_exponent(0.9), f0=0.04,
                           params_texture=px, params_channels=vn.PARAM_ROUGHNESS)
    ref = vn.Material(kd=(0.2, 0.2, 0.2), ks=(1, 1, 1), ns=phong_exponent(0.4), f0=0.04)
    a, b = render(lit_plane(textured), gi=False), render(lit_plane(ref), gi=False)
    assert relmse(a, b) < 1e-4


# --- alpha ------------------------------------------------------------------------------------

SUN = np.array([0.0, -1.0, -1.0]) / math.sqrt(2.0)   # shadows fall 1 m towards -y per metre of height


def alpha_scene(with_card, threshold=0.5, alpha_bits=True):
    s = vn.Scene()
    ground = s.add_material(vn.Material(kd=(0.8, 0.8, 0.8), ks=(0, 0, 0), f0=0.0))
    uv_quad(s, -HALF, HALF, 0.0, ground)
    if with_card:
        px = np.zeros((4, 8, 4), np.uint8)
        px[..., 0] = 255
        px[:, 4:, 3] = 255            # u < 0.5: alpha 0 (a hole), u >= 0.5: opaque
        card = s.add_material(vn.Material(
            kd=(0.1, 0.6, 0.1), ks=(0, 0, 0), f0=0.0, params_texture=px,
            params_channels=vn.PARAM_ALPHA if alpha_bits else vn.PARAM_ROUGHNESS,
            alpha_threshold=threshold))
        uv_quad(s, -1.0, 1.0, 1.0, card)
    post(s, ground)
    s.world_color = (0.0, 0.0, 0.0)
    s.add_light(vn.Light(position=(0, 0, 0), direction=tuple(SUN), intensity=(3.0,) * 3,
                         distant=True), "")
    return s


def post(scene, material):
    """A vertical quad in a corner, from the ground to above the card: two parallel planes alone
    are two clusters to the voxel grid's fit (robust_grid_bounds keeps the one nearer the camera),
    and the ground would fall outside the grid and the shadow maps."""
    quad(scene, [[3.5, 3.0, 0.0], [3.5, 3.5, 0.0], [3.5, 3.5, 1.2], [3.5, 3.0, 1.2]], [1, 0, 0], material)


def region(img, x0, x1, y0, y1):
    r0, c0 = pixel_of(x0, y0, HALF, SIZE)
    r1, c1 = pixel_of(x1, y1, HALF, SIZE)
    return img[r0:r1 + 1, c0:c1 + 1]


def test_alpha_clipped_card_shows_and_lights_the_ground_through_its_hole():
    ground_only = render(alpha_scene(False), gi=False)
    img = render(alpha_scene(True), gi=False)
    assert np.isfinite(img).all()
    lit = 3.0 * math.cos(math.pi / 4) * 0.8 / math.pi   # E cos / pi * albedo
    # seen through the hole (x < 0 on the card, z = 1): the lit ground, as without the card
    hole = region(img, -0.8, -0.2, -0.3, 0.8)
    assert hole.mean() == pytest.approx(region(ground_only, -0.8, -0.2, -0.3, 0.8).mean(), rel=0.01)
    assert hole.mean() == pytest.approx(lit, rel=0.02)
    # the opaque half is the card's green
    card = region(img, 0.2, 0.8, -0.3, 0.8)
    assert card[..., 1].mean() > 2.0 * card[..., 0].mean()
    # the card's shadow on the ground beside it (y in -2..-1): none under the hole, full under
    # the rest
    assert region(img, -0.8, -0.2, -1.8, -1.2).mean() == pytest.approx(lit, rel=0.02)
    assert region(img, 0.2, 0.8, -1.8, -1.2).mean() < 0.02 * lit


def test_without_alpha_channel_or_threshold_the_card_is_opaque():
    for scene in (alpha_scene(True, threshold=-1.0), alpha_scene(True, alpha_bits=False)):
        img = render(scene, gi=False)
        hole = region(img, -0.8, -0.2, -0.3, 0.8)
        assert hole[..., 1].mean() > 2.0 * hole[..., 0].mean()   # the card, not the ground
        assert region(img, -0.8, -0.2, -1.8, -1.2).mean() < 0.02


def test_constant_alpha_below_the_threshold_removes_the_surface_everywhere():
    ground_only = render(alpha_scene(False), gi=True, voxel_resolution=32)
    s = alpha_scene(False)
    card = s.add_material(vn.Material(kd=(0.1, 0.6, 0.1), ks=(0, 0, 0), f0=0.0, alpha=0.3,
                                      alpha_threshold=0.5))
    uv_quad(s, -1.0, 1.0, 1.0, card)
    img = render(s, gi=True, voxel_resolution=32)   # G-buffer, shadow map and voxels
    assert relmse(img, ground_only) < 1e-4


def card_coverage(scene, edge=False):
    """(coverage of the card's hole half, of its opaque half) in the voxel grid: the voxels of
    the layer holding the card wholly inside each half, any face (a voxel may straddle the hole's
    edge at x = 0). edge: also (the coverage of the voxels holding x = 0 along y, the share of
    their width on the opaque side x > 0)."""
    scene.camera = ortho_top_camera(HALF)
    r = vn.Renderer()
    r.render(scene, settings(voxel_resolution=32), 8, 8)
    info, grid = r.voxel_grid(), r.read_voxels("radiance", 0)   # [6, Z, Y, X, 4]
    origin, size = np.array(info["origin"]), info["voxel_size"]
    alpha = grid[..., 3].max(axis=0)
    z = min(int((1.0 - origin[2]) / size), alpha.shape[0] - 1)
    j0, j1 = (int(math.floor((v - origin[1]) / size)) for v in (-0.9, 0.9))
    def cells(lo, hi):
        i0, i1 = int(math.ceil((lo - origin[0]) / size)), int(math.floor((hi - origin[0]) / size))
        return alpha[z, j0:j1, i0:i1]
    halves = cells(-0.9, -0.1).mean(), cells(0.1, 0.9).mean()
    if not edge:
        return halves
    i = int(math.floor((0.0 - origin[0]) / size))
    share = (origin[0] + (i + 1) * size) / size
    return halves + (alpha[z, j0:j1, i], share)


def test_alpha_hole_in_the_voxels():
    """Voxelization weighs coverage by alpha: the card's hole is empty in the grid, its opaque half
    full, as the card without alpha is everywhere."""
    hole, opaque, edge, share = card_coverage(alpha_scene(True), edge=True)
    solid_left, solid_right = card_coverage(alpha_scene(True, threshold=-1.0))
    assert solid_left > 0.9 and solid_right > 0.9 and opaque > 0.9, (solid_left, solid_right, opaque)
    assert hole < 0.05, hole
    # the voxel that holds the hole's edge holds the opaque share of it (its alpha read at the
    # centre of the part the card covers, its UVs extrapolated past the triangle's conservative
    # enlargement: they were squeezed into it, 0.07 for a half)
    assert np.abs(edge - share).max() < 0.1, (edge, share)


# --- Mapping ----------------------------------------------------------------------------------

def pattern():
    rng = np.random.default_rng(7)
    blocks = rng.integers(0, 256, size=(4, 4, 3), dtype=np.uint8)
    px = np.full((16, 16, 4), 255, np.uint8)
    px[..., :3] = np.repeat(np.repeat(blocks, 4, axis=0), 4, axis=1)
    return px


def albedo_plane(texture, uv_transform=None):
    s = vn.Scene()
    kw = {} if uv_transform is None else {"uv_transform": uv_transform}
    m = s.add_material(vn.Material(kd=(1, 1, 1), ks=(0, 0, 0), f0=0.0, base_color_texture=texture, **kw))
    uv_quad(s, -HALF, HALF, 0.0, m)
    return s


def test_mapping_scale_two_equals_the_texture_tiled_by_numpy():
    px = pattern()
    mapped = render(albedo_plane(px, ((2.0, 0.0, 0.0), (0.0, 2.0, 0.0))), debug_view="albedo", gi=False)
    tiled = render(albedo_plane(np.tile(px, (2, 2, 1))), debug_view="albedo", gi=False)
    plain = render(albedo_plane(px), debug_view="albedo", gi=False)
    assert np.abs(mapped - tiled).max() < 0.01
    assert relmse(plain, tiled) > 0.05   # the transform matters


def test_mapping_offset_shifts_the_texture():
    """u' = u + 0.25: the texture moves a quarter of the plane towards -x (numpy roll)."""
    px = pattern()
    shifted = render(albedo_plane(px, ((1.0, 0.0, 0.25), (0.0, 1.0, 0.0))), debug_view="albedo", gi=False)
    rolled = render(albedo_plane(np.roll(px, -4, axis=1)), debug_view="albedo", gi=False)
    assert np.abs(shifted - rolled).max() < 0.01


def test_bad_material_arguments_are_rejected():
    with pytest.raises(ValueError):
        vn.Material(alpha=float("nan"))
    with pytest.raises(ValueError):
        vn.Material(params_channels=9, params_texture=np.zeros((2, 2, 4), np.uint8))
    with pytest.raises(ValueError):
        vn.Material(params_texture=np.zeros((2, 2, 4), np.uint8))
    with pytest.raises(ValueError):
        vn.Material(uv_transform=((1, 0), (0, 1)))
    with pytest.raises(ValueError):
        vn.Material(uv_transform=((1, 0, float("inf")), (0, 1, 0)))


def test_snapshot_keeps_the_textured_inputs(tmp_path):
    s = alpha_scene(True)
    s.camera = ortho_top_camera(HALF)
    path = str(tmp_path / "alpha.vctscene")
    s.save(path, settings(gi=False))
    loaded, st = vn.Scene.load(path)
    loaded.camera = ortho_top_camera(HALF)
    a, _ = vn.Renderer().render(loaded, st, SIZE, SIZE)
    b = render(alpha_scene(True), gi=False)
    assert np.abs(a[..., :3] - b).max() < 1e-6

"""Furnace tests of the voxel cone tracer (pbrt / Photon style): scenes whose answer is a closed
form, independent of the shader code.

- Closed furnace: inside a closed box whose opaque walls all emit radiance L, the light arriving
  at any interior point from any direction is L, so the cosine-weighted diffuse gather must be
  L — for every cone set, grid size, mip bias and step, from the centre to one voxel from a wall.
  Probed with Renderer.gather_diffuse, the very gather the final and bounce passes run.
- Bounce furnace: the same box with albedo rho; a camera inside sees the walls at
  L (1 - rho^(n+1)) / (1 - rho) after n bounces (`bounces` = n: the final gather is the last).
- Open furnace: a plane under a uniform sky and nothing else: indirect light = rho * L_sky, AO = 1.
- Open box: the closed box with one wall left out and a black world: the gather at a point is
  L (1 - F), F the cosine-weighted form factor from the point to the opening (Lambert's polygon
  formula, the opening clipped to the point's hemisphere).
- Lit floor: the closed box with black walls and a floor that emits L: the gather is L F, F the
  form factor to the floor (the same formula), a light field that varies from wall to wall.

Tolerances are the goals of issue 7: 3 % (closed), 5 % (bounces), 2 % (open).
"""
import itertools

import numpy as np
import pytest
import voxel_raymarch
from native_scene import box, ortho_top_camera, plane_scene, settings, vn

L = 0.4


def closed_box(emission=L, kd=0.0, half=(1.0, 1.0, 1.0), omit=()):
    """A closed box of half-sizes `half` around the origin (a 2 m cube by default), seen from
    inside; every wall emits `emission` and reflects `kd`; no lights. omit: walls left out
    (native_scene.box)."""
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(kd,) * 3, ks=(0, 0, 0), f0=0.0, emission=(emission,) * 3))
    box(s, tuple(-h for h in half), tuple(half), m, inward=True, omit=omit)
    s.world_color = (0.0, 0.0, 0.0)
    # inside, over the floor (1.5 m below in the cube)
    s.camera = ortho_top_camera(0.9 * min(half[:2]), height=0.5 * half[2], near=0.01, far=3.0 * half[2])
    return s


def form_factor_to_polygon(p, n, corners):
    """Cosine-weighted share of the hemisphere around n at p that the planar polygon covers
    (Lambert: F = 1/(2 pi) sum_i gamma_i n . (R_i x R_i+1) / |R_i x R_i+1|), the polygon first
    clipped to the half-space in front of p (Sutherland-Hodgman)."""
    n = np.asarray(n, float)
    pts = [np.asarray(c, float) - p for c in corners]
    clipped = []
    for i, a in enumerate(pts):
        b = pts[(i + 1) % len(pts)]
        da, db = a @ n, b @ n
        if da >= 0.0:
            clipped.append(a)
        if (da >= 0.0) != (db >= 0.0):
            clipped.append(a + (b - a) * (da / (da - db)))
    if len(clipped) < 3:
        return 0.0
    f = 0.0
    for i, a in enumerate(clipped):
        b = clipped[(i + 1) % len(clipped)]
        c = np.cross(a, b)
        if np.linalg.norm(c) < 1e-12:
            continue
        gamma = np.arccos(np.clip(a @ b / (np.linalg.norm(a) * np.linalg.norm(b)), -1.0, 1.0))
        f += gamma * (n @ c) / np.linalg.norm(c)
    return abs(f) / (2.0 * np.pi)


OPEN_SIDE = ((1, 1),)  # the open box: closed_box without its +y wall, world black
OPENING = [(-1.0, 1.0, -1.0), (-1.0, 1.0, 1.0), (1.0, 1.0, 1.0), (1.0, 1.0, -1.0)]  # that wall's square
# (point, normal): on the floor, on a side wall, and free points facing the opening, from the
# far wall to 5 cm from the opening
OPEN_BOX_PROBES = [((0.0, y, -0.97), (0, 0, 1)) for y in (-0.5, 0.0, 0.5, 0.8)] + \
                  [((0.9, y, 0.0), (-1, 0, 0)) for y in (-0.5, 0.0, 0.5, 0.8)] + \
                  [((0.0, y, 0.0), (0, 1, 0)) for y in (-0.5, 0.0, 0.5, 0.8, 0.95)]
# facing away from the opening: the hemisphere holds walls only
OPEN_BOX_AWAY = [((0.0, y, 0.0), (0, -1, 0)) for y in (-0.5, 0.0, 0.5, 0.8, 0.95)]


def form_factors(probes, offset, polygon):
    """F of each probe (point, normal) to the polygon, from where the gather starts: `offset`
    (one voxel) off the point along n."""
    return np.array([form_factor_to_polygon(np.asarray(p, float) + offset * np.asarray(n, float), n, polygon)
                     for p, n in probes])


def open_box_truth(probes, offset):
    """L (1 - F), F to the opening."""
    return L * (1.0 - form_factors(probes, offset, OPENING))


def interior_probes(voxel):
    """Points from the centre to one voxel from a wall, with normals facing into the room and
    oblique ones: (points [N, 3], normals [N, 3])."""
    pts, nrm = [], []
    for t in np.linspace(0.0, 1.0 - 1.5 * voxel, 6):
        pts += [(t, 0.1, -0.05), (t, 0.1, -0.05), (0.05, -0.1, t), (-0.3, t, 0.2)]
        nrm += [(-1, 0, 0), (0, 0, 1), (0.3, 0.4, -0.866), (0.577, -0.577, 0.577)]
    return np.array(pts, np.float32), np.array(nrm, np.float32)


CLOSED_CASES = (
    [(res, cones, 0.0, 0.5) for res, cones in itertools.product((16, 32, 64, 128), (1, 5, 9, 16))]
    + [(64, cones, bias, step) for cones in (1, 5, 9, 16) for bias, step in
       ((-1.0, 0.5), (1.0, 0.5), (0.0, 0.25), (0.0, 1.0))]
    + [(16, 9, 1.0, 1.0), (128, 16, -1.0, 0.25), (256, 9, 0.0, 0.5)]
)
# HDR's fixed-point sums take 28 B per voxel face: 2.8 GB at 256^3, past what llvmpipe binds as one
# storage buffer (it crashed there: noted on issue 10); grids of 256 run in CHDR.
MODE_FOR_RES = {256: "chdr"}


@pytest.mark.parametrize("res,cones,bias,step", CLOSED_CASES)
def test_closed_furnace_gathers_the_walls_radiance(renderer, res, cones, bias, step):
    st = settings(voxel_resolution=res, diffuse_cones=cones, mip_bias=bias, step_scale=step,
                  emittance_mode=MODE_FOR_RES.get(res, "hdr"), bounces=1, indirect_specular=False)
    renderer.render(closed_box(), st, 8, 8)
    points, normals = interior_probes(renderer.voxel_grid()["voxel_size"])
    g = renderer.gather_diffuse(points, normals)
    ratio = g[:, :3] / L
    assert np.isfinite(ratio).all()
    assert np.abs(ratio - 1.0).max() <= 0.03, (ratio.min(), ratio.max())


@pytest.mark.parametrize("cones,bias,step", [(1, 0.0, 0.5), (5, 0.0, 1.0), (9, -1.0, 0.5), (9, 1.0, 0.25),
                                             (16, 0.0, 0.5)])
def test_closed_furnace_without_the_threshold_fill(renderer, cones, bias, step):
    """Opacity threshold 1: no trace stops early and is filled with what it saw, so only the
    accumulated absorption (segments, mips, extinction) brings the gather to L."""
    st = settings(voxel_resolution=64, diffuse_cones=cones, mip_bias=bias, step_scale=step,
                  opacity_threshold=1.0, emittance_mode="hdr", bounces=1, indirect_specular=False)
    renderer.render(closed_box(), st, 8, 8)
    points, normals = interior_probes(renderer.voxel_grid()["voxel_size"])
    ratio = renderer.gather_diffuse(points, normals)[:, :3] / L
    assert np.abs(ratio - 1.0).max() <= 0.03, (ratio.min(), ratio.max())


@pytest.mark.parametrize("mode", ["ldr", "chdr", "hdr"])
def test_closed_furnace_in_every_emittance_mode(renderer, mode):
    st = settings(voxel_resolution=32, diffuse_cones=9, emittance_mode=mode, bounces=1,
                  indirect_specular=False)
    renderer.render(closed_box(), st, 8, 8)
    points, normals = interior_probes(renderer.voxel_grid()["voxel_size"])
    ratio = renderer.gather_diffuse(points, normals)[:, :3] / L
    # LDR stores 8 bits (L = 0.4 -> 102/255), CHDR 8 bits and a scale: 1 % quantisation
    assert np.abs(ratio - 1.0).max() <= 0.03, (mode, ratio.min(), ratio.max())


@pytest.mark.parametrize("rho", [0.5, 0.8])
@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_bounce_furnace_follows_the_geometric_series(renderer, rho, n):
    emission = 0.1
    st = settings(voxel_resolution=32, diffuse_cones=9, emittance_mode="hdr", bounces=n,
                  indirect_specular=False, ambient_occlusion=False)
    img, stats = renderer.render(closed_box(emission, rho), st, 32, 32)
    assert stats["bounces_done"] == n
    expected = emission * (1.0 - rho ** (n + 1)) / (1.0 - rho)
    floor = img[4:-4, 4:-4, :3]
    assert np.isfinite(floor).all()
    got = floor.mean()
    assert abs(got / expected - 1.0) <= 0.05, (rho, n, got, expected)
    assert floor.max() / floor.min() < 1.05, "a furnace is uniform"


@pytest.mark.parametrize("rho", [0.5, 0.8])
def test_bounce_furnace_in_chdr_and_ldr(renderer, rho):
    emission = 0.1
    for mode in ("chdr", "ldr"):
        st = settings(voxel_resolution=32, diffuse_cones=9, emittance_mode=mode, bounces=2,
                      indirect_specular=False)
        img, _ = renderer.render(closed_box(emission, rho), st, 32, 32)
        expected = emission * (1.0 - rho ** 3) / (1.0 - rho)
        got = img[4:-4, 4:-4, :3].mean()
        assert abs(got / expected - 1.0) <= 0.05, (mode, rho, got, expected)


@pytest.mark.parametrize("cones", [1, 5, 9, 16])
def test_open_furnace_plane_under_a_uniform_sky(renderer, cones):
    rho, sky = 0.6, (0.3, 0.5, 0.7)
    scene, _ = plane_scene(4.0, kd=rho)
    scene.world_color = sky
    scene.camera = ortho_top_camera(3.0)
    st = settings(voxel_resolution=32, diffuse_cones=cones, indirect_specular=False, debug_view="indirect_diffuse")
    img, _ = renderer.render(scene, st, 32, 32)
    assert np.allclose(img[..., :3], rho * np.array(sky), rtol=0.02), (img[..., :3].min(), img[..., :3].max())
    st = settings(voxel_resolution=32, diffuse_cones=cones, indirect_diffuse=False, indirect_specular=False,
                  debug_view="ao")
    img, _ = renderer.render(scene, st, 32, 32)
    assert img[..., 0].min() > 0.98, img[..., 0].min()


@pytest.mark.parametrize("margin", [0.3, 1.5, 3.0])
@pytest.mark.parametrize("cones", [1, 5, 9, 16])
def test_closed_furnace_with_walls_inside_the_grid(renderer, cones, margin):
    """The closed furnace with the grid `margin` voxels larger than the box on every side (a
    Manual Grid): the walls are inside the grid, as every wall of a real scene that is not on the
    grid's border. The answer is still L (before the content box, docs/gi.md: 0.72-0.95 L at
    the worst probe, falling with the margin)."""
    res = 64
    size = 2.0 * res / (res - 2.0 * margin)  # the grid's side: `margin` of its voxels each side
    m = 0.5 * size - 1.0
    st = settings(voxel_resolution=res, diffuse_cones=cones, emittance_mode="hdr", bounces=1,
                  indirect_specular=False)
    st.grid_override = True
    st.grid_min = (-1.0 - m,) * 3
    st.grid_max = (1.0 + m,) * 3
    renderer.render(closed_box(), st, 8, 8)
    points, normals = interior_probes(renderer.voxel_grid()["voxel_size"])
    ratio = renderer.gather_diffuse(points, normals)[:, :3] / L
    assert np.isfinite(ratio).all()
    assert np.abs(ratio - 1.0).max() <= 0.03, (ratio.min(), ratio.max())


@pytest.mark.parametrize("cones", [1, 5, 9, 16])
def test_closed_furnace_in_an_elongated_room(renderer, cones):
    """A closed 4 x 1.4 x 0.9 m room (the automatic fit: 64 voxels along x, the short axes padded
    to 32 and 16 voxels, so that their walls lie inside the grid): the gather is L."""
    half = np.array([2.0, 0.7, 0.45])
    s = closed_box(half=tuple(half))
    st = settings(voxel_resolution=64, diffuse_cones=cones, emittance_mode="hdr", bounces=1,
                  indirect_specular=False)
    renderer.render(s, st, 8, 8)
    grid = renderer.voxel_grid()
    v = grid["voxel_size"]
    assert tuple(grid["dims"])[1:] != (round(1.4 / v), round(0.9 / v))  # the short axes are padded
    pts, nrm = [], []
    for t in np.linspace(0.0, 1.0, 6):
        inner = half - 1.5 * v
        pts += [(t * inner[0], 0.0, 0.0), (0.3, t * inner[1], 0.1), (-0.5, 0.1, t * inner[2]),
                (t * inner[0], -t * inner[1], t * inner[2])]
        nrm += [(-1, 0, 0), (0, -1, 0), (0, 0, -1), (-0.577, 0.577, -0.577)]
    ratio = renderer.gather_diffuse(np.array(pts, np.float32), np.array(nrm, np.float32))[:, :3] / L
    assert np.isfinite(ratio).all()
    assert np.abs(ratio - 1.0).max() <= 0.03, (ratio.min(), ratio.max())


def gather_at(renderer, scene, probes, cones, res=64):
    """The renderer's diffuse gather (red) at probes [(point, normal)] of `scene`, after one bounce
    in HDR, and the voxel size."""
    st = settings(voxel_resolution=res, diffuse_cones=cones, emittance_mode="hdr", bounces=1,
                  indirect_specular=False)
    renderer.render(scene, st, 8, 8)
    pts = np.array([p for p, _ in probes], np.float32)
    nrm = np.array([n for _, n in probes], np.float32)
    got = renderer.gather_diffuse(pts, nrm)[:, 0]
    assert np.isfinite(got).all()
    return got, renderer.voxel_grid()["voxel_size"]


def _open_box_gather(renderer, cones, probes, res=64):
    return gather_at(renderer, closed_box(omit=OPEN_SIDE), probes, cones, res)


def test_open_box_form_factors_are_right():
    """The closed form against a Monte Carlo estimate (cosine-weighted rays that leave through
    the opening), so that the open-box tests below rest on a checked answer."""
    rng = np.random.default_rng(3)
    for p, n in OPEN_BOX_PROBES:
        p = np.asarray(p, float)
        d = voxel_raymarch.cosine_directions(n, 4096, seed=int(rng.integers(1 << 30)))
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (1.0 - p[1]) / d[:, 1]
            hit = (d[:, 1] > 0) & (np.abs(p[0] + t * d[:, 0]) <= 1.0) & (np.abs(p[2] + t * d[:, 2]) <= 1.0)
        f = form_factor_to_polygon(p, n, OPENING)
        assert abs(hit.mean() - f) < 0.02, (p, n, hit.mean(), f)


def test_open_box_voxels_hold_the_answer(renderer):
    """The ray marcher through the open box's mip-0 voxels gathers L (1 - F): the voxels are
    right, so what the cone tests below miss is the error of the cones."""
    renderer.render(closed_box(omit=OPEN_SIDE), settings(voxel_resolution=64, emittance_mode="hdr",
                                                         bounces=1, indirect_specular=False), 8, 8)
    info, grid = renderer.voxel_grid(), renderer.read_voxels("radiance", 0)
    got = np.array([voxel_raymarch.gather(grid, info, np.asarray(p, np.float32), np.asarray(n, np.float32), 1024)[0]
                    for p, n in OPEN_BOX_PROBES])
    truth = open_box_truth(OPEN_BOX_PROBES, info["voxel_size"])
    assert np.abs(got - truth).max() <= 0.03 * L, np.round(got / truth, 3).tolist()


@pytest.mark.parametrize("cones", [5, 9, 16])
def test_open_box_gather_away_from_the_opening(renderer, cones):
    """Hemispheres that hold only walls: L, as in the closed box."""
    ratio = _open_box_gather(renderer, cones, OPEN_BOX_AWAY)[0] / L
    assert np.abs(ratio - 1.0).max() <= 0.03, ratio


TRAY_H = 0.25  # the tray: the 2 m box 0.5 m high, its top left out
TRAY_OPENING = [(-1.0, -1.0, TRAY_H), (1.0, -1.0, TRAY_H), (1.0, 1.0, TRAY_H), (-1.0, 1.0, TRAY_H)]
# on its walls, facing in: the hemisphere holds the opening above and the walls across
TRAY_PROBES = [((0.97, y, z), (-1, 0, 0)) for y in (0.0, 0.5) for z in (-0.1, 0.0, 0.1)] + \
              [((x, -0.97, 0.0), (0, 1, 0)) for x in (0.0, 0.6)]


@pytest.mark.parametrize("cones", [9, 16])
@pytest.mark.parametrize("res", [32, 64])
def test_open_tray_walls_see_the_sky_through_the_top(renderer, cones, res):
    """An open tray (a closed box without its top, black world): on its walls the gather is
    L (1 - F), F the form factor to the top. The cones aimed across the tray reach the far wall
    with cross-sections that stick out over the tray's rim; that part of them has left the scene
    and must not take the wall's light (it did: 0.06-0.13 L too bright at 9 cones). Tolerance 5 %
    of L, the bounce furnace's goal; the 3 % of the closed furnace stays the goal of the open-box
    test below (the near miss at the rim is still in these numbers)."""
    got, voxel = gather_at(renderer, closed_box(half=(1.0, 1.0, TRAY_H), omit=((2, 1),)), TRAY_PROBES, cones, res)
    truth = L * (1.0 - form_factors(TRAY_PROBES, voxel, TRAY_OPENING))
    assert np.abs(got - truth).max() <= 0.05 * L, np.round((got - truth) / L, 3).tolist()


@pytest.mark.parametrize("cones", [5, 9, 16])
@pytest.mark.parametrize("res", [32, 64])
def test_open_box_keeps_its_light(renderer, cones, res):
    """The light the open box's probes gather together (their mean) within the bounce furnace's
    5 % of L (1 - F)'s mean. The rays bound for the opening are set aside from the cones
    (docs/gi.md "Open sides: the rays that leave are set aside"): before, the walls beside the
    opening took them, 1.12-1.16 x at 64 voxels (the same box closed by a black wall:
    0.95-0.98 x). Measured 2026-12-24: 1.01-1.02 x. (Probes whose gather would start less than
    a voxel from the opening are left out: at 32 voxels the one 5 cm from it starts outside.)"""
    voxel = 2.0 / res
    probes = [(p, n) for p, n in OPEN_BOX_PROBES if np.abs(np.add(p, np.multiply(n, voxel))).max() < 1.0 - voxel]
    got, voxel = _open_box_gather(renderer, cones, probes, res)
    truth = open_box_truth(probes, voxel)
    assert abs(got.mean() / truth.mean() - 1.0) <= 0.05, (got.mean() / truth.mean(), np.round(got / truth, 2).tolist())


@pytest.mark.xfail(strict=True, reason=(
    "cones see walls they do not reach: extinction is filtered (trilinear and mips), and a "
    "wall's optical depth spread over the cells beside it absorbs part of a cone that passes the "
    "wall without crossing it (docs/accuracy.md, 'Fifth session' and 'Tenth session'). Measured "
    "2026-12-24 at 64 voxels, since the rays bound for the opening are set aside: |gather - "
    "L (1 - F)| up to 0.047 L at 5 cones, 0.085 L at 9, 0.034 L at 16 (0.26, 0.36 and 0.21 L "
    "before), the worst at free points facing the opening"))
@pytest.mark.parametrize("cones", [5, 9, 16])
def test_open_box_gather_sees_the_opening(renderer, cones):
    """The goal of issue 7's closed furnace (3 %) in an open room, on the absolute scale of L
    (near the opening L (1 - F) is small, and a relative error there says little)."""
    got, voxel = _open_box_gather(renderer, cones, OPEN_BOX_PROBES)
    truth = open_box_truth(OPEN_BOX_PROBES, voxel)
    assert np.abs(got - truth).max() <= 0.03 * L, np.round(got / truth, 3).tolist()


# The lit floor: the closed box with black walls and a floor that emits L, the world black. At a
# point the gather is L F, F the form factor to the floor (the polygon formula above). Unlike the
# closed furnace, where every wall looks alike, the light here depends on where a ray lands: it
# measures how the cones share their cross-section between the surfaces they reach.
LIT_FLOOR = [(-1.0, -1.0, -1.0), (-1.0, 1.0, -1.0), (1.0, 1.0, -1.0), (1.0, -1.0, -1.0)]
# the ceiling facing down, and a wall facing in from 10 cm over the floor to 10 cm under the top
LIT_FLOOR_PROBES = [((x, 0.1, 0.97), (0, 0, -1)) for x in (-0.6, 0.0, 0.5)] + \
                   [((0.97, y, z), (-1, 0, 0)) for y in (0.0, 0.6)
                    for z in (-0.9, -0.6, -0.3, 0.0, 0.3, 0.6, 0.9)]


def _lit_floor_gather(renderer, cones, res):
    s = closed_box(emission=0.0, omit=((2, -1),))  # black walls, no floor
    lit = s.add_material(vn.Material(kd=(0.0,) * 3, ks=(0, 0, 0), f0=0.0, emission=(L,) * 3))
    box(s, (-1.0, -1.0, -1.0), (1.0, 1.0, 1.0), lit, inward=True,
        omit=((2, 1), (0, 1), (0, -1), (1, 1), (1, -1)))  # the floor alone
    got, voxel = gather_at(renderer, s, LIT_FLOOR_PROBES, cones, res)
    return got, L * form_factors(LIT_FLOOR_PROBES, voxel, LIT_FLOOR)


@pytest.mark.parametrize("cones", [5, 9, 16])
@pytest.mark.parametrize("res", [32, 64])
def test_lit_floor_keeps_its_light_over_the_probes(renderer, cones, res):
    """The light the probes gather together (their mean) within the bounce furnace's 5 %: the
    cones may put it in the wrong place (the test below), but they neither lose nor make it.
    Measured 2026-12-24: 0.98-1.00 of L F's mean."""
    got, truth = _lit_floor_gather(renderer, cones, res)
    assert abs(got.mean() / truth.mean() - 1.0) <= 0.05, (got.mean() / truth.mean(), np.round(got / truth, 2).tolist())


@pytest.mark.parametrize("cones", [
    pytest.param(5, marks=pytest.mark.xfail(strict=True, reason=(
        "the 5 cones (70 degrees) seen from the ceiling: 1.7-1.8 x L F, 0.18 L too bright; on the "
        "upper wall 0.7-0.8 x (measured 2026-12-24, docs/accuracy.md 'Fourteenth session')"))),
    9,
    # (16: 0.071 L with the 40-degree cones, 0.043 L since they are 45 degrees wide, docs/gi.md
    # "Cone sets")
    16,
])
def test_lit_floor_gather_at_each_probe(renderer, cones):
    """Each probe within 5 % of L of L F (the tray's tolerance, on the absolute scale of L: near
    the top, L F is small and a relative error there says little). At 64 voxels."""
    got, truth = _lit_floor_gather(renderer, cones, 64)
    assert np.abs(got - truth).max() <= 0.05 * L, np.round((got - truth) / L, 3).tolist()

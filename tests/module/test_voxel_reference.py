"""CPU copies of the mip pre-integration (spec eq. 5.5-5.6, on coverage) and of the cone tracer
(shaders/voxel_common.glsl) on a small grid, against what the GPU computed. Both are
transliterations: they pin the plumbing (layouts, filtering, face choice, the extinction form),
not the physics, which test_furnace.py checks against closed forms."""
import math

import numpy as np
import pytest
from native_scene import box, quad, settings, vn

RES = 16


def scene():
    s = vn.Scene()
    w = s.add_material(vn.Material(kd=(0.7, 0.7, 0.7), ks=(0, 0, 0), f0=0.0))
    r = s.add_material(vn.Material(kd=(0.8, 0.1, 0.1), ks=(0, 0, 0), f0=0.0, emission=(0.2, 0.0, 0.3)))
    quad(s, [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [0, 0, 1], w)
    quad(s, [[-1, -1, 0], [-1, 1, 0], [-1, 1, 2], [-1, -1, 2]], [1, 0, 0], r)
    box(s, (-0.3, -0.2, 0.0), (0.3, 0.4, 0.9), w)
    # a tilted panel, so faces other than the axis ones carry data
    quad(s, [[0.4, -0.8, 0.2], [0.9, -0.3, 0.2], [0.9, -0.3, 1.2], [0.4, -0.8, 1.2]],
         [-0.7071, 0.7071, 0.0], r)
    s.add_light(vn.Light(position=(0.2, -0.3, 1.9), direction=(0, 0, -1), intensity=(4,) * 3, fov=2.6))
    view = np.eye(4)
    view[2, 3] = -5
    proj = np.diag([1.0, 1.0, -0.2, 1.0])
    s.camera = vn.Camera(view, proj, 0.1, 10.0, True)
    return s


@pytest.fixture(scope="module")
def grid(renderer):
    renderer.render(scene(), settings(voxel_resolution=RES, emittance_mode="hdr", bounces=1), 8, 8)
    info = renderer.voxel_grid()
    mips = [renderer.read_voxels("radiance", m) for m in range(info["levels"])]
    return info, mips


def prefilter(level):
    """One level of directional pre-integration: [6, Z, Y, X, 4] -> [6, Z/2, Y/2, X/2, 4]."""
    out = []
    for face in range(6):
        g = level[face]
        axis = {0: 2, 1: 1, 2: 0}[face // 2]  # array axis of x, y, z in [Z, Y, X]
        lo = np.take(g, range(0, g.shape[axis], 2), axis=axis)
        hi = np.take(g, range(1, g.shape[axis], 2), axis=axis)
        front, back = (lo, hi) if face % 2 == 0 else (hi, lo)
        comp = np.empty_like(front)
        comp[..., 3] = front[..., 3] + (1 - front[..., 3]) * back[..., 3]
        comp[..., :3] = front[..., :3] + (1 - front[..., 3:4]) * back[..., :3]
        # average the 2x2 pairs across the other two axes
        for other in (a for a in range(3) if a != axis):
            comp = 0.5 * (np.take(comp, range(0, comp.shape[other], 2), axis=other) +
                          np.take(comp, range(1, comp.shape[other], 2), axis=other))
        out.append(comp)
    return np.stack(out)


def test_mip_pre_integration_matches_cpu_reference(grid):
    info, mips = grid
    assert info["levels"] >= 4
    assert (mips[0][..., 3] > 0).sum() > 200
    for level in range(len(mips) - 1):
        ref = prefilter(mips[level])
        got = mips[level + 1]
        assert got.shape == ref.shape
        # RGBA16F storage: relative 2^-11, plus a little absolute slack
        assert np.allclose(got, ref, rtol=2e-3, atol=1e-4), (level, np.abs(got - ref).max())


def sample_level(level, tc, face):
    """GL trilinear fetch of one face of a packed [6, Z, Y, X, 4] level at tc in [0, 1]^3
    (CLAMP_TO_EDGE, texel centres at (i + 0.5) / n), after the tracer's half-voxel face clamp."""
    g = level[face]
    nz, ny, nx = g.shape[:3]
    n = np.array([nx, ny, nz], float)
    c = np.clip(tc, 0.5 / n, 1 - 0.5 / n)
    p = c * n - 0.5
    i0 = np.floor(p).astype(int)
    f = p - i0
    acc = np.zeros(4)
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                w = (f[0] if dx else 1 - f[0]) * (f[1] if dy else 1 - f[1]) * (f[2] if dz else 1 - f[2])
                x = min(max(i0[0] + dx, 0), nx - 1)
                y = min(max(i0[1] + dy, 0), ny - 1)
                z = min(max(i0[2] + dz, 0), nz - 1)
                acc += w * g[z, y, x]
    return acc


def _interop_define(name):
    import os
    import re
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "shaders", "interop.h")
    with open(path) as f:
        return float(re.search(r"#define %s ([0-9.]+)" % name, f.read()).group(1))


SIGMA_MAX = _interop_define("VCT_SIGMA_MAX")  # (the renderer's constant, read from shaders/interop.h)
CONE_MIP_OFFSET = _interop_define("VCT_CONE_MIP_OFFSET")
CLOSED_READ = _interop_define("VCT_CLOSED_READ")
OPEN_STEPS = int(_interop_define("VCT_OPEN_STEPS"))


def to_extinction(level):
    """read_voxels' coverage form (premultiplied rgb, alpha) -> the stored extinction form
    (rgb = radiance * a, a = optical depth / SIGMA_MAX)."""
    a = np.minimum(-np.log(np.maximum(1.0 - level[..., 3], math.exp(-SIGMA_MAX))) / SIGMA_MAX, 1.0)
    k = np.where(level[..., 3] > 0, a / np.maximum(level[..., 3], 1e-30), 0.0)
    return np.concatenate([level[..., :3] * k[..., None], a[..., None]], axis=-1)


def sample(mips, tc, d, lod):
    """voxel_sample: the three-face blend (|d| weights), levels lerped as densities per mip-0 voxel."""
    def one(level):
        w = np.abs(d) / max(np.abs(d).sum(), 1e-6)
        faces = (0 if d[0] >= 0 else 1, 2 if d[1] >= 0 else 3, 4 if d[2] >= 0 else 5)
        s = [sample_level(mips[level], tc, faces[k]) for k in range(3)]
        return sum(w[k] * s[k] for k in range(3)) * 2.0 ** -level
    lo = math.floor(lod)
    a = one(lo)
    if lo == lod:
        return a
    return a + (one(lo + 1) - a) * (lod - lo)


def cpu_cone_trace(info, mips, origin, d, ratio, max_dist, step_scale=0.5, threshold=0.95):
    """A NumPy copy of shaders/voxel_common.glsl cone_trace (a transliteration: it pins the
    plumbing — texture layout, filtering, face choice — not the physics; the furnace tests do)."""
    v = info["voxel_size"]
    o = np.array(info["origin"])
    extent = np.array(info["dims"], float) * v
    tc0 = (origin - o) / extent
    if (tc0 < 0).any() or (tc0 > 1).any():
        return np.zeros(4)
    inv = 1.0 / np.maximum(np.abs(d), 1e-8)
    exit_dist = max(float(np.min(np.where(d >= 0, o + extent - origin, origin - o) * inv)), 0.0)
    end = min(exit_dist, max_dist)
    dist = v / max(abs(d).max(), 1e-6)

    finer = min(max(-math.log2(step_scale), 0.0), CONE_MIP_OFFSET)

    def lod_at(t):  # cone_lod without mip bias: up to VCT_CONE_MIP_OFFSET levels finer than the diameter
        return min(max(math.log2(max(t * ratio * 2.0 ** -finer, v) / v), 0.0), info["levels"] - 1)

    # the content box (world units), and where the cone leaves it: its cells of mip 0, half a
    # voxel out, within the grid (voxel_content_exit)
    blo, bhi = np.array(info["content_lo"]), np.array(info["content_hi"])

    def cells(level):  # the cells of a mip that hold the content box (voxel_content_cell_lo/hi)
        lo_cell = np.floor((blo - o) / v / 2.0 ** level + 1e-3)
        return lo_cell, np.maximum(np.ceil((bhi - o) / v / 2.0 ** level - 1e-3) - 1, lo_cell)

    def closing_sample(p, a_, low, level):  # voxel_closing_sample: p's cell, kept within the box's cells
        lo_k, hi_k = cells(level)
        n_k = np.array(mips[level].shape[1:4][::-1], float)
        c = np.clip((p - o) / (v * 2.0 ** level), lo_k + 0.5, hi_k + 0.5) / n_k
        return sample_level(mips[level], c, 2 * a_ + 1 if low else 2 * a_)

    lo0, hi0 = cells(0)
    elo = np.maximum(o + (lo0 - 0.5) * v, o)
    ehi = np.minimum(o + (hi0 + 1.5) * v, o + extent)
    content_exit = max(float(np.min(np.where(d >= 0, ehi - origin, origin - elo) * inv)), 0.0)
    # how open each side of the content box is where the cone leaves it (content_sides_open)
    level = int(math.floor(lod_at(content_exit)))
    opens, lights = {}, {}
    for a_ in range(3):
        for low in (True, False):
            p = np.clip(origin + d * content_exit, blo, bhi)
            p[a_] = blo[a_] if low else bhi[a_]
            sv = closing_sample(p, a_, low, level)
            closed = 1.0 - math.exp(-SIGMA_MAX * sv[3]) if sv[3] > 0 else 0.0
            opens[(a_, low)] = 1.0 - min(closed / (1.0 - math.exp(-SIGMA_MAX)), 1.0)
            if opens[(a_, low)] < 1e-3:  # (a full wall read back a hair under full is closed)
                opens[(a_, low)] = 0.0
            lights[(a_, low)] = sv[:3] / sv[3] if closed > 1e-4 else np.zeros(3)
    # a closed side's light again where the disc first reaches it, times VCT_CLOSED_READ
    spread = np.sqrt(np.maximum(1.0 - d * d, 0.0))
    for a_ in range(3):
        for low in (True, False):
            if opens[(a_, low)] >= 1.0:
                continue
            toward = 0.5 * ratio * spread[a_] + (-d[a_] if low else d[a_])
            gap = max(origin[a_] - blo[a_] if low else bhi[a_] - origin[a_], 0.0)
            tk = CLOSED_READ * gap / toward if toward > 1e-6 else content_exit
            if tk >= content_exit:
                continue
            p = np.clip(origin + d * tk, blo, bhi)
            p[a_] = blo[a_] if low else bhi[a_]
            sv = closing_sample(p, a_, low, int(math.floor(lod_at(tk))))
            if sv[3] > 0 and 1.0 - math.exp(-SIGMA_MAX * sv[3]) > 1e-4:
                lights[(a_, low)] = sv[:3] / sv[3]

    # where the disc first reaches a side's plane (t_first)
    t_first = math.inf
    for a_ in range(3):
        for low in (True, False):
            toward = 0.5 * ratio * spread[a_] + (-d[a_] if low else d[a_])
            if toward > 1e-6:
                t_first = min(t_first, max(origin[a_] - blo[a_] if low else bhi[a_] - origin[a_], 0.0) / toward)

    def beyond(q, r):  # cone_footprint_beyond: the disc's shares beyond each side (None: inside)
        ext = np.maximum(r * spread, 1e-6)
        shares, crossed = {}, False
        for a_ in range(3):
            for low in (True, False):
                depth = (blo[a_] - (q[a_] - ext[a_])) if low else ((q[a_] + ext[a_]) - bhi[a_])
                crossed = crossed or depth > 0.0
                u = min(max(depth / (2.0 * ext[a_]), 0.0), 1.0)  # the shader's fit of the disc's segment
                shares[(a_, low)] = u * u * (3.0 - 2.0 * u) + 0.419 * u * (1.0 - u) * (1.0 - 2.0 * u)
        return shares if crossed else None

    def open_first_share():  # cone_open_first_share: the rays that cross an open side first
        t0 = max(t_first, 0.25 * v)
        if not (max_dist > t0):
            return 0.0
        sides = [(a_, low) for a_ in range(3) for low in (True, False)]
        gone, gone_all, share = {k: 0.0 for k in sides}, 0.0, 0.0
        ratio_step, t = 2.0 ** (math.log2(max_dist / t0) / OPEN_STEPS), t0
        for _ in range(OPEN_STEPS):
            if gone_all >= 0.995:
                break
            t *= ratio_step
            sh = beyond(origin + d * t, 0.5 * t * ratio)
            if sh is None:
                continue
            grow = {k: max(sh[k] - gone[k], 0.0) for k in sides}
            all_beyond = 1.0 - math.prod(1.0 - sh[k] for k in sides)
            if all_beyond > gone_all and sum(grow.values()) > 0:
                share += (all_beyond - gone_all) * sum(grow[k] * opens[k] for k in sides) / sum(grow.values())
            gone = {k: max(gone[k], sh[k]) for k in sides}
            gone_all = max(gone_all, all_beyond)
        return share

    def closing_density(tc, level):  # voxel_closing_density_mip: the closing surfaces' part of a sample
        n_k = np.maximum(np.array(info["dims"]) >> level, 1).astype(float)
        c = np.clip(tc, 0.5 / n_k, 1.0 - 0.5 / n_k)
        w = np.abs(d) / max(np.abs(d).sum(), 1e-6)
        lo_k, hi_k = cells(level)
        total = 0.0
        for a_ in range(3):
            low = d[a_] < 0
            closed = 1.0 - opens[(a_, low)]
            if closed <= 0.0:
                continue
            x = c[a_] * n_k[a_] - 0.5
            weight = min(max(1.0 - ((x - lo_k[a_]) if low else (hi_k[a_] - x)), 0.0), 1.0)
            cov = closed * (1.0 - math.exp(-SIGMA_MAX))
            total += w[a_] * weight * min(-math.log(1.0 - cov) / SIGMA_MAX, 1.0)
        return total

    def closing_density_lod(tc, lod):
        lo = math.floor(lod)
        a = closing_density(tc, lo) * 2.0 ** -lo
        return a if lo == lod else a + (closing_density(tc, lo + 1) * 2.0 ** (-lo - 1) - a) * (lod - lo)

    share_open = open_first_share() if t_first < math.inf and max(opens.values()) > 0 else 0.0
    sets_aside = share_open > 1e-4
    share_open = share_open if sets_aside else 0.0
    share_closed = 1.0 - share_open
    t_open, t_closed = share_open, share_closed
    rad, op, outside = np.zeros(3), 0.0, 0.0
    gone_open = gone_closed = 0.0

    def split(shares):  # content_sides_split: the closed segments, the open and closed shares
        o_ = sum(opens[k] * shares[k] for k in shares)
        cl = {k: (1.0 - opens[k]) * shares[k] for k in shares}
        scale = min(1.0, 1.0 / max(o_ + sum(cl.values()), 1e-6))
        return cl, o_ * scale, sum(cl.values()) * scale

    def meet_closed(d_closed, cl):  # cone_meet_closed: the closed share meets the closing surfaces
        nonlocal rad, op, t_closed, share_closed
        if d_closed <= 0.0 or share_closed <= 1e-6:
            return
        take = min(d_closed, share_closed)
        absorbed = t_closed * take / share_closed
        rad += absorbed * sum(cl[k] * lights[k] for k in cl) / max(sum(cl.values()), 1e-6)
        op += absorbed
        t_closed, share_closed = t_closed - absorbed, share_closed - take
    for _ in range(512):
        if dist >= end:
            break
        if op + outside >= threshold:
            if op > 0:  # (the rays set aside leave; the rest looks like what was seen)
                outside, t_open = outside + t_open, 0.0
                rad, op = rad * (1.0 - outside) / op, 1.0 - outside
            break
        seg = min(max(dist * ratio, v) * step_scale, end - dist)
        mid = dist + 0.5 * seg
        lod = lod_at(mid)
        tc = (origin + d * mid - o) / extent
        s = sample(mips, tc, d, lod)
        a = 1.0 - math.exp(-SIGMA_MAX * s[3] * seg / v)
        e = s[:3] * (a / s[3]) if s[3] > 1e-9 else np.zeros(3)
        a_open = a
        if sets_aside:  # the rays set aside see the sample without the closing surfaces
            a_open = 1.0 - math.exp(-SIGMA_MAX * max(s[3] - closing_density_lod(tc, lod), 0.0) * seg / v)
        e_open = s[:3] * (a_open / s[3]) if s[3] > 1e-9 else np.zeros(3)
        # (the shader skips this before the disc can reach a side's plane, t_first: the same result)
        shares = beyond(origin + d * mid, 0.5 * mid * ratio)
        if shares is not None:  # rays beyond an open side see the sky, beyond a closed one its surface
            cl, o_, c_ = split(shares)
            d_open, d_closed = max(o_ - gone_open, 0.0), max(c_ - gone_closed, 0.0)
            if d_open + d_closed > 0.0:
                if d_open > 0.0 and share_open > 1e-6:  # the rays set aside leave
                    take = min(d_open, share_open)
                    left = t_open * take / share_open
                    outside, t_open, share_open = outside + left, t_open - left, share_open - take
                meet_closed(d_closed, cl)  # the others meet the closed sides
                gone_open, gone_closed = max(gone_open, o_), max(gone_closed, c_)
        rad += t_closed * e + t_open * e_open
        op += t_closed * a + t_open * a_open
        t_closed *= 1.0 - a
        t_open *= 1.0 - a_open
        dist += seg
    escaped = dist >= exit_dist and exit_dist <= max_dist
    tb = np.where(d >= 0, bhi - origin, origin - blo) * inv  # the side the axis leaves through
    exit_axis = int(np.argmin(tb))
    if escaped and sets_aside and opens[(exit_axis, bool(d[exit_axis] < 0))] > 0.5:
        # past the axis' exit through an open side, the disc's segments beyond the closed sides
        # go on growing
        t = max(dist, t_first, 0.25 * v)
        for _ in range(OPEN_STEPS):
            if share_closed <= 1e-3 or t >= max_dist:
                break
            t = min(1.25 * t, max_dist)
            shares = beyond(origin + d * t, 0.5 * t * ratio)
            if shares is None:
                continue
            cl, _, c_ = split(shares)
            if c_ <= gone_closed:
                continue
            meet_closed(c_ - gone_closed, cl)
            gone_closed = c_
    if escaped:
        outside, t_open = outside + t_open, 0.0
    if escaped and op < 1.0:
        # the closing face of the content box's side the cone leaves through (at the mip it
        # samples there, clamped to the cells that hold the box), composited behind the rest
        a_ = exit_axis
        t_side = max(float(tb[a_]), 0.0)
        sv = closing_sample(origin + d * t_side, a_, d[a_] < 0, int(math.floor(lod_at(t_side))))
        alpha = 1.0 - math.exp(-SIGMA_MAX * sv[3]) if sv[3] > 0 else 0.0
        closing = sv[:3] * (alpha / sv[3]) if sv[3] > 1e-9 else np.zeros(3)
        rad += t_closed * closing
        op += t_closed * alpha
    return np.array([*rad, op])


def test_cone_tracer_matches_cpu_reference(renderer, grid):
    info, mips = grid
    rng = np.random.default_rng(3)
    origins, dirs, ratios = [], [], []
    for _ in range(160):  # (48 until the open sides: more cones cross the set-aside bookkeeping)
        origins.append(rng.uniform([-0.8, -0.8, 0.1], [0.8, 0.8, 1.6]))
        d = rng.normal(size=3)
        dirs.append(d / np.linalg.norm(d))
        ratios.append(rng.choice([0.1, 0.5, 1.04, 2.0]))
    origins, dirs, ratios = (np.array(a, np.float32) for a in (origins, dirs, ratios))
    max_dist = 3.0
    gpu = renderer.trace_cones(origins, dirs, ratios, max_dist)
    ext = [to_extinction(m) for m in mips]
    cpu = np.array([cpu_cone_trace(info, ext, origins[i].astype(float), dirs[i].astype(float),
                                   float(ratios[i]), max_dist) for i in range(len(origins))])
    assert (cpu[:, 3] > 0.05).sum() > 10, "the probes should hit something"
    # llvmpipe filters with reduced-precision weights: allow 1 % of the range
    err = np.abs(gpu - cpu)
    assert err[:, 3].max() < 0.02, err[:, 3].max()
    assert err[:, :3].max() < 0.02 * max(cpu[:, :3].max(), 0.1), err[:, :3].max()

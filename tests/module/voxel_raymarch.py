"""A ground-truth integrator of the voxel grid, independent of the cone tracer: many rays from a
point, each marched voxel by voxel through mip 0 (3D DDA, Amanatides & Woo 1987), no cones, no
mips, no filtering.

The voxel model it integrates is the one voxelization builds: a ray that enters a voxel across
its boundary perpendicular to axis k meets the surfaces of that voxel facing back along k (face
2k when travelling +k, 2k+1 when travelling -k), which cover a share alpha of the face and
radiate rgb / alpha (read_voxels' coverage form). The voxel the ray starts in is skipped, as the
cone tracer skips its first voxel. Rays that leave the grid see the sky.

So the difference between this and the renderer's cone gather is the error of the cones (their
apertures, mips, filtering and quadrature); the difference between this and Cycles is the error
of the voxels (their size, one-sided faces, injected light).
"""
import numpy as np


def cosine_directions(normal, count, seed=7):
    """Stratified cosine-weighted directions around `normal`: [count, 3] (count a square)."""
    side = int(round(np.sqrt(count)))
    rng = np.random.default_rng(seed)
    i, j = np.meshgrid(np.arange(side), np.arange(side), indexing='ij')
    u1 = (i.ravel() + rng.random(side * side)) / side
    u2 = (j.ravel() + rng.random(side * side)) / side
    r, phi = np.sqrt(u1), 2.0 * np.pi * u2
    local = np.stack([r * np.cos(phi), r * np.sin(phi), np.sqrt(np.maximum(0.0, 1.0 - u1))], axis=1)
    n = np.asarray(normal, float)
    n = n / np.linalg.norm(n)
    t = np.cross(n, [0.0, 0.0, 1.0]) if abs(n[2]) < 0.999 else np.cross(n, [1.0, 0.0, 0.0])
    t /= np.linalg.norm(t)
    b = np.cross(n, t)
    return local[:, :1] * t + local[:, 1:2] * b + local[:, 2:3] * n


def march(grid, info, origin, dirs, sky=(0.0, 0.0, 0.0)):
    """Radiance along each ray: [N, 3]. grid: read_voxels('radiance', 0) [6, Z, Y, X, 4]
    (premultiplied rgb, coverage); info: voxel_grid()."""
    dims = np.array(info['dims'])              # X, Y, Z
    v = float(info['voxel_size'])
    lo = np.array(info['origin'], float)
    dirs = np.asarray(dirs, float)
    n = len(dirs)
    g = (np.asarray(origin, float) - lo) / v    # grid coordinates
    cell = np.floor(g).astype(int)[None, :].repeat(n, 0)
    if (cell[0] < 0).any() or (cell[0] >= dims).any():
        return np.tile(np.asarray(sky, float), (n, 1))
    step = np.where(dirs >= 0, 1, -1)
    inv = 1.0 / np.where(np.abs(dirs) < 1e-12, 1e-12, np.abs(dirs))
    next_boundary = np.where(dirs >= 0, np.floor(g) + 1.0, np.floor(g))
    t_max = np.abs(next_boundary - g) * inv     # distance (in voxels) to the next boundary per axis
    t_delta = inv
    radiance = np.zeros((n, 3))
    trans = np.ones(n)
    alive = np.ones(n, bool)
    rgb, alpha = grid[..., :3], grid[..., 3]
    for _ in range(int(dims.sum()) + 3):
        if not alive.any():
            break
        axis = np.argmin(t_max, axis=1)
        rows = np.arange(n)
        cell[rows, axis] += step[rows, axis]
        t_max[rows, axis] += t_delta[rows, axis]
        inside = ((cell >= 0) & (cell < dims)).all(axis=1)
        escaped = alive & ~inside
        radiance[escaped] += trans[escaped, None] * np.asarray(sky, float)
        alive &= inside
        idx = np.nonzero(alive)[0]
        if len(idx) == 0:
            break
        ax = axis[idx]
        face = 2 * ax + (step[idx, ax] < 0)
        x, y, z = cell[idx, 0], cell[idx, 1], cell[idx, 2]
        a = alpha[face, z, y, x]
        c = np.where(a[:, None] > 0, rgb[face, z, y, x] / np.maximum(a, 1e-12)[:, None], 0.0)
        radiance[idx] += (trans[idx] * a)[:, None] * c
        trans[idx] *= 1.0 - a
        alive[idx[trans[idx] < 1e-4]] = False
    return radiance


def gather(grid, info, point, normal, count=4096, sky=(0.0, 0.0, 0.0)):
    """Cosine-weighted average incoming radiance at `point` (rays from one voxel off the surface
    along `normal`, as the renderer's gather starts): rgb."""
    v = float(info['voxel_size'])
    origin = np.asarray(point, float) + np.asarray(normal, float) / np.linalg.norm(normal) * v
    return march(grid, info, origin, cosine_directions(normal, count), sky).mean(axis=0)

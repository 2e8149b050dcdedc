"""The cone gather against an independent integrator of the same voxels (voxel_raymarch.py: rays
marched through mip 0, no cones): it validates the ray marcher on the closed furnace, then checks
that the cone gather converges towards it as the cone set gets finer (issue 7: a convergent
method), and measures how far each cone set is (docs/accuracy.md, "cones against voxels")."""
import numpy as np
import pytest
import voxel_raymarch
from native_scene import settings
from test_furnace import L, closed_box, interior_probes
from test_gi import cornell
from test_voxel_reference import SIGMA_MAX


def test_ray_marcher_returns_the_furnace_radiance(renderer):
    renderer.render(closed_box(), settings(voxel_resolution=32, emittance_mode="hdr", bounces=1,
                                           indirect_specular=False), 8, 8)
    info, grid = renderer.voxel_grid(), renderer.read_voxels("radiance", 0)
    points, normals = interior_probes(info["voxel_size"])
    got = np.array([voxel_raymarch.gather(grid, info, p, n, 1024) for p, n in zip(points, normals)])
    # a fully covered voxel transmits e^-VCT_SIGMA_MAX (0.25 %) of a ray that crosses it, and the
    # ray marcher has no closing face at the grid's border: the walls let that share out
    assert np.allclose(got / L, 1.0, atol=1e-3 + np.exp(-SIGMA_MAX)), (got.min() / L, got.max() / L)


PROBES = np.array([(x, y, 0.0) for x in (-0.6, 0.0, 0.6) for y in (-0.5, 0.0, 0.6)]
                  + [(0.0, 0.99, z) for z in (0.5, 1.0, 1.5)] + [(-0.99, 0.2, z) for z in (0.5, 1.2)],
                  np.float32)
PROBE_NORMALS = np.array([(0, 0, 1)] * 9 + [(0, -1, 0)] * 3 + [(1, 0, 0)] * 2, np.float32)


def cone_error(renderer, cones):
    """Mean |cone gather / ray-marched gather - 1| (luminance) over the probes of a Cornell box."""
    renderer.render(cornell(), settings(voxel_resolution=64, diffuse_cones=cones, emittance_mode="hdr",
                                        bounces=1, indirect_specular=False), 8, 8)
    info, grid = renderer.voxel_grid(), renderer.read_voxels("radiance", 0)
    lum = np.array([0.2126, 0.7152, 0.0722])
    cone = renderer.gather_diffuse(PROBES, PROBE_NORMALS)[:, :3] @ lum
    truth = np.array([voxel_raymarch.gather(grid, info, p, n, 4096) for p, n in zip(PROBES, PROBE_NORMALS)]) @ lum
    return float(np.mean(np.abs(cone / np.maximum(truth, 1e-6) - 1.0)))


def test_cone_gather_converges_to_the_voxels_as_cones_are_added(renderer):
    errors = {n: cone_error(renderer, n) for n in (1, 5, 9, 16)}
    # measured on llvmpipe: 0.90, 0.32, 0.20, 0.16
    for coarse, fine in ((1, 5), (5, 9), (9, 16)):
        assert errors[fine] <= errors[coarse] + 0.02, errors
    assert errors[16] < 0.5 * errors[1], errors  # and finer sets really get closer

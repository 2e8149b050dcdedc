"""The voxelization LOD mesh (spec 5.2.1, issue 9): the voxelization rasterizes the scene
simplified by meshoptimizer while no surface moves by more than `voxel_lod_error` voxels; the
G-buffer and the shadows keep the full mesh. Expected values: the closed furnace's analytic L
(the simplified walls must still close the box), and the same scene voxelized from the full mesh
(`voxel_lod_error = 0`), which a bound of a quarter voxel must not visibly change."""
import math

import numpy as np
import pytest
from native_scene import ortho_camera, relmse, settings, vn

L = 0.4


def tessellated_quad(scene, origin, u, v, normal, material, n=24, bump=0.0):
    """An n x n grid of quads from `origin` along u and v, one vertex per triangle corner (as the
    exporter writes Blender's corner normals), optionally bumped along the normal by
    bump * sin(...) (a gently curved surface the simplifier may flatten within its bound)."""
    o, u, v, nrm = (np.asarray(x, np.float64) for x in (origin, u, v, normal))
    def p(i, j):
        s, t = i / n, j / n
        return o + s * u + t * v + nrm * bump * math.sin(math.pi * s) * math.sin(math.pi * t)
    pos, tris = [], []
    for j in range(n):
        for i in range(n):
            for a, b, c in (((i, j), (i + 1, j), (i + 1, j + 1)), ((i, j), (i + 1, j + 1), (i, j + 1))):
                tris.append([len(pos), len(pos) + 1, len(pos) + 2])
                pos += [p(*a), p(*b), p(*c)]
    pos = np.asarray(pos, np.float32)
    normals = np.tile(np.asarray([normal], np.float32), (len(pos), 1))
    scene.add_mesh(pos, normals, np.zeros((0, 2), np.float32), np.asarray(tris, np.uint32),
                   np.full(len(tris), material, np.int32))


def tessellated_box(scene, material, half=1.0, n=24, bump=0.0):
    """A closed cube seen from inside: six tessellated walls, normals inward."""
    h = half
    walls = [((-h, -h, -h), (2 * h, 0, 0), (0, 2 * h, 0), (0, 0, 1)),    # floor
             ((-h, -h, h), (0, 2 * h, 0), (2 * h, 0, 0), (0, 0, -1)),    # ceiling
             ((-h, -h, -h), (0, 2 * h, 0), (0, 0, 2 * h), (1, 0, 0)),
             ((h, -h, -h), (0, 0, 2 * h), (0, 2 * h, 0), (-1, 0, 0)),
             ((-h, -h, -h), (0, 0, 2 * h), (2 * h, 0, 0), (0, 1, 0)),
             ((-h, h, -h), (2 * h, 0, 0), (0, 0, 2 * h), (0, -1, 0))]
    for o, u, v, nrm in walls:
        tessellated_quad(scene, o, u, v, nrm, material, n=n, bump=bump)


@pytest.mark.parametrize("res", [16, 64])
def test_the_lod_mesh_still_closes_the_furnace(renderer, res):
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(0.0,) * 3, ks=(0, 0, 0), f0=0.0, emission=(L,) * 3))
    tessellated_box(s, m)
    view = np.eye(4)
    view[2, 3] = -0.5
    s.camera = ortho_camera(view, 0.9, 0.01, 3.0)
    st = settings(voxel_resolution=res, diffuse_cones=9, emittance_mode="hdr", bounces=1,
                  indirect_specular=False, voxel_lod_error=0.25)
    _, stats = renderer.render(s, st, 8, 8)
    assert stats["triangles"] == 6 * 2 * 24 * 24
    assert stats["voxel_triangles"] <= stats["triangles"] / 50, stats["voxel_triangles"]  # flat walls: ~2 each
    voxel = renderer.voxel_grid()["voxel_size"]
    pts = np.array([(t, 0.1, -0.05) for t in np.linspace(0.0, 1.0 - 1.5 * voxel, 6)], np.float32)
    nrm = np.tile(np.array([[0.0, 0.0, 1.0]], np.float32), (len(pts), 1))
    g = renderer.gather_diffuse(pts, nrm)
    assert np.abs(g[:, :3] / L - 1.0).max() <= 0.03, g[:, :3]


def uv_sphere(scene, center, radius, material, rings=24, segments=48):
    """A smooth UV sphere (shared vertices, vertex normals)."""
    c = np.asarray(center, np.float64)
    pos, nrm, tris = [], [], []
    for i in range(rings + 1):
        th = math.pi * i / rings
        for j in range(segments + 1):
            ph = 2 * math.pi * j / segments
            n = np.array([math.sin(th) * math.cos(ph), math.sin(th) * math.sin(ph), math.cos(th)])
            pos.append(c + radius * n)
            nrm.append(n)
    for i in range(rings):
        for j in range(segments):
            a, b = i * (segments + 1) + j, (i + 1) * (segments + 1) + j
            tris += [[a, b, a + 1], [a + 1, b, b + 1]]
    scene.add_mesh(np.asarray(pos, np.float32), np.asarray(nrm, np.float32), np.zeros((0, 2), np.float32),
                   np.asarray(tris, np.uint32), np.full(len(tris), material, np.int32))


def lit_room(bump, sphere=False):
    s = vn.Scene()
    w = s.add_material(vn.Material(kd=(0.75,) * 3, ks=(0, 0, 0), f0=0.0))
    r = s.add_material(vn.Material(kd=(0.8, 0.1, 0.1), ks=(0, 0, 0), f0=0.0))
    tessellated_quad(s, (-1, -1, 0), (2, 0, 0), (0, 2, 0), (0, 0, 1), w, bump=bump)        # floor
    tessellated_quad(s, (-1, 1, 0), (2, 0, 0), (0, 0, 2), (0, -1, 0), w, bump=bump)        # back wall
    tessellated_quad(s, (-1, -1, 0), (0, 2, 0), (0, 0, 2), (1, 0, 0), r, bump=bump)        # red wall
    tessellated_quad(s, (-1, -1, 2), (0, 2, 0), (2, 0, 0), (0, 0, -1), w, bump=bump)       # ceiling
    if sphere:
        g = s.add_material(vn.Material(kd=(0.1, 0.7, 0.1), ks=(0, 0, 0), f0=0.0))
        uv_sphere(s, (0.2, 0.3, 0.45), 0.45, g)
    s.add_light(vn.Light(position=(0.3, -0.2, 1.9), direction=(0, 0, -1), intensity=(30,) * 3,
                         fov=math.radians(150), cone_cos=math.cos(math.radians(70)), radius=0.05))
    view = np.array([[1, 0, 0, 0], [0, 0, 1, -1], [0, -1, 0, -5], [0, 0, 0, 1]], float)
    s.camera = ortho_camera(view, 1.05, 0.1, 10.0)
    return s


def test_a_quarter_voxel_lod_leaves_the_image_as_the_full_mesh_gives_it(renderer):
    """A room of finely tessellated flat walls with a smooth sphere in it. (Walls that bulge by a
    fraction of a voxel are the adversarial case: flattening a 1 cm bulge on the grid's border
    changed the indirect light by up to 5 % locally, relMSE 3.7e-3 at 32 voxels — any
    simplification, even within 0.6 mm, moved it by 1.3e-3: the voxelizer's coverage depends on
    the triangles' sizes, not only on the surface. docs/gi.md.)"""
    base = dict(voxel_resolution=32, bounces=2, emittance_mode="hdr", diffuse_cones=9)
    scene = lit_room(bump=0.0, sphere=True)
    full, sf = renderer.render(scene, settings(voxel_lod_error=0.0, **base), 64, 64)
    lod, sl = renderer.render(scene, settings(voxel_lod_error=0.25, **base), 64, 64)
    assert sf["voxel_triangles"] == sf["triangles"]
    assert sl["voxel_triangles"] < sf["triangles"] / 5, sl["voxel_triangles"]
    err = relmse(lod, full)
    assert err < 1e-3, err
    # and the indirect light is there to be changed (GI off differs from both by far more)
    direct, _ = renderer.render(scene, settings(gi=False), 64, 64)
    assert relmse(direct, full) > 50 * max(err, 1e-5)


def test_lod_error_is_validated(renderer):
    with pytest.raises(ValueError, match="voxel_lod_error"):
        renderer.render(lit_room(0.0), settings(voxel_lod_error=-1.0), 8, 8)

"""Instances (issue 9 item 4): meshes in object space drawn at per-instance object-to-world
matrices, which the shadow, geometry and voxelization passes apply on the GPU. Expected values
come from outside the renderer: the same geometry baked to world space here with numpy
(positions by the matrix, normals by its inverse transpose, mirrored triangles re-wound, as the
add-on's exporter used to do), rendered as plain meshes; and a scene built from scratch (a new
Scene object: everything uploaded afresh) for the updates. Target: relMSE <= 1e-6 (the same
triangles, rasterized by the same passes; only float rounding of the transform differs). The
upload counters (mesh_uploads, transform_updates, uploaded_bytes) are the renderer's own report
of what it sent, checked against what the edit touched."""
import math

import numpy as np
import pytest
from native_scene import add_point_light, box, ortho_camera, relmse, settings, vn

SIZE = 64
ST = dict(voxel_resolution=32, bounces=1, emittance_mode="hdr", diffuse_cones=9)


def cube_arrays():
    """A unit cube centred on the origin: 6 faces of 2 triangles, a vertex per corner of a face
    (flat normals), as the exporter writes corner normals."""
    faces = [((0, 0, 1), [(-1, -1, 1), (1, -1, 1), (1, 1, 1), (-1, 1, 1)]),
             ((0, 0, -1), [(-1, -1, -1), (-1, 1, -1), (1, 1, -1), (1, -1, -1)]),
             ((1, 0, 0), [(1, -1, -1), (1, 1, -1), (1, 1, 1), (1, -1, 1)]),
             ((-1, 0, 0), [(-1, -1, -1), (-1, -1, 1), (-1, 1, 1), (-1, 1, -1)]),
             ((0, 1, 0), [(-1, 1, -1), (-1, 1, 1), (1, 1, 1), (1, 1, -1)]),
             ((0, -1, 0), [(-1, -1, -1), (1, -1, -1), (1, -1, 1), (-1, -1, 1)])]
    pos, nrm, tri = [], [], []
    for n, corners in faces:
        b = len(pos)
        pos += [np.multiply(c, 0.5) for c in corners]
        nrm += [n] * 4
        tri += [[b, b + 1, b + 2], [b, b + 2, b + 3]]
    return (np.asarray(pos, np.float32), np.asarray(nrm, np.float32), np.zeros((0, 2), np.float32),
            np.asarray(tri, np.uint32))


def room_arrays():
    """Floor, back wall and a red left wall of a 2 m room (one mesh, two materials: 0 and 1)."""
    quads = [([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [0, 0, 1], 0),
             ([[-1, 1, 0], [1, 1, 0], [1, 1, 2], [-1, 1, 2]], [0, -1, 0], 0),
             ([[-1, -1, 0], [-1, 1, 0], [-1, 1, 2], [-1, -1, 2]], [1, 0, 0], 1),
             ([[-1, -1, 2], [-1, 1, 2], [1, 1, 2], [1, -1, 2]], [0, 0, -1], 0)]
    pos, nrm, tri, mid = [], [], [], []
    for corners, n, m in quads:
        b = len(pos)
        pos += corners
        nrm += [n] * 4
        tri += [[b, b + 1, b + 2], [b, b + 2, b + 3]]
        mid += [m, m]
    return (np.asarray(pos, np.float32), np.asarray(nrm, np.float32), np.zeros((0, 2), np.float32),
            np.asarray(tri, np.uint32), np.asarray(mid, np.int32))


def rot_z(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    return m


def rot_x(deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    m = np.eye(4)
    m[1:3, 1:3] = [[c, -s], [s, c]]
    return m


def trs(t, r, s):
    m = np.diag([s[0], s[1], s[2], 1.0])
    m = r @ m
    m[:3, 3] = t
    return m


# rotated + non-uniformly scaled; mirrored (negative scale on x); a plain translation
T_ROTATED = trs((-0.37, 0.21, 0.33), rot_z(31.0) @ rot_x(17.0), (0.71, 0.43, 0.62))
T_MIRRORED = trs((0.46, -0.18, 0.27), rot_z(-23.0), (-0.52, 0.38, 0.54))
T_MOVED = trs((0.13, 0.41, 0.52), rot_z(64.0) @ rot_x(-29.0), (0.44, 0.61, 0.37))


def bake(positions, normals, indices, m):
    """World-space arrays of an instance, by numpy (the independent implementation)."""
    a = m[:3, :3]
    p = (positions.astype(np.float64) @ a.T + m[:3, 3]).astype(np.float32)
    n = normals.astype(np.float64) @ np.linalg.inv(a)  # rows: (A^-T n)^T
    n = (n / np.linalg.norm(n, axis=1, keepdims=True)).astype(np.float32)
    idx = indices[:, [0, 2, 1]] if np.linalg.det(a) < 0 else indices
    return p, n, np.ascontiguousarray(idx)


def base_scene():
    s = vn.Scene()
    s.add_material(vn.Material(kd=(0.75,) * 3, ks=(0, 0, 0), f0=0.0))
    s.add_material(vn.Material(kd=(0.8, 0.05, 0.05), ks=(0, 0, 0), f0=0.0))
    s.add_material(vn.Material(kd=(0.1, 0.7, 0.1), ks=(0.3,) * 3, ns=40.0, f0=0.04))
    s.add_light(vn.Light(position=(0.3, -0.4, 1.9), direction=(0, 0, -1), intensity=(30,) * 3,
                         fov=math.radians(150), cone_cos=math.cos(math.radians(70)), radius=0.05))
    s.world_color = (0.02, 0.02, 0.03)
    view = np.array([[1, 0, 0, 0], [0, 0, 1, -1], [0, -1, 0, -5], [0, 0, 0, 1]], float)  # eye (0,-5,1) looking +y
    s.camera = ortho_camera(view, 1.05, 0.1, 10.0)
    return s


def instanced_scene(transforms):
    """The room (mesh 0) and one cube mesh (mesh 1) drawn at each of `transforms`."""
    s = base_scene()
    rp, rn, ruv, rt, rm = room_arrays()
    s.add_mesh(rp, rn, ruv, rt, rm)
    cp, cn, cuv, ct = cube_arrays()
    s.add_mesh(cp, cn, cuv, ct, np.full(len(ct), 2, np.int32), transform=transforms[0])
    for m in transforms[1:]:
        s.add_instance(1, m)
    return s


def baked_scene(transforms):
    """The same geometry as plain world-space meshes, transformed by numpy."""
    s = base_scene()
    rp, rn, ruv, rt, rm = room_arrays()
    s.add_mesh(rp, rn, ruv, rt, rm)
    cp, cn, cuv, ct = cube_arrays()
    for m in transforms:
        p, n, t = bake(cp, cn, ct, m)
        s.add_mesh(p, n, cuv, t, np.full(len(t), 2, np.int32))
    return s


def test_instances_render_as_the_geometry_baked_by_numpy(renderer):
    transforms = [T_ROTATED, T_MIRRORED]
    ref, sr = renderer.render(baked_scene(transforms), settings(**ST), SIZE, SIZE)
    img, si = renderer.render(instanced_scene(transforms), settings(**ST), SIZE, SIZE)
    assert np.isfinite(img).all()
    assert si["instances"] == 3 and si["mesh_uploads"] == 2 and sr["mesh_uploads"] == 3
    assert si["triangles"] == sr["triangles"] == 8 + 2 * 12
    err = relmse(img, ref)
    assert err <= 1e-6, err
    # and the cubes are there to be got wrong: without them the image differs by far more
    empty, _ = renderer.render(baked_scene([]), settings(**ST), SIZE, SIZE)
    assert relmse(empty, ref) > 1e-3


def test_the_mirrored_instance_alone_matches_numpy(renderer):
    """Negative scale: normals by the inverse transpose keep pointing out of the cube (the
    cofactor matrix alone would flip them: its determinant is negative)."""
    ref, _ = renderer.render(baked_scene([T_MIRRORED]), settings(**ST), SIZE, SIZE)
    img, _ = renderer.render(instanced_scene([T_MIRRORED]), settings(**ST), SIZE, SIZE)
    assert relmse(img, ref) <= 1e-6
    g_ref, _ = renderer.render(baked_scene([T_MIRRORED]), settings(debug_view="normal", **ST), SIZE, SIZE)
    g_img, _ = renderer.render(instanced_scene([T_MIRRORED]), settings(debug_view="normal", **ST), SIZE, SIZE)
    assert np.abs(g_img - g_ref).max() <= 1e-3


def test_a_transform_update_uploads_no_mesh_and_renders_as_built_from_scratch(renderer):
    scene = instanced_scene([T_ROTATED, T_MIRRORED])
    _, first = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert first["mesh_uploads"] == 2
    scene.set_instance_transform(2, T_MOVED)  # instance 2: the mirrored cube
    img, moved = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert moved["mesh_uploads"] == 0 and not moved["uploaded"]
    assert moved["transform_updates"] == 3
    assert moved["uploaded_bytes"] == 3 * 128  # three matrices (model + normal, 2 x 64 bytes)
    assert moved["rasterized"] and moved["shadows_drawn"] and moved["gbuffer_drawn"]
    fresh, fs = renderer.render(instanced_scene([T_ROTATED, T_MOVED]), settings(**ST), SIZE, SIZE)
    assert fs["mesh_uploads"] == 2
    err = relmse(img, fresh)
    assert err <= 1e-6, err
    before, _ = renderer.render(instanced_scene([T_ROTATED, T_MIRRORED]), settings(**ST), SIZE, SIZE)
    assert relmse(before, fresh) > 1e-4  # the move is visible


def test_editing_one_of_two_meshes_uploads_that_mesh(renderer):
    scene = instanced_scene([T_ROTATED])
    renderer.render(scene, settings(**ST), SIZE, SIZE)
    cp, cn, cuv, ct = cube_arrays()
    wedge = cp.copy()
    wedge[wedge[:, 2] > 0, 0] *= 0.3  # the cube's top face narrowed: a new geometry
    scene.replace_mesh(1, wedge, cn, cuv, ct, np.full(len(ct), 2, np.int32))
    img, st = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert st["mesh_uploads"] == 1 and st["transform_updates"] == 0
    assert st["uploaded_bytes"] == len(wedge) * 32 + len(ct) * 12  # its vertices and indices alone
    fresh_scene = base_scene()
    rp, rn, ruv, rt, rm = room_arrays()
    fresh_scene.add_mesh(rp, rn, ruv, rt, rm)
    fresh_scene.add_mesh(wedge, cn, cuv, ct, np.full(len(ct), 2, np.int32), transform=T_ROTATED)
    fresh, _ = renderer.render(fresh_scene, settings(**ST), SIZE, SIZE)
    assert relmse(img, fresh) <= 1e-6
    # another instance of a mesh already there uploads no mesh either
    renderer.render(scene, settings(**ST), SIZE, SIZE)  # (the renderer holds one scene: back to this one)
    scene.add_instance(1, T_MOVED)
    _, st = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert st["mesh_uploads"] == 0 and st["instances"] == 3


def test_a_material_edit_uploads_no_mesh(renderer):
    scene = instanced_scene([T_ROTATED])
    renderer.render(scene, settings(**ST), SIZE, SIZE)
    scene.set_material(2, vn.Material(kd=(0.7, 0.6, 0.1), ks=(0, 0, 0), f0=0.0))
    img, st = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert st["mesh_uploads"] == 0 and st["materials_uploaded"] and st["transform_updates"] == 0
    fresh_scene = instanced_scene([T_ROTATED])
    fresh_scene.set_material(2, vn.Material(kd=(0.7, 0.6, 0.1), ks=(0, 0, 0), f0=0.0))
    fresh, _ = renderer.render(fresh_scene, settings(**ST), SIZE, SIZE)
    assert relmse(img, fresh) <= 1e-6


def test_hidden_and_zero_scale_instances_draw_nothing_and_no_nan(renderer):
    ref, _ = renderer.render(instanced_scene([T_ROTATED]), settings(**ST), SIZE, SIZE)
    zero = trs((0.1, 0.2, 0.5), np.eye(4), (0.0, 0.0, 0.0))  # collapsed to a point inside the room
    flat = trs((0.2, 0.1, 0.6), rot_z(20.0), (0.5, 0.0, 0.5))  # flattened to a plane (det 0)
    scene = instanced_scene([T_ROTATED, zero, T_MOVED])
    scene.set_instance_visible(3, False)
    img, st = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert np.isfinite(img).all() and st["instances"] == 3  # the room, the rotated and the collapsed cube
    assert relmse(img, ref) <= 1e-6
    scene.set_instance_transform(2, flat)  # singular, not zero: normals from the cofactor matrix
    img, _ = renderer.render(scene, settings(**ST), SIZE, SIZE)
    assert np.isfinite(img).all()


def test_lod_error_bound_follows_the_instance_scale(renderer):
    """The voxelization LOD mesh is built per mesh in object space with the world bound divided by
    the instance's scale: a mesh scaled by 4 (exact in floats) simplifies to the same triangles as
    the same mesh baked at 4x its size."""
    n = 16
    pos, tris = [], []
    xs = np.linspace(-0.25, 0.25, n + 1)
    for j in range(n + 1):
        for i in range(n + 1):
            x, y = xs[i], xs[j]
            pos.append((x, y, 0.0625 + 0.004 * math.sin(9 * x) * math.cos(7 * y)))
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            tris += [[a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]]
    pos = np.asarray(pos, np.float32)
    nrm = np.tile(np.array([[0, 0, 1]], np.float32), (len(pos), 1))
    tris = np.asarray(tris, np.uint32)
    mids = np.zeros(len(tris), np.int32)
    m = np.diag([4.0, 4.0, 4.0, 1.0])  # no translation: the baked positions are exactly 4x
    inst = base_scene()
    inst.add_mesh(pos, nrm, np.zeros((0, 2), np.float32), tris, mids, transform=m)
    baked = base_scene()
    p, nn, t = bake(pos, nrm, tris, m)
    baked.add_mesh(p, nn, np.zeros((0, 2), np.float32), t, mids)
    st = settings(voxel_lod_error=0.25, **ST)
    img_b, sb = renderer.render(baked, st, SIZE, SIZE)
    img_i, si = renderer.render(inst, st, SIZE, SIZE)
    assert si["voxel_triangles"] == sb["voxel_triangles"] < sb["triangles"]
    assert relmse(img_i, img_b) <= 1e-6
    # the same mesh at scale 1/4 of that (same world error): a coarser object-space bound
    inst.set_instance_transform(0, m @ np.diag([0.25, 0.25, 0.25, 1.0]))
    _, small = renderer.render(inst, st, SIZE, SIZE)
    assert small["voxel_triangles"] <= si["voxel_triangles"]


def test_bad_transforms_are_refused(renderer):
    scene = instanced_scene([T_ROTATED])
    bad = T_ROTATED.copy()
    bad[0, 0] = float("nan")
    with pytest.raises(ValueError, match="finite"):
        scene.set_instance_transform(1, bad)
    proj = np.eye(4)
    proj[3, 2] = 1.0
    with pytest.raises(ValueError, match="affine"):
        scene.add_instance(1, proj)
    huge = np.diag([1e38, 1e38, 1e38, 1.0])
    huge[:3, 3] = 3e38  # 3e38 + 0.5e38 overflows float
    with pytest.raises(ValueError, match="float range"):
        scene.set_instance_transform(1, huge)
    with pytest.raises(IndexError):
        scene.set_instance_transform(7, T_ROTATED)
    with pytest.raises(IndexError):
        scene.add_instance(5, T_ROTATED)
    assert scene.instance_count == 2
    img, _ = renderer.render(scene, settings(**ST), 16, 16)
    assert np.isfinite(img).all()


def test_snapshot_keeps_instances(renderer, tmp_path):
    scene = instanced_scene([T_ROTATED, T_MIRRORED])
    scene.set_instance_visible(1, False)
    path = str(tmp_path / "inst.vctscene")
    scene.save(path, settings(**ST))
    loaded, st = vn.Scene.load(path)
    assert loaded.mesh_count == 2 and loaded.instance_count == 3
    mesh, matrix, visible = loaded.instance(2)
    assert mesh == 1 and visible and np.allclose(matrix, T_MIRRORED, atol=1e-6)
    assert not loaded.instance(1)[2]
    a, _ = renderer.render(scene, settings(**ST), SIZE, SIZE)
    b, _ = renderer.render(loaded, st, SIZE, SIZE)
    assert relmse(b, a) <= 1e-6


def test_instances_outside_a_shadow_frustum_or_the_view_are_not_drawn_and_change_nothing(monkeypatch):
    """Frustum culling (GpuScene::instance_outside): an instance whose world box lies beyond one
    side of a shadow map's frustum or of the camera's is not drawn. A room of six wall instances
    with a point light (six 90-degree frusta: each has a wall behind it), blocks on the floor and
    the camera looking past two of them: culling must skip draws (instances_culled) and leave the image
    exactly as drawing every instance does (VCT_FRUSTUM_CULL=0), shadows, G-buffer and GI."""
    s = vn.Scene()
    wall = s.add_material(vn.Material(kd=(0.7, 0.7, 0.7), ks=(0, 0, 0), f0=0.0))
    red = s.add_material(vn.Material(kd=(0.8, 0.2, 0.1), ks=(0.2, 0.2, 0.2), f0=0.04))
    box(s, (-2.0, -2.0, 0.0), (2.0, 2.0, 3.0), wall, inward=True)
    for x, y in [(-1.2, -1.2), (1.2, -1.0), (0.9, 1.3), (-1.0, 1.1)]:
        box(s, (x - 0.3, y - 0.3, 0.0), (x + 0.3, y + 0.3, 0.8), red)
    add_point_light(s, (0.2, -0.3, 2.2), 40.0)
    # at (0, -1.9, 1.5) looking along +Y, +Z up, 50 degrees: the two front blocks are beside the view
    eye = np.array([0.0, -1.9, 1.5])
    view = np.eye(4)
    view[:3, :3] = [[1.0, 0, 0], [0, 0, 1.0], [0, -1.0, 0]]
    view[:3, 3] = -view[:3, :3] @ eye
    f, near, far = 1.0 / math.tan(math.radians(25.0)), 0.05, 50.0
    proj = np.zeros((4, 4))
    proj[0, 0], proj[1, 1] = f, f
    proj[2, 2], proj[2, 3], proj[3, 2] = -(far + near) / (far - near), -2.0 * far * near / (far - near), -1.0
    s.camera = vn.Camera(view, proj, near, far, False)
    st = settings(voxel_resolution=32, bounces=2, emittance_mode="hdr", indirect_specular=True)
    images = {}
    for cull in ("0", "1"):
        monkeypatch.setenv("VCT_FRUSTUM_CULL", cull)
        img, stats = vn.Renderer().render(s, st, 48, 48)
        images[cull] = (img, stats["instances_culled"])
    assert images["0"][1] == 0
    # each of the six frusta has at least the wall behind it outside; the view the two front blocks
    assert images["1"][1] >= 7, images["1"][1]
    assert np.isfinite(images["1"][0]).all()
    assert relmse(images["1"][0], images["0"][0]) <= 1e-9, relmse(images["1"][0], images["0"][0])

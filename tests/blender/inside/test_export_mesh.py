"""Mesh export: evaluated geometry (modifiers, instances) -> world-space triangle arrays."""

import math

import bpy
import numpy as np
import pytest

from conftest import add_cube, depsgraph, link, principled_material, rad
from vct.export import mesh as mesh_export
from vct.export.material import MaterialTable
from vct.export.scene import Issues


def export():
    issues = Issues()
    table = MaterialTable(issues)
    meshes = mesh_export.export_meshes(depsgraph(), table.slot_lut, issues)
    return meshes, table, issues


def test_default_cube(default_scene):
    meshes, table, issues = export()
    assert len(meshes) == 1 and not issues
    m = meshes[0]
    assert m.positions.shape == (24, 3) and m.positions.dtype == np.float32   # one per loop
    assert m.normals.shape == (24, 3) and m.uvs.shape == (24, 2)
    assert m.indices.shape == (12, 3) and m.indices.dtype == np.uint32
    assert m.material_ids.shape == (12,) and m.material_ids.dtype == np.int32
    assert np.linalg.norm(m.normals, axis=1) == pytest.approx(np.ones(24), abs=1e-6)
    # flat shading: every normal is a face axis
    assert np.abs(m.normals).max(axis=1) == pytest.approx(np.ones(24), abs=1e-6)
    assert table.names[int(m.material_ids[0])] == "Material"
    lo, hi = mesh_export.bounds(meshes)
    assert lo == pytest.approx((-1, -1, -1)) and hi == pytest.approx((1, 1, 1))


def test_front_faces_are_counter_clockwise_around_the_normal(default_scene):
    m = export()[0][0]
    p = m.positions[m.indices.astype(np.int64)]
    geometric = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert (np.einsum("ij,ij->i", geometric, m.normals[m.indices[:, 0]]) > 0).all()


def test_world_transform_is_applied(default_scene):
    cube = bpy.data.objects["Cube"]
    cube.location = (10, 0, 0)
    cube.rotation_euler = (0, 0, rad(45))
    cube.scale = (2, 1, 1)
    m = export()[0][0]
    expected = np.array([cube.matrix_world @ v.co for v in cube.data.vertices])
    got = np.unique(np.round(m.positions, 4), axis=0)
    assert got == pytest.approx(np.unique(np.round(expected, 4), axis=0), abs=1e-4)
    # Normals use the inverse transpose: after a non-uniform scale they stay perpendicular.
    p = m.positions[m.indices.astype(np.int64)]
    edge = p[:, 1] - p[:, 0]
    assert np.abs(np.einsum("ij,ij->i", edge, m.normals[m.indices[:, 0]])).max() < 1e-5


def test_mirrored_object_keeps_front_faces(default_scene):
    bpy.data.objects["Cube"].scale = (-1, 1, 1)
    m = export()[0][0]
    p = m.positions[m.indices.astype(np.int64)]
    geometric = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    assert (np.einsum("ij,ij->i", geometric, m.normals[m.indices[:, 0]]) > 0).all()


def test_to_world_normals_use_the_inverse_transpose():
    local = mesh_export.LocalMesh(
        positions=np.array([[0, 0, 0], [1, -1, 0], [0, 0, 1]], dtype=np.float32),
        normals=np.tile(np.array([[1, 1, 0]], dtype=np.float32) / math.sqrt(2), (3, 1)),
        uvs=np.zeros((0, 2), dtype=np.float32),
        indices=np.array([[0, 1, 2]]), material_index=np.array([0]))
    scale = np.diag([2.0, 1.0, 1.0, 1.0])
    data, dropped = mesh_export.to_world(local, scale, [7])
    assert dropped == 0
    expected = np.array([0.5, 1.0, 0.0]) / np.linalg.norm([0.5, 1.0, 0.0])
    assert data.normals[0] == pytest.approx(expected, abs=1e-6)
    assert data.positions[1] == pytest.approx((2, -1, 0))
    assert list(data.material_ids) == [7]


def test_modifiers_are_applied(default_scene):
    cube = bpy.data.objects["Cube"]
    mod = cube.modifiers.new("Subdivision", 'SUBSURF')
    mod.levels = 1
    mod.render_levels = 1
    m = export()[0][0]
    assert m.indices.shape == (48, 3)


def test_material_slots_map_to_scene_materials_and_clamp(default_scene):
    cube = bpy.data.objects["Cube"]
    red, _ = principled_material("Red", **{"Base Color": (1, 0, 0, 1)})
    cube.data.materials.append(red)
    for i, poly in enumerate(cube.data.polygons):
        poly.material_index = {0: 1, 1: 5}.get(i, 0)  # 5 is past the last slot: use the last
    meshes, table, _ = export()
    names = [table.names[int(i)] for i in meshes[0].material_ids]
    assert names.count("Red") == 4 and names.count("Material") == 8


def test_collection_instances_are_exported_per_instance(empty_scene):
    coll = bpy.data.collections.new("Things")
    mesh = bpy.data.meshes.new("Tri")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
    coll.objects.link(bpy.data.objects.new("Tri", mesh))
    for i, x in enumerate((-5.0, 5.0)):
        empty = link(empty_scene, bpy.data.objects.new("Inst%d" % i, None))
        empty.instance_type = 'COLLECTION'
        empty.instance_collection = coll
        empty.location = (x, 0, 0)
    meshes, _, _ = export()
    assert sorted(float(m.positions[:, 0].min()) for m in meshes) == pytest.approx([-5.0, 5.0])


def test_vertex_instancing_hides_the_parent(empty_scene):
    bpy.ops.mesh.primitive_plane_add(size=4)
    parent = bpy.context.active_object
    parent.instance_type = 'VERTS'
    parent.show_instancer_for_viewport = False
    parent.show_instancer_for_render = False
    child = add_cube(empty_scene, "Child", size=0.5)
    child.parent = parent
    meshes, _, _ = export()
    # 4 instances; a viewport depsgraph also shows the original child, a render one hides it.
    assert [m.name for m in meshes].count("Child") in (4, 5)
    assert "Plane" not in [m.name for m in meshes]
    corners = sorted({(round(float(m.positions[:, 0].mean())), round(float(m.positions[:, 1].mean())))
                      for m in meshes} - {(0, 0)})
    assert corners == [(-2, -2), (-2, 2), (2, -2), (2, 2)]


def test_objects_without_faces_are_skipped(empty_scene):
    verts = bpy.data.meshes.new("Points")
    verts.from_pydata([(0, 0, 0), (1, 0, 0)], [(0, 1)], [])
    link(empty_scene, bpy.data.objects.new("Points", verts))
    curve = bpy.data.curves.new("Wire", 'CURVE')
    spline = curve.splines.new('POLY')
    spline.points.add(1)
    link(empty_scene, bpy.data.objects.new("Wire", curve))
    text = bpy.data.curves.new("Text", 'FONT')
    text.body = "V"
    link(empty_scene, bpy.data.objects.new("Text", text))
    bevelled = bpy.data.curves.new("Tube", 'CURVE')
    bevelled.bevel_depth = 0.1
    spline = bevelled.splines.new('POLY')
    spline.points.add(1)
    spline.points[1].co = (1, 0, 0, 1)
    link(empty_scene, bpy.data.objects.new("Tube", bevelled))
    bpy.ops.surface.primitive_nurbs_surface_sphere_add(location=(5, 0, 0))
    bpy.ops.object.metaball_add(location=(-5, 0, 0))
    meshes, _, _ = export()
    # Each once (3.x lists curve-like objects twice: as themselves and as their mesh).
    assert sorted(m.name for m in meshes) == ["Mball", "SurfSphere", "Text", "Tube"]


def test_mesh_without_uvs_has_empty_uv_array(empty_scene):
    mesh = bpy.data.meshes.new("Tri")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (0, 1, 0)], [], [(0, 1, 2)])
    link(empty_scene, bpy.data.objects.new("Tri", mesh))
    m = export()[0][0]
    assert m.uvs.shape == (0, 2)
    assert m.material_ids.tolist() == [MaterialTable.DEFAULT_INDEX]


def test_smooth_shading_shares_normals_across_faces(empty_scene):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=16, ring_count=8)
    bpy.ops.object.shade_smooth()
    m = export()[0][0]
    radial = m.positions / np.linalg.norm(m.positions, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", radial, m.normals).min() > 0.99


def _sharp_by_angle(mesh, degrees):
    """Sharp edges above ``degrees``: auto smooth before 4.1, sharp_edge data after."""
    if bpy.app.version >= (4, 1, 0):
        mesh.set_sharp_from_angle(angle=np.radians(degrees))
    else:
        mesh.use_auto_smooth = True
        mesh.auto_smooth_angle = np.radians(degrees)


def test_sharp_edges_of_a_smooth_cube_give_face_normals(empty_scene):
    bpy.ops.mesh.primitive_cube_add(size=2.0)
    bpy.ops.object.shade_smooth()
    _sharp_by_angle(bpy.context.active_object.data, 30.0)
    m = export()[0][0]
    # every corner normal is its face's axis: one component +-1, the others 0
    assert np.abs(m.normals).max(axis=1) == pytest.approx(1.0, abs=1e-5)
    assert np.sort(np.abs(m.normals), axis=1)[:, :2] == pytest.approx(0.0, abs=1e-5)


def test_custom_normals_are_exported(empty_scene):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=4)
    mesh = bpy.context.active_object.data
    if bpy.app.version < (4, 1, 0):
        mesh.use_auto_smooth = True  # custom normals need it before 4.1
    mesh.normals_split_custom_set([(0.0, 0.0, 1.0)] * len(mesh.loops))
    m = export()[0][0]
    assert m.normals == pytest.approx(np.tile((0.0, 0.0, 1.0), (len(m.normals), 1)), abs=1e-4)


def test_non_finite_vertices_drop_their_triangles(default_scene):
    cube = bpy.data.objects["Cube"]
    cube.data.vertices[0].co = (float("nan"), 0.0, 0.0)
    meshes, _, issues = export()
    m = meshes[0]
    assert 3 <= 12 - m.indices.shape[0] <= 6
    assert np.isfinite(m.positions).all() and np.isfinite(m.normals).all()
    assert issues.kinds() == ["nonfinite"]
    assert "Cube" in issues.messages()[0]


def test_mesh_data_is_accepted_by_the_native_module(default_scene, vn):
    meshes, table, _ = export()
    scene = vn.Scene()
    for desc in table.descs:
        scene.add_material(desc.to_native(vn))
    for m in meshes:
        m.add_to(scene)
    assert scene.triangle_count == 12


def test_instance_past_the_float_range_is_skipped_and_named(default_scene, vn):
    """A transform that takes the mesh past float32 (the native module refuses it,
    tests/module/test_instances.py) skips that instance and names it; the rest is drawn."""
    from vct.export import export_scene, to_native
    bpy.ops.mesh.primitive_cube_add()
    far = bpy.context.active_object
    far.name = "Far"
    far.scale = (1e38, 1e38, 1e38)   # 3e38 + 1e38 overflows float
    far.location = (3e38, 0.0, 0.0)   # (the operator clamps its location to 1e12)
    exported = export_scene(depsgraph())
    scene, _settings = to_native(vn, exported)
    lines = [l for l in exported.issues.messages() if l.startswith("Triangles with non-finite")]
    assert len(lines) == 1 and "Far (" in lines[0] and "float range" in lines[0], exported.issues.messages()
    assert "Cube" not in lines[0]
    assert scene.instance_count == 1   # the default cube

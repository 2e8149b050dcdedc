"""Meshes: evaluated Blender geometry -> world-space triangle arrays for ``Scene.add_mesh``.

One native vertex per Blender *loop* (face corner): split normals and UVs are per loop, so this is
the smallest vertex set that keeps hard edges and UV seams exact. Instances and modifiers come from
the evaluated depsgraph (``depsgraph.object_instances``).
"""

from dataclasses import dataclass

import numpy as np

from .. import compat
from .unsupported import text

# Since Blender 3.0 curves, surfaces, text and metaballs reach render engines as extra instances
# of type MESH holding their evaluated geometry (the object itself is listed too, and must be
# skipped, or it would render twice), as Cycles' object_is_geometry() relies on.
GEOMETRY_TYPES = {'MESH'}


@dataclass
class MeshData:
    """Arguments of ``vct_native.Scene.add_mesh``, world space."""
    name: str
    positions: np.ndarray     # float32 [V, 3]
    normals: np.ndarray       # float32 [V, 3], unit
    uvs: np.ndarray           # float32 [V, 2] or [0, 2]
    indices: np.ndarray       # uint32  [T, 3]
    material_ids: np.ndarray  # int32   [T]

    def add_to(self, native_scene):
        native_scene.add_mesh(self.positions, self.normals, self.uvs, self.indices, self.material_ids)


@dataclass
class LocalMesh:
    """A mesh in object space, before the instance transform."""
    positions: np.ndarray        # float32 [L, 3]
    normals: np.ndarray          # float32 [L, 3]
    uvs: np.ndarray              # float32 [L, 2] or [0, 2]
    indices: np.ndarray          # int32   [T, 3], into the loops
    material_index: np.ndarray   # int32   [T], Blender material slot of each triangle


def local_mesh(mesh, uv_layer=None):
    """Triangulated arrays of a ``bpy.types.Mesh`` (object space), or None if it has no faces.
    UVs of the layer named ``uv_layer`` (the materials' UV Map node), else of the active one.

    Calls ``calc_loop_triangles`` (and on 3.x ``calc_normals_split``) on ``mesh``: pass a temporary mesh
    (``Object.to_mesh()``), never user data.
    """
    mesh.calc_loop_triangles()
    num_tris = len(mesh.loop_triangles)
    if num_tris == 0:
        return None

    num_verts = len(mesh.vertices)
    num_loops = len(mesh.loops)

    co = np.empty(num_verts * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    loop_vert = np.empty(num_loops, dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loop_vert)
    positions = co.reshape(-1, 3)[loop_vert]

    normals = compat.corner_normals(mesh)  # honours flat/smooth, sharp edges, custom normals

    uv_layer = (mesh.uv_layers.get(uv_layer) if uv_layer else None) or mesh.uv_layers.active
    if uv_layer is not None and len(uv_layer.data) == num_loops:
        uvs = np.empty(num_loops * 2, dtype=np.float32)
        uv_layer.data.foreach_get("uv", uvs)
        uvs = uvs.reshape(-1, 2)
    else:
        uvs = np.zeros((0, 2), dtype=np.float32)

    indices = np.empty(num_tris * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", indices)
    material_index = np.empty(num_tris, dtype=np.int32)
    mesh.loop_triangles.foreach_get("material_index", material_index)

    return LocalMesh(positions, normals, uvs, indices.reshape(-1, 3), material_index)


def _face_normals(positions, indices):
    p0, p1, p2 = (positions[indices[:, i]] for i in range(3))
    n = np.cross(p1 - p0, p2 - p0)
    length = np.linalg.norm(n, axis=1, keepdims=True)
    with np.errstate(invalid='ignore', divide='ignore'):
        n = np.where(length > 0.0, n / np.where(length > 0.0, length, 1.0), (0.0, 0.0, 1.0))
    return n


def to_world(local, matrix, slot_lut, name=""):
    """World-space ``MeshData`` of ``local`` under the 4x4 ``matrix``.

    ``slot_lut[i]`` is the scene material index of material slot ``i`` (-1: default material);
    triangle slot indices past the end use the last slot, as Blender does.
    Returns (MeshData or None, number of triangles dropped for non-finite vertices).
    """
    m = np.asarray(matrix, dtype=np.float64).reshape(4, 4)
    linear = m[:3, :3]
    # float32 arithmetic: the renderer takes float32, and this is the bulk of the export time.
    positions = local.positions @ linear.T.astype(np.float32)
    positions += m[:3, 3].astype(np.float32)

    # Normals transform with the inverse transpose; a singular matrix (zero scale) has no
    # meaningful normals, so fall back to the geometric ones below.
    try:
        normal_matrix = np.linalg.inv(linear).T
    except np.linalg.LinAlgError:
        normal_matrix = np.full((3, 3), np.nan)
    normals = local.normals @ normal_matrix.T.astype(np.float32)

    indices = local.indices
    if np.linalg.det(linear) < 0.0:
        indices = indices[:, [0, 2, 1]]  # mirrored transform: keep counter-clockwise front faces

    # Triangles touching a non-finite vertex are dropped; those vertices, now unreferenced, are
    # moved onto a kept one so that they neither reach the renderer as NaN nor widen the bounds.
    bad_vertex = ~np.isfinite(positions).all(axis=1)
    dropped = 0
    material_index = local.material_index
    if bad_vertex.any():
        keep = ~bad_vertex[indices].any(axis=1)
        dropped = int(indices.shape[0] - keep.sum())
        indices = indices[keep]
        material_index = material_index[keep]
        if indices.shape[0] == 0:
            return None, dropped
        positions[bad_vertex] = positions[indices[0, 0]]

    with np.errstate(invalid='ignore', over='ignore'):
        length = np.sqrt(np.einsum("ij,ij->i", normals, normals))
    good_normal = np.isfinite(length) & (length > 1e-20)
    with np.errstate(invalid='ignore', divide='ignore'):
        normals /= np.where(good_normal, length, 1.0)[:, None]
    if not good_normal.all():
        face_n = _face_normals(positions, indices)
        fixed = np.zeros_like(normals)
        fixed[:] = (0.0, 0.0, 1.0)
        for corner in range(3):
            fixed[indices[:, corner]] = face_n
        normals[~good_normal] = fixed[~good_normal]

    uvs = local.uvs
    if uvs.shape[0]:
        uvs = np.where(np.isfinite(uvs), uvs, 0.0)

    slot_lut = np.asarray(slot_lut, dtype=np.int32)
    if slot_lut.size == 0:
        material_ids = np.full(indices.shape[0], -1, dtype=np.int32)
    else:
        material_ids = slot_lut[np.clip(material_index, 0, slot_lut.size - 1)]

    data = MeshData(
        name=name,
        positions=np.ascontiguousarray(positions, dtype=np.float32),
        normals=np.ascontiguousarray(normals, dtype=np.float32),
        uvs=np.ascontiguousarray(uvs, dtype=np.float32).reshape(-1, 2),
        indices=np.ascontiguousarray(indices, dtype=np.uint32),
        material_ids=np.ascontiguousarray(material_ids, dtype=np.int32),
    )
    return data, dropped


def slot_materials(obj):
    """Materials of ``obj``'s slots (None for empty slots), in slot order."""
    return [slot.material for slot in obj.material_slots]


def iter_geometry_instances(depsgraph):
    """(evaluated object, world matrix as numpy 4x4, is_instance) of every visible geometry."""
    for inst in depsgraph.object_instances:
        obj = inst.object
        if obj.type not in GEOMETRY_TYPES or not inst.show_self:
            continue
        yield obj, np.array(inst.matrix_world, dtype=np.float64), inst.is_instance


def export_meshes(depsgraph, material_lut, issues, check_break=None, uv_layer_of=None):
    """World-space ``MeshData`` of every visible geometry instance in ``depsgraph``: what the
    renderer draws, baked here with numpy (``to_world``) from the geometry path's object-space
    meshes and instance matrices (geometry.GeometryCache.collect). For tests and tools; the
    renderer itself gets the object-space meshes and the matrices.

    ``material_lut(obj) -> list[int]`` maps the object's slots to scene material indices;
    ``uv_layer_of(lut) -> (name or None, [other names])`` the UV layer their UV Map nodes name.
    Problems (non-finite vertices, UV layers) are recorded in ``issues``.
    """
    from . import geometry as geometry_export
    geometry = geometry_export.GeometryCache().collect(depsgraph, material_lut, issues, check_break,
                                                       uv_layer_of=uv_layer_of)
    meshes = []
    for inst in geometry.instances:
        data, dropped = to_world(geometry.meshes[inst.geometry], inst.matrix, inst.lut, inst.name)
        if dropped:
            issues.add("nonfinite", inst.name, text('nonfinite_triangles', dropped))
        if data is not None:
            meshes.append(data)
    return meshes


def bounds(meshes):
    """(min, max) world-space corners of all ``meshes``, or None if there are none."""
    if not meshes:
        return None
    lo = np.min([m.positions.min(axis=0) for m in meshes], axis=0)
    hi = np.max([m.positions.max(axis=0) for m in meshes], axis=0)
    return lo.astype(np.float64), hi.astype(np.float64)

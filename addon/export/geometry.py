"""Geometry for the native renderer, the one path of F12 and the viewport (docs/viewport.md).

``GeometryCache`` keeps one object-space ``LocalMesh`` per geometry datablock (the evaluated
mesh an object draws): objects and depsgraph instances that draw the same datablock share it, and
it is taken out of Blender (``Object.to_mesh``) once, until an update of that object's geometry
drops it. ``collect`` walks the depsgraph's instances and returns what they draw: per instance its
key, datablock, object-to-world matrix and material slots. Pure Python and numpy.

``NativeGeometry`` keeps a ``vct_native.Scene`` equal to the last collected geometry, changing
only what differs: a moved instance gets a new matrix (``set_instance_transform``: the renderer
uploads matrices, no mesh), a re-exported datablock replaces its one native mesh, a new instance
of a datablock already there adds an instance only, a vanished one is hidden. F12 builds one
from scratch, the viewport keeps one across updates.
"""

from dataclasses import dataclass

import numpy as np

from . import mesh as mesh_export
from .unsupported import text


def geometry_key(obj):
    """Identity of the geometry an evaluated object draws: its evaluated data datablock (shared by
    linked duplicates without modifiers and by depsgraph instances of one object), as (name_full,
    an int that is a function of the datablock's address alone). Identity only, never
    dereferenced; dropped when the object's geometry is updated.

    ``obj.data`` is never read: in Blender 3.4 the Python object that it creates for the mesh a
    modifier stack evaluated (``Object.data`` of an evaluated object with modifiers) is never
    released (Blender keeps it in the ID's ``py_instance``, and frees such meshes without
    dropping it), so every F12 left one per modified object behind (docs/performance.md "One
    small retention"; 4.5 frees it). ``path_resolve`` reads the name without that object, and
    ``path_resolve(..., False)`` gives the RNA property ``name`` of the datablock, whose hash is
    Blender's ``pyrna_prop_hash``: the datablock's pointer hash xor the (one, shared) ``name``
    property's, a one-to-one function of the address, as ``as_pointer()`` was."""
    try:
        name = obj.path_resolve("data.name_full")
        address = hash(obj.path_resolve("data.name", False))
    except ValueError:   # no data ("data.name_full" does not resolve through a None pointer)
        return None
    return (name, address)


def instance_key(inst, obj):
    """A depsgraph instance's identity across updates: the object, and for instances generated
    by another object (particles, collection instances, geometry nodes) that parent and the
    instance's persistent id."""
    if inst.is_instance:
        parent = inst.parent
        return (obj.original.name_full, parent.original.name_full if parent else "",
                tuple(inst.persistent_id))
    return (obj.original.name_full,)


@dataclass
class InstanceDesc:
    key: tuple
    name: str               # the object's name, for messages
    geometry: tuple         # geometry_key
    matrix: np.ndarray      # float64 [4, 4], object -> world
    lut: tuple              # scene material index of each material slot


@dataclass
class Geometry:
    """What one walk of the depsgraph found: instances and the object-space meshes they draw."""
    instances: list                 # [InstanceDesc], drawable ones only (a mesh with faces)
    meshes: dict                    # geometry key -> LocalMesh
    bounds: object = None           # (lo, hi) world corners of every instance's vertices, or None

    @property
    def triangle_count(self):
        return sum(int(self.meshes[i.geometry].indices.shape[0]) for i in self.instances)


def sanitize(local):
    """``local`` with the triangles touching a non-finite vertex dropped (those vertices moved
    onto a kept one), non-finite UVs zeroed and unusable normals (zero, NaN) replaced by their
    triangle's geometric normal; (LocalMesh or None if nothing is left, triangles dropped)."""
    positions, indices, material_index = local.positions, local.indices, local.material_index
    bad = ~np.isfinite(positions).all(axis=1)
    dropped = 0
    if bad.any():
        keep = ~bad[indices].any(axis=1)
        dropped = int(indices.shape[0] - keep.sum())
        indices = indices[keep]
        material_index = material_index[keep]
        if indices.shape[0] == 0:
            return None, dropped
        positions = positions.copy()
        positions[bad] = positions[indices[0, 0]]
    normals = local.normals
    with np.errstate(invalid='ignore', over='ignore'):
        length = np.sqrt(np.einsum("ij,ij->i", normals, normals))
    good = np.isfinite(length) & (length > 1e-20)
    if not good.all():
        normals = normals.copy()
        face_n = mesh_export._face_normals(positions, indices)
        fixed = np.zeros_like(normals)
        fixed[:] = (0.0, 0.0, 1.0)
        for corner in range(3):
            fixed[indices[:, corner]] = face_n
        normals[~good] = fixed[~good]
    uvs = local.uvs
    if uvs.shape[0] and not np.isfinite(uvs).all():
        uvs = np.where(np.isfinite(uvs), uvs, 0.0).astype(np.float32)
    return mesh_export.LocalMesh(
        np.ascontiguousarray(positions, dtype=np.float32), np.ascontiguousarray(normals, dtype=np.float32),
        np.ascontiguousarray(uvs, dtype=np.float32).reshape(-1, 2),
        np.ascontiguousarray(indices, dtype=np.int32), np.ascontiguousarray(material_index, dtype=np.int32)), dropped


def world_bounds(local, matrix):
    """(lo, hi) of ``local``'s vertices under ``matrix`` (finite ones), or None."""
    m = np.asarray(matrix, dtype=np.float64)
    with np.errstate(invalid='ignore', over='ignore'):
        p = local.positions @ m[:3, :3].T.astype(np.float32) + m[:3, 3].astype(np.float32)
    p = p[np.isfinite(p).all(axis=1)]
    if p.shape[0] == 0:
        return None
    return p.min(axis=0).astype(np.float64), p.max(axis=0).astype(np.float64)


class GeometryCache:
    """Object-space meshes per geometry datablock (see the module docstring)."""

    def __init__(self, counters=None):
        self.counters = counters if counters is not None else {}
        self.local = {}      # geometry key -> (LocalMesh or None, triangles dropped)
        self.owners = {}     # object original name -> geometry keys it drew
        self._bounds = {}    # instance key -> (geometry key, matrix bytes, (lo, hi) or None)

    def _count(self, key, n=1):
        self.counters[key] = self.counters.get(key, 0) + n

    def invalidate_object(self, name):
        """``name``'s geometry was updated: its datablocks are exported again when next drawn."""
        for key in self.owners.pop(name, ()):
            self.local.pop(key, None)

    def invalidate_data(self, data_name):
        """A geometry datablock (Mesh, Curve, ...) named ``data_name`` was updated."""
        for key in [k for k in self.local if k[0] == data_name]:
            del self.local[key]

    def _export(self, obj, key, uv_layer=None):
        """(LocalMesh or None, triangles dropped, the named UV layer is missing) of ``obj``'s
        geometry with the UVs of ``uv_layer`` (else the active layer): from the cache, else
        exported."""
        if key in self.local:
            return self.local[key]
        try:
            tmp = obj.to_mesh()
        except RuntimeError:
            tmp = None
        local, dropped, missing = None, 0, False
        if tmp is not None:
            try:
                missing = bool(uv_layer) and tmp.uv_layers.get(uv_layer) is None
                local = mesh_export.local_mesh(tmp, uv_layer)
            finally:
                obj.to_mesh_clear()
        if local is not None:
            local, dropped = sanitize(local)
        self.local[key] = (local, dropped, missing)
        self._count("exports")
        return self.local[key]

    def collect(self, depsgraph, slot_lut, issues, check_break=None, uv_layer_of=None):
        """``Geometry`` of every visible geometry instance; meshes from the cache, exported only
        when missing. ``slot_lut(obj)``: scene material index per slot (MaterialTable.slot_lut,
        which adds the materials it meets); ``uv_layer_of(lut) -> (name or None, [other names])``:
        the UV layer the materials' UV Map nodes name (MaterialTable.uv_layer), part of the cache
        key: a datablock read with two layers is two meshes."""
        instances, meshes, seen_objects = [], {}, set()
        lo, hi = None, None
        for inst in depsgraph.object_instances:
            obj = inst.object
            if obj.type not in mesh_export.GEOMETRY_TYPES or not inst.show_self:
                continue
            if check_break is not None:
                check_break()
            owner = obj.original.name_full
            if owner not in seen_objects:
                seen_objects.add(owner)
                self.owners[owner] = set()
            gkey = geometry_key(obj)
            if gkey is None:
                continue
            lut = tuple(slot_lut(obj))
            layer, others = uv_layer_of(lut) if uv_layer_of is not None else (None, [])
            if others:
                issues.add("uv", obj.name, text('uv_maps_differ',
                                                ", ".join("'%s'" % n for n in [layer] + others), layer))
            if layer:
                gkey = gkey + (layer,)
            self.owners[owner].add(gkey)
            local, dropped, missing = self._export(obj, gkey, layer)
            if dropped:
                issues.add("nonfinite", obj.name, text('nonfinite_triangles', dropped))
            if missing:
                issues.add("uv", obj.name, text('uv_map_missing', layer))
            if local is None:
                continue  # no faces (empty mesh, curve without bevel/fill, ...)
            meshes[gkey] = local
            ikey = instance_key(inst, obj)
            matrix = np.array(inst.matrix_world, dtype=np.float64)
            instances.append(InstanceDesc(ikey, obj.name, gkey, matrix, lut))
            cached = self._bounds.get(ikey)
            mbytes = matrix.tobytes()
            if cached is None or cached[0] != gkey or cached[1] != mbytes:
                cached = (gkey, mbytes, world_bounds(local, matrix))
                self._bounds[ikey] = cached
            b = cached[2]
            if b is not None:
                lo = b[0] if lo is None else np.minimum(lo, b[0])
                hi = b[1] if hi is None else np.maximum(hi, b[1])
        # forget what is no longer drawn (deleted or hidden objects)
        used = set(meshes)
        for key in [k for k in self.local if k not in used]:
            del self.local[key]
        for name in [n for n in self.owners if n not in seen_objects]:
            del self.owners[name]
        live = {i.key for i in instances}
        for key in [k for k in self._bounds if k not in live]:
            del self._bounds[key]
        return Geometry(instances, meshes, None if lo is None else (lo, hi))


@dataclass
class _NativeMesh:
    mesh_id: int
    local: object            # the LocalMesh it was made from (identity tells a re-export)
    triangles: int


@dataclass
class _NativeInstance:
    instance_id: int
    mesh_key: tuple          # (geometry key, lut)
    mesh_id: int
    matrix: np.ndarray
    visible: bool


class NativeGeometry:
    """A ``vct_native.Scene`` kept equal to the collected ``Geometry`` (module docstring)."""

    def __init__(self, vn, counters=None):
        self.vn = vn
        self.counters = counters if counters is not None else {}
        self.scene = vn.Scene()
        self.meshes = {}         # (geometry key, lut) -> _NativeMesh
        self.instances = {}      # instance key -> _NativeInstance
        self.free = []           # native mesh ids emptied for reuse
        self.material_names = []

    def _count(self, key, n=1):
        self.counters[key] = self.counters.get(key, 0) + n

    def set_materials(self, names, descs, changed):
        """Sends the materials (MaterialTable.names and .descs); False if they do not extend the ones
        sent (a material removed or reordered: the native ids of the meshes would be wrong, and
        the caller builds a new scene). ``changed``: the materials already sent may have changed
        too (a material edit): they are replaced, no mesh is touched."""
        names = list(names)
        old = self.material_names
        if names[:len(old)] != old:
            return False
        if changed:
            for i in range(len(old)):
                self.scene.set_material(i, descs[i].to_native(self.vn))
            self._count("material_syncs")
        for i in range(len(old), len(names)):
            self.scene.add_material(descs[i].to_native(self.vn))
        self.material_names = names
        return True

    def _mesh(self, key, local, lut, orphans):
        nm = self.meshes.get(key)
        if nm is None:
            # A datablock exported again usually comes back at another address: the native mesh
            # it had (same name and slots, nothing else draws it now) is replaced in place, so
            # that its instances keep drawing the same native mesh id.
            old = orphans.pop((key[0][0], key[1]), None)
            if old is not None and old in self.meshes:
                nm = self.meshes[key] = self.meshes.pop(old)
        if nm is not None and nm.local is local:
            return nm
        lut_arr = np.asarray(lut, dtype=np.int32)
        if lut_arr.size == 0:
            material_ids = np.full(local.indices.shape[0], -1, dtype=np.int32)
        else:
            material_ids = lut_arr[np.clip(local.material_index, 0, lut_arr.size - 1)]
        args = (local.positions, local.normals, local.uvs, local.indices.astype(np.uint32),
                np.ascontiguousarray(material_ids, dtype=np.int32))
        if nm is not None:  # re-exported: the one native mesh is replaced, its instances follow
            self.scene.replace_mesh(nm.mesh_id, *args)
            nm.local, nm.triangles = local, int(local.indices.shape[0])
        elif self.free:
            mesh_id = self.free.pop()
            self.scene.replace_mesh(mesh_id, *args)
            nm = self.meshes[key] = _NativeMesh(mesh_id, local, int(local.indices.shape[0]))
        else:
            mesh_id = self.scene.add_mesh(*args, instance=False)
            nm = self.meshes[key] = _NativeMesh(mesh_id, local, int(local.indices.shape[0]))
        self._count("mesh_exports_sent")
        return nm

    def apply(self, geometry, issues):
        """Makes the native scene draw ``geometry``; returns the number of instance matrices set."""
        moved = 0
        seen = set()
        used_meshes = set()
        needed = {(desc.geometry, desc.lut) for desc in geometry.instances}
        orphans = {(k[0][0], k[1]): k for k in self.meshes if k not in needed}
        for desc in geometry.instances:
            key = (desc.geometry, desc.lut)
            nm = self._mesh(key, geometry.meshes[desc.geometry], desc.lut, orphans)
            used_meshes.add(key)
            seen.add(desc.key)
            ni = self.instances.get(desc.key)
            try:
                if ni is None:
                    iid = self.scene.add_instance(nm.mesh_id, desc.matrix)
                    self.instances[desc.key] = _NativeInstance(iid, key, nm.mesh_id, desc.matrix, True)
                    continue
                if ni.mesh_id != nm.mesh_id:
                    self.scene.set_instance_mesh(ni.instance_id, nm.mesh_id)
                    ni.mesh_id, ni.mesh_key = nm.mesh_id, key
                if not np.array_equal(ni.matrix, desc.matrix):
                    self.scene.set_instance_transform(ni.instance_id, desc.matrix)
                    ni.matrix = desc.matrix
                    moved += 1
                if not ni.visible:
                    self.scene.set_instance_visible(ni.instance_id, True)
                    ni.visible = True
            except ValueError as ex:  # a transform that takes the mesh past the float range
                issues.add("nonfinite", desc.name, text('nonfinite_instance', ex))
                if ni is not None and ni.visible:
                    self.scene.set_instance_visible(ni.instance_id, False)
                    ni.visible = False
        for key, ni in self.instances.items():
            if key not in seen and ni.visible:
                self.scene.set_instance_visible(ni.instance_id, False)
                ni.visible = False
        # meshes nothing draws any more: emptied (their GPU buffers freed) and reused later
        empty = (np.zeros((0, 3), np.float32), np.zeros((0, 3), np.float32), np.zeros((0, 2), np.float32),
                 np.zeros((0, 3), np.uint32), np.zeros(0, np.int32))
        for key in [k for k in self.meshes if k not in used_meshes]:
            nm = self.meshes.pop(key)
            self.scene.replace_mesh(nm.mesh_id, *empty)
            self.free.append(nm.mesh_id)
        self._count("transform_syncs", moved)
        return moved

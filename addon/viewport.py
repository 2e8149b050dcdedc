"""Interactive viewport: what changed in the depsgraph -> the smallest native update.

``ViewportSync`` keeps, per Blender datablock, what was exported last time:

  object-space meshes   keyed by the evaluated object's original name; re-exported
                        (``Object.to_mesh``) only when its geometry was updated
  materials             re-exported when a material (or its node tree) was updated
  lights, world         re-exported when they were updated; sent into the same ``vn.Scene``
                        (``clear_lights`` / ``world_color`` do not bump its revision, so the
                        renderer does not re-upload the meshes)
  settings              compared as a dict every update

A geometry, transform or material change builds a new ``vn.Scene`` from the cached meshes (a
copy of numpy arrays, no Blender export); the renderer then re-uploads and re-voxelizes.
Navigating the view changes only the camera, which is set right before each render.

``COUNTERS`` (module level, read by the tests) counts the work done: ``exports`` (meshes taken
out of Blender), ``scene_builds``, ``light_syncs``, ``renders``, ``uploads`` and ``voxelizations``
(as reported by the renderer).
"""

import math

import numpy as np

from . import compat
from . import export
from .export import camera as camera_export
from .export import light as light_export
from .export import material as material_export
from .export import mesh as mesh_export
from .export import settings as settings_export
from .export import world as world_export

COUNTERS = {"exports": 0, "scene_builds": 0, "light_syncs": 0, "world_syncs": 0,
            "renders": 0, "uploads": 0, "voxelizations": 0, "draws": 0}


def reset_counters():
    for key in COUNTERS:
        COUNTERS[key] = 0


class ViewportSync:
    def __init__(self, vn):
        self.vn = vn
        self.local_meshes = {}   # original object name -> (LocalMesh or None)
        self.scene = None        # vn.Scene being drawn
        self.settings = None     # vn.Settings
        self.settings_values = None
        self.bounds = None
        self.issues = export.Issues()
        self.lights = []         # [LightDesc]
        self.triangles = 0
        self.environment = world_export.EnvironmentSync()  # the world image, read once

    # -- what changed ------------------------------------------------------------------------
    def update(self, depsgraph, hud=False):
        """Sync the native scene with ``depsgraph``; returns the set of things that changed."""
        changed = set()
        if self.scene is None:
            changed |= {"geometry", "lights", "world"}
        dirty_objects = set()
        for update in depsgraph.updates:
            id_ = update.id
            kind = type(id_).__name__
            if kind == 'Object':
                if id_.type == 'LIGHT':
                    changed.add("lights")
                elif id_.type in mesh_export.GEOMETRY_TYPES or update.is_updated_geometry:
                    if update.is_updated_geometry:
                        dirty_objects.add(id_.original.name_full)
                        changed.add("geometry")
                    if update.is_updated_transform:
                        changed.add("geometry")
            elif kind == 'Mesh':
                changed.add("geometry")
                for name, _local in list(self.local_meshes.items()):
                    dirty_objects.add(name)  # cheap to be safe: the owners are not tracked
            elif kind == 'Light':
                changed.add("lights")
            elif kind in ('Material', 'ShaderNodeTree', 'Image'):
                changed.add("materials")
            elif kind == 'World':
                changed.add("world")
            elif kind == 'Collection':
                changed.add("geometry")
                changed.add("lights")
        for name in dirty_objects:
            self.local_meshes.pop(name, None)

        if self.update_settings(depsgraph.scene, hud):
            changed.add("settings")

        if changed & {"geometry", "materials"}:
            self._build_scene(depsgraph)
            changed.add("lights")   # new scene object: lights and world go in again
            changed.add("world")
        if "lights" in changed:
            self._sync_lights(depsgraph)
        if "world" in changed:
            world, problems = world_export.export_world_lighting(depsgraph.scene.world)
            self.scene.world_color = world.color
            self.environment.send(self.scene, world, int(depsgraph.scene.vct.max_texture_size), problems)
            COUNTERS["world_syncs"] += 1
        return changed

    def update_settings(self, scene, hud=False):
        """Re-read the render settings; returns whether they changed. Also called from
        view_draw with the original scene: a change of a ``scene.vct`` property does not
        always reach the evaluated copy before the next draw."""
        values = settings_export.export_settings(scene, final=False)
        values["hud"] = bool(hud)
        if values == self.settings_values:
            return False
        self.settings_values = values
        self.settings = settings_export.to_native(self.vn, values)
        return True

    def _build_scene(self, depsgraph):
        vn = self.vn
        issues = export.Issues()
        materials = material_export.MaterialTable(issues, int(depsgraph.scene.vct.max_texture_size))
        meshes = []
        seen = set()
        for obj, matrix, _is_instance in mesh_export.iter_geometry_instances(depsgraph):
            key = obj.original.name_full
            seen.add(key)
            if key in self.local_meshes:
                local = self.local_meshes[key]
            else:
                try:
                    tmp = obj.to_mesh()
                except RuntimeError:
                    tmp = None
                local = None
                if tmp is not None:
                    try:
                        local = mesh_export.local_mesh(tmp)
                    finally:
                        obj.to_mesh_clear()
                self.local_meshes[key] = local
                COUNTERS["exports"] += 1
            if local is None:
                continue
            data, _dropped = mesh_export.to_world(local, matrix, materials.slot_lut(obj), obj.name)
            if data is not None:
                meshes.append(data)
        for key in [k for k in self.local_meshes if k not in seen]:
            del self.local_meshes[key]   # deleted or hidden objects

        scene = vn.Scene()
        for desc in materials.descs:
            scene.add_material(desc.to_native(vn))
        for mesh in meshes:
            mesh.add_to(scene)
        self.scene = scene
        self.bounds = mesh_export.bounds(meshes)
        self.triangles = sum(int(m.indices.shape[0]) for m in meshes)
        self.issues = issues
        COUNTERS["scene_builds"] += 1

    def _sync_lights(self, depsgraph):
        self.lights = light_export.export_lights(depsgraph, self.bounds)
        self.scene.clear_lights()
        for desc in self.lights:
            self.scene.add_light(desc.to_native(self.vn), desc.name)
        COUNTERS["light_syncs"] += 1


# -- the viewport camera ----------------------------------------------------------------------
def _clip_from_projection(p, ortho):
    """(near, far) of a 4x4 OpenGL projection matrix (numpy, row-major)."""
    a, b = float(p[2, 2]), float(p[2, 3])
    if ortho:
        return (b + 1.0) / a, (b - 1.0) / a
    return b / (a - 1.0), b / (a + 1.0)


def viewport_camera(region_data):
    """``CameraDesc`` of a 3D viewport (``RegionView3D``): perspective, orthographic or camera
    view. ``window_matrix`` already holds the camera view's zoom and offset and the region's
    aspect, so the image fills the whole region as Blender's own drawing does."""
    view = np.array(region_data.view_matrix, dtype=np.float64)
    proj = np.array(region_data.window_matrix, dtype=np.float64)
    ortho = not region_data.is_perspective
    near, far = _clip_from_projection(proj, ortho)
    if ortho and near <= 1e-4:
        # Blender's orthographic view clips from -far/2; the renderer wants 0 < near. Moving the
        # eye back along its axis changes nothing in an orthographic image.
        shift = 1e-3 - near
        back = np.eye(4)
        back[2, 3] = -shift
        view = back @ view
        proj = proj.copy()
        near, far = near + shift, far + shift
    if not (math.isfinite(near) and math.isfinite(far)) or not (0.0 < near < far):
        near, far = 0.01, 1000.0
    return camera_export.CameraDesc(view=view, projection=proj, near=near, far=far, ortho=ortho)


def render_size(region_width, region_height, scale):
    return max(1, int(round(region_width * scale))), max(1, int(round(region_height * scale)))


LAST_STATS = {}   # stats of the last viewport render (+ 'frame_ms'), for tests and benchmarks
DRAW_MS = []      # wall time of the last view_draw calls (at most 64), for benchmarks
_BATCHES = {}


def region_batch(width, height):
    """A quad covering a region of ``width`` x ``height`` pixels, for the image shader (compat.image_shader_name)."""
    batch = _BATCHES.get((width, height))
    if batch is None:
        import gpu
        from gpu_extras.batch import batch_for_shader
        shader = gpu.shader.from_builtin(compat.image_shader_name())
        batch = batch_for_shader(shader, 'TRI_FAN', {
            "pos": ((0, 0), (width, 0), (width, height), (0, height)),
            "texCoord": ((0, 0), (1, 0), (1, 1), (0, 1)),
        })
        if len(_BATCHES) > 8:
            _BATCHES.clear()
        _BATCHES[(width, height)] = batch
    return batch


def stats_line(stats, frame_ms, sync):
    """The status-bar text: the HUD's numbers in one line."""
    gpu_ms = stats.get("median_gpu_ms") or stats.get("timings_ms", {})
    passes = ", ".join("%s %.1f" % (k, v) for k, v in sorted(gpu_ms.items()))
    voxel_mb = sum(v for k, v in stats.get("memory_bytes", {}).items()
                   if k.startswith("voxel_")) / 2.0 ** 20
    state = "converged" if stats.get("converged") else "bounce %d" % stats.get("bounces_done", 0)
    line = "VCT | frame %.0f ms | GPU ms: %s | voxels %.1f MiB | %d tris | %d lights | %s" % (
        frame_ms, passes, voxel_mb, stats.get("triangles", 0), stats.get("lights", 0), state)
    # What the renderer changed by itself (e.g. smaller shadow maps): the viewport has no report
    # list, so it goes into the status line; a final render reports it (engine.py).
    warnings = stats.get("warnings") or ()
    return line + "".join(" | %s" % w for w in warnings)

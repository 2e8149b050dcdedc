"""Interactive viewport: what changed in the depsgraph -> the smallest native update.

``ViewportSync`` keeps one ``vn.Scene`` alive across updates and changes only what an update
touched, through the geometry path F12 uses too (export/geometry.py):

  meshes        one object-space mesh per geometry datablock (GeometryCache), shared by the
                objects and instances that draw it; taken out of Blender (``Object.to_mesh``)
                only when that object's geometry was updated, and then sent as that one native
                mesh (``replace_mesh``): the renderer uploads it alone
  transforms    a moved object sets its instance's matrix (``set_instance_transform``): no
                export, no mesh upload (the renderer re-uploads the instance matrices)
  materials     re-exported when a material (or node tree, image) was updated and sent with
                ``set_material``: no mesh is touched. Only a material table that is not an
                extension of the last one (a material gone or reordered) builds a new scene
                (meshes from the cache, uploaded again)
  lights, world re-exported when they were updated (lights also after a geometry change: a sun's
                frustum follows the bounds); ``clear_lights`` / ``world_color`` upload nothing
  settings      compared as a dict every update

Navigating the view changes only the camera, which is set right before each render.

``COUNTERS`` (module level, read by the tests; F12 adds to it too) counts the work done:
``exports`` (meshes taken out of Blender), ``scene_builds`` (new ``vn.Scene`` objects),
``mesh_sends`` (meshes sent to the native scene), ``transform_syncs`` (instance matrices set),
``material_syncs``, ``light_syncs``, ``world_syncs``, ``renders``, and what the renderer
reported: ``uploads`` (frames that uploaded meshes or materials), ``mesh_uploads`` (meshes;
F12's too), ``transform_updates`` (instance matrices) and ``voxelizations``; ``final_renders``
counts F12 renders (``LAST_FINAL_STATS``: the last one's upload stats).
"""

import math

import numpy as np

from . import compat
from . import export
from .export import camera as camera_export
from .export import geometry as geometry_export
from .export import light as light_export
from .export import material as material_export
from .export import mesh as mesh_export
from .export import settings as settings_export
from .export import world as world_export

COUNTERS = {"exports": 0, "scene_builds": 0, "mesh_sends": 0, "transform_syncs": 0,
            "material_syncs": 0, "light_syncs": 0, "world_syncs": 0, "renders": 0, "uploads": 0,
            "mesh_uploads": 0, "transform_updates": 0, "voxelizations": 0, "draws": 0,
            "final_renders": 0}
# What the last F12 render uploaded (engine.py), for tests.
UPLOAD_STATS = ("uploaded", "mesh_uploads", "uploaded_bytes", "transform_updates", "instances", "triangles")
LAST_FINAL_STATS = {}


def reset_counters():
    for key in COUNTERS:
        COUNTERS[key] = 0


def count_render(stats):
    """Adds what the renderer reported for one frame to COUNTERS (viewport and F12)."""
    COUNTERS["renders"] += 1
    COUNTERS["uploads"] += int(bool(stats.get("uploaded")))
    COUNTERS["mesh_uploads"] += int(stats.get("mesh_uploads", 0))
    COUNTERS["transform_updates"] += int(stats.get("transform_updates", 0))
    COUNTERS["voxelizations"] += int(bool(stats.get("voxelized")))


class _Counted(dict):
    """COUNTERS under the geometry path's names (mesh_exports_sent -> mesh_sends, ...)."""
    NAMES = {"mesh_exports_sent": "mesh_sends"}

    def get(self, key, default=0):
        return COUNTERS.get(self.NAMES.get(key, key), default)

    def __setitem__(self, key, value):
        COUNTERS[self.NAMES.get(key, key)] = value


def counters():
    """A dict-like view the geometry path counts into (export/geometry.py)."""
    return _Counted()


class ViewportSync:
    def __init__(self, vn):
        self.vn = vn
        self.cache = geometry_export.GeometryCache(counters())
        self.native = None       # geometry_export.NativeGeometry of the scene being drawn
        self.materials = None    # material_export.MaterialTable
        self.settings = None     # vn.Settings
        self.settings_values = None
        self.bounds = None
        self.issues = export.Issues()
        self.lights = []         # [LightDesc]
        self.triangles = 0
        self.environment = world_export.EnvironmentSync()  # the world image, read once

    @property
    def scene(self):
        return None if self.native is None else self.native.scene

    # -- what changed ------------------------------------------------------------------------
    def update(self, depsgraph, hud=False):
        """Sync the native scene with ``depsgraph``; returns the set of things that changed."""
        changed = set()
        if self.native is None:
            changed |= {"geometry", "materials", "lights", "world"}
        for update in depsgraph.updates:
            id_ = update.id
            kind = type(id_).__name__
            if kind == 'Object':
                if id_.type == 'LIGHT':
                    changed.add("lights")
                elif id_.type in mesh_export.GEOMETRY_TYPES or update.is_updated_geometry:
                    if update.is_updated_geometry:
                        self.cache.invalidate_object(id_.original.name_full)
                        changed.add("geometry")
                    if update.is_updated_transform:
                        changed.add("geometry")
                    if update.is_updated_shading:
                        changed.add("geometry")  # material slots may have changed
            elif kind in ('Mesh', 'Curve', 'TextCurve', 'MetaBall', 'SurfaceCurve'):
                # (Blender 4.x sends the Mesh of an object whose material changed, shading only)
                if update.is_updated_geometry:
                    self.cache.invalidate_data(id_.name_full)
                changed.add("geometry")
            elif kind == 'Light':
                changed.add("lights")
            elif kind in ('Material', 'ShaderNodeTree', 'Image'):
                changed.add("materials")
            elif kind == 'World':
                changed.add("world")
            elif kind == 'Collection':
                changed.add("geometry")
                changed.add("lights")

        if self.update_settings(depsgraph.scene, hud):
            changed.add("settings")

        if changed & {"geometry", "materials"}:
            if self._sync_geometry(depsgraph, "materials" in changed):
                changed.add("world")   # a new scene object: the world goes in again
            changed.add("lights")      # the bounds may have changed (sun frusta)
        if "world" in changed:
            self._sync_world(depsgraph.scene)
            changed.add("lights")      # the sun from the world image is a light
        if "lights" in changed:
            self._sync_lights(depsgraph)
        return changed

    def _sync_world(self, scene):
        world, problems = world_export.export_world_lighting(scene.world)
        self.scene.world_color = world.color
        self.environment.send(self.scene, world, int(scene.vct.max_texture_size), problems,
                              sun=bool(scene.vct.sun_from_world),
                              name=world_export.sun_name(scene.world) if scene.world else "")
        COUNTERS["world_syncs"] += 1

    def update_settings(self, scene, hud=False):
        """Re-read the render settings; returns whether they changed. Also called from
        view_draw with the original scene: a change of a ``scene.vct`` property does not
        always reach the evaluated copy before the next draw."""
        sun = bool(scene.vct.sun_from_world)
        sun_turned = self.native is not None and sun != self.environment.sun_wanted
        if sun_turned:   # the world image read again and the lights sent again
            self._sync_world(scene)
            self._send_lights()
        values = settings_export.export_settings(scene, final=False)
        values["hud"] = bool(hud)
        if values == self.settings_values:
            return sun_turned
        self.settings_values = values
        self.settings = settings_export.to_native(self.vn, values)
        return True

    def _sync_geometry(self, depsgraph, materials_changed):
        """Sends what changed of the geometry and materials; True if a new vn.Scene was built."""
        issues = export.Issues()
        if self.materials is None or materials_changed:
            # a material edit: every material exported again (their meshes are not)
            self.materials = material_export.MaterialTable(issues, int(depsgraph.scene.vct.max_texture_size))
        else:
            self.materials._issues = issues
        geometry = self.cache.collect(depsgraph, self.materials.slot_lut, issues,
                                   uv_layer_of=self.materials.uv_layer)
        built = False
        if self.native is None or not self.native.set_materials(
                self.materials.names, self.materials.descs, changed=materials_changed):
            self.native = geometry_export.NativeGeometry(self.vn, counters())
            self.native.set_materials(self.materials.names, self.materials.descs, changed=False)
            COUNTERS["scene_builds"] += 1
            built = True
        self.native.apply(geometry, issues)
        self.bounds = geometry.bounds
        self.triangles = geometry.triangle_count
        self.issues = issues
        return built

    def _sync_lights(self, depsgraph):
        self.lights = light_export.export_lights(depsgraph, self.bounds)
        self._send_lights()
        COUNTERS["light_syncs"] += 1

    def _send_lights(self):
        """The Blender lights and the sun from the world image (Sun from World Image)."""
        self.scene.clear_lights()
        for desc in self.lights + self.environment.lights(self.bounds):
            self.scene.add_light(desc.to_native(self.vn), desc.name)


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

"""The whole export: an evaluated depsgraph -> everything one native render needs."""

from dataclasses import dataclass, field

from . import camera as camera_export
from . import emittance
from . import features
from . import geometry as geometry_export
from . import light as light_export
from . import material as material_export
from . import settings as settings_export
from . import world as world_export
from .unsupported import text


class Issues:
    """Problems found while exporting, grouped so that each kind is reported once."""

    TITLES = {
        "material": "Materials partly or not supported",
        "nonfinite": "Triangles with non-finite vertices skipped",
        "camera": "Camera",
        "world": "World",
        "light": "Lights ignored",
        "feature": "Not supported, rendered without",
        "emittance": "Emittance LDR clips radiance above 1",
        "emittance_chdr": "Emittance Compressed HDR clips radiance above 127",
        "texture": "Textures downscaled to Max Texture Size",
        "uv": "UV Maps",
    }

    def __init__(self):
        self._items = {}   # kind -> {name: [details]}

    def add(self, kind, name, detail):
        details = self._items.setdefault(kind, {}).setdefault(name, [])
        if detail not in details:
            details.append(detail)

    def __bool__(self):
        return bool(self._items)

    def kinds(self):
        return list(self._items)

    def messages(self):
        """One line per kind, e.g. 'Materials ...: Glass (Glass BSDF shader not supported...)'."""
        lines = []
        for kind, entries in self._items.items():
            parts = ["%s (%s)" % (name, "; ".join(details)) if details else name
                     for name, details in entries.items()]
            lines.append("%s: %s" % (self.TITLES.get(kind, kind), ", ".join(parts)))
        return lines


@dataclass
class SceneExport:
    width: int
    height: int
    camera: object                     # camera.CameraDesc
    geometry: object                   # geometry.Geometry: instances and object-space meshes
    materials: list                    # [material.MaterialDesc], index = material id
    lights: list                       # [light.LightDesc]
    world_color: tuple
    settings: dict
    bounds: object                     # (lo, hi) numpy arrays or None
    issues: Issues = field(default_factory=Issues)
    environment: object = None         # world.EnvironmentDesc or None
    environment_pixels: object = None  # its float32 [H, W, 4] pixels (None: not used)
    material_names: list = field(default_factory=list)  # per material id

    @property
    def triangle_count(self):
        return self.geometry.triangle_count

    def release_pixels(self):
        """Drops the texture and environment pixels once ``to_native`` has copied them into the
        native scene: a 16k RGBA8 texture is 1 GiB, held twice over otherwise while the renderer
        uploads it (docs/performance.md, "Large textures")."""
        for desc in self.materials:
            for name in ("base_color_texture", "specular_texture", "normal_texture", "params_texture"):
                if getattr(desc, name, None) is not None:
                    setattr(desc, name, None)
        self.environment_pixels = None


class NoCamera(Exception):
    pass


def export_scene(depsgraph, check_break=None, cache=None):
    """Export the evaluated ``depsgraph`` (its scene and view layer) for one frame. ``cache``: the
    geometry.GeometryCache to take meshes from (a new one if None)."""
    scene = depsgraph.scene
    issues = Issues()

    camera_object = scene.camera
    if camera_object is None:
        raise NoCamera("the scene has no camera")
    camera_object = camera_object.evaluated_get(depsgraph)
    try:
        cam, problems = camera_export.export_camera(camera_object, depsgraph, scene.render)
    except camera_export.BadCamera as ex:
        raise NoCamera(str(ex)) from None
    for p in problems:
        issues.add("camera", camera_object.name, p)
    width, height = camera_export.resolution(scene.render)

    materials = material_export.MaterialTable(issues, int(scene.vct.max_texture_size))
    if cache is None:
        cache = geometry_export.GeometryCache()
    geometry = cache.collect(depsgraph, materials.slot_lut, issues, check_break,
                             uv_layer_of=materials.uv_layer)
    bounds = geometry.bounds
    depth = camera_export.ortho_depth_problem(cam, bounds)
    if depth:
        issues.add("camera", camera_object.name, depth)
    lights = light_export.export_lights(depsgraph, bounds, check_break, issues)
    features.check_scene(depsgraph, issues)

    world, problems = world_export.export_world_lighting(scene.world)
    env_pixels = None
    if world.environment is not None:
        env_pixels = world_export.environment_pixels(world.environment, int(scene.vct.max_texture_size),
                                                     problems)
        if env_pixels is not None and scene.vct.sun_from_world:
            sun = world_export.take_out_sun(env_pixels, problems, world.environment.image.name)
            if sun is not None:
                lights = lights + world_export.sun_light(sun, world.environment, bounds,
                                                         world_export.sun_name(scene.world))
    for p in problems:
        issues.add("world", scene.world.name, p)

    settings = settings_export.export_settings(scene)
    clipping = emittance.emittance_clipping(settings, materials.descs, materials.names, lights, bounds)
    if clipping:
        mode, radiance, limit, what = clipping
        issues.add("emittance" if mode == "ldr" else "emittance_chdr",
                   text('emittance_clips', what, radiance),
                   text('emittance_clips_detail', radiance / limit,
                        "Compressed HDR or HDR" if mode == "ldr" else "HDR"))

    return SceneExport(width=width, height=height, camera=cam, geometry=geometry,
                       materials=materials.descs, lights=lights, world_color=world.color,
                       settings=settings, bounds=bounds, issues=issues,
                       environment=world.environment if env_pixels is not None else None,
                       environment_pixels=env_pixels, material_names=list(materials.names))


def to_native(vn, export, check_break=None, counters=None):
    """(vn.Scene, vn.Settings) of a ``SceneExport``: the geometry through the viewport's own
    path (geometry.NativeGeometry, built from scratch); the renderer copies what it needs."""
    if check_break is not None:
        check_break()
    native = geometry_export.NativeGeometry(vn, counters)
    native.set_materials(export.material_names, export.materials, changed=False)
    native.apply(export.geometry, export.issues)
    scene = native.scene
    for desc in export.lights:
        scene.add_light(desc.to_native(vn), desc.name)  # the name: in the renderer's warnings
    scene.world_color = export.world_color
    if export.environment is not None:
        scene.environment_image = export.environment_pixels
        scene.environment_rotation = export.environment.rotation
        scene.environment_strength = max(export.environment.strength, 0.0)
    scene.camera = export.camera.to_native(vn)
    return scene, settings_export.to_native(vn, export.settings)

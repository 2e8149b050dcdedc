"""World, settings and the whole-scene export."""

import bpy
import pytest

from conftest import add_light, depsgraph
from vct.export import export_scene, settings as settings_export, to_native, world as world_export


def test_world_background_node_is_colour_times_strength(default_scene):
    world = default_scene.world
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.1, 0.2, 0.3, 1.0)
    bg.inputs["Strength"].default_value = 2.0
    color, problems = world_export.export_world(world)
    assert problems == []
    assert color == pytest.approx((0.2, 0.4, 0.6))


@pytest.mark.skipif(bpy.app.version >= (5, 0, 0),
                    reason="Blender 5.0 ignores use_nodes: see the test after this one")
def test_world_without_nodes_uses_its_colour(default_scene):
    world = default_scene.world
    world.use_nodes = False
    world.color = (0.3, 0.2, 0.1)
    assert world_export.export_world(world) == (pytest.approx((0.3, 0.2, 0.1)), [])


def test_world_texture_is_reported_and_its_socket_value_used(default_scene):
    world = default_scene.world
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    color, problems = world_export.export_world(world)
    assert color == pytest.approx((0.0509, 0.0509, 0.0509), abs=1e-3)
    assert len(problems) == 1 and "Sky Texture" in problems[0]


def test_no_world_is_black():
    assert world_export.export_world(None) == ((0.0, 0.0, 0.0), [])


def test_settings_map_every_property(default_scene):
    vct = default_scene.vct
    vct.shadow_map_size = 2048
    vct.shadow_filter = 'PCF'
    vct.pcss_light_size_scale = 2.5
    vct.shadow_bias_constant = 0.5
    vct.shadow_bias_normal = 3.0
    vct.normal_mapping = False
    vct.debug_view = 'VOXEL_OPACITY'
    vct.voxel_debug_mip = 2
    vct.gi = False
    vct.voxel_resolution = 128
    vct.grid_override = True
    vct.grid_min = (-2, -3, -4)
    vct.grid_max = (2, 3, 4)
    vct.emittance_mode = 'HDR'
    vct.raster_mode = 'HARDWARE'
    vct.indirect_diffuse = vct.indirect_specular = vct.ambient_occlusion = False
    vct.diffuse_cones = '16'
    vct.gi_subsample = '4'
    vct.gi_subsample_min_rows = 720
    vct.bounces = 5
    vct.progressive = True
    vct.step_scale = 0.25
    vct.opacity_threshold = 0.5
    vct.mip_bias = -1.0
    vct.max_distance = 2.0
    vct.specular_aperture_max = 0.25
    vct.ao_distance_scale = 0.5
    vct.voxel_lod_error = 0.5
    vct.near_field_occlusion = False
    vct.show_hud = True
    default_scene.render.film_transparent = True
    values = settings_export.export_settings(default_scene, final=False)
    assert values == pytest.approx({
        "shadow_map_size": 2048, "shadow_filter": "pcf", "pcss_light_size_scale": 2.5,
        "shadow_bias_constant": 0.5, "shadow_bias_normal": 3.0, "normal_mapping": False,
        "debug_view": "voxel_opacity", "voxel_debug_mip": 2, "film_transparent": True,
        "gi": False, "voxel_resolution": 128, "grid_override": True,
        "grid_min": (-2.0, -3.0, -4.0), "grid_max": (2.0, 3.0, 4.0), "emittance_mode": "hdr",
        "raster_mode": "hardware", "voxel_lod_error": 0.5, "indirect_diffuse": False, "indirect_specular": False,
        "ambient_occlusion": False, "near_field_occlusion": False, "diffuse_cones": 16, "gi_subsample": 4, "gi_subsample_min_rows": 720,
        "bounces": 5,
        "progressive": True,
        "step_scale": 0.25, "opacity_threshold": 0.5, "mip_bias": -1.0, "max_distance": 2.0,
        "specular_aperture_max": 0.25, "ao_distance_scale": 0.5, "hud": True,
        "animation_grid": False, "keep_grid": False})
    # A final render shows every bounce and no HUD: never progressive.
    assert settings_export.export_settings(default_scene)["progressive"] is False
    assert settings_export.export_settings(default_scene)["hud"] is False


def test_every_native_setting_has_a_property(default_scene, vn):
    native_fields = {n for n in dir(vn.Settings()) if not n.startswith("_")}
    assert native_fields == set(settings_export.export_settings(default_scene))


def test_every_enum_item_is_a_native_value(default_scene, vn):
    vct = default_scene.vct
    for prop in ("shadow_filter", "debug_view", "emittance_mode", "raster_mode", "diffuse_cones",
                 "gi_subsample"):
        for item in vct.bl_rna.properties[prop].enum_items:
            setattr(vct, prop, item.identifier)
            st = settings_export.to_native(vn, settings_export.export_settings(default_scene))
            assert str(getattr(st, prop)) == item.identifier.lower(), (prop, item.identifier)


def test_property_defaults_equal_the_native_defaults(default_scene, vn):
    native = vn.Settings()
    for name, value in settings_export.export_settings(default_scene).items():
        assert getattr(native, name) == pytest.approx(value), name


def test_property_ranges_are_accepted_by_the_native_module(default_scene, vn):
    """Every numeric property at its hard minimum and maximum passes the renderer's validation
    (an empty scene: validation runs before any work)."""
    import numpy as np
    from vct.engine import native_renderer
    renderer = native_renderer(vn)
    scene = vn.Scene()
    scene.camera = vn.Camera(view=np.eye(4), projection=np.eye(4), near=0.1, far=10.0)
    vct = default_scene.vct
    checked = []
    for name, prop in vct.bl_rna.properties.items():
        if prop.type not in {'INT', 'FLOAT'} or prop.is_array:
            continue
        for bound in (prop.hard_min, prop.hard_max):
            if abs(bound) > 1e6:
                continue
            old = getattr(vct, name)
            setattr(vct, name, bound)
            settings = settings_export.to_native(vn, settings_export.export_settings(default_scene))
            try:
                renderer.render(scene, settings, 4, 4)
            except ValueError as ex:
                pytest.fail("%s = %r: %s" % (name, bound, ex))
            setattr(vct, name, old)
            checked.append(name)
    assert len(set(checked)) >= 12, checked


def test_default_cube_scene_export(default_scene):
    exp = export_scene(depsgraph())
    assert (exp.width, exp.height) == (1920, 1080)
    assert len(exp.geometry.instances) == 1 and exp.triangle_count == 12
    assert len(exp.materials) == 2            # the default material and 'Material'
    assert len(exp.lights) == 6               # the 1000 W point light
    assert exp.world_color == pytest.approx((0.0509,) * 3, abs=1e-3)
    assert not exp.issues


def test_scene_without_camera_raises_no_camera(default_scene):
    from vct.export import NoCamera
    bpy.data.objects.remove(bpy.data.objects["Camera"])
    with pytest.raises(NoCamera):
        export_scene(depsgraph())


def test_native_scene_is_built(default_scene, vn):
    add_light(default_scene, 'SUN', name="Sun", energy=2.0)
    exp = export_scene(depsgraph())
    scene, settings = to_native(vn, exp)
    assert scene.triangle_count == 12
    assert scene.material_count == 2
    assert scene.light_count == 7
    assert scene.world_color == pytest.approx(exp.world_color)
    assert settings.shadow_filter == "pcss"


# --- features VCT cannot honour: named in the once-per-render warning (docs/mapping.md) ----------

def feature_lines(scene):
    exported = export_scene(depsgraph())
    return [line for line in exported.issues.messages() if line.startswith("Not supported")]


def test_default_scene_reports_no_unsupported_feature(default_scene):
    assert feature_lines(default_scene) == []


def test_motion_blur_is_reported(default_scene):
    default_scene.render.use_motion_blur = True
    lines = feature_lines(default_scene)
    assert len(lines) == 1 and "Motion blur" in lines[0], lines


def test_holdout_and_indirect_only_collections_are_reported(default_scene):
    for name in ("Masked", "Bounce"):
        coll = bpy.data.collections.new(name)
        default_scene.collection.children.link(coll)
        bpy.ops.mesh.primitive_cube_add(location=(3, 0, 0))
        obj = bpy.context.active_object
        for c in obj.users_collection:
            c.objects.unlink(obj)
        coll.objects.link(obj)
    layer = bpy.context.view_layer.layer_collection
    layer.children["Masked"].holdout = True
    layer.children["Bounce"].indirect_only = True
    line, = feature_lines(default_scene)
    assert "Holdout (collection 'Masked'" in line, line
    assert "Indirect Only (collection 'Bounce'" in line, line


def test_empty_holdout_collection_is_not_reported(default_scene):
    coll = bpy.data.collections.new("Nothing")
    default_scene.collection.children.link(coll)
    bpy.context.view_layer.layer_collection.children["Nothing"].holdout = True
    assert feature_lines(default_scene) == []


def test_holdout_object_is_reported(default_scene):
    bpy.data.objects["Cube"].is_holdout = True
    line, = feature_lines(default_scene)
    assert "Holdout (object 'Cube'" in line, line


def test_hair_particles_are_reported(default_scene):
    cube = bpy.data.objects["Cube"]
    bpy.context.view_layer.objects.active = cube
    bpy.ops.object.particle_system_add()
    cube.particle_systems[0].settings.type = 'HAIR'
    line, = feature_lines(default_scene)
    assert "Hair particles" in line and "'Cube'" in line, line


def test_emitter_particles_are_not_reported_as_hair(default_scene):
    cube = bpy.data.objects["Cube"]
    bpy.context.view_layer.objects.active = cube
    bpy.ops.object.particle_system_add()
    assert cube.particle_systems[0].settings.type == 'EMITTER'
    assert feature_lines(default_scene) == []


def test_negative_light_power_is_reported_and_the_light_dropped(default_scene):
    light = bpy.data.objects["Light"]
    light.data.energy = -100.0
    exported = export_scene(depsgraph())
    assert exported.lights == []
    lines = [l for l in exported.issues.messages() if l.startswith("Lights ignored")]
    assert len(lines) == 1 and "Light (negative power -100 W" in lines[0], exported.issues.messages()


# --- LDR emittance clips radiance above 1 (docs/mapping.md, "LDR emittance") -------------------

def emittance_lines(scene, mode='LDR'):
    scene.vct.emittance_mode = mode
    exported = export_scene(depsgraph())
    return [l for l in exported.issues.messages() if l.startswith("Emittance LDR")]


def emissive_sphere(scene, strength):
    from conftest import principled_material
    mat, _ = principled_material("Lamp", Emission=(1.0, 1.0, 1.0, 1.0),
                                 **{"Emission Strength": strength})
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(0, 0, 2))
    bpy.context.active_object.data.materials.append(mat)


def test_strong_emitter_in_ldr_is_warned_with_its_name(default_scene):
    bpy.data.objects.remove(bpy.data.objects["Light"])
    emissive_sphere(default_scene, 50.0)
    line, = emittance_lines(default_scene)
    assert "emitter 'Lamp' at 50" in line and "50 times too dark" in line, line
    assert "Compressed HDR or HDR" in line
    assert emittance_lines(default_scene, 'CHDR') == []
    assert emittance_lines(default_scene, 'HDR') == []


def test_emitter_within_ldr_is_not_warned(default_scene):
    emissive_sphere(default_scene, 0.9)
    assert emittance_lines(default_scene) == []


def test_default_scene_fits_ldr(default_scene):
    # 1000 W point light 7.3 m from the cube: E = 79.6 / 7.3^2 = 1.5 W/m^2, 0.8 / pi * E = 0.38
    assert emittance_lines(default_scene) == []


def test_bright_sun_in_ldr_is_warned(default_scene):
    add_light(default_scene, 'SUN', name="Noon", energy=5.0)  # 0.8 / pi * 5 = 1.27
    line, = emittance_lines(default_scene)
    assert "light 'Noon' at 1.27" in line, line


def test_close_point_light_in_ldr_is_warned(default_scene):
    # 1000 W at 1 m from a 2 m cube's centre: d is at least a quarter of the diagonal (0.87 m),
    # radius 0.1 m: E = 79.6 / (1 + 0.1^2) = 78.8, 0.8 / pi * 78.8 = 20.1
    bpy.data.objects["Light"].location = (0.0, 0.0, 1.0)
    line, = emittance_lines(default_scene)
    assert "light 'Light' at 20.1" in line, line


def test_emitter_over_127_in_chdr_is_warned_with_its_name(default_scene):
    # CHDR packs 8-bit colour times an integer scale of at most 127 (voxel_light.glsl, Listing 9)
    bpy.data.objects.remove(bpy.data.objects["Light"])
    emissive_sphere(default_scene, 500.0)
    default_scene.vct.emittance_mode = 'CHDR'
    exported = export_scene(depsgraph())
    line, = [l for l in exported.issues.messages() if l.startswith("Emittance Compressed HDR")]
    assert "emitter 'Lamp' at 500" in line and "3.94 times too dark; use HDR" in line, line
    assert emittance_lines(default_scene, 'HDR') == []


def test_emitter_within_chdr_is_not_warned(default_scene):
    emissive_sphere(default_scene, 100.0)
    default_scene.vct.emittance_mode = 'CHDR'
    exported = export_scene(depsgraph())
    assert not [l for l in exported.issues.messages() if l.startswith("Emittance")]


def test_ldr_warning_only_when_radiance_is_voxelized(default_scene):
    emissive_sphere(default_scene, 50.0)
    default_scene.vct.gi = False
    assert emittance_lines(default_scene) == []


# --- orthographic depth range (docs/reliability.md) -----------------------------------------------

@pytest.mark.parametrize("clip_end, warned", [(1e9, True), (1000.0, False)])
def test_ortho_camera_with_a_huge_clip_range_is_warned(default_scene, clip_end, warned):
    """Linear float depth over 1e9 m steps 60 m: the default cube's faces would fight; 1 km: 60 um."""
    cam = bpy.data.objects["Camera"].data
    cam.type = 'ORTHO'
    cam.clip_end = clip_end
    exported = export_scene(depsgraph())
    lines = [l for l in exported.issues.messages() if "depth steps" in l]
    assert bool(lines) == warned, exported.issues.messages()
    if warned:
        assert lines[0].startswith("Camera: Camera (orthographic clip range 1e+09 m gives depth steps of 59.6 m")
        assert "shorten Clip Start/End" in lines[0]


def test_shadow_catcher_and_ray_visibility_are_reported(default_scene):
    cube = bpy.data.objects["Cube"]
    cube.is_shadow_catcher = True
    cube.visible_shadow = False
    line, = feature_lines(default_scene)
    assert "Shadow Catcher (object 'Cube' renders normally)" in line, line
    assert "Ray visibility ('Cube' (shadow off) renders as if visible)" in line, line
    exported = export_scene(depsgraph())
    assert len(exported.geometry.instances) == 1   # the cube is still drawn


@pytest.mark.parametrize("collection, label", [("volumes", "Volume object"),
                                               ("hair_curves", "Hair curves"),
                                               ("pointclouds", "Point cloud")])
def test_objects_vct_does_not_draw_are_reported(default_scene, collection, label):
    datablocks = getattr(bpy.data, collection, None)
    if datablocks is None:
        pytest.skip("this Blender has no bpy.data.%s" % collection)
    obj = bpy.data.objects.new("Thing", datablocks.new("Thing"))
    default_scene.collection.objects.link(obj)
    line, = feature_lines(default_scene)
    assert "%s ('Thing' not rendered)" % label in line, line


def test_every_unsupported_pass_checkbox_is_named(default_scene):
    """Each checkbox of passes.UNSUPPORTED is a real ViewLayer property (a misspelt one would
    never warn) and, switched on, is named by passes.unsupported."""
    from vct.export import passes
    layer = bpy.context.view_layer
    assert passes.unsupported(layer) == []
    for prop, _label in passes.UNSUPPORTED:
        assert hasattr(layer, prop), prop
        setattr(layer, prop, True)
    assert passes.unsupported(layer) == [label for _prop, label in passes.UNSUPPORTED]

"""Light mapping (docs/mapping.md): Blender lights -> native light frusta, Cycles 3.4 radiometry."""

import math

import bpy
import numpy as np
import pytest

from conftest import add_cube, add_light, depsgraph, rad
from vct.export import light as light_export

# Cycles' radiometry of this Blender, measured (docs/cycles-comparison.md): 3.x spots have an
# extra cosine and area lights an on-axis intensity of P/4; from 4.0 no extra cosine and P/pi.
SPOT_PROFILE = 1.0 if bpy.app.version < (4, 0, 0) else 0.0
AREA_PER_WATT = 0.25 if bpy.app.version < (4, 0, 0) else 1.0 / math.pi


def export(bounds=None):
    return light_export.export_lights(depsgraph(), bounds)


def axes(descs):
    return sorted(tuple(round(c, 6) for c in d.direction) for d in descs)


def test_point_light_is_six_isotropic_cube_faces_of_power_over_4pi(empty_scene):
    add_light(empty_scene, 'POINT', energy=1000.0, color=(1.0, 0.5, 0.25), location=(1, 2, 3),
              shadow_soft_size=0.25)
    descs = export()
    assert len(descs) == 6
    expected = np.array((1.0, 0.5, 0.25)) * 1000.0 / (4.0 * math.pi)
    for d in descs:
        assert d.intensity == pytest.approx(tuple(expected))
        assert d.position == pytest.approx((1, 2, 3))
        assert d.fov == pytest.approx(math.pi / 2)
        assert d.cone_cos < -1.0
        assert d.profile_power == 0.0
        assert d.radius == pytest.approx(0.25)
        assert not d.distant and d.cast_shadow
    assert axes(descs) == sorted([(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)])
    assert descs[0].intensity[0] == pytest.approx(79.577, rel=1e-4)


def test_spot_light_is_one_cone_along_its_minus_z_axis(empty_scene):
    # Rotating -90 degrees about Y turns the light's -Z axis into +X.
    add_light(empty_scene, 'SPOT', energy=500.0, color=(0.2, 0.4, 1.0), location=(0, 0, 2),
              rotation=(0, rad(-90), 0), spot_size=rad(60), spot_blend=0.2, shadow_soft_size=0.1)
    descs = export()
    assert len(descs) == 1
    d = descs[0]
    assert d.direction == pytest.approx((1, 0, 0), abs=1e-6)
    assert d.profile_axis == pytest.approx((1, 0, 0), abs=1e-6)
    assert d.fov == pytest.approx(rad(60))
    assert d.cone_cos == pytest.approx(math.cos(rad(30)))
    assert d.cone_smooth == pytest.approx((1 - math.cos(rad(30))) * 0.2)
    assert d.profile_power == light_export.SPOT_PROFILE_POWER == SPOT_PROFILE
    assert d.intensity == pytest.approx(tuple(np.array((0.2, 0.4, 1.0)) * 500 / (4 * math.pi)))
    assert d.radius == pytest.approx(0.1)
    assert d.position == pytest.approx((0, 0, 2))


def test_wide_spot_light_is_split_into_a_hemicube(empty_scene):
    add_light(empty_scene, 'SPOT', energy=100.0, spot_size=rad(170), spot_blend=0.0)
    descs = export()
    assert len(descs) == 5
    for d in descs:
        assert d.fov == pytest.approx(math.pi / 2)
        assert d.cone_cos == pytest.approx(math.cos(rad(85)))
        assert d.profile_axis == pytest.approx((0, 0, -1), abs=1e-6)
    assert axes(descs) == sorted([(0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)])


def test_area_light_is_a_lambertian_hemicube_of_power_over_4_or_pi(empty_scene):
    add_light(empty_scene, 'AREA', energy=100.0, color=(1.0, 0.8, 0.6), shape='RECTANGLE',
              size=2.0, size_y=1.0, scale=(1.5, 1.0, 1.0), location=(0, 0, 3))
    descs = export()
    assert len(descs) == 5
    for d in descs:
        assert d.intensity == pytest.approx(tuple(100.0 * AREA_PER_WATT * c for c in (1.0, 0.8, 0.6)))
        assert d.profile_axis == pytest.approx((0, 0, -1), abs=1e-6)
        assert d.profile_power == 1.0
        assert d.fov == pytest.approx(math.pi / 2)
        assert d.cone_cos < -1.0
        # the disk of the same area: (2 * 1.5) x 1 m
        assert d.radius == pytest.approx(math.sqrt(3.0 / math.pi))
    assert axes(descs) == sorted([(0, 0, -1), (1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0)])


@pytest.mark.parametrize("shape, size, size_y, radius", [
    ('SQUARE', 0.5, 4.0, 0.5 / math.sqrt(math.pi)),   # size_y is unused by square lights
    ('DISK', 1.0, 4.0, 0.5),
    ('ELLIPSE', 2.0, 0.5, 0.5),                        # area pi/4 * 2 * 0.5 = pi/4
    ('RECTANGLE', 2.0, 0.5, 1.0 / math.sqrt(math.pi)),
])
def test_area_light_radius_is_that_of_the_disk_of_equal_area(empty_scene, shape, size, size_y,
                                                              radius):
    add_light(empty_scene, 'AREA', energy=10.0, shape=shape, size=size, size_y=size_y)
    assert export()[0].radius == pytest.approx(radius)


def test_sun_covers_the_scene_bounds_with_irradiance_strength(empty_scene):
    add_cube(empty_scene, location=(2, 0, 0))  # bounds [1, 3] x [-1, 1] x [-1, 1]
    add_light(empty_scene, 'SUN', energy=3.0, color=(1.0, 1.0, 0.5), angle=rad(10),
              rotation=(rad(30), 0, 0))
    from vct.export import mesh as mesh_export
    from vct.export.material import MaterialTable
    from vct.export.scene import Issues
    meshes = mesh_export.export_meshes(depsgraph(), MaterialTable(Issues()).slot_lut, Issues())
    bounds = mesh_export.bounds(meshes)
    assert bounds[0] == pytest.approx((1, -1, -1)) and bounds[1] == pytest.approx((3, 1, 1))
    descs = export(bounds)
    assert len(descs) == 1
    d = descs[0]
    assert d.distant
    assert d.intensity == pytest.approx((3.0, 3.0, 1.5))
    assert d.position == pytest.approx((2, 0, 0))
    assert d.ortho_extent == pytest.approx(math.sqrt(3.0))
    assert d.radius == pytest.approx(math.tan(rad(5)))
    # -Z rotated 30 degrees about X
    assert d.direction == pytest.approx((0, math.sin(rad(30)), -math.cos(rad(30))), abs=1e-6)


def test_light_without_shadow_casts_none(empty_scene):
    add_light(empty_scene, 'SPOT', energy=10.0, use_shadow=False)
    assert [d.cast_shadow for d in export()] == [False]


def test_light_of_zero_power_is_skipped(empty_scene):
    add_light(empty_scene, 'POINT', energy=0.0)
    assert export() == []


def test_instanced_lights_are_exported_per_instance(empty_scene):
    coll = bpy.data.collections.new("Lamps")
    data = bpy.data.lights.new("Lamp", 'SPOT')
    data.energy = 10.0
    coll.objects.link(bpy.data.objects.new("Lamp", data))
    for i, x in enumerate((-3.0, 3.0)):
        empty = bpy.data.objects.new("Inst%d" % i, None)
        empty.instance_type = 'COLLECTION'
        empty.instance_collection = coll
        empty.location = (x, 0, 0)
        empty_scene.collection.objects.link(empty)
    descs = export()
    assert sorted(d.position[0] for d in descs) == pytest.approx([-3.0, 3.0])


def test_light_descs_are_accepted_by_the_native_module(empty_scene, vn):
    add_light(empty_scene, 'POINT', energy=10.0)
    add_light(empty_scene, 'SPOT', name="S", energy=10.0, spot_size=rad(179))
    add_light(empty_scene, 'AREA', name="A", energy=10.0)
    add_light(empty_scene, 'SUN', name="Sun", energy=1.0)
    descs = export(((-1, -1, -1), (1, 1, 1)))
    assert len(descs) == 6 + 5 + 5 + 1
    scene = vn.Scene()
    for d in descs:
        scene.add_light(d.to_native(vn))
    assert scene.light_count == len(descs)


@pytest.mark.parametrize("kind", ['POINT', 'AREA', 'SPOT'])
def test_the_faces_of_one_light_share_an_orthonormal_frame_holding_their_axes(empty_scene, kind):
    """lighting.glsl gives a direction to the face of its dominant axis in this shared frame: the
    faces tile the sphere without overlap also on their seams and when the light is turned."""
    extra = {'spot_size': rad(170)} if kind == 'SPOT' else {}
    add_light(empty_scene, kind, energy=100.0, rotation=(rad(20), rad(-35), rad(30)), **extra)
    descs = export()
    assert len(descs) == (6 if kind == 'POINT' else 5)
    frame = np.array(descs[0].frame)
    assert all(d.frame == descs[0].frame for d in descs)
    assert np.allclose(frame @ frame.T, np.eye(3), atol=1e-9)
    for d in descs:
        assert np.abs(frame @ np.array(d.direction)).max() == pytest.approx(1.0, abs=1e-9)
    if kind == 'POINT':
        assert np.array_equal(frame, np.eye(3))
    else:
        assert np.allclose(frame[2], descs[0].profile_axis, atol=1e-9)
    vn = pytest.importorskip("vct_native")
    for d in descs:
        d.to_native(vn)  # the renderer accepts the frame


# Settings VCT does not read (docs/mapping.md, "Lights": ignored, no warning): changing them
# changes no exported light. Those this Blender lacks are left out.
IGNORED_LIGHT_SETTINGS = {
    'diffuse_factor': 0.2, 'specular_factor': 0.3, 'volume_factor': 0.4,
    'use_custom_distance': True, 'cutoff_distance': 0.5, 'use_contact_shadow': True,
    'shadow_buffer_bias': 5.0, 'spread': 0.5,
}


@pytest.mark.parametrize("kind", ['POINT', 'SPOT', 'AREA', 'SUN'])
def test_light_settings_vct_does_not_read_change_nothing(empty_scene, kind):
    obj = add_light(empty_scene, kind, energy=50.0, location=(0, 0, 2))
    before = export()
    changed = []
    for name, value in IGNORED_LIGHT_SETTINGS.items():
        if hasattr(obj.data, name):
            setattr(obj.data, name, value)
            changed.append(name)
    if hasattr(obj.data, "use_nodes"):
        obj.data.use_nodes = True
        emission = next(n for n in obj.data.node_tree.nodes if n.type == 'EMISSION')
        emission.inputs["Strength"].default_value = 7.0
        changed.append("node tree")
    assert changed
    assert export() == before, changed

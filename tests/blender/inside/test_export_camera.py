"""Camera mapping: scene camera -> view/projection matrices, clip range, resolution."""

import numpy as np
import pytest

from conftest import depsgraph, rad
from vct.export import camera as camera_export


def export(scene):
    dg = depsgraph()
    cam = scene.camera.evaluated_get(dg)
    return camera_export.export_camera(cam, dg, scene.render)


def test_default_camera_projection_rows(default_scene):
    desc, problems = export(default_scene)
    assert problems == []
    p = desc.projection
    # 50 mm lens on a 36 mm sensor, horizontal fit at 16:9.
    assert p[0, 0] == pytest.approx(2 * 50 / 36, rel=1e-5)
    assert p[1, 1] == pytest.approx(2 * 50 / 36 * 1920 / 1080, rel=1e-5)
    assert p[0, 1] == 0 and p[1, 0] == 0 and p[0, 2] == 0 and p[1, 2] == 0
    assert p[3] == pytest.approx((0, 0, -1, 0))
    assert (desc.near, desc.far, desc.ortho) == (pytest.approx(0.1), pytest.approx(100.0), False)


def test_projection_is_blenders_calc_matrix_camera(default_scene):
    r = default_scene.render
    r.resolution_x, r.resolution_y, r.pixel_aspect_x, r.pixel_aspect_y = 800, 600, 2.0, 1.0
    default_scene.camera.data.shift_x = 0.1
    default_scene.camera.data.sensor_fit = 'VERTICAL'
    desc, _ = export(default_scene)
    dg = depsgraph()
    expected = default_scene.camera.evaluated_get(dg).calc_matrix_camera(
        dg, x=800, y=600, scale_x=2.0, scale_y=1.0)
    assert desc.projection == pytest.approx(np.array(expected), rel=1e-6)


def test_vertical_sensor_fit_uses_the_sensor_height(default_scene):
    cam = default_scene.camera.data
    cam.sensor_fit = 'VERTICAL'
    cam.sensor_height = 24.0
    desc, _ = export(default_scene)
    assert desc.projection[1, 1] == pytest.approx(2 * 50 / 24, rel=1e-5)


def test_lens_shift_offsets_the_frustum(default_scene):
    default_scene.camera.data.shift_x = 0.25
    default_scene.camera.data.shift_y = -0.1
    desc, _ = export(default_scene)
    # Shift is in units of the larger image side; NDC spans 2 along x (the fitted, larger side).
    assert desc.projection[0, 2] == pytest.approx(2 * 0.25, rel=1e-5)
    assert desc.projection[1, 2] == pytest.approx(2 * -0.1 * 1920 / 1080, rel=1e-5)


def test_orthographic_camera(default_scene):
    cam = default_scene.camera.data
    cam.type = 'ORTHO'
    cam.ortho_scale = 4.0
    cam.clip_start, cam.clip_end = 0.5, 50.0
    desc, _ = export(default_scene)
    assert desc.ortho
    assert desc.projection[0, 0] == pytest.approx(2 / 4.0, rel=1e-5)
    assert desc.projection[3] == pytest.approx((0, 0, 0, 1))
    assert (desc.near, desc.far) == (pytest.approx(0.5), pytest.approx(50.0))


def test_panoramic_camera_is_reported(default_scene):
    default_scene.camera.data.type = 'PANO'
    _, problems = export(default_scene)
    assert any("panoramic" in p for p in problems)


def test_view_matrix_is_the_inverse_camera_transform_without_scale(default_scene):
    cam = default_scene.camera
    cam.location = (1, 2, 3)
    cam.rotation_euler = (rad(70), rad(10), rad(120))
    cam.scale = (2.0, 2.0, 2.0)
    desc, _ = export(default_scene)
    v = desc.view
    assert v @ np.array((1, 2, 3, 1.0)) == pytest.approx((0, 0, 0, 1), abs=1e-6)
    m = np.array(cam.matrix_world)
    forward = -m[:3, 2] / np.linalg.norm(m[:3, 2])
    ahead = v @ np.append(np.array((1, 2, 3)) + forward, 1.0)
    assert ahead == pytest.approx((0, 0, -1, 1), abs=1e-6)  # one metre ahead, despite the scale
    assert np.linalg.det(v[:3, :3]) == pytest.approx(1.0)


@pytest.mark.parametrize("x, y, pct, expected", [
    (1920, 1080, 100, (1920, 1080)),
    (1920, 1080, 50, (960, 540)),
    (1001, 333, 50, (500, 166)),
])
def test_resolution_includes_the_percentage(default_scene, x, y, pct, expected):
    r = default_scene.render
    r.resolution_x, r.resolution_y, r.resolution_percentage = x, y, pct
    assert camera_export.resolution(r) == expected


def test_camera_desc_is_accepted_by_the_native_module(default_scene, vn):
    desc, _ = export(default_scene)
    cam = desc.to_native(vn)
    assert np.array(cam.projection) == pytest.approx(desc.projection, rel=1e-6)
    assert np.array(cam.view) == pytest.approx(desc.view, rel=1e-5, abs=1e-6)


def test_depth_of_field_is_reported(default_scene):
    default_scene.camera.data.dof.use_dof = True
    desc, problems = export(default_scene)
    assert problems == ["depth of field is not supported"], problems
    assert not desc.ortho   # rendered as the pinhole camera it would be without
    default_scene.camera.data.dof.use_dof = False
    assert export(default_scene)[1] == []

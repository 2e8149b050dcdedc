"""World image lighting against Cycles (issue 11 item 1): blender_scenes/hdri_objects.py, a cube
and a sphere on a ground plane lit only by an HDR equirect the scene script generates (a blue
sky gradient, a brown ground, a warm disc of 10 deg radius; Mapping rotation 30 deg about Z,
Strength 1.5), exported by the add-on and rendered by vct_native at the reference's 160 x 90.

The reference (tests/cycles/references/hdri_objects.*) is Cycles 3.4.1 CPU, 8 bounces, 4096 spp,
made by `/usr/bin/python3 tests/cycles/gi_reference.py --scenes hdri_objects --samples 4096
--equal-time 16,64`. Targets (the issue's, with default settings): relMSE <= 0.05 and mean
luminance VCT / Cycles within 0.9-1.1; and the image must be closer to Cycles than with the
image ignored (the world's unlinked colour: 6 % of Cycles' brightness before this work).
"""
import math
import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gi_vct  # noqa: E402

NAME = 'hdri_objects'
MAX_RELMSE, MEAN_RANGE = 0.05, (0.9, 1.1)

pytestmark = gi_vct.requires_native_and_blender()


@pytest.fixture(scope='module')
def snapshot(tmp_path_factory):
    return gi_vct.build_snapshot(NAME, str(tmp_path_factory.mktemp('hdri_vs_cycles')))


def test_reference_is_committed_and_current():
    gi_vct.check_reference(NAME)


def test_environment_lighting_meets_the_target(snapshot):
    ref, _info = gi_vct.load_reference(NAME)
    r = gi_vct.Render(snapshot, name=NAME)
    m = gi_vct.metrics(r.rgb, ref)
    summary = 'relMSE %.4f (max %.2f), SSIM %.4f, mean VCT/Cycles %.3f (%.1f-%.1f), GPU %.0f ms, wall %.0f ms' % (
        m['relmse'], MAX_RELMSE, m['ssim'], m['mean_ratio'], MEAN_RANGE[0], MEAN_RANGE[1], r.gpu_ms, r.wall_ms)
    print('\n' + summary)
    assert m['finite'], summary
    assert m['relmse'] <= MAX_RELMSE, summary
    assert MEAN_RANGE[0] <= m['mean_ratio'] <= MEAN_RANGE[1], summary
    assert r.stats['memory_bytes'].get('environment', 0) > 0


def test_environment_image_is_closer_to_cycles_than_its_unlinked_colour(snapshot):
    vn = gi_vct.vct_native()
    ref, _info = gi_vct.load_reference(NAME)
    scene, st = vn.Scene.load(snapshot)
    with_image, _ = gi_vct.renderer().render(scene, st, *gi_vct.SCENES[NAME])
    scene.environment_image = None
    without, _ = gi_vct.renderer().render(scene, st, *gi_vct.SCENES[NAME])
    a, b = gi_vct.metrics(with_image[..., :3], ref), gi_vct.metrics(without[..., :3], ref)
    assert a['relmse'] < b['relmse'] and abs(a['mean_ratio'] - 1) < abs(b['mean_ratio'] - 1), (a, b)


# --- Sun from World Image (scene.vct.sun_from_world) --------------------------------------------
# The disc seen from the scene: image azimuth 150 deg minus the Mapping's 30 deg, elevation 40 deg.
SUN_AZIMUTH, SUN_ELEVATION = math.radians(120.0), math.radians(40.0)
CAMERA, TARGET, TAN_HALF_FOV = np.array([5.0, -6.0, 2.6]), np.array([0.0, 0.0, 0.6]), 18.0 / 30.0
CUBE_CENTRE, CUBE_TURN = np.array([0.9, 0.6, 0.5]), math.radians(20.0)
SPHERE_CENTRE, SPHERE_RADIUS = np.array([-0.9, -0.5, 0.5]), 0.5


def _sphere_hit(o, d):
    """[n] ray parameter of the first hit of rays o + t d (d unit) with the sphere, inf if none."""
    oc = o - SPHERE_CENTRE
    b = np.einsum('ij,ij->i', oc, d)
    disc = b * b - (np.einsum('ij,ij->i', oc, oc) - SPHERE_RADIUS ** 2)
    t = -b - np.sqrt(np.maximum(disc, 0.0))
    return np.where((disc > 0.0) & (t > 1e-6), t, np.inf)


def _cube_hit(o, d):
    """The same for the 1 m cube turned 20 deg about z (slabs in its own frame)."""
    c, s = math.cos(CUBE_TURN), math.sin(CUBE_TURN)
    rot = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])  # world -> cube frame
    lo_, do = (o - CUBE_CENTRE) @ rot.T, d @ rot.T
    with np.errstate(divide='ignore', invalid='ignore'):
        t1, t2 = (-0.5 - lo_) / do, (0.5 - lo_) / do
    tmin = np.nanmax(np.minimum(t1, t2), axis=1)
    tmax = np.nanmin(np.maximum(t1, t2), axis=1)
    return np.where((tmax >= tmin) & (tmax > 1e-6), np.maximum(tmin, 0.0), np.inf)


def shadow_region(width, height):
    """bool [height, width] (row 0 = bottom): pixels that see the ground plane where the ray to
    the disc's centre is blocked by the cube or the sphere: the geometry's shadow, not VCT's."""
    forward = (TARGET - CAMERA) / np.linalg.norm(TARGET - CAMERA)
    right = np.cross(forward, (0.0, 0.0, 1.0))
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    x = ((np.arange(width) + 0.5) / width * 2.0 - 1.0) * TAN_HALF_FOV
    y = ((np.arange(height) + 0.5) / height * 2.0 - 1.0) * TAN_HALF_FOV * height / width
    d = forward + x[None, :, None] * right + y[:, None, None] * up
    d = (d / np.linalg.norm(d, axis=-1, keepdims=True)).reshape(-1, 3)
    o = np.broadcast_to(CAMERA, d.shape)
    t_ground = np.where(d[:, 2] < 0.0, -CAMERA[2] / np.minimum(d[:, 2], -1e-12), np.inf)
    p = o + np.where(np.isfinite(t_ground), t_ground, 0.0)[:, None] * d
    seen = (t_ground < np.minimum(_sphere_hit(o, d), _cube_hit(o, d))) & (np.abs(p[:, :2]) < 4.0).all(axis=1)
    sun = np.array([math.cos(SUN_ELEVATION) * math.cos(SUN_AZIMUTH),
                    math.cos(SUN_ELEVATION) * math.sin(SUN_AZIMUTH), math.sin(SUN_ELEVATION)])
    to_sun = np.broadcast_to(sun, d.shape)
    blocked = np.isfinite(_sphere_hit(p, to_sun)) | np.isfinite(_cube_hit(p, to_sun))
    return (seen & blocked).reshape(height, width)


@pytest.fixture(scope='module')
def sun_snapshot(tmp_path_factory):
    return gi_vct.build_snapshot(NAME, str(tmp_path_factory.mktemp('hdri_sun_vs_cycles')),
                                 export_args=('--sun-from-world',))


def _luminance(img):
    return img @ np.array([0.2126, 0.7152, 0.0722])


def test_sun_from_world_image_meets_the_target_and_its_shadows_are_closer_to_cycles(snapshot, sun_snapshot):
    """With Sun from World Image the disc is a shadowed distant light: the image still meets the
    target, and in the cube's and sphere's shadows on the ground (from the geometry) VCT's mean
    luminance and relMSE are closer to Cycles' than with the disc left in the cone-traced sky
    (which casts only soft, voxel-sized shadows)."""
    ref, _info = gi_vct.load_reference(NAME)
    region = shadow_region(ref.shape[1], ref.shape[0])
    assert region.sum() > 100, region.sum()
    out = {}
    for what, path in (('off', snapshot), ('on', sun_snapshot)):
        r = gi_vct.Render(path, name=NAME)
        m = gi_vct.metrics(r.rgb, ref)
        shadow = gi_vct.metrics(r.rgb * region[..., None], ref * region[..., None])
        ratio = _luminance(r.rgb)[region].mean() / _luminance(ref)[region].mean()
        out[what] = dict(relmse=m['relmse'], mean=m['mean_ratio'], ssim=m['ssim'], lights=r.stats['lights'],
                         shadow_ratio=ratio, shadow_relmse=shadow['relmse'] * region.size / region.sum())
    summary = '; '.join('%s: relMSE %.4f, SSIM %.4f, mean %.3f, lights %d, shadow mean %.3f, shadow relMSE %.4f' % (
        k, v['relmse'], v['ssim'], v['mean'], v['lights'], v['shadow_ratio'], v['shadow_relmse'])
        for k, v in out.items())
    print('\n' + summary + ' (shadow: %d px)' % region.sum())
    on, off = out['on'], out['off']
    assert on['lights'] == 1 and off['lights'] == 0, summary
    assert on['relmse'] <= MAX_RELMSE and MEAN_RANGE[0] <= on['mean'] <= MEAN_RANGE[1], summary
    assert abs(on['shadow_ratio'] - 1.0) < abs(off['shadow_ratio'] - 1.0), summary
    assert on['shadow_relmse'] < off['shadow_relmse'], summary

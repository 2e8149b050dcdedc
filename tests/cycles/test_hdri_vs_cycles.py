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

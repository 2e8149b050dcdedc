"""Cycles 3.4's light radiometry, as measured by radiometry.py (docs/cycles-comparison.md,
"Cycles radiometry (measured)").  The add-on's light conversion constants rest on these facts; if
a Blender upgrade changes them, this test says which one.  Needs Blender only (~3 s)."""
import json
import os
import shutil
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
BLENDER = os.environ.get('BLENDER', shutil.which('blender') or 'blender')


@pytest.fixture(scope='module')
def radiometry(tmp_path_factory):
    out = tmp_path_factory.mktemp('radiometry') / 'radiometry.json'
    p = subprocess.run([BLENDER, '-b', '--factory-startup', '--python-exit-code', '1', '--python',
                        os.path.join(HERE, 'radiometry.py'), '--', '--out', str(out), '--quick'],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert p.returncode == 0 and out.exists(), p.stdout[-3000:]
    with open(out) as f:
        return json.load(f)['experiments']


def fit(exps, name, model):
    return exps[name]['fit'][model]


def test_point_intensity_is_power_over_4pi(radiometry):
    f = fit(radiometry, 'point_P1000_h2_r0', 'I=P/(4pi)')
    assert abs(f['centre_ratio'] - 1.0) < 0.002 and f['rms_rel_err'] < 0.002


def test_point_radius_scales_by_d2_over_d2_plus_r2(radiometry):
    plain = fit(radiometry, 'point_P1000_h2_r0.25', 'I=P/(4pi)')
    disk = fit(radiometry, 'point_P1000_h2_r0.25', 'I=P/(4pi), E=I*cos/(d^2+r^2)')
    assert plain['centre_ratio'] < 0.99          # 4 / (4 + 0.0625) = 0.985
    assert disk['rms_rel_err'] < 0.005


def test_spot_has_extra_cosine_and_smoothstep_on_cosine(radiometry):
    a = fit(radiometry, 'spot_P1000_h2_size120_blend0.15', 'I=P/(4pi)*cos(a)*smoothstep')
    b = fit(radiometry, 'spot_P1000_h2_size120_blend0.15', 'I=P/(4pi)*smoothstep')
    assert a['rms_rel_err'] < 0.005 and b['rms_rel_err'] > 0.05
    c = fit(radiometry, 'spot_P1000_h2_size60_blend0.5',
            'I=P/(4pi)*cos(a)*smoothstep(0,(1-cos_half)*blend,cos a-cos_half)')
    assert c['rms_rel_err'] < 0.005
    assert radiometry['spot_P1000_h2_size120_blend0.15']['dark_outside_cone_max'] == 0.0


@pytest.mark.parametrize('name', ['area_SQUARE_s0.1_h5_P1000', 'area_SQUARE_s1_h2_P1000'])
def test_area_intensity_is_power_over_4(name, radiometry):
    f = fit(radiometry, name, 'I_normal=P/4')
    assert abs(f['centre_ratio'] - 1.0) < 0.005 and f['rms_rel_err'] < 0.005
    assert fit(radiometry, name, 'I_normal=P/pi')['rms_rel_err'] > 0.1


@pytest.mark.parametrize('name', ['sun_S3_theta0_angle0', 'sun_S3_theta60_angle0'])
def test_sun_irradiance_is_strength_times_cos(name, radiometry):
    f = fit(radiometry, name, 'L=albedo/pi*S*cos(theta)')
    assert abs(f['centre_ratio'] - 1.0) < 0.001 and f['rms_rel_err'] < 0.001


def test_principled_spec0_rough05_is_close_to_lambert(radiometry):
    f = fit(radiometry, 'bsdf_principled_spec0_r0.5', 'lambert I=P/(4pi)')
    assert abs(f['centre_ratio'] - 1.0) < 0.001 and f['rms_rel_err'] < 0.02

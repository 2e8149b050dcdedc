"""Cycles' light radiometry per Blender version, as measured by radiometry.py
(docs/cycles-comparison.md, "Cycles radiometry (measured)").  The add-on's light conversion
constants (addon/compat.py, per version) rest on these facts; if a Blender upgrade changes them,
this test says which one.  The facts differ between 3.x and 4.x/5.0: spot lights lost their extra
cosine and area lights went from on-axis intensity P/4 to P/pi.  Needs Blender only (~3 s)."""
import importlib.util
import json
import math
import os
import shutil
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BLENDER = os.environ.get('BLENDER', shutil.which('blender') or 'blender')


def load_compat():
    """addon/compat.py without bpy (its functions take the version as an argument)."""
    spec = importlib.util.spec_from_file_location('vct_compat', os.path.join(ROOT, 'addon', 'compat.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# What each Cycles does (measured, docs/cycles-comparison.md), keyed by the first version.
SPOT_MODEL = {(3, 0): 'I=P/(4pi)*cos(a)*smoothstep', (4, 0): 'I=P/(4pi)*smoothstep'}
SPOT_MODEL_WIDE_BLEND = {(3, 0): 'I=P/(4pi)*cos(a)*smoothstep(0,(1-cos_half)*blend,cos a-cos_half)',
                         (4, 0): 'I=P/(4pi)*smoothstep(0,(1-cos_half)*blend,cos a-cos_half)'}
AREA_MODEL = {(3, 0): ('I_normal=P/4', 'I_normal=P/pi'), (4, 0): ('I_normal=P/pi', 'I_normal=P/4')}


def for_version(table, version):
    return table[max(k for k in table if k <= version[:2])]


@pytest.fixture(scope='module')
def radiometry(tmp_path_factory):
    out = tmp_path_factory.mktemp('radiometry') / 'radiometry.json'
    p = subprocess.run([BLENDER, '-b', '--factory-startup', '--python-exit-code', '1', '--python',
                        os.path.join(HERE, 'radiometry.py'), '--', '--out', str(out), '--quick'],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=300)
    assert p.returncode == 0 and out.exists(), p.stdout[-3000:]
    with open(out) as f:
        data = json.load(f)
    data['experiments']['version'] = tuple(int(x) for x in data['blender'].split()[0].split('.'))
    return data['experiments']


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


def test_spot_profile_and_smoothstep_on_cosine(radiometry):
    """3.x: an extra cos(a) on top of the cone's smoothstep; 4.x/5.0: the smoothstep alone."""
    v = radiometry['version']
    model = for_version(SPOT_MODEL, v)
    other = [m for m in SPOT_MODEL.values() if m != model][0]
    a = fit(radiometry, 'spot_P1000_h2_size120_blend0.15', model)
    b = fit(radiometry, 'spot_P1000_h2_size120_blend0.15', other)
    assert a['rms_rel_err'] < 0.005 and b['rms_rel_err'] > 0.05
    c = fit(radiometry, 'spot_P1000_h2_size60_blend0.5', for_version(SPOT_MODEL_WIDE_BLEND, v))
    assert c['rms_rel_err'] < 0.005
    assert radiometry['spot_P1000_h2_size120_blend0.15']['dark_outside_cone_max'] == 0.0


@pytest.mark.parametrize('name', ['area_SQUARE_s0.1_h5_P1000', 'area_SQUARE_s1_h2_P1000'])
def test_area_intensity_per_watt(name, radiometry):
    """3.x: on-axis intensity P/4; 4.x/5.0: P/pi (radiance P / (pi A))."""
    model, other = for_version(AREA_MODEL, radiometry['version'])
    f = fit(radiometry, name, model)
    assert abs(f['centre_ratio'] - 1.0) < 0.005 and f['rms_rel_err'] < 0.005
    assert fit(radiometry, name, other)['rms_rel_err'] > 0.1


def test_the_addon_uses_the_measured_factors_of_this_version(radiometry):
    v = radiometry['version']
    r = load_compat().radiometry(v)
    assert r.point_per_watt == pytest.approx(1.0 / (4.0 * math.pi))
    spot_cos = 'cos(a)' in for_version(SPOT_MODEL, v)
    assert r.spot_profile == (1.0 if spot_cos else 0.0)
    area = for_version(AREA_MODEL, v)[0]
    assert r.area_per_watt == pytest.approx({'I_normal=P/4': 0.25, 'I_normal=P/pi': 1.0 / math.pi}[area])
    assert r.soft_radius  # test_point_radius_scales_by_d2_over_d2_plus_r2


@pytest.mark.parametrize('name', ['sun_S3_theta0_angle0', 'sun_S3_theta60_angle0'])
def test_sun_irradiance_is_strength_times_cos(name, radiometry):
    f = fit(radiometry, name, 'L=albedo/pi*S*cos(theta)')
    assert abs(f['centre_ratio'] - 1.0) < 0.001 and f['rms_rel_err'] < 0.001


def test_principled_spec0_rough05_is_close_to_lambert(radiometry):
    f = fit(radiometry, 'bsdf_principled_spec0_r0.5', 'lambert I=P/(4pi)')
    assert abs(f['centre_ratio'] - 1.0) < 0.001 and f['rms_rel_err'] < 0.02

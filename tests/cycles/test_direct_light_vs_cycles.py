"""VCT's direct light against Cycles (CPU, direct light only), one Cornell box per light type.

Runs tests/cycles/crosscheck.py at CI size: 128 x 128, Cycles 256 spp with a 0.01 px pixel filter
(point sampling at pixel centres, like the rasteriser).  Cycles' own noise at this setting is
negligible: relMSE of 256 spp against 2048 spp is < 5e-6 for every type (measured).
The whole module takes ~35 s on the 2-core CI machine (each type: build the scene ~1.5 s,
Cycles ~2-3 s + Blender start-up, VCT ~0.3 s + start-up).

Measured (2-core CI machine, Mesa EGL, Blender 3.4.1; relMSE eps 0.01; see docs/cycles-comparison.md):
                      relMSE    SSIM    mean VCT/Cycles
  renderer as of 6cc99cb / 3aeb540 (Schlick Fresnel with F0 = 0 still -> 1 at grazing light):
    spot              0.0143    0.940   0.937
    area              0.0318    0.906   0.928
    point             0.0231    0.938   0.958
    sun               0.0353    0.972   0.941
  renderer 266059b (no Fresnel loss without a specular layer, sphere-light falloff
  1/(d^2+r^2), one-sided lights clip casters behind them), 2026-12-13:
    spot              0.0012    0.9975  0.988
    area              0.0135    0.9696  0.938   (mean: the sphere falloff is applied to area
                                                 lights too, -2.6 %; radius 0 gives 0.973)
    point             0.0036    0.9931  0.987
    sun               0.0337    0.9755  0.959   (relMSE: 93 % from 30 px of light leaking
                                                 along wall/floor seams; mean: Cycles' principled
                                                 diffuse retro-reflection, light from the camera side)
Thresholds (266059b): relMSE ~1.25-2.5x the measurement, SSIM 0.007-0.015 below it, mean within
2x the measured deviation (area: kept at 7 %, the measured 6.2 % is the falloff bug above).
Skips only when the native module is not built (build/python/vct_native*.so).
"""
import glob
import json
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)

RESOLUTION = '128x128'
SAMPLES = 256

# per light type: max relMSE, min SSIM (luminance), max |mean VCT / mean Cycles - 1|
THRESHOLDS = {
    'spot': (0.003, 0.99, 0.025),     # measured 0.0012 / 0.9975 / 0.988
    'area': (0.018, 0.955, 0.07),     # measured 0.0135 / 0.9696 / 0.938
    'point': (0.006, 0.985, 0.025),   # measured 0.0036 / 0.9931 / 0.987
    'sun': (0.042, 0.965, 0.06),      # measured 0.0337 / 0.9755 / 0.959
    # Spots wider than 150 deg are 5 frusta (hemicube; addon/export/light.py), held to the 120 deg
    # spot's target. Before the fix (each face lit its whole own cone: overlap, cross seams):
    # relMSE 2.61 / 2.79 / 3.14, mean 2.75-3.02x; after 0.0008 / 0.0009 / 0.0009 (140 deg, one
    # frustum: 0.0013).
    'spot160': (0.003, 0.99, 0.025),
    'spot170': (0.003, 0.99, 0.025),
    'spot179': (0.003, 0.99, 0.025),
}

NATIVE = glob.glob(os.path.join(ROOT, 'build', 'python', 'vct_native*.so'))
pytestmark = pytest.mark.skipif(
    not NATIVE, reason='VCT native module not built (build/python/vct_native*.so missing): '
                       'build it with CMake first; the Cycles cross-check needs it')


@pytest.fixture(scope='module')
def results(tmp_path_factory):
    import crosscheck
    work = str(tmp_path_factory.mktemp('crosscheck'))
    res = crosscheck.crosscheck(list(THRESHOLDS), RESOLUTION, SAMPLES, work)
    with open(os.path.join(work, 'crosscheck.json'), 'w') as f:
        json.dump(res, f, indent=1)
    print('\n' + crosscheck.markdown_table(res))
    print('cross-check images and logs: %s' % work)
    return res


@pytest.mark.parametrize('kind', list(THRESHOLDS))
def test_direct_light_matches_cycles(results, kind):
    m = results['types'][kind]['metrics']
    max_relmse, min_ssim, max_mean_dev = THRESHOLDS[kind]
    summary = '%s: relMSE %.4f (max %.3f), SSIM %.4f (min %.2f), mean ratio %.3f (+-%.2f); images in %s' % (
        kind, m['relmse'], max_relmse, m['ssim'], min_ssim, m['mean_ratio'], max_mean_dev,
        os.path.join(results['work'], 'png'))
    assert m['finite'], summary
    assert m['relmse'] <= max_relmse, summary
    assert m['ssim'] >= min_ssim, summary
    assert abs(m['mean_ratio'] - 1.0) <= max_mean_dev, summary

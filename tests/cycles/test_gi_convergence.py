"""Issue 7's convergence target against the committed Cycles references: the error falls, or
stays within 2 %, as cones, voxels or bounces increase (a convergent method), in every scene.

Expected values: the committed Cycles references (tests/cycles/references, gi_reference.py),
as in test_gi_vs_cycles.py; the 2 % is the issue's, not a margin on today's output. Series
(docs/accuracy.md "Twelfth session" has the measured table):

  cones     5 -> 9 -> 16 diffuse cones, the default settings
  bounces   3 -> 4 -> 5 at the defaults, 4 -> 5 -> 6 with the Final preset
  voxels    32 -> 64 -> 128 at the defaults and with the Final preset

Measured 2026-12-24 (2-core AMD EPYC, llvmpipe), since the rays bound for an open side are set
aside from the cones and the 16 cones are 45 degrees wide (docs/gi.md "Open sides: the rays that
leave are set aside", "Cone sets"): all 30 steps hold, the largest growth +0.5 % (the spot box's
defaults, 32 -> 64 voxels). Before, two did not: the spot box's Final 5 -> 6 bounces (+3.8 %:
the walls beside its open front took the rays bound for it, so each bounce carried more light
than Cycles') and the atrium's 9 -> 16 cones (+2.7 %). docs/accuracy.md "Fifteenth session" has
the table.
About 35 renders, 1.5 min on two cores.
"""
import pytest

import gi_vct

SCENES = list(gi_vct.gi_reference.SCENES)  # cornell_spot, cornell_area, atrium
SERIES = {
    'cones': ('default', 'diffuse_cones', (5, 9, 16)),
    'bounces-default': ('default', 'bounces', (3, 4, 5)),
    'bounces-final': ('final', 'bounces', (4, 5, 6)),
    'voxels-default': ('default', 'voxel_resolution', (32, 64, 128)),
    'voxels-final': ('final', 'voxel_resolution', (32, 64, 128)),
}
GROWTH = 1.02  # issue 7: "error falls (or stays within 2 %)"
# Steps not met yet (strict xfail, with the measured growth): none since 2026-12-24.
NOT_MET = {}


def _cases():
    for name in SCENES:
        for series in SERIES:
            marks = ()
            if (name, series) in NOT_MET:
                marks = (pytest.mark.xfail(reason='issue 7 target not met: ' + NOT_MET[(name, series)], strict=True),)
            yield pytest.param(name, series, marks=marks, id='%s-%s' % (name, series))

pytestmark = gi_vct.requires_native_and_blender()


@pytest.fixture(scope='module')
def snapshots(tmp_path_factory):
    return gi_vct.build_snapshots(SCENES, str(tmp_path_factory.mktemp('gi_convergence')))


_CACHE, _REFS = {}, {}  # relMSE per (scene, preset, change); the reference image per scene


def relmse(snapshots, name, preset, **change):
    key = (name, preset) + tuple(sorted(change.items()))
    if key not in _CACHE:
        settings = dict(gi_vct.PRESETS[preset])
        settings.update(change)
        if name not in _REFS:
            _REFS[name] = gi_vct.load_reference(name)[0]
        _CACHE[key] = gi_vct.metrics(gi_vct.Render(snapshots[name], name=name, **settings).rgb, _REFS[name])['relmse']
    return _CACHE[key]


@pytest.mark.parametrize('name,series', list(_cases()))
def test_error_falls_as_the_discretisation_is_refined(snapshots, name, series):
    preset, key, values = SERIES[series]
    errors = [relmse(snapshots, name, preset, **{key: v}) for v in values]
    steps = ['%s %s: %.5f' % (key, v, e) for v, e in zip(values, errors)]
    for coarse, fine in zip(errors, errors[1:]):
        assert fine <= GROWTH * coarse, steps

"""Issue 7's convergence target against the committed Cycles references: the error falls, or
stays within 2 %, as cones, voxels or bounces increase (a convergent method), in every scene.

Expected values: the committed Cycles references (tests/cycles/references, gi_reference.py),
as in test_gi_vs_cycles.py; the 2 % is the issue's, not a margin on today's output. Series
(docs/accuracy.md "Twelfth session" has the measured table):

  cones     5 -> 9 -> 16 diffuse cones, the default settings
  bounces   3 -> 4 -> 5 at the defaults, 4 -> 5 -> 6 with the Final preset
  voxels    32 -> 64 -> 128 at the defaults and with the Final preset

Measured 2026-12-24 (2-core AMD EPYC, llvmpipe), after the cones' rays beyond a closed side
of the scene took its surface's light, read where they meet it (docs/gi.md "Closed sides"): 28
of the 30 steps hold and two do not (NOT_MET, strict xfail: each is over 2.5 %, so a change that
mends one is told to take it off the list). docs/accuracy.md "Thirteenth session" has the table,
"Fourteenth session" the cause.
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
# Not met yet (measured 2026-12-24, thirteenth session).
NOT_MET = {
    # each VCT bounce carries 2-9 % more light than Cycles' same bounce (a cone's axis gives its
    # whole cross-section the surface it meets first: light lands near the lit floor), so 5
    # bounces reach Cycles' 8 and a 6th overshoots (docs/accuracy.md "Fourteenth session")
    ('cornell_spot', 'bounces-final'): "5 -> 6 bounces +3.8 % (the mean passes Cycles': 1.002 -> 1.011)",
    # the narrower 16 cones have more axes along edges: the same single-axis error, 3 x the 9
    # cones' at the analytic lit floor (test_furnace.py)
    ('atrium', 'cones'): '9 -> 16 cones +2.7 %',
}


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

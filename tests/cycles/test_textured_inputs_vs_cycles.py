"""Textured material inputs against Cycles (issue 11 item 3): blender_scenes/textured_inputs.py, a
slab whose roughness and metallic come from a packed texture (Separate Color; the UV layer a UV
Map node names) and an alpha-clipped card with two square holes (its mask through a Mapping
scale of 2), on a ground plane under a sun and a uniform sky; exported by the add-on and rendered
by vct_native at the reference's 160 x 90.

The reference (tests/cycles/references/textured_inputs.*) is Cycles 3.4.1 CPU, 8 bounces,
4096 spp, made by `/usr/bin/python3 tests/cycles/gi_reference.py --scenes textured_inputs
--samples 4096 --equal-time 16,64`.

Targets: the whole image as issue 11 item 1's (relMSE <= 0.05, mean luminance VCT / Cycles
within 0.9-1.1). Per region, found in the Cycles image (not VCT's): the ground seen through the
card's holes within 0.9-1.1 of Cycles (lit diffuse ground: where alpha is ignored it is the dark
red card, ~0.1); the slab's rough dielectric half within 0.9-1.1; the slab's metal half and the
card's sky-lit face within 0.7-1.3 (the renderer's own error on those materials, textured or not:
its Phong lobe for a roughness-0.35 GGX metal under a sun is 0.74 of Cycles, its sky light on the
card's shaded face 0.85; ignoring the metallic texture renders that half as the bright dielectric,
2.2 times Cycles).
"""
import os
import sys

import numpy as np
import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import gi_vct  # noqa: E402

NAME = 'textured_inputs'
MAX_RELMSE, MEAN_RANGE = 0.05, (0.9, 1.1)
REGION_RANGES = {'hole': (0.9, 1.1), 'dielectric': (0.9, 1.1), 'metal': (0.7, 1.3), 'card': (0.7, 1.3)}

pytestmark = gi_vct.requires_native_and_blender()


@pytest.fixture(scope='module')
def snapshot(tmp_path_factory):
    return gi_vct.build_snapshot(NAME, str(tmp_path_factory.mktemp('textured_vs_cycles')))


def regions(ref):
    """Pixel masks of the scene's parts, from the Cycles image's colours: the card (red), the
    ground seen through its holes (grey inside the card's box), the slab's halves (orange, below
    the card; split at the slab's middle column, a 3-pixel band left out)."""
    r, g, b = ref[..., 0], ref[..., 1], ref[..., 2]
    card = (r > 2.5 * g) & (r > 0.03)
    rows, cols = np.nonzero(card)
    box = np.zeros_like(card)
    box[rows.min() + 2:rows.max() - 1, cols.min() + 2:cols.max() - 1] = True
    hole = box & ~card & (np.abs(r - b) < 0.1 * r)
    rr = np.arange(ref.shape[0])[:, None]
    cc = np.arange(ref.shape[1])[None, :]
    slab = (r > 1.3 * b) & (g > 1.1 * b) & (rr < rows.min() - 1)
    s_cols = np.nonzero(slab)[1]
    mid = (s_cols.min() + s_cols.max()) // 2
    return {'card': card, 'hole': hole, 'metal': slab & (cc < mid - 3), 'dielectric': slab & (cc > mid + 3)}


def test_reference_is_committed_and_current():
    ref, _info = gi_vct.check_reference(NAME)
    masks = regions(ref)
    assert all(m.sum() >= 100 for m in masks.values()), {k: int(m.sum()) for k, m in masks.items()}


def test_textured_inputs_meet_the_target(snapshot):
    ref, _info = gi_vct.load_reference(NAME)
    r = gi_vct.Render(snapshot, name=NAME)
    m = gi_vct.metrics(r.rgb, ref)
    ratios = {k: float(r.rgb[mask].mean() / ref[mask].mean()) for k, mask in regions(ref).items()}
    summary = 'relMSE %.4f (max %.2f), SSIM %.4f, mean VCT/Cycles %.3f (%.1f-%.1f); regions %s' % (
        m['relmse'], MAX_RELMSE, m['ssim'], m['mean_ratio'], MEAN_RANGE[0], MEAN_RANGE[1],
        ', '.join('%s %.3f' % kv for kv in sorted(ratios.items())))
    print('\n' + summary)
    assert m['finite'], summary
    assert m['relmse'] <= MAX_RELMSE, summary
    assert MEAN_RANGE[0] <= m['mean_ratio'] <= MEAN_RANGE[1], summary
    for name, (lo, hi) in REGION_RANGES.items():
        assert lo <= ratios[name] <= hi, summary


def test_nothing_is_reported_as_unsupported(snapshot):
    log = os.path.join(os.path.dirname(snapshot), 'snapshot_%s.log' % NAME)
    with open(log) as f:
        text = f.read()
    assert '"issues": []' in text, text[-2000:]

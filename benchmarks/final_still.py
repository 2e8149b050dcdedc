#!/usr/bin/env python3
"""Time of a still with a preset at a production size (issue 7: the Final preset renders the atrium
at 1280 x 720 within 10 s on the 2-core llvmpipe machine).

    /usr/bin/python3 benchmarks/final_still.py [--scene atrium] [--size 1280x720] [--preset final]
        [--repeat 3]

Cold renders (the snapshot is loaded afresh: upload, voxelization, bounces, shadows, gather), as
F12 on a changed scene costs; prints the median wall time of the render() call and the GPU time
per pass (GL_TIMESTAMP; on llvmpipe the GPU is the CPU).
"""
import argparse
import os
import statistics
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), 'tests', 'cycles'))
import gi_vct  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--scene', default='atrium')
    p.add_argument('--size', default='1280x720')
    p.add_argument('--preset', default='final')
    p.add_argument('--repeat', type=int, default=3)
    a = p.parse_args(argv)
    w, h = (int(v) for v in a.size.split('x'))
    work = tempfile.mkdtemp(prefix='vct_final_still_')
    snap = gi_vct.build_snapshot(a.scene, work, w, h)
    gi_vct.Render(snap, width=w, height=h, **gi_vct.PRESETS[a.preset])  # warm-up: shader variants
    runs = [gi_vct.Render(snap, width=w, height=h, **gi_vct.PRESETS[a.preset]) for _ in range(a.repeat)]
    print('%s %dx%d preset %s (%s), %s: wall %.2f s (median of %d cold renders: %s)' % (
        a.scene, w, h, a.preset, gi_vct.PRESETS[a.preset], gi_vct.renderer().info().get('renderer'),
        statistics.median(r.wall_ms for r in runs) / 1000.0, a.repeat,
        ', '.join('%.2f' % (r.wall_ms / 1000.0) for r in runs)))
    last = runs[-1].stats['timings_ms']
    print('GPU ms per pass (last run): ' + ', '.join('%s %.0f' % kv for kv in sorted(last.items())))
    return 0


if __name__ == '__main__':
    sys.exit(main())

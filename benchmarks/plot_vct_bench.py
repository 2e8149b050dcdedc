#!/usr/bin/env python3
"""Tables and scaling plots from a device run of benchmarks/device_bench.sh (docs/performance.md).

    /usr/bin/python3 benchmarks/plot_vct_bench.py benchmarks/results/vct_bench_h200_2026-12-15.txt \
        [--plot docs/img/vct_bench_scaling.png]

Reads the '=== NAME ARGS' blocks (vct_bench's JSON each) and prints, per run, the GPU medians.
"""
import argparse
import json
import re


def parse(path):
    runs = {}
    for block in re.split(r'^=== ', open(path).read(), flags=re.M)[1:]:
        head, rest = block.split('\n', 1)
        try:
            runs[head.split()[0]] = json.loads(rest[:rest.rfind('}') + 1])
        except ValueError:
            pass  # a run that failed: no JSON
    return runs


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('results')
    p.add_argument('--plot', default=None)
    a = p.parse_args(argv)
    runs = parse(a.results)
    for name, d in runs.items():
        g = d['gpu_median_ms']
        print('%-28s %-12s vtris %6d  wall %7.2f ms  %s' % (name, 'x'.join(map(str, d['voxel_dims'])),
              d.get('voxel_triangles', 0), d['steady_frame_median_ms'],
              ', '.join('%s %.3f' % kv for kv in sorted(g.items()))))
    if not a.plot:
        return
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4))
    grids = [(int(n.split('_')[1]), runs[n]) for n in runs if n.startswith('grid_')]
    grids.sort()
    for key, label in (('voxelize', 'voxelize (LOD mesh, hardware CR)'), ('voxel_bounce', 'bounce passes (2)'),
                       ('deferred', 'deferred (direct + gather)')):
        ax1.plot([g for g, _ in grids], [d['gpu_median_ms'].get(key, 0.0) for _, d in grids], 'o-', label=label)
    ax1.set_xscale('log', base=2)
    ax1.set_yscale('log')
    ax1.set_xlabel('voxels on the longest axis (atrium, 1280x720, CHDR, 3 bounces)')
    ax1.set_ylabel('GPU ms (median)')
    ax1.legend()
    ax1.grid(True, which='both', alpha=0.3)
    pix = [(runs[n]['width'] * runs[n]['height'], n.split('_')[1], runs[n]) for n in runs if n.startswith('pixels_')]
    pix.sort()
    ax2.plot([p[0] / 1e6 for p in pix], [p[2]['gpu_median_ms']['deferred'] for p in pix], 'o-', label='deferred GPU')
    ax2.plot([p[0] / 1e6 for p in pix], [p[2]['steady_frame_median_ms'] for p in pix], 's--',
             label='frame wall (incl. float read-back)')
    for mp, label, _ in pix:
        ax2.annotate(label, (mp / 1e6, _['gpu_median_ms']['deferred']), fontsize=7)
    ax2.set_xscale('log')
    ax2.set_yscale('log')
    ax2.set_xlabel('megapixels (128 grid, voxels reused)')
    ax2.set_ylabel('ms')
    ax2.legend()
    ax2.grid(True, which='both', alpha=0.3)
    gpu = runs[next(iter(runs))]['renderer']
    fig.suptitle('vct_bench scaling, %s' % gpu)
    fig.tight_layout()
    fig.savefig(a.plot, dpi=110)
    print('wrote', a.plot)


if __name__ == '__main__':
    main()

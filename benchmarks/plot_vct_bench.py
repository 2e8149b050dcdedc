#!/usr/bin/env python3
"""Tables and scaling plots from a device run of benchmarks/device_bench.sh (docs/performance.md).

    /usr/bin/python3 benchmarks/plot_vct_bench.py benchmarks/results/vct_bench_h200_2026-12-15.txt \
        [--plot docs/img/vct_bench_scaling.png] [--triangles-plot docs/img/...png] [--thesis-table]

Reads the '=== NAME ARGS' blocks (vct_bench's JSON each) and prints, per run, the GPU medians;
for an `ab` run (device_bench.sh ab) the before/after table of the voxelization, for a
`triangles` run the triangle-scaling table (and with --triangles-plot its plot).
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


# Spec Tables 7.6 / 7.8 / 7.10 (RTX 2080 Super, Direct3D 11.3, driver 497.09; 1280x720, 128x64x64,
# Table 7.4's settings; voxelization frames at 1 bounce): (LDR, CHDR, HDR) per row, in ms. "fix"
# is the format fix plus the opacity fix; "bounce" one bounce pass.
THESIS = {
    'off': {'voxelize': (0.41, 0.40, 8.21), 'fix': (0.06, 0.10, 0.11), 'bounce': (2.66, 5.81, 5.68),
            'mips': (0.06, 0.11, 0.11), 'geometry': (0.22, 0.22, 0.20), 'deferred': (2.36, 2.57, 2.56),
            'vox_frame': (3.93, 4.21, 11.72), 'bounce_frame': (6.17, 9.26, 9.13)},
    'software': {'voxelize': (0.88, 0.63, 13.13), 'fix': (0.06, 0.10, 0.11), 'bounce': (3.33, 7.39, 7.30),
                 'mips': (0.06, 0.11, 0.11), 'geometry': (0.22, 0.22, 0.19), 'deferred': (2.09, 2.28, 2.27),
                 'vox_frame': (4.14, 4.15, 16.35), 'bounce_frame': (6.56, 10.55, 10.42)},
    'hardware': {'voxelize': (0.81, 0.58, 13.26), 'fix': (0.06, 0.10, 0.11), 'bounce': (3.35, 7.35, 7.23),
                 'mips': (0.06, 0.11, 0.11), 'geometry': (0.22, 0.22, 0.20), 'deferred': (2.11, 2.29, 2.27),
                 'vox_frame': (4.06, 4.09, 16.49), 'bounce_frame': (6.59, 10.50, 10.41)},
}
THESIS_GI_OFF_DEFERRED = 0.46
MODES = ('ldr', 'chdr', 'hdr')
RASTER_TITLES = {'off': 'no conservative rasterization (Table 7.6)',
                 'software': 'software conservative rasterization (Table 7.8)',
                 'hardware': 'hardware conservative rasterization (Table 7.10)'}


def preamble(path):
    """The '# date ...; gpu ...' line device_bench.sh writes before the runs ('' if none)."""
    for line in open(path):
        if line.startswith('=== '):
            break
        if line.startswith('# date'):
            return line[2:].strip()
    return ''


def thesis_table(runs, head=''):
    """The side-by-side table of issue 9 item 1 from a default device_bench.sh run, laid out as the
    thesis' Tables 7.6 / 7.8 / 7.10 with its numbers beside ours (markdown). Ours: GPU medians of
    32 frames; the voxelization frame is measured (vox1_*: 1 bounce as the thesis, voxelized and
    the G-buffer drawn every frame, lights still so shadow maps reused); the bounce frame is
    composed from the measured passes: one bounce pass (half of thesis_*'s two) + mips + the
    G-buffer + the deferred pass."""
    def cell(x):
        return '%.2f' % x if x is not None else 'n/a'
    any_run = next(iter(runs.values()))
    print('\n%s; %s, OpenGL %s; atrium %d triangles (voxelized: its LOD mesh, %d)\n' % (
        head or 'date unknown', any_run['renderer'], any_run['version'], any_run['triangles'],
        any_run.get('voxel_triangles', 0)))
    print('| ms | ' + ' | '.join('%s ours | %s thesis' % (m.upper(), m.upper()) for m in MODES) + ' |')
    print('| --- |' + ' ---: |' * 6)
    for raster in ('off', 'software', 'hardware'):
        th = THESIS[raster]
        v1 = [runs.get('vox1_%s_%s' % (m, raster)) for m in MODES]
        v3 = [runs.get('thesis_%s_%s' % (m, raster)) for m in MODES]
        if not all(v1) or not all(v3):
            continue
        g1 = [d['gpu_median_ms'] for d in v1]
        g3 = [d['gpu_median_ms'] for d in v3]
        bounce = [0.5 * g['voxel_bounce'] for g in g3]
        rows = [
            ('voxelization (1 bounce)', [g['voxelize'] for g in g1], th['voxelize']),
            ('voxelization, 3 bounces (normals, albedo too)', [g['voxelize'] for g in g3], None),
            ('fix-up (format + opacity)', [g['voxel_fixup'] for g in g1], th['fix']),
            ('one bounce pass', bounce, th['bounce']),
            ('mips (pre-filtering)', [g['voxel_mips'] for g in g1], th['mips']),
            ('geometry (G-buffer, %d triangles)' % any_run['triangles'], [g['geometry'] for g in g1], th['geometry']),
            ('deferred (direct + full-rate gather)', [g['deferred'] for g in g1], th['deferred']),
            ('**full frame, voxelization** (target 1.0 / 1.0 / 2.0)', [d['gpu_frame_median_ms'] for d in v1],
             th['vox_frame']),
            ('**full frame, bounce** (target 1.5 / 2.5 / 2.5)',
             [b + g['voxel_mips'] + g['geometry'] + g['deferred'] for b, g in zip(bounce, g1)], th['bounce_frame']),
        ]
        print('| *%s* |' % RASTER_TITLES[raster] + ' |' * 6)
        for title, ours, theirs in rows:
            theirs = theirs or (None,) * 3
            print('| %s | ' % title + ' | '.join('%s | %s' % (cell(o), cell(t)) for o, t in zip(ours, theirs)) + ' |')

        def still(d, g, b):
            """vox. frame / bounce frame with the camera still: the G-buffer reused, as the renderer
            does (the thesis redrew it every frame)."""
            return '%.2f / %.2f' % (d['gpu_frame_median_ms'] - g['geometry'], b + g['voxel_mips'] + g['deferred'])
        print('| camera still (G-buffer reused): vox. frame / bounce frame | ' + ' | '.join(
            '%s | ' % still(d, g, b) for d, g, b in zip(v1, g1, bounce)) + ' |')
        sub = [runs.get('vox1_%s_%s_sub2' % (m, raster)) for m in MODES]
        if all(sub):
            gs = [d['gpu_median_ms'] for d in sub]
            print('| gather sub-sampled 2 x 2: deferred / vox. frame / bounce frame | ' + ' | '.join(
                '%.2f / %.2f / **%.2f** | ' % (g['deferred'], d['gpu_frame_median_ms'],
                                               b + g['voxel_mips'] + g['geometry'] + g['deferred'])
                for g, d, b in zip(gs, sub, bounce)) + ' |')
            print('| sub-sampled, camera still: vox. frame / bounce frame | ' + ' | '.join(
                '%s | ' % still(d, g, b) for d, g, b in zip(sub, gs, bounce)) + ' |')
    off = runs.get('thesis_gi_off')
    if off:
        print('| GI off: deferred | %.2f | %.2f |' % (off['gpu_median_ms']['deferred'], THESIS_GI_OFF_DEFERRED)
              + ' |' * 4)


def vox_frame(g):
    """The voxelization frame of docs/performance.md's tables: voxelize + fix-up + mips + deferred
    (+ shadow and geometry when they were redrawn)."""
    return sum(g.get(k, 0.0) for k in ('voxelize', 'voxel_fixup', 'voxel_mips', 'deferred', 'shadow', 'geometry'))


def ab_table(runs):
    """ab_MODE_RASTER_{base,new}_REP -> per mode and raster the mean of the repeats' medians."""
    rows = {}
    for name, d in runs.items():
        m = re.match(r'ab_(\w+?)_(\w+?)_(base|new)_(\d+)$', name)
        if m:
            rows.setdefault((m.group(1), m.group(2)), {}).setdefault(m.group(3), []).append(d['gpu_median_ms'])
    if not rows:
        return
    print('\n%-6s %-9s %21s %21s %21s' % ('mode', 'raster', 'voxelize base/new', 'fix-up base/new',
                                          'vox. frame base/new'))
    mean = lambda xs: sum(xs) / len(xs)
    for (mode, raster), r in sorted(rows.items()):
        if 'base' not in r or 'new' not in r:
            continue
        cells = []
        for f in (lambda g: g.get('voxelize', 0.0), lambda g: g.get('voxel_fixup', 0.0), vox_frame):
            b, n = mean([f(g) for g in r['base']]), mean([f(g) for g in r['new']])
            cells.append('%6.2f / %5.2f %5.0f%%' % (b, n, 100.0 * (n - b) / b if b else 0.0))
        print('%-6s %-9s %21s %21s %21s' % (mode, raster, *cells))


def triangle_runs(runs):
    """tri_T_lodL runs -> sorted [(drawn triangles, lod error, run)]."""
    out = []
    for name, d in runs.items():
        m = re.match(r'tri_(\d+)_lod([\d.]+)$', name)
        if m:
            out.append((d['triangles'], float(m.group(2)), d))
    return sorted(out, key=lambda t: (t[1], t[0]))


def plot_triangles(runs, path):
    tri = triangle_runs(runs)
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    lod = [t for t in tri if t[1] > 0]
    full = [t for t in tri if t[1] == 0]
    series = [(full, 'voxelize', 'voxelize, full mesh', 'o-'),
              (lod, 'voxelize', 'voxelize, LOD mesh (1/4 voxel)', 'o--'),
              (lod, 'shadow', 'shadow maps (4 frusta, full mesh)', 's-'),
              (lod, 'geometry', 'G-buffer (full mesh)', '^-')]
    for rows, key, label, style in series:
        ax.plot([t[0] / 1e3 for t in rows], [t[2]['gpu_median_ms'].get(key, 0.0) for t in rows], style, label=label)
    for t in lod:
        ax.annotate('%dK' % round(t[2]['voxel_triangles'] / 1e3), (t[0] / 1e3, t[2]['gpu_median_ms']['voxelize']),
                    fontsize=7, textcoords='offset points', xytext=(2, -10))
    ax.set_xscale('log')
    ax.set_yscale('log')
    ax.set_xlabel('triangles drawn (thousands; LOD mesh size annotated)')
    ax.set_ylabel('GPU ms (median of 15 frames)')
    ax.grid(True, which='both', alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title('atrium, 1280x720, 128 grid, CHDR, hardware CR, %s' % tri[0][2]['renderer'], fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    print('wrote', path)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('results')
    p.add_argument('--plot', default=None)
    p.add_argument('--triangles-plot', default=None)
    p.add_argument('--thesis-table', action='store_true',
                   help="print the side-by-side table with the thesis' Tables 7.6 / 7.8 / 7.10 (markdown)")
    a = p.parse_args(argv)
    runs = parse(a.results)
    for name, d in runs.items():
        g = d['gpu_median_ms']
        print('%-28s %-12s vtris %6d  wall %7.2f ms  %s' % (name, 'x'.join(map(str, d['voxel_dims'])),
              d.get('voxel_triangles', 0), d['steady_frame_median_ms'],
              ', '.join('%s %.3f' % kv for kv in sorted(g.items()))))
    ab_table(runs)
    if a.thesis_table:
        thesis_table(runs, preamble(a.results))
    tri = triangle_runs(runs)
    if tri:
        print('\n%10s %6s %8s %9s %8s %9s %9s' % ('triangles', 'lod', 'vox_tris', 'voxelize', 'shadow',
                                              'geometry', 'frame'))
        for t, lod, d in tri:
            g = d['gpu_median_ms']
            print('%10d %6g %8d %9.3f %8.3f %9.3f %9.3f' % (t, lod, d['voxel_triangles'], g.get('voxelize', 0),
                  g.get('shadow', 0), g.get('geometry', 0), d['gpu_frame_median_ms']))
    if a.triangles_plot and tri:
        plot_triangles(runs, a.triangles_plot)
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

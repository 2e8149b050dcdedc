#!/usr/bin/env python3
"""Speed vs accuracy of VCT's GI settings, measured against the Cycles full-GI references.

    /usr/bin/python3 benchmarks/gi_tradeoff.py [--scenes cornell_spot,cornell_area,atrium]
        [--repeat 3] [--work DIR] [--json OUT.json] [--update-doc] [--plot docs/img]

Plain Python (numpy, scikit-image, build/python/vct_native*.so); Blender is only run to build
each scene and export its snapshot (tests/cycles/gi_vct.py).  For every configuration of
CONFIGS (overrides of vct_native.Settings on top of the exported defaults) and scene:

  * --repeat cold renders (the snapshot is loaded afresh each time, so upload, voxelization,
    mips, bounces, shadow maps and the final gather all run, as for F12 on a changed scene);
    times are the median: GPU ms = sum of stats['timings_ms'] (GL_TIMESTAMP pairs per pass;
    on llvmpipe the "GPU" is the CPU), split into voxel passes (voxelize + fix-up + mips +
    bounces) and the rest (shadow + geometry + deferred); wall ms = the render() call;
  * voxel memory = the voxel_* entries of stats['memory_bytes'];
  * relMSE (eps 0.01), SSIM (compressed luminance) and mean luminance ratio against
    tests/cycles/references/SCENE.npy (Cycles CPU, full GI, gi_reference.py).

--update-doc rewrites the part of docs/accuracy.md between the tradeoff markers (tables only;
the reading and presets around them are written by hand from these numbers).
"""
import argparse
import datetime
import json
import os
import statistics
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
sys.path.insert(0, os.path.join(ROOT, 'tests', 'cycles'))
import gi_vct  # noqa: E402

DOC = os.path.join(ROOT, 'docs', 'accuracy.md')
BEGIN, END = '<!-- tradeoff:begin -->', '<!-- tradeoff:end -->'

# (label, overrides).  Defaults (the add-on's): voxel_resolution 64, diffuse_cones 9, bounces 3,
# chdr, step_scale 0.5, mip_bias 0.  One setting at a time first, then combinations, then the
# presets of addon/preset_table.py.
CONFIGS = [
    ('direct only (gi off)', {'gi': False}),
    ('default (64, 9 cones, 3 bounces, chdr)', {}),
    ('res 16', {'voxel_resolution': 16}),
    ('res 32', {'voxel_resolution': 32}),
    ('res 128', {'voxel_resolution': 128}),
    ('cones 1', {'diffuse_cones': 1}),
    ('cones 5', {'diffuse_cones': 5}),
    ('cones 16', {'diffuse_cones': 16}),
    ('ldr', {'emittance_mode': 'ldr'}),
    ('hdr', {'emittance_mode': 'hdr'}),
    ('bounces 1', {'bounces': 1}),
    ('bounces 2', {'bounces': 2}),
    ('bounces 4', {'bounces': 4}),
    ('bounces 5', {'bounces': 5}),
    ('step 1.0', {'step_scale': 1.0}),
    ('step 0.25', {'step_scale': 0.25}),
    ('mip bias -1', {'mip_bias': -1.0}),
    ('mip bias +1', {'mip_bias': 1.0}),
    ('gi subsample 2', {'gi_subsample': 2}),
    ('gi subsample 4', {'gi_subsample': 4}),
    ('raster off', {'raster_mode': 'off'}),
    ('res 32, cones 5, bounces 1, subsample 2', {'voxel_resolution': 32, 'diffuse_cones': 5,
                                                 'bounces': 1, 'gi_subsample': 2}),
    ('res 32, cones 9', {'voxel_resolution': 32}),
    ('cones 5, subsample 2', {'diffuse_cones': 5, 'gi_subsample': 2}),
    ('cones 16, bounces 2', {'diffuse_cones': 16, 'bounces': 2}),
    ('cones 5, bounces 2', {'diffuse_cones': 5, 'bounces': 2}),
    # the Final preset's family (16 cones, HDR) by bounces, and 9 cones with many bounces
    ('cones 16, bounces 3, hdr', {'diffuse_cones': 16, 'bounces': 3, 'emittance_mode': 'hdr'}),
    ('cones 16, bounces 4, hdr', {'diffuse_cones': 16, 'bounces': 4, 'emittance_mode': 'hdr'}),
    ('cones 16, bounces 5, hdr', {'diffuse_cones': 16, 'bounces': 5, 'emittance_mode': 'hdr'}),
    ('cones 16, bounces 6, hdr', {'diffuse_cones': 16, 'bounces': 6, 'emittance_mode': 'hdr'}),
    ('cones 9, bounces 5, hdr', {'bounces': 5, 'emittance_mode': 'hdr'}),
    ('cones 9, bounces 5, hdr, step 1.0', {'bounces': 5, 'emittance_mode': 'hdr', 'step_scale': 1.0}),
    ('cones 5, bounces 3, step 1.0', {'diffuse_cones': 5, 'bounces': 3, 'step_scale': 1.0}),
    ('res 32, cones 5, bounces 3, subsample 2', {'voxel_resolution': 32, 'diffuse_cones': 5, 'bounces': 3,
                                                 'gi_subsample': 2}),
] + [('preset %s' % k, v) for k, v in gi_vct.PRESETS.items() if k not in ('default', 'direct_only')] + [
    # the interactive presets at their 2 bounces before CHDR kept the mean (2026-12-20)
    ('preset %s, bounces 2' % k, dict(gi_vct.PRESETS[k], bounces=2)) for k in ('draft', 'preview')]

SCENE_NAMES = ('cornell_spot', 'cornell_area', 'atrium')


def measure(snapshot, name, overrides, repeat):
    runs = [gi_vct.Render(snapshot, name=name, **overrides) for _ in range(repeat)]
    last = runs[-1]
    passes = {}
    for k in last.stats['timings_ms']:
        passes[k] = round(statistics.median(r.stats['timings_ms'].get(k, 0.0) for r in runs), 2)
    voxel_ms = statistics.median(sum(v for k, v in r.stats['timings_ms'].items() if k.startswith('voxel'))
                                 for r in runs)
    return last, {
        'gpu_ms': round(statistics.median(r.gpu_ms for r in runs), 1),
        'gpu_voxel_ms': round(voxel_ms, 1),
        'wall_ms': round(statistics.median(r.wall_ms for r in runs), 1),
        'wall_ms_all': [round(r.wall_ms, 1) for r in runs],
        'passes_ms': passes,
        'voxel_bytes': last.voxel_bytes,
        'voxel_dims': last.stats.get('voxel_dims'),
        'bounces_done': last.stats.get('bounces_done'),
        'warnings': last.stats.get('warnings'),
    }


def sweep(scenes, repeat, work, configs=CONFIGS, log=print):
    snaps = gi_vct.build_snapshots(scenes, work)
    out = {'date': datetime.date.today().isoformat(), 'machine': gi_reference_machine(),
           'device': gi_vct.renderer().info().get('renderer'), 'repeat': repeat,
           'git': gi_vct.gi_reference._git_head(), 'git_dirty_renderer': _renderer_dirty(),
           'native_module': _native_stamp(), 'scenes': {}}
    for name in scenes:
        ref, info = gi_vct.load_reference(name)
        rows = []
        gi_vct.Render(snaps[name], name=name)  # warm-up (shader variants, driver caches)
        for label, overrides in configs:
            last, row = measure(snaps[name], name, overrides, repeat)
            m = gi_vct.metrics(last.rgb, ref)
            row.update({'label': label, 'settings': overrides,
                        'relmse': round(m['relmse'], 5), 'ssim': round(m['ssim'], 4),
                        'mean_ratio': round(m['mean_ratio'], 4)})
            rows.append(row)
            log('%-14s %-38s gpu %8.1f ms (voxel %7.1f) wall %8.1f ms  vox %6.1f MB  relMSE %.4f  '
                'SSIM %.4f  mean %.3f' % (name, label, row['gpu_ms'], row['gpu_voxel_ms'],
                                          row['wall_ms'], row['voxel_bytes'] / 2 ** 20,
                                          row['relmse'], row['ssim'], row['mean_ratio']))
        out['scenes'][name] = {'width': gi_vct.SCENES[name][0], 'height': gi_vct.SCENES[name][1],
                               'reference': {k: info.get(k) for k in (
                                   'samples', 'bounces', 'render_s', 'noise_relmse', 'blender',
                                   'date', 'machine', 'equal_time', 'mean_luminance')},
                               'configs': rows}
    return out


def _renderer_dirty():
    import subprocess
    try:
        out = subprocess.run(['git', '-C', ROOT, 'status', '--porcelain', '--', 'native', 'shaders'],
                             text=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout
    except OSError:
        return None
    return bool(out.strip())


def _native_stamp():
    import glob
    import time
    so = glob.glob(os.path.join(gi_vct.NATIVE_DIR, 'vct_native*.so'))
    return time.strftime('%Y-%m-%d %H:%M', time.gmtime(os.path.getmtime(so[0]))) + ' UTC' if so else None


def gi_reference_machine():
    return '%s, %d cores' % (gi_vct.gi_reference._cpu_name(), os.cpu_count() or 0)


def equal_time_row(ref, wall_ms):
    """The Cycles equal-time render whose render time is closest to wall_ms."""
    et = ref.get('equal_time') or []
    if not et:
        return None
    return min(et, key=lambda e: abs(e['render_s'] * 1000.0 - wall_ms))


def markdown(results):
    lines = ['Measured %s on %s, %s; %d cold renders per row, median times. '
             'Renderer at git %s%s (build/python/vct_native*.so of %s).' % (
                 results['date'], results['machine'], results['device'], results['repeat'],
                 results.get('git') or '?',
                 ' + uncommitted changes in native/ or shaders/' if results.get('git_dirty_renderer') else '',
                 results.get('native_module') or '?'), '']
    for name, s in results['scenes'].items():
        ref = s['reference']
        lines += ['### %s, %d x %d' % (name, s['width'], s['height']), '',
                  'Reference: Cycles %d spp, %d bounces, %.0f s (noise relMSE %.1e).' % (
                      ref['samples'], ref['bounces']['max'], ref['render_s'], ref['noise_relmse']), '',
                  '| settings | GPU ms (voxel) | wall ms | voxel MB | relMSE | SSIM | mean / Cycles |',
                  '| --- | ---: | ---: | ---: | ---: | ---: | ---: |']
        for r in s['configs']:
            lines.append('| %s | %.0f (%.0f) | %.0f | %.1f | %.4f | %.4f | %.3f |' % (
                r['label'], r['gpu_ms'], r['gpu_voxel_ms'], r['wall_ms'], r['voxel_bytes'] / 2 ** 20,
                r['relmse'], r['ssim'], r['mean_ratio']))
        lines += ['', 'Cycles (same machine, full GI, no denoiser; render call only, Blender start-up '
                  'excluded):', '',
                  '| Cycles spp | render ms | relMSE | SSIM | mean / reference |',
                  '| ---: | ---: | ---: | ---: | ---: |']
        for e in ref.get('equal_time') or []:
            lines.append('| %d | %.0f | %.4f | %.4f | %.3f |' % (
                e['samples'], 1000 * e['render_s'], e['relmse'], e['ssim'], e['mean_ratio']))
        lines.append('| %d (the reference) | %.0f | (noise %.1e) | | 1 |' % (
            ref['samples'], 1000 * ref['render_s'], ref['noise_relmse']))
        lines.append('')
    lines += ['What to pick for which budget (the most accurate setting measured within it):', '',
              budget_table(results), '']
    return '\n'.join(lines)


def pareto(rows, time_key='wall_ms'):
    """The rows no other row beats on both time and relMSE, fastest first."""
    front = []
    for r in sorted(rows, key=lambda r: (r[time_key], r['relmse'])):
        if not front or r['relmse'] < front[-1]['relmse']:
            front.append(r)
    return front


def plot(results, out_dir):
    """docs/img/tradeoff_SCENE.png: relMSE against wall time, every VCT setting, the Pareto front,
    Cycles by samples (same machine); returns the paths written."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    for name, s in results['scenes'].items():
        rows = [r for r in s['configs'] if r['settings'].get('gi', True)]
        front = pareto(rows)
        fig, ax = plt.subplots(figsize=(7.5, 5.0))
        ax.scatter([r['wall_ms'] for r in rows], [r['relmse'] for r in rows], s=14, color='0.55',
                   label='VCT settings')
        for r in rows:
            if r['label'].startswith('preset') or r['label'].startswith('default'):
                ax.annotate(r['label'].replace('preset ', '').split(' (')[0], (r['wall_ms'], r['relmse']),
                            textcoords='offset points', xytext=(4, 3), fontsize=7)
        ax.plot([r['wall_ms'] for r in front], [r['relmse'] for r in front], '-o', color='tab:blue',
                ms=4, label='VCT Pareto front')
        direct = [r for r in s['configs'] if not r['settings'].get('gi', True)]
        if direct:
            ax.axhline(direct[0]['relmse'], color='tab:red', ls=':', lw=1, label='VCT direct light only')
        et = s['reference'].get('equal_time') or []
        if et:
            ax.plot([1000 * e['render_s'] for e in et], [e['relmse'] for e in et], '-s', color='tab:orange',
                    ms=4, label='Cycles by samples (%s-%s spp, %s)' % (et[0]['samples'], et[-1]['samples'],
                                                                       s['reference'].get('machine') or '?'))
        ax.set_xscale('log')
        ax.set_yscale('log')
        same = s['reference'].get('machine') == results.get('machine')
        ax.set_xlabel('time of one cold render, ms (VCT: llvmpipe on %s%s)' % (
            results.get('machine') or '?', '; Cycles CPU, same machine' if same else
            '; Cycles: the machine in the legend'), fontsize=8)
        ax.set_ylabel('relMSE against Cycles %d spp' % s['reference']['samples'])
        ax.set_title('%s, %d x %d, %s' % (name, s['width'], s['height'], results['date']))
        ax.grid(True, which='both', lw=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = os.path.join(out_dir, 'tradeoff_%s.png' % name)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths


def budget_table(results, budgets_ms=(250, 1000, 4000, 16000)):
    """Markdown: per time budget and scene, the most accurate VCT setting measured within it."""
    lines = ['| budget (cold render, llvmpipe) | ' + ' | '.join(results['scenes']) + ' |',
             '| --- |' + ' --- |' * len(results['scenes'])]
    for b in budgets_ms:
        cells = []
        for s in results['scenes'].values():
            ok = [r for r in s['configs'] if r['settings'].get('gi', True) and r['wall_ms'] <= b]
            best = min(ok, key=lambda r: r['relmse']) if ok else None
            cells.append('%s: relMSE %.3f, %.0f ms' % (best['label'], best['relmse'], best['wall_ms'])
                         if best else '—')
        lines.append('| ≤ %g s | %s |' % (b / 1000.0, ' | '.join(cells)))
    return '\n'.join(lines)


def update_doc(results):
    text = open(DOC).read() if os.path.exists(DOC) else '# Accuracy\n'
    block = BEGIN + '\n' + markdown(results) + '\n' + END
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text += '\n' + block + '\n'
    with open(DOC, 'w') as f:
        f.write(text)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--scenes', default=','.join(SCENE_NAMES))
    p.add_argument('--repeat', type=int, default=3)
    p.add_argument('--work', default=None)
    p.add_argument('--json', default=None)
    p.add_argument('--only', default=None, help='comma-separated config labels (substring match)')
    p.add_argument('--update-doc', action='store_true')
    p.add_argument('--plot', default=None, help='folder for tradeoff_SCENE.png (docs/img)')
    p.add_argument('--from-json', default=None, help='no rendering: write the tables of a saved --json')
    a = p.parse_args(argv)
    if a.from_json:
        with open(a.from_json) as f:
            res = json.load(f)
        print(markdown(res))
        if a.update_doc:
            update_doc(res)
        if a.plot:
            print('\n'.join(plot(res, a.plot)))
        return 0
    if not gi_vct.native_built():
        raise SystemExit('build/python/vct_native*.so missing: cmake --build build')
    work = a.work or tempfile.mkdtemp(prefix='vct_gi_tradeoff_')
    configs = CONFIGS
    if a.only:
        keys = a.only.split(',')
        configs = [c for c in CONFIGS if any(k in c[0] for k in keys)]
    res = sweep([s for s in a.scenes.split(',') if s], a.repeat, work, configs)
    s = json.dumps(res, indent=1)
    if a.json:
        with open(a.json, 'w') as f:
            f.write(s + '\n')
    print(markdown(res))
    if a.update_doc:
        update_doc(res)
    if a.plot:
        print('\n'.join(plot(res, a.plot)))
    return 0


if __name__ == '__main__':
    sys.exit(main())

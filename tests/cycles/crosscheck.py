#!/usr/bin/env python3
"""Cycles cross-check of VCT's direct light, one Cornell box per Blender light type.

    python3 tests/cycles/crosscheck.py [--resolution 128x128] [--samples 512]
        [--types spot,area,point,sun,spot170] [--work DIR] [--json OUT.json] [--update-doc]
        [--cycles-only]

For each type: builds blender_scenes/cornell_TYPE.py, renders it with Cycles (CPU, direct light
only, render_cycles.py) and with VCT (`bin/vct-blender -b FILE -E VCT --python vct_prepare.py
-o ... -F OPEN_EXR -f 1`, scene.vct.debug_view = 'DIRECT'), compares them (compare.py: relMSE
with eps 0.01, SSIM of the luminance, mean brightness) and prints a JSON summary.
--update-doc rewrites the table between the crosscheck markers of docs/cycles-comparison.md.
"""
import argparse
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import compare  # noqa: E402

TYPES = ('spot', 'area', 'point', 'sun')
DOC = os.path.join(ROOT, 'docs', 'cycles-comparison.md')
BEGIN, END = '<!-- crosscheck:begin -->', '<!-- crosscheck:end -->'


def blender_exe():
    return os.environ.get('BLENDER', shutil.which('blender') or 'blender')


def vct_blender_exe():
    return os.path.join(ROOT, 'bin', 'vct-blender')


def native_module_built():
    return bool(glob.glob(os.path.join(ROOT, 'build', 'python', 'vct_native*.so')))


def _blender_time(text):
    """Blender's own render time of the frame: the last ' Time: MM:SS.ss (Saving: ...)' line."""
    m = re.findall(r'Time: (?:(\d+):)?(\d+):(\d+\.\d+) \(Saving', text)
    if not m:
        return None
    h, mi, s = m[-1]
    return (int(h) * 3600 if h else 0) + int(mi) * 60 + float(s)


def run(cmd, log_path, env=None, timeout=900):
    t0 = time.perf_counter()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       env=env, timeout=timeout)
    wall = time.perf_counter() - t0
    with open(log_path, 'w') as f:
        f.write(' '.join(cmd) + '\n\n' + p.stdout)
    if p.returncode != 0:
        tail = '\n'.join(p.stdout.splitlines()[-30:])
        raise RuntimeError('command failed (%d): %s\n%s' % (p.returncode, ' '.join(cmd), tail))
    return p.stdout, wall


def scene_script(kind):
    """(script, extra arguments) of a kind: TYPE, or spotDEG for the spot with a DEG-degree cone."""
    m = re.fullmatch(r'spot(\d+(?:\.\d+)?)', kind)
    if m:
        return os.path.join(ROOT, 'blender_scenes', 'cornell_spot.py'), ['--spot-size', m.group(1)]
    return os.path.join(ROOT, 'blender_scenes', 'cornell_%s.py' % kind), []


def build_scene(kind, work):
    out = os.path.join(work, 'cornell_%s.blend' % kind)
    script, extra = scene_script(kind)
    log, _ = run([blender_exe(), '-b', '--factory-startup', '--python-exit-code', '1', '--python',
                  script, '--', '--out', out] + extra,
                 os.path.join(work, 'build_%s.log' % kind))
    if 'SCENE_SAVED' not in log or not os.path.exists(out):
        raise RuntimeError('building cornell_%s failed; log: %s' % (kind, os.path.join(work, 'build_%s.log' % kind)))
    return out


def render_cycles(blend, exr, resolution, samples, work, kind, lambert=False):
    js = os.path.join(work, 'cycles_%s.json' % kind)
    extra = ['--lambert'] if lambert else []
    out, wall = run([blender_exe(), '-b', '--factory-startup', blend, '--python-exit-code', '1',
                     '--python', os.path.join(HERE, 'render_cycles.py'), '--', '--out', exr,
                     '--samples', str(samples), '--resolution', resolution, '--json', js] + extra,
                    os.path.join(work, 'cycles_%s.log' % kind))
    with open(js) as f:
        info = json.load(f)
    info['wall_s'] = round(wall, 3)
    return info


def render_vct(blend, resolution, work, kind, debug_view='DIRECT'):
    stem = os.path.join(work, 'vct_%s_' % kind)
    for old in glob.glob(stem + '*'):
        os.remove(old)
    env = dict(os.environ, VCT_XCHECK_RESOLUTION=resolution, VCT_XCHECK_DEBUG_VIEW=debug_view)
    out, wall = run([vct_blender_exe(), '-b', '--factory-startup', blend, '-E', 'VCT',
                     '--python-exit-code', '1', '--python', os.path.join(HERE, 'vct_prepare.py'), '-o', stem + '#', '-F', 'OPEN_EXR',
                     '-f', '1'], os.path.join(work, 'vct_%s.log' % kind), env=env)
    files = sorted(glob.glob(stem + '*.exr'))
    if not files:
        raise RuntimeError('VCT wrote no EXR (%s*); log: %s' % (stem, os.path.join(work, 'vct_%s.log' % kind)))
    return {'exr': files[0], 'render_s': _blender_time(out), 'wall_s': round(wall, 3)}


def crosscheck(types=TYPES, resolution='128x128', samples=512, work=None, cycles_only=False,
               png=True, lambert=False):
    work = work or tempfile.mkdtemp(prefix='vct_crosscheck_')
    os.makedirs(work, exist_ok=True)
    results = {'resolution': resolution, 'cycles_samples': samples, 'work': work,
               'relmse_eps': compare.EPS, 'cycles_lambert': lambert, 'git': _git_head(),
               'types': {}}
    for kind in types:
        r = {}
        blend = build_scene(kind, work)
        ref = os.path.join(work, 'cycles_%s.exr' % kind)
        r['cycles'] = render_cycles(blend, ref, resolution, samples, work, kind, lambert)
        if not cycles_only:
            r['vct'] = render_vct(blend, resolution, work, kind)
            r['metrics'] = compare.compare_files(r['vct']['exr'], ref)
            if png:
                compare.write_pngs(r['vct']['exr'], ref, os.path.join(work, 'png'), kind)
        results['types'][kind] = r
    return results


def markdown_table(results):
    lines = ['Resolution %s, Cycles %d spp (CPU, direct light only, 0.01 px pixel filter: point sampling at pixel centres); '
             'relMSE eps = %g.' % (results['resolution'], results['cycles_samples'],
                                   results['relmse_eps']), '',
             '| light | relMSE | SSIM (lum.) | mean VCT / Cycles | VCT render (s) | Cycles render (s) |',
             '| --- | ---: | ---: | ---: | ---: | ---: |']
    for kind, r in results['types'].items():
        m = r.get('metrics')
        c = r['cycles']
        v = r.get('vct', {})
        if m:
            lines.append('| %s | %.4f | %.4f | %.3f | %s | %.2f |' % (
                kind, m['relmse'], m['ssim'], m['mean_ratio'] or float('nan'),
                '%.2f' % v['render_s'] if v.get('render_s') is not None else 'n/a', c['render_s']))
        else:
            lines.append('| %s | — | — | — | — | %.2f |' % (kind, c['render_s']))
    return '\n'.join(lines)


def compact_json(results):
    out = {'resolution': results['resolution'], 'cycles_samples': results['cycles_samples'],
           'relmse_eps': results['relmse_eps'], 'git': results.get('git'), 'types': {}}
    for kind, r in results['types'].items():
        m = r.get('metrics', {})
        out['types'][kind] = {
            'relmse': round(m['relmse'], 6) if m else None,
            'ssim': round(m['ssim'], 5) if m else None,
            'mean_ratio': round(m['mean_ratio'], 4) if m else None,
            'vct_render_s': r.get('vct', {}).get('render_s'),
            'vct_wall_s': r.get('vct', {}).get('wall_s'),
            'cycles_render_s': r['cycles']['render_s'], 'cycles_wall_s': r['cycles']['wall_s']}
    return json.dumps(out, indent=1)


def _git_head():
    try:
        return subprocess.run(['git', '-C', ROOT, 'rev-parse', '--short', 'HEAD'], text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout.strip() or None
    except OSError:
        return None


def update_doc(results):
    with open(DOC) as f:
        text = f.read()
    block = (BEGIN + '\n' + markdown_table(results) + '\n\n' +
             'Written by `tests/cycles/crosscheck.py --update-doc` (renderer at git %s; VCT times are '
             "Blender's frame time for the VCT engine, Cycles times the render call, both on this "
             '2-core CPU machine).\n\n```json\n' % (results.get('git') or '?') +
             compact_json(results) + '\n```\n' + END)
    if BEGIN in text and END in text:
        text = text[:text.index(BEGIN)] + block + text[text.index(END) + len(END):]
    else:
        text += '\n' + block + '\n'
    with open(DOC, 'w') as f:
        f.write(text)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--resolution', default='128x128')
    p.add_argument('--samples', type=int, default=512)
    p.add_argument('--types', default=','.join(TYPES))
    p.add_argument('--work', default=None)
    p.add_argument('--json', default=None)
    p.add_argument('--update-doc', action='store_true')
    p.add_argument('--cycles-only', action='store_true')
    p.add_argument('--lambert', action='store_true',
                   help='diagnostic: Cycles reference with Lambertian Diffuse BSDFs instead of '
                        'Principled (render_cycles.py --lambert); never written to the doc')
    a = p.parse_args(argv)
    cycles_only = a.cycles_only
    if not cycles_only and not (os.path.exists(vct_blender_exe()) and native_module_built()):
        print('crosscheck: bin/vct-blender or build/python/vct_native*.so missing: Cycles only',
              file=sys.stderr)
        cycles_only = True
    res = crosscheck([t for t in a.types.split(',') if t], a.resolution, a.samples, a.work,
                     cycles_only, lambert=a.lambert)
    s = json.dumps(res, indent=1)
    print(s)
    if a.json:
        with open(a.json, 'w') as f:
            f.write(s + '\n')
    print(markdown_table(res))
    if a.update_doc and not cycles_only and not a.lambert:
        update_doc(res)
    return 0


if __name__ == '__main__':
    sys.exit(main())

#!/usr/bin/env python3
"""Regenerate the Cycles full-GI references of the GI cross-check (tests/cycles/references/).

    /usr/bin/python3 tests/cycles/gi_reference.py [--scenes cornell_spot,cornell_area,atrium]
        [--samples 8192] [--bounces 8] [--out tests/cycles/references] [--work DIR]
        [--equal-time 1,2,4,8,16,32,64]

For each scene: builds blender_scenes/NAME.py, renders it with Cycles (CPU, full global
illumination: max / diffuse / glossy / transmission bounces = --bounces, caustics on, no
denoising, no adaptive sampling, no clamping, 0.01 px Blackman-Harris pixel filter = point
sampling at pixel centres; cycles_setup.configure_full_gi) as two independent halves of
--samples / 2 each with its own seed, and stores

  references/NAME.npy   float16 [H, W, 3] linear RGB, row 0 = bottom (the orientation of
                        vct_native's render()), the mean of the two halves
  references/NAME.json  samples, bounces, resolution, Cycles render time, Blender version, date,
                        Cycles' own noise (below), the hash of the scene scripts, and the
                        "equal time" Cycles renders (--equal-time spp, a third seed) with their
                        render time and relMSE / SSIM against the reference.

Noise of the reference: the two halves A, B (N/2 spp each) are independent, so
relMSE(A, B) ~ 2 s^2 / (b^2 + eps) per pixel and the reference (A + B) / 2 is off the converged
image by about relMSE(A, B) / 4 (``noise_relmse``).  Times are the render call inside Blender
(scene sync + BVH + path tracing; Blender's start-up excluded), on the machine that ran it.

Inside Blender (internal): blender -b NAME.blend --python gi_reference.py -- --inner ...
"""
import argparse
import datetime
import hashlib
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENES_DIR = os.path.join(ROOT, 'blender_scenes')
REF_DIR = os.path.join(HERE, 'references')

# name -> (width, height)
SCENES = {
    'cornell_spot': (128, 128),
    'cornell_area': (128, 128),
    'atrium': (192, 108),
}
# Scenes with a reference of their own test (not the GI cross-check's parametrized cases):
# hdri_objects -> tests/cycles/test_hdri_vs_cycles.py, textured_inputs ->
# tests/cycles/test_textured_inputs_vs_cycles.py.
OTHER_SCENES = {
    'hdri_objects': (160, 90),
    'textured_inputs': (160, 90),
}
ALL_SCENES = dict(SCENES, **OTHER_SCENES)
DEFAULT_SAMPLES = 8192
DEFAULT_BOUNCES = 8
DEFAULT_EQUAL_TIME = (1, 2, 4, 8, 16, 32, 64)


def scene_script_files(name):
    """The blender_scenes/ scripts a scene is built from (hashed into the reference's JSON)."""
    files = [name + '.py', '_common.py']
    if name.startswith('cornell'):
        files.append('cornell.py')
    return [os.path.join(SCENES_DIR, f) for f in files]


def scene_hash(name):
    h = hashlib.sha256()
    for path in scene_script_files(name):
        h.update(os.path.basename(path).encode())
        with open(path, 'rb') as f:
            h.update(f.read())
    return h.hexdigest()[:16]


# ----------------------------------------------------------------------------------------------
# Inside Blender
# ----------------------------------------------------------------------------------------------

def inner(argv):
    import bpy
    import numpy as np
    sys.path.insert(0, HERE)
    import cycles_setup

    p = argparse.ArgumentParser()
    p.add_argument('--inner', action='store_true')
    p.add_argument('--width', type=int, required=True)
    p.add_argument('--height', type=int, required=True)
    p.add_argument('--bounces', type=int, required=True)
    p.add_argument('--renders', required=True,
                   help='comma-separated SAMPLES:SEED:OUT.npy, rendered in this order')
    p.add_argument('--json', required=True)
    a = p.parse_args(argv)
    scene = bpy.context.scene
    work = os.path.dirname(os.path.abspath(a.json))
    out = {'blender': bpy.app.version_string, 'renders': []}
    for item in a.renders.split(','):
        spp, seed, npy = item.split(':', 2)
        cycles_setup.configure_full_gi(scene, samples=int(spp), width=a.width, height=a.height,
                                       bounces=a.bounces, seed=int(seed))
        exr = os.path.join(work, 'render_%s_%s.exr' % (spp, seed))
        t = cycles_setup.render_to_exr(scene, exr)
        px = cycles_setup.load_exr_pixels(exr)[:, :, :3]  # row 0 = bottom
        np.save(npy, px.astype(np.float32))
        out['renders'].append({'samples': int(spp), 'seed': int(seed), 'npy': npy,
                               'render_s': round(t, 3)})
        print('GI_REFERENCE render %s spp seed %s: %.2f s' % (spp, seed, t), flush=True)
    with open(a.json, 'w') as f:
        json.dump(out, f, indent=1)


# ----------------------------------------------------------------------------------------------
# Driver (plain Python: numpy, scikit-image)
# ----------------------------------------------------------------------------------------------

def blender_exe():
    import shutil
    return os.environ.get('BLENDER', shutil.which('blender') or 'blender')


def _run(cmd, log):
    with open(log, 'w') as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, text=True)
    if p.returncode != 0:
        raise RuntimeError('%s failed (rc %d); log: %s' % (' '.join(cmd[:4]), p.returncode, log))


def build_scene(name, work):
    out = os.path.join(work, name + '.blend')
    log = os.path.join(work, 'build_%s.log' % name)
    _run([blender_exe(), '-b', '--factory-startup', '--python-exit-code', '1', '--python',
          os.path.join(SCENES_DIR, name + '.py'), '--', '--out', out], log)
    return out


def render_cycles(blend, name, width, height, bounces, renders, work):
    """renders: [(samples, seed)] -> (list of float32 images, list of render seconds, blender version)."""
    import numpy as np
    js = os.path.join(work, 'cycles_%s.json' % name)
    items = ['%d:%d:%s' % (spp, seed, os.path.join(work, '%s_%d_%d.npy' % (name, spp, seed)))
             for spp, seed in renders]
    _run([blender_exe(), '-b', '--factory-startup', blend, '--python-exit-code', '1',
          '--python', os.path.abspath(__file__), '--', '--inner', '--width', str(width),
          '--height', str(height), '--bounces', str(bounces), '--renders', ','.join(items),
          '--json', js], os.path.join(work, 'cycles_%s.log' % name))
    with open(js) as f:
        info = json.load(f)
    imgs = [np.load(r['npy']) for r in info['renders']]
    return imgs, [r['render_s'] for r in info['renders']], info['blender']


def _git_head():
    try:
        return subprocess.run(['git', '-C', ROOT, 'rev-parse', '--short', 'HEAD'], text=True,
                              stdout=subprocess.PIPE, stderr=subprocess.DEVNULL).stdout.strip() or None
    except OSError:
        return None


def _cpu_name():
    try:
        with open('/proc/cpuinfo') as f:
            for line in f:
                if line.startswith('model name'):
                    return line.split(':', 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or '?'


def make_reference(name, samples, bounces, equal_time, out_dir, work):
    import numpy as np
    sys.path.insert(0, HERE)
    import compare
    w, h = ALL_SCENES[name]
    t0 = time.perf_counter()
    blend = build_scene(name, work)
    half = max(samples // 2, 1)
    renders = [(half, 1), (half, 2)] + [(spp, 1000 + spp) for spp in equal_time]
    imgs, times, blender = render_cycles(blend, name, w, h, bounces, renders, work)
    a, b = imgs[0], imgs[1]
    ref = 0.5 * (a.astype(np.float64) + b.astype(np.float64))
    ref16 = ref.astype(np.float16)
    halves = compare.metrics(a, b)
    os.makedirs(out_dir, exist_ok=True)
    np.save(os.path.join(out_dir, name + '.npy'), ref16)
    ref_stored = ref16.astype(np.float64)
    q = compare.metrics(ref, ref_stored)
    equal = []
    for spp, img, t in zip(equal_time, imgs[2:], times[2:]):
        m = compare.metrics(img, ref_stored)
        equal.append({'samples': spp, 'render_s': t, 'relmse': round(m['relmse'], 6),
                      'ssim': round(m['ssim'], 5), 'mean_ratio': round(m['mean_ratio'], 4)})
    info = {
        'scene': name,
        'scene_scripts': [os.path.relpath(p, ROOT) for p in scene_script_files(name)],
        'scene_scripts_sha256_16': scene_hash(name),
        'width': w, 'height': h,
        'layout': 'float16 [height, width, 3] linear RGB, row 0 = bottom',
        'engine': 'Cycles CPU, full GI',
        'samples': 2 * half,
        'halves': [{'samples': half, 'seed': 1, 'render_s': times[0]},
                   {'samples': half, 'seed': 2, 'render_s': times[1]}],
        'render_s': round(times[0] + times[1], 3),
        'bounces': {'max': bounces, 'diffuse': bounces, 'glossy': bounces,
                    'transmission': bounces, 'volume': 0, 'caustics': True},
        'pixel_filter': 'BLACKMAN_HARRIS 0.01 px (point sampling at pixel centres)',
        'denoising': False, 'adaptive_sampling': False, 'clamping': False,
        'light_sampling_threshold': 0.0,
        'noise_relmse': round(halves['relmse'] / 4.0, 8),
        'halves_relmse': round(halves['relmse'], 8),
        'halves_ssim': round(halves['ssim'], 6),
        'float16_relmse': q['relmse'],
        'mean_luminance': round(float(compare.luminance(ref).mean()), 6),
        'equal_time': equal,
        'blender': blender,
        'machine': '%s, %d cores' % (_cpu_name(), os.cpu_count() or 0),
        'date': datetime.date.today().isoformat(),
        'git': _git_head(),
        'relmse_eps': compare.EPS,
        'total_wall_s': round(time.perf_counter() - t0, 1),
    }
    with open(os.path.join(out_dir, name + '.json'), 'w') as f:
        json.dump(info, f, indent=1)
        f.write('\n')
    return info


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--scenes', default=','.join(SCENES))
    p.add_argument('--samples', type=int, default=DEFAULT_SAMPLES,
                   help='total samples per pixel of the reference (two halves)')
    p.add_argument('--bounces', type=int, default=DEFAULT_BOUNCES)
    p.add_argument('--equal-time', default=','.join(str(s) for s in DEFAULT_EQUAL_TIME),
                   help='low sample counts rendered for the equal-time comparison ("" for none)')
    p.add_argument('--out', default=REF_DIR)
    p.add_argument('--work', default=None)
    a = p.parse_args(argv)
    work = a.work or tempfile.mkdtemp(prefix='vct_gi_reference_')
    os.makedirs(work, exist_ok=True)
    equal_time = [int(s) for s in a.equal_time.split(',') if s.strip()]
    for name in [s for s in a.scenes.split(',') if s]:
        if name not in ALL_SCENES:
            raise SystemExit('unknown scene %r (known: %s)' % (name, ', '.join(ALL_SCENES)))
        info = make_reference(name, a.samples, a.bounces, equal_time, a.out, work)
        print(json.dumps(info, indent=1), flush=True)
    print('work files: %s' % work)
    return 0


if __name__ == '__main__':
    if '--inner' in sys.argv:
        inner(sys.argv[sys.argv.index('--') + 1:])
    else:
        sys.exit(main())

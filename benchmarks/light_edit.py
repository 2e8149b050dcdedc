#!/usr/bin/env python3
"""Light edit -> updated viewport frame (issue 9 item 3), without Blender's event loop.

    /usr/bin/python3 benchmarks/light_edit.py [--scene atrium] [--size 640x360]
        [--presets draft,preview] [--repeat 3] [--json OUT.json]

Progressive renders (the viewport's path) of a snapshot, converged; then, `repeat` times each:
  colour     a spot light's power changes (re-injection; no shadow map redrawn)
  move       the spot moves 0.2 m (re-injection; its shadow map alone redrawn)
  voxelize   the same scene as a new Scene object (everything from scratch: what a light edit
             cost before re-injection, and what a geometry edit costs now)
and prints the wall time of the frame that shows the edit and its GPU time per pass
(GL_TIMESTAMP; on llvmpipe the GPU is the CPU). The frames after it (the new bounces) are not
counted: the display keeps the last complete bounces until the new chain is complete.
"""
import argparse
import json
import os
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), 'tests', 'cycles'))
import gi_vct  # noqa: E402


def light_copy(vn, l, **kw):
    d = dict(position=l.position, direction=l.direction, intensity=l.intensity, fov=l.fov,
             cone_cos=l.cone_cos, cone_smooth=l.cone_smooth, profile_axis=l.profile_axis,
             profile_power=l.profile_power, radius=l.radius, distant=l.distant,
             ortho_extent=l.ortho_extent, cast_shadow=l.cast_shadow, frame=l.frame)
    d.update(kw)
    return vn.Light(**d)


def bench(snap, preset, w, h, repeat):
    frames = gi_vct.ProgressiveFrames(snap, preset, w, h)
    vn, load, converge, frame = frames.vn, frames.load, frames.converge, frames.frame

    scene, st = load()
    converge(scene, st)
    lights = scene.lights
    spot = next(i for i, l in enumerate(lights) if not l.distant)

    def set_spot(**kw):
        scene.clear_lights()
        for i, l in enumerate(lights):
            scene.add_light(light_copy(vn, l, **kw) if i == spot else l)

    out = {}
    edits = {
        'colour': lambda k: set_spot(intensity=tuple(c * (0.8 + 0.1 * k) for c in lights[spot].intensity)),
        'move': lambda k: set_spot(position=tuple(p + (0.2 * (k + 1) if i == 0 else 0.0)
                                                  for i, p in enumerate(lights[spot].position))),
    }
    for label, edit in edits.items():
        walls, gpus, flags = [], [], []
        for k in range(repeat):
            edit(k)
            ms, s = frame(scene, st)
            walls.append(ms)
            gpus.append(s['timings_ms'])
            flags.append({f: bool(s[f]) for f in ('relit', 'rasterized', 'gathered', 'gbuffer_drawn', 'shadows_drawn')})
            converge(scene, st)
        out[label] = (walls, gpus, flags)
    walls, gpus, flags = [], [], []
    for _ in range(repeat):
        fresh, fst = load()
        ms, s = frame(fresh, fst)
        walls.append(ms)
        gpus.append(s['timings_ms'])
        flags.append({f: bool(s[f]) for f in ('relit', 'rasterized', 'gathered', 'gbuffer_drawn', 'shadows_drawn')})
        del fresh
    out['voxelize'] = (walls, gpus, flags)
    result = {}
    for label, (walls, gpus, flags) in out.items():
        keys = sorted(set().union(*gpus))
        result[label] = {'wall_ms': walls, 'wall_median_ms': statistics.median(walls),
                         'gpu_median_ms': {k: statistics.median(g.get(k, 0.0) for g in gpus) for k in keys},
                         'flags': flags[-1]}
    return result, s['voxel_triangles'], s['triangles']


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--scene', default='atrium')
    p.add_argument('--size', default='640x360')
    p.add_argument('--presets', default='draft,preview')
    p.add_argument('--repeat', type=int, default=3)
    p.add_argument('--json', default=None)
    a = p.parse_args(argv)
    w, h = (int(v) for v in a.size.split('x'))
    snap = gi_vct.build_snapshot(a.scene, tempfile.mkdtemp(prefix='vct_light_edit_'), w, h)
    info = gi_vct.renderer().info()
    report = {'scene': a.scene, 'size': [w, h], 'renderer': info.get('renderer'),
              'date': time.strftime('%Y-%m-%d'), 'presets': {}}
    print('%s %dx%d, %s, %s' % (a.scene, w, h, info.get('renderer'), report['date']))
    print('| preset | edit | frame wall (median of %d) | GPU ms of that frame | what ran |' % a.repeat)
    print('| --- | --- | ---: | --- | --- |')
    for preset in a.presets.split(','):
        res, vtris, tris = bench(snap, preset, w, h, a.repeat)
        report['presets'][preset] = dict(res, voxel_triangles=vtris, triangles=tris)
        for label, r in res.items():
            gpu = ', '.join('%s %.0f' % (k, v) for k, v in r['gpu_median_ms'].items() if v >= 0.5)
            ran = ', '.join(k for k, v in r['flags'].items() if v) or 'nothing else'
            print('| %s | %s | %.0f ms | %s | %s |' % (preset, label, r['wall_median_ms'], gpu, ran))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(report, f, indent=1)


if __name__ == '__main__':
    main()

#!/usr/bin/env python3
"""Object moved -> updated viewport frame (issue 9 item 4), without Blender's event loop.

    /usr/bin/python3 benchmarks/object_move.py [--scene atrium] [--size 640x360]
        [--presets draft,preview] [--repeat 3] [--instance -1] [--json OUT.json]

Progressive renders (the viewport's path) of a snapshot, converged; then, `repeat` times each:
  move       one instance (--instance, default the last) moves 0.2 m along x through
             set_instance_transform: what the viewport sends for an object transform now
  new scene  the same scene as a new Scene object: everything uploaded and voxelized from
             scratch, which is what an object transform cost before instances (the viewport built
             a new vn.Scene from its cached meshes); with a renderer without instances (an older
             build) this is the only row
and prints the wall time of the frame that shows the edit, its GPU time per pass (GL_TIMESTAMP;
on llvmpipe the GPU is the CPU), the renderer's CPU 'upload' time and what it uploaded. The
Python side (the add-on's export) is not in these numbers; see docs/performance.md.
"""
import argparse
import json
import os
import statistics
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), 'tests', 'cycles'))
import gi_vct  # noqa: E402

FLAGS = ('uploaded', 'rasterized', 'relit', 'gbuffer_drawn', 'shadows_drawn')


def bench(snap, preset, w, h, repeat, instance):
    frames = gi_vct.ProgressiveFrames(snap, preset, w, h)
    load, converge, frame = frames.load, frames.converge, frames.frame

    def record(rows, ms, s):
        rows.append((ms, s['timings_ms'], s['cpu_ms'].get('upload', 0.0),
                     {f: bool(s.get(f)) for f in FLAGS},
                     {k: s.get(k) for k in ('mesh_uploads', 'uploaded_bytes', 'transform_updates')}))

    out = {}
    scene, st = load()
    converge(scene, st)
    if hasattr(scene, 'set_instance_transform'):
        idx = instance % scene.instance_count
        _mesh, m0, _visible = scene.instance(idx)
        rows = []
        for k in range(repeat):
            m = np.array(m0, float)
            m[0, 3] += 0.2 * (k + 1)
            scene.set_instance_transform(idx, m)
            ms, s = frame(scene, st)
            record(rows, ms, s)
            converge(scene, st)
        out['move'] = rows
    rows = []
    for _ in range(repeat):
        fresh, fst = load()
        ms, s = frame(fresh, fst)
        record(rows, ms, s)
        del fresh
    out['new scene'] = rows
    result = {}
    for label, rows in out.items():
        gpus = [g for _, g, _, _, _ in rows]
        keys = sorted(set().union(*gpus))
        result[label] = {'wall_ms': [x[0] for x in rows],
                         'wall_median_ms': statistics.median(x[0] for x in rows),
                         'upload_cpu_median_ms': statistics.median(x[2] for x in rows),
                         'gpu_median_ms': {k: statistics.median(g.get(k, 0.0) for g in gpus) for k in keys},
                         'flags': rows[-1][3], 'uploads': rows[-1][4]}
    return result, s.get('voxel_triangles'), s.get('triangles'), s.get('instances')


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('--scene', default='atrium')
    p.add_argument('--size', default='640x360')
    p.add_argument('--presets', default='draft,preview')
    p.add_argument('--repeat', type=int, default=3)
    p.add_argument('--instance', type=int, default=-1)
    p.add_argument('--snapshot', default=None, help='an existing .vctb instead of exporting the scene')
    p.add_argument('--json', default=None)
    a = p.parse_args(argv)
    w, h = (int(v) for v in a.size.split('x'))
    snap = a.snapshot or gi_vct.build_snapshot(a.scene, tempfile.mkdtemp(prefix='vct_object_move_'), w, h)
    info = gi_vct.renderer().info()
    report = {'scene': a.scene, 'size': [w, h], 'renderer': info.get('renderer'),
              'date': time.strftime('%Y-%m-%d'), 'presets': {}}
    print('%s %dx%d, %s, %s' % (a.scene, w, h, info.get('renderer'), report['date']))
    print('| preset | edit | frame wall (median of %d) | upload (CPU) | GPU ms of that frame | uploaded | what ran |'
          % a.repeat)
    print('| --- | --- | ---: | ---: | --- | --- | --- |')
    for preset in a.presets.split(','):
        res, vtris, tris, inst = bench(snap, preset, w, h, a.repeat, a.instance)
        report['presets'][preset] = dict(res, voxel_triangles=vtris, triangles=tris, instances=inst)
        for label, r in res.items():
            gpu = ', '.join('%s %.0f' % (k, v) for k, v in r['gpu_median_ms'].items() if v >= 0.5)
            ran = ', '.join(k for k, v in r['flags'].items() if v) or 'nothing else'
            up = r['uploads']
            uploaded = ('%s meshes, %s bytes' % (up['mesh_uploads'], up['uploaded_bytes'])
                        if up['mesh_uploads'] is not None else 'everything')
            print('| %s | %s | %.0f ms | %.0f ms | %s | %s | %s |' % (
                preset, label, r['wall_median_ms'], r['upload_cpu_median_ms'], gpu, uploaded, ran))
        print('  (%s triangles, %s voxelized, %s instances)' % (tris, vtris, inst))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(report, f, indent=1)


if __name__ == '__main__':
    main()

"""VCT side of the GI cross-check: scene snapshots, VCT renders, the committed Cycles references.

Used by tests/cycles/test_gi_vs_cycles.py and benchmarks/gi_tradeoff.py (plain Python, no bpy):

    snaps = build_snapshots(['cornell_spot'], work)       # Blender: build the scene + export it
    ref, info = load_reference('cornell_spot')            # float64 [H, W, 3], row 0 = bottom
    r = Render(snaps['cornell_spot'], **PRESETS['final'])  # one cold VCT render (re-voxelizes)
    m = metrics(r.rgb, ref)                                # relMSE (eps 0.01), SSIM, mean ratio

The references are made by tests/cycles/gi_reference.py (Cycles CPU, full GI) at the sizes of
gi_reference.SCENES; the snapshots are exported at the same sizes, so pixels line up.
"""
import glob
import json
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
import compare  # noqa: E402
import gi_reference  # noqa: E402

SCENES = gi_reference.ALL_SCENES  # (the GI cross-check runs gi_reference.SCENES)
REF_DIR = gi_reference.REF_DIR
NATIVE_DIR = os.path.join(ROOT, 'build', 'python')

# The presets: addon/preset_table.py is the one table (the add-on reads it too), in
# vct_native.Settings terms; 'default' is the exported vct_native.Settings() unchanged (the add-on's
# defaults: voxel_resolution 64, 9 cones, 3 bounces, CHDR).
def _load_preset_table():
    import importlib.util
    spec = importlib.util.spec_from_file_location(
        'vct_preset_table', os.path.join(ROOT, 'addon', 'preset_table.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


PRESET_TABLE = _load_preset_table()
PRESETS = {'default': {}, 'direct_only': {'gi': False}}
PRESETS.update({name.lower(): dict(values) for name, values in PRESET_TABLE.PRESETS.items()})
ADDON_PRESETS = {}  # (one table now: the add-on's presets are PRESETS' draft / preview / final)


def native_built():
    return bool(glob.glob(os.path.join(NATIVE_DIR, 'vct_native*.so')))


def requires_native_and_blender():
    """pytest marks for the Cycles comparisons: skip without the built native module or without
    Blender (needed to build and export the scenes)."""
    import shutil
    import pytest
    return [pytest.mark.skipif(not native_built(),
                               reason='VCT native module not built (build/python/vct_native*.so)'),
            pytest.mark.skipif(shutil.which(os.environ.get('BLENDER', 'blender')) is None,
                               reason='Blender not found (needed to build and export the scenes)')]


def vct_native():
    if NATIVE_DIR not in sys.path:
        sys.path.insert(0, NATIVE_DIR)
    import vct_native
    return vct_native


_RENDERER = None


def renderer():
    """One vct_native.Renderer per process (EGL context + shaders are made once)."""
    global _RENDERER
    if _RENDERER is None:
        _RENDERER = vct_native().Renderer()
    return _RENDERER


def _run(cmd, log, env=None):
    with open(log, 'w') as f:
        p = subprocess.run(cmd, stdout=f, stderr=subprocess.STDOUT, text=True, env=env, timeout=600)
    with open(log) as f:
        text = f.read()
    if p.returncode != 0 or 'Traceback' in text:
        raise RuntimeError('%s failed (rc %d); log: %s\n%s' % (os.path.basename(cmd[0]),
                                                               p.returncode, log, text[-2000:]))
    return text


def build_snapshot(name, work, width=None, height=None, export_args=()):
    """Build blender_scenes/NAME.py and export it at the reference size -> path of the .vctb.
    ``export_args``: more arguments of vct_snapshot.py (e.g. '--sun-from-world')."""
    w, h = SCENES[name] if width is None else (width, height)
    blend = gi_reference.build_scene(name, work)
    out = os.path.join(work, '%s_%dx%d%s.vctb' % (name, w, h, ''.join(a.strip('-').replace('-', '_')
                                                                     for a in export_args)))
    _run([os.path.join(ROOT, 'bin', 'vct-blender'), '-b', '--factory-startup', blend,
          '--python-exit-code', '1', '--python', os.path.join(HERE, 'vct_snapshot.py'), '--',
          '--out', out, '--width', str(w), '--height', str(h)] + list(export_args),
         os.path.join(work, 'snapshot_%s.log' % name))
    if not os.path.exists(out):
        raise RuntimeError('no snapshot written for %s (log in %s)' % (name, work))
    return out


def build_snapshots(names, work):
    os.makedirs(work, exist_ok=True)
    return {n: build_snapshot(n, work) for n in names}


def load_reference(name, ref_dir=REF_DIR):
    """(float64 [H, W, 3] linear RGB, row 0 = bottom; the reference's JSON)."""
    img = np.load(os.path.join(ref_dir, name + '.npy')).astype(np.float64)
    with open(os.path.join(ref_dir, name + '.json')) as f:
        info = json.load(f)
    return img, info


def reference_is_current(name, ref_dir=REF_DIR):
    """True when the scene scripts are those the committed reference was rendered from."""
    _img, info = load_reference(name, ref_dir)
    return info.get('scene_scripts_sha256_16') == gi_reference.scene_hash(name)


def check_reference(name, ref_dir=REF_DIR):
    """Asserts that the committed reference of ``name`` is usable: the scene's size, finite and
    non-negative, at least 4096 samples with Cycles' own noise negligible next to any threshold
    (relMSE < 1e-3), rendered from the current scene scripts. Returns (image, info)."""
    ref, info = load_reference(name, ref_dir)
    w, h = SCENES[name]
    assert ref.shape == (h, w, 3)
    assert np.isfinite(ref).all() and ref.min() >= 0.0
    assert info['samples'] >= 4096
    assert info['noise_relmse'] < 1e-3, info['noise_relmse']
    assert reference_is_current(name, ref_dir), (
        'blender_scenes scripts of %s changed since its Cycles reference was rendered: '
        'regenerate it with `/usr/bin/python3 tests/cycles/gi_reference.py --scenes %s --samples 4096`'
        % (name, name))
    return ref, info


class ProgressiveFrames:
    """Viewport-like (progressive) renders of a snapshot with a preset, for the edit benchmarks
    (benchmarks/light_edit.py, benchmarks/object_move.py): one renderer, scenes loaded afresh."""

    def __init__(self, snapshot, preset, width, height):
        self.vn = vct_native()
        self.renderer = self.vn.Renderer()
        self.snapshot, self.preset, self.width, self.height = snapshot, preset, width, height

    def load(self):
        scene, st = self.vn.Scene.load(self.snapshot)
        for k, v in PRESETS[self.preset].items():
            setattr(st, k, v)
        st.progressive = True
        return scene, st

    def converge(self, scene, st, frames=12):
        for _ in range(frames):
            if self.renderer.render(scene, st, self.width, self.height)[1]['converged']:
                return
        raise RuntimeError('no convergence')

    def frame(self, scene, st):
        """(wall ms of one render, its stats)."""
        t0 = time.perf_counter()
        _, s = self.renderer.render(scene, st, self.width, self.height)
        return 1000.0 * (time.perf_counter() - t0), s


class Render:
    """One cold VCT render of a snapshot: the scene is loaded afresh, so everything is uploaded
    and voxelized again (what pressing F12 on a changed scene costs).

    Attributes: rgb (float64 [H, W, 3], row 0 = bottom), stats (render()'s dict), wall_ms (the
    render() call), gpu_ms (sum of stats['timings_ms'], GL_TIMESTAMP per pass), voxel_bytes
    (sum of the voxel_* entries of stats['memory_bytes']), settings (the overrides).
    """

    def __init__(self, snapshot, width=None, height=None, name=None, **overrides):
        vn = vct_native()
        scene, st = vn.Scene.load(snapshot)
        for k, v in overrides.items():
            if not hasattr(st, k):
                raise AttributeError('vct_native.Settings has no %r' % k)
            setattr(st, k, v)
        if width is None:
            width, height = SCENES[name] if name else _size_from_name(snapshot)
        r = renderer()
        t0 = time.perf_counter()
        img, stats = r.render(scene, st, int(width), int(height))
        self.wall_ms = 1000.0 * (time.perf_counter() - t0)
        self.rgb = np.asarray(img[:, :, :3], dtype=np.float64)
        self.stats = stats
        self.gpu_ms = float(sum(stats['timings_ms'].values()))
        self.voxel_bytes = int(sum(v for k, v in stats['memory_bytes'].items()
                                   if k.startswith('voxel')))
        self.settings = dict(overrides)


def _size_from_name(snapshot):
    stem = os.path.splitext(os.path.basename(snapshot))[0]
    w, h = stem.rsplit('_', 1)[1].split('x')
    return int(w), int(h)


def metrics(img, ref):
    """compare.metrics (relMSE eps 0.01 over R, G, B; SSIM of the compressed luminance; mean
    luminance ratio test / reference) of two [H, W, 3] arrays of the same orientation."""
    return compare.metrics(img, ref)

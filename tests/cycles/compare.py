#!/usr/bin/env python3
"""Compare two linear float images (EXR): relMSE, SSIM, mean brightness.

    python3 tests/cycles/compare.py TEST.exr REFERENCE.exr [--json OUT.json] [--png-dir DIR]

Metrics (the reference is the second image, Cycles in the cross-check):
  relMSE = mean over pixels and the R, G, B channels of (a - b)^2 / (b^2 + eps), eps = 0.01
           (eps keeps black pixels of the reference from dominating; alpha is ignored)
  ssim   = SSIM (scikit-image, 7x7 window, gaussian=False defaults) of the luminance
           Y = 0.2126 R + 0.7152 G + 0.0722 B, each image compressed with Y / (1 + Y) into
           [0, 1) first (data_range = 1), so that the HDR peaks do not set the scale
  mean_*  = mean luminance of each image; mean_ratio = mean_test / mean_ref
Images are read with OpenImageIO's Python module when it is installed (Debian:
python3-openimageio), else through Blender's image loader in a subprocess.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

EPS = 0.01
LUMA = np.array([0.2126, 0.7152, 0.0722])


def _read_oiio(path):
    import OpenImageIO as oiio
    inp = oiio.ImageInput.open(path)
    if inp is None:
        raise IOError('OpenImageIO cannot open %s: %s' % (path, oiio.geterror()))
    try:
        px = inp.read_image(format=oiio.FLOAT)
    finally:
        inp.close()
    if px is None:
        raise IOError('OpenImageIO cannot read %s' % path)
    px = np.asarray(px, dtype=np.float32)
    if px.ndim == 2:
        px = px[:, :, None]
    return px  # row 0 = top


_BLENDER_DUMP = r'''
import bpy, numpy as np, sys
src, dst = sys.argv[sys.argv.index('--') + 1:][:2]
img = bpy.data.images.load(src)
w, h = img.size
buf = np.empty(w * h * 4, dtype=np.float32)
img.pixels.foreach_get(buf)
np.save(dst, buf.reshape(h, w, 4)[::-1].copy())
'''


def _read_blender(path):
    blender = os.environ.get('BLENDER', shutil.which('blender') or 'blender')
    with tempfile.TemporaryDirectory() as d:
        dst = os.path.join(d, 'img.npy')
        subprocess.run([blender, '-b', '--factory-startup', '--python-expr', _BLENDER_DUMP, '--',
                        os.path.abspath(path), dst], check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        return np.load(dst)


def read_image(path):
    """Float image [H, W, C], row 0 = top."""
    try:
        import OpenImageIO  # noqa: F401
    except ImportError:
        return _read_blender(path)
    return _read_oiio(path)


def rgb(px):
    if px.shape[2] >= 3:
        return px[:, :, :3].astype(np.float64)
    return np.repeat(px[:, :, :1].astype(np.float64), 3, axis=2)


def luminance(img_rgb):
    return img_rgb @ LUMA


def metrics(test, ref):
    a, b = rgb(test), rgb(ref)
    if a.shape != b.shape:
        raise ValueError('image sizes differ: %s vs %s' % (a.shape, b.shape))
    finite = bool(np.isfinite(a).all() and np.isfinite(b).all())
    a = np.nan_to_num(a, nan=0.0, posinf=1e6, neginf=0.0)
    b = np.nan_to_num(b, nan=0.0, posinf=1e6, neginf=0.0)
    rel = (a - b) ** 2 / (b * b + EPS)
    ya, yb = luminance(a), luminance(b)
    from skimage.metrics import structural_similarity
    ta = np.maximum(ya, 0) / (1.0 + np.maximum(ya, 0))
    tb = np.maximum(yb, 0) / (1.0 + np.maximum(yb, 0))
    ssim = float(structural_similarity(ta, tb, data_range=1.0))
    return {
        'relmse': float(rel.mean()),
        'relmse_eps': EPS,
        'ssim': ssim,
        'mean_test': float(ya.mean()),
        'mean_ref': float(yb.mean()),
        'mean_ratio': float(ya.mean() / yb.mean()) if yb.mean() > 0 else None,
        'rmse': float(np.sqrt(((a - b) ** 2).mean())),
        'width': int(a.shape[1]), 'height': int(a.shape[0]),
        'finite': finite,
    }


def compare_files(test_path, ref_path):
    m = metrics(read_image(test_path), read_image(ref_path))
    m['test'] = os.path.abspath(test_path)
    m['ref'] = os.path.abspath(ref_path)
    return m


def to_srgb8(img_rgb):
    x = np.clip(img_rgb, 0.0, 1.0)
    s = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)
    return (s * 255.0 + 0.5).astype(np.uint8)


def write_png(path, img_rgb):
    """sRGB 8-bit preview (clipped at 1).  Uses OpenImageIO, else skimage."""
    data = to_srgb8(img_rgb)
    try:
        import OpenImageIO as oiio
        out = oiio.ImageOutput.create(path)
        out.open(path, oiio.ImageSpec(data.shape[1], data.shape[0], 3, oiio.UINT8))
        out.write_image(data)
        out.close()
    except ImportError:
        import skimage.io
        skimage.io.imsave(path, data, check_contrast=False)


def write_pngs(test_path, ref_path, out_dir, stem):
    os.makedirs(out_dir, exist_ok=True)
    a, b = rgb(read_image(test_path)), rgb(read_image(ref_path))
    write_png(os.path.join(out_dir, stem + '_test.png'), a)
    write_png(os.path.join(out_dir, stem + '_ref.png'), b)
    # false-colour-free difference: |a - b| scaled x4
    write_png(os.path.join(out_dir, stem + '_absdiff_x4.png'), 4.0 * np.abs(a - b))


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    p.add_argument('test')
    p.add_argument('reference')
    p.add_argument('--json', default=None)
    p.add_argument('--png-dir', default=None, help='also write sRGB previews and |diff| x4')
    a = p.parse_args(argv)
    m = compare_files(a.test, a.reference)
    if a.png_dir:
        stem = os.path.splitext(os.path.basename(a.test))[0]
        write_pngs(a.test, a.reference, a.png_dir, stem)
    s = json.dumps(m, indent=1)
    print(s)
    if a.json:
        with open(a.json, 'w') as f:
            f.write(s + '\n')
    return 0


if __name__ == '__main__':
    sys.exit(main())

#!/usr/bin/env python3
"""Relative MSE between two frames saved by `vct_bench --save` (float32 RGBA .npy), the metric
of tests/cycles/compare.py: mean over R, G, B of (a - b)^2 / (b^2 + 0.01), b the reference.

    benchmarks/image_relmse.py NEW.npy REFERENCE.npy [--max 1e-3]

Prints the relMSE, the largest absolute difference and the number of pixels that differ; exits
1 when the relMSE is above --max (issue 9: a change of how voxelization averages may move the
atrium at 3 bounces by relMSE <= 1e-3), 2 on unreadable or mismatched input.
"""
import argparse
import sys

import numpy as np


def relmse(a, b, eps=0.01):
    a, b = np.asarray(a)[..., :3].astype(np.float64), np.asarray(b)[..., :3].astype(np.float64)
    return float(np.mean((a - b) ** 2 / (b ** 2 + eps)))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("new")
    ap.add_argument("reference")
    ap.add_argument("--max", type=float, default=1e-3, help="largest relMSE that passes")
    args = ap.parse_args(argv)
    try:
        a, b = np.load(args.new), np.load(args.reference)
    except (OSError, ValueError) as e:
        print(f"image_relmse: cannot read the images: {e}", file=sys.stderr)
        return 2
    if a.shape != b.shape:
        print(f"image_relmse: the images differ in shape: {a.shape} vs {b.shape}", file=sys.stderr)
        return 2
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        print("image_relmse: an image holds non-finite values", file=sys.stderr)
        return 1
    r = relmse(a, b)
    diff = np.abs(a[..., :3].astype(np.float64) - b[..., :3])
    changed = int(np.count_nonzero(diff.max(axis=-1) > 0))
    ok = r <= args.max
    print(f"relmse {r:.3e} max_abs_diff {diff.max():.4g} pixels_changed {changed} of {a.shape[0] * a.shape[1]} "
          f"mean_ref {float(np.mean(b[..., :3])):.4g} -> {'PASS' if ok else 'FAIL'} (max {args.max:g})")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())

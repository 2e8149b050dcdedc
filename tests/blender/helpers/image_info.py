"""Print statistics of images as 'VCT_IMAGE_INFO {json}' lines (run inside Blender).

    blender -b --factory-startup --python image_info.py -- [--reference REF [--region X Y]] IMAGE...

Pixels are read through Blender's image loader (EXR: linear float; row 0 = bottom).
"""

import json
import sys

import bpy
import numpy as np


def load(path):
    image = bpy.data.images.load(path, check_existing=False)
    width, height = image.size
    px = np.empty(width * height * image.channels, dtype=np.float32)
    image.pixels.foreach_get(px)
    px = px.reshape(height, width, image.channels)
    bpy.data.images.remove(image)
    return px


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    reference = None
    if argv[:1] == ["--reference"]:
        reference = load(argv[1])
        argv = argv[2:]
    region = None  # compare with reference[y0:y0+h, x0:x0+w] (y = 0 at the bottom)
    if argv[:1] == ["--region"]:
        region = int(argv[1]), int(argv[2])
        argv = argv[3:]
    for path in argv:
        px = load(path)
        rgb = px[:, :, :3]
        finite = np.isfinite(px)
        h, w = px.shape[:2]
        info = {
            "path": path,
            "width": int(w),
            "height": int(h),
            "channels": int(px.shape[2]),
            "nan": int(np.isnan(px).sum()),
            "inf": int(np.isinf(px).sum()),
            "mean_rgb": [float(v) for v in np.where(finite[:, :, :3], rgb, 0).mean(axis=(0, 1))],
            "max_rgb": float(np.nanmax(np.where(finite[:, :, :3], rgb, 0))),
            "min_rgb": float(np.nanmin(np.where(finite[:, :, :3], rgb, 0))),
            "mean_alpha": float(px[:, :, 3].mean()) if px.shape[2] == 4 else 1.0,
            # a few probe pixels, (x, y) with y = 0 at the bottom
            "corner": [float(v) for v in px[h - 2, 1]],
            "centre": [float(v) for v in px[h // 2, w // 2]],
        }
        if reference is not None:
            ref = reference
            if region is not None:
                x0, y0 = region
                ref = reference[y0:y0 + h, x0:x0 + w]
            if ref.shape != px.shape:
                info["diff"] = {"shape_mismatch": [list(ref.shape), list(px.shape)]}
            else:
                d = np.abs(ref.astype(np.float64) - px.astype(np.float64))
                info["diff"] = {"max": float(d.max()), "mean": float(d.mean()),
                                "over_1e-3": int((d.max(axis=2) > 1e-3).sum())}
        print("VCT_IMAGE_INFO " + json.dumps(info))
        sys.stdout.flush()


main()

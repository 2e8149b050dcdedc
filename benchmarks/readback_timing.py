#!/usr/bin/env python3
"""Wall time of render() against its GPU time (issue 9 item 2), on a snapshot, voxels reused.

    /usr/bin/python3 benchmarks/readback_timing.py SNAPSHOT.vctb [--sizes 1280x720,3840x2160]
        [--frames 5] [--gi 0|1] [--half 0|1] [--voxels N] [--shadow none|pcf|pcss]

Per size: the median over the frames after the first of the render() call's wall time, the sum
of its passes' GPU times (stats['timings_ms'], GL_TIMESTAMP), their ratio, the read-back's CPU
time (stats['cpu_ms']['readback']) and the wall time minus the GPU time. VCT_NATIVE_PATH picks
the module (another build to compare).
"""
import argparse
import os
import pathlib
import statistics
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, os.environ.get("VCT_NATIVE_PATH", str(ROOT / "build" / "python")))
import vct_native as vn  # noqa: E402


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("snapshot")
    p.add_argument("--sizes", default="1280x720,3840x2160")
    p.add_argument("--frames", type=int, default=5)
    p.add_argument("--gi", type=int, default=0)
    p.add_argument("--half", type=int, default=0)
    p.add_argument("--voxels", type=int, default=32)
    p.add_argument("--shadow", default="none", help="shadow filter: none, pcf, pcss")
    a = p.parse_args(argv)
    scene, st = vn.Scene.load(a.snapshot)
    st.gi = bool(a.gi)
    st.voxel_resolution = a.voxels
    st.shadow_filter = a.shadow
    r = vn.Renderer()
    print("renderer: %s; module %s" % (r.info().get("renderer"), vn.__file__))
    for size in a.sizes.split(","):
        w, h = (int(v) for v in size.split("x"))
        walls, gpus, reads = [], [], []
        for _ in range(a.frames):
            kw = {"half": True} if a.half else {}
            t0 = time.perf_counter()
            _img, stats = r.render(scene, st, w, h, **kw)
            walls.append(1000.0 * (time.perf_counter() - t0))
            gpus.append(sum(stats["timings_ms"].values()))
            reads.append(stats["cpu_ms"].get("readback", 0.0))
        wall, gpu, read = (statistics.median(v[1:] if len(v) > 1 else v) for v in (walls, gpus, reads))
        print("%dx%d gi %d half %d: wall %.1f ms, GPU %.1f ms, wall/GPU %.2f, readback %.1f ms, "
              "wall-GPU %.1f ms (median of %d frames after the first)" % (
                  w, h, a.gi, a.half, wall, gpu, wall / gpu if gpu else 0.0, read, wall - gpu,
                  max(len(walls) - 1, 1)), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())

"""Soak benchmark (issue 10 item 7): many renders in one Blender process, RSS recorded.

    bin/vct-blender -b SCENE.blend --python benchmarks/soak.py -- [--renders 1000] \
        [--percentage 10] [--json OUT.json] [--edit] [--allocator-stats] [--tracemalloc N] [--max-seconds S]

Each iteration renders the scene with bpy.ops.render.render (F12's path: export, native render,
read-back into Blender's result); with --edit every iteration also moves a light and changes a
material colour first, so export and upload run each time. Records the process's resident set
(VmRSS, /proc/self/status) after each render: on llvmpipe the GPU's memory is in it too; on a GPU
`vct_native`'s memory_bytes (what it allocated) is the reference. Prints a summary and the growth
from the end of the first 10 % of renders (warm-up: caches, shaders) to the end. Edits in the
interactive viewport (a Blender window under Xvfb): benchmarks/soak_viewport.py.

--allocator-stats also records after each render what tells a leak from allocator retention:
jemalloc's stats.allocated (bytes the process's malloc calls hold), stats.active, stats.resident
and stats.mapped (Debian's Blender links libjemalloc.so.2, so every malloc of the process, Mesa's
llvmpipe "GPU" memory and Python's included, goes through it; mallctl is looked up in the process
with ctypes, and where it is missing that is said once and null recorded), Python's
sys.getallocatedblocks() and gc object count, the number of bpy.data meshes, images, materials,
objects and lights, and the renderer's memory_bytes of the last F12 (addon/engine.py keeps it in
viewport.LAST_FINAL_STATS). At the end it purges jemalloc's dirty pages (arena.<all>.purge) and
records VmRSS and stats.resident again: what that gives back was retained, not leaked.
--gc-collect runs gc.collect() after each render, before the samples: what Python growth is left
is held, not garbage in reference cycles waiting for the oldest generation's collection.
--tracemalloc N starts tracemalloc after the warm-up, snapshots after render N of the rest and
at the end, and prints/records the top 10 lines by growth (slow: use a few dozen renders).
"""
import argparse
import ctypes
import gc
import json
import sys
import time

import bpy


def rss_mib():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return float("nan")


class Jemalloc:
    """jemalloc's mallctl, found in this process (Blender links libjemalloc.so.2); None where absent."""

    STATS = ("allocated", "active", "resident", "mapped", "retained")

    def __init__(self):
        self.mallctl = None
        try:
            fn = ctypes.CDLL(None).mallctl
        except (AttributeError, OSError):
            print("VCT_SOAK: jemalloc's mallctl is not in this process: allocator stats are null",
                  flush=True)
            return
        fn.restype = ctypes.c_int
        fn.argtypes = [ctypes.c_char_p, ctypes.c_void_p, ctypes.POINTER(ctypes.c_size_t),
                       ctypes.c_void_p, ctypes.c_size_t]
        self.mallctl = fn

    def _size(self, name):
        v, n = ctypes.c_size_t(0), ctypes.c_size_t(ctypes.sizeof(ctypes.c_size_t))
        rc = self.mallctl(name.encode(), ctypes.byref(v), ctypes.byref(n), None, 0)
        return v.value if rc == 0 else None

    def stats(self):
        """stats.* in bytes after refreshing jemalloc's cached statistics (the "epoch" mallctl)."""
        if self.mallctl is None:
            return {k: None for k in self.STATS}
        new, old, n = ctypes.c_uint64(1), ctypes.c_uint64(0), ctypes.c_size_t(8)
        self.mallctl(b"epoch", ctypes.byref(old), ctypes.byref(n), ctypes.byref(new), 8)
        return {k: self._size("stats." + k) for k in self.STATS}

    def purge(self):
        """Give every arena's unused dirty pages back to the system (MALLCTL_ARENAS_ALL = 4096)."""
        if self.mallctl is None:
            return None
        return self.mallctl(b"arena.4096.purge", None, None, None, 0)


def bpy_counts():
    d = bpy.data
    return {"meshes": len(d.meshes), "images": len(d.images), "materials": len(d.materials),
            "objects": len(d.objects), "lights": len(d.lights), "node_groups": len(d.node_groups)}


def fit_slope(ys):
    """Least-squares slope of ys against their index (per render)."""
    n = len(ys)
    if n < 2:
        return None
    mx, my = (n - 1) / 2.0, sum(ys) / n
    sxx = sum((i - mx) ** 2 for i in range(n))
    return sum((i - mx) * (y - my) for i, y in enumerate(ys)) / sxx


def summary(series, warm):
    """first / after warm-up / last / max / growth after warm-up / slope per render (after it)."""
    if not series or any(v is None for v in series):
        return None
    return {"first": series[0], "after_warmup": series[warm - 1], "last": series[-1],
            "max": max(series), "growth_after_warmup": series[-1] / series[warm - 1] - 1.0
            if series[warm - 1] else None, "slope_per_render": fit_slope(series[warm - 1:])}


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser()
    p.add_argument("--renders", type=int, default=1000)
    p.add_argument("--percentage", type=int, default=10)
    p.add_argument("--json", default=None)
    p.add_argument("--edit", action="store_true")
    p.add_argument("--allocator-stats", action="store_true")
    p.add_argument("--tracemalloc", type=int, default=0, metavar="N")
    p.add_argument("--gc-collect", action="store_true",
                   help="gc.collect() after each render, before the samples (garbage in cycles vs held)")
    p.add_argument("--max-seconds", type=float, default=0.0,
                   help="stop after this many seconds of rendering (a shared, slow machine)")
    a = p.parse_args(argv)
    from vct import viewport  # the add-on: its last F12's stats
    je = Jemalloc() if a.allocator_stats else None
    alloc = {k: [] for k in ("je_" + s for s in Jemalloc.STATS)}
    py_blocks, gc_objects, bpy_data, memory_bytes = [], [], [], []
    snaps = []
    scene = bpy.context.scene
    scene.render.engine = 'VCT'
    scene.render.resolution_percentage = a.percentage
    light = next((o for o in scene.objects if o.type == 'LIGHT'), None)
    mat = next((m for m in bpy.data.materials if m.use_nodes), None)
    rss, times = [], []
    t_start = time.perf_counter()
    for i in range(a.renders):
        if a.max_seconds and time.perf_counter() - t_start > a.max_seconds:
            break
        if a.edit:
            if light is not None:
                light.location.x += 0.01 if i % 2 == 0 else -0.01
            if mat is not None:
                node = mat.node_tree.nodes.get("Principled BSDF")
                if node is not None:
                    node.inputs[0].default_value = (0.5 + 0.3 * (i % 2), 0.5, 0.5, 1.0)
        t0 = time.perf_counter()
        bpy.ops.render.render()
        times.append(time.perf_counter() - t0)
        if a.gc_collect:
            gc.collect()
        rss.append(rss_mib())
        warm = max(1, a.renders // 10)   # the planned warm-up (tracemalloc starts after it)
        if je is not None:
            for k, v in je.stats().items():
                alloc["je_" + k].append(v)
            py_blocks.append(sys.getallocatedblocks())
            gc_objects.append(len(gc.get_objects()))
            bpy_data.append(bpy_counts())
            mb = viewport.LAST_FINAL_STATS.get("memory_bytes")
            memory_bytes.append(sum(mb.values()) if mb else None)
        if a.tracemalloc:
            import tracemalloc
            if i + 1 == warm:
                tracemalloc.start(8)
            elif i + 1 == warm + a.tracemalloc:
                snaps.append((i + 1, tracemalloc.take_snapshot()))
    n = len(rss)
    if len(snaps) == 1 and n > snaps[0][0]:
        import tracemalloc
        snaps.append((n, tracemalloc.take_snapshot()))
        tracemalloc_overhead = tracemalloc.get_tracemalloc_memory()
        tracemalloc.stop()
    warm = max(1, n // 10)
    out = {"renders": n, "renders_requested": a.renders, "gc_collect": a.gc_collect, "edit": a.edit, "percentage": a.percentage,
           "rss_mib_first": rss[0], "rss_mib_after_warmup": rss[warm - 1], "rss_mib_last": rss[-1],
           "rss_mib_max": max(rss), "growth_after_warmup": rss[-1] / rss[warm - 1] - 1.0,
           "render_s_median": sorted(times)[len(times) // 2], "rss_mib": rss}
    if je is not None:
        out["summary"] = {"rss_mib": summary(rss, warm)}
        out["summary"].update({k: summary(v, warm) for k, v in alloc.items()})
        out["summary"]["py_allocated_blocks"] = summary(py_blocks, warm)
        out["summary"]["gc_objects"] = summary(gc_objects, warm)
        out["summary"]["memory_bytes"] = summary(memory_bytes, warm)
        out.update(alloc)
        out.update({"py_allocated_blocks": py_blocks, "gc_objects": gc_objects,
                    "memory_bytes": memory_bytes, "bpy_data_first": bpy_data[0],
                    "bpy_data_last": bpy_data[-1],
                    "bpy_data_constant": all(d == bpy_data[0] for d in bpy_data)})
        if je.mallctl is not None:
            gc.collect()
            before = {"rss_mib": rss_mib(), **{"je_" + k: v for k, v in je.stats().items()}}
            rc = je.purge()
            after = {"rss_mib": rss_mib(), **{"je_" + k: v for k, v in je.stats().items()}}
            out["purge"] = {"rc": rc, "before": before, "after": after}
    if len(snaps) == 2:
        (n0, s0), (n1, s1) = snaps
        top = s1.compare_to(s0, "lineno")[:10]
        out["tracemalloc"] = {"renders": [n0, n1], "overhead_bytes": tracemalloc_overhead, "traced_bytes_growth": sum(
            d.size_diff for d in s1.compare_to(s0, "filename")),
            "top10": [{"where": str(d.traceback[0]), "size_diff": d.size_diff,
                       "count_diff": d.count_diff, "size": d.size} for d in top]}
        for d in top:
            print("VCT_SOAK_TRACEMALLOC %s" % d, flush=True)
    print("VCT_SOAK %s" % json.dumps({k: v for k, v in out.items() if not isinstance(v, list)}),
          flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(out, f, indent=1)


main()

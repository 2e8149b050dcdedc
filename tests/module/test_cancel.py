"""Cancellation (issue 10 item 3): Renderer.cancel() from another thread stops a still render
within one band of the deferred pass (128 rows) or one voxel pass, and the next render is whole
and the same as if nothing had been cancelled. Goal from the issue: Esc / Ctrl-C stops a 4K
render within 1 s on llvmpipe."""
import threading
import time

import numpy as np
import pytest
from native_scene import settings, vn
from test_gi import cornell


def slow_still():
    # every pixel traced with 16 cones: tens of seconds at 3840 x 2160 on llvmpipe
    return settings(voxel_resolution=32, diffuse_cones=16, bounces=2, gi_subsample=1, emittance_mode="hdr")


def test_cancel_stops_a_4k_still_within_a_second(renderer):
    scene = cornell()
    renderer.render(scene, settings(voxel_resolution=32), 16, 16)  # shaders built, scene uploaded
    done = {}

    def work():
        t0 = time.perf_counter()
        try:
            renderer.render(scene, slow_still(), 3840, 2160)
            done["result"] = "finished"
        except vn.Cancelled:
            done["result"] = "cancelled"
        done["t"] = time.perf_counter() - t0

    th = threading.Thread(target=work)
    th.start()
    time.sleep(1.5)
    t_cancel = time.perf_counter()
    renderer.cancel()
    th.join(timeout=60)
    latency = time.perf_counter() - t_cancel
    assert done.get("result") == "cancelled", done
    assert latency < 1.0, latency
    print("cancel latency %.2f s (render ran %.2f s)" % (latency, done["t"]))


def test_after_a_cancel_the_next_render_is_complete_and_unchanged(renderer):
    scene = cornell()
    st = settings(voxel_resolution=32, bounces=3, emittance_mode="hdr", gi_subsample=2)
    ref, _ = vn.Renderer().render(cornell(), st, 256, 256)  # a renderer that never cancelled
    timer = threading.Timer(0.05, renderer.cancel)
    timer.start()
    with pytest.raises(vn.Cancelled):
        # big enough to still be running after 50 ms
        renderer.render(scene, slow_still(), 2048, 2048)
    timer.join()
    img, stats = renderer.render(scene, st, 256, 256)
    assert stats["rasterized"] and stats["gbuffer_drawn"] and stats["gathered"]
    assert np.array_equal(img, ref)


def test_a_cancel_between_renders_is_forgotten(renderer):
    renderer.cancel()   # nothing in flight: the next render is not affected
    img, _ = renderer.render(cornell(), settings(voxel_resolution=16), 32, 32)
    assert np.isfinite(img).all() and img[..., :3].max() > 0

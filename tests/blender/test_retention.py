"""Nothing of an F12 render stays alive in Python after it (issue 10 item 7, soak).

Blender 3.4 never releases the Python object of a mesh that a modifier stack evaluated once the
add-on has read it (``Object.data`` of the evaluated object): every F12 left one per modified
object behind (docs/performance.md "One small retention"). The goal is zero objects retained per
render; the count of objects Python's collector tracks after ``gc.collect()`` is the measure.
"""
import os

import pytest

from blender_util import HELPERS, requires_blender, requires_native, run_blender

SCRIPT = os.path.join(HELPERS, "gc_retention.py")
WARMUP, RENDERS = 2, 8


def gc_counts(tmp_path, engine):
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1", "--python", SCRIPT,
                       "--", engine, str(WARMUP), str(RENDERS)], env={"TMPDIR": str(tmp_path)})
    run.assert_clean()
    lines = run.json_lines("VCT_GC_RETENTION")
    assert len(lines) == 1, run.output
    assert len(lines[0]["counts"]) == RENDERS, lines
    return lines[0]


@requires_blender
@requires_native
def test_f12_renders_retain_no_python_objects(tmp_path):
    """8 F12 renders after 2 of warm-up (the first render fills caches: the renderer, shaders,
    imported modules), on a scene of 5 objects with modifiers. The bound is the goal, zero per
    render, plus what one-off growth after the warm-up we measured: none (the count was the same
    after every measured render, Blender 3.4.1 and the 4.5.17 wheel, 2026-12-20); 2 objects in
    all is allowed, less than one a render, while the retention this guards against was 5 a
    render (35 over the 8 on 3.4.1 with the add-on before the fix: one per modified object;
    4.5.17 frees those objects itself, so there the test guards the add-on's own objects)."""
    res = gc_counts(tmp_path, 'VCT')
    counts = res["counts"]
    assert counts[-1] - counts[0] <= 2, res

"""Which Blender the Blender-level tests run (tests/blender, tests/cycles).

    VCT_BLENDER unset or 3.x   Debian's blender (or $BLENDER): everything, GUI tests under Xvfb
    VCT_BLENDER=4.5.17 | 5.0.1 a bpy wheel from PyPI, through bin/bpy-blender and the venv that
                               scripts/setup-bpy.sh made: the background tests only

    scripts/test-bpy.sh 4.5.17   runs the background suite on one wheel.

The choice is made here, once, by pointing $BLENDER at the stand-in: every test and helper runs
Blender through $BLENDER (bin/vct-blender, crosscheck.py, radiometry, ...).
"""
import os

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
VCT_BLENDER = os.environ.get("VCT_BLENDER", "").strip()
WHEEL = bool(VCT_BLENDER) and not VCT_BLENDER.startswith("3.")
if WHEEL:
    os.environ["BLENDER"] = os.path.join(REPO, "bin", "bpy-blender")
    # Resolved now: tests that sandbox HOME must still find the venv.
    os.environ.setdefault("VCT_BPY_PYTHON", os.path.join(
        os.environ.get("VCT_CACHE", os.path.expanduser("~/.cache/vct")),
        "bpy-" + VCT_BLENDER, "bin", "python"))

# Tests that need Blender's GUI (Xvfb): the wheel is Blender without windows.
GUI_ONLY = {"test_interactive.py", "test_viewport.py"}
# Tests against the committed full-GI Cycles references, which are renders of Blender 3.4's
# Cycles (tests/cycles/references/). References of another version go to references/<version>/;
# rendering them takes ~20 min per version (8192 spp), so none are committed for the wheels yet.
GI_REFERENCE_FIXTURE = "results"


def pytest_report_header(config):
    return "VCT Blender: %s (%s)" % (VCT_BLENDER or "3.4 (Debian)",
                                     os.environ.get("BLENDER", "blender on PATH"))


def pytest_collection_modifyitems(config, items):
    if not WHEEL:
        return
    gui = pytest.mark.skip(reason="bpy %s wheel: no GUI (tests under Xvfb run on Blender 3.4)"
                           % VCT_BLENDER)
    refs = os.path.join(REPO, "tests", "cycles", "references", VCT_BLENDER)
    no_refs = pytest.mark.skip(reason="no full-GI Cycles references of bpy %s in %s (render them "
                               "with tests/cycles/gi_reference.py, ~20 min each)" % (VCT_BLENDER, refs))
    for item in items:
        name = os.path.basename(str(item.fspath))
        if name in GUI_ONLY:
            item.add_marker(gui)
        elif not os.path.isdir(refs) and (
                name == "test_gi_convergence.py"
                or (name == "test_gi_vs_cycles.py" and GI_REFERENCE_FIXTURE in item.fixturenames)):
            item.add_marker(no_refs)

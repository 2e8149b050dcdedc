"""Export unit tests: the files in inside/ run under pytest inside Blender, one Blender each."""

import glob
import os

import pytest

from blender_util import HELPERS, HERE, pytest_site, requires_blender, run_blender

INSIDE = os.path.join(HERE, "inside")
FILES = sorted(os.path.basename(p) for p in glob.glob(os.path.join(INSIDE, "test_*.py")))


@requires_blender
@pytest.mark.parametrize("name", FILES)
def test_inside_blender(name):
    run = run_blender(
        ["-b", "--factory-startup", "--python-exit-code", "1",
         "--python", os.path.join(HELPERS, "run_pytest.py"), "--",
         os.path.join(INSIDE, name), "-q", "-rs", "-p", "no:cacheprovider",
         "--rootdir", INSIDE, "--confcutdir", INSIDE],
        env={"VCT_PYTEST_SITE": pytest_site()}, timeout=600)
    print(run.output)
    assert run.returncode == 0, run.output

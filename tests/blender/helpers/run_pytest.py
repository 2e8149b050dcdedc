"""Run pytest inside Blender (the tests in ../inside import bpy and the add-on).

    vct-blender -b --factory-startup --python run_pytest.py -- PYTEST_ARGS...

Blender's Python may lack pytest; VCT_PYTEST_SITE names a directory that holds it.
The exit code is pytest's.
"""

import os
import sys

try:
    import pytest
except ImportError:
    site = os.environ.get("VCT_PYTEST_SITE")
    if not site:
        raise
    sys.path.append(site)
    import pytest

argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
sys.exit(int(pytest.main(argv)))

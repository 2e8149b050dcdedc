"""Blender-level tests: each test runs Blender as a subprocess through bin/vct-blender.

Run with the system Python (it has numpy and pytest):  /usr/bin/python3 -m pytest tests/blender
Tests that render need the native module in build/python; they are skipped, saying so, only when
it has not been built. helpers/ and inside/ hold scripts that run inside Blender.
"""

# Scripts executed inside Blender, not collected by the outer pytest.
collect_ignore = ["inside", "helpers"]

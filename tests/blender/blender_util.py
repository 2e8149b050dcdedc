"""Helpers of the Blender-level tests: run Blender through bin/vct-blender, read images."""

import glob
import json
import os
import shutil
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
VCT_BLENDER = os.path.join(REPO, "bin", "vct-blender")
HELPERS = os.path.join(HERE, "helpers")
NATIVE_DIR = os.path.join(REPO, "build", "python")


def native_built():
    return bool(glob.glob(os.path.join(NATIVE_DIR, "vct_native*.so")))


requires_native = pytest.mark.skipif(
    not native_built(),
    reason="vct_native is not built: no %s/vct_native*.so "
           "(cmake -S . -B build && cmake --build build)" % NATIVE_DIR)

requires_blender = pytest.mark.skipif(shutil.which("blender") is None and "BLENDER" not in os.environ,
                                      reason="Blender is not installed (blender not on PATH)")


class BlenderRun:
    def __init__(self, proc):
        self.returncode = proc.returncode
        self.stdout = proc.stdout
        self.stderr = proc.stderr
        self.output = proc.stdout + proc.stderr

    def json_lines(self, tag):
        """Objects printed by a helper as 'TAG {json}' lines."""
        out = []
        for line in self.stdout.splitlines():
            if line.startswith(tag + " "):
                out.append(json.loads(line[len(tag) + 1:]))
        return out

    def assert_no_crash(self):
        """Blender ended by itself (exit code 0, or 1 after a render error) without a Python
        exception escaping or a signal."""
        assert self.returncode in (0, 1), self.output
        assert "Traceback" not in self.output, self.output
        assert "Segmentation fault" not in self.output, self.output

    def assert_clean(self):
        """Blender exited normally and no Python exception escaped."""
        assert self.returncode == 0, self.output
        assert "Traceback" not in self.output, self.output
        assert "Segmentation fault" not in self.output, self.output


def run_blender(args, timeout=300, env=None, cwd=None, wrapper=VCT_BLENDER, prefix=()):
    """Run ``bin/vct-blender ARGS`` (or ``prefix + [wrapper] + ARGS``) and return a BlenderRun."""
    full_env = dict(os.environ)
    full_env.setdefault("PYTHONDONTWRITEBYTECODE", "1")  # keep __pycache__ out of the checkout
    if env:
        full_env.update(env)
    proc = subprocess.run(list(prefix) + [wrapper] + list(args), capture_output=True, text=True,
                          timeout=timeout, env=full_env, cwd=cwd or REPO)
    return BlenderRun(proc)


def image_info(paths, reference=None, region=None, timeout=120):
    """Statistics of images (read by Blender) and, with ``reference``, their difference to it
    (or to its part at ``region`` = (x0, y0), counted from the bottom left)."""
    args = ["-b", "--factory-startup", "--python", os.path.join(HELPERS, "image_info.py"), "--"]
    if reference:
        args += ["--reference", reference]
        if region:
            args += ["--region", str(region[0]), str(region[1])]
    run = run_blender(args + list(paths), timeout=timeout)
    run.assert_clean()
    infos = run.json_lines("VCT_IMAGE_INFO")
    assert len(infos) == len(paths), run.output
    return infos


def pytest_site():
    """Directory holding the pytest package of this Python, for Blenders that lack pytest."""
    return os.path.dirname(os.path.dirname(os.path.abspath(pytest.__file__)))

"""The Blender 4.2+ extension (build/vct-extension.zip) installs from disk and renders.

The zip holds the add-on, blender_manifest.toml and vct_native as a wheel; Blender installs the
wheel into the extensions' site-packages, where addon/_native.py finds it. Runs on 4.2+ only (the
bpy wheels; Blender 3.4 has no extensions and installs build/vct-addon.zip, test_install.py).
"""
import os
import subprocess
import zipfile

import pytest

from blender_util import REPO, requires_blender, requires_native, run_blender

ZIP = os.path.join(REPO, "build", "vct-extension.zip")
WHEEL = bool(os.environ.get("VCT_BLENDER")) and not os.environ["VCT_BLENDER"].startswith("3.")
requires_extensions = pytest.mark.skipif(not WHEEL, reason="extensions are Blender 4.2+ (a bpy wheel)")


def build_zip():
    subprocess.run(["cmake", "--build", os.path.join(REPO, "build"), "--target", "extension_zip"],
                   check=True, capture_output=True, timeout=600)
    return ZIP


@requires_native
def test_extension_zip_holds_manifest_addon_and_wheel():
    names = zipfile.ZipFile(build_zip()).namelist()
    assert "blender_manifest.toml" in names and "__init__.py" in names and "engine.py" in names
    wheels = [n for n in names if n.startswith("wheels/") and n.endswith(".whl")]
    assert len(wheels) == 1, names
    manifest = zipfile.ZipFile(ZIP).read("blender_manifest.toml").decode()
    assert './%s"' % wheels[0] in manifest
    inner = zipfile.ZipFile(zipfile.ZipFile(ZIP).open(wheels[0])).namelist()
    assert any(n.startswith("vct_native.cpython-") and n.endswith(".so") for n in inner), inner


@requires_blender
@requires_native
@requires_extensions
def test_extension_installs_from_disk_and_renders(tmp_path):
    zip_path = build_zip()
    env = {"HOME": str(tmp_path / "home"), "BLENDER_USER_CONFIG": str(tmp_path / "config"),
           "BLENDER_USER_SCRIPTS": str(tmp_path / "scripts"),
           "BLENDER_USER_EXTENSIONS": str(tmp_path / "extensions"),
           "TMPDIR": str(tmp_path), "VCT_NATIVE_PATH": str(tmp_path / "none")}
    wrapper = os.environ.get("BLENDER", "blender")
    install = run_blender(["-b", "--python-expr",
                           "import bpy\n"
                           "print('VCT_INSTALL', bpy.ops.extensions.package_install_files("
                           "filepath=%r, repo='user_default', enable_on_install=True))\n"
                           "bpy.ops.wm.save_userpref()\n" % zip_path],
                          env=env, wrapper=wrapper)
    install.assert_clean()
    assert "VCT_INSTALL {'FINISHED'}" in install.stdout, install.output
    # A plain Blender (no wrapper, no --factory-startup): the saved preferences enable it.
    run = run_blender(["-b", "--python-expr",
                       "import bpy, sys\n"
                       "print('VCT_ADDONS', sorted(bpy.context.preferences.addons.keys()))\n",
                       "-E", "VCT", "-o", str(tmp_path / "frame_####"), "-F", "PNG", "-f", "1",
                       "--python-expr",
                       "import sys; print('VCT_NATIVE_FILE', sys.modules['vct_native'].__file__)"],
                      env=env, wrapper=wrapper)
    run.assert_clean()
    assert "bl_ext.user_default.vct" in run.stdout, run.output
    line = next(l for l in run.stdout.splitlines() if l.startswith("VCT_NATIVE_FILE"))
    assert str(tmp_path / "extensions") in line and "site-packages" in line, line
    assert (tmp_path / "frame_0001.png").is_file(), run.output

"""bin/vct-install-addon: the zip installs into a Blender user's preferences and renders."""

import os
import subprocess
import zipfile

from blender_util import REPO, native_built, requires_blender, requires_native, run_blender

INSTALL = os.path.join(REPO, "bin", "vct-install-addon")


def sandbox(tmp_path):
    """A Blender user (config and scripts) inside tmp_path."""
    return {"HOME": str(tmp_path / "home"),
            "BLENDER_USER_CONFIG": str(tmp_path / "config"),
            "BLENDER_USER_SCRIPTS": str(tmp_path / "scripts"),
            "TMPDIR": str(tmp_path)}


def test_zip_holds_the_addon_and_the_native_module(tmp_path):
    out = tmp_path / "vct-addon.zip"
    subprocess.run([INSTALL, "--output", str(out), "--allow-missing-native"], check=True)
    names = zipfile.ZipFile(out).namelist()
    for f in ("vct/__init__.py", "vct/engine.py", "vct/export/mesh.py", "vct/_native.py"):
        assert f in names
    assert not any("__pycache__" in n for n in names)
    assert any(n.startswith("vct/native/vct_native") for n in names) == native_built()


@requires_blender
@requires_native
def test_installed_addon_renders_from_the_users_preferences(tmp_path):
    env = dict(os.environ, **sandbox(tmp_path))
    env.pop("VCT_NATIVE_PATH", None)
    out = tmp_path / "vct-addon.zip"
    proc = subprocess.run([INSTALL, "--output", str(out), "--install"], env=env,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "installed and enabled: (True, True)" in proc.stdout, proc.stdout + proc.stderr
    installed = tmp_path / "scripts" / "addons" / "vct"
    assert (installed / "__init__.py").is_file()

    # Plain Blender, no wrapper and no --factory-startup: the saved preferences enable VCT.
    run = run_blender(["-b", "--python-expr",
                       "import vct, vct._native as n; print('VCT_FROM', vct.__file__, n.find())",
                       "-E", "VCT", "-o", str(tmp_path / "frame_####"), "-F", "PNG", "-f", "1"],
                      env=sandbox(tmp_path) | {"VCT_NATIVE_PATH": ""},
                      wrapper=os.environ.get("BLENDER", "blender"))
    run.assert_clean()
    line = next(l for l in run.stdout.splitlines() if l.startswith("VCT_FROM"))
    assert str(installed) in line and str(installed / "native") in line, line
    assert (tmp_path / "frame_0001.png").is_file(), run.output

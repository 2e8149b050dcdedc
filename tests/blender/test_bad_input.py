"""Bad scenes and broken installs give a report, an image where possible, and never a crash."""

import os
import shutil

import pytest

from blender_util import (HELPERS, REPO, image_info, requires_blender, requires_native,
                          run_blender)


def make_scene(tmp_path, kind):
    blend = str(tmp_path / (kind + ".blend"))
    run_blender(["-b", "--factory-startup", "--python", os.path.join(HELPERS, "make_scene.py"),
                 "--", kind, blend]).assert_clean()
    return blend


def render(tmp_path, blend, env=None, **kw):
    full_env = {"TMPDIR": str(tmp_path)}
    full_env.update(env or {})
    run = run_blender(["-b", "--factory-startup", blend, "-E", "VCT",
                       "-o", str(tmp_path / "frame_####"), "-F", "OPEN_EXR", "-f", "1"],
                      env=full_env, **kw)
    return run, str(tmp_path / "frame_0001.exr")


def report_lines(run, level):
    return [line for line in run.output.splitlines() if line.startswith(level + ": VCT")]


@requires_blender
@requires_native
def test_nan_vertex_is_skipped_with_a_warning(tmp_path):
    run, path = render(tmp_path, make_scene(tmp_path, "nan_vertex"))
    run.assert_clean()
    warnings = report_lines(run, "Warning")
    assert len(warnings) == 1 and "non-finite" in warnings[0] and "Cube" in warnings[0], run.output
    info, = image_info([path])
    assert info["nan"] == 0 and info["inf"] == 0


@requires_blender
@requires_native
def test_unsupported_materials_are_listed_once_and_render_grey(tmp_path):
    run, path = render(tmp_path, make_scene(tmp_path, "unsupported"))
    run.assert_clean()
    warnings = report_lines(run, "Warning")
    assert len(warnings) == 1, run.output
    assert "Glass" in warnings[0] and "Mixed" in warnings[0], warnings
    assert warnings[0].count("Glass (") == 1  # listed once though two objects use it
    info, = image_info([path])
    assert info["nan"] == 0 and info["max_rgb"] > 0.1


@requires_blender
def test_scene_without_camera_does_not_crash(tmp_path):
    run, path = render(tmp_path, make_scene(tmp_path, "no_camera"))
    # Blender refuses before calling the engine ("Cannot render, no camera", exit code 1).
    run.assert_no_crash()
    assert "no camera" in run.output.lower(), run.output
    assert not os.path.exists(path)


def render_with_copied_addon(tmp_path, native_files=None, python_expr=None):
    """Renders with a copy of the add-on away from the checkout (so that <repo>/build/python is
    not found) whose native/ folder holds `native_files` ({name: bytes}; None: no folder), and
    VCT_NATIVE_PATH pointing nowhere. Returns (run, addon folder, the VCT_NATIVE_PATH)."""
    scripts = tmp_path / "scripts"
    addon = scripts / "addons" / "vct"
    shutil.copytree(os.path.join(REPO, "addon"), addon,
                    ignore=shutil.ignore_patterns("__pycache__", "native"))
    if native_files is not None:
        (addon / "native").mkdir()
        for name, data in native_files.items():
            (addon / "native" / name).write_bytes(data)
    nowhere = tmp_path / "no_native_here"
    env = {"BLENDER_USER_SCRIPTS": str(scripts), "VCT_NATIVE_PATH": str(nowhere),
           "TMPDIR": str(tmp_path)}
    args = ["--addons", "vct", "-b", "--factory-startup"]
    if python_expr:
        args += ["--python-expr", python_expr]
    args += ["-E", "VCT", "-o", str(tmp_path / "frame_####"), "-f", "1"]
    run = run_blender(args, env=env, wrapper=os.environ.get("BLENDER", "blender"))
    run.assert_no_crash()  # an engine error makes `blender -b -f` exit with 1
    return run, addon, nowhere


@requires_blender
def test_missing_native_module_is_reported_with_the_paths_tried(tmp_path):
    run, addon, missing = render_with_copied_addon(tmp_path)
    errors = report_lines(run, "Error")
    assert errors and "cannot import the native renderer module" in errors[0], run.output
    assert str(missing) in run.output
    assert str(addon / "native") in run.output


@requires_blender
def test_broken_native_module_is_reported_with_its_path(tmp_path):
    suffix = ".cpython-%d%d-x86_64-linux-gnu.so" % (3, 11)
    run, addon, _ = render_with_copied_addon(
        tmp_path, {"vct_native" + suffix: b"\x7fELF truncated"},
        "import importlib.machinery as m; print('VCT_SUFFIX', m.EXTENSION_SUFFIXES[0])")
    broken = addon / "native" / ("vct_native" + suffix)
    if "VCT_SUFFIX " + suffix not in run.output:
        pytest.skip("this Blender's Python is not CPython 3.11 on x86_64")
    errors = report_lines(run, "Error")
    assert errors and "cannot import the native renderer module" in errors[0], run.output
    assert str(broken) in run.output, run.output


@requires_blender
def test_native_module_for_another_python_names_the_mismatch(tmp_path):
    # A module of another CPython (3.13), as a Blender release on another Python would find.
    run, _, _ = render_with_copied_addon(
        tmp_path, {"vct_native.cpython-313-x86_64-linux-gnu.so": b"\x7fELF"},
        "import sys; print('VCT_PY %d.%d.%d' % sys.version_info[:3])")
    py = next(l.split()[1] for l in run.stdout.splitlines() if l.startswith("VCT_PY "))
    assert "vct_native.cpython-313-x86_64-linux-gnu.so is built for Python 3.13" in run.output, run.output
    assert "this Blender runs Python %s" % py in run.output, run.output


@requires_blender
@requires_native
@pytest.mark.parametrize("device,says", [("999", "VCT_EGL_DEVICE=999: only"),
                                         ("abc", "VCT_EGL_DEVICE='abc' is not valid"),
                                         ("-1", "VCT_EGL_DEVICE='-1' is not valid")])
def test_unusable_egl_device_is_reported(tmp_path, device, says):
    run, path = render(tmp_path, make_scene(tmp_path, "nan_vertex"),
                       env={"VCT_EGL_DEVICE": device})
    run.assert_no_crash()
    errors = report_lines(run, "Error")
    assert errors and "OpenGL context" in errors[0], run.output
    assert says in run.output, run.output   # the report's later lines name what was tried
    assert not os.path.exists(path)


@requires_blender
@requires_native
def test_features_vct_cannot_honour_are_named_in_one_warning(tmp_path):
    run, path = render(tmp_path, make_scene(tmp_path, "unsupported_features"))
    run.assert_clean()
    warnings = report_lines(run, "Warning")
    features = [w for w in warnings if "Not supported" in w]
    assert len(features) == 1, run.output
    assert "Motion blur" in features[0] and "Holdout (object 'Cube'" in features[0], features
    lights = [w for w in warnings if "Lights ignored" in w]
    assert len(lights) == 1 and "Darkness (negative power -50 W" in lights[0], run.output
    info, = image_info([path])
    assert info["nan"] == 0


@requires_blender
@requires_native
@pytest.mark.parametrize("kind,what", [("mesh_camera", "MESH"), ("empty_camera", "EMPTY")])
def test_an_object_that_is_not_a_camera_renders_with_the_default_lens(tmp_path, kind, what):
    """Blender lets any object be the scene camera; Cycles renders through its transform."""
    run, path = render(tmp_path, make_scene(tmp_path, kind))
    run.assert_clean()
    warnings = report_lines(run, "Warning")
    assert any(("is a %s object, not a camera" % what) in w for w in warnings), run.output
    info, = image_info([path])
    assert info["nan"] == 0 and info["inf"] == 0 and info["max_rgb"] > 0.05, info


@requires_blender
@requires_native
def test_camera_scaled_to_zero_is_reported_not_a_traceback(tmp_path):
    run, _path = render(tmp_path, make_scene(tmp_path, "zero_scale_camera"))
    run.assert_no_crash()
    assert "Traceback" not in run.output, run.output
    errors = report_lines(run, "Error")
    assert any("scaled to zero" in e for e in errors), run.output

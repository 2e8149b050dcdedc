"""Locate and import the compiled renderer module ``vct_native``.

Search order (first hit wins):
  1. the directory (or the .so file) named by the environment variable ``VCT_NATIVE_PATH``;
  2. ``<add-on dir>/native/``   -- the layout of ``build/vct-addon.zip`` installs;
  3. ``<repo>/build/python/``   -- a source checkout built with CMake;
  4. the installed wheel        -- the Blender 4.2+ extension (``build/vct-extension.zip``) ships
     vct_native as a wheel, which Blender installs into the extensions' site-packages directory.

The module is imported from an explicit file location, so a stray ``vct_native`` elsewhere on
``sys.path`` is never picked up by accident.
"""

import importlib.machinery
import importlib.util
import os
import sys

MODULE_NAME = "vct_native"

_ADDON_DIR = os.path.dirname(os.path.realpath(__file__))


def search_dirs():
    """The candidate locations, in search order, as (label, path) pairs."""
    dirs = []
    env = os.environ.get("VCT_NATIVE_PATH")
    if env:
        dirs.append(("VCT_NATIVE_PATH", os.path.dirname(env) if os.path.isfile(env) else env))
    dirs.append(("add-on", os.path.join(_ADDON_DIR, "native")))
    dirs.append(("build", os.path.join(os.path.dirname(_ADDON_DIR), "build", "python")))
    wheel = _installed_wheel_dir()
    if wheel:
        dirs.append(("extension wheel", wheel))
    unique, seen = [], set()
    for label, path in dirs:
        key = os.path.realpath(path)
        if key not in seen:
            seen.add(key)
            unique.append((label, path))
    return unique


def _installed_wheel_dir():
    """Directory of a vct_native installed as a wheel (an extension's wheels/), or None: only an
    extensions' site-packages counts, never any other vct_native on sys.path."""
    try:
        spec = importlib.util.find_spec(MODULE_NAME)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin:
        return None
    directory = os.path.dirname(spec.origin)
    parts = os.path.normpath(directory).split(os.sep)
    return directory if "extensions" in parts and "site-packages" in parts else None


def _find_extension(directory):
    """Path of a vct_native extension this Python can load inside ``directory``, or None."""
    if not os.path.isdir(directory):
        return None
    # EXTENSION_SUFFIXES lists the most specific ABI tag first (".cpython-311-x86_64-linux-gnu.so").
    for suffix in importlib.machinery.EXTENSION_SUFFIXES:
        path = os.path.join(directory, MODULE_NAME + suffix)
        if os.path.isfile(path):
            return path
    return None


def _other_builds(directory):
    """'vct_native' files in ``directory`` built for another Python, as (path, 'X.Y' or tag)."""
    import glob
    import re
    found = []
    for path in sorted(glob.glob(os.path.join(directory, MODULE_NAME + ".*"))):
        m = re.search(r"\.cpython-(\d)(\d+)-", os.path.basename(path))
        found.append((path, "%s.%s" % m.groups() if m else os.path.basename(path)[len(MODULE_NAME):]))
    return found


def find():
    """Path of the extension that ``load`` would import, or None."""
    for _label, directory in search_dirs():
        path = _find_extension(directory)
        if path:
            return path
    return None


def load():
    """Import and return ``vct_native``; ImportError names every path tried."""
    module = sys.modules.get(MODULE_NAME)
    if module is not None:
        return module

    tried = []
    for label, directory in search_dirs():
        path = _find_extension(directory)
        if path is None:
            others = _other_builds(directory) if os.path.isdir(directory) else []
            if others:
                tried.append("%s (%s): %s, but this Blender runs Python %s and needs %s%s" % (
                    directory, label, "; ".join("%s is built for Python %s" % (os.path.basename(p), v)
                                                for p, v in others),
                    "%d.%d.%d" % sys.version_info[:3], MODULE_NAME,
                    importlib.machinery.EXTENSION_SUFFIXES[0]))
            else:
                tried.append("%s (%s): no %s%s" % (
                    directory, label, MODULE_NAME, importlib.machinery.EXTENSION_SUFFIXES[0]))
            continue
        spec = importlib.util.spec_from_file_location(MODULE_NAME, path)
        try:
            module = importlib.util.module_from_spec(spec)  # dlopen happens here
            spec.loader.exec_module(module)
        except ImportError as ex:
            tried.append("%s (%s): %s" % (path, label, ex))
            continue
        sys.modules[MODULE_NAME] = module
        return module

    raise ImportError(
        "VCT: cannot import the native renderer module '%s' (Python %d.%d). Tried:\n  %s\n"
        "Build it for this Python with 'cmake -S <repo> -B <repo>/build "
        "-DPython3_EXECUTABLE=<python%d.%d> && cmake --build <repo>/build', "
        "or set VCT_NATIVE_PATH to the directory holding it." % (
            MODULE_NAME, sys.version_info[0], sys.version_info[1], "\n  ".join(tried),
            sys.version_info[0], sys.version_info[1]))

"""Pack the Blender 4.2+ extension: the add-on, extension/blender_manifest.toml, and the native
module as a wheel (what extensions ship compiled code as; Blender installs it into the extension's
site-packages).

    python3 cmake/extension_zip.py SRC_DIR MODULE.so OUT.zip

The wheel's name must be the one the manifest lists (checked here).
"""
import base64
import hashlib
import os
import re
import sys
import zipfile

src, module, out = sys.argv[1:4]
manifest_path = os.path.join(src, "extension", "blender_manifest.toml")
manifest = open(manifest_path, encoding="utf-8").read()
version = re.search(r'^version\s*=\s*"([^"]+)"', manifest, re.M).group(1)
m = re.search(r"\.cpython-(\d)(\d+)-x86_64-linux-gnu\.so$", module)
if not m:
    sys.exit("extension_zip: %s is not a CPython x86_64 Linux extension module" % module)
tag = "cp%s%s" % m.groups()
wheel_name = "vct_native-%s-%s-%s-linux_x86_64.whl" % (version, tag, tag)
if "./wheels/%s" % wheel_name not in manifest:
    sys.exit("extension_zip: %s lists no ./wheels/%s (module %s)" % (manifest_path, wheel_name, module))


def record_line(name, data):
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return "%s,sha256=%s,%d" % (name, digest, len(data))


def build_wheel():
    dist = "vct_native-%s.dist-info" % version
    files = {
        os.path.basename(module): open(module, "rb").read(),
        dist + "/METADATA": ("Metadata-Version: 2.1\nName: vct-native\nVersion: %s\n"
                             "Summary: VCT's native renderer (voxel cone tracing, OpenGL 4.5 via EGL)\n"
                             % version).encode(),
        dist + "/WHEEL": ("Wheel-Version: 1.0\nGenerator: vct cmake/extension_zip.py\n"
                          "Root-Is-Purelib: false\nTag: %s-%s-linux_x86_64\n" % (tag, tag)).encode(),
    }
    record = [record_line(n, d) for n, d in files.items()] + [dist + "/RECORD,,"]
    files[dist + "/RECORD"] = ("\n".join(record) + "\n").encode()
    path = os.path.join(os.path.dirname(out), wheel_name)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        for name, data in files.items():
            z.writestr(name, data)
    return path


wheel = build_wheel()
tmp = out + ".tmp"
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    z.writestr("blender_manifest.toml", manifest)
    addon = os.path.join(src, "addon")
    for root, dirs, files in os.walk(addon):
        dirs[:] = sorted(d for d in dirs if d not in ("__pycache__", "native") and not d.startswith("."))
        for name in sorted(files):
            if name.endswith((".pyc", ".pyo")) or name.startswith("."):
                continue
            path = os.path.join(root, name)
            z.write(path, os.path.relpath(path, addon))
    z.write(wheel, "wheels/" + wheel_name)
os.replace(tmp, out)
print("wrote %s (wheel %s)" % (out, wheel_name))

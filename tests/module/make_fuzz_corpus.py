"""Seed corpus for the snapshot loader's fuzzer (scripts/sanitize-and-fuzz.sh): real snapshots,
saved by vct_native itself, of the scenes the module tests build — meshes, materials with byte
and float textures, every light kind, both cameras.

    VCT_NATIVE_PATH=build/python /usr/bin/python3 tests/module/make_fuzz_corpus.py DIR
"""
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from native_scene import box, ortho_top_camera, plane_scene, settings, vn  # noqa: E402
from test_gi import cornell  # noqa: E402


def textured():
    s, _ = plane_scene(2.0)
    rgba8 = (np.random.default_rng(1).random((8, 8, 4)) * 255).astype(np.uint8)
    rgbaf = np.random.default_rng(2).random((4, 4, 4)).astype(np.float32)
    m = s.add_material(vn.Material(kd=(1, 1, 1), base_color_texture=rgba8, specular_texture=rgbaf,
                                   params_texture=rgba8, params_channels=7, alpha_threshold=0.5,
                                   uv_transform=((2, 0, 0.1), (0, 2, 0))))
    box(s, (-0.5, -0.5, 0.0), (0.5, 0.5, 1.0), m)
    s.add_light(vn.Light(position=(0, 0, 5), direction=(0, 0, -1), intensity=(3, 3, 3), distant=True,
                         ortho_extent=4.0))
    s.add_light(vn.Light(position=(1, 1, 3), intensity=(20, 20, 20), fov=math.radians(120),
                         cone_cos=math.cos(math.radians(50)), cone_smooth=0.1, radius=0.1))
    s.camera = ortho_top_camera(2.0)
    return s


def main(out):
    os.makedirs(out, exist_ok=True)
    scenes = {"cornell": (cornell(), settings()), "textured": (textured(), settings(emittance_mode="hdr")),
              "empty": (vn.Scene(), settings(gi=False))}
    for name, (scene, st) in scenes.items():
        scene.save(os.path.join(out, name + ".vctb"), st)
    print("wrote %d seeds to %s" % (len(scenes), out))


if __name__ == "__main__":
    main(sys.argv[1])

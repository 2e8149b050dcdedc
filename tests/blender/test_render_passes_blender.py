"""Render passes of a final render through Blender (View Layer > Passes), written as a multilayer
OpenEXR and read back with OpenImageIO.

What the passes must be comes from Blender: its composition rule (Combined = (DiffDir + DiffInd)
DiffCol + (GlossDir + GlossInd) GlossCol + Emit + Env), Cycles' Depth (distance along the view
axis, 1e10 where no surface is), the scene's geometry and its materials' Base Color.
"""

import os

import numpy as np
import pytest

from blender_util import requires_blender, requires_native, run_blender

# A camera 10 m above a 6 m plane (Base Color 0.2, 0.5, 0.7), looking straight down at the
# factory cube (2 m across, centred on the plane: its top face 9 m from the camera); every supported pass on, Mist too (which VCT
# does not render: it must say so).
SCENE = """
import bpy
s = bpy.context.scene
s.render.resolution_x, s.render.resolution_y, s.render.resolution_percentage = 96, 64, 100
s.vct.voxel_resolution = 32
cam = s.camera
cam.location, cam.rotation_euler = (0.0, 0.0, 10.0), (0.0, 0.0, 0.0)
bpy.ops.mesh.primitive_plane_add(size=6.0, location=(0.0, 0.0, 0.0))
plane = bpy.context.active_object
mat = bpy.data.materials.new("PlaneColour")
if bpy.app.version < (5, 0, 0):
    mat.use_nodes = True  # (5.0: always)
mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.2, 0.5, 0.7, 1.0)
plane.data.materials.append(mat)
im = s.render.image_settings
if hasattr(im, "media_type"):  # 5.0: multilayer images are a media type of their own
    im.media_type = 'MULTI_LAYER_IMAGE'
im.file_format = 'OPEN_EXR_MULTILAYER'
vl = bpy.context.view_layer
for prop in ("use_pass_z", "use_pass_normal", "use_pass_diffuse_direct", "use_pass_diffuse_indirect",
             "use_pass_diffuse_color", "use_pass_glossy_direct", "use_pass_glossy_indirect",
             "use_pass_glossy_color", "use_pass_emit", "use_pass_environment",
             "use_pass_ambient_occlusion", "use_pass_mist"):
    setattr(vl, prop, True)
"""

PASSES = ("Combined", "Depth", "Normal", "DiffDir", "DiffInd", "DiffCol", "GlossDir", "GlossInd",
          "GlossCol", "Emit", "Env", "AO")


def read_layers(path):
    """{pass name: float32 [H, W, C]} of a multilayer EXR ('ViewLayer.DiffDir.R', ...): one part
    with every channel (3.4, 4.5) or a part per pass (5.0)."""
    oiio = pytest.importorskip("OpenImageIO")
    layers = {}
    inp = oiio.ImageInput.open(path)
    assert inp, oiio.geterror()
    part = 0
    while inp.seek_subimage(part, 0):
        spec = inp.spec()
        pixels = inp.read_image(part, 0, 0, spec.nchannels, oiio.FLOAT)  # [H, W, C], row 0 = top
        for i, name in enumerate(spec.channelnames):
            parts = name.split(".")
            layers.setdefault(parts[-2], []).append((parts[-1], pixels[..., i]))
        part += 1
    inp.close()
    order = {c: k for k, c in enumerate("RGBAXYZ")}
    return {name: np.stack([a for _, a in sorted(chans, key=lambda c: order.get(c[0], 9))], axis=-1)
            for name, chans in layers.items()}


@requires_blender
@requires_native
def test_f12_writes_passes_that_compose_to_combined(tmp_path):
    args = ["-b", "--factory-startup", "--python-expr", SCENE, "-E", "VCT",
            "-o", str(tmp_path / "frame_####"), "-f", "1"]
    run = run_blender(args, env={"TMPDIR": str(tmp_path)})
    run.assert_clean()
    path = str(tmp_path / "frame_0001.exr")
    assert os.path.exists(path), run.output
    assert "render passes not supported, left empty: Mist" in run.output, run.output
    p = read_layers(path)
    assert set(PASSES) <= set(p), sorted(p)
    for name in PASSES:
        assert p[name].shape[:2] == (64, 96), (name, p[name].shape)
        assert np.isfinite(p[name]).all(), name
    assert p["Depth"].shape[2] == 1 and p["Normal"].shape[2] == 3 and p["DiffCol"].shape[2] == 3

    combined = p["Combined"][..., :3]
    rebuilt = ((p["DiffDir"] + p["DiffInd"]) * p["DiffCol"] + (p["GlossDir"] + p["GlossInd"]) * p["GlossCol"]
               + p["Emit"] + p["Env"])
    relmse = np.mean((rebuilt - combined) ** 2 / (combined ** 2 + 0.01))
    assert relmse < 1e-4, relmse
    assert p["DiffDir"].max() > 0.05 and p["DiffInd"].max() > 0.001 and p["GlossCol"].max() > 0.01

    depth = p["Depth"][..., 0]
    top, plane, background = (np.isclose(depth, 9.0, rtol=1e-3), np.isclose(depth, 10.0, rtol=1e-3),
                              depth == 1e10)
    assert (top | plane | background).mean() > 0.97  # (pixels on the cube's edges mix)
    assert top.sum() > 50 and plane.sum() > 500 and background.sum() > 200
    # Seen from straight above, the cube's top and the plane both face +Z.
    np.testing.assert_allclose(p["Normal"][top | plane], np.tile([0, 0, 1], ((top | plane).sum(), 1)), atol=1e-3)
    np.testing.assert_allclose(p["DiffCol"][plane], np.tile([0.2, 0.5, 0.7], (plane.sum(), 1)), atol=4e-3)
    np.testing.assert_allclose(p["DiffCol"][top], 0.8, atol=4e-3)  # the factory material
    assert (p["DiffCol"][background] == 0).all() and (p["Env"][background] > 0).all()
    assert (p["AO"][top] > 0.9).all()  # nothing above the cube's top


@requires_blender
@requires_native
def test_passes_under_a_debug_view_are_reported_not_filled(tmp_path):
    expr = SCENE + "s.vct.debug_view = 'ALBEDO'\n"
    args = ["-b", "--factory-startup", "--python-expr", expr, "-E", "VCT",
            "-o", str(tmp_path / "frame_####"), "-f", "1"]
    run = run_blender(args, env={"TMPDIR": str(tmp_path)})
    run.assert_clean()
    assert "render passes are left empty under Debug View 'ALBEDO'" in run.output, run.output
    assert os.path.exists(str(tmp_path / "frame_0001.exr")), run.output

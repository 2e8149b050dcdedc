"""Final renders through Blender's own command line and render operator."""

import os

import pytest

from blender_util import HELPERS, image_info, requires_blender, requires_native, run_blender

WORLD = 0.0509  # factory world: Background colour 0.0509, strength 1


def render_cli(tmp_path, *pre, blend=None, fmt="OPEN_EXR", ext="exr"):
    """`vct-blender -b --factory-startup [blend] PRE... -E VCT -o DIR/frame_#### -F FMT -f 1`."""
    tmp_path.mkdir(parents=True, exist_ok=True)
    args = ["-b", "--factory-startup"] + ([blend] if blend else []) + list(pre) + [
        "-E", "VCT", "-o", str(tmp_path / "frame_####"), "-F", fmt, "-f", "1"]
    run = run_blender(args, env={"TMPDIR": str(tmp_path)})
    return run, str(tmp_path / ("frame_0001." + ext))


@requires_blender
@requires_native
def test_default_cube_renders_from_the_command_line(tmp_path):
    run, path = render_cli(tmp_path)
    run.assert_clean()
    assert "Saved: '%s'" % path in run.output, run.output
    assert "Error" not in run.output, run.output
    info, = image_info([path])
    assert (info["width"], info["height"], info["channels"]) == (1920, 1080, 4)
    assert info["nan"] == 0 and info["inf"] == 0
    assert info["mean_alpha"] == pytest.approx(1.0)
    # The background is the world colour; the lit cube is brighter, but not absurdly.
    assert info["corner"][:3] == pytest.approx([WORLD] * 3, rel=0.05)
    assert 0.2 < info["max_rgb"] < 10.0, info
    assert WORLD < info["mean_rgb"][0] < 0.5, info


@requires_blender
@requires_native
def test_transparent_film_gives_zero_background_alpha(tmp_path):
    run, path = render_cli(tmp_path, "--python-expr",
                           "import bpy; r = bpy.context.scene.render; "
                           "r.film_transparent = True; r.resolution_percentage = 25")
    run.assert_clean()
    info, = image_info([path])
    assert (info["width"], info["height"]) == (480, 270)
    assert info["corner"][3] == pytest.approx(0.0)
    assert 0.0 < info["mean_alpha"] < 1.0


@requires_blender
@requires_native
@pytest.mark.parametrize("view", ["DIRECT", "AO", "INDIRECT_DIFFUSE", "INDIRECT_SPECULAR", "ALBEDO",
                                  "NORMAL", "DEPTH", "VOXEL_OPACITY", "VOXEL_EMITTANCE",
                                  "VOXEL_NORMAL"])
def test_debug_views_render_finite_images(tmp_path, view):
    run, path = render_cli(tmp_path, "--python-expr",
                           "import bpy; s = bpy.context.scene; s.render.engine = 'VCT'; "
                           "s.vct.debug_view = '%s'; s.render.resolution_percentage = 25" % view)
    run.assert_clean()
    info, = image_info([path])
    assert info["nan"] == 0 and info["inf"] == 0
    assert info["max_rgb"] > 0.0
    if view == "ALBEDO":  # the default cube's Principled Base Color, through kd
        assert info["centre"][:3] == pytest.approx([0.8] * 3, abs=0.01)


@requires_blender
@requires_native
def test_png_output(tmp_path):
    run, path = render_cli(tmp_path, "--python-expr",
                           "import bpy; bpy.context.scene.render.resolution_percentage = 25",
                           fmt="PNG", ext="png")
    run.assert_clean()
    info, = image_info([path])
    assert (info["width"], info["height"]) == (480, 270) and info["max_rgb"] > 0.1


@requires_blender
@requires_native
def test_renders_reuse_one_native_renderer(tmp_path):
    script = (
        "import bpy, sys\n"
        "bpy.context.scene.render.engine = 'VCT'\n"
        "bpy.context.scene.render.resolution_percentage = 10\n"
        "ids = []\n"
        "for _ in range(3):\n"
        "    assert 'FINISHED' in bpy.ops.render.render()\n"
        "    ids.append(id(getattr(sys.modules['vct_native'], '_vct_process_renderer')))\n"
        "print('VCT_RENDERER_IDS', len(set(ids)), len(ids))\n")
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1",
                       "--python-expr", script], env={"TMPDIR": str(tmp_path)})
    run.assert_clean()
    assert "VCT_RENDERER_IDS 1 3" in run.output, run.output


@requires_blender
@requires_native
def test_animation_frames_share_one_voxel_grid(tmp_path):
    """`-a` (docs/gi.md "Placing the grid"): the default cube moving 0.15 m along x changes the
    scene's bounds every frame; the animation's frames keep the first frame's grid (room to
    grow: coarser voxels than a still's), a still afterwards fits its own."""
    script = (
        "import bpy, sys\n"
        "sc = bpy.context.scene\n"
        "sc.render.engine = 'VCT'\n"
        "sc.render.resolution_percentage = 5\n"
        "cube = bpy.data.objects['Cube']\n"
        "for f, x in ((1, 0.0), (3, 0.15)):\n"
        "    cube.location.x = x\n"
        "    cube.keyframe_insert('location', frame=f)\n"
        "sc.frame_start, sc.frame_end = 1, 3\n"
        "sc.render.filepath = sys.argv[-1] + '/anim_####'\n"
        "grids = []\n"
        "def post(scene, *_):\n"
        "    g = sys.modules['vct_native']._vct_process_renderer.voxel_grid()\n"
        "    grids.append((g['voxel_size'], tuple(g['origin']), tuple(g['content_hi'])))\n"
        "bpy.app.handlers.render_post.append(post)\n"
        "assert 'FINISHED' in bpy.ops.render.render(animation=True)\n"
        "sc.frame_set(3)\n"
        "assert 'FINISHED' in bpy.ops.render.render()\n"
        "for g in grids:\n"
        "    print('VCT_GRID', repr(g))\n")
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1",
                       "--python-expr", script, "--", str(tmp_path)], env={"TMPDIR": str(tmp_path)})
    run.assert_clean()
    grids = [eval(line.split("VCT_GRID", 1)[1]) for line in run.output.splitlines() if "VCT_GRID" in line]
    assert len(grids) == 4, run.output
    anim, still = grids[:3], grids[3]
    # the content box follows the cube (+x side: 1, 1.075, 1.15 m), the grid does not move
    assert [round(g[2][0], 3) for g in anim] == [1.0, 1.075, 1.15], grids
    assert len({(g[0], g[1]) for g in anim}) == 1, grids
    assert still[2][0] == pytest.approx(1.15, abs=1e-4)
    assert still[0] < anim[0][0], grids


@requires_blender
@requires_native
def test_showcase_scene_renders_every_light_type(tmp_path):
    blend = str(tmp_path / "showcase.blend")
    run_blender(["-b", "--factory-startup", "--python", os.path.join(HELPERS, "make_scene.py"),
                 "--", "showcase", blend]).assert_clean()
    run, path = render_cli(tmp_path, blend=blend)
    run.assert_clean()
    assert "Warning" not in run.output and "Error" not in run.output, run.output
    info, = image_info([path])
    assert (info["width"], info["height"]) == (320, 180)
    assert info["nan"] == 0 and info["inf"] == 0
    # The orange cube in the middle is lit: red above green above blue.
    r, g, b, _ = info["centre"]
    assert r > g > b and r > 0.1, info


@requires_blender
@requires_native
@pytest.mark.parametrize("crop", [True, False])
def test_render_region_is_the_same_part_of_the_full_frame(tmp_path, crop):
    setup = "import bpy; r = bpy.context.scene.render; r.resolution_percentage = 25; "
    full, full_path = render_cli(tmp_path / "full", "--python-expr", setup)
    full.assert_clean()
    region, region_path = render_cli(
        tmp_path / "region", "--python-expr",
        setup + "r.use_border = True; r.use_crop_to_border = %s; r.border_min_x = 0.25; "
        "r.border_max_x = 0.75; r.border_min_y = 0.1; r.border_max_y = 0.6" % crop)
    region.assert_clean()
    # 480 x 270 frame: x in [120, 360), y in [27, 162); without crop Blender pads to full size.
    info, = image_info([region_path], reference=full_path, region=(120, 27) if crop else None)
    if crop:
        assert (info["width"], info["height"]) == (240, 135)
        assert info["diff"]["max"] < 1e-6, info
    else:
        assert (info["width"], info["height"]) == (480, 270)


MANY_LIGHTS = """
import bpy
s = bpy.context.scene
s.render.resolution_x = s.render.resolution_y = 32
s.render.resolution_percentage = 100
s.vct.shadow_map_size = 16
# (GI off: the shadow maps are the subject; with GI, voxelization lights each fragment with all
# 1401 lights, 81 s of this test's 83 s on llvmpipe: docs/reliability.md "Left open")
s.vct.gi = False
for i in range(1400):
    light = bpy.data.lights.new("Many.%04d" % i, 'POINT')
    light.energy = 10.0
    ob = bpy.data.objects.new("Many.%04d" % i, light)
    ob.location = (4.0 * (i % 40 - 20) / 20.0, 4.0 * (i // 40 - 17) / 17.0, 3.0)
    s.collection.objects.link(ob)
"""


LDR_CLIPS = """
import bpy
s = bpy.context.scene
s.render.resolution_x, s.render.resolution_y, s.render.resolution_percentage = 64, 36, 100
s.vct.emittance_mode = 'LDR'
light = bpy.data.objects['Light']
if %(emitter)r:
    bpy.data.objects.remove(light)
    mat = bpy.data.materials.new('Lamp')
    mat.use_nodes = True
    bsdf = mat.node_tree.nodes['Principled BSDF']
    next(i for i in bsdf.inputs if i.name in ('Emission', 'Emission Color')).default_value = (1, 1, 1, 1)
    bsdf.inputs['Emission Strength'].default_value = 50.0
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.5, location=(0, 0, 2))
    bpy.context.active_object.data.materials.append(mat)
else:  # a 10 W point light 5 cm over the cube: the export's estimate (0.2) misses it
    light.location = (0.0, 0.0, 1.05)
    light.data.energy = 10.0
"""


@requires_blender
@requires_native
@pytest.mark.parametrize("emitter", [True, False], ids=["named_by_the_export", "found_by_the_renderer"])
def test_ldr_clipping_is_reported_once(tmp_path, emitter):
    """LDR clips voxel radiance at 1. The export estimates it and names the emitter; the renderer
    reports what it clipped (a light near a surface, which the estimate misses). One warning
    either way: the renderer's is left out where the export's came under the same title."""
    run, path = render_cli(tmp_path, "--python-expr", LDR_CLIPS % {"emitter": emitter})
    run.assert_clean()
    assert "Saved: '%s'" % path in run.output, run.output
    lines = [l for l in run.output.splitlines() if "Emittance LDR clips radiance above 1" in l]
    assert len(lines) == 1, run.output
    if emitter:
        assert "emitter 'Lamp' at 50" in lines[0], lines[0]
    else:
        lit = float(lines[0].split("lit up to ")[1].split(" ")[0])
        assert lit > 10.0, lines[0]


@requires_blender
@requires_native
def test_more_light_frusta_than_the_gpu_has_layers_render_with_a_warning(tmp_path):
    """1400 point lights (8400 frusta, more than GL_MAX_ARRAY_TEXTURE_LAYERS on any GPU we know:
    2048 on llvmpipe and NVIDIA, 8192 on AMD) used to fail with GL_INVALID_VALUE; now the image
    comes with one warning in Blender's report that says what to change."""
    run, path = render_cli(tmp_path, "--python-expr", MANY_LIGHTS)
    run.assert_clean()
    assert "Saved: '%s'" % path in run.output, run.output
    warnings = [l for l in run.output.splitlines() if "Shadow maps:" in l]
    assert len(warnings) == 1, run.output
    assert "Many." in warnings[0] and "Shadow Map Size" in warnings[0], warnings[0]
    info, = image_info([path])
    assert info["nan"] == 0 and info["inf"] == 0
    assert info["mean_rgb"][0] > 0.0

"""Material mapping (docs/mapping.md): Principled / Diffuse / Emission / node-less -> Phong."""

import bpy
import numpy as np
import pytest

from conftest import (add_cube, depsgraph, image, image_node, principled_input, principled_material,
                      shader_material)
from vct.export import material as material_export
from vct.export.material import DEFAULT_MATERIAL, export_material, phong_exponent


@pytest.mark.parametrize("roughness, ns", [
    (0.0, 10000.0), (0.1, 10000.0), (0.3, 2 / 0.3 ** 4 - 2), (0.5, 30.0), (0.8, 2 / 0.8 ** 4 - 2),
    (1.0, 1.0),
])
def test_roughness_to_phong_exponent(roughness, ns):
    assert phong_exponent(roughness) == pytest.approx(ns)


def test_default_principled(empty_scene):
    mat, _ = principled_material()
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.kd == pytest.approx((0.8, 0.8, 0.8))
    assert desc.ks == pytest.approx((1, 1, 1))
    assert desc.f0 == pytest.approx(0.04)
    assert desc.ns == pytest.approx(30.0)
    assert desc.emission == (0, 0, 0)
    assert desc.base_color_texture is None and desc.normal_texture is None


def test_metallic_moves_base_colour_from_diffuse_to_specular(empty_scene):
    base = (1.0, 0.5, 0.2, 1.0)
    metal, _ = principled_material("Metal", **{"Base Color": base, "Metallic": 1.0})
    desc, _ = export_material(metal)
    assert desc.kd == pytest.approx((0, 0, 0))
    assert desc.ks == pytest.approx(base[:3])
    assert desc.f0 == pytest.approx(1.0)

    half, _ = principled_material("Half", **{"Base Color": base, "Metallic": 0.25,
                                             "Specular": 0.5, "Roughness": 0.3})
    desc, _ = export_material(half)
    assert desc.kd == pytest.approx(tuple(0.75 * c for c in base[:3]))
    assert desc.ks == pytest.approx(tuple(0.75 + 0.25 * c for c in base[:3]))
    assert desc.f0 == pytest.approx(0.75 * 0.04 + 0.25)
    assert desc.ns == pytest.approx(phong_exponent(0.3))


def test_specular_sets_f0(empty_scene):
    mat, _ = principled_material(Specular=1.0)
    assert export_material(mat)[0].f0 == pytest.approx(0.08)


def test_emission_is_colour_times_strength_clamped_to_half_float(empty_scene):
    mat, _ = principled_material(**{"Emission": (1.0, 0.5, 0.0, 1.0), "Emission Strength": 10.0})
    assert export_material(mat)[0].emission == pytest.approx((10.0, 5.0, 0.0))
    mat, _ = principled_material("Hot", **{"Emission": (1.0, 1.0, 1.0, 1.0),
                                           "Emission Strength": 1e6})
    assert export_material(mat)[0].emission == pytest.approx((65504.0,) * 3)


def test_base_colour_texture_of_a_byte_image_stays_srgb_for_the_gpu(empty_scene):
    mat, node = principled_material(Metallic=0.5)
    img = image("albedo", 4, 2, (0.5, 0.25, 1.0, 1.0))
    image_node(mat, img, node.inputs["Base Color"])
    desc, problems = export_material(mat)
    assert problems == []
    tex = desc.base_color_texture
    # 8-bit images stay bytes, sRGB-encoded, all the way to the GPU
    assert tex.shape == (2, 4, 4) and tex.dtype == np.uint8 and tex.flags.c_contiguous
    assert desc.base_color_srgb
    assert tex[0, 0] == pytest.approx((0.5 * 255, 0.25 * 255, 255, 255), abs=1)
    assert desc.kd == pytest.approx((0.5, 0.5, 0.5))  # (1 - metallic) times the texture


def test_float_image_is_linear_and_clamped(empty_scene):
    mat, node = principled_material()
    img = image("hdr", 2, 2, (2.0, 1e6, 0.25, 1.0), float_buffer=True)
    image_node(mat, img, node.inputs["Base Color"])
    desc, _ = export_material(mat)
    assert not desc.base_color_srgb
    assert desc.base_color_texture[1, 1] == pytest.approx((2.0, 65504.0, 0.25, 1.0))


def test_srgb_byte_image_is_decoded_where_the_gpu_does_not(empty_scene):
    img = image("srgb", 2, 2, (0.5, 0.5, 0.5, 1.0))
    px, srgb, downscaled = material_export.image_pixels(img)
    assert not srgb and downscaled is None and px.dtype == np.float32
    assert px[0, 0, 0] == pytest.approx(0.2140, abs=2e-3)  # sRGB 0.5 -> linear 0.214


def test_normal_map_node_gives_normal_texture_and_strength(empty_scene):
    mat, node = principled_material()
    tree = mat.node_tree
    nmap = tree.nodes.new("ShaderNodeNormalMap")
    nmap.inputs["Strength"].default_value = 0.7
    tree.links.new(nmap.outputs["Normal"], node.inputs["Normal"])
    img = image("normals", 2, 2, (0.5, 0.5, 1.0, 1.0), colorspace="Non-Color")
    image_node(mat, img, nmap.inputs["Color"])
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.normal_strength == pytest.approx(0.7)
    assert desc.normal_texture[0, 0] == pytest.approx((127.5, 127.5, 255, 255), abs=1)


def test_specular_texture(empty_scene):
    mat, node = principled_material()
    image_node(mat, image("spec", 2, 2, (0.3, 0.3, 0.3, 1.0), colorspace="Non-Color"),
               principled_input(node, "Specular"))
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.specular_texture is not None
    assert desc.f0 == pytest.approx(0.08)  # the texture scales ks; F0 is that of Specular = 1


def test_unsupported_inputs_are_reported_and_ignored(empty_scene):
    mat, node = principled_material(Roughness=0.2)
    image_node(mat, image("rough", 2, 2, (1, 1, 1, 1)), node.inputs["Roughness"])
    bump = mat.node_tree.nodes.new("ShaderNodeBump")
    mat.node_tree.links.new(bump.outputs["Normal"], node.inputs["Normal"])
    desc, problems = export_material(mat)
    assert desc.ns == pytest.approx(phong_exponent(0.2))
    assert any(p.startswith("Roughness") for p in problems)
    assert any("Bump" in p for p in problems)


def test_rgb_node_and_reroute_are_followed(empty_scene):
    mat, node = principled_material()
    tree = mat.node_tree
    rgb = tree.nodes.new("ShaderNodeRGB")
    rgb.outputs[0].default_value = (0.1, 0.2, 0.3, 1.0)
    reroute = tree.nodes.new("NodeReroute")
    tree.links.new(rgb.outputs[0], reroute.inputs[0])
    tree.links.new(reroute.outputs[0], node.inputs["Base Color"])
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.kd == pytest.approx((0.1, 0.2, 0.3))


def test_diffuse_bsdf(empty_scene):
    mat, node = shader_material("Diffuse", "ShaderNodeBsdfDiffuse")
    node.inputs["Color"].default_value = (0.2, 0.4, 0.6, 1.0)
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.kd == pytest.approx((0.2, 0.4, 0.6))
    assert desc.ks == (0, 0, 0)


def test_emission_shader(empty_scene):
    mat, node = shader_material("Lamp", "ShaderNodeEmission")
    node.inputs["Color"].default_value = (1.0, 0.5, 0.25, 1.0)
    node.inputs["Strength"].default_value = 4.0
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.emission == pytest.approx((4.0, 2.0, 1.0))
    assert desc.kd == (0, 0, 0) and desc.ks == (0, 0, 0)


@pytest.mark.parametrize("idname, label", [("ShaderNodeBsdfGlass", "Glass BSDF"),
                                           ("ShaderNodeMixShader", "Mix Shader")])
def test_unsupported_shader_falls_back_to_default_grey(empty_scene, idname, label):
    mat, _ = shader_material("Odd", idname)
    desc, problems = export_material(mat)
    assert desc is DEFAULT_MATERIAL
    assert desc.kd == (0.8, 0.8, 0.8)
    assert len(problems) == 1 and label in problems[0]


def test_material_output_without_surface_is_black(empty_scene):
    mat, _ = principled_material()
    tree = mat.node_tree
    for link in list(tree.links):
        tree.links.remove(link)
    desc, problems = export_material(mat)
    assert problems == [] and desc.kd == (0, 0, 0) and desc.ks == (0, 0, 0)


@pytest.mark.skipif(bpy.app.version >= (5, 0, 0),
                    reason="Blender 5.0 ignores use_nodes: see the test after this one")
def test_nodeless_material_uses_viewport_colours(empty_scene):
    mat = bpy.data.materials.new("Plain")
    mat.use_nodes = False
    mat.diffuse_color = (0.1, 0.2, 0.3, 1.0)
    mat.specular_intensity = 0.5
    mat.specular_color = (1.0, 1.0, 1.0)
    mat.roughness = 0.4
    mat.metallic = 0.0
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.kd == pytest.approx((0.1, 0.2, 0.3))
    assert desc.ks == pytest.approx((0.5, 0.5, 0.5))
    assert desc.ns == pytest.approx(phong_exponent(0.4))


def test_material_table_exports_each_material_once_and_reports_it_once(empty_scene):
    from vct.export.scene import Issues
    glass, _ = shader_material("Glass", "ShaderNodeBsdfGlass")
    plain, _ = principled_material("Plain")
    a = add_cube(empty_scene, "A")
    b = add_cube(empty_scene, "B", location=(3, 0, 0))
    for obj in (a, b):
        obj.data = obj.data.copy()
        obj.data.materials.clear()
        obj.data.materials.append(plain)
        obj.data.materials.append(glass)
    issues = Issues()
    table = material_export.MaterialTable(issues)
    dg = depsgraph()
    luts = [table.slot_lut(o.evaluated_get(dg)) for o in (a, b)]
    assert luts[0] == luts[1] == [1, 2]
    assert len(table.descs) == 3 and table.descs[0] is DEFAULT_MATERIAL
    messages = issues.messages()
    assert len(messages) == 1 and messages[0].count("Glass") == 2  # name + "Glass BSDF"


def test_object_without_material_slots_uses_the_default_material(empty_scene):
    from vct.export.scene import Issues
    obj = add_cube(empty_scene)
    obj.data.materials.clear()
    table = material_export.MaterialTable(Issues())
    assert table.slot_lut(obj) == [material_export.MaterialTable.DEFAULT_INDEX]


def test_material_descs_are_accepted_by_the_native_module(empty_scene, vn):
    mat, node = principled_material()
    image_node(mat, image("albedo", 4, 2, (0.5, 0.25, 1.0, 1.0)), node.inputs["Base Color"])
    desc, _ = export_material(mat)
    native = desc.to_native(vn)
    assert native.kd == pytest.approx(desc.kd)
    scene = vn.Scene()
    assert scene.add_material(native) == 0
    assert scene.add_material(DEFAULT_MATERIAL.to_native(vn)) == 1


V2 = bpy.app.version >= (4, 0, 0)


@pytest.mark.skipif(not V2, reason="Principled v2 (F0 from the IOR) is Blender 4.0+")
@pytest.mark.parametrize("ior, level", [(1.5, 0.5), (1.33, 0.5), (2.0, 1.0), (1.5, 0.0), (1.45, 0.8)])
def test_principled_v2_f0_comes_from_the_ior(empty_scene, ior, level):
    # Cycles 4.x (kernel/svm/closure.h): F0 = ((ior - 1) / (ior + 1))^2 * 2 * Specular IOR Level.
    mat, _ = principled_material(IOR=ior, **{"Specular IOR Level": level})
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.f0 == pytest.approx(((ior - 1) / (ior + 1)) ** 2 * 2 * level)


@pytest.mark.skipif(not V2, reason="Specular Tint is a colour from Blender 4.0")
def test_principled_v2_specular_tint_colours_the_dielectric_specular(empty_scene):
    mat, _ = principled_material(**{"Specular Tint": (1.0, 0.5, 0.25, 1.0), "Metallic": 0.0})
    assert export_material(mat)[0].ks == pytest.approx((1.0, 0.5, 0.25))


def test_coat_sheen_and_transmission_are_reported_as_unsupported(empty_scene):
    names = (("Coat Weight", "Sheen Weight", "Transmission Weight") if V2 else
             ("Clearcoat", "Sheen", "Transmission"))
    labels = ("Coat", "Sheen", "Transmission") if V2 else ("Clearcoat", "Sheen", "Transmission")
    mat, _ = principled_material(**{n: 0.5 for n in names})
    desc, problems = export_material(mat)
    for label in labels:
        assert any(p.startswith(label + " not supported") for p in problems), problems
    assert desc.f0 == pytest.approx(0.04)  # the rest of the node still maps


@pytest.mark.skipif(bpy.app.version < (5, 0, 0), reason="use_nodes is honoured before 5.0")
def test_use_nodes_off_still_renders_the_node_tree_on_5_0(empty_scene):
    # 5.0 deprecated Material.use_nodes: Cycles and EEVEE shade the node tree regardless.
    mat, _ = principled_material(**{"Base Color": (0.1, 0.2, 0.3, 1.0)})
    mat.use_nodes = False
    mat.diffuse_color = (0.9, 0.9, 0.9, 1.0)
    assert export_material(mat)[0].kd == pytest.approx((0.1, 0.2, 0.3))


def test_transmission_and_alpha_are_reported_as_rendering_opaque(empty_scene):
    transmission = "Transmission Weight" if V2 else "Transmission"
    mat, _ = principled_material(**{transmission: 1.0, "Alpha": 0.3})
    _desc, problems = export_material(mat)
    assert "Transmission not supported: renders opaque" in problems, problems
    assert "Alpha not supported: renders opaque" in problems, problems
    mat, node = principled_material()
    image_node(mat, image("mask", 2, 2, (1, 1, 1, 1)), node.inputs["Alpha"])
    assert any(p.startswith("Alpha not supported") for p in export_material(mat)[1])


def test_opaque_principled_reports_nothing(empty_scene):
    mat, _ = principled_material()
    assert export_material(mat)[1] == []


def test_volume_only_material_is_reported_as_opaque_black(empty_scene):
    mat, _ = shader_material("Fog", "ShaderNodeVolumePrincipled")
    tree = mat.node_tree
    node = next(n for n in tree.nodes if n.type == 'PRINCIPLED_VOLUME')
    out = tree.nodes["Material Output"]
    tree.links.remove(out.inputs["Surface"].links[0])
    tree.links.new(node.outputs[0], out.inputs["Volume"])
    desc, problems = export_material(mat)
    assert desc.kd == (0.0, 0.0, 0.0)
    assert len(problems) == 1 and "volume shader not supported" in problems[0], problems
    assert "opaque black" in problems[0]


def test_volume_beside_a_surface_is_reported_as_ignored(empty_scene):
    mat, node = principled_material()
    tree = mat.node_tree
    vol = tree.nodes.new("ShaderNodeVolumeAbsorption")
    tree.links.new(vol.outputs[0], tree.nodes["Material Output"].inputs["Volume"])
    desc, problems = export_material(mat)
    assert problems == ["'Volume Absorption' volume shader not supported: ignored"], problems


# --- large textures: bytes end to end, Max Texture Size (docs/mapping.md, "Textures") -----------

def srgb_encode(linear):
    """The sRGB transfer function (IEC 61966-2-1), written out here, not the exporter's."""
    linear = np.asarray(linear, dtype=np.float64)
    return np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)


def checker_image(name, width, height, colorspace=None):
    """Alternating black and white pixels, opaque."""
    img = bpy.data.images.new(name, width, height, alpha=True)
    if colorspace:
        img.colorspace_settings.name = colorspace
    px = np.zeros((height, width, 4), dtype=np.float32)
    px[..., 3] = 1.0
    px[(np.add.outer(np.arange(height), np.arange(width)) % 2) == 0, :3] = 1.0
    img.pixels.foreach_set(px.ravel())
    return img


def test_texture_larger_than_max_size_is_downscaled_in_linear_light(empty_scene):
    img = checker_image("Big Checker", 64, 32)
    px, srgb, before = material_export.image_pixels(img, keep_srgb=True, max_size=16)
    assert before == (64, 32) and px.shape == (8, 16, 4) and px.dtype == np.uint8 and srgb
    # half black, half white averages to linear 0.5, which sRGB encodes as 0.7354 (byte 188)
    assert np.abs(px[..., :3].astype(int) - round(255 * float(srgb_encode(0.5)))).max() <= 1
    assert (px[..., 3] == 255).all()


def test_non_colour_texture_is_averaged_as_it_is(empty_scene):
    img = checker_image("Data", 32, 32, colorspace="Non-Color")
    px, srgb, before = material_export.image_pixels(img, max_size=8)
    assert not srgb and before == (32, 32) and px.shape == (8, 8, 4)
    assert np.abs(px[..., :3].astype(int) - 128).max() <= 1   # (0 + 255) / 2


def test_texture_within_max_size_is_kept(empty_scene):
    img = checker_image("Small", 16, 8)
    px, _srgb, before = material_export.image_pixels(img, keep_srgb=True, max_size=16)
    assert before is None and px.shape == (8, 16, 4)
    assert px[0, 0, 0] == 255 and px[0, 1, 0] == 0   # row 0 = bottom, as Blender's pixels


def test_downscaled_texture_is_reported_once_naming_the_image(empty_scene):
    from vct.export.scene import Issues
    issues = Issues()
    table = material_export.MaterialTable(issues, max_texture_size=16)
    for name in ("A", "B"):
        mat, node = principled_material(name)
        image_node(mat, checker_image("Huge.png", 64, 64) if name == "A" else
                   bpy.data.images["Huge.png"], node.inputs["Base Color"])
        table.index(mat)
    lines = [l for l in issues.messages() if l.startswith("Textures downscaled")]
    assert lines == ["Textures downscaled to Max Texture Size: Huge.png (64 x 64 -> 16 x 16)"], \
        issues.messages()
    assert table.descs[1].base_color_texture.shape == (16, 16, 4)


def saved_png(tmp_path, img):
    path = str(tmp_path / (img.name + ".png"))
    img.filepath_raw = path
    img.file_format = 'PNG'
    img.save()
    loaded = bpy.data.images.load(path)
    loaded.colorspace_settings.name = img.colorspace_settings.name
    return loaded


def test_file_read_in_bands_equals_blenders_own_pixels(empty_scene, tmp_path, monkeypatch):
    """Unedited 8-bit files are read from disk (OpenImageIO) without Blender's float pixels;
    that must give exactly what Image.pixels gives."""
    pytest.importorskip("OpenImageIO")
    src = bpy.data.images.new("Gradient", 37, 300, alpha=True)
    px = np.random.default_rng(1).random((300, 37, 4), dtype=np.float32)
    px[..., 3] = np.round(px[..., 3])   # straight alpha 0 or 1: no premultiplication doubts
    src.pixels.foreach_set(px.ravel())
    img = saved_png(tmp_path, src)
    assert material_export._file_strips(img) is not None   # the file path is taken
    for keep_srgb, max_size in ((True, None), (True, 100), (False, None)):
        from_file = material_export.image_pixels(img, keep_srgb, max_size)
        with monkeypatch.context() as m:
            m.setattr(material_export, "_file_strips", lambda image: None)
            from_blender = material_export.image_pixels(img, keep_srgb, max_size)
        assert from_file[1:] == from_blender[1:]
        assert from_file[0].dtype == from_blender[0].dtype
        assert np.array_equal(from_file[0], from_blender[0]), (keep_srgb, max_size)


def test_textured_plane_renders_the_texture_colour(empty_scene, tmp_path, vn):
    """A plane filling an orthographic camera, its Base Color an sRGB PNG (left half one colour,
    right half another, 64 px wide, downscaled to 32): the Albedo view shows the texture's
    colours decoded by the sRGB formula."""
    from conftest import link
    from vct.engine import native_renderer
    from vct.export import export_scene, to_native
    scene = empty_scene
    left, right = (200, 40, 10), (20, 90, 230)
    src = bpy.data.images.new("Halves", 64, 64, alpha=True)
    px = np.ones((64, 64, 4), dtype=np.float32)
    px[:, :32, :3] = np.array(left) / 255.0
    px[:, 32:, :3] = np.array(right) / 255.0
    src.pixels.foreach_set(px.ravel())
    img = saved_png(tmp_path, src)
    mat, node = principled_material("Textured")
    image_node(mat, img, node.inputs["Base Color"])
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    bpy.context.active_object.data.materials.append(mat)
    cam = link(scene, bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam")))
    cam.data.type = 'ORTHO'
    cam.data.ortho_scale = 2.0
    cam.location = (0.0, 0.0, 3.0)
    scene.camera = cam
    scene.render.resolution_x = scene.render.resolution_y = 32
    scene.vct.max_texture_size = 32
    scene.vct.debug_view = 'ALBEDO'
    scene.vct.voxel_resolution = 16
    exported = export_scene(depsgraph())
    assert any("Halves.png (64 x 64 -> 32 x 32)" in l for l in exported.issues.messages())
    native_scene, settings = to_native(vn, exported)
    image, _stats = native_renderer(vn).render(native_scene, settings, 32, 32)
    expected = [((np.array(c) / 255.0 + 0.055) / 1.055) ** 2.4 for c in (left, right)]
    # away from the seam and the border (bilinear filtering, mip blending)
    assert image[4:28, 4:12, :3].mean(axis=(0, 1)) == pytest.approx(expected[0], abs=0.01)
    assert image[4:28, 20:28, :3].mean(axis=(0, 1)) == pytest.approx(expected[1], abs=0.01)

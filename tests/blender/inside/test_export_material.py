"""Material mapping (docs/mapping.md): Principled / Diffuse / Emission / node-less -> Phong."""

import bpy
import numpy as np
import pytest

from conftest import (add_cube, depsgraph, image, image_node, principled_input, principled_material, rad,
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
    noise = mat.node_tree.nodes.new("ShaderNodeTexNoise")
    mat.node_tree.links.new(noise.outputs["Fac"], node.inputs["Roughness"])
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


def test_transmission_is_reported_as_rendering_opaque(empty_scene):
    transmission = "Transmission Weight" if V2 else "Transmission"
    mat, _ = principled_material(**{transmission: 1.0})
    _desc, problems = export_material(mat)
    assert "Transmission not supported: renders opaque" in problems, problems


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
    """Unedited 8-bit files are read from disk (OpenImageIO, top row first) without Blender's
    float pixels; that must give exactly what Image.pixels gives, also where the height is not
    a multiple of the downscale factor (301 rows: factor 4 and 5 leave one row over)."""
    pytest.importorskip("OpenImageIO")
    src = bpy.data.images.new("Gradient", 37, 301, alpha=True)
    px = np.random.default_rng(1).random((301, 37, 4), dtype=np.float32)
    px[..., 3] = np.round(px[..., 3])   # straight alpha 0 or 1: no premultiplication doubts
    src.pixels.foreach_set(px.ravel())
    img = saved_png(tmp_path, src)
    assert material_export._file_strips(img) is not None   # the file path is taken
    for keep_srgb, max_size in ((True, None), (True, 100), (True, 70), (False, None), (False, 70)):
        from_file = material_export.image_pixels(img, keep_srgb, max_size)
        with monkeypatch.context() as m:
            m.setattr(material_export, "_file_strips", lambda image: None)
            from_blender = material_export.image_pixels(img, keep_srgb, max_size)
        assert from_file[1:] == from_blender[1:]
        assert from_file[0].dtype == from_blender[0].dtype
        assert np.array_equal(from_file[0], from_blender[0]), (keep_srgb, max_size)


def srgb_decode(encoded):
    """The sRGB decoding (IEC 61966-2-1) in float64, written out here, not the exporter's."""
    c = np.asarray(encoded, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


@pytest.mark.parametrize("k, srgb", [(2, True), (3, True), (7, True), (16, True), (3, False), (16, False)])
def test_downscale_is_the_mean_of_decoded_texels_at_the_nearest_byte(empty_scene, k, srgb):
    """Each k x k block becomes the byte nearest to the float64 mean of its decoded values (sRGB
    colour) or of its bytes (alpha, data); float32 sums may only tip ties."""
    block = np.random.default_rng(k).integers(0, 256, (6 * k - 1, 7 * k + k // 2, 4), dtype=np.uint8)
    out = material_export._reduce_rows(block, k, srgb)
    assert out.shape == (5, 7, 4) and out.dtype == np.uint8
    values = block[:5 * k, :7 * k].astype(np.float64) / 255.0
    if srgb:
        values[..., :3] = srgb_decode(values[..., :3])
    mean = values.reshape(5, k, 7, k, 4).mean(axis=(1, 3))
    levels = np.arange(256) / 255.0
    if srgb:
        decoded = srgb_decode(levels)
        err = np.abs(decoded[out[..., :3]] - mean[..., :3])
        best = np.abs(decoded[None, None, None, :] - mean[..., :3, None]).min(axis=-1)
        assert (err <= best + 1e-6).all(), float((err - best).max())
        data = slice(3, 4)
    else:
        data = slice(0, 4)
    assert (np.abs(out[..., data] - 255.0 * mean[..., data]) <= 0.5 + 1e-9).all()


def traced_peak(function, *args):
    """(result, peak bytes of the Python allocations while it ran; numpy's are traced)."""
    import tracemalloc
    tracemalloc.start()
    try:
        result = function(*args)
        return result, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


def test_byte_file_is_never_floats_of_the_whole_image(empty_scene, tmp_path, monkeypatch):
    """A 2048 x 2048 8-bit PNG, kept and downscaled by 2: the Python allocations peak below 1.5
    times its bytes; one float32 copy of the image alone is 4 times (which the Image.pixels path,
    float in Blender 3.4 to 4.5, shows: the control that the measurement sees numpy's arrays)."""
    pytest.importorskip("OpenImageIO")
    size = 2048
    src = bpy.data.images.new("Large", size, size, alpha=True)
    px = np.random.default_rng(3).random((size, size, 4), dtype=np.float32)
    px[..., 3] = 1.0
    src.pixels.foreach_set(px.ravel())
    del px
    img = saved_png(tmp_path, src)
    bpy.data.images.remove(src)
    nbytes = size * size * 4
    for max_size in (None, size // 2):
        (out, srgb, _before), peak = traced_peak(material_export.image_pixels, img, True, max_size)
        assert out.dtype == np.uint8 and srgb
        assert out.shape == ((size, size, 4) if max_size is None else (size // 2, size // 2, 4))
        assert peak < 1.5 * nbytes, (max_size, peak / nbytes)
        del out
    monkeypatch.setattr(material_export, "_file_strips", lambda image: None)
    (out, _srgb, _before), peak = traced_peak(material_export.image_pixels, img, True, None)
    assert out.dtype == np.uint8 and peak >= 4 * nbytes, peak / nbytes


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


# --- textured inputs (docs/mapping.md, "Textured inputs") ----------------------------------------

def orm_image(name="ORM"):
    """4 x 2 Non-Color image: R = 0.2 (occlusion, unused), G = roughness (0.4 left, 0.8 right),
    B = metallic (1 left, 0 right), A = 1."""
    img = bpy.data.images.new(name, 4, 2, alpha=True)
    img.colorspace_settings.name = "Non-Color"
    px = np.ones((2, 4, 4), np.float32)
    px[..., 0] = 0.2
    px[:, :2, 1], px[:, 2:, 1] = 0.4, 0.8
    px[:, :2, 2], px[:, 2:, 2] = 1.0, 0.0
    img.pixels.foreach_set(px.ravel())
    return img


def separate(mat, tex, idname):
    tree = mat.node_tree
    sep = tree.nodes.new(idname)
    tree.links.new(tex.outputs["Color"], sep.inputs[0])
    return sep


@pytest.mark.parametrize("idname, outputs", [
    ("ShaderNodeSeparateColor", ("Green", "Blue")),
    ("ShaderNodeSeparateXYZ", ("Y", "Z")),
] + ([("ShaderNodeSeparateRGB", ("G", "B"))] if bpy.app.version < (4, 0, 0) else []))
def test_packed_orm_texture_gives_roughness_and_metallic_channels(empty_scene, idname, outputs):
    mat, node = principled_material(**{"Base Color": (0.8, 0.5, 0.2, 1.0), "Roughness": 0.1})
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = orm_image()
    sep = separate(mat, tex, idname)
    mat.node_tree.links.new(sep.outputs[outputs[0]], node.inputs["Roughness"])
    mat.node_tree.links.new(sep.outputs[outputs[1]], node.inputs["Metallic"])
    desc, problems = export_material(mat)
    assert problems == [], problems
    assert desc.params_channels == material_export.PARAM_ROUGHNESS | material_export.PARAM_METALLIC
    px = desc.params_texture
    assert px.dtype == np.uint8 and px.shape == (2, 4, 4)
    assert px[0, 0, :2].tolist() == [102, 255] and px[0, 3, :2].tolist() == [204, 0]
    # a metallic texture: kd is the base colour, ks the dielectric specular (mixed per texel)
    assert desc.kd == pytest.approx((0.8, 0.5, 0.2))
    assert desc.ks == pytest.approx((1.0, 1.0, 1.0))
    assert desc.f0 == pytest.approx(0.04)


def test_image_colour_on_roughness_is_its_luminance_and_alpha_its_alpha(empty_scene):
    mat, node = principled_material()
    img = image("mask", 2, 2, (0.5, 0.25, 1.0, 0.0), colorspace="Non-Color")
    tex = image_node(mat, img, node.inputs["Roughness"])
    mat.node_tree.links.new(tex.outputs["Alpha"], node.inputs["Alpha"])
    mat.blend_method = 'CLIP'
    mat.alpha_threshold = 0.3
    desc, problems = export_material(mat)
    lum = 0.2126 * 0.5 + 0.7152 * 0.25 + 0.0722 * 1.0
    assert desc.params_texture[0, 0, 0] == round(lum * 255)
    assert desc.params_texture[0, 0, 3] == 0
    assert desc.params_channels == material_export.PARAM_ROUGHNESS | material_export.PARAM_ALPHA
    if bpy.app.version < (4, 2, 0):
        assert desc.alpha_threshold == pytest.approx(0.3) and problems == [], problems
    else:   # EEVEE Next: no clip mode, a 0.5 test for Dithered; 0/1 alpha is exact: no warning
        assert desc.alpha_threshold == pytest.approx(0.5) and problems == [], problems


def test_srgb_roughness_image_is_decoded_as_blender_reads_it(empty_scene):
    mat, node = principled_material()
    image_node(mat, image("rough_srgb", 2, 2, (0.5, 0.5, 0.5, 1.0)), node.inputs["Roughness"])
    desc, problems = export_material(mat)
    assert problems == []
    # Blender keeps byte pixels sRGB-encoded and decodes them when shading
    assert desc.params_texture[0, 0, 0] == pytest.approx(255 * material_export.srgb_to_linear(0.5), abs=1.0)


def test_specular_from_a_separated_channel(empty_scene):
    mat, node = principled_material()
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = orm_image()
    sep = separate(mat, tex, "ShaderNodeSeparateColor")
    mat.node_tree.links.new(sep.outputs["Red"], principled_input(node, "Specular"))
    desc, problems = export_material(mat)
    assert problems == []
    assert desc.specular_texture[0, 0, 0] == 51   # 0.2
    assert desc.f0 == pytest.approx(material_export.compat.f0_per_specular(1.5))


def test_fractional_alpha_names_the_approximated_mode(empty_scene):
    mat, node = principled_material(Alpha=0.3)
    mat.blend_method = 'BLEND'
    desc, problems = export_material(mat)
    assert desc.alpha == pytest.approx(0.3) and desc.alpha_threshold == pytest.approx(0.5)
    # (4.2+ maps the deprecated blend_method 'BLEND' onto surface_render_method 'BLENDED')
    mode = "Blend Mode Alpha Blend" if bpy.app.version < (4, 2, 0) else "Render Method Blended"
    assert problems == ["Alpha: %s approximated: alpha-tested at 0.50" % mode], problems


def test_alpha_one_is_opaque_and_quiet(empty_scene):
    mat, _ = principled_material()
    mat.blend_method = 'CLIP'
    desc, problems = export_material(mat)
    assert desc.alpha_threshold < 0 and problems == []


def test_math_node_on_alpha_is_reported(empty_scene):
    mat, node = principled_material()
    math_node = mat.node_tree.nodes.new("ShaderNodeMath")
    mat.node_tree.links.new(math_node.outputs[0], node.inputs["Alpha"])
    desc, problems = export_material(mat)
    assert "Alpha: 'Math' node ignored" in problems, problems


def mapped_texture(mat, to_socket, vector_type='POINT', location=(0, 0, 0), rotation=(0, 0, 0),
                   scale=(1, 1, 1), uv_map=None):
    tree = mat.node_tree
    tex = image_node(mat, image("tex_%s" % to_socket.name, 2, 2, (0.5, 0.5, 0.5, 1.0)), to_socket)
    mapping = tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Location"].default_value = location
    mapping.inputs["Rotation"].default_value = rotation
    mapping.inputs["Scale"].default_value = scale
    mapping.vector_type = vector_type   # (4.x drops Location from the Vector and Normal types)
    tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    if uv_map is not None:
        uv = tree.nodes.new("ShaderNodeUVMap")
        uv.uv_map = uv_map
        tree.links.new(uv.outputs["UV"], mapping.inputs["Vector"])
    else:
        coords = tree.nodes.new("ShaderNodeTexCoord")
        tree.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    return tex, mapping


def apply_uv(transform, u, v):
    (a, b, tx), (c, d, ty) = transform
    return a * u + b * v + tx, c * u + d * v + ty


@pytest.mark.parametrize("vector_type, expected", [
    # Blender's Mapping node on (u, v, 0), worked out by hand for L = (0.1, 0.2, 0.3),
    # R = 90 deg about Z, S = (2, 4, 1): Point: R (S p) + L; Texture: R^T (p - L) / S;
    # Vector: R (S p)
    ('POINT', lambda u, v: (-4 * v + 0.1, 2 * u + 0.2)),
    ('TEXTURE', lambda u, v: ((v - 0.2) / 2, -(u - 0.1) / 4)),
    ('VECTOR', lambda u, v: (-4 * v, 2 * u)),
])
def test_mapping_node_is_an_affine_uv_transform(empty_scene, vector_type, expected):
    mat, node = principled_material()
    mapped_texture(mat, node.inputs["Base Color"], vector_type, (0.1, 0.2, 0.3), (0, 0, rad(90)), (2, 4, 1))
    desc, problems = export_material(mat)
    assert problems == []
    for u, v in [(0, 0), (1, 0), (0, 1), (0.3, 0.7)]:
        assert apply_uv(desc.uv_transform, u, v) == pytest.approx(expected(u, v), abs=1e-6)


def test_mapping_normal_type_and_linked_inputs_are_reported(empty_scene):
    mat, node = principled_material()
    _tex, mapping = mapped_texture(mat, node.inputs["Base Color"], 'NORMAL')
    desc, problems = export_material(mat)
    assert desc.uv_transform is None and "Mapping: type Normal not supported: ignored" in problems
    mat, node = principled_material()
    _tex, mapping = mapped_texture(mat, node.inputs["Base Color"])
    value = mat.node_tree.nodes.new("ShaderNodeValue")
    mat.node_tree.links.new(value.outputs[0], mapping.inputs["Scale"])
    assert "Mapping: linked Scale not supported: ignored" in export_material(mat)[1]


def test_generated_coordinates_are_reported(empty_scene):
    mat, node = principled_material()
    tex = image_node(mat, image("gen", 2, 2, (1, 1, 1, 1)), node.inputs["Base Color"])
    coords = mat.node_tree.nodes.new("ShaderNodeTexCoord")
    mat.node_tree.links.new(coords.outputs["Generated"], tex.inputs["Vector"])
    problems = export_material(mat)[1]
    assert any("Texture Coordinate Generated" in p and "UV used" in p for p in problems), problems


def test_textures_with_different_mappings_use_the_first_and_warn(empty_scene):
    mat, node = principled_material()
    mapped_texture(mat, node.inputs["Base Color"], scale=(2, 2, 1))
    mapped_texture(mat, node.inputs["Roughness"], scale=(3, 3, 1))
    desc, problems = export_material(mat)
    assert apply_uv(desc.uv_transform, 1, 1) == pytest.approx((2, 2))
    assert any("different Mappings or UV Maps" in p for p in problems), problems


def plane_with_two_uv_layers(scene, mat):
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    obj = bpy.context.active_object
    obj.data.materials.append(mat)
    second = obj.data.uv_layers.new(name="Second")
    for loop_uv in second.data:
        loop_uv.uv = (0.25, 0.75)
    obj.data.uv_layers.active_index = 0
    return obj


def only_mesh(exported):
    """The one object-space mesh of an export (geometry.Geometry.meshes)."""
    meshes = list(exported.geometry.meshes.values())
    assert len(meshes) == 1, len(meshes)
    return meshes[0]


def test_uv_map_node_exports_the_named_uv_layer(empty_scene):
    from vct.export import export_scene
    mat, node = principled_material()
    mapped_texture(mat, node.inputs["Base Color"], uv_map="Second")
    plane_with_two_uv_layers(empty_scene, mat)
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    empty_scene.collection.objects.link(cam)
    empty_scene.camera = cam
    exported = export_scene(depsgraph())
    assert exported.materials[1].uv_layer == "Second"
    uvs = only_mesh(exported).uvs
    assert np.allclose(uvs, (0.25, 0.75)), uvs[:4]
    assert not any("UV Maps" in line for line in exported.issues.messages())


def test_missing_uv_layer_is_reported(empty_scene):
    from vct.export import export_scene
    mat, node = principled_material()
    mapped_texture(mat, node.inputs["Base Color"], uv_map="Nope")
    obj = plane_with_two_uv_layers(empty_scene, mat)
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    empty_scene.collection.objects.link(cam)
    empty_scene.camera = cam
    exported = export_scene(depsgraph())
    assert any("no UV Map 'Nope'" in line for line in exported.issues.messages()), exported.issues.messages()
    active = np.empty(len(obj.data.loops) * 2, np.float32)
    obj.data.uv_layers[0].data.foreach_get("uv", active)
    assert np.allclose(np.sort(only_mesh(exported).uvs.ravel()), np.sort(active))


def test_textured_material_descs_are_accepted_by_the_native_module(empty_scene, vn):
    mat, node = principled_material()
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = orm_image()
    sep = separate(mat, tex, "ShaderNodeSeparateColor")
    mat.node_tree.links.new(sep.outputs["Green"], node.inputs["Roughness"])
    mat.node_tree.links.new(sep.outputs["Blue"], node.inputs["Metallic"])
    mat.node_tree.links.new(tex.outputs["Alpha"], node.inputs["Alpha"])
    mapping = mat.node_tree.nodes.new("ShaderNodeMapping")
    mapping.inputs["Scale"].default_value = (2, 2, 1)
    mat.node_tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    coords = mat.node_tree.nodes.new("ShaderNodeTexCoord")
    mat.node_tree.links.new(coords.outputs["UV"], mapping.inputs["Vector"])
    desc, problems = export_material(mat)
    assert problems == [], problems
    native = desc.to_native(vn)
    assert native.params_channels == 7
    assert native.uv_transform[0] == pytest.approx((2, 0, 0))


def transparent_mix_material(transparent_first=True):
    """Material Output <- Mix Shader (Transparent BSDF, Principled) or (Principled, Transparent)."""
    mat, mix = shader_material("Cutout", "ShaderNodeMixShader")
    tree = mat.node_tree
    transparent = tree.nodes.new("ShaderNodeBsdfTransparent")
    bsdf = tree.nodes.new("ShaderNodeBsdfPrincipled")
    bsdf.inputs["Base Color"].default_value = (0.2, 0.6, 0.1, 1.0)
    first, second = (transparent, bsdf) if transparent_first else (bsdf, transparent)
    tree.links.new(first.outputs[0], mix.inputs[1])
    tree.links.new(second.outputs[0], mix.inputs[2])
    return mat, mix, transparent, bsdf


def test_mix_with_transparent_bsdf_is_the_shader_with_alpha_fac(empty_scene):
    mat, mix, _transparent, _bsdf = transparent_mix_material()
    mask = image("mask", 2, 1, (1.0, 1.0, 1.0, 1.0))
    px = np.ones((1, 2, 4), np.float32)
    px[0, 0, 3] = 0.0
    mask.pixels.foreach_set(px.ravel())
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = mask
    mat.node_tree.links.new(tex.outputs["Alpha"], mix.inputs["Fac"])
    desc, problems = export_material(mat)
    assert problems == [], problems
    assert desc.kd == pytest.approx((0.2, 0.6, 0.1))
    assert desc.params_channels == material_export.PARAM_ALPHA
    assert desc.params_texture[0, :, 3].tolist() == [0, 255]
    assert desc.alpha_threshold == pytest.approx(0.5)


def test_mix_with_transparent_second_takes_one_minus_fac(empty_scene):
    mat, mix, _transparent, _bsdf = transparent_mix_material(transparent_first=False)
    mix.inputs["Fac"].default_value = 0.3
    desc, problems = export_material(mat)
    assert desc.alpha == pytest.approx(0.7) and desc.params_texture is None
    assert len(problems) == 1 and problems[0].startswith("Alpha: ") and "approximated" in problems[0]


def test_tinted_transparent_bsdf_is_reported_and_other_mixes_stay_unsupported(empty_scene):
    mat, mix, transparent, _bsdf = transparent_mix_material()
    transparent.inputs["Color"].default_value = (1.0, 0.0, 0.0, 1.0)
    mix.inputs["Fac"].default_value = 1.0
    assert "Transparent BSDF: tinted colour not supported: white" in export_material(mat)[1]
    mat, mix = shader_material("Mixed", "ShaderNodeMixShader")
    glossy = mat.node_tree.nodes.new("ShaderNodeBsdfGlossy")
    bsdf = mat.node_tree.nodes.new("ShaderNodeBsdfPrincipled")
    mat.node_tree.links.new(glossy.outputs[0], mix.inputs[1])
    mat.node_tree.links.new(bsdf.outputs[0], mix.inputs[2])
    desc, problems = export_material(mat)
    assert desc is DEFAULT_MATERIAL and problems == ["'Mix Shader' shader not supported: default grey"]


def test_linked_alpha_ignores_the_sockets_own_value(empty_scene):
    mat, node = principled_material(Alpha=0.3)
    tex = image_node(mat, image("opaque_mask", 2, 2, (1, 1, 1, 1)), node.inputs["Roughness"])
    mat.node_tree.links.new(tex.outputs["Alpha"], node.inputs["Alpha"])
    desc, problems = export_material(mat)
    assert desc.alpha == pytest.approx(1.0) and desc.params_texture[0, 0, 3] == 255
    assert problems == [], problems


def test_normal_map_in_object_space_is_reported_and_ignored(empty_scene):
    mat, node = principled_material()
    tree = mat.node_tree
    normal_map = tree.nodes.new("ShaderNodeNormalMap")
    normal_map.space = 'OBJECT'
    image_node(mat, image("nrm", 2, 2, (0.5, 0.5, 1.0, 1.0)), normal_map.inputs["Color"])
    tree.links.new(normal_map.outputs["Normal"], node.inputs["Normal"])
    desc, problems = export_material(mat)
    assert desc.normal_texture is None
    assert problems == ["Normal Map: Object space not supported"], problems


def test_separate_color_in_hsv_mode_is_reported(empty_scene):
    if bpy.app.version < (3, 3, 0):
        pytest.skip("Separate Color is Blender 3.3+")
    mat, node = principled_material(Roughness=0.3)
    tree = mat.node_tree
    sep = tree.nodes.new("ShaderNodeSeparateColor")
    sep.mode = 'HSV'
    image_node(mat, image("hsv", 2, 2, (0.2, 0.4, 0.6, 1.0)), sep.inputs[0])
    tree.links.new(sep.outputs[1], node.inputs["Roughness"])
    desc, problems = export_material(mat)
    assert desc.ns == pytest.approx(phong_exponent(0.3)) and desc.params_texture is None
    assert "Roughness: Separate Color in HSV mode not supported: ignored" in problems, problems


def test_image_texture_without_an_image_or_pixels_is_reported(empty_scene, tmp_path):
    mat, node = principled_material(**{"Base Color": (0.1, 0.2, 0.3, 1.0)})
    tex = image_node(mat, None, node.inputs["Base Color"])
    desc, problems = export_material(mat)
    assert desc.base_color_texture is None and desc.kd == pytest.approx((0.1, 0.2, 0.3))
    assert problems == ["Base Color: Image Texture without an image"], problems
    gone = bpy.data.images.new("gone", 4, 4)
    gone.source = 'FILE'
    gone.filepath = str(tmp_path / "does_not_exist.png")
    tex.image = gone
    desc, problems = export_material(mat)
    assert desc.base_color_texture is None and desc.kd == pytest.approx((0.1, 0.2, 0.3))
    assert problems == ["Base Color: image 'gone' has no pixels"], problems


def test_box_projection_and_unlinked_mapping_vector_are_reported(empty_scene):
    mat, node = principled_material()
    tex = image_node(mat, image("box", 2, 2, (1, 1, 1, 1)), node.inputs["Base Color"])
    tex.projection = 'BOX'
    mapping = mat.node_tree.nodes.new("ShaderNodeMapping")
    mat.node_tree.links.new(mapping.outputs["Vector"], tex.inputs["Vector"])
    desc, problems = export_material(mat)
    assert desc.base_color_texture is not None and desc.uv_transform is None   # plain UVs
    assert problems == ["Base Color: Image Texture projection Box not supported: flat",
                        "Mapping: unlinked Vector not supported: UV used"], problems


def test_value_node_gives_its_constant(empty_scene):
    mat, node = principled_material(Roughness=0.9)
    value = mat.node_tree.nodes.new("ShaderNodeValue")
    value.outputs[0].default_value = 0.3
    mat.node_tree.links.new(value.outputs[0], node.inputs["Roughness"])
    desc, problems = export_material(mat)
    assert problems == [] and desc.params_texture is None
    assert desc.ns == pytest.approx(phong_exponent(0.3))


def test_materials_of_one_object_naming_different_uv_maps_use_the_first(empty_scene):
    from vct.export import export_scene
    first, node = principled_material("First")
    mapped_texture(first, node.inputs["Base Color"], uv_map="Second")
    second, node = principled_material("Other")
    mapped_texture(second, node.inputs["Base Color"], uv_map="UVMap")
    obj = plane_with_two_uv_layers(empty_scene, first)
    obj.data.materials.append(second)
    cam = bpy.data.objects.new("Cam", bpy.data.cameras.new("Cam"))
    empty_scene.collection.objects.link(cam)
    empty_scene.camera = cam
    exported = export_scene(depsgraph())
    lines = [l for l in exported.issues.messages() if l.startswith("UV Maps")]
    assert lines == ["UV Maps: Plane (materials name UV Maps 'Second', 'UVMap': 'Second' used)"], lines
    assert np.allclose(only_mesh(exported).uvs, (0.25, 0.75))


def _changed_inputs(node, values):
    """Sets those of ``values`` (socket name: value) that ``node`` has; their names."""
    done = []
    for name, value in values.items():
        socket = node.inputs.get(name)
        if socket is not None:
            socket.default_value = value
            done.append(name)
    return done


def test_principled_inputs_vct_does_not_read_change_nothing(empty_scene):
    """docs/mapping.md: Anisotropic, Clearcoat/Coat Normal, Tangent, and on 3.x Specular Tint and
    IOR are ignored without a warning; EEVEE's Shadow Mode too."""
    mat, node = principled_material()
    before = export_material(mat)
    ignored = {"Anisotropic": 0.8, "Anisotropic Rotation": 0.3, "Clearcoat Normal": (0, 1, 0),
               "Coat Normal": (0, 1, 0), "Tangent": (1, 0, 0)}
    if bpy.app.version < (4, 0, 0):
        ignored.update({"Specular Tint": 0.7, "IOR": 2.2})
    changed = _changed_inputs(node, ignored)
    if hasattr(mat, "shadow_method"):
        mat.shadow_method = 'NONE'
        changed.append("shadow_method")
    assert len(changed) >= 3, changed
    assert export_material(mat) == before, changed


def test_diffuse_roughness_and_image_sampling_change_nothing(empty_scene):
    mat, node = shader_material("Rough", "ShaderNodeBsdfDiffuse")
    tex = image_node(mat, image("tile", 2, 2, (0.2, 0.4, 0.6, 1.0)), node.inputs["Color"])
    desc, problems = export_material(mat)
    node.inputs["Roughness"].default_value = 1.0
    tex.interpolation = 'Closest'
    tex.extension = 'CLIP'
    desc2, problems2 = export_material(mat)
    assert problems == problems2 == []
    assert np.array_equal(desc.base_color_texture, desc2.base_color_texture)
    assert (desc.kd, desc.ks, desc.ns, desc.f0) == (desc2.kd, desc2.ks, desc2.ns, desc2.f0)

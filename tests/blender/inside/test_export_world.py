"""World image lighting export (issue 11 item 1): Environment Texture, Mapping, Strength, and
bad input reported (never a traceback)."""

import math
import os

import bpy
import numpy as np
import pytest

from conftest import depsgraph
from vct import _native
from vct.export import export_scene, to_native, world as world_export


def float_image(name, w=32, h=16, value=(0.5, 0.25, 0.125)):
    img = bpy.data.images.new(name, w, h, alpha=False, float_buffer=True)
    px = np.tile(np.array(list(value) + [1.0], np.float32), (h, w, 1))
    px[h // 2:, :, 0] = 2.0  # upper half brighter in red: row 0 = bottom
    img.pixels.foreach_set(px.ravel())
    return img


def env_world(scene, image, rotation=None, strength=1.0, projection='EQUIRECTANGULAR', vector_type='POINT'):
    world = scene.world
    tree = world.node_tree
    bg = tree.nodes["Background"]
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    env.image = image
    env.projection = projection
    tree.links.new(env.outputs["Color"], bg.inputs["Color"])
    bg.inputs["Strength"].default_value = strength
    if rotation is not None:
        coords = tree.nodes.new("ShaderNodeTexCoord")
        mapping = tree.nodes.new("ShaderNodeMapping")
        mapping.vector_type = vector_type
        mapping.inputs["Rotation"].default_value = rotation
        tree.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        tree.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    return world


def test_environment_texture_is_exported_with_mapping_and_strength(default_scene):
    world = env_world(default_scene, float_image("sky"), rotation=(0.0, 0.0, math.radians(90.0)), strength=1.5)
    desc, problems = world_export.export_world_lighting(world)
    assert problems == []
    env = desc.environment
    assert env is not None and env.strength == pytest.approx(1.5)
    # Mapping (Point) rotation 90 deg about Z: image direction = R world direction; +X -> +Y.
    assert env.rotation @ np.array([1.0, 0.0, 0.0]) == pytest.approx([0.0, 1.0, 0.0], abs=1e-6)
    px = world_export.environment_pixels(env, 4096, problems)
    assert px.shape == (16, 32, 4) and px.dtype == np.float32
    assert px[12, 3, 0] == pytest.approx(2.0) and px[3, 3, 0] == pytest.approx(0.5)


def test_texture_mapping_inverts_the_rotation(default_scene):
    world = env_world(default_scene, float_image("sky"), rotation=(0.0, 0.0, math.radians(90.0)),
                      vector_type='TEXTURE')
    env = world_export.export_world_lighting(world)[0].environment
    assert env.rotation @ np.array([1.0, 0.0, 0.0]) == pytest.approx([0.0, -1.0, 0.0], abs=1e-6)


def test_environment_reaches_the_native_scene(default_scene):
    env_world(default_scene, float_image("sky"), strength=2.0)
    exp = export_scene(depsgraph())
    scene, _settings = to_native(_native.load(), exp)
    assert scene.environment_image == (32, 16)
    assert scene.environment_strength == pytest.approx(2.0)
    assert "world" not in exp.issues.kinds()


def test_missing_image_file_is_reported_not_raised(default_scene, tmp_path):
    img = bpy.data.images.new("gone", 4, 2, float_buffer=True)
    img.source = 'FILE'
    img.filepath = str(tmp_path / "does_not_exist.hdr")
    env_world(default_scene, img)
    exp = export_scene(depsgraph())
    scene, _settings = to_native(_native.load(), exp)
    assert scene.environment_image is None
    text = " ".join(exp.issues.messages())
    assert "gone" in text and "ignored" in text, text


def test_mirror_ball_projection_is_reported(default_scene):
    world = env_world(default_scene, float_image("ball"), projection='MIRROR_BALL')
    desc, problems = world_export.export_world_lighting(world)
    assert desc.environment is None
    assert len(problems) == 1 and "Mirror Ball" in problems[0] and "ignored" in problems[0]


def test_environment_without_image_and_other_vectors_are_reported(default_scene):
    tree = default_scene.world.node_tree
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    tree.links.new(env.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    desc, problems = world_export.export_world_lighting(default_scene.world)
    assert desc.environment is None and "without an image" in problems[0]
    env.image = float_image("sky")
    coords = tree.nodes.new("ShaderNodeTexCoord")
    tree.links.new(coords.outputs["Window"], env.inputs["Vector"])
    desc, problems = world_export.export_world_lighting(default_scene.world)
    assert desc.environment is not None
    assert len(problems) == 1 and "Window" in problems[0], problems


def test_environment_sync_reads_pixels_once(default_scene):
    env_world(default_scene, float_image("sky"))
    vn = _native.load()
    sync = world_export.EnvironmentSync()
    desc, problems = world_export.export_world_lighting(default_scene.world)
    s = vn.Scene()
    assert sync.send(s, desc, 4096, problems)
    pixels = sync.pixels
    desc.environment.strength = 3.0
    assert sync.send(s, desc, 4096, problems) and sync.pixels is pixels
    assert s.environment_strength == pytest.approx(3.0)
    s2 = vn.Scene()  # a rebuilt viewport scene gets the pixels already read
    assert sync.send(s2, desc, 4096, problems) and s2.environment_image == (32, 16)
    assert sync.send(s, world_export.WorldDesc(), 4096, problems) is False
    assert s.environment_image is None


def test_viewport_sync_sends_the_environment_and_progressive_frames_render(default_scene):
    from vct import viewport
    env_world(default_scene, float_image("sky"), strength=2.0)
    vn = _native.load()
    sync = viewport.ViewportSync(vn)
    sync.update(depsgraph())
    assert sync.scene.environment_image == (32, 16)
    assert sync.scene.environment_strength == pytest.approx(2.0)
    st = sync.settings
    st.progressive = True
    r = vn.Renderer()
    for _ in range(3):  # the viewport's progressive frames: bounces converge over frames
        img, stats = r.render(sync.scene, st, 32, 18)
        assert np.isfinite(img).all() and img[..., :3].max() > 0.0
    assert stats["memory_bytes"]["environment"] > 0


def test_other_world_shader_and_nodes_on_the_background_are_reported(default_scene):
    world = default_scene.world
    world.color = (0.25, 0.5, 0.75)
    tree = world.node_tree
    bg = tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.1, 0.2, 0.3, 1.0)
    value = tree.nodes.new("ShaderNodeValue")
    tree.links.new(value.outputs[0], bg.inputs["Strength"])
    noise = tree.nodes.new("ShaderNodeTexNoise")
    tree.links.new(noise.outputs["Color"], bg.inputs["Color"])
    desc, problems = world_export.export_world_lighting(world)
    assert desc.color == pytest.approx((0.1, 0.2, 0.3))   # Strength's own value, 1
    assert problems == ["world Strength: 'Value' node ignored",
                        "world Color: 'Noise Texture' node ignored"], problems
    emission = tree.nodes.new("ShaderNodeEmission")
    tree.links.new(emission.outputs[0], tree.nodes["World Output"].inputs["Surface"])
    desc, problems = world_export.export_world_lighting(world)
    assert desc.color == pytest.approx((0.25, 0.5, 0.75))
    assert problems == ["'Emission' world shader not supported: world colour used"], problems


def test_environment_mapping_location_and_zero_scale_are_reported(default_scene):
    world = env_world(default_scene, float_image("loc"), rotation=(0.0, 0.0, 0.5))
    mapping = next(n for n in world.node_tree.nodes if n.type == 'MAPPING')
    mapping.inputs["Location"].default_value = (1.0, 0.0, 0.0)
    mapping.inputs["Scale"].default_value = (0.0, 1.0, 1.0)
    desc, problems = world_export.export_world_lighting(world)
    c, s = math.cos(0.5), math.sin(0.5)
    np.testing.assert_allclose(desc.environment.rotation, [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-6)
    assert problems == ["Mapping scale (0.0, 1.0, 1.0) ignored (zero or not finite)",
                        "Mapping location ignored (the environment is infinitely far)"], problems


def test_environment_image_not_2_to_1_is_reported(default_scene):
    world = env_world(default_scene, float_image("square", w=16, h=16))
    desc, problems = world_export.export_world_lighting(world)
    assert problems == []
    pixels = world_export.environment_pixels(desc.environment, 4096, problems)
    assert pixels.shape == (16, 16, 4)
    assert problems == ["Environment Texture image 'square' is 16x16, not 2:1: read as "
                        "equirectangular anyway"], problems


def test_nodes_on_environment_mapping_inputs_and_an_unlinked_mapping_vector_are_reported(default_scene):
    world = env_world(default_scene, float_image("linked"), rotation=(0.0, 0.0, 0.5))
    tree = world.node_tree
    mapping = next(n for n in tree.nodes if n.type == 'MAPPING')
    value = tree.nodes.new("ShaderNodeValue")
    tree.links.new(value.outputs[0], mapping.inputs["Rotation"])
    desc, problems = world_export.export_world_lighting(world)
    c, s = math.cos(0.5), math.sin(0.5)   # the socket's own rotation is used
    np.testing.assert_allclose(desc.environment.rotation, [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-6)
    assert problems == ["Mapping Rotation: 'Value' node ignored"], problems
    tree.links.remove(mapping.inputs["Rotation"].links[0])
    tree.links.remove(mapping.inputs["Vector"].links[0])
    desc, problems = world_export.export_world_lighting(world)
    assert desc.environment is not None
    assert problems == ["Mapping without a vector input: the view direction used"], problems


def test_environment_image_larger_than_max_texture_size_is_downscaled_and_reported(default_scene):
    world = env_world(default_scene, float_image("big", w=32, h=16))
    desc, problems = world_export.export_world_lighting(world)
    pixels = world_export.environment_pixels(desc.environment, 16, problems)
    assert pixels.shape == (8, 16, 4)
    # box filter by 2: the lower half is (0.5, 0.25, 0.125), the upper red 2.0 (float_image)
    np.testing.assert_allclose(pixels[0, 0, :3], (0.5, 0.25, 0.125), rtol=1e-6)
    np.testing.assert_allclose(pixels[-1, 0, 0], 2.0, rtol=1e-6)
    assert problems == ["Environment Texture image 'big' downscaled from 32x16 to 16x8 "
                        "(Max Texture Size)"], problems


def test_environment_interpolation_changes_nothing(default_scene):
    world = env_world(default_scene, float_image("interp"), rotation=(0.0, 0.0, 0.5))
    env = next(n for n in world.node_tree.nodes if n.type == 'TEX_ENVIRONMENT')
    before, problems = world_export.export_world_lighting(world)
    env.interpolation = 'Closest'
    after, problems2 = world_export.export_world_lighting(world)
    assert problems == problems2 == []
    assert after.environment.key == before.environment.key
    np.testing.assert_array_equal(after.environment.rotation, before.environment.rotation)
    assert after.environment.strength == before.environment.strength


def sun_image(name="sunsky", w=128, h=64, azimuth_deg=90.0, elevation_deg=30.0, radius_deg=8.0):
    """A dim sky (0.2) with a disc of radiance 40 at image azimuth/elevation (Blender's equirect:
    u = 1/2 - atan2(y, x) / 2 pi, row 0 = bottom), texel centres inside the disc."""
    u = (np.arange(w) + 0.5) / w
    v = (np.arange(h) + 0.5) / h
    phi = math.pi * (1.0 - 2.0 * u)[None, :]
    elev = (math.pi * (v - 0.5))[:, None]
    a, e = math.radians(azimuth_deg), math.radians(elevation_deg)
    s = (math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e))
    dot = np.cos(elev) * np.cos(phi) * s[0] + np.cos(elev) * np.sin(phi) * s[1] + np.sin(elev) * s[2]
    px = np.full((h, w, 4), 0.2, np.float32)
    px[..., 3] = 1.0
    px[dot >= math.cos(math.radians(radius_deg)), :3] = 40.0
    img = bpy.data.images.new(name, w, h, alpha=False, float_buffer=True)
    img.pixels.foreach_set(px.ravel())
    return img


def test_sun_from_world_image_is_off_by_default_and_on_adds_one_shadowed_sun(default_scene):
    """Off by default: no light beyond Blender's (the default point light, 6 frusta), the image
    unchanged. On: one distant light along the disc's world direction (image azimuth 90 deg =
    +Y, turned by the Mapping's -90 deg about Z: world +X ... the light travels towards -d), as
    strong as the disc times the Strength, and the disc's alpha < 1 in the native scene."""
    assert default_scene.vct.sun_from_world is False
    env_world(default_scene, sun_image(), rotation=(0.0, 0.0, math.radians(90.0)), strength=2.0)
    exp = export_scene(depsgraph())
    assert len(exp.lights) == 6 and not any(d.distant for d in exp.lights)
    assert (exp.environment_pixels[..., 3] == 1.0).all()
    default_scene.vct.sun_from_world = True
    exp = export_scene(depsgraph())
    assert "world" not in exp.issues.kinds(), exp.issues.messages()
    suns = [d for d in exp.lights if d.distant]
    assert len(exp.lights) == 7 and len(suns) == 1
    sun = suns[0]
    # Image direction = R world direction, R = 90 deg about Z: image +Y is world +X.
    elev = math.radians(30.0)
    world_dir = np.array([math.cos(elev), 0.0, math.sin(elev)])
    assert np.degrees(np.arccos(np.clip(-np.array(sun.direction) @ world_dir, -1, 1))) < 2.0
    disc = 2.0 * math.pi * (1.0 - math.cos(math.radians(8.0)))
    assert np.allclose(sun.intensity, 2.0 * (40.0 - 0.2) * disc, rtol=0.1)
    assert sun.cast_shadow and sun.radius == pytest.approx(math.tan(math.radians(8.0)), rel=0.2)
    assert (exp.environment_pixels[..., 3] < 1.0).any()
    scene, _settings = to_native(_native.load(), exp)
    assert scene.environment_image == (128, 64)


def test_sun_from_world_image_without_a_bright_region_is_reported(default_scene):
    default_scene.vct.sun_from_world = True
    env_world(default_scene, float_image("flat"))
    exp = export_scene(depsgraph())
    assert not any(d.distant for d in exp.lights)
    text = " ".join(exp.issues.messages())
    assert "Sun from World Image" in text and "no light made" in text, text


def test_viewport_honours_sun_from_world_image(default_scene):
    from vct import viewport
    env_world(default_scene, sun_image())
    sync = viewport.ViewportSync(_native.load())
    sync.update(depsgraph())
    assert sync.environment.lights(sync.bounds) == []
    default_scene.vct.sun_from_world = True
    assert sync.update_settings(default_scene)   # as view_draw calls it
    (sun,) = sync.environment.lights(sync.bounds)
    assert sun.distant and max(sun.intensity) > 1.0
    default_scene.vct.sun_from_world = False
    assert sync.update_settings(default_scene)
    assert sync.environment.lights(sync.bounds) == [] and (sync.environment.pixels[..., 3] == 1.0).all()

"""Shadow maps within the GPU's limits (issue 10 item 2): over GL_MAX_ARRAY_TEXTURE_LAYERS frusta or
over the memory budget the renderer shrinks the maps and then drops the shadows of the lights that
light the scene least, says so in a warning, and still renders the kept lights' shadows right.
Before, such scenes raised GL_INVALID_VALUE / GL_OUT_OF_MEMORY from render()."""
import math

import numpy as np
import pytest
from native_scene import add_point_light, ortho_top_camera, pixel_of, plane_scene, quad, vn, world_of

HALF = 5.0
SIZE = 32
BRIGHT = (0.0, 0.0, 3.0)      # the light whose shadow must survive, above the blocker
BRIGHT_I = 100.0


def blocker_scene(dim_lights, dim_intensity=1e-6):
    """Plane, a 1 m blocker 1 m above it, the bright point light at 3 m and `dim_lights` point
    lights so dim (1e-8 of it each) that they change no pixel by more than 1e-4 of the bright one's
    light."""
    scene, m = plane_scene(HALF)
    quad(scene, [[-0.5, -0.5, 1.0], [0.5, -0.5, 1.0], [0.5, 0.5, 1.0], [-0.5, 0.5, 1.0]], [0, 0, 1], m)
    bright = add_point_light(scene, BRIGHT, BRIGHT_I, "Bright")
    rng = np.random.default_rng(7)
    for k in range(dim_lights):
        p = (float(rng.uniform(-4, 4)), float(rng.uniform(-4, 4)), float(rng.uniform(2, 4)))
        add_point_light(scene, p, dim_intensity, "Dim.%04d" % k)
    scene.camera = ortho_top_camera(HALF, height=0.5)  # under the blocker: the floor only
    return scene, bright


def render(renderer, scene, **settings):
    st = vn.Settings()
    st.gi = False
    st.shadow_filter = "pcf"
    for k, v in settings.items():
        setattr(st, k, v)
    img, stats = renderer.render(scene, st, SIZE, SIZE)
    assert np.isfinite(img).all()
    return img, stats


def assert_bright_light_right(img):
    """Lit floor = the bright light's analytic radiance (0.8/pi I cos/d^2); under the blocker its
    shadow, i.e. the bright light kept its map."""
    row, col = pixel_of(3.0, 1.5, HALF, SIZE)
    x, y = world_of(row, col, HALF, SIZE)
    d = np.array(BRIGHT) - np.array([x, y, 0.0])
    dist = np.linalg.norm(d)
    expected = 0.8 / math.pi * BRIGHT_I * (d[2] / dist) / dist ** 2
    assert img[row, col, 0] == pytest.approx(expected, rel=0.01)
    r, c = pixel_of(0.1, -0.1, HALF, SIZE)
    assert img[r, c, 0] < 1e-3 * expected, "the bright light's shadow is gone"


def test_more_frusta_than_array_layers_drop_the_dimmest_lights_shadows(renderer):
    max_layers = int(renderer.info()["max_array_texture_layers"])
    dim = max_layers // 6  # with the bright one max_layers // 6 + 1 lights: more frusta than layers
    scene, bright = blocker_scene(dim)
    assert scene.light_count > max_layers
    img, stats = render(renderer, scene, shadow_map_size=16)
    assert stats["shadow_maps"] <= max_layers
    dropped = set(stats["shadowless_lights"])
    assert dropped and not dropped & set(bright)
    assert len(dropped) % 6 == 0, "a light loses all six shadows together"
    assert stats["shadow_maps"] + len(dropped) == scene.light_count
    warning = " ".join(stats["warnings"])
    assert "%d this GPU allows" % max_layers in warning and "Shadow Map Size" in warning
    assert "Dim." in warning and "Bright" not in warning
    assert_bright_light_right(img)


def test_over_the_memory_budget_maps_shrink_then_the_dimmest_light_loses_its_shadow():
    renderer = vn.Renderer()  # its own: the budget is per renderer
    scene, bright = blocker_scene(1, dim_intensity=1e-6)
    img, stats = render(renderer, scene, shadow_map_size=1024)
    assert stats["shadow_map_size"] == 1024 and not stats["warnings"]  # 12 x 4 MiB: within any budget

    # 12 maps at 1024^2 = 48 MiB; at the 256^2 floor 3 MiB: a 2 MiB budget keeps one light (1.5 MiB).
    renderer.shadow_memory_budget = 2 << 20
    assert renderer.shadow_memory_budget == 2 << 20
    img, stats = render(renderer, scene, shadow_map_size=1024)
    assert stats["shadow_map_size"] == 256
    assert stats["memory_bytes"]["shadow_maps"] <= 2 << 20
    assert sorted(stats["shadowless_lights"]) == list(range(6, 12))  # Dim.0000
    warning = " ".join(stats["warnings"])
    assert "using 256x256" in warning and "Dim.0000" in warning, warning
    assert_bright_light_right(img)

    # A budget under one map at 256^2: no shadow map at all, still an image.
    renderer.shadow_memory_budget = 1 << 16
    img, stats = render(renderer, scene, shadow_map_size=1024)
    assert stats["shadow_maps"] == 0 and len(stats["shadowless_lights"]) == 12
    assert "2 lights cast no shadow" in " ".join(stats["warnings"])
    renderer.shadow_memory_budget = 0
    img, stats = render(renderer, scene, shadow_map_size=1024)
    assert stats["shadow_map_size"] == 1024 and stats["shadow_maps"] == 12 and not stats["warnings"]


def test_100_point_lights_at_1024_give_an_image(renderer):
    """The report's scene size: 600 maps at 1024^2 (2.3 GiB) raised GL_OUT_OF_MEMORY on llvmpipe."""
    scene, bright = blocker_scene(99)
    img, stats = render(renderer, scene, shadow_map_size=1024)
    if stats["shadow_map_size"] != 1024 or stats["shadowless_lights"]:
        assert any("Shadow Map Size" in w for w in stats["warnings"])
    assert_bright_light_right(img)

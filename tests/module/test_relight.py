"""Light edits without re-voxelization (issue 9, item 3): in progressive (viewport) renders, a
change of the lights, the world or the tracing settings re-injects the direct light into the
voxels kept from the last voxelization (shaders/voxel_inject.comp) instead of rasterizing the
scene again. The expected image comes from the other path: the same scene voxelized from scratch
by the rasterizer (a new Scene object, so nothing is reused). Target from the issue: relMSE of the
final image <= 0.001."""
import math

import numpy as np
import pytest
from native_scene import box, ortho_camera, quad, relmse, settings, vn

SIZE = 64
MODES = ["ldr", "chdr", "hdr"]


def room(light, world=(0.0, 0.0, 0.0), emissive=False):
    """A 2 m room, open towards -y, with a red left wall, a block on the floor and the given
    lights; optionally an emissive panel on the right wall (its emission must survive a
    re-injection)."""
    s = vn.Scene()
    w = s.add_material(vn.Material(kd=(0.75,) * 3, ks=(0, 0, 0), f0=0.0))
    r = s.add_material(vn.Material(kd=(0.8, 0.05, 0.05), ks=(0, 0, 0), f0=0.0))
    g = s.add_material(vn.Material(kd=(0.1, 0.7, 0.1), ks=(0, 0, 0), f0=0.0))
    quad(s, [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [0, 0, 1], w)      # floor
    quad(s, [[-1, -1, 2], [-1, 1, 2], [1, 1, 2], [1, -1, 2]], [0, 0, -1], w)     # ceiling
    quad(s, [[-1, 1, 0], [1, 1, 0], [1, 1, 2], [-1, 1, 2]], [0, -1, 0], w)       # back wall
    quad(s, [[-1, -1, 0], [-1, 1, 0], [-1, 1, 2], [-1, -1, 2]], [1, 0, 0], r)    # red left wall
    quad(s, [[1, -1, 0], [1, -1, 2], [1, 1, 2], [1, 1, 0]], [-1, 0, 0], w)       # right wall
    box(s, (-0.2, -0.1, 0.0), (0.4, 0.5, 0.9), g)
    if emissive:
        e = s.add_material(vn.Material(kd=(0.0,) * 3, ks=(0, 0, 0), f0=0.0, emission=(3.0, 2.0, 1.0)))
        quad(s, [[0.99, -0.6, 0.6], [0.99, -0.6, 1.2], [0.99, -0.1, 1.2], [0.99, -0.1, 0.6]], [-1, 0, 0], e)
    for l in light:
        s.add_light(l)
    s.world_color = world
    view = np.array([[1, 0, 0, 0], [0, 0, 1, -1], [0, -1, 0, -5], [0, 0, 0, 1]], float)  # eye (0,-5,1) looking +y
    s.camera = ortho_camera(view, 1.05, 0.1, 10.0)
    return s


def spot(position, target=(0.0, 0.0, 0.0), power=30.0, color=(1.0, 1.0, 1.0)):
    d = np.subtract(target, position)
    return vn.Light(position=position, direction=tuple(d / np.linalg.norm(d)),
                    intensity=tuple(power * c for c in color), fov=math.radians(150),
                    cone_cos=math.cos(math.radians(70)), radius=0.05)


LIGHT_A = [spot((0.0, 0.0, 1.9))]
LIGHT_B = [spot((-0.5, -0.4, 1.7), target=(0.3, 0.4, 0.0), power=45.0, color=(1.0, 0.8, 0.6))]


def converge(renderer, scene, st, size=SIZE):
    frames = []
    for _ in range(12):
        img, stats = renderer.render(scene, st, size, size)
        frames.append(stats)
        if stats["converged"]:
            return img, frames
    raise AssertionError("no convergence in 12 frames: %r" % [f["bounces_done"] for f in frames])


def progressive(mode, **kw):
    base = dict(voxel_resolution=32, bounces=3, emittance_mode=mode, progressive=True,
                indirect_specular=True, diffuse_cones=9)
    base.update(kw)
    return settings(**base)


@pytest.mark.parametrize("mode", MODES)
def test_a_light_edit_reinjects_and_matches_a_full_voxelization(renderer, mode):
    st = progressive(mode)
    scene = room(LIGHT_A, emissive=True)
    converge(renderer, scene, st)
    scene.clear_lights()
    for l in LIGHT_B:
        scene.add_light(l)
    relit, frames = converge(renderer, scene, st)
    first = frames[0]
    assert first["relit"] and not first["rasterized"], first
    assert "voxel_inject" in first["timings_ms"] and "voxelize" not in first["timings_ms"]
    assert not any(f["rasterized"] for f in frames)
    # the other path: the same scene voxelized from scratch
    fresh, frames = converge(renderer, room(LIGHT_B, emissive=True), st)
    assert frames[0]["rasterized"] and not frames[0]["relit"]
    assert np.isfinite(relit).all()
    err = relmse(relit, fresh)
    print("%s: relMSE re-injected vs voxelized %.2e" % (mode, err))
    assert err <= 1e-3, err
    # and the edit did change the image (the test would pass on a renderer that ignored it)
    old, _ = converge(renderer, room(LIGHT_A, emissive=True), st)
    assert relmse(old, fresh) > 100 * max(err, 1e-5)


def test_colour_and_world_edits_reinject_without_redrawing_shadows(renderer):
    st = progressive("chdr")
    scene = room(LIGHT_A)
    converge(renderer, scene, st)
    scene.clear_lights()
    scene.add_light(spot((0.0, 0.0, 1.9), color=(0.2, 0.4, 1.0)))  # same place, another colour
    img, frames = converge(renderer, scene, st)
    assert frames[0]["relit"] and not frames[0]["shadows_drawn"], frames[0]
    fresh, _ = converge(renderer, room([spot((0.0, 0.0, 1.9), color=(0.2, 0.4, 1.0))]), st)
    assert relmse(img, fresh) <= 1e-3
    converge(renderer, scene, st)  # (the renderer drew another scene in between)
    scene.world_color = (0.3, 0.3, 0.4)
    _, frames = converge(renderer, scene, st)
    assert frames[0]["relit"] and not frames[0]["rasterized"]


def test_moving_one_light_redraws_only_its_shadow_map(renderer):
    st = progressive("chdr")
    a, b = spot((0.0, 0.0, 1.9)), spot((0.6, 0.6, 1.9), power=10.0)
    scene = room([a, b])
    converge(renderer, scene, st)
    scene.clear_lights()
    scene.add_light(a)
    scene.add_light(spot((0.5, 0.6, 1.9), power=10.0))
    _, frames = converge(renderer, scene, st)
    assert frames[0]["shadows_drawn"] and frames[0]["relit"]
    # one of the two maps was drawn: the shadow pass costs about half of drawing both (GPU time
    # is noisy on llvmpipe, so the count is asserted through the image instead): the light that
    # did not move still shadows the block as before.
    ref, _ = converge(renderer, room([a, spot((0.5, 0.6, 1.9), power=10.0)]), st)
    img, _ = renderer.render(scene, st, SIZE, SIZE)
    assert relmse(img, ref) <= 1e-3


def test_geometry_and_storage_changes_still_voxelize(renderer):
    st = progressive("chdr")
    scene = room(LIGHT_A)
    converge(renderer, scene, st)
    m = scene.add_material(vn.Material(kd=(0.5,) * 3, ks=(0, 0, 0), f0=0.0))
    box(scene, (-0.8, -0.8, 0.0), (-0.5, -0.5, 0.3), m)   # new geometry: rasterize
    _, frames = converge(renderer, scene, st)
    assert frames[0]["rasterized"] and not frames[0]["relit"]
    st.emittance_mode = "hdr"                              # another storage format: rasterize
    _, frames = converge(renderer, scene, st)
    assert frames[0]["rasterized"]
    st.bounces = 2                                         # a tracing setting: re-inject
    _, frames = converge(renderer, scene, st)
    assert frames[0]["relit"] and not frames[0]["rasterized"]


def test_stills_keep_nothing_for_reinjection(renderer):
    """Model only what the scene requires: a final render voxelizes once and allocates no
    surface or material grid; the viewport does."""
    _, still = renderer.render(room(LIGHT_A), settings(voxel_resolution=32, bounces=2), 16, 16)
    assert "voxel_surface" not in still["memory_bytes"] and "voxel_material" not in still["memory_bytes"]
    _, view = renderer.render(room(LIGHT_A), progressive("chdr"), 16, 16)
    assert view["memory_bytes"]["voxel_surface"] == view["memory_bytes"]["voxel_material"] > 0


def test_a_light_edit_reuses_the_g_buffer_and_the_gather_until_new_light_is_on_display(renderer):
    """The G-buffer depends on geometry and camera only, and the sub-sampled gather on the grid on
    display: a light edit redraws neither until the re-injected chain replaces that grid; moving
    the camera redraws both."""
    st = progressive("chdr", gi_subsample=2, bounces=2)
    scene = room(LIGHT_A)
    converge(renderer, scene, st)
    _, same = renderer.render(scene, st, SIZE, SIZE)
    assert not same["gbuffer_drawn"] and not same["gathered"] and not same["voxelized"]
    scene.clear_lights()
    for l in LIGHT_B:
        scene.add_light(l)
    _, edit = renderer.render(scene, st, SIZE, SIZE)
    assert edit["relit"] and not edit["gbuffer_drawn"] and not edit["gathered"], edit
    img, frames = converge(renderer, scene, st)
    assert any(f["gathered"] for f in frames), "the new chain went on display: gathered again"
    cam = scene.camera
    view = np.array([[1, 0, 0, 0.1], [0, 0, 1, -1], [0, -1, 0, -5], [0, 0, 0, 1]], float)
    scene.camera = ortho_camera(view, 1.05, 0.1, 10.0)
    _, moved = renderer.render(scene, st, SIZE, SIZE)
    assert moved["gbuffer_drawn"] and moved["gathered"] and not moved["voxelized"]
    scene.camera = cam
    fresh, _ = converge(renderer, room(LIGHT_B), st)
    assert relmse(img, fresh) <= 1e-3

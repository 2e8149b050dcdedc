"""Temporal stability of the voxel GI (issue 11 item 4): an object moves frame by frame outside a
closed room that the camera looks into. No light passes the room's opaque walls either way, so
the room's image in Cycles does not change at all; any frame-to-frame change VCT shows in the
room is its own flicker — voxels swimming as the grid refits to new scene bounds, or light
leaking through the walls at coarse mips.

The frames are rendered as an animation renders them (Settings.animation_grid, keep_grid from
the second frame on: the add-on's `-a` path, docs/gi.md "Placing the grid"): the first frame's
grid has room for the scene to grow by 9 % of its length on either side of its longest axis,
and later frames keep it while the scene fits. Stills are covered by the lattice test below.

Bound: the mean absolute frame-to-frame change of the room's pixels is at most 1 % of their mean,
below the ~2 % luminance step (Weber fraction) at which a viewer starts to see a change.
"""
import numpy as np
import pytest
from native_scene import add_point_light, box, ortho_top_camera, settings, vn

FLICKER_BOUND = 0.01


def room_with_mover(mover_x, anchor):
    """A closed 2 m room lit by a point light inside; outside it, a bright emissive 0.5 m cube at
    x = mover_x..mover_x + 0.5; with `anchor`, a small static box at x = 3 keeps the scene's bounds
    from changing as the cube moves."""
    s = vn.Scene()
    wall = s.add_material(vn.Material(kd=(0.7, 0.7, 0.7), ks=(0, 0, 0), f0=0.0))
    hot = s.add_material(vn.Material(kd=(0.5, 0.5, 0.5), ks=(0, 0, 0), f0=0.0, emission=(20.0,) * 3))
    box(s, (-1, -1, -1), (1, 1, 1), wall, inward=True)
    box(s, (mover_x, -0.25, -0.25), (mover_x + 0.5, 0.25, 0.25), hot)
    if anchor:
        box(s, (3.0, -0.1, -0.1), (3.2, 0.1, 0.1), wall)
    add_point_light(s, (0.0, 0.0, 0.6), 5.0)
    s.world_color = (0.0, 0.0, 0.0)
    s.camera = ortho_top_camera(0.95, height=0.8, near=0.01, far=3.0)  # inside, looking at the floor
    return s


def flicker(renderer, anchor, frames=6, step=0.05, animation=True):
    st = settings(voxel_resolution=64, diffuse_cones=5, bounces=2, emittance_mode="hdr",
                  indirect_specular=False)
    imgs = []
    for f in range(frames):
        st.animation_grid = animation
        st.keep_grid = animation and f > 0
        img, _stats = renderer.render(room_with_mover(1.3 + step * f, anchor), st, 48, 48)
        imgs.append(img[..., :3].astype(np.float64))
    imgs = np.array(imgs)
    assert np.isfinite(imgs).all() and imgs.mean() > 0.1
    return np.abs(np.diff(imgs, axis=0)).mean(axis=(1, 2, 3)) / imgs.mean()


def test_an_object_moving_within_the_scene_bounds_does_not_flicker_the_room(renderer):
    """The grid stays where it is: what is left is light leaking through the walls."""
    for animation in (False, True):
        f = flicker(renderer, anchor=True, animation=animation)
        assert f.max() <= FLICKER_BOUND, (animation, f)


def test_an_object_that_moves_the_scene_bounds_does_not_flicker_the_room(renderer):
    """The bounds grow by 0.25 m of 2.8 (8.9 %) over the six frames: within the animation
    grid's room, so no voxel moves."""
    f = flicker(renderer, anchor=False)
    assert f.max() <= FLICKER_BOUND, f


def test_still_grids_lie_on_a_world_lattice(renderer):
    """A still's grid is a function of the bounds alone (no history): its voxel size is 2^(k/64) m
    and its origin a whole number of voxels. Bounds that move by less than the lattice's steps
    move no voxel: the mover creeps 2 mm a frame (the bounds' length 2.800 -> 2.810 m, 0.36 %,
    less than one 1.09 % step of the voxel ladder; their centre 5 mm, 0.11 voxel, at most one
    change of the origin's rounding), so at least three of the five frame pairs keep their grid,
    and those are as still as the anchored scene's."""
    st = settings(voxel_resolution=64, diffuse_cones=5, bounces=2, emittance_mode="hdr",
                  indirect_specular=False)
    grids, imgs = [], []
    for f in range(6):
        img, _stats = renderer.render(room_with_mover(1.3 + 0.002 * f, False), st, 48, 48)
        imgs.append(img[..., :3].astype(np.float64))
        g = renderer.voxel_grid()
        v = g["voxel_size"]
        k = 64 * np.log2(v)
        assert abs(k - round(k)) < 1e-3, v
        o = np.array(g["origin"]) / v
        assert np.allclose(o, np.round(o), atol=1e-3), g
        lo, hi = np.array(g["origin"]), np.array(g["origin"]) + v * np.array(g["dims"])
        assert np.all(lo <= np.array(g["content_lo"]) + 1e-6) and np.all(hi >= np.array(g["content_hi"]) - 1e-6), g
        assert g["content_hi"][0] == pytest.approx(1.8 + 0.002 * f, abs=1e-5), g
        grids.append((round(k), tuple(np.round(o).astype(int))))
    same = [i for i in range(5) if grids[i] == grids[i + 1]]
    assert len(same) >= 3, grids
    imgs = np.array(imgs)
    change = np.abs(np.diff(imgs, axis=0)).mean(axis=(1, 2, 3)) / imgs.mean()
    assert change[same].max() <= FLICKER_BOUND, change

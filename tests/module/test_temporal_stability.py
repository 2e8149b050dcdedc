"""Temporal stability of the voxel GI (issue 11 item 4): an object moves frame by frame outside a
closed room that the camera looks into. No light passes the room's opaque walls either way, so
the room's image in Cycles does not change at all; any frame-to-frame change VCT shows in the
room is its own flicker — voxels swimming as the grid refits to new scene bounds, or light
leaking through the walls at coarse mips.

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


def flicker(renderer, anchor, frames=6, step=0.05):
    st = settings(voxel_resolution=64, diffuse_cones=5, bounces=2, emittance_mode="hdr",
                  indirect_specular=False)
    imgs = []
    for f in range(frames):
        img, _stats = renderer.render(room_with_mover(1.3 + step * f, anchor), st, 48, 48)
        imgs.append(img[..., :3].astype(np.float64))
    imgs = np.array(imgs)
    assert np.isfinite(imgs).all() and imgs.mean() > 0.1
    return np.abs(np.diff(imgs, axis=0)).mean(axis=(1, 2, 3)) / imgs.mean()


def test_an_object_moving_within_the_scene_bounds_does_not_flicker_the_room(renderer):
    """The grid stays where it is: what is left is light leaking through the walls."""
    f = flicker(renderer, anchor=True)
    assert f.max() <= FLICKER_BOUND, f


@pytest.mark.xfail(strict=True, reason="the grid is refitted exactly to the new bounds every frame, "
                   "so every voxel moves by a fraction of a voxel (1-9 % flicker); snapping it to a "
                   "world lattice moves walls off the grid's border, which coarse mips turn into "
                   "leaks (docs/accuracy.md, 'Walls inside the grid lose light at coarse mips')")
def test_an_object_that_moves_the_scene_bounds_does_not_flicker_the_room(renderer):
    f = flicker(renderer, anchor=False)
    assert f.max() <= FLICKER_BOUND, f

"""The Cornell box, shared by cornell_spot.py, cornell_area.py, cornell_point.py, cornell_sun.py.

Geometry: "Cornell Box Data", Cornell University Program of Computer Graphics
(https://www.graphics.cornell.edu/online/box/data.html): coordinates in millimetres, Y up, the
camera at (278, 273, -800) looking +Z with +Y up, focal length 35 mm, film 25 mm x 25 mm.
The numbers below are those published values (the box is not quite rectangular in the data:
the floor is 552.8 / 549.6 wide at the front / back, the ceiling and the top of the walls 556).

Conversion to Blender (metres, Z up) is the proper rotation + translation
    X = (278 - x) / 1000,   Y = z / 1000,   Z = y / 1000
(det = +1, so nothing is mirrored: the red wall, x ~ 556, is on the camera's left at X ~ -0.278;
the green wall, x = 0, on its right at X = +0.278; the camera sits at (0, -0.8, 0.273) looking +Y).

Materials: the published reflectances are spectra; as Principled BSDF base colours we use the
linear-RGB approximations of them commonly used by renderer test scenes (white 0.725/0.71/0.68,
red 0.63/0.065/0.05, green 0.14/0.45/0.091).  Specular 0, roughness 0.5: matte.
"""
import math

from _common import (DEG, add_camera, black_world, clear_scene, mesh_object, orient_faces,
                     principled)

# --- published data, millimetres (x, y, z), Y up ------------------------------------------------
FLOOR = [(552.8, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 559.2), (549.6, 0.0, 559.2)]
CEILING = [(556.0, 548.8, 0.0), (556.0, 548.8, 559.2), (0.0, 548.8, 559.2), (0.0, 548.8, 0.0)]
BACK_WALL = [(549.6, 0.0, 559.2), (0.0, 0.0, 559.2), (0.0, 548.8, 559.2), (556.0, 548.8, 559.2)]
RIGHT_WALL = [(0.0, 0.0, 559.2), (0.0, 0.0, 0.0), (0.0, 548.8, 0.0), (0.0, 548.8, 559.2)]    # green
LEFT_WALL = [(552.8, 0.0, 0.0), (549.6, 0.0, 559.2), (556.0, 548.8, 559.2), (556.0, 548.8, 0.0)]  # red
LIGHT = [(343.0, 548.8, 227.0), (343.0, 548.8, 332.0), (213.0, 548.8, 332.0), (213.0, 548.8, 227.0)]
SHORT_BLOCK = [
    [(130.0, 165.0, 65.0), (82.0, 165.0, 225.0), (240.0, 165.0, 272.0), (290.0, 165.0, 114.0)],
    [(290.0, 0.0, 114.0), (290.0, 165.0, 114.0), (240.0, 165.0, 272.0), (240.0, 0.0, 272.0)],
    [(130.0, 0.0, 65.0), (130.0, 165.0, 65.0), (290.0, 165.0, 114.0), (290.0, 0.0, 114.0)],
    [(82.0, 0.0, 225.0), (82.0, 165.0, 225.0), (130.0, 165.0, 65.0), (130.0, 0.0, 65.0)],
    [(240.0, 0.0, 272.0), (240.0, 165.0, 272.0), (82.0, 165.0, 225.0), (82.0, 0.0, 225.0)],
]
TALL_BLOCK = [
    [(423.0, 330.0, 247.0), (265.0, 330.0, 296.0), (314.0, 330.0, 456.0), (472.0, 330.0, 406.0)],
    [(423.0, 0.0, 247.0), (423.0, 330.0, 247.0), (472.0, 330.0, 406.0), (472.0, 0.0, 406.0)],
    [(472.0, 0.0, 406.0), (472.0, 330.0, 406.0), (314.0, 330.0, 456.0), (314.0, 0.0, 456.0)],
    [(314.0, 0.0, 456.0), (314.0, 330.0, 456.0), (265.0, 330.0, 296.0), (265.0, 0.0, 296.0)],
    [(265.0, 0.0, 296.0), (265.0, 330.0, 296.0), (423.0, 330.0, 247.0), (423.0, 0.0, 247.0)],
]
CAMERA_POS = (278.0, 273.0, -800.0)
CAMERA_LENS_MM = 35.0
CAMERA_FILM_MM = 25.0      # square film: fov = 2 atan(12.5 / 35) = 39.3 deg

WHITE = (0.725, 0.71, 0.68)
RED = (0.63, 0.065, 0.05)
GREEN = (0.14, 0.45, 0.091)


def to_blender(p):
    """Cornell (mm, Y up) -> Blender (m, Z up)."""
    x, y, z = p
    return ((278.0 - x) / 1000.0, z / 1000.0, y / 1000.0)


BOX_CENTRE = to_blender((278.0, 274.4, 279.6))
LIGHT_CENTRE = to_blender((278.0, 548.8, 279.5))           # centre of the published light quad
LIGHT_SIZE = ((343.0 - 213.0) / 1000.0, (332.0 - 227.0) / 1000.0)   # 0.130 m (X) x 0.105 m (Y)
CEILING_Z = 548.8 / 1000.0


def _quad_object(name, quads, material, reference, outward):
    verts, faces = [], []
    for q in quads:
        base = len(verts)
        verts.extend(to_blender(p) for p in q)
        faces.append(tuple(range(base, base + len(q))))
    faces = orient_faces(verts, faces, reference, outward)
    return mesh_object(name, verts, faces, material)


def build_box(scene, with_ceiling=True):
    """Walls, floor, ceiling and the two blocks; camera as in the Cornell data; black world.
    Wall normals point into the box, block normals out of the blocks."""
    white = principled('cornell_white', WHITE)
    red = principled('cornell_red', RED)
    green = principled('cornell_green', GREEN)
    c = BOX_CENTRE
    _quad_object('floor', [FLOOR], white, c, outward=False)
    if with_ceiling:
        _quad_object('ceiling', [CEILING], white, c, outward=False)
    _quad_object('back_wall', [BACK_WALL], white, c, outward=False)
    _quad_object('right_wall_green', [RIGHT_WALL], green, c, outward=False)
    _quad_object('left_wall_red', [LEFT_WALL], red, c, outward=False)
    sb_c = to_blender((186.0, 82.5, 168.5))
    tb_c = to_blender((368.5, 165.0, 351.5))
    _quad_object('short_block', SHORT_BLOCK, white, sb_c, outward=True)
    _quad_object('tall_block', TALL_BLOCK, white, tb_c, outward=True)

    cam_loc = to_blender(CAMERA_POS)
    # Looking along +Y (Cornell +z) with +Z (Cornell +y) up: rotate the camera's -Z onto +Y.
    add_camera(scene, cam_loc, (90.0 * DEG, 0.0, 0.0), lens=CAMERA_LENS_MM, sensor=CAMERA_FILM_MM,
               clip=(0.05, 20.0))
    black_world(scene)
    return scene


def new_cornell_scene(with_ceiling=True):
    scene = clear_scene()
    build_box(scene, with_ceiling=with_ceiling)
    return scene


CORNELL_RESOLUTION = (512, 512)    # the Cornell camera's film is square
FOV_DEG = 2.0 * math.degrees(math.atan(0.5 * CAMERA_FILM_MM / CAMERA_LENS_MM))

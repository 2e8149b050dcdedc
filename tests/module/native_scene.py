"""Scene-building helpers for the native module tests."""
import math
import os
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILD_PYTHON = pathlib.Path(os.environ.get("VCT_NATIVE_PATH", ROOT / "build" / "python"))
if str(BUILD_PYTHON) not in sys.path:
    sys.path.insert(0, str(BUILD_PYTHON))

import vct_native as vn  # noqa: E402  (the test command builds the module first)


def ortho_camera(view, half_size, near, far):
    """Orthographic camera with world -> camera matrix `view`, covering [-half, half]^2 across
    the view, clipping at near / far (OpenGL projection, as Blender gives it)."""
    proj = np.diag([1.0 / half_size, 1.0 / half_size, -2.0 / (far - near), 1.0])
    proj[2, 3] = -(far + near) / (far - near)
    return vn.Camera(np.asarray(view, float), proj, near, far, True)


def perspective_camera(eye, target, fov_deg, aspect, near=0.1, far=100.0):
    """Perspective camera at `eye` looking at `target` (+Z up), OpenGL projection as Blender's;
    returns (camera, world -> camera matrix, projection matrix)."""
    eye, target = np.asarray(eye, float), np.asarray(target, float)
    f = target - eye
    f /= np.linalg.norm(f)
    up = np.array([0.0, 0.0, 1.0]) if abs(f[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    s = np.cross(f, up)
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = s, u, -f
    view[:3, 3] = -view[:3, :3] @ eye
    t = 1.0 / math.tan(math.radians(fov_deg) / 2.0)
    proj = np.zeros((4, 4))
    proj[0, 0], proj[1, 1] = t / aspect, t
    proj[2, 2], proj[2, 3] = -(far + near) / (far - near), -2.0 * far * near / (far - near)
    proj[3, 2] = -1.0
    return vn.Camera(view, proj, near, far, False), view, proj


def ortho_top_camera(half_size, height=10.0, center=(0.0, 0.0), near=None, far=None):
    """Orthographic camera at `height` looking down -Z, covering [-half, half]^2 around center;
    near / far default to 0.01 and 2 times the height."""
    view = np.eye(4)
    view[0, 3] = -center[0]
    view[1, 3] = -center[1]
    view[2, 3] = -height
    return ortho_camera(view, half_size, 0.01 * height if near is None else near,
                        2.0 * height if far is None else far)


def quad(scene, corners, normal, material):
    p = np.asarray(corners, np.float32)
    n = np.tile(np.asarray([normal], np.float32), (4, 1))
    scene.add_mesh(p, n, np.zeros((0, 2), np.float32),
                   np.array([[0, 1, 2], [0, 2, 3]], np.uint32),
                   np.array([material, material], np.int32))


def plane_scene(half=5.0, z=0.0, kd=0.8):
    """A square diffuse plane (no specular) at height z."""
    s = vn.Scene()
    m = s.add_material(vn.Material(kd=(kd, kd, kd), ks=(0, 0, 0), f0=0.0))
    quad(s, [[-half, -half, z], [half, -half, z], [half, half, z], [-half, half, z]], [0, 0, 1], m)
    s.world_color = (0.0, 0.0, 0.0)
    return s, m


def pixel_of(x, y, half, size, center=(0.0, 0.0)):
    """Image (row, col) whose centre sees world (x, y) under ortho_top_camera; row 0 = bottom."""
    col = int(round(((x - center[0]) / half + 1.0) * 0.5 * size - 0.5))
    row = int(round(((y - center[1]) / half + 1.0) * 0.5 * size - 0.5))
    return row, col


def world_of(row, col, half, size):
    return ((col + 0.5) / size * 2.0 - 1.0) * half, ((row + 0.5) / size * 2.0 - 1.0) * half


def box(scene, lo, hi, material, inward=False, omit=()):
    """Six quads of an axis-aligned box; normals outward (or inward: a room seen from inside).
    omit: sides left out, as (axis, +1 or -1) of the side (e.g. (1, 1): the +y side)."""
    x0, y0, z0 = lo
    x1, y1, z1 = hi
    s = -1.0 if inward else 1.0
    faces = [
        ([[x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]], [0, 0, s]),
        ([[x0, y0, z0], [x0, y1, z0], [x1, y1, z0], [x1, y0, z0]], [0, 0, -s]),
        ([[x1, y0, z0], [x1, y1, z0], [x1, y1, z1], [x1, y0, z1]], [s, 0, 0]),
        ([[x0, y0, z0], [x0, y0, z1], [x0, y1, z1], [x0, y1, z0]], [-s, 0, 0]),
        ([[x0, y1, z0], [x0, y1, z1], [x1, y1, z1], [x1, y1, z0]], [0, s, 0]),
        ([[x0, y0, z0], [x1, y0, z0], [x1, y0, z1], [x0, y0, z1]], [0, -s, 0]),
    ]
    sides = [(2, 1), (2, -1), (0, 1), (0, -1), (1, 1), (1, -1)]  # of `faces`, in order
    for (corners, n), side in zip(faces, sides):
        if side in omit:
            continue
        # inward: reverse the winding with the normal, so that front faces face the inside
        quad(scene, corners[::-1] if inward else corners, n, material)


CUBE_AXES = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]


def add_point_light(scene, position, intensity, name="", radius=0.0):
    """A point light as the add-on exports it (addon/export/light.py): six 90-degree frusta (a
    cube map), isotropic, one name. Returns the six light indices."""
    return [scene.add_light(vn.Light(position=tuple(position), direction=a, intensity=(intensity,) * 3,
                                     fov=math.pi / 2, profile_axis=a, radius=radius), name)
            for a in CUBE_AXES]


def relmse(a, b, eps=0.01):
    """Relative MSE of two images over R, G, B: mean (a - b)^2 / (b^2 + eps), b the reference (the
    metric of tests/cycles/compare.py)."""
    a, b = np.asarray(a)[..., :3].astype(np.float64), np.asarray(b)[..., :3].astype(np.float64)
    return float(np.mean((a - b) ** 2 / (b ** 2 + eps)))


def settings(**kw):
    st = vn.Settings()
    for k, v in kw.items():
        setattr(st, k, v)
    return st

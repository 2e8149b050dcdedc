"""Camera: the scene camera -> ``vct_native.Camera`` and the render resolution."""

from dataclasses import dataclass, field

import numpy as np


@dataclass
class CameraDesc:
    """Arguments of ``vct_native.Camera``."""
    view: np.ndarray = field(default_factory=lambda: np.eye(4))        # world -> camera
    projection: np.ndarray = field(default_factory=lambda: np.eye(4))  # OpenGL convention
    near: float = 0.1
    far: float = 100.0
    ortho: bool = False

    def kwargs(self):
        return dict(view=self.view, projection=self.projection, near=self.near, far=self.far,
                    ortho=self.ortho)

    def to_native(self, vn):
        return vn.Camera(**self.kwargs())


def resolution(render):
    """(width, height) in pixels, as Blender computes it (percentage, integer division)."""
    pct = render.resolution_percentage
    return max(1, render.resolution_x * pct // 100), max(1, render.resolution_y * pct // 100)


def view_matrix(matrix_world):
    """World -> camera matrix. Blender renders through the camera's matrix with its scale
    removed (each axis normalised), so a scaled camera object does not distort the view."""
    m = np.array(matrix_world, dtype=np.float64).reshape(4, 4)
    lengths = np.linalg.norm(m[:3, :3], axis=0)
    m[:3, :3] /= np.where(lengths > 0.0, lengths, 1.0)
    return np.linalg.inv(m)


def export_camera(camera_object, depsgraph, render):
    """(CameraDesc, problems) of an evaluated camera object for the render settings ``render``."""
    problems = []
    cam = camera_object.data
    width, height = resolution(render)
    # calc_matrix_camera applies sensor fit, shift, pixel aspect and the orthographic scale.
    projection = camera_object.calc_matrix_camera(
        depsgraph, x=width, y=height,
        scale_x=render.pixel_aspect_x, scale_y=render.pixel_aspect_y)
    ortho = cam.type == 'ORTHO'
    if cam.type == 'PANO':
        problems.append("panoramic cameras are not supported: rendered as perspective")
    if cam.dof.use_dof:
        problems.append("depth of field is not supported")
    desc = CameraDesc(
        view=view_matrix(camera_object.matrix_world),
        projection=np.array(projection, dtype=np.float64),
        near=float(cam.clip_start),
        far=float(cam.clip_end),
        ortho=ortho,
    )
    return desc, problems

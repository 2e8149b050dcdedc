"""Camera: the scene camera -> ``vct_native.Camera`` and the render resolution."""

from dataclasses import dataclass, field

import numpy as np

from .unsupported import text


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


class BadCamera(ValueError):
    """The scene camera cannot be rendered from (the message says why, for the user)."""


# Blender's camera parameters for an object that is not a camera (BKE_camera_params_init):
# calc_matrix_camera gives a 50 mm lens on a 36 mm sensor; the clip range is 0.1-100 m.
DEFAULT_CLIP = (0.1, 100.0)


def view_matrix(matrix_world, name="camera"):
    """World -> camera matrix. Blender renders through the camera's matrix with its scale
    removed (each axis normalised), so a scaled camera object does not distort the view. A
    camera scaled to zero (or with a non-finite transform) has no view: BadCamera."""
    m = np.array(matrix_world, dtype=np.float64).reshape(4, 4)
    lengths = np.linalg.norm(m[:3, :3], axis=0)
    if not np.isfinite(m).all() or not (lengths > 1e-12).all():
        raise BadCamera("the scene camera '%s' is scaled to zero (or its transform is not finite): "
                        "it has no view to render" % name)
    m[:3, :3] /= lengths
    inv = np.linalg.inv(m)
    if not np.isfinite(inv).all():
        raise BadCamera("the scene camera '%s' has a degenerate transform: it has no view to render" % name)
    return inv


def ortho_depth_problem(desc, bounds):
    """A message when an orthographic camera's clip range is so long that its depth steps (linear
    depth in a 32-bit float: (far - near) * 2^-24 at clip start) exceed 1e-4 of the scene's size:
    surfaces closer together than a step show through each other (a 1e9 m range: 60 m steps; a
    board 1 m over a floor flickered through, docs/reliability.md). Perspective depth is reversed-Z
    float, fine to 1e-6 ... 1e9 m. None when fine."""
    if not desc.ortho or bounds is None:
        return None
    lo, hi = (np.asarray(b, dtype=np.float64) for b in bounds)
    size = float(np.linalg.norm(hi - lo))
    step = (desc.far - desc.near) * 2.0 ** -24
    if not (size > 0.0) or step <= 1e-4 * size:
        return None
    return text('camera_ortho_depth', desc.far - desc.near, step, step / size)


def export_camera(camera_object, depsgraph, render):
    """(CameraDesc, problems) of an evaluated camera object for the render settings ``render``."""
    problems = []
    # Blender lets any object be the scene camera; like Cycles, render through its transform
    # with the default lens, and say so.
    cam = camera_object.data if camera_object.type == 'CAMERA' else None
    if cam is None:
        problems.append(text('camera_not_a_camera', camera_object.type))
    width, height = resolution(render)
    # calc_matrix_camera applies sensor fit, shift, pixel aspect and the orthographic scale.
    projection = camera_object.calc_matrix_camera(
        depsgraph, x=width, y=height,
        scale_x=render.pixel_aspect_x, scale_y=render.pixel_aspect_y)
    ortho = cam is not None and cam.type == 'ORTHO'
    if cam is not None and cam.type == 'PANO':
        problems.append(text('camera_panoramic'))
    if cam is not None and cam.dof.use_dof:
        problems.append(text('camera_dof'))
    near, far = (float(cam.clip_start), float(cam.clip_end)) if cam is not None else DEFAULT_CLIP
    desc = CameraDesc(
        view=view_matrix(camera_object.matrix_world, camera_object.name),
        projection=np.array(projection, dtype=np.float64),
        near=near,
        far=far,
        ortho=ortho,
    )
    return desc, problems

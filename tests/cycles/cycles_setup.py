"""Shared Cycles set-up for the cross-check harness (imported by Blender scripts in this folder).

Only bpy is needed; nothing here is imported by the add-on.
"""
import time

import bpy


def configure_direct_only(scene, samples=256, width=None, height=None, filter_width=0.01, seed=0):
    """Cycles, CPU, direct light only, no denoising, linear output.

    Direct light only = ``max_bounces = 0`` (the camera ray's first hit is shaded with next-event
    estimation and MIS against the lights; no further bounce).  The per-type bounce limits are also 0.

    ``filter_width`` 0.01 px (Blackman-Harris) samples each pixel at its centre, which is what a rasteriser
    without anti-aliasing does; use 1.5 (Blackman-Harris) for Blender's default look.
    """
    scene.render.engine = 'CYCLES'
    c = scene.cycles
    c.device = 'CPU'
    c.samples = int(samples)
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.max_bounces = 0
    c.diffuse_bounces = 0
    c.glossy_bounces = 0
    c.transmission_bounces = 0
    c.volume_bounces = 0
    c.transparent_max_bounces = 8   # alpha transparency is not light transport; keep Blender's default
    c.caustics_reflective = False
    c.caustics_refractive = False
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.light_sampling_threshold = 0.0  # no probabilistic light termination: unbiased and less noise
    c.seed = int(seed)
    c.use_animated_seed = False
    # Not 'BOX': Blender's Cycles sync forces the box filter's width to 1 px (measured: edges come
    # out anti-aliased), while Blackman-Harris honours the width down to 0.01 px.
    c.pixel_filter_type = 'BLACKMAN_HARRIS'
    c.filter_width = float(filter_width)
    if hasattr(c, 'film_exposure'):
        c.film_exposure = 1.0
    scene.render.film_transparent = False
    if width:
        scene.render.resolution_x = int(width)
    if height:
        scene.render.resolution_y = int(height)
    scene.render.resolution_percentage = 100
    scene.render.use_border = False
    scene.render.use_compositing = False
    scene.render.use_sequencer = False
    scene.render.use_persistent_data = False
    scene.render.threads_mode = 'AUTO'
    # EXR is written with the linear scene data whatever the view transform is; make the view
    # neutral anyway so that a PNG written by mistake is not Filmic.
    scene.view_settings.view_transform = 'Standard'
    scene.view_settings.look = 'None'
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.sequencer_colorspace_settings.name = 'sRGB'
    s = scene.render.image_settings
    s.file_format = 'OPEN_EXR'
    s.color_mode = 'RGBA'
    s.color_depth = '32'
    s.exr_codec = 'ZIP'
    # Motion blur / DOF off: the VCT renderer has neither.
    scene.render.use_motion_blur = False
    if scene.camera is not None:
        scene.camera.data.dof.use_dof = False


def render_to_exr(scene, path):
    """Render the scene's frame and write an EXR. Returns the wall time of the render in seconds."""
    scene.render.filepath = path
    scene.render.use_file_extension = False
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=True, scene=scene.name)
    return time.perf_counter() - t0


def load_exr_pixels(path):
    """Float RGBA pixels of an EXR as a numpy array [H, W, 4], row 0 = bottom (Blender's order)."""
    import numpy as np
    img = bpy.data.images.load(path, check_existing=False)
    w, h = img.size
    buf = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(buf)
    bpy.data.images.remove(img)
    return buf.reshape(h, w, 4)


def configure_full_gi(scene, samples=1024, width=None, height=None, bounces=8, filter_width=0.01,
                      seed=0):
    """Cycles, CPU, full global illumination (the ground truth of the GI cross-check).

    Everything of :func:`configure_direct_only` (CPU, no denoising, no adaptive sampling, no
    clamping, no light-sampling threshold, 0.01 px Blackman-Harris = point sampling at pixel
    centres, linear EXR), but with ``bounces`` for the total and for every per-type limit
    (diffuse, glossy, transmission, transparent; volume 0: no volumes in the scenes).  Caustics
    stay on as in Blender's defaults (physically right; VCT has none, the scenes are matte enough
    that they hardly matter).  Blender's defaults are max 12 / diffuse 4 / glossy 4, which cuts
    the diffuse interreflection of a Cornell box after four bounces; 8 of each are measured to
    be converged (docs/accuracy.md).
    """
    configure_direct_only(scene, samples=samples, width=width, height=height,
                          filter_width=filter_width, seed=seed)
    c = scene.cycles
    c.max_bounces = int(bounces)
    c.diffuse_bounces = int(bounces)
    c.glossy_bounces = int(bounces)
    c.transmission_bounces = int(bounces)
    c.transparent_max_bounces = max(int(bounces), 8)
    c.volume_bounces = 0
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.blur_glossy = 0.0

"""Draw a texture through the viewport's own code path (viewport.region_batch and the image
shader named by compat.image_shader_name) into an offscreen buffer and print its pixels.

    vct-blender -b --factory-startup --python gpu_image_shader.py

In background mode Blender's gpu module is usable only once the GPU is initialised; a one-sample
4x4 EEVEE render of an empty scene does that (~5 s on llvmpipe). Prints
'VCT_GPU {"shader": ..., "pixels": [[r, g, b, a], ...], "builtins_error": ...}'.
"""
import json

import bpy
import gpu
from mathutils import Matrix

from vct import compat, viewport

scene = bpy.context.scene
for obj in list(scene.objects):
    bpy.data.objects.remove(obj)
cam = bpy.data.objects.new("cam", bpy.data.cameras.new("cam"))
scene.collection.objects.link(cam)
scene.camera = cam
scene.render.engine = compat.eevee_engine()
scene.eevee.taa_render_samples = 1
scene.render.resolution_x = scene.render.resolution_y = 4
bpy.ops.render.render()

name = compat.image_shader_name()
W, H = 8, 4
values = [0.0] * (W * H * 4)
for y in range(H):
    for x in range(W):
        values[(y * W + x) * 4:(y * W + x) * 4 + 4] = [x / W, y / H, 0.5, 1.0]
texture = gpu.types.GPUTexture((W, H), format='RGBA16F', data=gpu.types.Buffer('FLOAT', len(values), values))
batch = viewport.region_batch(W, H)     # the viewport's quad, built with the image shader
shader = gpu.shader.from_builtin(name)
offscreen = gpu.types.GPUOffScreen(W, H)
with offscreen.bind():
    fb = gpu.state.active_framebuffer_get()
    fb.clear(color=(0.0, 0.0, 0.0, 0.0))
    with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
        # pixel coordinates -> clip space, as a region's 2D view does
        gpu.matrix.load_matrix(Matrix.Identity(4))
        gpu.matrix.load_projection_matrix(Matrix.Identity(4))
        gpu.matrix.translate((-1.0, -1.0))
        gpu.matrix.scale((2.0 / W, 2.0 / H))
        shader.uniform_sampler("image", texture)
        batch.draw(shader)
    pixels = fb.read_color(0, 0, W, H, 4, 0, 'FLOAT')
pixels.dimensions = W * H * 4
try:
    gpu.shader.from_builtin('NO_SUCH_SHADER')
    builtins_error = ""
except ValueError as ex:
    builtins_error = str(ex)
print("VCT_GPU " + json.dumps({"version": list(bpy.app.version), "shader": name, "width": W, "height": H,
                               "pixels": [list(pixels[i:i + 4]) for i in range(0, W * H * 4, 4)],
                               "builtins_error": builtins_error}), flush=True)

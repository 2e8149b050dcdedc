"""The VCT render engine: thin glue between Blender's render callbacks and ``vct_native``.

Python decides what to render (``export``); the native module renders it in its own EGL
context. The native Renderer is created once per Blender process and reused by every render.
"""

import sys
import threading
import time
import traceback

import bpy
import gpu
import numpy as np

from . import _native
from . import compat
from . import export
from . import viewport
from .export import geometry as geometry_export
from .export import passes as render_passes


# The viewport frame in flight on the process-wide renderer (one at a time):
# "owner" -> (engine token, view key, scene generation, start time).
_ASYNC = {}


class Cancelled(Exception):
    """The user pressed Esc."""


def native_renderer(vn):
    """The process-wide ``vn.Renderer``, created on first use.

    It lives on the native module object, which Python never unloads, so that disabling and
    re-enabling the add-on (which reloads these modules) does not create a second GL context.
    The renderer is never destroyed from Python: its GL context belongs to its own thread.
    """
    renderer = getattr(vn, "_vct_process_renderer", None)
    if renderer is None:
        renderer = vn.Renderer()
        vn._vct_process_renderer = renderer
    return renderer


def _frames_from_command_line():
    """``blender -b … -f N`` renders frames one by one through Blender's animation path
    (is_animation is set), but each is a still: it must fit its own grid as F12 does."""
    args = sys.argv[:sys.argv.index("--")] if "--" in sys.argv else sys.argv  # Blender's own
    return bpy.app.background and any(a in ("-f", "--render-frame") for a in args) and \
        not any(a in ("-a", "--render-anim") for a in args)


def animation_grid(engine, scene):
    """(animation_grid, keep_grid) for this render: an animation's frames share a grid with room
    to grow, kept from its first frame on (native Settings, docs/gi.md "Placing the grid").
    Frames asked for with ``-f`` are stills."""
    animation = bool(getattr(engine, "is_animation", False)) and not _frames_from_command_line()
    return animation, animation and scene.frame_current != scene.frame_start


def render_cancellable(engine, vn, renderer, *args):
    """``renderer.render(*args)``, stopped when Blender asks to (Esc, Ctrl-C): a watcher thread
    polls ``engine.test_break()`` while the native render runs without the GIL, and cancels it
    (the native side stops within one band of the deferred pass or one voxel pass)."""
    done = threading.Event()

    def watch():
        while not done.wait(0.05):
            try:
                if engine.test_break():
                    renderer.cancel()
                    return
            except ReferenceError:  # the engine is gone
                return

    watcher = threading.Thread(target=watch, name="vct-cancel-watch", daemon=True)
    watcher.start()
    try:
        return renderer.render(*args)
    except vn.Cancelled:
        raise Cancelled() from None
    finally:
        done.set()
        watcher.join()


class VCTRenderEngine(bpy.types.RenderEngine):
    bl_idname = "VCT"
    bl_label = "VCT"
    bl_use_preview = False               # material previews stay with EEVEE: docs/viewport.md
    bl_use_eevee_viewport = True         # Material Preview shading uses EEVEE; Rendered uses VCT
    bl_use_shading_nodes_custom = False  # materials use Blender's shader nodes
    bl_use_postprocess = True

    def _check_break(self):
        if self.test_break():
            raise Cancelled()

    def render(self, depsgraph):
        try:
            self._render(depsgraph)
        except Cancelled:
            self.update_stats("", "Cancelled")
        except Exception as ex:  # never let an exception escape into Blender's render job
            traceback.print_exc()
            self.report({'ERROR'}, "VCT: %s: %s" % (type(ex).__name__, ex))

    def _render(self, depsgraph):
        t0 = time.perf_counter()

        self.update_stats("", "VCT | Loading renderer")
        try:
            vn = _native.load()
        except ImportError as ex:
            self.report({'ERROR'}, str(ex))
            return
        self._check_break()

        self.update_stats("", "VCT | Exporting scene")
        try:
            # The viewport's geometry path (export/geometry.py): one mesh per datablock however
            # many objects or instances draw it, placed by per-instance matrices.
            exported = export.export_scene(depsgraph, self._check_break,
                                           cache=geometry_export.GeometryCache(viewport.counters()))
        except export.NoCamera as ex:
            self.report({'ERROR'}, "VCT: %s" % ex)
            return
        for line in exported.issues.messages():
            self.report({'WARNING'}, "VCT: " + line)
        self.update_progress(0.2)
        self._check_break()

        try:
            scene, settings = export.to_native(vn, exported, self._check_break, counters=viewport.counters())
        except ValueError as ex:
            self.report({'ERROR'}, "VCT: the renderer rejected the scene: %s" % ex)
            return
        exported.release_pixels()   # the native scene holds its own copy of every texture
        # An animation keeps its voxel grid from frame to frame while the scene fits in it, so
        # that an object moving the scene's bounds moves no voxel (docs/gi.md "Placing the
        # grid"); its first frame, and every still, fits a grid of its own.
        settings.animation_grid, settings.keep_grid = animation_grid(self, depsgraph.scene)
        t_export = time.perf_counter() - t0
        self.update_progress(0.3)
        self._check_break()

        self.update_stats("", "VCT | Starting renderer")
        try:
            renderer = native_renderer(vn)
        except RuntimeError as ex:  # vn.ContextError names every EGL device tried
            self.report({'ERROR'}, "VCT: cannot create the OpenGL context: %s" % ex)
            return
        self._check_break()

        width, height = exported.width, exported.height
        passes = self._requested_passes(depsgraph)
        self.update_stats("", "VCT | Rendering %d x %d, %d triangles, %d light frusta" % (
            width, height, exported.triangle_count, len(exported.lights)))
        try:
            image, stats = render_cancellable(self, vn, renderer, scene, settings, width, height,
                                              [p.native for p in passes])
        except ValueError as ex:
            self.report({'ERROR'}, "VCT: the renderer rejected the scene: %s" % ex)
            return
        self.update_progress(0.9)
        if isinstance(stats, dict):
            viewport.LAST_FINAL_STATS.clear()
            viewport.LAST_FINAL_STATS.update({k: stats.get(k) for k in viewport.UPLOAD_STATS})
            # What the renderer holds (GPU buffers and textures by name): benchmarks/soak.py.
            viewport.LAST_FINAL_STATS["memory_bytes"] = dict(stats.get("memory_bytes") or {})
            viewport.COUNTERS["final_renders"] += 1
            viewport.COUNTERS["mesh_uploads"] += int(stats.get("mesh_uploads", 0))
        # (a renderer warning under a title the export reported already, e.g. emittance clipping,
        # which the export names with its light or emitter: reported once)
        reported = {exported.issues.TITLES.get(k, k) for k in exported.issues.kinds()}
        for warning in stats.get("warnings", ()) if isinstance(stats, dict) else ():
            if warning.split(":", 1)[0] not in reported:
                self.report({'WARNING'}, "VCT: %s" % warning)

        full = image
        image, width, height = self._render_region(depsgraph.scene.render, full)
        pass_images = stats.get("passes", {}) if isinstance(stats, dict) else {}
        result = self.begin_result(0, 0, width, height, layer=depsgraph.view_layer.name)
        try:
            # row 0 is the bottom in both.
            layer = result.layers[0]
            if layer.passes.find_by_name("Combined", "") is not None:
                compat.set_pass_pixels(layer.passes["Combined"], image)
            missing = []
            for p in passes:
                target = layer.passes.find_by_name(p.name, "")
                if target is None or p.native not in pass_images:
                    missing.append(p.name)
                    continue
                compat.set_pass_pixels(target, self._render_region(depsgraph.scene.render,
                                                                   pass_images[p.native])[0])
            if missing:
                self.report({'WARNING'}, "VCT: render passes left empty: %s" % ", ".join(missing))
        finally:
            self.end_result(result)
        self.update_progress(1.0)

        timings = stats.get("timings_ms", {}) if isinstance(stats, dict) else {}
        gpu_ms = sum(v for v in timings.values() if isinstance(v, (int, float)))
        self.update_stats("", "VCT | Done: export %.0f ms, render %.0f ms" % (
            1000.0 * t_export, gpu_ms))

    def _requested_passes(self, depsgraph):
        """The view layer's supported passes on (export/passes.py), reporting the ones VCT
        cannot fill: unsupported kinds, and all of them under a debug view."""
        view_layer = depsgraph.view_layer
        left_out = render_passes.unsupported(view_layer)
        if left_out:
            self.report({'WARNING'}, "VCT: render passes not supported, left empty: %s" % ", ".join(left_out))
        passes = render_passes.requested(view_layer)
        view = depsgraph.scene.vct.debug_view
        if passes and view != 'FULL':
            self.report({'WARNING'}, "VCT: render passes are left empty under Debug View '%s' "
                        "(Render Properties > Debug); Combined shows the debug view" % view)
            return []
        return passes

    def update_render_passes(self, scene=None, renderlayer=None):
        """The passes a render of ``renderlayer`` makes: the compositor's Render Layers node
        and the render result list these."""
        for p in render_passes.registered(renderlayer):
            self.register_pass(scene, renderlayer, p.name, p.channels, p.chan_id, p.type)

    # -- interactive viewport (docs/viewport.md) ------------------------------------------------
    def view_update(self, context, depsgraph):
        try:
            vn = _native.load()
            if getattr(self, "_vct_sync", None) is None:
                self._vct_sync = viewport.ViewportSync(vn)
                self._vct_last = None
            changed = self._vct_sync.update(depsgraph, hud=depsgraph.scene.vct.show_hud)
            if changed:
                self._vct_stale()
            self._vct_error = None
        except Exception as ex:  # an exception must not escape into Blender's draw loop
            traceback.print_exc()
            self._vct_error = "%s: %s" % (type(ex).__name__, ex)
            self.update_stats("", "VCT | Error: %s" % self._vct_error)

    def _vct_stale(self):
        """The image must be rendered again (the frame in flight, if any, shows the old scene)."""
        self._vct_last = None
        self._vct_generation = getattr(self, "_vct_generation", 0) + 1

    def view_draw(self, context, depsgraph):
        sync = getattr(self, "_vct_sync", None)
        if sync is None or sync.scene is None or getattr(self, "_vct_error", None):
            return
        t0 = time.perf_counter()
        try:
            self._view_draw(context, depsgraph, sync)
            del viewport.DRAW_MS[:-63]
            viewport.DRAW_MS.append(1000.0 * (time.perf_counter() - t0))
        except Exception as ex:
            traceback.print_exc()
            self._vct_error = "%s: %s" % (type(ex).__name__, ex)
            self.update_stats("", "VCT | Error: %s" % self._vct_error)

    def _view_draw(self, context, depsgraph, sync):
        """Pipelined (docs/viewport.md "Not blocking Blender"): the render thread renders the
        next frame (``render_async``) while this draws the last finished one; a timer tags a
        redraw when the frame is done, and the draw that follows only uploads it."""
        scene = depsgraph.scene
        region, rv3d = context.region, context.region_data
        viewport.COUNTERS["draws"] += 1
        if sync.update_settings(context.scene, context.scene.vct.show_hud):
            self._vct_stale()
        width, height = viewport.render_size(region.width, region.height,
                                             scene.vct.resolution_scale)
        cam = viewport.viewport_camera(rv3d)
        key = (width, height, cam.view.tobytes(), cam.projection.tobytes(), cam.ortho)
        renderer = native_renderer(sync.vn)
        generation = getattr(self, "_vct_generation", 0)
        pending = _ASYNC.get("owner")
        mine = pending is not None and pending[0] is self._vct_token()
        if mine and renderer.ready:
            _ASYNC.pop("owner", None)   # (taken even if it raised: the next draw starts another)
            try:
                result = renderer.poll()
            except sync.vn.Cancelled:   # a cancel meant for a final render stopped it: again
                result = None
                self._vct_stale()
            if result is not None:
                self._take_frame(result, pending, generation, sync)
            pending, mine = None, False
        elif renderer.in_flight and renderer.ready and not mine and \
                (pending is None or time.perf_counter() - pending[3] > 1.0):
            # A frame nobody takes: another viewport's whose editor was closed, or one started
            # before the add-on was reloaded (the renderer outlives this module).
            try:
                renderer.poll()
            except Exception:   # its error was for a viewport that is gone
                pass
            _ASYNC.pop("owner", None)
            pending = None
        last = getattr(self, "_vct_last", None)
        if (last is None or last[0] != key) and pending is None and not renderer.in_flight:
            sync.scene.camera = cam.to_native(sync.vn)
            renderer.render_async(sync.scene, sync.settings, width, height)
            _ASYNC["owner"] = (self._vct_token(), key, generation, time.perf_counter())
            viewport.LAST_STATS["in_flight"] = True
            self._watch_frame(renderer)
        elif (last is None or last[0] != key) and not mine:
            self._watch_frame(renderer)   # the renderer is busy with another's frame: try again
        texture = getattr(self, "_vct_texture", None)
        if texture is None:
            return   # nothing finished yet: the timer redraws when the first frame is done

        batch = viewport.region_batch(region.width, region.height)
        gpu.state.blend_set('ALPHA_PREMULT')
        self.bind_display_space_shader(scene)
        shader = gpu.shader.from_builtin(compat.image_shader_name())
        shader.uniform_sampler("image", texture)
        batch.draw(shader)
        self.unbind_display_space_shader()
        gpu.state.blend_set('NONE')

    def _vct_token(self):
        token = getattr(self, "_vct_token_obj", None)
        if token is None:
            token = self._vct_token_obj = object()
        return token

    def _take_frame(self, result, pending, generation, sync):
        """The finished frame into the texture that draws show, and into COUNTERS/LAST_STATS."""
        _token, key, started_generation, t0 = pending
        image, stats = result
        width, height = image.shape[1], image.shape[0]
        viewport.count_render(stats)
        # float32: Blender's gpu.types.Buffer has no half format (3.4 to 4.5), and numpy's
        # float16 -> float32 costs more than the bytes it saves (docs/viewport.md).
        self._vct_texture = gpu.types.GPUTexture(
            (width, height), format='RGBA16F',
            data=gpu.types.Buffer('FLOAT', width * height * 4, image.ravel()))
        frame_ms = 1000.0 * (time.perf_counter() - t0)
        # Not converged: a bounce pass remains, draw again (spec Figure 5.24). A frame that
        # neither voxelized nor ran a bounce pass made no progress, and the next one would
        # not either: a scene without geometry has nothing to voxelize, yet the renderer
        # reports it unconverged. Redrawing it would re-render every frame while idle.
        settled = (stats["converged"] or not stats["voxelized"]) and started_generation == generation
        self._vct_last = (key if settled else None, self._vct_texture)
        self.update_stats("", viewport.stats_line(stats, frame_ms, sync))
        viewport.LAST_STATS.clear()
        viewport.LAST_STATS.update(stats, frame_ms=frame_ms, settled=settled, in_flight=False)
        if not settled:
            self.tag_redraw()

    def _watch_frame(self, renderer):
        """A timer that tags a redraw of this viewport once the frame in flight is done."""
        if getattr(self, "_vct_watching", False):
            return
        self._vct_watching = True

        def check():
            try:
                if renderer.in_flight and not renderer.ready:
                    return 0.004
                self._vct_watching = False
                self.tag_redraw()
            except ReferenceError:   # the engine is gone with its viewport
                pass
            return None

        bpy.app.timers.register(check, first_interval=0.004)

    @staticmethod
    def _render_region(render, image):
        """(pixels, width, height) of the part of the full frame that Blender's result covers.

        With a render region (border) the result covers only the region; VCT renders the whole
        frame and crops it. The region is computed as Blender does: border * frame size,
        truncated to whole pixels.
        """
        full_h, full_w = image.shape[:2]
        if not render.use_border:
            return image, full_w, full_h
        x0, x1 = (int(f * full_w) for f in (render.border_min_x, render.border_max_x))
        y0, y1 = (int(f * full_h) for f in (render.border_min_y, render.border_max_y))
        x0, x1 = min(max(x0, 0), full_w), min(max(x1, 0), full_w)
        y0, y1 = min(max(y0, 0), full_h), min(max(y1, 0), full_h)
        if x1 <= x0 or y1 <= y0:
            return image, full_w, full_h
        return np.ascontiguousarray(image[y0:y1, x0:x1]), x1 - x0, y1 - y0


def register():
    bpy.utils.register_class(VCTRenderEngine)


def unregister():
    bpy.utils.unregister_class(VCTRenderEngine)

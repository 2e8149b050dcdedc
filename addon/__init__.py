"""VCT: real-time voxel cone traced global illumination for Blender.

Only registration lives here (as in Cycles' add-on); see engine.py for the render callbacks.
"""

bl_info = {
    "name": "VCT Render Engine",
    "author": "VCT developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Render Properties > Render Engine > VCT",
    "description": "Real-time global illumination by voxel cone tracing, rendered on the GPU",
    "doc_url": "",
    "tracker_url": "",
    "support": "COMMUNITY",
    "category": "Render",
}

if "bpy" in locals():
    # Reload Scripts: forget the old submodules so that the imports below load them afresh.
    # (vct_native itself stays loaded: an extension module cannot be re-imported.)
    import sys
    for _name in [n for n in sys.modules if n.startswith(__name__ + ".")]:
        del sys.modules[_name]

import bpy  # noqa: E402,F401

from . import engine, presets, properties, ui  # noqa: E402


def register():
    properties.register()
    presets.register()
    engine.register()
    ui.register()


def unregister():
    ui.unregister()
    engine.unregister()
    presets.unregister()
    properties.unregister()

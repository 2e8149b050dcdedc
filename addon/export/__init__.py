"""Blender data -> native renderer structs, one module per Blender concept.

Each module turns Blender data into plain descriptions (dataclasses and numpy arrays that mirror
the ``vct_native`` constructors, see docs/native-api.md) and converts them with ``to_native(vn)``,
so the exporters can be tested inside Blender without a GPU or the native module.
"""

from .scene import Issues, NoCamera, SceneExport, export_scene, to_native

__all__ = ["Issues", "NoCamera", "SceneExport", "export_scene", "to_native"]

"""What the export warns about: every Blender input it cannot honour (or only approximates), each
with the feature name docs/mapping.md's table "Every Blender input" gives it and the text of the
once-per-render warning that reports it.

Every warning detail in ``addon/export`` comes from ``WARNED`` through ``text`` (or ``named``), so
the table below is the one list of them. ``tests/blender/test_mapping_table.py`` reads it (with
``passes.UNSUPPORTED`` and compat's Principled layer tables, the other sources of warned names),
without importing anything, and checks that each feature name has a row marked "warned" in
docs/mapping.md and each such row names one of them. A warning added here without a row there, or
added as a bare string literal in ``addon/export``, fails that test.

Feature names contain no ',' or ':' (the table's status cell lists them after "warned:").
"""

# key: (feature name in docs/mapping.md, warning text: a %-format of the call's arguments).
# A feature of None is named by the warning's first argument, from a table of its own
# (compat._UNSUPPORTED_3 / _UNSUPPORTED_4: the Principled layers).
WARNED = {
    # --- camera (camera.py; issues kind "camera") ---
    'camera_not_a_camera': (
        "Scene camera that is not a camera object",
        "the scene camera is a %s object, not a camera: rendered through its transform "
        "with Blender's default lens (50 mm, clip 0.1-100 m)"),
    'camera_panoramic': ("Panoramic camera",
                         "panoramic cameras are not supported: rendered as perspective"),
    'camera_dof': ("Depth of field", "depth of field is not supported"),
    'camera_ortho_depth': (
        "Orthographic clip range too long for the depth precision",
        "orthographic clip range %.3g m gives depth steps of %.3g m, %.2g of the scene's size: "
        "surfaces closer than that may show through each other; shorten Clip Start/End"),

    # --- scene features (features.py; issues kind "feature": the feature name is the issue's) ---
    'motion_blur': ("Motion blur", "rendered without"),
    'holdout_collection': ("Holdout", "collection '%s' renders normally"),
    'holdout_object': ("Holdout", "object '%s' renders normally"),
    'indirect_only': ("Indirect Only", "collection '%s' renders directly visible"),
    'shadow_catcher': ("Shadow Catcher", "object '%s' renders normally"),
    'ray_visibility': ("Ray visibility", "'%s' (%s off) renders as if visible"),
    'hair_particles': ("Hair particles", "'%s' on '%s' not rendered"),
    'hair_curves': ("Hair curves", "'%s' not rendered"),
    'point_cloud': ("Point cloud", "'%s' not rendered"),
    'volume_object': ("Volume object", "'%s' not rendered"),

    # --- meshes (geometry.py, mesh.py; kinds "nonfinite", "uv") ---
    'nonfinite_triangles': ("Non-finite vertices", "%d triangles"),
    'nonfinite_instance': ("Instance transform past the float range", "%s"),
    'uv_maps_differ': ("Materials of one object naming different UV Maps",
                       "materials name UV Maps %s: '%s' used"),
    'uv_map_missing': ("UV Map node naming a layer the mesh lacks",
                       "no UV Map '%s': the active one used"),

    # --- lights (light.py; kind "light") ---
    'negative_power': ("Negative light power", "negative power %g %s: VCT cannot subtract light"),

    # --- materials (material.py; kinds "material", "texture") ---
    'shader': ("Other shaders", "'%s' shader not supported: default grey"),
    'volume_only': ("Volume shader",
                    "'%s' volume shader not supported: renders as an opaque black surface"),
    'volume_beside': ("Volume shader", "'%s' volume shader not supported: ignored"),
    'principled_layer': (None, "%s not supported: %s"),
    'alpha_approximated': ("Fractional alpha", "Alpha: %s approximated: alpha-tested at %.2f"),
    'transparent_tint': ("Tinted Transparent BSDF",
                         "Transparent BSDF: tinted colour not supported: white"),
    'node_ignored': ("Other nodes on a supported input", "%s: '%s' node ignored"),
    'separate_color_mode': ("Separate Color in HSV or HSL mode",
                            "%s: Separate Color in %s mode not supported: ignored"),
    'normal_map_space': ("Normal Map in Object or World space",
                         "Normal Map: %s space not supported"),
    'texture_no_image': ("Image Texture without an image", "%s: Image Texture without an image"),
    'texture_no_pixels': ("Image without pixels", "%s: image '%s' has no pixels"),
    'texture_projection': ("Image Texture projection Box or Sphere or Tube",
                           "%s: Image Texture projection %s not supported: flat"),
    'texture_coordinates': ("Texture coordinates other than UV",
                            "%s: '%s' texture coordinates not supported: UV used"),
    'mapping_linked': ("Linked Mapping inputs", "Mapping: linked %s not supported: ignored"),
    'mapping_type': ("Mapping of type Normal", "Mapping: type %s not supported: ignored"),
    'mapping_unlinked_vector': ("Mapping with an unlinked Vector",
                                "Mapping: unlinked Vector not supported: UV used"),
    'mixed_coordinates': ("Textures of one material with different Mappings or UV Maps",
                          "textures with different Mappings or UV Maps not supported: "
                          "all use those of %s"),
    'texture_downscaled': ("Images larger than Max Texture Size", "%d x %d -> %d x %d"),

    # --- world (world.py; kind "world") ---
    'world_shader': ("Other world shaders", "'%s' world shader not supported: world colour used"),
    'world_strength_node': ("Node on the world Strength", "world Strength: '%s' node ignored"),
    'sky_texture': ("Sky Texture",
                    "world Color: 'Sky Texture' not supported (only Environment Texture images; "
                    "bake the sky to an image): its unlinked colour used"),
    'world_color_node': ("Other nodes on the world Color", "world Color: '%s' node ignored"),
    'env_no_image': ("Environment Texture without an image",
                     "Environment Texture without an image ignored"),
    'env_projection': ("Environment Texture Mirror Ball projection",
                       "Environment Texture '%s': %s projection not supported (only "
                       "Equirectangular): ignored"),
    'env_vector': ("Environment vector other than Generated",
                   "Environment Texture vector from '%s' ignored: the view direction used"),
    'env_mapping_scale': ("Environment Mapping of zero scale",
                          "Mapping scale %s ignored (zero or not finite)"),
    'env_mapping_location': ("Environment Mapping Location",
                             "Mapping location ignored (the environment is infinitely far)"),
    'env_mapping_node': ("Nodes on environment Mapping inputs", "Mapping %s: '%s' node ignored"),
    'env_mapping_no_vector': ("Environment Mapping without a vector input",
                              "Mapping without a vector input: the view direction used"),
    'env_unreadable': ("Unreadable environment image",
                       "Environment Texture image '%s' unreadable (%s): ignored"),
    'env_no_pixels': ("Environment image without pixels",
                      "Environment Texture image '%s' has no pixels (missing file?): ignored"),
    'env_downscaled': ("Environment image larger than Max Texture Size",
                       "Environment Texture image '%s' downscaled from %dx%d to %dx%d "
                       "(Max Texture Size)"),
    'env_aspect': ("Environment image not twice as wide as high",
                   "Environment Texture image '%s' is %dx%d, not 2:1: read as equirectangular "
                   "anyway"),
    'env_no_sun': ("Sun from World Image without a compact bright region",
                   "Sun from World Image: '%s' has no region brighter than %g x its median "
                   "radiance (%s; peak %s) within 30 degrees: no light made"),

    # --- emittance (scene.py, emittance.py; kinds "emittance", "emittance_chdr") ---
    'emittance_clips': ("Radiance above the range of Emittance LDR or Compressed HDR",
                        "strongest %s at %.3g"),
    'emittance_clips_detail': ("Radiance above the range of Emittance LDR or Compressed HDR",
                               "indirect light up to %.3g times too dark; use %s"),
}


def text(key, *args):
    """The warning text of ``WARNED[key]`` formatted with ``args``."""
    return WARNED[key][1] % args


def named(key, *args):
    """(feature name, warning text) of ``WARNED[key]``: the name and detail of an issue whose
    name is the feature itself (issues kind "feature")."""
    return WARNED[key][0], text(key, *args)

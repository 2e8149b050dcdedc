"""Settings: ``scene.vct`` and Blender's render settings -> ``vct_native.Settings``."""


def export_settings(scene, final=True):
    """Attribute values for ``vct_native.Settings`` (native enum spellings are lowercase).

    ``final``: a final (F12) render, which must show every bounce at once, so ``progressive``
    (one bounce pass per viewport frame) is off whatever the property says.
    """
    vct = scene.vct
    return {
        "shadow_map_size": int(vct.shadow_map_size),
        "shadow_filter": vct.shadow_filter.lower(),
        "pcss_light_size_scale": float(vct.pcss_light_size_scale),
        "shadow_bias_constant": float(vct.shadow_bias_constant),
        "shadow_bias_normal": float(vct.shadow_bias_normal),
        "normal_mapping": bool(vct.normal_mapping),
        "debug_view": vct.debug_view.lower(),
        "voxel_debug_mip": int(vct.voxel_debug_mip),
        "film_transparent": bool(scene.render.film_transparent),
        "gi": bool(vct.gi),
        "voxel_resolution": int(vct.voxel_resolution),
        "grid_override": bool(vct.grid_override),
        "grid_min": tuple(float(c) for c in vct.grid_min),
        "grid_max": tuple(float(c) for c in vct.grid_max),
        "emittance_mode": vct.emittance_mode.lower(),
        "raster_mode": vct.raster_mode.lower(),
        "voxel_lod_error": float(vct.voxel_lod_error),
        "indirect_diffuse": bool(vct.indirect_diffuse),
        "indirect_specular": bool(vct.indirect_specular),
        "ambient_occlusion": bool(vct.ambient_occlusion),
        "near_field_occlusion": bool(vct.near_field_occlusion),
        "diffuse_cones": int(vct.diffuse_cones),
        "gi_subsample": int(vct.gi_subsample),
        "gi_subsample_min_rows": int(vct.gi_subsample_min_rows),
        "bounces": int(vct.bounces),
        "progressive": bool(vct.progressive) and not final,
        "hud": bool(vct.show_hud) and not final,   # viewport only: never in a final render
        "step_scale": float(vct.step_scale),
        "opacity_threshold": float(vct.opacity_threshold),
        "mip_bias": float(vct.mip_bias),
        "max_distance": float(vct.max_distance),
        "specular_aperture_max": float(vct.specular_aperture_max),
        "ao_distance_scale": float(vct.ao_distance_scale),
        # Not properties: the state of an animation render (`-a`), which engine.animation_grid
        # sets on the native settings per frame; a still and the viewport fit their own grid.
        "animation_grid": False,
        "keep_grid": False,
    }


def to_native(vn, values):
    settings = vn.Settings()
    for name, value in values.items():
        setattr(settings, name, value)
    return settings

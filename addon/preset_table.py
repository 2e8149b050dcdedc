"""The one table of the Draft / Preview / Final presets, in the renderer's terms
(vct_native.Settings attribute names and values), read by the add-on (presets.py) and by the
speed/accuracy sweep (tests/cycles/gi_vct.py, benchmarks/gi_tradeoff.py). Plain Python: no bpy.

Chosen from the measured front of docs/accuracy.md (benchmarks/gi_tradeoff.py, 2026-12-20; Final's
bounces 2026-12-24): at three budgets, the setting with the lowest relMSE against Cycles averaged
over the three scenes. VIEWPORT entries only concern the interactive viewport.
"""

PRESETS = {
    # The interactive one: in the viewport every orbit frame is the gather (atrium, 640 x 360,
    # llvmpipe: 9 cones 470 ms a frame, 5 cones 423 ms, 5 cones without the specular cone less
    # again); 5 cones, no specular cone and hardware PCF shadows (not PCSS's 32 taps per light
    # and pixel) make it the fastest, at a cost in accuracy. 3 bounces since CHDR keeps the mean
    # (2026-12-20): the viewport runs one bounce pass a frame, so an orbit frame costs the same,
    # and a cold render's relMSE (spot / area / atrium) is 0.050 / 0.040 / 0.078 against 2
    # bounces' 0.044 / 0.042 / 0.104 (docs/accuracy.md "Sixth session")
    'DRAFT': dict(voxel_resolution=32, diffuse_cones=5, bounces=3, emittance_mode='chdr',
                  near_field_occlusion=True, indirect_specular=False, step_scale=0.5, gi_subsample=2, gi_subsample_min_rows=0,
                  shadow_filter='pcf', shadow_map_size=512),
    # 5 cones, not the front's 9: in the viewport every orbit frame is the gather (atrium at
    # 640 x 360 on llvmpipe, 2026-12-15: 408 ms a frame with 5 cones, 483 ms with 9). 3 bounces
    # as Draft: 0.047 / 0.046 / 0.050 against 2 bounces' 0.041 / 0.045 / 0.077
    'PREVIEW': dict(voxel_resolution=64, diffuse_cones=5, bounces=3, emittance_mode='chdr',
                    near_field_occlusion=True, indirect_specular=True, step_scale=1.0, gi_subsample=2, gi_subsample_min_rows=0,
                    shadow_filter='pcss', shadow_map_size=1024),
    # The gather is sub-sampled (4 x 4 at most) while the sub-sampled gather keeps 180 rows:
    # its error against the full-rate gather depends on the rows it keeps, not on the factor
    # (the atrium, Final otherwise, 2026-12-20: 180 rows give relMSE 0.00072 both at 1280 x 720
    # with 4 x 4 and at 640 x 360 with 2 x 2; 360 rows 0.00029; cornell_spot 1e-5), a fiftieth of
    # the preset's error against Cycles (0.036), while 4 x 4 at 1280 x 720 takes the atrium's
    # still from 14.1 to 8.9 s on llvmpipe (the 16-cone gather traced every pixel: 31 s).
    # 192 x 108 (the Cycles comparisons) keeps the full rate. 5 bounces (4 from 2026-12-20 to
    # 2026-12-24): since the cones sample half a mip finer (docs/gi.md "The cone's mip") every
    # bounce brings the three scenes closer to Cycles, and the 5th is the front's knee in the sweep
    # of 2026-12-24 (docs/accuracy.md "Speed vs accuracy (2026-12-24, twelfth session)"): relMSE
    # 0.0063 / 0.0128 / 0.0259 (spot / area / atrium) against 4 bounces' 0.0067 / 0.0140 / 0.0285
    # (mean 0.0150 against 0.0164) for a bounce pass more, 0.1-0.3 s of the atrium's 1280 x 720
    # still; a 6th buys 3 % more. The bounce passes trace 9 of the 16 cones (VCT_BOUNCE_CONES_MAX)
    'FINAL': dict(voxel_resolution=64, diffuse_cones=16, bounces=5, emittance_mode='hdr',
                  near_field_occlusion=True, indirect_specular=True, step_scale=0.5, gi_subsample=4, gi_subsample_min_rows=180,
                  shadow_filter='pcss', shadow_map_size=1024),
}
# Every preset sets the same settings, so that switching presets leaves nothing of the last one
# (tests/module/test_preset_table.py); shadow_filter / shadow_map_size / indirect_specular /
# step_scale of Preview and Final are the renderer's defaults, as measured.

VIEWPORT = {
    'DRAFT': dict(resolution_scale=0.25, progressive=True),
    'PREVIEW': dict(resolution_scale=0.5, progressive=True),
    'FINAL': dict(resolution_scale=1.0, progressive=True),
}

DESCRIPTIONS = {
    'DRAFT': "Fastest: quarter resolution viewport, 32 voxels, 5 diffuse cones, 3 bounces, no specular cones",
    'PREVIEW': "Interactive: half resolution viewport, 64 voxels, 5 diffuse cones, 3 bounces, long steps",
    'FINAL': "Quality: full resolution, 64 voxels, 16 diffuse cones, 5 bounces, HDR emittance",
}

# Renderer values -> the add-on's property values (enum identifiers are strings, upper case).
_ENUM_UPPER = ('emittance_mode', 'raster_mode', 'shadow_filter')
_ENUM_STR = ('diffuse_cones', 'gi_subsample')


def addon_values(name):
    """The preset as values of the add-on's scene.vct properties."""
    out = {}
    for key, value in PRESETS[name].items():
        if key in _ENUM_UPPER:
            value = value.upper()
        elif key in _ENUM_STR:
            value = str(value)
        out[key] = value
    out.update(VIEWPORT[name])
    return out

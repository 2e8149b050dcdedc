"""The one table of the Draft / Preview / Final presets, in the renderer's terms
(vct_native.Settings attribute names and values), read by the add-on (presets.py) and by the
speed/accuracy sweep (tests/cycles/gi_vct.py, benchmarks/gi_tradeoff.py). Plain Python: no bpy.

Chosen from the measured fronts of docs/accuracy.md: Final from the cold renders' front
(benchmarks/gi_tradeoff.py, 2026-12-24), Draft and Preview from the viewport's (orbit frames,
2026-12-24); at each budget the setting with the lowest relMSE against Cycles averaged over the
three scenes. VIEWPORT entries only concern the interactive viewport.
"""

PRESETS = {
    # Draft and Preview are the viewport's presets, chosen from its own front (2026-12-24,
    # docs/accuracy.md "Viewport presets"): an orbit frame of the atrium at 640 x 360 on llvmpipe
    # (bounces converged, voxels reused: the G-buffer, the near field and the gather) against the
    # three scenes' mean relMSE. The gather sub-sampled 4 x 4 makes the cones cheap there, so 9
    # cones cost about what 5 did, for a third less error; the near field is then the larger part
    # of a frame on llvmpipe (0.4-0.5 s at 640 x 360; about a millisecond at 1080p on an H200).
    # Draft: 32 voxels, 9 cones, no near field, no specular cone, PCF shadows: 390-520 ms a frame,
    # relMSE 0.0128 / 0.0179 / 0.0762 (spot / area / atrium; the Draft before: 5 cones, the near
    # field, 2 x 2: 960-990 ms, 0.0310 / 0.0310 / 0.0741); since the closed sides (docs/gi.md)
    # 0.0109 / 0.0157 / 0.0793; since the open sides' rays are set aside (docs/gi.md, 2026-12-24,
    # cold renders) 0.0136 / 0.0208 / 0.0764.
    'DRAFT': dict(voxel_resolution=32, diffuse_cones=9, bounces=3, emittance_mode='chdr',
                  near_field_occlusion=False, indirect_specular=False, step_scale=0.5, gi_subsample=4, gi_subsample_min_rows=0,
                  shadow_filter='pcf', shadow_map_size=512),
    # Preview: the renderer's defaults with the gather sub-sampled 4 x 4: 870-1260 ms a frame,
    # relMSE 0.0132 / 0.0204 / 0.0413 (the Preview before: 5 cones, step 1.0, 2 x 2: 1200-1270 ms,
    # 0.0321 / 0.0351 / 0.0417); since the closed sides 0.0115 / 0.0183 / 0.0403; since the open
    # sides' rays are set aside 0.0140 / 0.0223 / 0.0386.
    'PREVIEW': dict(voxel_resolution=64, diffuse_cones=9, bounces=3, emittance_mode='chdr',
                    near_field_occlusion=True, indirect_specular=True, step_scale=0.5, gi_subsample=4, gi_subsample_min_rows=0,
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
    # still; a 6th buys 2.7 % more. Since the closed sides (the sweep of the thirteenth session,
    # docs/accuracy.md "Speed vs accuracy (2026-12-24, thirteenth session)") 0.0062 / 0.0121 /
    # 0.0257, still on the front; the 5th bounce buys 7 %, a 6th 1.5 %. Since the open sides' rays
    # are set aside and the 16 cones are 45 degrees wide (docs/accuracy.md "Speed vs accuracy
    # (2026-12-24, fifteenth session)") 0.0079 / 0.0159 / 0.0257, still on the front; the 5th
    # bounce buys 7 %, a 6th 2.4 %.
    # The bounce passes trace 9 of the 16 cones (VCT_BOUNCE_CONES_MAX)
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
    'DRAFT': "Fastest: quarter resolution viewport, 32 voxels, 9 diffuse cones sub-sampled 4x4, 3 bounces, no near field, no specular cones",
    'PREVIEW': "Interactive: half resolution viewport, 64 voxels, 9 diffuse cones sub-sampled 4x4, 3 bounces",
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

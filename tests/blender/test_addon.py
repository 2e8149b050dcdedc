"""The add-on registers and unregisters cleanly."""

import json
import os

from blender_util import HELPERS, requires_blender, run_blender


@requires_blender
def test_addon_registers_and_unregisters_cleanly():
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1",
                       "--python", os.path.join(HELPERS, "addon_cycle.py")])
    run.assert_clean()
    states = {s["tag"]: s for s in run.json_lines("VCT_ADDON")}
    on_keys = ("enabled", "scene_vct", "engine_class", "light_panel", "spot_panel",
               "format_panel", "material_panel", "world_panel", "camera_panel", "own_panel",
               "passes_panel")
    for tag in ("start", "enabled again"):
        s = states[tag]
        assert "'VCT'" in s["engines"], s
        assert all(s[k] for k in on_keys), s
    off = states["disabled"]
    assert "'VCT'" not in off["engines"], off
    assert not any(off[k] for k in on_keys), off


@requires_blender
def test_scene_properties_have_the_native_defaults():
    run = run_blender(["-b", "--factory-startup", "--python-exit-code", "1",
                       "--python", os.path.join(HELPERS, "addon_cycle.py")])
    run.assert_clean()
    defaults = json.loads(next(l for l in run.stdout.splitlines()
                               if l.startswith("VCT_ADDON_DEFAULTS ")).split(" ", 1)[1])
    assert defaults == {"shadow_map_size": 1024, "shadow_filter": "PCSS",
                        "pcss_light_size_scale": 1.0, "shadow_bias_constant": 1.0,
                        "shadow_bias_normal": 1.0, "normal_mapping": True, "debug_view": "FULL"}

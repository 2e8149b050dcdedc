"""The one preset table (addon/preset_table.py) read by the add-on and the sweep."""
import importlib.util
import pathlib

from native_scene import vn

ROOT = pathlib.Path(__file__).resolve().parents[2]
_spec = importlib.util.spec_from_file_location('preset_table', ROOT / 'addon' / 'preset_table.py')
preset_table = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(preset_table)


def test_every_preset_sets_the_same_settings():
    keys = {name: set(values) for name, values in preset_table.PRESETS.items()}
    assert len(set(map(frozenset, keys.values()))) == 1, keys  # switching leaves nothing behind
    assert set(preset_table.VIEWPORT) == set(preset_table.PRESETS) == set(preset_table.DESCRIPTIONS)


def test_presets_are_valid_renderer_settings():
    for name, values in preset_table.PRESETS.items():
        st = vn.Settings()
        for key, value in values.items():
            assert hasattr(st, key), (name, key)
            setattr(st, key, value)  # raises on a bad enum name or type
            assert getattr(st, key) == value or str(getattr(st, key)).lower().endswith(str(value)), (name, key)


def test_addon_values_are_the_property_identifiers():
    v = preset_table.addon_values('FINAL')
    assert v['emittance_mode'] == 'HDR' and v['diffuse_cones'] == '16' and v['shadow_filter'] == 'PCSS'
    assert v['resolution_scale'] == 1.0

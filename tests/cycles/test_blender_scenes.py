"""Every scene script of blender_scenes/ builds, and the saved .blend holds what its docstring
promises (lights, camera, materials, triangle budget).  Needs Blender only (~15 s)."""
import json
import os
import re
import shutil
import subprocess

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
BLENDER = os.environ.get('BLENDER', shutil.which('blender') or 'blender')
SCENES = ['cornell_spot', 'cornell_area', 'cornell_point', 'cornell_sun', 'atrium', 'plane_spot',
          'box_on_plane', 'materials']

INSPECT = r'''
import bpy, json, sys, math
out = {}
for path in sys.argv[sys.argv.index('--') + 1:]:
    bpy.ops.wm.open_mainfile(filepath=path)
    sc = bpy.context.scene
    dg = bpy.context.evaluated_depsgraph_get()
    tris = 0
    for ob in sc.objects:
        if ob.type == 'MESH':
            ev = ob.evaluated_get(dg); me = ev.to_mesh(); me.calc_loop_triangles()
            tris += len(me.loop_triangles); ev.to_mesh_clear()
    lights = []
    for ob in sc.objects:
        if ob.type == 'LIGHT':
            d = ob.data
            lights.append({'type': d.type, 'energy': d.energy, 'radius': d.shadow_soft_size,
                           'spot_size': getattr(d, 'spot_size', None),
                           'spot_blend': getattr(d, 'spot_blend', None),
                           'size': getattr(d, 'size', None), 'size_y': getattr(d, 'size_y', None),
                           'shape': getattr(d, 'shape', None),
                           'location': list(ob.matrix_world.translation),
                           'direction': list(ob.matrix_world.to_3x3() @ __import__('mathutils').Vector((0, 0, -1)))})
    mats = {}
    for m in bpy.data.materials:
        nodes = [n.bl_idname for n in m.node_tree.nodes] if m.use_nodes and m.node_tree else []
        mats[m.name] = {'use_nodes': m.use_nodes, 'nodes': nodes}
    cam = sc.camera
    out[bpy.path.basename(path)] = {
        'blender': list(bpy.app.version), 'triangles': tris, 'lights': lights, 'materials': mats,
        'camera': {'type': cam.data.type, 'location': list(cam.location),
                   'forward': list(cam.matrix_world.to_3x3() @ __import__('mathutils').Vector((0, 0, -1))),
                   'angle': cam.data.angle, 'ortho_scale': cam.data.ortho_scale},
        'resolution': [sc.render.resolution_x, sc.render.resolution_y],
        'images': {i.name: {'packed': i.packed_file is not None, 'size': list(i.size),
                            'colorspace': i.colorspace_settings.name} for i in bpy.data.images},
        'world': list(sc.world.color),
    }
print('INSPECT_JSON ' + json.dumps(out))
'''


@pytest.fixture(scope='module')
def scenes(tmp_path_factory):
    d = tmp_path_factory.mktemp('scenes')
    p = subprocess.run(['bash', os.path.join(ROOT, 'blender_scenes', 'build_all.sh'), str(d)],
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    assert p.returncode == 0, p.stdout[-4000:]
    built = dict(re.findall(r'SCENE_SAVED \S+/(\w+)\.blend triangles=(\d+)', p.stdout))
    files = [str(d / (s + '.blend')) for s in SCENES]
    q = subprocess.run([BLENDER, '-b', '--factory-startup', '--python-exit-code', '1',
                        '--python-expr', INSPECT, '--'] + files,
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=600)
    assert q.returncode == 0, q.stdout[-4000:]
    line = [l for l in q.stdout.splitlines() if l.startswith('INSPECT_JSON ')][-1]
    info = json.loads(line[len('INSPECT_JSON '):])
    return {s: dict(info[s + '.blend'], reported_triangles=int(built[s])) for s in SCENES}


def test_all_built(scenes):
    assert set(scenes) == set(SCENES)
    for s, i in scenes.items():
        assert i['triangles'] == i['reported_triangles'] > 0, s


def test_atrium_budget(scenes):
    a = scenes['atrium']
    assert 100_000 <= a['triangles'] <= 250_000
    types = sorted(l['type'] for l in a['lights'])
    assert types.count('SPOT') in (2, 3) and types.count('SUN') == 1
    roughness_materials = [m for m in a['materials'] if m.startswith('drape_')]
    assert len(roughness_materials) == 3


@pytest.mark.parametrize('kind,ltype', [('spot', 'SPOT'), ('area', 'AREA'), ('point', 'POINT'),
                                        ('sun', 'SUN')])
def test_cornell(scenes, kind, ltype):
    c = scenes['cornell_' + kind]
    assert c['triangles'] == 30 and c['resolution'] == [512, 512]
    assert [l['type'] for l in c['lights']] == [ltype]
    cam = c['camera']
    assert cam['type'] == 'PERSP'
    assert cam['location'] == pytest.approx([0.0, -0.8, 0.273], abs=1e-6)
    assert cam['forward'] == pytest.approx([0.0, 1.0, 0.0], abs=1e-6)
    assert abs(cam['angle'] - 2 * __import__('math').atan(12.5 / 35.0)) < 1e-4
    assert c['world'] == [0.0, 0.0, 0.0]
    light = c['lights'][0]
    if ltype in ('SPOT', 'AREA'):
        assert light['direction'] == pytest.approx([0.0, 0.0, -1.0], abs=1e-6)
    if ltype == 'SPOT':
        assert abs(light['spot_size'] - __import__('math').radians(120)) < 1e-5
        assert abs(light['spot_blend'] - 0.15) < 1e-6
    if ltype == 'AREA':
        assert light['shape'] == 'RECTANGLE'
        assert light['size'] == pytest.approx(0.130) and light['size_y'] == pytest.approx(0.105)


def test_plane_spot(scenes):
    p = scenes['plane_spot']
    assert p['camera']['type'] == 'ORTHO' and p['camera']['ortho_scale'] == pytest.approx(10.0)
    (l,) = p['lights']
    assert l['type'] == 'SPOT' and l['energy'] == pytest.approx(1000.0)
    assert l['location'] == pytest.approx([0, 0, 4.0]) and l['direction'] == pytest.approx([0, 0, -1])


def test_materials(scenes):
    m = scenes['materials']
    mats = m['materials']
    # Blender 5.0 deprecated use_nodes: it stays True and the node tree renders (docs/mapping.md)
    assert mats['nodeless']['use_nodes'] is (tuple(m['blender']) >= (5, 0, 0))
    assert 'ShaderNodeBsdfGlass' in mats['glass_unsupported']['nodes']
    assert 'ShaderNodeNormalMap' in mats['normal_map']['nodes']
    assert 'ShaderNodeTexImage' in mats['textured']['nodes']
    imgs = m['images']
    assert imgs['checker_tex']['packed'] and imgs['checker_tex']['size'] == [256, 256]
    assert imgs['bumps_normal']['packed'] and imgs['bumps_normal']['colorspace'] == 'Non-Color'

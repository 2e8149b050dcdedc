"""Render the open .blend with Cycles, CPU, direct light only, into a linear float OpenEXR.

    blender -b --factory-startup SCENE.blend --python tests/cycles/render_cycles.py -- \
        --out OUT.exr [--samples 256] [--resolution 128x128] [--filter-width 0.01] [--json OUT.json]

Direct light only: max_bounces = 0 and diffuse/glossy/transmission/volume bounces = 0 (see
cycles_setup.configure_direct_only).  Denoising and adaptive sampling off, fixed seed.
The EXR (RGBA, 32-bit float, Combined) holds linear scene-referred values: Blender never applies
the view transform to float EXR output (checked against analytic values, radiometry.py).
Writes {"render_s", "samples", "width", "height", "exr", "blender"} to --json (and prints it).
"""
import argparse
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_setup  # noqa: E402


def lambertise_materials():
    for mat in bpy.data.materials:
        if not mat.use_nodes or mat.node_tree is None:
            continue
        nt = mat.node_tree
        for node in list(nt.nodes):
            if node.bl_idname != 'ShaderNodeBsdfPrincipled':
                continue
            diff = nt.nodes.new('ShaderNodeBsdfDiffuse')
            diff.inputs['Roughness'].default_value = 0.0
            base = node.inputs['Base Color']
            metallic = node.inputs['Metallic'].default_value
            if base.is_linked:
                mix = nt.nodes.new('ShaderNodeMixRGB')
                mix.blend_type = 'MULTIPLY'
                mix.inputs['Fac'].default_value = 1.0
                mix.inputs['Color2'].default_value = (1 - metallic, 1 - metallic, 1 - metallic, 1)
                nt.links.new(base.links[0].from_socket, mix.inputs['Color1'])
                nt.links.new(mix.outputs[0], diff.inputs['Color'])
            else:
                c = base.default_value
                diff.inputs['Color'].default_value = (c[0] * (1 - metallic), c[1] * (1 - metallic),
                                                      c[2] * (1 - metallic), 1.0)
            if node.inputs['Normal'].is_linked:
                nt.links.new(node.inputs['Normal'].links[0].from_socket, diff.inputs['Normal'])
            for link in list(node.outputs['BSDF'].links):
                nt.links.new(diff.outputs['BSDF'], link.to_socket)
            nt.nodes.remove(node)


def main():
    argv = sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else []
    p = argparse.ArgumentParser(description='Cycles direct-light-only reference render')
    p.add_argument('--out', required=True)
    p.add_argument('--samples', type=int, default=256)
    p.add_argument('--resolution', default=None, help='WxH; default: the scene\'s')
    p.add_argument('--filter-width', type=float, default=0.01)
    p.add_argument('--json', default=None)
    p.add_argument('--threads', type=int, default=0, help='0 = all cores')
    p.add_argument('--lambert', action='store_true',
                   help='diagnostic: replace every Principled BSDF by a Lambertian Diffuse BSDF '
                        '(Base Color x (1 - Metallic), no specular layer), to separate the '
                        'BRDF-model difference from light transport errors')
    a = p.parse_args(argv)
    scene = bpy.context.scene
    if a.lambert:
        lambertise_materials()
    w = h = None
    if a.resolution:
        w, h = (int(v) for v in a.resolution.lower().split('x'))
    cycles_setup.configure_direct_only(scene, samples=a.samples, width=w, height=h,
                                       filter_width=a.filter_width)
    if a.threads > 0:
        scene.render.threads_mode = 'FIXED'
        scene.render.threads = a.threads
    out = os.path.abspath(a.out)
    os.makedirs(os.path.dirname(out), exist_ok=True)
    t = cycles_setup.render_to_exr(scene, out)
    info = {'render_s': round(t, 3), 'samples': a.samples,
            'width': scene.render.resolution_x, 'height': scene.render.resolution_y,
            'exr': out, 'blender': bpy.app.version_string, 'blend': bpy.data.filepath}
    print('CYCLES_RENDER_JSON ' + json.dumps(info))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(info, f, indent=1)


main()

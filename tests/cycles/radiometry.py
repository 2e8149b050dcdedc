"""Measure Cycles' light radiometry (of the Blender running it) against analytic formulas.

Run:  blender -b --factory-startup --python tests/cycles/radiometry.py -- --out /tmp/radiometry.json
      [--quick]   (fewer, smaller renders; used by the pytest)

Scene: a 10 m x 10 m Lambertian plane (Diffuse BSDF, albedo 0.8, roughness 0) at z = 0, an
orthographic camera looking straight down (ortho_scale 10 m, odd resolution so that the centre
pixel sits on the light's foot point), Cycles direct light only, pixel filter = 0.01 px Blackman-Harris
(each pixel sampled at its centre), world black.  Each experiment renders one light and compares
every pixel with the candidate analytic models; see docs/cycles-comparison.md for the findings.
"""
import json
import math
import os
import sys
import tempfile

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cycles_setup  # noqa: E402

ALBEDO = 0.8
PLANE = 10.0


def argv_after_dashes():
    return sys.argv[sys.argv.index('--') + 1:] if '--' in sys.argv else []


def new_scene(res):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    world = bpy.data.worlds.new('black')
    world.use_nodes = False
    world.color = (0.0, 0.0, 0.0)
    if world.node_tree is not None:
        # Blender 5.0 shades every world with its nodes (use_nodes is deprecated and ignored): a
        # new world's Background is grey 0.05, which would add 0.04 to every pixel here.
        for node in world.node_tree.nodes:
            if node.type == 'BACKGROUND':
                node.inputs['Strength'].default_value = 0.0
    scene.world = world
    bpy.ops.mesh.primitive_plane_add(size=PLANE, location=(0, 0, 0))
    cam_data = bpy.data.cameras.new('cam')
    cam_data.type = 'ORTHO'
    cam_data.ortho_scale = PLANE
    cam_data.clip_start = 0.1
    cam_data.clip_end = 100.0
    cam = bpy.data.objects.new('cam', cam_data)
    cam.location = (0, 0, 30.0)
    scene.collection.objects.link(cam)
    scene.camera = cam
    return scene


def set_material(obj, kind):
    mat = bpy.data.materials.new(kind)
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new('ShaderNodeOutputMaterial')
    if kind == 'diffuse':
        bsdf = nt.nodes.new('ShaderNodeBsdfDiffuse')
        bsdf.inputs['Color'].default_value = (ALBEDO, ALBEDO, ALBEDO, 1)
        bsdf.inputs['Roughness'].default_value = 0.0
    else:
        bsdf = nt.nodes.new('ShaderNodeBsdfPrincipled')
        bsdf.inputs['Base Color'].default_value = (ALBEDO, ALBEDO, ALBEDO, 1)
        spec, rough = {'principled_spec0_r0.5': (0.0, 0.5), 'principled_spec0_r1': (0.0, 1.0),
                       'principled_spec0_r0': (0.0, 0.0),
                       'principled_default': (0.5, 0.5)}[kind]
        # 'Specular IOR Level' since 4.0: at the default IOR 1.5 the same F0 (0.08 * value)
        bsdf.inputs['Specular IOR Level' if 'Specular IOR Level' in bsdf.inputs else 'Specular'].default_value = spec
        bsdf.inputs['Roughness'].default_value = rough
    nt.links.new(bsdf.outputs[0], out.inputs['Surface'])
    obj.data.materials.clear()
    obj.data.materials.append(mat)


def add_light(scene, ltype, loc, rot=(0, 0, 0), **props):
    data = bpy.data.lights.new('L', ltype)
    for k, v in props.items():
        setattr(data, k, v)
    ob = bpy.data.objects.new('L', data)
    ob.location = loc
    ob.rotation_euler = rot
    scene.collection.objects.link(ob)
    return ob


def pixel_grid(res):
    """World x, y of every pixel centre, arrays [res, res] (row 0 = bottom)."""
    c = (np.arange(res) + 0.5 - res / 2.0) * (PLANE / res)
    x, y = np.meshgrid(c, c)
    return x, y


def smoothstep(e0, e1, x):
    t = np.clip((x - e0) / (e1 - e0), 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def render(scene, res, samples, tmpdir, name):
    cycles_setup.configure_direct_only(scene, samples=samples, width=res, height=res)
    path = os.path.join(tmpdir, name + '.exr')
    t = cycles_setup.render_to_exr(scene, path)
    px = cycles_setup.load_exr_pixels(path)
    return px[:, :, :3].mean(axis=2).astype(np.float64), t


def fit(measured, models, mask):
    """For each candidate model: ratio at the centre pixel(s) and the RMS relative error on mask."""
    res = measured.shape[0]
    c = res // 2
    out = {}
    for name, pred in models.items():
        m = measured[mask]
        p = pred[mask]
        rel = (m - p) / np.maximum(p, 1e-12)
        out[name] = {
            'centre_measured': float(measured[c - 1:c + 2, c - 1:c + 2].mean()),
            'centre_predicted': float(pred[c - 1:c + 2, c - 1:c + 2].mean()),
            'centre_ratio': float(measured[c - 1:c + 2, c - 1:c + 2].mean()
                                  / max(pred[c - 1:c + 2, c - 1:c + 2].mean(), 1e-12)),
            'rms_rel_err': float(np.sqrt(np.mean(rel ** 2))),
            'max_abs_rel_err': float(np.max(np.abs(rel))),
            'pixels': int(mask.sum()),
        }
    return out


def area_irradiance(x, y, h, sx, sy, n=24, disk=False):
    """Irradiance on the plane (per unit emitted radiance) from a rectangle sx*sy (or the ellipse
    inscribed in it) at height h facing down, by midpoint quadrature: E/L = sum cos_e cos_s / r^2 dA."""
    if disk:
        n = 48
    us = (np.arange(n) + 0.5) / n - 0.5
    E = np.zeros_like(x)
    dA = sx * sy / (n * n)
    for u in us * sx:
        for v in us * sy:
            if disk and (2 * u / sx) ** 2 + (2 * v / sy) ** 2 > 1.0:
                continue
            dx = x - u
            dy = y - v
            r2 = dx * dx + dy * dy + h * h
            E += (h * h) / (r2 * r2) * dA
    return E


def main():
    args = argv_after_dashes()
    out_path = args[args.index('--out') + 1] if '--out' in args else '/tmp/radiometry.json'
    quick = '--quick' in args
    res = 61 if quick else 101
    area_samples = 64 if quick else 512
    tmpdir = tempfile.mkdtemp(prefix='vct_radiometry_')
    results = {'blender': bpy.app.version_string, 'albedo': ALBEDO, 'plane_m': PLANE,
               'resolution': res, 'experiments': {}}
    X, Y = pixel_grid(res)
    k = ALBEDO / math.pi
    exps = results['experiments']

    # (a) point light, power P, height h, radius r.
    P, h = 1000.0, 2.0
    d2 = X * X + Y * Y + h * h
    E_unit = h / d2 ** 1.5        # irradiance per W/sr of intensity
    point_model = {'I=P/(4pi)': k * P / (4 * math.pi) * E_unit,
                   'I=P/pi': k * P / math.pi * E_unit}
    mask = np.ones_like(X, dtype=bool)
    radii = [0.0, 0.1, 0.25] if quick else [0.0, 0.1, 0.25, 0.5, 1.0]
    for r in radii:
        scene = new_scene(res)
        set_material(bpy.data.objects['Plane'], 'diffuse')
        add_light(scene, 'POINT', (0, 0, h), energy=P, shadow_soft_size=r)
        m, t = render(scene, res, 1 if r == 0 else (64 if quick else 256), tmpdir, 'point_r%g' % r)
        mdl = dict(point_model)
        # a sphere light seen as a disk of radius r facing the shading point, uniform radiance
        # I / (pi r^2): E = I cos(theta) / (d^2 + r^2)
        mdl['I=P/(4pi), E=I*cos/(d^2+r^2)'] = k * P / (4 * math.pi) * (h / np.sqrt(d2)) / (d2 + r * r)
        exps['point_P1000_h2_r%g' % r] = {'render_s': t, 'fit': fit(m, mdl, mask)}
    # radius at closer range: h = 0.5 m
    if not quick:
        for r in (0.0, 0.25):
            h2 = 0.5
            d2b = X * X + Y * Y + h2 * h2
            mdl = {'I=P/(4pi)': k * P / (4 * math.pi) * h2 / d2b ** 1.5,
                   'I=P/(4pi), E=I*cos/(d^2+r^2)': k * P / (4 * math.pi) * (h2 / np.sqrt(d2b)) / (d2b + r * r)}
            scene = new_scene(res)
            set_material(bpy.data.objects['Plane'], 'diffuse')
            add_light(scene, 'POINT', (0, 0, h2), energy=P, shadow_soft_size=r)
            m, t = render(scene, res, 1 if r == 0 else 256, tmpdir, 'point_h05_r%g' % r)
            exps['point_P1000_h0.5_r%g' % r] = {'render_s': t, 'fit': fit(m, mdl, mask)}

    # (b) spot light: size 120 deg, blend 0.15, pointing down, radius 0.
    spot_size, blend = math.radians(120.0), 0.15
    cos_half = math.cos(spot_size / 2)
    cosa = h / np.sqrt(d2)               # angle between the spot axis (down) and the direction
    smooth = (1.0 - cos_half) * blend
    ss = np.where(cosa > cos_half, smoothstep(0.0, smooth, cosa - cos_half), 0.0)
    I0 = P / (4 * math.pi)
    spot_models = {
        'I=P/(4pi)*cos(a)*smoothstep': k * I0 * cosa * ss * E_unit,
        'I=P/(4pi)*smoothstep': k * I0 * ss * E_unit,
        'I=P/(4pi)*cos(a)*smoothstep(blend*(1-cos_half) spread over cos)': None,
    }
    del spot_models['I=P/(4pi)*cos(a)*smoothstep(blend*(1-cos_half) spread over cos)']
    scene = new_scene(res)
    set_material(bpy.data.objects['Plane'], 'diffuse')
    add_light(scene, 'SPOT', (0, 0, h), energy=P, shadow_soft_size=0.0, spot_size=spot_size,
              spot_blend=blend)
    m, t = render(scene, res, 1, tmpdir, 'spot')
    # all pixels that are not at the exact cone boundary (where the pixel centre is ambiguous)
    mask_in = (cosa > cos_half + 0.002) | (cosa < cos_half - 0.002)
    mask_lit = cosa > cos_half + 0.002
    exps['spot_P1000_h2_size120_blend0.15'] = {
        'render_s': t, 'fit': fit(m, spot_models, mask_lit),
        'dark_outside_cone_max': float(m[cosa < cos_half - 0.002].max()) if (cosa < cos_half - 0.002).any() else None,
        'mask_note': 'lit pixels (cos a > cos_half + 0.002)', 'n_mask_in': int(mask_in.sum())}
    # spot with a narrow cone and a wide blend: discriminates the smoothstep argument
    spot2, blend2 = math.radians(60.0), 0.5
    ch2 = math.cos(spot2 / 2)
    sm2 = (1.0 - ch2) * blend2
    ss2 = np.where(cosa > ch2, smoothstep(0.0, sm2, cosa - ch2), 0.0)
    # alternative some engines use: smoothstep on the angle itself
    ang = np.arccos(np.clip(cosa, -1, 1))
    ss_ang = np.where(cosa > ch2, smoothstep(spot2 / 2, spot2 / 2 * (1 - blend2), ang), 0.0)
    m2 = {'I=P/(4pi)*cos(a)*smoothstep(0,(1-cos_half)*blend,cos a-cos_half)': k * I0 * cosa * ss2 * E_unit,
          'I=P/(4pi)*smoothstep(0,(1-cos_half)*blend,cos a-cos_half)': k * I0 * ss2 * E_unit,
          'I=P/(4pi)*cos(a)*smoothstep on angle': k * I0 * cosa * ss_ang * E_unit}
    scene = new_scene(res)
    set_material(bpy.data.objects['Plane'], 'diffuse')
    add_light(scene, 'SPOT', (0, 0, h), energy=P, shadow_soft_size=0.0, spot_size=spot2,
              spot_blend=blend2)
    m, t = render(scene, res, 1, tmpdir, 'spot2')
    lit2 = cosa > ch2 + 0.002
    exps['spot_P1000_h2_size60_blend0.5'] = {'render_s': t, 'fit': fit(m, m2, lit2)}
    if not quick:
        scene = new_scene(res)
        set_material(bpy.data.objects['Plane'], 'diffuse')
        add_light(scene, 'SPOT', (0, 0, h), energy=P, shadow_soft_size=0.25,
                  spot_size=spot_size, spot_blend=blend)
        m, t = render(scene, res, 256, tmpdir, 'spot_r025')
        exps['spot_P1000_h2_size120_blend0.15_r0.25'] = {'render_s': t,
                                                         'fit': fit(m, spot_models, mask_lit)}

    # (c) area light, square size s, power P, height h, facing down.
    for (s, ha, shape) in ([(0.1, 5.0, 'SQUARE'), (1.0, 2.0, 'SQUARE')] if quick else
                           [(0.1, 5.0, 'SQUARE'), (1.0, 2.0, 'SQUARE'), (2.0, 1.0, 'SQUARE'),
                            (1.0, 2.0, 'RECTANGLE_2x0.5'), (1.0, 2.0, 'DISK')]):
        scene = new_scene(res)
        set_material(bpy.data.objects['Plane'], 'diffuse')
        disk = shape == 'DISK'
        if shape == 'SQUARE':
            sx = sy = s
            add_light(scene, 'AREA', (0, 0, ha), energy=P, shape='SQUARE', size=s)
        elif disk:
            sx = sy = s
            add_light(scene, 'AREA', (0, 0, ha), energy=P, shape='DISK', size=s)
        else:
            sx, sy = 2.0, 0.5
            add_light(scene, 'AREA', (0, 0, ha), energy=P, shape='RECTANGLE', size=sx, size_y=sy)
        A = sx * sy * (math.pi / 4.0 if disk else 1.0)
        Eq = area_irradiance(X, Y, ha, sx, sy, disk=disk)   # per unit emitted radiance
        models = {}
        for name, I_normal in (('I_normal=P/4', P / 4), ('I_normal=P/pi', P / math.pi),
                               ('I_normal=P/(4pi)', P / (4 * math.pi))):
            Le = I_normal / A                       # emitted radiance of the (Lambertian) emitter
            models[name] = k * Le * Eq
        m, t = render(scene, res, area_samples, tmpdir, 'area_%s_%g' % (shape, s))
        exps['area_%s_s%g_h%g_P1000' % (shape, s, ha)] = {'render_s': t, 'samples': area_samples,
                                                          'fit': fit(m, models, mask)}

    # (d) sun, strength S, tilted by theta.
    S = 3.0
    for theta_deg in ([0.0, 60.0] if quick else [0.0, 30.0, 60.0]):
        for ang in ([0.0] if quick else [0.0, 0.00918]):
            scene = new_scene(res)
            set_material(bpy.data.objects['Plane'], 'diffuse')
            add_light(scene, 'SUN', (0, 0, 5), rot=(0, math.radians(theta_deg), 0), energy=S,
                      angle=ang)
            m, t = render(scene, res, 1 if ang == 0 else 16, tmpdir, 'sun_%g_%g' % (theta_deg, ang))
            models = {'L=albedo/pi*S*cos(theta)': np.full_like(X, k * S * math.cos(math.radians(theta_deg))),
                      'L=albedo*S*cos(theta)': np.full_like(X, ALBEDO * S * math.cos(math.radians(theta_deg)))}
            exps['sun_S3_theta%g_angle%g' % (theta_deg, ang)] = {'render_s': t, 'fit': fit(m, models, mask)}

    # (e) Principled BSDF vs Lambert under the point light (h = 2, radius 0).
    for kind in (['principled_spec0_r0.5'] if quick else
                 ['principled_spec0_r0', 'principled_spec0_r0.5', 'principled_spec0_r1', 'principled_default']):
        scene = new_scene(res)
        set_material(bpy.data.objects['Plane'], kind)
        add_light(scene, 'POINT', (0, 0, h), energy=P, shadow_soft_size=0.0)
        m, t = render(scene, res, 1, tmpdir, 'point_' + kind)
        e = fit(m, {'lambert I=P/(4pi)': point_model['I=P/(4pi)']}, mask)
        # ratio to Lambert along the +x axis at a few incidence angles
        row = res // 2
        prof = {}
        for xm in (0.0, 1.0, 2.0, 3.5, 4.5):
            i = int(round(xm / (PLANE / res) + res / 2.0 - 0.5))
            xx = X[row, i]
            prof['%.1f deg' % math.degrees(math.atan2(abs(xx), h))] = float(
                m[row, i] / point_model['I=P/(4pi)'][row, i])
        e['ratio_to_lambert_by_light_incidence'] = prof
        exps['bsdf_' + kind] = {'render_s': t, 'fit': e}

    with open(out_path, 'w') as f:
        json.dump(results, f, indent=1, sort_keys=True)
    print('RADIOMETRY_JSON', out_path)
    for name, e in exps.items():
        for mname, r in e['fit'].items():
            if isinstance(r, dict) and 'centre_measured' in r:
                print('%-45s %-55s centre %.5g / %.5g = %.4f  rms %.4f  max %.4f' % (
                    name, mname, r['centre_measured'], r['centre_predicted'], r['centre_ratio'],
                    r['rms_rel_err'], r['max_abs_rel_err']))
        if 'ratio_to_lambert_by_light_incidence' in e['fit']:
            print('   ratio to Lambert:', e['fit']['ratio_to_lambert_by_light_incidence'])


main()

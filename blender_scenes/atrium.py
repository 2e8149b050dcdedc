"""Atrium benchmark scene, in the spirit of the Sponza atrium, built procedurally (no assets).

A rectangular courtyard (nave along X, 30 m x 12 m) framed on its two long sides by two storeys
of arcades: round columns (48-segment shafts with base and capital) carrying semicircular arches,
a gallery floor with a balustrade, aisles behind the arcades closed by outer walls, end walls, and
a roof with a large opening over the courtyard.  Coloured drapes (red, green, blue cloth: a
subdivided grid with sine folds, smoothed by a Subdivision Surface modifier) hang from the
gallery.  Columns and arch bays are single objects repeated with Array modifiers, so exporting
the evaluated (after-modifier) meshes matters.  Lights: a sun through the roof opening and three
spots.  Materials: Principled BSDF with varied roughness (polished floor, matte plaster, marble
columns, bronze metal capitals, cloth).  Fully deterministic (no randomness).
Triangles after modifiers: printed as SCENE_SAVED ... triangles=N (see docs/cycles-comparison.md).
"""
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from _common import (DEG, add_camera, add_light, black_world, clear_scene, finish,  # noqa: E402
                     look_at_rotation, parse_args, principled)
import bpy  # noqa: E402

# --- layout (metres) --------------------------------------------------------------------------
HALF_LEN = 18.0          # building: x in [-18, 18]
COURT_HALF_W = 6.0       # arcade line (column centres) at y = +-6
OUTER_HALF_W = 9.5       # outer walls at y = +-9.5 (aisles 3.5 m wide)
BAY = 3.0                # column spacing along x
N_BAYS = 10              # columns at x = -15 ... 15 (11 columns), 10 arches per storey and side
X0 = -BAY * N_BAYS / 2.0
STOREYS = (              # (floor z, column height, column radius, arch top z (= next floor))
    (0.0, 4.0, 0.30, 6.5),
    (6.8, 3.2, 0.24, 11.6),
)
SLAB = 0.3               # gallery / roof slab thickness
ROOF_Z = 11.9            # underside of the roof slab... top of the second-storey arcade + slab
WALL_TOP = 13.2
SHAFT_SEGMENTS = 48
SHAFT_RINGS = 12
ARCH_SEGMENTS = 32


class MeshBuilder:
    """Accumulates vertices/faces (+ per-face material slot and smooth flag)."""

    def __init__(self):
        self.v, self.f, self.mat, self.smooth = [], [], [], []

    def add_vert(self, p):
        self.v.append((float(p[0]), float(p[1]), float(p[2])))
        return len(self.v) - 1

    def add_face(self, idx, mat=0, smooth=False):
        self.f.append(tuple(idx))
        self.mat.append(mat)
        self.smooth.append(smooth)

    def box(self, x0, x1, y0, y1, z0, z1, mat=0):
        b = len(self.v)
        for z in (z0, z1):
            for y in (y0, y1):
                for x in (x0, x1):
                    self.add_vert((x, y, z))
        for q in ((0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)):
            self.add_face([b + i for i in q], mat)

    def cylinder(self, cx, cy, r, z0, z1, seg, rings=1, mat=0, caps=True, smooth=True):
        b = len(self.v)
        for k in range(rings + 1):
            z = z0 + (z1 - z0) * k / rings
            for i in range(seg):
                a = 2.0 * math.pi * i / seg
                self.add_vert((cx + r * math.cos(a), cy + r * math.sin(a), z))
        for k in range(rings):
            for i in range(seg):
                j = (i + 1) % seg
                self.add_face([b + k * seg + i, b + k * seg + j, b + (k + 1) * seg + j,
                               b + (k + 1) * seg + i], mat, smooth)
        if caps:
            self.add_face([b + i for i in reversed(range(seg))], mat)
            top = b + rings * seg
            self.add_face([top + i for i in range(seg)], mat)

    def to_object(self, name, materials, collection):
        me = bpy.data.meshes.new(name)
        me.from_pydata(self.v, [], self.f)
        me.validate(clean_customdata=False)
        for m in materials:
            me.materials.append(m)
        me.polygons.foreach_set('material_index', self.mat)
        me.polygons.foreach_set('use_smooth', self.smooth)
        if hasattr(me, 'set_sharp_from_angle'):   # Blender 4.1+: auto smooth became edge data
            me.set_sharp_from_angle(angle=35.0 * DEG)
        else:
            me.use_auto_smooth = True
            me.auto_smooth_angle = 35.0 * DEG
        me.update()
        ob = bpy.data.objects.new(name, me)
        collection.objects.link(ob)
        return ob


def column(storey, y):
    """One column at x = X0 (repeated along x by an Array modifier): base, shaft, capital."""
    z0, h, r, _ = storey
    mb = MeshBuilder()
    base_h, cap_h = 0.25 * h / 4.0, 0.35 * h / 4.0
    mb.box(X0 - r * 1.45, X0 + r * 1.45, y - r * 1.45, y + r * 1.45, z0, z0 + base_h * 0.5, 0)
    mb.cylinder(X0, y, r * 1.25, z0 + base_h * 0.5, z0 + base_h, SHAFT_SEGMENTS, 1, 0)
    mb.cylinder(X0, y, r, z0 + base_h, z0 + h - cap_h, SHAFT_SEGMENTS, SHAFT_RINGS, 0, caps=False)
    mb.cylinder(X0, y, r * 1.2, z0 + h - cap_h, z0 + h - cap_h * 0.5, SHAFT_SEGMENTS, 2, 1)
    mb.box(X0 - r * 1.5, X0 + r * 1.5, y - r * 1.5, y + r * 1.5, z0 + h - cap_h * 0.5, z0 + h, 1)
    return mb


def arch_bay(storey, y_front, thickness, sign):
    """The wall above one bay (between the columns at X0 and X0 + BAY), with a semicircular
    opening springing from the column tops: front and back faces as radial strips around the
    arch, the soffit (intrados), and the bottom strips over the columns."""
    z0, h, r_col, z_top = storey
    zs = z0 + h                      # springing line
    S = BAY / 2.0
    xc = X0 + S
    r = S - r_col                    # the arch springs from the column's face
    mb = MeshBuilder()
    arc, bnd = [], []
    for i in range(ARCH_SEGMENTS + 1):
        t = math.pi * (1.0 - i / ARCH_SEGMENTS)      # pi .. 0: left to right
        c, s = math.cos(t), math.sin(t)
        arc.append((xc + r * c, zs + r * s))
        # radial projection onto the rectangle [xc - S, xc + S] x [zs, z_top]
        k = min(S / abs(c) if abs(c) > 1e-9 else 1e30, (z_top - zs) / s if s > 1e-9 else 1e30)
        bnd.append((xc + k * c, zs + k * s))
    corners = [(xc + S, z_top), (xc - S, z_top)]   # corner angle in (0, pi/2) and (pi/2, pi)
    ang_r = math.atan2(z_top - zs, S)
    ang_l = math.pi - ang_r
    ys = (y_front, y_front + sign * thickness)
    for side, y in enumerate(ys):
        ia = [mb.add_vert((x, y, z)) for x, z in arc]
        ib = [mb.add_vert((x, y, z)) for x, z in bnd]
        icr = mb.add_vert((corners[0][0], y, corners[0][1]))
        icl = mb.add_vert((corners[1][0], y, corners[1][1]))
        for i in range(ARCH_SEGMENTS):
            t0 = math.pi * (1.0 - i / ARCH_SEGMENTS)
            t1 = math.pi * (1.0 - (i + 1) / ARCH_SEGMENTS)
            poly = [ia[i], ia[i + 1], ib[i + 1]]
            if t0 > ang_l > t1:
                poly.append(icl)
            if t0 > ang_r > t1:
                poly.append(icr)
            poly.append(ib[i])
            if (side == 0) == (sign > 0):
                poly.reverse()
            mb.add_face(poly, 0)
    # soffit
    n = len(arc)
    front = list(range(0, n))
    back_start = n + n + 2
    for i in range(ARCH_SEGMENTS):
        q = [front[i], back_start + i, back_start + i + 1, front[i + 1]]
        if sign < 0:
            q.reverse()
        mb.add_face(q, 0, smooth=True)
    # bottom strips between the column centre and the arch's springing point
    for x0, x1 in ((xc - S, xc - r), (xc + r, xc + S)):
        a = [mb.add_vert((x0, ys[0], zs)), mb.add_vert((x1, ys[0], zs)),
             mb.add_vert((x1, ys[1], zs)), mb.add_vert((x0, ys[1], zs))]
        mb.add_face(a if sign > 0 else list(reversed(a)), 0)
    return mb


def array(ob, count, dx):
    m = ob.modifiers.new('array', 'ARRAY')
    m.count = count
    m.use_relative_offset = False
    m.use_constant_offset = True
    m.constant_offset_displace = (dx, 0.0, 0.0)
    m.use_merge_vertices = False
    return m


def drape(name, xc, y, width, z_top, z_bot, folds, amp, sign, mat, collection):
    """Cloth hanging from the gallery: a grid with vertical sine folds whose depth grows
    downwards and a slight sag, Subdivision Surface level 1 on top."""
    nu, nv = 40, 24
    mb = MeshBuilder()
    for j in range(nv + 1):
        v = j / nv                                  # 0 top .. 1 bottom
        z = z_top + (z_bot - z_top) * v
        for i in range(nu + 1):
            u = i / nu
            x = xc + (u - 0.5) * width * (1.0 - 0.12 * v)   # gathers a little at the bottom
            fold = amp * (0.25 + 0.75 * v) * math.sin(2.0 * math.pi * folds * u)
            sag = 0.15 * v * v * math.sin(math.pi * u)
            mb.add_vert((x, y - sign * (fold + sag), z - 0.2 * math.sin(math.pi * u) * v))
    for j in range(nv):
        for i in range(nu):
            a = j * (nu + 1) + i
            q = [a, a + 1, a + nu + 2, a + nu + 1]
            if sign < 0:
                q.reverse()
            mb.add_face(q, 0, smooth=True)
    ob = mb.to_object(name, [mat], collection)
    sub = ob.modifiers.new('subsurf', 'SUBSURF')
    sub.levels = 1
    sub.render_levels = 1
    return ob


def floor_tiles(mats, collection):
    mb = MeshBuilder()
    t = 1.5
    nx, ny = int(2 * HALF_LEN / t), int(2 * OUTER_HALF_W / t) + 1
    y0 = -OUTER_HALF_W
    for j in range(ny):
        for i in range(nx):
            xa, xb = -HALF_LEN + i * t, -HALF_LEN + (i + 1) * t
            ya, yb = y0 + j * t, min(y0 + (j + 1) * t, OUTER_HALF_W)
            if ya >= OUTER_HALF_W:
                continue
            b = len(mb.v)
            for p in ((xa, ya, 0), (xb, ya, 0), (xb, yb, 0), (xa, yb, 0)):
                mb.add_vert(p)
            mb.add_face([b, b + 1, b + 2, b + 3], (i + j) % 2)
    return mb.to_object('floor', mats, collection)


def shell(mats, collection):
    """Outer walls, end walls, gallery slabs, balustrades, roof with the courtyard opening."""
    mb = MeshBuilder()
    L, W, T = HALF_LEN, OUTER_HALF_W, 0.4
    # long outer walls and end walls (plaster, slot 0)
    mb.box(-L, L, W, W + T, 0.0, WALL_TOP, 0)
    mb.box(-L, L, -W - T, -W, 0.0, WALL_TOP, 0)
    mb.box(-L - T, -L, -W - T, W + T, 0.0, WALL_TOP, 0)
    mb.box(L, L + T, -W - T, W + T, 0.0, WALL_TOP, 0)
    for sgn in (1, -1):
        y_in, y_out = sgn * (COURT_HALF_W - 0.3), sgn * W
        lo, hi = min(y_in, y_out), max(y_in, y_out)
        # gallery floor slab (stone, slot 1) and the aisle roof under the top slab
        z_g = STOREYS[1][0]
        mb.box(-L, L, lo, hi, z_g - SLAB, z_g, 1)
        # balustrade on the gallery edge: rail + posts
        yb = sgn * (COURT_HALF_W - 0.15)
        mb.box(X0, -X0, yb - 0.08, yb + 0.08, z_g + 0.95, z_g + 1.05, 2)
        for k in range(N_BAYS * 6 + 1):
            x = X0 + k * BAY / 6.0
            mb.cylinder(x, yb, 0.05, z_g, z_g + 0.95, 12, 1, 2, caps=False)
        # back walls of the end bays between the arcade and the end walls
        mb.box(-L, X0 - 0.3, lo, hi, 0.0, ROOF_Z, 0)
        mb.box(-X0 + 0.3, L, lo, hi, 0.0, ROOF_Z, 0)
    # roof slab with an opening over the courtyard (4 boxes around the hole)
    zr0, zr1 = ROOF_Z, ROOF_Z + SLAB
    hx, hy = -X0 - 0.3, COURT_HALF_W - 0.3
    mb.box(-L, L, hy, W, zr0, zr1, 1)
    mb.box(-L, L, -W, -hy, zr0, zr1, 1)
    mb.box(-L, -hx, -hy, hy, zr0, zr1, 1)
    mb.box(hx, L, -hy, hy, zr0, zr1, 1)
    # parapet
    mb.box(-L, L, W - 0.3, W, zr1, WALL_TOP, 0)
    mb.box(-L, L, -W, -W + 0.3, zr1, WALL_TOP, 0)
    return mb.to_object('shell', mats, collection)


def main():
    args = parse_args(__doc__)
    scene = clear_scene()
    coll = scene.collection
    plaster = principled('plaster', (0.78, 0.72, 0.62), roughness=0.9, specular=0.3)
    stone = principled('stone', (0.62, 0.57, 0.5), roughness=0.75, specular=0.4)
    marble = principled('marble_columns', (0.85, 0.83, 0.8), roughness=0.25, specular=0.5)
    bronze = principled('bronze', (0.8, 0.5, 0.25), roughness=0.35, specular=0.5, metallic=1.0)
    floor_a = principled('floor_polished_light', (0.7, 0.66, 0.6), roughness=0.15, specular=0.5)
    floor_b = principled('floor_polished_dark', (0.25, 0.22, 0.2), roughness=0.2, specular=0.5)
    iron = principled('iron_rail', (0.08, 0.08, 0.09), roughness=0.5, specular=0.5, metallic=1.0)
    cloth = [principled('drape_red', (0.7, 0.05, 0.04), roughness=0.95, specular=0.2),
             principled('drape_green', (0.06, 0.5, 0.1), roughness=0.95, specular=0.2),
             principled('drape_blue', (0.05, 0.12, 0.65), roughness=0.95, specular=0.2)]

    floor_tiles([floor_a, floor_b], coll)
    shell([plaster, stone, iron], coll)
    for si, st in enumerate(STOREYS):
        for sgn in (1, -1):
            y = sgn * COURT_HALF_W
            col = column(st, y).to_object('columns_%d_%s' % (si, 'n' if sgn > 0 else 's'),
                                          [marble, bronze], coll)
            array(col, N_BAYS + 1, BAY)
            r_col = st[2]
            bay = arch_bay(st, y - sgn * r_col, 2 * r_col, sgn).to_object(
                'arches_%d_%s' % (si, 'n' if sgn > 0 else 's'), [stone], coll)
            array(bay, N_BAYS, BAY)
    # drapes hanging from the gallery balustrade into the ground-floor arches
    k = 0
    z_top = STOREYS[1][0] + 1.0
    for sgn in (1, -1):
        for b in range(N_BAYS):
            if b % 3 == 1:
                continue       # leave some bays open
            xc = X0 + (b + 0.5) * BAY
            drape('drape_%02d' % k, xc, sgn * (COURT_HALF_W - 0.45), BAY - 0.5, z_top, 3.2,
                  folds=4.5 + (b % 2), amp=0.2, sign=sgn, mat=cloth[k % 3], collection=coll)
            k += 1

    # lights: sun through the roof opening, three spots
    sun_dir = look_at_rotation((-4.0, -3.0, 10.0), (0.0, 0.0, 0.0))
    add_light(scene, 'sun', 'SUN', (0.0, 0.0, 20.0), sun_dir, energy=6.0,
              color=(1.0, 0.95, 0.85), angle=0.6 * DEG)
    for name, loc, target, power, color, size in (
            ('spot_nave', (-12.0, 0.0, 10.5), (-6.0, 0.0, 0.0), 6000.0, (1.0, 0.85, 0.65), 70.0),
            ('spot_drapes_n', (6.0, -3.0, 9.0), (6.0, 5.6, 4.5), 3000.0, (0.9, 0.95, 1.0), 50.0),
            ('spot_gallery_s', (-3.0, 2.0, 10.8), (-3.0, -7.5, 6.8), 2500.0, (1.0, 0.75, 0.5), 60.0)):
        add_light(scene, name, 'SPOT', loc, look_at_rotation(loc, target), energy=power,
                  color=color, radius=0.15, spot_size=size * DEG, spot_blend=0.25)

    cam_loc = (-17.0, 0.0, 1.7)
    add_camera(scene, cam_loc, look_at_rotation(cam_loc, (10.0, 0.0, 4.2)), lens=18.0,
               sensor=36.0, clip=(0.1, 200.0))
    black_world(scene, color=(0.22, 0.28, 0.38), strength=1.0)   # sky seen through the opening
    finish(scene, args.out, (960, 540))


main()

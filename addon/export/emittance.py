"""Whether the exported scene's light fits the LDR or CHDR emittance mode (docs/mapping.md, "LDR").

LDR stores each voxel's outgoing radiance as RGBA8 (shaders/voxelize.frag, Listing 7): the
injected value ``albedo / pi * E + emission`` is clamped to 1, so anything brighter is lost
without a trace (an emitter of strength 50 lights the scene 50 times too dark). CHDR keeps
it up to 127 (7-bit mantissas of a shared scale, shaders/voxel_common.glsl), HDR up to 65504. The estimate
below uses only the export:

  emitters   the emission (colour x strength) of every exported material, as stored;
  lights     the irradiance E at a typical receiver: the centre of the scene's bounding box, at
             least a quarter of its diagonal away (a light inside a room lights its far walls,
             not the surface it almost touches), E = I / (d^2 + r^2) for point, spot and area
             lights (their on-axis intensity), E = strength for suns; it enters as
             albedo / pi * E with the largest diffuse albedo of the scene's materials.
"""

import math

import numpy as np


def _max(rgb):
    return max(float(c) for c in rgb)


def strongest_radiance(materials, material_names, lights, bounds):
    """(radiance, description) of the brightest voxel radiance the scene is expected to inject,
    or (0.0, None)."""
    best = (0.0, None)
    for desc, name in zip(materials, material_names):
        e = _max(desc.emission)
        if e > best[0]:
            best = (e, "emitter '%s'" % name)
    albedo = max((_max(d.kd) for d in materials if _max(d.kd) > 0.0), default=0.0)
    if albedo <= 0.0 or not lights:
        return best
    if bounds is not None:
        lo, hi = (np.asarray(b, dtype=np.float64) for b in bounds)
        centre, min_d = 0.5 * (lo + hi), 0.25 * float(np.linalg.norm(hi - lo))
    else:
        centre, min_d = np.zeros(3), 1.0
    for light in lights:
        intensity = _max(light.intensity)
        if light.distant:
            irradiance = intensity
        else:
            d = max(float(np.linalg.norm(np.asarray(light.position) - centre)), min_d, 1e-3)
            irradiance = intensity / (d * d + light.radius * light.radius)
        radiance = albedo / math.pi * irradiance
        if radiance > best[0]:
            best = (radiance, "light '%s'" % light.name)
    return best


# The largest voxel radiance each emittance mode stores (shaders/voxel_common.glsl): LDR's RGBA8
# clamps at 1, CHDR's shared-scale word at 127; HDR's RGBA16F at 65504 (the
# image clamps there too, so HDR is not warned about).
CLIP_LIMIT = {"ldr": 1.0, "chdr": 127.0}


def emittance_clipping(settings, materials, material_names, lights, bounds):
    """(mode, strongest radiance, the mode's limit, what it is) when the emittance mode would clip
    this scene's light, else None. ``settings``: the export's settings dict."""
    mode = settings.get("emittance_mode")
    if mode not in CLIP_LIMIT or not settings.get("gi"):
        return None
    if not (settings.get("indirect_diffuse") or settings.get("indirect_specular")):
        return None   # no radiance is voxelized
    radiance, what = strongest_radiance(materials, material_names, lights, bounds)
    return (mode, radiance, CLIP_LIMIT[mode], what) if radiance > CLIP_LIMIT[mode] else None


def ldr_clipping(settings, materials, material_names, lights, bounds):
    """(strongest radiance, what it is) when LDR emittance would clip this scene's light, else None."""
    if settings.get("emittance_mode") != "ldr":
        return None
    found = emittance_clipping(settings, materials, material_names, lights, bounds)
    return (found[1], found[3]) if found else None

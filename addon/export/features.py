"""Blender features that the exporter meets and VCT cannot honour: each is named once per render.

The renderer draws every visible mesh, opaque, in one pass: it has no holdouts or ray
visibility, no transparency, no hair or volumes, one instant of time. Rather than render such a
scene differently without a word, the export lists what it left out (docs/mapping.md,
"Not supported"). Only what would change the image is listed: a feature switched off or applying
to nothing is not.
"""

from .unsupported import named

# Object types that reach render engines but not VCT (only MESH geometry is exported): their
# warning (unsupported.WARNED).
SKIPPED_OBJECT_TYPES = {
    'CURVES': 'hair_curves',
    'POINTCLOUD': 'point_cloud',
    'VOLUME': 'volume_object',
}


def check_render(render, issues):
    """Render settings: motion blur."""
    if render.use_motion_blur:
        issues.add("feature", *named('motion_blur'))


def _layer_collections(layer_collection):
    for child in layer_collection.children:
        if child.exclude:
            continue
        yield child
        yield from _layer_collections(child)


def check_view_layer(view_layer, issues):
    """Holdout and Indirect Only collections of the view layer (Cycles features)."""
    for lc in _layer_collections(view_layer.layer_collection):
        if not lc.collection.all_objects:
            continue
        if lc.holdout:
            issues.add("feature", *named('holdout_collection', lc.name))
        if getattr(lc, "indirect_only", False):
            issues.add("feature", *named('indirect_only', lc.name))


def check_objects(depsgraph, issues):
    """Per object: holdout, shadow catcher, ray visibility, hair particles, skipped types."""
    seen = set()
    for inst in depsgraph.object_instances:
        obj = inst.object
        name = obj.original.name if obj.original is not None else obj.name
        if name in seen:
            continue
        seen.add(name)
        skipped = SKIPPED_OBJECT_TYPES.get(obj.type)
        if skipped is not None:
            issues.add("feature", *named(skipped, name))
            continue
        if obj.type != 'MESH':
            continue
        if getattr(obj, "is_holdout", False):
            issues.add("feature", *named('holdout_object', name))
        if getattr(obj, "is_shadow_catcher", False):
            issues.add("feature", *named('shadow_catcher', name))
        hidden = [ray for ray in ("camera", "shadow")
                  if not getattr(obj, "visible_" + ray, True)]
        if hidden:
            issues.add("feature", *named('ray_visibility', name, ", ".join(hidden)))
        for psys in obj.particle_systems:
            settings = psys.settings
            if settings.type == 'HAIR' and settings.render_type == 'PATH':
                issues.add("feature", *named('hair_particles', psys.name, name))


def check_scene(depsgraph, issues):
    check_render(depsgraph.scene.render, issues)
    check_view_layer(depsgraph.view_layer, issues)
    check_objects(depsgraph, issues)

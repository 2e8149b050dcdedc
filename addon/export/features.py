"""Blender features that the exporter meets and VCT cannot honour: each is named once per render.

The renderer draws every visible mesh, opaque, in one pass: it has no holdouts or ray
visibility, no transparency, no hair or volumes, one instant of time. Rather than render such a
scene differently without a word, the export lists what it left out (docs/mapping.md,
"Not supported"). Only what would change the image is listed: a feature switched off or applying
to nothing is not.
"""

# Object types that reach render engines but not VCT (only MESH geometry is exported).
SKIPPED_OBJECT_TYPES = {
    'CURVES': "Hair curves",
    'POINTCLOUD': "Point cloud",
    'VOLUME': "Volume object",
}


def check_render(render, issues):
    """Render settings: motion blur."""
    if render.use_motion_blur:
        issues.add("feature", "Motion blur", "rendered without")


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
            issues.add("feature", "Holdout", "collection '%s' renders normally" % lc.name)
        if getattr(lc, "indirect_only", False):
            issues.add("feature", "Indirect Only",
                       "collection '%s' renders directly visible" % lc.name)


def check_objects(depsgraph, issues):
    """Per object: holdout, shadow catcher, ray visibility, hair particles, skipped types."""
    seen = set()
    for inst in depsgraph.object_instances:
        obj = inst.object
        name = obj.original.name if obj.original is not None else obj.name
        if name in seen:
            continue
        seen.add(name)
        label = SKIPPED_OBJECT_TYPES.get(obj.type)
        if label is not None:
            issues.add("feature", label, "'%s' not rendered" % name)
            continue
        if obj.type != 'MESH':
            continue
        if getattr(obj, "is_holdout", False):
            issues.add("feature", "Holdout", "object '%s' renders normally" % name)
        if getattr(obj, "is_shadow_catcher", False):
            issues.add("feature", "Shadow Catcher", "object '%s' renders normally" % name)
        hidden = [ray for ray in ("camera", "shadow")
                  if not getattr(obj, "visible_" + ray, True)]
        if hidden:
            issues.add("feature", "Ray visibility",
                       "'%s' (%s off) renders as if visible" % (name, ", ".join(hidden)))
        for psys in obj.particle_systems:
            settings = psys.settings
            if settings.type == 'HAIR' and settings.render_type == 'PATH':
                issues.add("feature", "Hair particles",
                           "'%s' on '%s' not rendered" % (psys.name, name))


def check_scene(depsgraph, issues):
    check_render(depsgraph.scene.render, issues)
    check_view_layer(depsgraph.view_layer, issues)
    check_objects(depsgraph, issues)

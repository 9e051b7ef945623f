# SPDX-License-Identifier: GPL-3.0-or-later
"""Support surfaces of models (docs/format-database.md#support, docs/artist-guide.md).

A support surface is an empty below a model's root object with *Support
surface* on (``obj.synthpipe.support``): the square of its display size in its
own X and Y, at its height.  The exporter writes one ``<support>`` per marked
empty (models.supports); a scenario's ``<place><on object=...>`` then sets other
objects on it.  *Add Support Surface* makes such an empty over the top of the
selected model's bounds.
"""

import bpy

from . import models


def add_support(context, root, name="top"):
    """A new support empty parented to ``root``, covering the XY bounds of its parts at
    their top; returns it.  The empty is flat (display type Cube, Z scale 0.001) and
    takes ``name`` as its Database id."""
    b = models.bounds(root, context.evaluated_depsgraph_get())
    if b is None:
        raise ValueError("'%s' has no parts to put a support on" % root.name)
    lo, hi = b
    from mathutils import Matrix, Vector
    e = bpy.data.objects.new("%s support %s" % (root.name, name), None)
    e.empty_display_type = 'CUBE'
    e.empty_display_size = 1.0
    for coll in root.users_collection:
        coll.objects.link(e)
    e.parent = root
    # bounds are in model space (world orientation, the root's location removed)
    top = root.matrix_world.translation + Vector((0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]),
                                                  hi[2]))
    e.matrix_world = Matrix.Translation(top) @ Matrix.Diagonal(
        (0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1]), 0.001, 1.0))
    e.synthpipe.support = True
    e.synthpipe.db_id = name
    return e


class SYNTHPIPE_OT_add_support(bpy.types.Operator):
    """Add a support surface (an empty over the top of the model's bounds) to the active model; move and scale it to the surface objects may stand on"""
    bl_idname = "synthpipe.add_support"
    bl_label = "Add Support Surface"
    bl_options = {'REGISTER', 'UNDO'}

    name: bpy.props.StringProperty(name="Name", default="top",
                                   description="The surface's name in the database")

    @classmethod
    def poll(cls, context):
        o = getattr(context, "object", None)
        return context.mode == 'OBJECT' and o is not None and o.synthpipe.export

    def execute(self, context):
        try:
            e = add_support(context, context.object, self.name)
        except ValueError as exc:
            self.report({'ERROR'}, str(exc))
            return {'CANCELLED'}
        self.report({'INFO'}, "support surface '%s' added to '%s'" % (self.name, context.object.name))
        context.view_layer.objects.active = e
        return {'FINISHED'}


classes = (SYNTHPIPE_OT_add_support,)

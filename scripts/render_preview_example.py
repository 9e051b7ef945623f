# SPDX-License-Identifier: GPL-3.0-or-later
"""Regenerate docs/images/render-preview.png, the example contact sheet of
docs/artist-guide.md#render-preview (the add-on's Render preview).

    SYNTHPIPE_NATIVE_DIR=build/python blender -b --factory-startup --python-exit-code 1 \\
        -P scripts/render_preview_example.py [-- OUT.png]

Builds a small file in the background (three models with dummy slots, a
handful of tagged and targeted finished materials), runs the render preview
synchronously (addon/native_preview.py, start_preview(sync=True)) and saves
the sheet as an 8-bit sRGB PNG.  Needs the native module (build/python).
"""

import os
import sys

import bpy

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import run  # noqa: E402  (tests/blender/run.py: loads addon/ as the package synthpipe)


def material(name, color, role="FINISHED", universal=False, targeted=False, tags=(),
             targets=(), dummy_kind="TAGS", dummy_tags=(), dummy_target="", metallic=0.0,
             roughness=0.5):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    bsdf = m.node_tree.nodes.get("Principled BSDF")
    bsdf.inputs["Base Color"].default_value = (*color, 1.0)
    bsdf.inputs["Metallic"].default_value = metallic
    bsdf.inputs["Roughness"].default_value = roughness
    p = m.synthpipe
    p.role, p.universal, p.targeted = role, universal, targeted
    for t in tags:
        p.tags.add().name = t
    for t in targets:
        p.targets.add().name = t
    p.dummy_kind = dummy_kind
    for t in dummy_tags:
        p.dummy_tags.add().name = t
    p.dummy_target = dummy_target
    m.use_fake_user = role == "FINISHED"
    return m


def model(op, name, mats, location, **kw):
    op(location=location, **kw)
    ob = bpy.context.active_object
    ob.name = name
    ob.data.materials.clear()
    for m in mats:
        ob.data.materials.append(m)
    for i, f in enumerate(ob.data.polygons):
        f.material_index = (i * len(mats)) // len(ob.data.polygons)
    ob.synthpipe.export = True
    ob.synthpipe.semantic_class = "thing"
    return ob


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    out = os.path.abspath(argv[0]) if argv else os.path.join(ROOT, "docs", "images",
                                                             "render-preview.png")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon = run.load_addon()
    addon.register()
    M = material
    M("Oak", (0.45, 0.25, 0.1), universal=True, tags=["wood"], roughness=0.6)
    M("Walnut", (0.18, 0.09, 0.04), universal=True, tags=["wood"], roughness=0.5)
    M("Birch", (0.75, 0.6, 0.4), universal=True, tags=["wood"], roughness=0.7)
    M("Red plastic", (0.6, 0.03, 0.02), universal=True, tags=["plastic"], roughness=0.3)
    M("Teal plastic", (0.02, 0.35, 0.35), universal=True, tags=["plastic"], roughness=0.3)
    M("Brushed steel", (0.8, 0.8, 0.82), universal=True, tags=["metal"], metallic=1.0,
      roughness=0.35)
    M("Gold", (0.9, 0.65, 0.25), universal=True, tags=["metal"], metallic=1.0, roughness=0.2)
    M("Rubber", (0.03, 0.03, 0.03), targeted=True, targets=["tire"], roughness=0.8)
    M("Whitewall", (0.7, 0.7, 0.68), targeted=True, targets=["tire"], roughness=0.7)
    d_body = M("d_body", (0.5, 0.5, 0.5), role="DUMMY", dummy_tags=["wood", "plastic"])
    d_trim = M("d_trim", (0.5, 0.5, 0.5), role="DUMMY", dummy_tags=["metal"])
    d_tire = M("d_tire", (0.5, 0.5, 0.5), role="DUMMY", dummy_kind="TARGET",
               dummy_target="tire")
    model(bpy.ops.mesh.primitive_cube_add, "Crate", [d_body, d_trim], (0, 0, 0), size=1.6)
    model(bpy.ops.mesh.primitive_uv_sphere_add, "Ball", [d_body, d_trim], (0, 4, 0),
          radius=0.9, segments=48, ring_count=24)
    model(bpy.ops.mesh.primitive_torus_add, "Tire", [d_tire, d_trim], (0, 8, 0),
          major_radius=0.8, minor_radius=0.3)
    sc = bpy.context.scene
    c = sc.synthpipe.classes.add()
    c.name, c.class_id = "thing", 1
    sc.synthpipe.preview_count = 4
    sc.synthpipe.preview_seed = 7
    for o in sc.objects:
        o.select_set(True)
    p = sc.synthpipe_native
    p.mode, p.tile_size, p.spp = 'GRID', 160, 32
    native_preview = sys.modules[addon.__name__ + ".native_preview"]
    job = native_preview.start_preview(bpy.context, sync=True)
    if job.error:
        raise SystemExit("render preview failed: %s" % job.error)
    img = bpy.data.images[native_preview.IMAGE_NAME]
    sc.render.image_settings.file_format = 'PNG'
    sc.render.image_settings.color_mode = 'RGB'
    sc.view_settings.view_transform = 'Standard'
    img.save_render(out, scene=sc)
    print("render_preview_example: %s (%dx%d, %s)" % (out, img.size[0], img.size[1],
                                                      job.status()))


main()

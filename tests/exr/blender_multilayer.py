# SPDX-License-Identifier: GPL-3.0-or-later
"""Inside Blender 3.4 (run by test_exr_interop.py):

    blender -b --factory-startup --python-exit-code 1 -P blender_multilayer.py -- \\
        EXR WIDTH HEIGHT OUT LAYER:NAME...

Loads EXR with bpy.data.images.load and writes OUT/result.json: the image's
type (MULTILAYER for a multilayer EXR), the view layers and passes the
compositor's Image node offers, and the Cryptomatte layers the Cryptomatte
node accepts.  For each LAYER:NAME (e.g. ViewLayer.CryptoObject:ball) the
compositor's Cryptomatte node (source Image, matte id NAME, which Blender
finds through the file's manifest) renders its Matte to OUT/matte-K.exr
(float RGBA), the K-th of the list."""

import json
import os
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
exr, width, height, out = args[0], int(args[1]), int(args[2]), args[3]
wanted = args[4:]
os.makedirs(out, exist_ok=True)

img = bpy.data.images.load(exr)
sc = bpy.context.scene
sc.render.engine = 'CYCLES'        # the render only runs the compositor
sc.cycles.samples = 1
sc.cycles.use_denoising = False
sc.render.resolution_x, sc.render.resolution_y = width, height
sc.render.resolution_percentage = 100
sc.render.image_settings.file_format = 'OPEN_EXR'
sc.render.image_settings.color_depth = '32'
sc.use_nodes = True
nt = sc.node_tree
for n in list(nt.nodes):
    nt.nodes.remove(n)
node = nt.nodes.new("CompositorNodeImage")
node.image = img
result = {"type": img.type, "layer": node.layer,
          "outputs": [o.name for o in node.outputs if o.enabled], "mattes": []}
crypto = nt.nodes.new("CompositorNodeCryptomatteV2")
crypto.source = 'IMAGE'
crypto.image = img
comp = nt.nodes.new("CompositorNodeComposite")
nt.links.new(crypto.outputs["Matte"], comp.inputs["Image"])
for k, item in enumerate(wanted):
    layer, name = item.split(":", 1)
    crypto.layer_name = layer
    crypto.matte_id = name
    sc.render.filepath = os.path.join(out, "matte-%d.exr" % k)
    bpy.ops.render.render(write_still=True)
    result["mattes"].append({"layer": crypto.layer_name, "name": name,
                             "file": sc.render.filepath})
with open(os.path.join(out, "result.json"), "w", encoding="utf-8") as f:
    json.dump(result, f, indent=1)

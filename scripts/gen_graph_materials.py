# SPDX-License-Identifier: GPL-3.0-or-later
"""A library of Cycles node materials built as artists build them, exported through the add-on
as shader graphs (issue 10; docs/format-graph.md).

    blender -b --factory-startup --python-exit-code 1 -P scripts/gen_graph_materials.py -- \
        --out DIR [--save-blend FILE] [--scenes DIR] [--allow-unsupported] [--synthpipe PATH]
        [--agreement [--lighting default|soft|both] [--image WxH]]

In an empty file the script generates its images (an sRGB albedo, a Non-Color roughness and
normal map, a Linear float EXR, a Raw mask, a Filmic sRGB poster; numpy patterns, no
randomness), builds the materials of LIBRARY (metals and car paints from Mix Shader + Layer
Weight / Fresnel, procedural wood, marble, brick, rust, fabric (Velvet, Sheen), glass, emissive
screens, node groups (nested, with exposed inputs), bump and normal maps, image textures in
those colour spaces, Math / Mix heavy trees, curves, muted nodes and reroutes, and a few nodes
the renderer does not support), marks
them finished and universal (tag ``graph``), gives every one a user (a plane per material) and
exports the database with ``export_database()``.  For the Cycles agreement of issue 10:
``--agreement`` also exports a ball model (a dummy slot the library fills) and a floor, and
writes OUT.scenarios/<id>.xml, one scenario per material, to run through
``bench/cycles/compare.py --scene OUT.scenarios/<id>.xml --db OUT ...`` once the renderer draws
graphs (scene_to_blender.py builds graph slots with graph_to_blender.py); ``--lighting soft``
writes OUT.scenarios/<id>-soft.xml instead, the same scenes under a 20 deg sun and a 1.5 m area
fill light, whose caustics are smooth enough to measure (``both``: both sets; see
AGREEMENT_LIGHTS), ``--image WxH`` sets their image size (96x72); ``--scenes DIR`` writes
one .blend per material (the original material on a sphere over a floor, a camera, a sun and a
grey world) to render the original node trees with Cycles.

tests/blender/test_graph.py imports this file and calls ``build_library()``.
"""

import argparse
import math
import os
import re
import sys

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)

# --------------------------------------------------------------------------- helpers


class T:
    """A node tree under construction: n(type, **props) adds a node, ln(a, b) links sockets
    given as (node, socket name or identifier or index)."""

    def __init__(self, tree):
        self.tree = tree
        self.count = 0

    def n(self, typ, name=None, inputs=None, **props):
        node = self.tree.nodes.new(typ if typ.startswith(("ShaderNode", "Node")) else
                                   "ShaderNode" + typ)
        if name:
            node.name = node.label = name
        node.location = (-250 * (self.count % 6), -220 * (self.count // 6))
        self.count += 1
        for k, v in props.items():
            setattr(node, k, v)
        for k, v in (inputs or {}).items():
            sock(node.inputs, k).default_value = v
        return node

    def ln(self, a, asock, b, bsock):
        return self.tree.links.new(sock(a.outputs, asock), sock(b.inputs, bsock))


def sock(coll, key):
    if isinstance(key, int):
        return coll[key]
    for s in coll:
        if s.identifier == key and s.enabled:
            return s
    for s in coll:
        if s.name == key and s.enabled:
            return s
    for s in coll:
        if s.identifier == key or s.name == key:
            return s
    raise KeyError(key)


def new_material(name):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    t = T(m.node_tree)
    for n in list(m.node_tree.nodes):
        if n.type != 'OUTPUT_MATERIAL':
            m.node_tree.nodes.remove(n)
    out = m.node_tree.nodes["Material Output"]
    return m, t, out


def ramp(node, stops, interpolation='LINEAR'):
    r = node.color_ramp
    r.interpolation = interpolation
    while len(r.elements) < len(stops):
        r.elements.new(0.5)
    for e, (pos, col) in zip(r.elements, stops):
        e.position = pos
        e.color = tuple(col) + ((1.0,) if len(col) == 3 else ())


# --------------------------------------------------------------------------- images


def _save_image(name, pixels, path, colorspace, fmt='PNG', float_buffer=False):
    h, w = pixels.shape[:2]
    img = bpy.data.images.new(name, w, h, alpha=True, float_buffer=float_buffer)
    img.colorspace_settings.name = colorspace
    img.pixels.foreach_set(np.ascontiguousarray(pixels, dtype=np.float32).ravel())
    img.filepath_raw = path
    img.file_format = fmt
    if fmt == 'OPEN_EXR':
        bpy.context.scene.render.image_settings.exr_codec = 'ZIP'
    img.save()
    bpy.data.images.remove(img)
    out = bpy.data.images.load(path, check_existing=False)
    out.name = name
    out.colorspace_settings.name = colorspace
    return out


def make_images(folder):
    """The library's images (deterministic patterns) in folder; name -> bpy image."""
    os.makedirs(folder, exist_ok=True)
    n = 64
    y, x = np.mgrid[0:n, 0:n].astype(np.float32) / n
    ones = np.ones_like(x)
    imgs = {}
    # albedo: warm tiles with a checker of two tones (sRGB)
    chk = ((np.floor(x * 8) + np.floor(y * 8)) % 2)[..., None]
    albedo = np.concatenate([0.55 + 0.3 * chk, 0.35 + 0.2 * chk, 0.2 + 0.1 * chk, ones[..., None]],
                            axis=2)
    imgs["albedo"] = _save_image("tiles_albedo", albedo, os.path.join(folder, "tiles_albedo.png"),
                                 'sRGB')
    rough = np.stack([0.3 + 0.5 * x, 0.3 + 0.5 * x, 0.3 + 0.5 * x, ones], axis=2)
    imgs["rough"] = _save_image("tiles_rough", rough, os.path.join(folder, "tiles_rough.png"),
                                'Non-Color')
    # normal map: bumps of a sine pattern in tangent space
    dx = 0.35 * np.cos(2 * math.pi * 8 * x)
    dy = 0.35 * np.cos(2 * math.pi * 8 * y)
    nz = 1.0 / np.sqrt(1 + dx * dx + dy * dy)
    nrm = np.stack([0.5 - 0.5 * dx * nz, 0.5 - 0.5 * dy * nz, 0.5 + 0.5 * nz, ones], axis=2)
    imgs["normal"] = _save_image("tiles_normal", nrm, os.path.join(folder, "tiles_normal.png"),
                                 'Non-Color')
    glow = np.stack([2.0 * x, 1.5 * y, 0.5 * ones, ones], axis=2)
    imgs["linear"] = _save_image("screen_linear", glow, os.path.join(folder, "screen_linear.exr"),
                                 'Linear', fmt='OPEN_EXR', float_buffer=True)
    mask = np.stack([(np.hypot(x - 0.5, y - 0.5) < 0.35).astype(np.float32)] * 3 + [ones], axis=2)
    imgs["raw"] = _save_image("decal_mask", mask, os.path.join(folder, "decal_mask.png"), 'Raw')
    # a poster graded for Filmic (the exporter converts it to linear with Blender's colour
    # management: the renderer decodes sRGB, linear and non-colour images only)
    poster = np.stack([0.2 + 0.6 * y, 0.5 + 0.3 * np.sin(6 * x), 0.7 - 0.5 * x, ones], axis=2)
    imgs["filmic"] = _save_image("poster_filmic", poster,
                                 os.path.join(folder, "poster_filmic.png"), 'Filmic sRGB')
    return imgs


# --------------------------------------------------------------------------- materials
# Each builder gets (material, tree helper, output node, images) and builds the tree.


def m_brushed_steel(m, t, out, I):
    an = t.n("BsdfAnisotropic", inputs={"Color": (0.6, 0.62, 0.64, 1), "Roughness": 0.3,
                                        "Anisotropy": 0.7})
    df = t.n("BsdfDiffuse", inputs={"Color": (0.2, 0.2, 0.21, 1)})
    fr = t.n("Fresnel", inputs={"IOR": 2.5})
    mix = t.n("MixShader")
    t.ln(fr, "Fac", mix, 0)
    t.ln(df, "BSDF", mix, 1)
    t.ln(an, "BSDF", mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_gold(m, t, out, I):
    p = t.n("BsdfPrincipled", inputs={"Base Color": (1.0, 0.76, 0.33, 1), "Metallic": 1.0,
                                      "Roughness": 0.25})
    gl = t.n("BsdfGlossy", inputs={"Color": (1.0, 0.9, 0.6, 1), "Roughness": 0.05})
    lw = t.n("LayerWeight", inputs={"Blend": 0.2})
    mix = t.n("MixShader")
    t.ln(lw, "Fresnel", mix, 0)
    t.ln(p, 0, mix, 1)
    t.ln(gl, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_copper_fresnel(m, t, out, I):
    df = t.n("BsdfDiffuse", inputs={"Color": (0.3, 0.08, 0.03, 1)})
    gl = t.n("BsdfGlossy", distribution='BECKMANN',
             inputs={"Color": (0.95, 0.64, 0.54, 1), "Roughness": 0.18})
    fr = t.n("Fresnel", inputs={"IOR": 1.1})
    mix = t.n("MixShader")
    t.ln(fr, 0, mix, 0)
    t.ln(df, 0, mix, 1)
    t.ln(gl, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_chrome_sharp(m, t, out, I):
    gl = t.n("BsdfGlossy", distribution='SHARP', inputs={"Color": (0.9, 0.9, 0.92, 1)})
    t.ln(gl, 0, out, "Surface")


def m_car_paint_red(m, t, out, I):
    base = t.n("BsdfPrincipled", inputs={"Base Color": (0.6, 0.02, 0.02, 1), "Roughness": 0.35,
                                         "Metallic": 0.2})
    coat = t.n("BsdfGlossy", inputs={"Roughness": 0.02})
    lw = t.n("LayerWeight", inputs={"Blend": 0.1})
    mix = t.n("MixShader")
    t.ln(lw, "Facing", mix, 0)
    t.ln(base, 0, mix, 1)
    t.ln(coat, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_car_paint_flakes(m, t, out, I):
    p = t.n("BsdfPrincipled", inputs={"Base Color": (0.02, 0.08, 0.45, 1), "Metallic": 0.6,
                                      "Roughness": 0.3, "Clearcoat": 1.0,
                                      "Clearcoat Roughness": 0.02})
    tc = t.n("TexCoord")
    vor = t.n("TexVoronoi", feature='F1', inputs={"Scale": 400.0, "Randomness": 1.0})
    bump = t.n("Bump", inputs={"Strength": 0.15, "Distance": 0.01})
    t.ln(tc, "Object", vor, "Vector")
    t.ln(vor, "Distance", bump, "Height")
    t.ln(bump, "Normal", p, "Normal")
    t.ln(p, 0, out, "Surface")


def m_wood_oak(m, t, out, I):
    tc = t.n("TexCoord")
    mp = t.n("Mapping", inputs={"Scale": (1.0, 1.0, 6.0)})
    noise = t.n("TexNoise", inputs={"Scale": 3.0, "Detail": 6.0, "Roughness": 0.55,
                                    "Distortion": 0.4})
    wave = t.n("TexWave", wave_type='RINGS', rings_direction='Z',
               inputs={"Scale": 2.5, "Distortion": 6.0, "Detail": 3.0})
    t.ln(tc, "Object", mp, "Vector")
    t.ln(mp, "Vector", noise, "Vector")
    t.ln(noise, "Color", wave, "Vector")
    cr = t.n("ValToRGB")
    ramp(cr, [(0.25, (0.18, 0.08, 0.03)), (0.75, (0.45, 0.25, 0.11))])
    t.ln(wave, "Fac", cr, "Fac")
    rr = t.n("ValToRGB")
    ramp(rr, [(0.0, (0.35, 0.35, 0.35)), (1.0, (0.6, 0.6, 0.6))])
    t.ln(wave, "Fac", rr, "Fac")
    p = t.n("BsdfPrincipled")
    t.ln(cr, "Color", p, "Base Color")
    t.ln(rr, "Color", p, "Roughness")
    t.ln(p, 0, out, "Surface")


def m_wood_planks(m, t, out, I):
    tc = t.n("TexCoord")
    brick = t.n("TexBrick", offset=0.0, inputs={"Scale": 1.5, "Mortar Size": 0.005,
                                                "Brick Width": 2.0, "Row Height": 0.2,
                                                "Color1": (0.42, 0.24, 0.12, 1),
                                                "Color2": (0.3, 0.17, 0.08, 1),
                                                "Mortar": (0.05, 0.03, 0.02, 1)})
    noise = t.n("TexNoise", inputs={"Scale": 40.0, "Detail": 2.0})
    mixc = t.n("MixRGB", blend_type='MULTIPLY', inputs={"Fac": 0.4})
    t.ln(tc, "UV", brick, "Vector")
    t.ln(tc, "Object", noise, "Vector")
    t.ln(brick, "Color", mixc, "Color1")
    t.ln(noise, "Color", mixc, "Color2")
    p = t.n("BsdfPrincipled", inputs={"Roughness": 0.45})
    t.ln(mixc, "Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_marble(m, t, out, I):
    tc = t.n("TexCoord")
    noise = t.n("TexNoise", inputs={"Scale": 2.0, "Detail": 8.0, "Roughness": 0.6,
                                    "Distortion": 1.5})
    wave = t.n("TexWave", bands_direction='DIAGONAL', wave_profile='SAW',
               inputs={"Scale": 1.2, "Distortion": 8.0, "Detail": 4.0, "Detail Scale": 1.5})
    t.ln(tc, "Object", noise, "Vector")
    t.ln(noise, "Color", wave, "Vector")
    cr = t.n("ValToRGB")
    ramp(cr, [(0.0, (0.85, 0.85, 0.82)), (0.45, (0.8, 0.8, 0.78)), (0.5, (0.25, 0.25, 0.28)),
              (0.56, (0.82, 0.82, 0.8))], interpolation='EASE')
    t.ln(wave, "Fac", cr, "Fac")
    p = t.n("BsdfPrincipled", inputs={"Roughness": 0.12, "Specular": 0.6})
    t.ln(cr, "Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_brick_wall(m, t, out, I):
    tc = t.n("TexCoord")
    brick = t.n("TexBrick", inputs={"Scale": 4.0, "Mortar Size": 0.03, "Mortar Smooth": 0.2,
                                    "Color1": (0.5, 0.15, 0.08, 1), "Color2": (0.38, 0.1, 0.06, 1),
                                    "Mortar": (0.6, 0.58, 0.55, 1)})
    t.ln(tc, "UV", brick, "Vector")
    inv = t.n("Math", operation='SUBTRACT', inputs={0: 1.0})
    t.ln(brick, "Fac", inv, 1)
    bump = t.n("Bump", inputs={"Strength": 0.6})
    t.ln(inv, 0, bump, "Height")
    p = t.n("BsdfPrincipled", inputs={"Roughness": 0.85})
    t.ln(brick, "Color", p, "Base Color")
    t.ln(bump, "Normal", p, "Normal")
    t.ln(p, 0, out, "Surface")


def m_rust(m, t, out, I):
    tc = t.n("TexCoord")
    mus = t.n("TexMusgrave", musgrave_type='RIDGED_MULTIFRACTAL',
              inputs={"Scale": 6.0, "Detail": 6.0, "Dimension": 1.5, "Lacunarity": 2.2,
                      "Offset": 1.0, "Gain": 1.5})
    noise = t.n("TexNoise", inputs={"Scale": 12.0, "Detail": 4.0})
    t.ln(tc, "Object", mus, "Vector")
    t.ln(tc, "Object", noise, "Vector")
    mask = t.n("MapRange", inputs={"From Min": 0.3, "From Max": 0.7})
    t.ln(mus, "Fac", mask, "Value")
    rust_col = t.n("ValToRGB")
    ramp(rust_col, [(0.2, (0.25, 0.07, 0.02)), (0.8, (0.55, 0.22, 0.06))])
    t.ln(noise, "Fac", rust_col, "Fac")
    metal = t.n("BsdfPrincipled", inputs={"Base Color": (0.55, 0.56, 0.58, 1), "Metallic": 1.0,
                                          "Roughness": 0.3})
    rust = t.n("BsdfPrincipled", inputs={"Roughness": 0.9})
    t.ln(rust_col, "Color", rust, "Base Color")
    mix = t.n("MixShader")
    t.ln(mask, "Result", mix, 0)
    t.ln(metal, 0, mix, 1)
    t.ln(rust, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_velvet(m, t, out, I):
    vel = t.n("BsdfVelvet", inputs={"Color": (0.5, 0.03, 0.12, 1), "Sigma": 0.6})
    df = t.n("BsdfDiffuse", inputs={"Color": (0.25, 0.01, 0.05, 1)})
    lw = t.n("LayerWeight", inputs={"Blend": 0.4})
    mix = t.n("MixShader")
    t.ln(lw, "Facing", mix, 0)
    t.ln(df, 0, mix, 1)
    t.ln(vel, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_fabric_weave(m, t, out, I):
    tc = t.n("TexCoord")
    wave_u = t.n("TexWave", bands_direction='X', inputs={"Scale": 40.0})
    wave_v = t.n("TexWave", bands_direction='Y', inputs={"Scale": 40.0})
    t.ln(tc, "UV", wave_u, "Vector")
    t.ln(tc, "UV", wave_v, "Vector")
    mx = t.n("Math", operation='MAXIMUM')
    t.ln(wave_u, "Fac", mx, 0)
    t.ln(wave_v, "Fac", mx, 1)
    col = t.n("Mix", data_type='RGBA', inputs={"A_Color": (0.1, 0.2, 0.35, 1),
                                               "B_Color": (0.2, 0.35, 0.55, 1)})
    t.ln(mx, 0, col, "Factor_Float")
    p = t.n("BsdfPrincipled", inputs={"Sheen": 1.0, "Sheen Tint": 0.3, "Roughness": 0.8})
    t.ln(col, "Result_Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_glass_clear(m, t, out, I):
    g = t.n("BsdfGlass", distribution='GGX', inputs={"Roughness": 0.0, "IOR": 1.5})
    t.ln(g, 0, out, "Surface")


def m_glass_frosted(m, t, out, I):
    tc = t.n("TexCoord")
    noise = t.n("TexNoise", inputs={"Scale": 30.0})
    t.ln(tc, "Object", noise, "Vector")
    rough = t.n("MapRange", inputs={"To Min": 0.1, "To Max": 0.35})
    t.ln(noise, "Fac", rough, "Value")
    g = t.n("BsdfGlass", distribution='MULTI_GGX', inputs={"IOR": 1.45})
    t.ln(rough, "Result", g, "Roughness")
    tr = t.n("BsdfTransparent")
    mix = t.n("MixShader", inputs={"Fac": 0.15})
    t.ln(g, 0, mix, 1)
    t.ln(tr, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_glass_tinted(m, t, out, I):
    rf = t.n("BsdfRefraction", inputs={"Color": (0.6, 0.85, 0.7, 1), "IOR": 1.52})
    gl = t.n("BsdfGlossy", inputs={"Roughness": 0.0})
    fr = t.n("Fresnel", inputs={"IOR": 1.52})
    mix = t.n("MixShader")
    t.ln(fr, 0, mix, 0)
    t.ln(rf, 0, mix, 1)
    t.ln(gl, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_screen_image(m, t, out, I):
    img = t.n("TexImage", image=I["albedo"])
    em = t.n("Emission", inputs={"Strength": 4.0})
    t.ln(img, "Color", em, "Color")
    gl = t.n("BsdfGlossy", inputs={"Roughness": 0.05, "Color": (0.04, 0.04, 0.04, 1)})
    add = t.n("AddShader")
    t.ln(em, 0, add, 0)
    t.ln(gl, 0, add, 1)
    t.ln(add, 0, out, "Surface")


def m_screen_linear(m, t, out, I):
    uv = t.n("UVMap")
    img = t.n("TexImage", image=I["linear"], interpolation='Cubic')
    t.ln(uv, "UV", img, "Vector")
    em = t.n("Emission", inputs={"Strength": 2.0})
    t.ln(img, "Color", em, "Color")
    t.ln(em, 0, out, "Surface")


def m_screen_gradient(m, t, out, I):
    tc = t.n("TexCoord")
    gr = t.n("TexGradient", gradient_type='QUADRATIC_SPHERE')
    t.ln(tc, "Object", gr, "Vector")
    cr = t.n("ValToRGB")
    ramp(cr, [(0.0, (0.0, 0.0, 0.1)), (0.5, (0.1, 0.6, 1.0)), (1.0, (1.0, 1.0, 1.0))],
         interpolation='B_SPLINE')
    t.ln(gr, "Fac", cr, "Fac")
    em = t.n("Emission", inputs={"Strength": 3.0})
    t.ln(cr, "Color", em, "Color")
    t.ln(em, 0, out, "Surface")


def _paint_group():
    g = bpy.data.node_groups.get("Paint Layer")
    if g is not None:
        return g
    g = bpy.data.node_groups.new("Paint Layer", "ShaderNodeTree")
    t = T(g)
    gi = t.n("NodeGroupInput")
    go = t.n("NodeGroupOutput")
    g.inputs.new("NodeSocketColor", "Paint Color").default_value = (0.8, 0.1, 0.1, 1)
    w = g.inputs.new("NodeSocketFloatFactor", "Wear")
    w.min_value, w.max_value, w.default_value = 0.0, 1.0, 0.3
    g.outputs.new("NodeSocketShader", "Shader")
    paint = t.n("BsdfPrincipled", inputs={"Roughness": 0.4})
    metal = t.n("BsdfPrincipled", inputs={"Metallic": 1.0, "Roughness": 0.35,
                                          "Base Color": (0.6, 0.6, 0.6, 1)})
    tc = t.n("TexCoord")
    noise = t.n("TexNoise", inputs={"Scale": 8.0, "Detail": 5.0})
    t.ln(tc, "Object", noise, "Vector")
    cmp_ = t.n("Math", operation='GREATER_THAN')
    inv = t.n("Math", operation='SUBTRACT', inputs={0: 1.0})
    t.ln(gi, "Wear", inv, 1)
    t.ln(noise, "Fac", cmp_, 0)
    t.ln(inv, 0, cmp_, 1)
    mix = t.n("MixShader")
    t.ln(cmp_, 0, mix, 0)
    t.ln(paint, 0, mix, 1)
    t.ln(metal, 0, mix, 2)
    t.ln(gi, "Paint Color", paint, "Base Color")
    t.ln(mix, 0, go, "Shader")
    return g


def m_group_paint(m, t, out, I):
    gn = t.n("ShaderNodeGroup", node_tree=_paint_group())
    sock(gn.inputs, "Paint Color").default_value = (0.1, 0.5, 0.15, 1)
    t.ln(gn, "Shader", out, "Surface")


def _nested_group():
    g = bpy.data.node_groups.get("Worn Coat")
    if g is not None:
        return g
    g = bpy.data.node_groups.new("Worn Coat", "ShaderNodeTree")
    t = T(g)
    gi = t.n("NodeGroupInput")
    go = t.n("NodeGroupOutput")
    g.inputs.new("NodeSocketColor", "Coat Color").default_value = (0.9, 0.7, 0.1, 1)
    g.inputs.new("NodeSocketFloat", "Gloss").default_value = 0.8
    g.outputs.new("NodeSocketShader", "Shader")
    inner = t.n("ShaderNodeGroup", node_tree=_paint_group())
    sock(inner.inputs, "Wear").default_value = 0.6      # a group-level default, inside
    t.ln(gi, "Coat Color", inner, "Paint Color")
    gl = t.n("BsdfGlossy")
    inv = t.n("Math", operation='SUBTRACT', inputs={0: 1.0})
    t.ln(gi, "Gloss", inv, 1)
    t.ln(inv, 0, gl, "Roughness")
    mix = t.n("MixShader", inputs={"Fac": 0.2})
    t.ln(inner, "Shader", mix, 1)
    t.ln(gl, 0, mix, 2)
    t.ln(mix, 0, go, "Shader")
    return g


def _vector_group():
    g = bpy.data.node_groups.get("Noise Layer")
    if g is not None:
        return g
    g = bpy.data.node_groups.new("Noise Layer", "ShaderNodeTree")
    t = T(g)
    gi = t.n("NodeGroupInput")
    go = t.n("NodeGroupOutput")
    g.inputs.new("NodeSocketVector", "Vector")
    g.inputs.new("NodeSocketFloat", "Scale").default_value = 9.0
    g.outputs.new("NodeSocketColor", "Color")
    noise = t.n("TexNoise")
    t.ln(gi, "Vector", noise, "Vector")
    t.ln(gi, "Scale", noise, "Scale")
    t.ln(noise, "Color", go, "Color")
    return g


def m_group_vector(m, t, out, I):
    """A group whose Vector input is unlinked: the noise inside sees the implicit Generated
    coordinates, as in Cycles (not the input's zero)."""
    gn = t.n("ShaderNodeGroup", node_tree=_vector_group())
    p = t.n("BsdfDiffuse")
    t.ln(gn, "Color", p, "Color")
    t.ln(p, 0, out, "Surface")


def m_group_nested(m, t, out, I):
    gn = t.n("ShaderNodeGroup", node_tree=_nested_group())
    t.ln(gn, "Shader", out, "Surface")


def m_bump_plastic(m, t, out, I):
    tc = t.n("TexCoord")
    noise = t.n("TexNoise", inputs={"Scale": 25.0, "Detail": 3.0})
    t.ln(tc, "Object", noise, "Vector")
    bump = t.n("Bump", invert=True, inputs={"Strength": 0.3, "Distance": 0.05})
    t.ln(noise, "Fac", bump, "Height")
    p = t.n("BsdfPrincipled", inputs={"Base Color": (0.9, 0.85, 0.2, 1), "Roughness": 0.3})
    t.ln(bump, "Normal", p, "Normal")
    t.ln(p, 0, out, "Surface")


def m_normal_tiles(m, t, out, I):
    img = t.n("TexImage", image=I["albedo"])
    nimg = t.n("TexImage", image=I["normal"])
    rimg = t.n("TexImage", image=I["rough"])
    nm = t.n("NormalMap", inputs={"Strength": 0.8})
    t.ln(nimg, "Color", nm, "Color")
    p = t.n("BsdfPrincipled")
    t.ln(img, "Color", p, "Base Color")
    t.ln(rimg, "Color", p, "Roughness")
    t.ln(nm, "Normal", p, "Normal")
    t.ln(p, 0, out, "Surface")


def m_image_mapped(m, t, out, I):
    tc = t.n("TexCoord")
    mp = t.n("Mapping", vector_type='TEXTURE', inputs={"Location": (0.1, 0.2, 0),
                                                       "Rotation": (0, 0, 0.3),
                                                       "Scale": (3.0, 2.0, 1.0)})
    t.ln(tc, "UV", mp, "Vector")
    img = t.n("TexImage", image=I["albedo"], interpolation='Cubic')
    t.ln(mp, "Vector", img, "Vector")
    hsv = t.n("HueSaturation", inputs={"Hue": 0.55, "Saturation": 1.2})
    t.ln(img, "Color", hsv, "Color")
    p = t.n("BsdfPrincipled")
    t.ln(hsv, "Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_poster_filmic(m, t, out, I):
    img = t.n("TexImage", image=I["filmic"])
    p = t.n("BsdfPrincipled", inputs={"Roughness": 0.6})
    t.ln(img, "Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_decal_raw(m, t, out, I):
    mask = t.n("TexImage", image=I["raw"])
    df = t.n("BsdfDiffuse", inputs={"Color": (0.9, 0.9, 0.9, 1)})
    tr = t.n("BsdfTransparent")
    mix = t.n("MixShader")
    t.ln(mask, "Color", mix, 0)
    t.ln(tr, 0, mix, 1)
    t.ln(df, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_math_heavy(m, t, out, I):
    tc = t.n("TexCoord")
    sep = t.n("SeparateXYZ")
    t.ln(tc, "Object", sep, "Vector")
    a = t.n("Math", operation='MULTIPLY', inputs={1: 12.0})
    t.ln(sep, "X", a, 0)
    s = t.n("Math", operation='SINE')
    t.ln(a, 0, s, 0)
    b = t.n("Math", operation='MULTIPLY_ADD', inputs={1: 0.5, 2: 0.5})
    t.ln(s, 0, b, 0)
    pw = t.n("Math", operation='POWER', inputs={1: 2.2}, use_clamp=True)
    t.ln(b, 0, pw, 0)
    sm = t.n("Math", operation='SMOOTH_MIN', inputs={1: 0.6, 2: 0.1})
    t.ln(pw, 0, sm, 0)
    vm = t.n("VectorMath", operation='CROSS_PRODUCT', inputs={1: (0, 0, 1)})
    t.ln(tc, "Normal", vm, 0)
    ln_ = t.n("VectorMath", operation='LENGTH')
    t.ln(vm, "Vector", ln_, 0)
    mx = t.n("Math", operation='MAXIMUM')
    t.ln(sm, 0, mx, 0)
    t.ln(ln_, "Value", mx, 1)
    cl = t.n("Clamp", clamp_type='RANGE', inputs={"Min": 0.1, "Max": 0.9})
    t.ln(mx, 0, cl, "Value")
    comb = t.n("CombineXYZ")
    t.ln(cl, 0, comb, "X")
    t.ln(sm, 0, comb, "Y")
    t.ln(pw, 0, comb, "Z")
    p = t.n("BsdfPrincipled")
    t.ln(comb, 0, p, "Base Color")
    t.ln(cl, 0, p, "Roughness")
    t.ln(p, 0, out, "Surface")


def m_mix_heavy(m, t, out, I):
    tc = t.n("TexCoord")
    chk = t.n("TexChecker", inputs={"Scale": 6.0})
    mag = t.n("TexMagic", turbulence_depth=3, inputs={"Scale": 3.0})
    t.ln(tc, "Object", chk, "Vector")
    t.ln(tc, "Object", mag, "Vector")
    ov = t.n("MixRGB", blend_type='OVERLAY', use_clamp=True, inputs={"Fac": 0.7})
    t.ln(chk, "Color", ov, "Color1")
    t.ln(mag, "Color", ov, "Color2")
    sc = t.n("Mix", data_type='RGBA', blend_type='SCREEN', clamp_result=True,
             inputs={"Factor_Float": 0.5, "B_Color": (0.2, 0.1, 0.4, 1)})
    t.ln(ov, "Color", sc, "A_Color")
    bc = t.n("BrightContrast", inputs={"Bright": 0.05, "Contrast": 0.2})
    t.ln(sc, "Result_Color", bc, "Color")
    gm = t.n("Gamma", inputs={"Gamma": 1.4})
    t.ln(bc, "Color", gm, "Color")
    iv = t.n("Invert", inputs={"Fac": 0.2})
    t.ln(gm, "Color", iv, "Color")
    bw = t.n("RGBToBW")
    t.ln(iv, "Color", bw, "Color")
    vm = t.n("Mix", data_type='VECTOR', factor_mode='NON_UNIFORM',
             inputs={"Factor_Vector": (0.2, 0.5, 0.8), "B_Vector": (1, 0, 0)})
    t.ln(tc, "Normal", vm, "A_Vector")
    fm = t.n("Mix", data_type='FLOAT', inputs={"A_Float": 0.2, "B_Float": 0.8})
    t.ln(bw, "Val", fm, "Factor_Float")
    p = t.n("BsdfPrincipled")
    t.ln(iv, "Color", p, "Base Color")
    t.ln(fm, "Result_Float", p, "Roughness")
    t.ln(vm, "Result_Vector", p, "Tangent")
    t.ln(p, 0, out, "Surface")


def m_voronoi_cells(m, t, out, I):
    tc = t.n("TexCoord")
    v = t.n("TexVoronoi", feature='DISTANCE_TO_EDGE', voronoi_dimensions='2D',
            inputs={"Scale": 8.0})
    v2 = t.n("TexVoronoi", feature='F2', distance='CHEBYCHEV', voronoi_dimensions='4D',
             inputs={"Scale": 3.0, "W": 0.3})
    t.ln(tc, "UV", v, "Vector")
    t.ln(tc, "Object", v2, "Vector")
    mr = t.n("MapRange", interpolation_type='SMOOTHSTEP', inputs={"From Max": 0.08})
    t.ln(v, "Distance", mr, "Value")
    col = t.n("MixRGB", blend_type='MULTIPLY', inputs={"Fac": 1.0})
    t.ln(mr, "Result", col, "Fac")
    t.ln(v2, "Color", col, "Color2")
    p = t.n("BsdfPrincipled", inputs={"Roughness": 0.5})
    t.ln(col, "Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_speckle(m, t, out, I):
    tc = t.n("TexCoord")
    mp = t.n("Mapping", inputs={"Scale": (60, 60, 60)})
    t.ln(tc, "Object", mp, "Vector")
    fl = t.n("VectorMath", operation='FLOOR')
    t.ln(mp, "Vector", fl, 0)
    wn = t.n("TexWhiteNoise", noise_dimensions='3D')
    t.ln(fl, "Vector", wn, "Vector")
    sep = t.n("SeparateColor", mode='HSV')
    t.ln(wn, "Color", sep, "Color")
    comb = t.n("CombineColor", mode='HSV')
    t.ln(sep, "Red", comb, "Red")
    t.ln(sep, "Blue", comb, "Blue")
    sock(comb.inputs, "Green").default_value = 0.2
    p = t.n("BsdfPrincipled", inputs={"Roughness": 0.6})
    t.ln(comb, "Color", p, "Base Color")
    t.ln(p, 0, out, "Surface")


def m_curves_graded(m, t, out, I):
    tc = t.n("TexCoord")
    noise = t.n("TexNoise", inputs={"Scale": 4.0})
    t.ln(tc, "Object", noise, "Vector")
    rgb = t.n("RGBCurve")
    c = rgb.mapping.curves[3]
    c.points.new(0.3, 0.15)
    c.points.new(0.7, 0.9)
    rgb.mapping.curves[0].points.new(0.5, 0.6)
    rgb.mapping.update()
    t.ln(noise, "Color", rgb, "Color")
    fc = t.n("FloatCurve")
    fc.mapping.curves[0].points.new(0.5, 0.2)
    fc.mapping.curves[0].points[1].handle_type = 'VECTOR'
    fc.mapping.update()
    t.ln(noise, "Fac", fc, "Value")
    vc = t.n("VectorCurve")
    vc.mapping.curves[2].points.new(0.0, 0.4)
    vc.mapping.update()
    t.ln(tc, "Normal", vc, "Vector")
    p = t.n("BsdfPrincipled")
    t.ln(rgb, "Color", p, "Base Color")
    t.ln(fc, "Value", p, "Roughness")
    t.ln(vc, "Vector", p, "Clearcoat Normal")
    t.ln(p, 0, out, "Surface")


def m_leaf(m, t, out, I):
    tc = t.n("TexCoord")
    gr = t.n("TexGradient", gradient_type='RADIAL')
    t.ln(tc, "UV", gr, "Vector")
    col = t.n("ValToRGB")
    ramp(col, [(0.0, (0.05, 0.25, 0.02)), (1.0, (0.3, 0.55, 0.05))], interpolation='CONSTANT')
    t.ln(gr, "Fac", col, "Fac")
    tl = t.n("BsdfTranslucent")
    df = t.n("BsdfDiffuse", inputs={"Roughness": 0.3})
    t.ln(col, "Color", tl, "Color")
    t.ln(col, "Color", df, "Color")
    mix = t.n("MixShader", inputs={"Fac": 0.35})
    t.ln(df, 0, mix, 1)
    t.ln(tl, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_skin(m, t, out, I):
    ss = t.n("SubsurfaceScattering", falloff='RANDOM_WALK',
             inputs={"Color": (0.8, 0.55, 0.45, 1), "Scale": 0.05})
    gl = t.n("BsdfGlossy", inputs={"Roughness": 0.4})
    mix = t.n("MixShader", inputs={"Fac": 0.08})
    t.ln(ss, 0, mix, 1)
    t.ln(gl, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_blackbody_lamp(m, t, out, I):
    bb = t.n("Blackbody", inputs={"Temperature": 3200.0})
    wl = t.n("Wavelength", inputs={"Wavelength": 600.0})
    mx = t.n("MixRGB", blend_type='MIX', inputs={"Fac": 0.25})
    t.ln(bb, 0, mx, "Color1")
    t.ln(wl, 0, mx, "Color2")
    em = t.n("Emission", inputs={"Strength": 6.0})
    t.ln(mx, "Color", em, "Color")
    lp = t.n("LightPath")
    tr = t.n("BsdfTransparent")
    mix = t.n("MixShader")
    t.ln(lp, "Is Shadow Ray", mix, 0)
    t.ln(em, 0, mix, 1)
    t.ln(tr, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_attribute_random(m, t, out, I):
    at = t.n("Attribute", attribute_name="UVMap")
    oi = t.n("ObjectInfo")
    hsv = t.n("HueSaturation")
    t.ln(oi, "Random", hsv, "Hue")
    t.ln(at, "Color", hsv, "Color")
    geo = t.n("NewGeometry")
    dot = t.n("VectorMath", operation='DOT_PRODUCT')
    t.ln(geo, "Normal", dot, 0)
    t.ln(geo, "Incoming", dot, 1)
    p = t.n("BsdfPrincipled")
    t.ln(hsv, "Color", p, "Base Color")
    t.ln(dot, "Value", p, "Roughness")
    t.ln(p, 0, out, "Surface")


def m_tangent_aniso(m, t, out, I):
    tg = t.n("Tangent", direction_type='RADIAL', axis='Z')
    vt = t.n("VectorTransform", vector_type='NORMAL', convert_from='OBJECT', convert_to='WORLD')
    t.ln(tg, "Tangent", vt, "Vector")
    an = t.n("BsdfAnisotropic", distribution='BECKMANN',
             inputs={"Roughness": 0.25, "Anisotropy": 0.8, "Rotation": 0.1})
    t.ln(vt, "Vector", an, "Tangent")
    t.ln(an, 0, out, "Surface")


def m_displaced_stone(m, t, out, I):
    tc = t.n("TexCoord")
    v = t.n("TexVoronoi", feature='SMOOTH_F1', inputs={"Scale": 5.0, "Smoothness": 0.5})
    t.ln(tc, "Object", v, "Vector")
    d = t.n("Displacement", inputs={"Scale": 0.05, "Midlevel": 0.5})
    t.ln(v, "Distance", d, "Height")
    df = t.n("BsdfDiffuse", inputs={"Color": (0.4, 0.38, 0.35, 1)})
    t.ln(df, 0, out, "Surface")
    t.ln(d, 0, out, "Displacement")


def m_muted_reroutes(m, t, out, I):
    tc = t.n("TexCoord")
    frame = t.n("NodeFrame", name="Pattern")
    noise = t.n("TexNoise", inputs={"Scale": 7.0})
    noise.parent = frame
    r1 = t.n("NodeReroute")
    t.ln(tc, "Object", r1, 0)
    t.ln(r1, 0, noise, "Vector")
    muted = t.n("Math", name="Muted Multiply", operation='MULTIPLY', inputs={1: 10.0})
    muted.mute = True
    t.ln(noise, "Fac", muted, 0)
    inv = t.n("Invert", name="Muted Invert")
    inv.mute = True
    t.ln(noise, "Color", inv, "Color")
    r2 = t.n("NodeReroute")
    t.ln(inv, "Color", r2, 0)
    p = t.n("BsdfPrincipled")
    t.ln(r2, 0, p, "Base Color")
    t.ln(muted, 0, p, "Roughness")
    unused = t.n("TexMusgrave", name="Unused Musgrave")
    del unused
    t.ln(p, 0, out, "Surface")


def m_holdout_mix(m, t, out, I):
    ho = t.n("Holdout")
    df = t.n("BsdfDiffuse")
    lp = t.n("LightPath")
    mix = t.n("MixShader")
    t.ln(lp, "Is Camera Ray", mix, 0)
    t.ln(df, 0, mix, 1)
    t.ln(ho, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


def m_painted_exposed(m, t, out, I):
    """Value and RGB nodes the artist marks as exposed inputs (the palette colour)."""
    rgb = t.n("RGB", name="Body Color")
    rgb.outputs[0].default_value = (0.7, 0.3, 0.05, 1)
    val = t.n("Value", name="Gloss")
    val.outputs[0].default_value = 0.7
    inv = t.n("Math", operation='SUBTRACT', inputs={0: 1.0})
    t.ln(val, 0, inv, 1)
    p = t.n("BsdfPrincipled")
    t.ln(rgb, 0, p, "Base Color")
    t.ln(inv, 0, p, "Roughness")
    t.ln(p, 0, out, "Surface")
    ex = m.synthpipe.exposed.add()
    ex.node, ex.name = "Body Color", "body_color"
    ex = m.synthpipe.exposed.add()
    ex.node, ex.name, ex.use_range, ex.min, ex.max = "Gloss", "gloss", True, 0.2, 0.95
    m.synthpipe.palette_input = "body_color"


def m_unsupported_ao(m, t, out, I):
    """Ambient Occlusion drives the roughness: not supported (bakeable, top level)."""
    ao = t.n("AmbientOcclusion")
    p = t.n("BsdfPrincipled", inputs={"Base Color": (0.5, 0.5, 0.45, 1)})
    t.ln(ao, "AO", p, "Roughness")
    t.ln(p, 0, out, "Surface")


def m_unsupported_toon(m, t, out, I):
    """A Toon BSDF in a Mix Shader: not supported (a shader: not bakeable)."""
    toon = t.n("BsdfToon")
    df = t.n("BsdfDiffuse", inputs={"Color": (0.2, 0.4, 0.8, 1)})
    mix = t.n("MixShader", inputs={"Fac": 0.5})
    t.ln(df, 0, mix, 1)
    t.ln(toon, 0, mix, 2)
    t.ln(mix, 0, out, "Surface")


# (name, builder, supported: exports without --allow-unsupported)
LIBRARY = [
    ("Brushed Steel", m_brushed_steel, True),
    ("Gold", m_gold, True),
    ("Copper Fresnel", m_copper_fresnel, True),
    ("Chrome Sharp", m_chrome_sharp, True),
    ("Car Paint Red", m_car_paint_red, True),
    ("Car Paint Flakes", m_car_paint_flakes, True),
    ("Wood Oak", m_wood_oak, True),
    ("Wood Planks", m_wood_planks, True),
    ("Marble", m_marble, True),
    ("Brick Wall", m_brick_wall, True),
    ("Rust", m_rust, True),
    ("Velvet", m_velvet, True),
    ("Fabric Weave", m_fabric_weave, True),
    ("Glass Clear", m_glass_clear, True),
    ("Glass Frosted", m_glass_frosted, True),
    ("Glass Tinted", m_glass_tinted, True),
    ("Screen Image", m_screen_image, True),
    ("Screen Linear", m_screen_linear, True),
    ("Screen Gradient", m_screen_gradient, True),
    ("Group Paint", m_group_paint, True),
    ("Group Nested", m_group_nested, True),
    ("Group Vector", m_group_vector, True),
    ("Bump Plastic", m_bump_plastic, True),
    ("Normal Tiles", m_normal_tiles, True),
    ("Image Mapped", m_image_mapped, True),
    ("Decal Raw", m_decal_raw, True),
    ("Poster Filmic", m_poster_filmic, True),
    ("Math Heavy", m_math_heavy, True),
    ("Mix Heavy", m_mix_heavy, True),
    ("Voronoi Cells", m_voronoi_cells, True),
    ("Speckle", m_speckle, True),
    ("Curves Graded", m_curves_graded, True),
    ("Leaf", m_leaf, True),
    ("Skin", m_skin, True),
    ("Blackbody Lamp", m_blackbody_lamp, True),
    ("Attribute Random", m_attribute_random, True),
    ("Tangent Aniso", m_tangent_aniso, True),
    ("Displaced Stone", m_displaced_stone, True),
    ("Muted Reroutes", m_muted_reroutes, True),
    ("Holdout Mix", m_holdout_mix, True),
    ("Painted Exposed", m_painted_exposed, True),
    ("Unsupported AO", m_unsupported_ao, False),
    ("Unsupported Toon", m_unsupported_toon, False),
]


def build_library(image_dir, with_unsupported=True):
    """Build the images and materials into the current (empty) file; returns the materials
    in LIBRARY order.  Each material is finished, universal with the tag 'graph', and used
    by a plane of its own (so it has a user)."""
    images = make_images(image_dir)
    mats = []
    for i, (name, fn, supported) in enumerate(LIBRARY):
        if not supported and not with_unsupported:
            continue
        m, t, out = new_material(name)
        p = m.synthpipe
        p.role = 'FINISHED'
        p.universal = True
        p.tags.add().name = "graph"
        fn(m, t, out, images)
        mesh = bpy.data.meshes.new("plane_" + name)
        mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
        mesh.uv_layers.new(name="UVMap")
        mesh.materials.append(m)
        obj = bpy.data.objects.new("plane_" + name, mesh)
        obj.location = (3.0 * (i % 8), 3.0 * (i // 8), 0.0)
        bpy.context.scene.collection.objects.link(obj)
        mats.append(m)
    return mats


def write_scenes(mats, folder):
    """One .blend per material: a UV sphere wearing it over a grey floor, a camera, a sun, a
    grey world (Cycles, 64 samples, 256 x 256): the scenes of the Cycles agreement renders.
    The file holds the library too; render its scene with
    ``blender -b DIR/wood_oak.blend -S "agree_Wood Oak" -o OUT -f 1``."""
    os.makedirs(folder, exist_ok=True)
    keep = bpy.data.filepath
    for m in mats:
        scene = bpy.data.scenes.new("agree_" + m.name)
        scene.render.engine = 'CYCLES'
        scene.cycles.samples = 64
        scene.cycles.device = 'CPU'
        scene.cycles.use_denoising = False   # Debian's Blender has no OpenImageDenoise
        scene.render.resolution_x = scene.render.resolution_y = 256
        bpy.ops.mesh.primitive_uv_sphere_add(segments=48, ring_count=24, radius=1.0)
        sph = bpy.context.active_object
        bpy.context.scene.collection.objects.unlink(sph)
        scene.collection.objects.link(sph)
        sph.location = (0, 0, 1)
        sph.data.materials.append(m)
        for poly in sph.data.polygons:
            poly.use_smooth = True
        floor_mesh = bpy.data.meshes.new("floor")
        floor_mesh.from_pydata([(-4, -4, 0), (4, -4, 0), (4, 4, 0), (-4, 4, 0)], [],
                               [(0, 1, 2, 3)])
        floor = bpy.data.objects.new("floor", floor_mesh)
        scene.collection.objects.link(floor)
        cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
        cam.location = (0, -5, 2.2)
        cam.rotation_euler = (math.radians(80), 0, 0)
        scene.collection.objects.link(cam)
        scene.camera = cam
        sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", 'SUN'))
        sun.data.energy = 3.0
        sun.rotation_euler = (math.radians(40), 0, math.radians(30))
        scene.collection.objects.link(sun)
        world = bpy.data.worlds.new("grey")
        world.use_nodes = True
        world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.3, 0.3, 0.3, 1)
        scene.world = world
        path = os.path.join(folder, "%s.blend" % m.name.lower().replace(" ", "_"))
        bpy.ops.wm.save_as_mainfile(filepath=path, copy=True)
    if keep:
        bpy.ops.wm.open_mainfile(filepath=keep)


AGREEMENT_SCENARIO = """<?xml version="1.0" encoding="UTF-8"?>
<!-- Generated by scripts/gen_graph_materials.py: material {id} on a ball over a grey floor.{note} -->
<scenario format="1" name="graph_{id}{suffix}">
  <sampling samples="1" seed="0" sequence="sobol"/>
  <image width="{width}" height="{height}" spp="256" max_bounces="8"/>
  <object name="floor">
    <model ids="graph_floor"/>
    <z><fixed value="0"/></z>
  </object>
  <object name="ball">
    <model ids="graph_ball"/>
    <material slot="surface" ids="{id}"/>
    <z><fixed value="0.5"/></z>
  </object>
{lights}  <camera>
    <azimuth><fixed value="10"/></azimuth>
    <elevation><fixed value="20"/></elevation>
    <distance><fixed value="3.2"/></distance>
    <target_z><fixed value="0.5"/></target_z>
    <fov><fixed value="45"/></fov>
  </camera>
</scenario>
"""


def add_agreement_models():
    """Two models for the agreement scenes: 'graph_ball' (a UV sphere of radius 0.5, one
    dummy slot 'surface' with the tag 'graph': any library material) and 'graph_floor' (a
    4 x 4 m plane with a plain grey material), classes ball (1) and floor (2)."""
    scene = bpy.context.scene
    for name, cid in (("ball", 1), ("floor", 2)):
        c = scene.synthpipe.classes.add()
        c.name, c.class_id = name, cid
    slot = bpy.data.materials.new("surface")
    slot.synthpipe.role = 'DUMMY'
    slot.synthpipe.dummy_kind = 'TAGS'
    slot.synthpipe.dummy_tags.add().name = "graph"
    grey, t, out = new_material("Graph Floor Grey")
    p = t.n("BsdfPrincipled", inputs={"Base Color": (0.4, 0.4, 0.4, 1), "Roughness": 0.8})
    t.ln(p, 0, out, "Surface")
    grey.synthpipe.role = 'FINISHED'
    bpy.ops.mesh.primitive_uv_sphere_add(segments=64, ring_count=32, radius=0.5)
    ball = bpy.context.active_object
    ball.name = ball.data.name = "graph_ball"
    for poly in ball.data.polygons:
        poly.use_smooth = True
    ball.data.materials.append(slot)
    mesh = bpy.data.meshes.new("graph_floor")
    mesh.from_pydata([(-2, -2, 0), (2, -2, 0), (2, 2, 0), (-2, 2, 0)], [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new(name="UVMap")
    for loop, co in zip(uv.data, ((0, 0), (1, 0), (1, 1), (0, 1))):
        loop.uv = co
    mesh.materials.append(grey)
    floor = bpy.data.objects.new("graph_floor", mesh)
    scene.collection.objects.link(floor)
    for obj, cls in ((ball, "ball"), (floor, "floor")):
        obj.synthpipe.export = True
        obj.synthpipe.semantic_class = cls


# The lights of the agreement scenes (docs/cycles-agreement.md).  "default": the sun (0.53 deg,
# the scenario default) and a 200 W point light of radius 0.1 m as fill, the scenes of the first
# four passes.  "soft": the same scene with lights whose caustics are smooth: the sun's disc
# widened to 20 deg, and the fill a 1.5 m square area light at the point light's place (facing
# the world origin, the ball's foot), 64 W, which gives the point light's intensity along its
# axis (an area light's radiant intensity on its axis is P / 4 here and in Cycles, a point
# light's P / (4 pi)).  A point light with a large radius is no soft fill here: the renderer
# samples a point light as a point (Cycles as a sphere), so only specular rays would see the
# difference.
AGREEMENT_LIGHTS = {
    "default": """  <light name="sun" type="sun" color="1 1 1">
    <azimuth><fixed value="30"/></azimuth>
    <elevation><fixed value="50"/></elevation>
    <strength><fixed value="3"/></strength>
  </light>
  <light name="fill" type="point" color="1 1 1">
    <x><fixed value="-2"/></x><y><fixed value="-2"/></y><z><fixed value="2.5"/></z>
    <power><fixed value="200"/></power>
    <radius><fixed value="0.1"/></radius>
  </light>
""",
    "soft": """  <light name="sun" type="sun" color="1 1 1">
    <azimuth><fixed value="30"/></azimuth>
    <elevation><fixed value="50"/></elevation>
    <strength><fixed value="3"/></strength>
    <angle><fixed value="20"/></angle>
  </light>
  <light name="fill" type="area" color="1 1 1">
    <x><fixed value="-2"/></x><y><fixed value="-2"/></y><z><fixed value="2.5"/></z>
    <power><fixed value="64"/></power>
    <size><fixed value="1.5"/></size>
  </light>
""",
}


def write_agreement_scenarios(mats, folder, lighting="default", size=(96, 72)):
    """One scenario per exported library material: <folder>/<id>.xml with the default
    lighting, <folder>/<id>-soft.xml with the soft one (AGREEMENT_LIGHTS); the image is
    size = (width, height) pixels.  Returns the paths written."""
    if lighting not in AGREEMENT_LIGHTS:
        raise ValueError("lighting must be one of %s" % ", ".join(AGREEMENT_LIGHTS))
    os.makedirs(folder, exist_ok=True)
    sp = sys.modules["synthpipe"]
    suffix = "" if lighting == "default" else "-" + lighting
    paths = []
    for m in mats:
        mid = sp.properties.material_db_id(m)
        path = os.path.join(folder, mid + suffix + ".xml")
        with open(path, "w") as f:
            f.write(AGREEMENT_SCENARIO.format(id=mid, suffix=suffix.replace("-", "_"),
                                              note="" if lighting == "default" else
                                              " Lighting: %s." % lighting, width=size[0],
                                              height=size[1],
                                              lights=AGREEMENT_LIGHTS[lighting]))
        paths.append(path)
    return paths


def _addon():
    sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
    import run
    mod = run.load_addon()
    if not hasattr(bpy.types.Material, "synthpipe"):
        mod.register()
    return mod


def main(argv):
    ap = argparse.ArgumentParser(prog="blender -b -P scripts/gen_graph_materials.py --")
    ap.add_argument("--out", required=True, help="the database folder to export to")
    ap.add_argument("--images", help="where the generated images go (default: OUT.images)")
    ap.add_argument("--save-blend", help="save the library as this .blend file")
    ap.add_argument("--scenes", help="write one Cycles test scene (.blend) per material here")
    ap.add_argument("--agreement", action="store_true",
                    help="also export two models (a ball with a dummy slot the library fills, a "
                         "floor) and write OUT.scenarios/<id>.xml, one scenario per material, "
                         "for bench/cycles/compare.py")
    ap.add_argument("--lighting", choices=("default", "soft", "both"), default="default",
                    help="the lights of the --agreement scenarios: default (a 0.53 deg sun and "
                         "a 0.1 m point light: OUT.scenarios/<id>.xml), soft (a 20 deg sun and "
                         "a 1.5 m area light, smooth caustics: OUT.scenarios/<id>-soft.xml), or "
                         "both (docs/cycles-agreement.md)")
    ap.add_argument("--image", default="96x72", metavar="WxH",
                    help="the --agreement scenarios' image size (default 96x72)")
    ap.add_argument("--allow-unsupported", action="store_true",
                    help="also export the materials with unsupported nodes (dropped)")
    ap.add_argument("--synthpipe", help="check the export with this synthpipe program")
    args = ap.parse_args(argv)
    size = tuple(int(v) for v in args.image.split("x")) if re.fullmatch(
        r"[1-9][0-9]*x[1-9][0-9]*", args.image) else None
    if size is None:
        ap.error("--image must be WxH (e.g. 48x36), not %r" % args.image)
    sp = _addon()
    bpy.ops.wm.read_homefile(use_empty=True)
    out = os.path.abspath(args.out)
    mats = build_library(os.path.abspath(args.images or out.rstrip("/") + ".images"),
                         with_unsupported=args.allow_unsupported)
    scope = {'MATERIALS'}
    if args.agreement:
        add_agreement_models()
        scope = {'MATERIALS', 'MODELS'}
    if args.save_blend:
        bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(args.save_blend))
    r = sp.export.export_database(bpy.context.scene, out, scope=scope,
                                  cli=args.synthpipe, check=bool(args.synthpipe),
                                  allow_unsupported=args.allow_unsupported, name="graph library")
    for w in r.warnings:
        print("warning:", w, file=sys.stderr)
    print(r.summary())
    if args.agreement:
        for lighting in (("default", "soft") if args.lighting == "both" else (args.lighting,)):
            write_agreement_scenarios(mats, os.path.join(out + ".scenarios"), lighting, size)
    if args.scenes:
        write_scenes(mats, os.path.abspath(args.scenes))
    return 0


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else 2
    sys.exit(code)

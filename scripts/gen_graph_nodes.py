# SPDX-License-Identifier: GPL-3.0-or-later
"""Generate both shader-graph node tables (docs/format-graph.md) from Blender 3.4 itself:

- native/src/dataset/graph_nodes_table.inc, the C core's node registry (graph_nodes.c), and
- addon/graph_nodes.py, the node types the add-on's exporter writes (graph.py, nodes.py).

Run with Blender (headless):

    blender -b --factory-startup --python-exit-code 1 -P scripts/gen_graph_nodes.py

One scan (``scan()``) reads, for every node type of NODES, Blender's socket identifiers,
names, types (float / vector / color / shader) and default values, and the node's properties
that change its result (enums with their items, booleans, ints, floats, strings) with their
defaults; pointer properties are not properties (the image comes as <image>) and the texture
coordinate's ``object`` and ``from_instancer`` are left out.  The two writers format that same
scan, so the tables cannot disagree.  tests/blender/test_graph.py checks that the committed
Python table is what Blender 3.4 says (``python_table()``) and that it agrees with the C one.

The outputs are committed; run again after changing NODES.
"""
import os
import pprint

import bpy

NODES = """
BsdfPrincipled BsdfDiffuse BsdfGlossy BsdfAnisotropic BsdfGlass BsdfRefraction BsdfTransparent
BsdfTranslucent Emission BsdfVelvet SubsurfaceScattering Holdout MixShader AddShader
TexCoord NewGeometry LayerWeight Fresnel LightPath Value RGB Attribute Tangent ObjectInfo UVMap
TexImage TexNoise TexVoronoi TexMusgrave TexWave TexMagic TexBrick TexChecker TexGradient
TexWhiteNoise Math VectorMath MixRGB Mix ValToRGB RGBCurve VectorCurve FloatCurve MapRange Clamp
SeparateRGB CombineRGB SeparateHSV CombineHSV SeparateXYZ CombineXYZ SeparateColor CombineColor
HueSaturation BrightContrast Gamma Invert RGBToBW Blackbody Wavelength Mapping Bump NormalMap
Displacement VectorTransform
""".split()

# Properties that are not written in the file (pointers to datablocks: the
# texture coordinate's object, the image, which comes as <image>).
SKIP_PROPS = {"object", "image", "from_instancer"}
TYPES = {"VALUE": "FLOAT", "INT": "FLOAT", "VECTOR": "VECTOR", "RGBA": "COLOR",
         "SHADER": "SHADER"}
# the node-specific child element of a node type
CHILDREN = {"ValToRGB": "ramp", "RGBCurve": "curve", "VectorCurve": "curve",
            "FloatCurve": "curve", "TexImage": "image"}

HERE = os.path.dirname(os.path.abspath(__file__))
C_OUT = os.path.join(HERE, "..", "native", "src", "dataset", "graph_nodes_table.inc")
PY_OUT = os.path.join(HERE, "..", "addon", "graph_nodes.py")


# --------------------------------------------------------------------------- the scan


def _values(s):
    """A socket's default value as a list of floats, None when it has none."""
    v = getattr(s, "default_value", None)
    if v is None:
        return None
    try:
        return [float(x) for x in v]
    except TypeError:
        return [float(v)]


def scan():
    """{type: {label, inputs, outputs, props, child, closure}} with Blender's raw values:
    sockets (identifier, name, TYPE, default list or None), props (identifier, kind, enum
    items or None, value) in RNA order."""
    mat = bpy.data.materials.new("gen_graph_nodes")
    mat.use_nodes = True
    nt = mat.node_tree
    base = set(p.identifier for p in bpy.types.ShaderNode.bl_rna.properties)
    out = {}
    for name in NODES:
        node = nt.nodes.new("ShaderNode" + name)
        props = []
        for p in node.bl_rna.properties:
            if p.identifier in base or p.is_readonly or p.identifier in SKIP_PROPS:
                continue
            if p.type not in ("ENUM", "BOOLEAN", "INT", "FLOAT", "STRING"):
                continue
            items = tuple(i.identifier for i in p.enum_items) if p.type == "ENUM" else None
            props.append((p.identifier, p.type, items, getattr(node, p.identifier)))
        out[name] = {
            "label": node.bl_label,
            "inputs": [(s.identifier, s.name, TYPES[s.type], _values(s)) for s in node.inputs],
            "outputs": [(s.identifier, s.name, TYPES[s.type], _values(s)) for s in node.outputs],
            "props": props,
            "child": CHILDREN.get(name),
            "closure": any(s.type == "SHADER" for s in node.outputs),
        }
        nt.nodes.remove(node)
    bpy.data.materials.remove(mat)
    return out


# --------------------------------------------------------------------------- C


def c_str(s):
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def c_float(v):
    r = repr(float(v))
    return r + "f" if ("." in r or "e" in r) else r + ".0f"


def c_prop_value(kind, val):
    if kind == "BOOLEAN":
        return "1" if val else "0"
    if kind == "FLOAT":
        return repr(round(val, 6))
    return str(val)


C_KINDS = {"ENUM": "SP__PROP_ENUM", "BOOLEAN": "SP__PROP_BOOL", "INT": "SP__PROP_INT",
           "FLOAT": "SP__PROP_FLOAT", "STRING": "SP__PROP_STRING"}


def c_table(t):
    """The text of graph_nodes_table.inc."""
    lines = ["/* Generated by scripts/gen_graph_nodes.py from Blender %s: do not edit. */"
             % bpy.app.version_string, ""]
    defs = []
    for name in NODES:
        n = t[name]
        sym = name.lower()

        def sockets(rows):
            return ["    {%s, %s, SP__SOCK_%s, {%s}}," % (
                c_str(ident), c_str(sname), typ,
                ", ".join(map(c_float, ((v or [0.0]) + [0.0, 0.0, 0.0, 0.0])[:4])))
                for ident, sname, typ, v in rows]
        outs = sockets(n["outputs"])
        ins = sockets(n["inputs"])
        props = []
        for ident, kind, items, val in n["props"]:
            if kind == "ENUM":
                lines.append("static const char *const %s_%s_items[] = {%s, NULL};" % (
                    sym, ident, ", ".join(c_str(i) for i in items)))
                props.append("    {%s, SP__PROP_ENUM, %s_%s_items, %s}," % (
                    c_str(ident), sym, ident, c_str(val)))
            else:
                props.append("    {%s, %s, NULL, %s}," % (
                    c_str(ident), C_KINDS[kind], c_str(c_prop_value(kind, val))))
        for kind, rows in (("in", ins), ("out", outs), ("props", props)):
            typ = "sp__prop_def" if kind == "props" else "sp__socket_def"
            if rows:
                lines.append("static const %s %s_%s[] = {" % (typ, sym, kind))
                lines.extend(rows)
                lines.append("};")
        flags = ["SP__NODE_%s" % n["child"].upper()] if n["child"] else []
        if n["closure"]:
            flags.append("SP__NODE_CLOSURE")
        defs.append("    {%s, %s, %s, %d, %s, %d, %s, %d, %s}," % (
            c_str(name), c_str(n["label"]),
            "%s_in" % sym if ins else "NULL", len(ins),
            "%s_out" % sym if outs else "NULL", len(outs),
            "%s_props" % sym if props else "NULL", len(props),
            " | ".join(flags) or "0"))
        lines.append("")
    lines.append("/* sorted by type (strcmp) for bsearch */")
    defs.sort(key=lambda d: d.split(",")[0].strip(' {"').encode())
    lines.append("static const sp__node_def node_defs[] = {")
    lines.extend(defs)
    lines.append("};")
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------- Python


PY_KINDS = {"ENUM": "enum", "BOOLEAN": "bool", "INT": "int", "FLOAT": "float",
            "STRING": "string"}


def python_table(t=None):
    """addon/graph_nodes.NODES as Blender says it (defaults rounded to 6 digits)."""
    t = scan() if t is None else t
    out = {}
    for name in NODES:
        n = t[name]
        out[name] = {
            "label": n["label"],
            "inputs": tuple((i, s, typ, None if v is None else tuple(round(x, 6) for x in v))
                            for i, s, typ, v in n["inputs"]),
            "outputs": tuple((i, s, typ) for i, s, typ, _ in n["outputs"]),
            "props": {ident: (PY_KINDS[kind], items if kind == "ENUM" else None,
                              val if kind == "ENUM" else c_prop_value(kind, val))
                      for ident, kind, items, val in n["props"]},
            "child": n["child"],
            "closure": n["closure"],
        }
    return out


PY_HEAD = '''# SPDX-License-Identifier: GPL-3.0-or-later
"""The shader-graph node types the exporter writes (docs/format-graph.md).

Generated by scripts/gen_graph_nodes.py from Blender %s: do not edit.

NODES: type (bl_idname without "ShaderNode") -> dict
  label    Blender's node label
  inputs   ((identifier, name, "FLOAT"|"VECTOR"|"COLOR"|"SHADER", default or None), ...)
  outputs  ((identifier, name, type), ...)
  props    {rna identifier: ("enum", items, default) | ("bool"|"int"|"float"|"string", None,
           default)}
  child    "ramp" | "curve" | "image" | None (the node-specific child element)
  closure  True for nodes with a shader output
The sockets are Blender 3.4's; nodes.py translates other versions' names to them.
"""

NODES = '''


def py_text(t):
    return (PY_HEAD % bpy.app.version_string
            + pprint.pformat(python_table(t), width=99, sort_dicts=True) + "\n")


# --------------------------------------------------------------------------- main


def write(path, text):
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)
    print("wrote", os.path.normpath(path))


def main():
    t = scan()
    write(C_OUT, c_table(t))
    write(PY_OUT, py_text(t))
    print(len(t), "node types")


if __name__ == "__main__":
    main()

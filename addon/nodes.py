# SPDX-License-Identifier: GPL-3.0-or-later
"""From a Blender material's node tree to the database material model, and baking.

``analyze(mat)`` reads the node tree of a FINISHED material and returns a
``MaterialAnalysis``: the parameters of docs/format-database.md (constants
and texture references) and the issues, each naming the Principled input and
the node that drives it.  What is expressed:

- the active Material Output's Surface fed (through reroutes) by a
  Principled BSDF; its inputs Base Color, Metallic, Roughness, Specular, IOR,
  Transmission, Emission (colour) and Emission Strength, Alpha, Normal;
- an input that is not linked: its value as a constant;
- an input linked from an RGB or Value node: that constant;
- Base Color / Emission / a scalar input linked from an Image Texture's Color
  output (a scalar input uses the image's first channel); a scalar input
  linked from Separate RGB / Separate Color (Red) of an Image Texture;
- Base Color / Emission linked from a Mix (Color, Multiply, factor 1
  unlinked) or MixRGB (Multiply, factor 1) of an Image Texture and a
  constant colour: the constant is the tint;
- Normal linked from a Normal Map node (tangent space) whose Color is an
  Image Texture: the normal map with the node's Strength;
- the Image Texture's Vector: unlinked, a UV Map node, a Texture Coordinate
  node's UV, or a Mapping node on those (Point or Vector type with rotation
  about Z only; Texture type with uniform scale), giving scale, offset and
  rotation.

Anything else that feeds one of those inputs (procedural textures, math,
mix of two textures, bump...) is an ``unsupported`` issue (an error: the
exporter refuses it unless told to fall back to the socket's unlinked
value).  Inputs of the Principled BSDF outside the model (subsurface, sheen,
clearcoat, ...) are warnings when they are used.

``bake_inputs(mat, ...)`` replaces unsupported inputs by baked image
textures (Cycles, ``bpy.ops.object.bake`` on a helper plane with the
material).  Bakeable: Base Color, Metallic, Roughness, Specular,
Transmission, Alpha, Emission (colour) and Normal.  Not bakeable: IOR
(values above 1 do not fit an 8-bit image), Emission Strength (the format has
no strength texture), a Surface that is not a Principled BSDF.
"""

import math
import os

import bpy

# parameter -> (Blender 3.x input name, Blender 4.x input name)
INPUTS = {
    "base_color": ("Base Color", "Base Color"),
    "metallic": ("Metallic", "Metallic"),
    "roughness": ("Roughness", "Roughness"),
    "specular": ("Specular", "Specular IOR Level"),
    "ior": ("IOR", "IOR"),
    "transmission": ("Transmission", "Transmission Weight"),
    "emission": ("Emission", "Emission Color"),
    "emission_strength": ("Emission Strength", "Emission Strength"),
    "alpha": ("Alpha", "Alpha"),
    "normal": ("Normal", "Normal"),
}
COLOR_PARAMS = ("base_color", "emission")
SCALAR_PARAMS = ("metallic", "roughness", "specular", "ior", "transmission", "alpha")
BAKEABLE = ("base_color", "metallic", "roughness", "specular", "transmission", "alpha",
            "emission", "normal")
# Inputs outside the material model: warn when linked or away from the default.
IGNORED_INPUTS = {
    "Subsurface": 0.0, "Subsurface Weight": 0.0, "Sheen": 0.0, "Sheen Weight": 0.0,
    "Clearcoat": 0.0, "Coat Weight": 0.0, "Anisotropic": 0.0,
}

_NEW_PRINCIPLED = bpy.app.version >= (4, 0, 0)


def input_name(param):
    return INPUTS[param][1 if _NEW_PRINCIPLED else 0]


def param_of_input(name):
    for param, names in INPUTS.items():
        if name in names:
            return param
    return None


class Issue:
    """A problem of a material's node tree (error or warning)."""
    __slots__ = ("severity", "param", "input", "node", "node_type", "message", "bakeable")

    def __init__(self, severity, message, param=None, node=None, bakeable=False):
        self.severity = severity          # 'ERROR' or 'WARNING'
        self.param = param                # database parameter ('base_color', ...) or None
        self.input = input_name(param) if param else None
        self.node = node.name if node is not None else None
        self.node_type = node.bl_label if node is not None else None
        self.message = message
        self.bakeable = bakeable

    def __repr__(self):
        return "Issue(%s, %r)" % (self.severity, self.message)


class TexRef:
    """An image texture used by a parameter."""
    __slots__ = ("image", "colorspace", "scale", "offset", "rotation", "node")

    def __init__(self, image, colorspace, node, scale=(1.0, 1.0), offset=(0.0, 0.0),
                 rotation=0.0):
        self.image = image
        self.colorspace = colorspace      # 'srgb' or 'linear'
        self.node = node.name
        self.scale = scale
        self.offset = offset
        self.rotation = rotation


class Param:
    """One parameter element: a constant value (float or RGB tuple) and/or a texture."""
    __slots__ = ("value", "texture", "strength")

    def __init__(self, value=None, texture=None, strength=None):
        self.value = value
        self.texture = texture
        self.strength = strength


class MaterialAnalysis:
    def __init__(self, material):
        self.material = material
        self.params = {}        # param -> Param
        self.issues = []        # Issue
        self.principled = None  # node name

    @property
    def errors(self):
        return [i for i in self.issues if i.severity == 'ERROR']

    @property
    def warnings(self):
        return [i for i in self.issues if i.severity == 'WARNING']

    def unsupported(self):
        return [i for i in self.issues if i.severity == 'ERROR' and i.param]


# --------------------------------------------------------------------------- links


def _source(socket):
    """(node, output socket) feeding ``socket`` through reroutes, or (None, None)."""
    seen = 0
    while socket.is_linked and seen < 64:
        link = socket.links[0]
        if not link.is_valid or link.is_muted:
            return None, None
        node = link.from_node
        if node.type == 'REROUTE':
            socket = node.inputs[0]
            seen += 1
            continue
        return node, link.from_socket
    return None, None


def active_output(tree):
    """The active Material Output node used by Cycles, or None."""
    outs = [n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL' and n.target in ('ALL', 'CYCLES')]
    for n in outs:
        if n.is_active_output:
            return n
    return outs[0] if outs else None


def _vec(v, n):
    return tuple(float(x) for x in tuple(v)[:n])


def _colorspace(image):
    name = image.colorspace_settings.name
    low = name.lower()
    if low == "srgb":
        return "srgb"
    if "non-color" in low or "linear" in low or low in ("raw", "xyz"):
        return "linear" if low != "xyz" else None
    return None


def image_path(img):
    """The absolute path of an image's file (not meaningful for packed images)."""
    return os.path.normpath(bpy.path.abspath(img.filepath, library=img.library))


def _is_identity_mapping(tm):
    return (all(abs(x) < 1e-7 for x in tm.translation) and all(abs(x) < 1e-7 for x in tm.rotation)
            and all(abs(x - 1.0) < 1e-7 for x in tm.scale))


def _uv_transform(node, param, out):
    """scale, offset, rotation of an Image Texture's Vector input, or None (issue added)."""
    src, sock = _source(node.inputs["Vector"])
    if src is None:
        return (1.0, 1.0), (0.0, 0.0), 0.0
    if src.type == 'UVMAP' or (src.type == 'TEX_COORD' and sock.name == 'UV'):
        if src.type == 'UVMAP' and src.uv_map:
            out.issues.append(Issue(
                'WARNING', "UV Map node '%s' names the UV map '%s': the exported meshes carry "
                "their active render UV map" % (src.name, src.uv_map), param, src))
        return (1.0, 1.0), (0.0, 0.0), 0.0
    if src.type != 'MAPPING':
        out.issues.append(Issue(
            'ERROR', "input '%s': image '%s' is looked up through node '%s' (%s); only UVs, "
            "optionally through a Mapping node, can be exported"
            % (input_name(param), node.name, src.name, src.bl_label), param, src,
            bakeable=param in BAKEABLE))
        return None
    mapping = src
    inner, isock = _source(mapping.inputs["Vector"])
    if inner is not None and not (inner.type == 'UVMAP' or (inner.type == 'TEX_COORD'
                                                            and isock.name == 'UV')):
        out.issues.append(Issue(
            'ERROR', "input '%s': Mapping node '%s' maps node '%s' (%s); only UVs can be "
            "exported" % (input_name(param), mapping.name, inner.name, inner.bl_label),
            param, inner, bakeable=param in BAKEABLE))
        return None
    for sname in ("Location", "Rotation", "Scale"):
        s = mapping.inputs.get(sname)
        if s is not None and s.enabled and s.is_linked:
            out.issues.append(Issue(
                'ERROR', "input '%s': the %s of Mapping node '%s' is linked"
                % (input_name(param), sname, mapping.name), param, mapping,
                bakeable=param in BAKEABLE))
            return None
    vtype = mapping.vector_type
    loc = _vec(mapping.inputs["Location"].default_value, 2) if mapping.inputs["Location"].enabled \
        else (0.0, 0.0)
    rot = _vec(mapping.inputs["Rotation"].default_value, 3)
    scale = _vec(mapping.inputs["Scale"].default_value, 2)
    if abs(rot[0]) > 1e-6 or abs(rot[1]) > 1e-6:
        out.issues.append(Issue(
            'ERROR', "input '%s': Mapping node '%s' rotates about X or Y; only a rotation "
            "about Z maps UVs to UVs" % (input_name(param), mapping.name), param, mapping,
            bakeable=param in BAKEABLE))
        return None
    theta = rot[2]
    if vtype == 'POINT':
        return scale, loc, math.degrees(theta)
    if vtype == 'VECTOR':
        return scale, (0.0, 0.0), math.degrees(theta)
    if vtype == 'TEXTURE':
        sx, sy = scale
        if abs(sx - sy) > 1e-6 * max(abs(sx), abs(sy), 1.0) or sx == 0.0:
            out.issues.append(Issue(
                'ERROR', "input '%s': Mapping node '%s' of type Texture with a non-uniform "
                "scale cannot be expressed; use type Point" % (input_name(param), mapping.name),
                param, mapping, bakeable=param in BAKEABLE))
            return None
        # out = R(-t) (uv - L) / s  =  R(-t) (uv / s) - R(-t) L / s
        c, s_ = math.cos(-theta), math.sin(-theta)
        ox = -(c * loc[0] - s_ * loc[1]) / sx
        oy = -(s_ * loc[0] + c * loc[1]) / sx
        return (1.0 / sx, 1.0 / sx), (ox, oy), math.degrees(-theta)
    out.issues.append(Issue(
        'ERROR', "input '%s': Mapping node '%s' of type %s cannot be expressed"
        % (input_name(param), mapping.name, vtype.title()), param, mapping,
        bakeable=param in BAKEABLE))
    return None


def _image_texture(node, param, out, need_linear=False):
    """A TexRef for an Image Texture node, or None (issue added)."""
    img = node.image
    bake = param in BAKEABLE
    if img is None:
        out.issues.append(Issue('ERROR', "input '%s': Image Texture node '%s' has no image"
                                % (input_name(param), node.name), param, node))
        return None
    if img.source not in ('FILE', 'GENERATED') or "<UDIM>" in img.filepath:
        out.issues.append(Issue(
            'ERROR', "input '%s': image '%s' of node '%s' is a %s image; only still images can "
            "be exported" % (input_name(param), img.name, node.name, img.source.lower()),
            param, node, bakeable=bake))
        return None
    if img.packed_file is None:
        if img.source == 'GENERATED':
            out.issues.append(Issue(
                'ERROR', "input '%s': image '%s' of node '%s' is neither saved nor packed: save "
                "it or pack it into the .blend" % (input_name(param), img.name, node.name),
                param, node))
            return None
        path = image_path(img)
        if not os.path.isfile(path):
            out.issues.append(Issue(
                'ERROR', "input '%s': the file '%s' of image '%s' does not exist"
                % (input_name(param), path, img.name), param, node))
            return None
    if node.projection != 'FLAT':
        out.issues.append(Issue(
            'ERROR', "input '%s': Image Texture node '%s' uses %s projection; only flat (UV) "
            "projection can be exported" % (input_name(param), node.name,
                                            node.projection.lower()), param, node, bakeable=bake))
        return None
    if not _is_identity_mapping(node.texture_mapping):
        out.issues.append(Issue(
            'ERROR', "input '%s': Image Texture node '%s' has its own texture mapping; use a "
            "Mapping node instead" % (input_name(param), node.name), param, node, bakeable=bake))
        return None
    cs = _colorspace(img)
    if cs is None:
        out.issues.append(Issue(
            'ERROR', "input '%s': image '%s' has the colour space '%s'; use sRGB (colours) or "
            "Non-Color (data)" % (input_name(param), img.name, img.colorspace_settings.name),
            param, node))
        return None
    if need_linear and cs != "linear":
        out.issues.append(Issue(
            'ERROR', "normal map image '%s' (node '%s') must have the colour space Non-Color"
            % (img.name, node.name), param, node))
        return None
    if node.extension != 'REPEAT':
        out.issues.append(Issue(
            'WARNING', "input '%s': Image Texture node '%s' uses extension %s; database "
            "textures always repeat" % (input_name(param), node.name, node.extension.lower()),
            param, node))
    uv = _uv_transform(node, param, out)
    if uv is None:
        return None
    scale, offset, rotation = uv
    if scale[0] == 0.0 or scale[1] == 0.0:
        out.issues.append(Issue('ERROR', "input '%s': a texture scale of 0 cannot be exported"
                                % input_name(param), param, node))
        return None
    return TexRef(img, cs, node, scale, offset, rotation)


def _unsupported(param, node, out, what=None):
    out.issues.append(Issue(
        'ERROR', "input '%s' is driven by node '%s' (%s)%s, which the database material model "
        "cannot express%s" % (input_name(param), node.name, node.bl_label,
                              (" " + what) if what else "",
                              "; bake it to an image texture" if param in BAKEABLE else ""),
        param, node, bakeable=param in BAKEABLE))


def _mix_multiply(node):
    """(color socket A, color socket B) of a multiply mix with factor 1, else None."""
    if node.type == 'MIX_RGB':
        fac, a, b = node.inputs['Fac'], node.inputs['Color1'], node.inputs['Color2']
        if node.blend_type != 'MULTIPLY' or node.use_clamp:
            return None
    elif node.type == 'MIX':
        if node.data_type != 'RGBA' or node.blend_type != 'MULTIPLY' or node.clamp_result:
            return None
        socks = [s for s in node.inputs if s.enabled]
        fac = next((s for s in socks if s.name == 'Factor'), None)
        a = next((s for s in socks if s.name == 'A' and s.type == 'RGBA'), None)
        b = next((s for s in socks if s.name == 'B' and s.type == 'RGBA'), None)
        if fac is None or a is None or b is None:
            return None
    else:
        return None
    if fac.is_linked or abs(fac.default_value - 1.0) > 1e-6:
        return None
    return a, b


def _color_param(param, sock, out):
    src, osock = _source(sock)
    if src is None:
        return Param(value=_vec(sock.default_value, 3))
    if src.type == 'RGB':
        return Param(value=_vec(src.outputs[0].default_value, 3))
    if src.type == 'TEX_IMAGE' and osock.name == 'Color':
        tex = _image_texture(src, param, out)
        return Param(texture=tex) if tex else None
    mix = _mix_multiply(src)
    if mix is not None:
        a, b = mix
        sa, oa = _source(a)
        sb, ob = _source(b)
        for img_s, img_o, const in ((sa, oa, b), (sb, ob, a)):
            if img_s is not None and img_s.type == 'TEX_IMAGE' and img_o.name == 'Color' \
                    and not const.is_linked:
                tex = _image_texture(img_s, param, out)
                return Param(value=_vec(const.default_value, 3), texture=tex) if tex else None
    _unsupported(param, src, out)
    return None


def _scalar_param(param, sock, out):
    src, osock = _source(sock)
    if src is None:
        return Param(value=float(sock.default_value))
    if src.type == 'VALUE':
        return Param(value=float(src.outputs[0].default_value))
    if src.type == 'TEX_IMAGE' and osock.name == 'Color':
        tex = _image_texture(src, param, out)
        return Param(texture=tex) if tex else None
    if src.type in ('SEPRGB', 'SEPARATE_COLOR') and osock.name in ('R', 'Red') \
            and getattr(src, "mode", 'RGB') == 'RGB':
        img, isock = _source(src.inputs[0])
        if img is not None and img.type == 'TEX_IMAGE' and isock.name == 'Color':
            tex = _image_texture(img, param, out)
            return Param(texture=tex) if tex else None
        if img is not None:
            _unsupported(param, img, out)
            return None
    if src.type == 'TEX_IMAGE' and osock.name == 'Alpha':
        _unsupported(param, src, out, "through its Alpha output (the format reads the first "
                                      "channel of an image)")
        return None
    _unsupported(param, src, out)
    return None


def _normal_param(sock, out):
    src, _ = _source(sock)
    if src is None:
        return None
    if src.type == 'NORMAL_MAP':
        if src.space != 'TANGENT':
            out.issues.append(Issue(
                'ERROR', "input 'Normal': Normal Map node '%s' is in %s space; only tangent "
                "space can be exported" % (src.name, src.space.lower()), "normal", src,
                bakeable=True))
            return None
        if src.inputs['Strength'].is_linked:
            out.issues.append(Issue('ERROR', "input 'Normal': the Strength of Normal Map node "
                                    "'%s' is linked" % src.name, "normal", src, bakeable=True))
            return None
        if src.uv_map:
            out.issues.append(Issue(
                'WARNING', "Normal Map node '%s' names the UV map '%s': the exported meshes "
                "carry their active render UV map" % (src.name, src.uv_map), "normal", src))
        strength = float(src.inputs['Strength'].default_value)
        img, isock = _source(src.inputs['Color'])
        if img is None:
            return None  # a constant colour: no effect
        if img.type == 'TEX_IMAGE' and isock.name == 'Color':
            tex = _image_texture(img, "normal", out, need_linear=True)
            return Param(texture=tex, strength=strength) if tex else None
        _unsupported("normal", img, out, "through Normal Map node '%s'" % src.name)
        return None
    _unsupported("normal", src, out)
    return None


def _principled_specular_4x(node, level):
    ior = float(node.inputs['IOR'].default_value)
    f0 = ((ior - 1.0) / (ior + 1.0)) ** 2 * 2.0 * level
    return min(1.0, max(0.0, f0 / 0.08))


def analyze(mat):
    """The database parameters of a material and the problems of its node tree."""
    out = MaterialAnalysis(mat)
    if not mat.use_nodes or mat.node_tree is None:
        out.params["base_color"] = Param(value=_vec(mat.diffuse_color, 3))
        out.params["metallic"] = Param(value=float(mat.metallic))
        out.params["roughness"] = Param(value=float(mat.roughness))
        out.issues.append(Issue('WARNING', "the material does not use nodes: its viewport "
                                "display colour, metallic and roughness are exported"))
        return out
    tree = mat.node_tree
    output = active_output(tree)
    if output is None:
        out.issues.append(Issue('ERROR', "the node tree has no Material Output node"))
        return out
    surf, _ = _source(output.inputs['Surface'])
    if surf is None:
        out.issues.append(Issue('ERROR', "nothing is connected to the Surface of the Material "
                                "Output '%s'" % output.name))
        return out
    if surf.type != 'BSDF_PRINCIPLED':
        out.issues.append(Issue('ERROR', "the Surface is node '%s' (%s): only a Principled BSDF "
                                "can be exported" % (surf.name, surf.bl_label), node=surf))
        return out
    out.principled = surf.name
    for extra in ('Volume', 'Displacement'):
        s = output.inputs.get(extra)
        if s is not None and s.is_linked:
            out.issues.append(Issue('WARNING', "the %s output is ignored by the database"
                                    % extra.lower()))
    p = surf
    for param in COLOR_PARAMS:
        sock = p.inputs.get(input_name(param))
        if sock is None:
            continue
        r = _color_param(param, sock, out)
        if r is not None:
            out.params[param] = r
    for param in SCALAR_PARAMS:
        sock = p.inputs.get(input_name(param))
        if sock is None:
            continue
        r = _scalar_param(param, sock, out)
        if r is not None:
            out.params[param] = r
    sock = p.inputs.get(input_name("emission_strength"))
    if sock is not None:
        src, _ = _source(sock)
        if src is None:
            es = float(sock.default_value)
        elif src.type == 'VALUE':
            es = float(src.outputs[0].default_value)
        else:
            out.issues.append(Issue(
                'ERROR', "input 'Emission Strength' is driven by node '%s' (%s): the database "
                "has no texture for the emission strength" % (src.name, src.bl_label),
                "emission_strength", src))
            es = float(sock.default_value)
        em = out.params.get("emission")
        if em is not None:
            em.strength = es
    if _NEW_PRINCIPLED and "specular" in out.params and out.params["specular"].texture is None:
        out.params["specular"].value = _principled_specular_4x(p, out.params["specular"].value)
    nrm = p.inputs.get("Normal")
    if nrm is not None:
        r = _normal_param(nrm, out)
        if r is not None:
            out.params["normal"] = r
    for name, default in IGNORED_INPUTS.items():
        s = p.inputs.get(name)
        if s is None:
            continue
        if s.is_linked or abs(float(s.default_value) - default) > 1e-6:
            out.issues.append(Issue('WARNING', "input '%s' of '%s' is not part of the database "
                                    "material model and is ignored" % (name, p.name)))
    return out


def fallback_params(mat, analysis):
    """Parameters for inputs the analysis could not express: the socket's unlinked value."""
    tree = mat.node_tree
    node = tree.nodes.get(analysis.principled) if (tree and analysis.principled) else None
    if node is None:
        return {}
    extra = {}
    for param in COLOR_PARAMS + SCALAR_PARAMS:
        if param in analysis.params:
            continue
        sock = node.inputs.get(input_name(param))
        if sock is None:
            continue
        if param in COLOR_PARAMS:
            extra[param] = Param(value=_vec(sock.default_value, 3))
        else:
            extra[param] = Param(value=float(sock.default_value))
    if "emission" in extra:
        s = node.inputs.get(input_name("emission_strength"))
        extra["emission"].strength = float(s.default_value) if s is not None else 0.0
    return extra


# --------------------------------------------------------------------------- plain or graph


class MaterialExport:
    """How a material is exported: ``kind`` 'PLAIN' (the nine parameters of
    docs/format-database.md, ``analysis``) or 'GRAPH' (its node tree as a <graph>,
    ``graph``: docs/format-graph.md), and the ``issues`` of that way (objects with
    severity, code, message, node, input, bakeable)."""
    __slots__ = ("kind", "analysis", "graph", "issues")

    def __init__(self, kind, analysis, graph_=None):
        self.kind = kind
        self.analysis = analysis
        self.graph = graph_
        if kind == 'PLAIN':
            self.issues = list(analysis.issues)
        else:
            self.issues = list(graph_.issues)


def plain_is_exact(mat, analysis):
    """True when the nine parameters say everything the node tree says: no issue at all in the
    analysis (nothing unsupported, nothing ignored), the Principled BSDF's distribution and
    Specular Tint at their defaults, and no exposed inputs (those need a graph)."""
    if not mat.use_nodes or mat.node_tree is None:
        return True
    if analysis.issues or analysis.principled is None:
        return False
    p = mat.synthpipe if hasattr(mat, "synthpipe") else None
    if p is not None and (len(getattr(p, "exposed", ())) or getattr(p, "palette_input", "")):
        return False
    node = mat.node_tree.nodes.get(analysis.principled)
    if node is None or getattr(node, "distribution", 'GGX') != 'GGX':
        return False
    s = node.inputs.get("Specular Tint")
    if s is not None and (s.is_linked or (s.type == 'VALUE' and abs(s.default_value) > 1e-7)):
        return False
    for link in mat.node_tree.links:   # a group or a muted link in front of the Principled
        if link.to_node == node and link.from_node.type == 'GROUP':
            return False
    return True


def material_export(mat):
    """The MaterialExport of a FINISHED material: PLAIN when plain_is_exact(), else GRAPH."""
    from . import graph
    an = analyze(mat)
    if plain_is_exact(mat, an):
        return MaterialExport('PLAIN', an)
    return MaterialExport('GRAPH', an, graph.build(mat))


# --------------------------------------------------------------------------- baking


class BakeError(RuntimeError):
    pass


def _helper_plane(scene, mat):
    mesh = bpy.data.meshes.new("synthpipe_bake_plane")
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new(name="UVMap")
    for loop, co in zip(uv.data, ((0, 0), (1, 0), (1, 1), (0, 1))):
        loop.uv = co
    mesh.materials.append(mat)
    obj = bpy.data.objects.new("synthpipe_bake_plane", mesh)
    scene.collection.objects.link(obj)
    return obj


def bake_inputs(mat, params=None, resolution=1024, samples=16, save_dir="", context=None):
    """Bake the unsupported, bakeable inputs of ``mat`` into images and rewire them.

    ``params``: the parameters to bake (default: every bakeable unsupported
    one).  Each baked input gets an Image Texture node (Normal: and a Normal
    Map node) linked to the Principled input; the nodes that drove it stay in
    the tree, unlinked.  The image is packed into the .blend file, or saved as
    PNG into ``save_dir`` when given (relative paths like '//textures' are
    relative to the .blend).  Returns the list of baked parameters.  Main
    thread only; changes the scene's render settings only for the bake.
    """
    context = context or bpy.context
    scene = context.scene
    analysis = analyze(mat)
    todo = [i.param for i in analysis.unsupported() if i.bakeable]
    if params is not None:
        todo = [p for p in todo if p in params]
    todo = list(dict.fromkeys(todo))
    if not todo:
        return []
    tree = mat.node_tree
    principled = tree.nodes.get(analysis.principled) if analysis.principled else None
    output = active_output(tree)
    if principled is None or output is None:
        raise BakeError("material '%s': no Principled BSDF to bake for" % mat.name)

    render = scene.render
    saved = {
        "engine": render.engine,
        "samples": scene.cycles.samples,
        "denoise": scene.cycles.use_denoising,
        "margin": render.bake.margin,
        "use_clear": render.bake.use_clear,
        "active": context.view_layer.objects.active,
        "selected": [o for o in context.view_layer.objects if o.select_get()],
        "active_node": tree.nodes.active,
    }
    render.engine = 'CYCLES'
    scene.cycles.samples = samples
    # Denoising fails without OpenImageDenoiser (Debian's build) and then bakes black;
    # a bake of deterministic inputs needs no denoising anyway.
    scene.cycles.use_denoising = False
    render.bake.margin = 2
    render.bake.use_clear = True
    helper = _helper_plane(scene, mat)
    surface_link_from = output.inputs['Surface'].links[0].from_socket
    baked = []
    try:
        for o in saved["selected"]:
            o.select_set(False)
        helper.select_set(True)
        context.view_layer.objects.active = helper
        for param in todo:
            sock = principled.inputs[input_name(param)]
            name = "%s_%s" % (mat.name, param)
            img = bpy.data.images.new(name, resolution, resolution, alpha=False)
            img.colorspace_settings.name = 'sRGB' if param in COLOR_PARAMS else 'Non-Color'
            target = tree.nodes.new('ShaderNodeTexImage')
            target.image = img
            target.label = "synthpipe bake: %s" % sock.name
            target.location = (principled.location.x - 600, principled.location.y
                               - 280 * (len(baked) + 1))
            for n in tree.nodes:
                n.select = False
            target.select = True
            tree.nodes.active = target
            temp = []
            try:
                if param == "normal":
                    bake_type = 'NORMAL'
                else:
                    bake_type = 'EMIT'
                    if not sock.is_linked:
                        raise BakeError("input '%s' is not linked" % sock.name)
                    from_sock = sock.links[0].from_socket
                    emit = tree.nodes.new('ShaderNodeEmission')
                    temp.append(emit)
                    emit.inputs['Strength'].default_value = 1.0
                    if param not in COLOR_PARAMS and from_sock.type != 'VALUE':
                        gray = tree.nodes.new('ShaderNodeRGBToBW')
                        temp.append(gray)
                        tree.links.new(from_sock, gray.inputs[0])
                        from_sock = gray.outputs[0]
                    tree.links.new(from_sock, emit.inputs['Color'])
                    tree.links.new(emit.outputs[0], output.inputs['Surface'])
                with context.temp_override(active_object=helper, object=helper,
                                           selected_objects=[helper],
                                           selected_editable_objects=[helper]):
                    result = bpy.ops.object.bake(type=bake_type, normal_space='TANGENT',
                                                 use_clear=True, margin=2, target='IMAGE_TEXTURES')
                if 'FINISHED' not in result:
                    raise BakeError("baking '%s' of material '%s' failed" % (sock.name, mat.name))
            except Exception:
                tree.nodes.remove(target)
                bpy.data.images.remove(img)
                raise
            finally:
                for n in temp:
                    tree.nodes.remove(n)
                tree.links.new(surface_link_from, output.inputs['Surface'])
            _store_image(img, save_dir)
            for link in list(sock.links):
                tree.links.remove(link)
            if param == "normal":
                nmap = tree.nodes.new('ShaderNodeNormalMap')
                nmap.location = (principled.location.x - 250, target.location.y)
                tree.links.new(target.outputs['Color'], nmap.inputs['Color'])
                tree.links.new(nmap.outputs['Normal'], sock)
            else:
                tree.links.new(target.outputs['Color'], sock)
            baked.append(param)
    finally:
        mesh = helper.data
        bpy.data.objects.remove(helper)
        bpy.data.meshes.remove(mesh)
        render.engine = saved["engine"]
        scene.cycles.samples = saved["samples"]
        scene.cycles.use_denoising = saved["denoise"]
        render.bake.margin = saved["margin"]
        render.bake.use_clear = saved["use_clear"]
        for o in saved["selected"]:
            try:
                o.select_set(True)
            except ReferenceError:
                pass
        try:
            context.view_layer.objects.active = saved["active"]
        except ReferenceError:
            pass
    return baked


# Counters of bake_nodes (tests read them): images baked with Cycles, images taken from the cache.
BAKE_STATS = {"baked": 0, "cached": 0}


def bake_cache_dir():
    """Where baked images are cached: $SYNTHPIPE_BAKE_CACHE, else
    $XDG_CACHE_HOME/synthpipe/bake (~/.cache/synthpipe/bake)."""
    d = os.environ.get("SYNTHPIPE_BAKE_CACHE")
    if d:
        return os.path.abspath(d)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return os.path.join(base, "synthpipe", "bake")


def bake_key(mat, node, socket, resolution, samples):
    """The cache key of baking ``socket`` of ``node``: a hash of what feeds the node (its
    upstream graph as the exporter writes it, images by their bytes), the node's own
    properties and input values, the output, the bake size and samples and Blender's version."""
    from . import graph
    b = graph._Builder(mat, {})
    g = graph.GNode("@bake", graph.node_type(node), node, node.name)
    base = set(p.identifier for p in bpy.types.ShaderNode.bl_rna.properties)
    for p in sorted(node.bl_rna.properties, key=lambda p: p.identifier):
        if p.identifier in base or p.type in ('POINTER', 'COLLECTION'):
            continue
        v = getattr(node, p.identifier)
        try:
            v = tuple(v)
        except TypeError:
            pass
        g.props.append((p.identifier, repr(v)))
    for sock in node.inputs:
        if not sock.enabled:
            continue
        src = b.resolve_in((), sock)
        if isinstance(src, graph._Const):
            g.inputs.append((sock.identifier, src.type, src.value))
        elif src is not None:
            g.links.append((sock.identifier, src[0], src[1]))
    b.gnodes["@bake"] = g
    b.graph.surface = (g, socket.identifier)
    b.order()
    return graph.signature(b.graph, extra=(sorted(b.graph.dropped), resolution, samples,
                                           tuple(bpy.app.version), "bake-1"))


def bake_nodes(mat, names=None, resolution=1024, samples=16, context=None, cache_dir=None):
    """Bake the unsupported, bakeable nodes of ``mat`` (top-level nodes whose outputs are
    values, colours or vectors: graph.build() marks them) into float images and rewire them.

    Each linked output of such a node is baked with Cycles (bake type Emit, on the helper
    plane: UVs over [0, 1]^2, Generated coordinates equal to the UVs) into a 32-bit float
    OpenEXR image in the bake cache (bake_cache_dir(), or ``cache_dir``) named by bake_key():
    when the image is there already (nothing upstream changed), it is used without baking.
    An Image Texture node (Non-Color, UV) then feeds what the output fed; the baked node stays
    in the tree, unlinked.  ``names``: only these nodes.  Returns the baked node names.
    """
    from . import graph
    context = context or bpy.context
    scene = context.scene
    g = graph.build(mat)
    todo = [i.node for i in g.unsupported() if i.bakeable]
    if names is not None:
        todo = [n for n in todo if n in names]
    todo = list(dict.fromkeys(todo))
    if not todo:
        return []
    cache_dir = cache_dir or bake_cache_dir()
    os.makedirs(cache_dir, exist_ok=True)
    tree = mat.node_tree
    output = graph.active_output(tree)
    done = []
    helper = None
    render = scene.render
    saved = None
    try:
        for name in todo:
            node = tree.nodes.get(name)
            if node is None:
                continue
            for sock in [s for s in node.outputs if s.enabled and s.is_linked]:
                key = bake_key(mat, node, sock, resolution, samples)
                path = os.path.join(cache_dir, key + ".exr")
                if os.path.isfile(path):
                    BAKE_STATS["cached"] += 1
                else:
                    if helper is None:
                        saved = {
                            "engine": render.engine, "samples": scene.cycles.samples,
                            "denoise": scene.cycles.use_denoising,
                            "active": context.view_layer.objects.active,
                            "selected": [o for o in context.view_layer.objects
                                         if o.select_get()],
                        }
                        render.engine = 'CYCLES'
                        scene.cycles.samples = samples
                        scene.cycles.use_denoising = False
                        helper = _helper_plane(scene, mat)
                        for o in saved["selected"]:
                            o.select_set(False)
                        helper.select_set(True)
                        context.view_layer.objects.active = helper
                    _bake_socket(context, helper, mat, output, sock, resolution, path)
                    BAKE_STATS["baked"] += 1
                img = bpy.data.images.load(path, check_existing=True)
                img.colorspace_settings.name = 'Non-Color'
                tex = tree.nodes.new('ShaderNodeTexImage')
                tex.image = img
                tex.label = "synthpipe bake: %s.%s" % (node.name, sock.name)
                tex.location = (node.location.x, node.location.y - 300)
                for link in list(sock.links):
                    to = link.to_socket
                    tree.links.remove(link)
                    tree.links.new(tex.outputs['Color'], to)
            done.append(name)
    finally:
        if helper is not None:
            mesh = helper.data
            bpy.data.objects.remove(helper)
            bpy.data.meshes.remove(mesh)
            render.engine = saved["engine"]
            scene.cycles.samples = saved["samples"]
            scene.cycles.use_denoising = saved["denoise"]
            for o in saved["selected"]:
                try:
                    o.select_set(True)
                except ReferenceError:
                    pass
            try:
                context.view_layer.objects.active = saved["active"]
            except ReferenceError:
                pass
    return done


def _bake_socket(context, helper, mat, output, sock, resolution, path):
    """Bake one output socket's value (Emit) into a float image written to ``path``."""
    tree = mat.node_tree
    img = bpy.data.images.new("synthpipe_bake", resolution, resolution, alpha=False,
                              float_buffer=True)
    img.colorspace_settings.name = 'Non-Color'
    target = tree.nodes.new('ShaderNodeTexImage')
    target.image = img
    emit = tree.nodes.new('ShaderNodeEmission')
    emit.inputs['Strength'].default_value = 1.0
    surface_from = [l.from_socket for l in output.inputs['Surface'].links]
    active = tree.nodes.active
    try:
        for n in tree.nodes:
            n.select = False
        target.select = True
        tree.nodes.active = target
        tree.links.new(sock, emit.inputs['Color'])
        tree.links.new(emit.outputs[0], output.inputs['Surface'])
        with context.temp_override(active_object=helper, object=helper,
                                   selected_objects=[helper], selected_editable_objects=[helper]):
            result = bpy.ops.object.bake(type='EMIT', use_clear=True, margin=2,
                                         target='IMAGE_TEXTURES')
        if 'FINISHED' not in result:
            raise BakeError("baking '%s' of material '%s' failed" % (sock.name, mat.name))
        tmp = path + ".tmp-%d.exr" % os.getpid()
        img.filepath_raw = tmp
        img.file_format = 'OPEN_EXR'
        img.save()
        os.replace(tmp, path)
    finally:
        tree.nodes.remove(emit)
        tree.nodes.remove(target)
        for f in surface_from:
            tree.links.new(f, output.inputs['Surface'])
        tree.nodes.active = active
        bpy.data.images.remove(img)


def _store_image(img, save_dir):
    if save_dir:
        folder = bpy.path.abspath(save_dir)
        os.makedirs(folder, exist_ok=True)
        path = os.path.join(folder, bpy.path.clean_name(img.name) + ".png")
        img.filepath_raw = path
        img.file_format = 'PNG'
        img.save()
        if save_dir.startswith("//") and bpy.data.filepath:
            img.filepath = bpy.path.relpath(path)
    else:
        img.pack()


class SYNTHPIPE_OT_bake_unsupported(bpy.types.Operator):
    """Bake the inputs of the material that are driven by unsupported nodes into image textures (Cycles) and rewire them"""
    bl_idname = "synthpipe.bake_unsupported"
    bl_label = "Bake Unsupported Inputs"
    bl_options = {'REGISTER', 'UNDO'}

    material: bpy.props.StringProperty(name="Material", description="Material (empty: active)")
    param: bpy.props.StringProperty(name="Parameter",
                                    description="Only this parameter (empty: all bakeable)")
    node: bpy.props.StringProperty(name="Node",
                                   description="Only this unsupported node (empty: all)")
    save_dir: bpy.props.StringProperty(name="Folder", subtype='DIR_PATH',
                                       description="Save the images here (empty: pack them)")

    @classmethod
    def poll(cls, context):
        return True

    def execute(self, context):
        mat = bpy.data.materials.get(self.material) if self.material else \
            getattr(context, "material", None)
        if mat is None:
            self.report({'ERROR'}, "no material")
            return {'CANCELLED'}
        sp = context.scene.synthpipe
        try:
            if material_export(mat).kind == 'GRAPH':
                baked = bake_nodes(mat, [self.node] if self.node else None,
                                   resolution=sp.bake_resolution, samples=sp.bake_samples,
                                   context=context)
                if baked:
                    self.report({'INFO'}, "material '%s': baked %s" % (mat.name,
                                                                       ", ".join(baked)))
                    return {'FINISHED'}
            baked = bake_inputs(mat, [self.param] if self.param else None,
                                resolution=sp.bake_resolution, samples=sp.bake_samples,
                                save_dir=self.save_dir, context=context)
        except Exception as exc:  # report, keep Blender running
            self.report({'ERROR'}, "bake failed: %s" % exc)
            return {'CANCELLED'}
        if not baked:
            self.report({'WARNING'}, "material '%s': nothing to bake" % mat.name)
            return {'CANCELLED'}
        self.report({'INFO'}, "material '%s': baked %s" % (mat.name, ", ".join(
            input_name(p) for p in baked)))
        return {'FINISHED'}


classes = (SYNTHPIPE_OT_bake_unsupported,)

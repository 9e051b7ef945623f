# SPDX-License-Identifier: GPL-3.0-or-later
"""A material's Cycles node tree as a ``<graph>`` (docs/format-graph.md).

``build(mat)`` reads the node tree of a material and
returns a ``Graph``: the nodes the active Material Output reaches, flattened
and in a deterministic order, with their props, unlinked input values,
links, ramps, curves and images, the exposed inputs, what was dropped and the
issues (``GraphIssue``).  ``graph_xml(graph, image_rel)`` writes the element.

Flattening (what Cycles does when it syncs a Blender material):

- node groups: the group's nodes join the graph (nested groups too); a group
  node's output resolves to what its active Group Output receives, a Group
  Input resolves to what the group node's input receives; an unlinked input
  of a group node is its value (a group-level default).  The unlinked float /
  colour inputs of the material's top-level group nodes are exposed inputs:
  they become a Value / RGB node (label "Group 'G': input") whose output is
  exposed under the input's name;
- reroutes are followed, frames ignored;
- muted nodes pass their internal links through (an output without an
  internal link is unlinked, so the input it fed uses its own value), as
  Blender and Cycles do;
- invalid links, muted links and links from or to unavailable sockets are
  ignored, as Cycles ignores them;
- unused nodes are not written.

Node ids ``n0``, ``n1``, ... follow a topological order (a node after the nodes
that feed it), ties broken by the node's path (group node names and the node
name joined by '/', compared byte-wise): the same tree always gives the same
file.

Unsupported nodes (a type outside graph_nodes.NODES, a property value the core
does not know, an own texture mapping, an image sequence...) are issues with
code ``UNSUPPORTED``: ``validate`` reports each by node and material as an
error.  With ``--allow-unsupported`` the exporter writes the graph, which keeps everything else: every link
from an unsupported node is dropped (the input it fed keeps its own unlinked
value, as if the artist had disconnected it) and a ``<dropped node type
reason>`` records the loss.  A surface that loses its only shader becomes an
Emission of strength 0 (black, what Cycles renders for a Material Output with
no surface) with its ``<dropped>``.

Blender versions: the sockets and props written are Blender 3.4's
identifiers.  Names of Blender 4.x (Principled BSDF v2, Sheen BSDF, colour
spaces such as "Linear Rec.709") are translated (``V4_SOCKETS``, ...); only
Blender 3.4 is tested.
"""

import hashlib
import os

import bpy

from . import graph_nodes

NODES = graph_nodes.NODES
PREFIX = "ShaderNode"

# Socket types of Blender (socket.type) -> the table's types
_SOCK_TYPES = {"VALUE": "FLOAT", "INT": "FLOAT", "BOOLEAN": "FLOAT", "VECTOR": "VECTOR",
               "RGBA": "COLOR", "SHADER": "SHADER"}

# Blender 4.x's Principled BSDF v2 semantics (tests set it to check the translation).
BLENDER_4 = bpy.app.version >= (4, 0, 0)

# Blender 4.x input identifiers -> Blender 3.4 identifiers (docs/format-graph.md).
V4_SOCKETS = {
    "BsdfPrincipled": {
        "Specular IOR Level": "Specular", "Transmission Weight": "Transmission",
        "Emission Color": "Emission", "Subsurface Weight": "Subsurface",
        "Subsurface Scale": None, "Coat Weight": "Clearcoat",
        "Coat Roughness": "Clearcoat Roughness", "Coat Normal": "Clearcoat Normal",
        "Sheen Weight": "Sheen", "Specular Tint": "Specular Tint",
        "Coat IOR": None, "Coat Tint": None, "Sheen Roughness": None, "Thin Film Thickness": None,
        "Thin Film IOR": None,
    },
    "BsdfVelvet": {"Roughness": "Sigma"},
}
# 4.x inputs without a 3.4 counterpart and Blender 4's default for them: a different value or a
# link is a warning (the input is ignored).
V4_NEUTRAL = {("BsdfPrincipled", "Coat IOR"): (1.5,),
              ("BsdfPrincipled", "Coat Tint"): (1.0, 1.0, 1.0, 1.0),
              ("BsdfPrincipled", "Sheen Roughness"): (0.5,),
              ("BsdfPrincipled", "Subsurface Scale"): (0.05,),
              ("BsdfPrincipled", "Thin Film Thickness"): (0.0,),
              ("BsdfPrincipled", "Thin Film IOR"): (1.33,)}
# 4.x node types -> 3.4 types (same sockets after V4_SOCKETS)
V4_TYPES = {"BsdfSheen": "BsdfVelvet"}

# Image colour spaces (lowercase Blender / OCIO names) -> the format's colorspace.
COLORSPACES = {
    "srgb": "srgb", "srgb texture": "srgb", "utility - srgb - texture": "srgb",
    "srgb - texture": "srgb",
    "linear": "linear", "linear rec.709": "linear", "linear rec.709 (srgb)": "linear",
    "linear srgb": "linear", "scene_linear": "linear", "utility - linear - srgb": "linear",
    "non-color": "non-color", "raw": "non-color", "utility - raw": "non-color",
    "generic data": "non-color", "data": "non-color",
}


def image_colorspace(image):
    """The format's colour space of an image ('srgb', 'linear', 'non-color') or None."""
    return COLORSPACES.get(image.colorspace_settings.name.strip().lower())


def blender_colorspaces():
    """The colour space names of this Blender's OCIO configuration."""
    items = bpy.types.ColorManagedInputColorspaceSettings.bl_rna.properties["name"].enum_items
    return set(items.keys())


def linear_exr_bytes(image):
    """The image converted by Blender's colour management from its colour space to scene
    linear (what Cycles does when it loads the texture), as a 32-bit float OpenEXR (ZIP)."""
    import tempfile
    scene = bpy.data.scenes.new("synthpipe_convert")
    try:
        scene.view_settings.view_transform = 'Standard'
        scene.view_settings.look = 'None'
        scene.view_settings.exposure = 0.0
        scene.view_settings.gamma = 1.0
        st = scene.render.image_settings
        st.file_format = 'OPEN_EXR'
        st.color_depth = '32'
        st.exr_codec = 'ZIP'
        st.color_mode = 'RGBA'
        fd, path = tempfile.mkstemp(suffix=".exr", prefix="synthpipe-convert-")
        os.close(fd)
        try:
            image.save_render(path, scene=scene)
            with open(path, "rb") as f:
                return f.read()
        finally:
            os.remove(path)
    finally:
        bpy.data.scenes.remove(scene)


def node_type(bnode):
    idname = bnode.bl_idname
    t = idname[len(PREFIX):] if idname.startswith(PREFIX) else idname
    return V4_TYPES.get(t, t)


class GraphIssue:
    """A problem of a node tree: code UNSUPPORTED (an unsupported node: error, or with
    --allow-unsupported a warning and a <dropped>), ERROR (stops the export) or WARNING."""
    __slots__ = ("severity", "code", "message", "node", "node_type", "bakeable", "path", "input")

    def __init__(self, severity, code, message, node=None, node_type=None, bakeable=False,
                 path=None):
        self.severity = severity
        self.code = code
        self.message = message
        self.node = node            # node name (the path for nodes inside groups)
        self.node_type = node_type  # bl_label
        self.bakeable = bakeable
        self.path = path
        self.input = None

    def __repr__(self):
        return "GraphIssue(%s, %s, %r)" % (self.severity, self.code, self.message)


class GNode:
    """A node of the flattened graph."""
    __slots__ = ("key", "type", "bnode", "label", "id", "props", "inputs", "links", "ramp",
                 "curve", "image", "colorspace", "convert", "outputs", "synthetic")

    def __init__(self, key, type_, bnode, label):
        self.key = key
        self.type = type_
        self.bnode = bnode
        self.label = label
        self.id = None
        self.props = []      # (name, value text)
        self.inputs = []     # (identifier, "FLOAT"|"VECTOR"|"COLOR", value tuple)
        self.links = []      # (to identifier, from GNode, from identifier)
        self.ramp = None
        self.curve = None
        self.image = None
        self.colorspace = None
        self.convert = False  # the image is written converted to linear (a colour space the
        #                       renderer does not decode, e.g. Filmic Log)
        self.outputs = []    # (identifier, type, value tuple): Value / RGB constants
        self.synthetic = False


class Expose:
    __slots__ = ("name", "node", "socket", "type", "palette", "min", "max")

    def __init__(self, name, node, socket, type_, palette=False, min_=None, max_=None):
        self.name, self.node, self.socket, self.type = name, node, socket, type_
        self.palette, self.min, self.max = palette, min_, max_


class Graph:
    def __init__(self, material):
        self.material = material
        self.nodes = []          # GNode in file order
        self.surface = None      # (GNode, output identifier)
        self.displacement = None
        self.exposes = []
        self.dropped = []        # (node name, type, reason)
        self.volume_dropped = False   # the Material Output's Volume was linked (not rendered)
        self.issues = []

    @property
    def errors(self):
        return [i for i in self.issues if i.severity == 'ERROR']

    def unsupported(self):
        return [i for i in self.issues if i.code == 'UNSUPPORTED']


class _Const:
    __slots__ = ("value", "type")

    def __init__(self, value, type_):
        self.value, self.type = value, type_


def _tuple(v):
    try:
        return tuple(float(x) for x in v)
    except TypeError:
        return (float(v),)


def convert(value, src, dst):
    """A constant of type src as type dst, as Cycles converts linked sockets."""
    v = tuple(value)
    if src == dst:
        return v
    if src == "FLOAT":
        x = v[0]
        return (x, x, x) if dst == "VECTOR" else (x, x, x, 1.0)
    if src == "COLOR":
        if dst == "FLOAT":
            return (0.2126 * v[0] + 0.7152 * v[1] + 0.0722 * v[2],)
        return v[:3]
    if src == "VECTOR":
        if dst == "FLOAT":
            return ((v[0] + v[1] + v[2]) / 3.0,)
        return v[:3] + (1.0,)
    return v


def _stype(sock):
    return _SOCK_TYPES.get(sock.type)


def _identity_texture_mapping(tm):
    try:
        return (all(abs(x) < 1e-7 for x in tm.translation)
                and all(abs(x) < 1e-7 for x in tm.rotation)
                and all(abs(x - 1.0) < 1e-7 for x in tm.scale)
                and (tm.mapping_x, tm.mapping_y, tm.mapping_z) == ('X', 'Y', 'Z')
                and not tm.use_min and not tm.use_max)
    except AttributeError:
        return True


def _group_output(tree):
    outs = [n for n in tree.nodes if n.type == 'GROUP_OUTPUT']
    for n in outs:
        if n.is_active_output:
            return n
    return outs[0] if outs else None


def active_output(tree):
    outs = [n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL' and n.target in ('ALL', 'CYCLES')]
    for n in outs:
        if n.is_active_output:
            return n
    return outs[0] if outs else None


def _group_interface_range(group_node, identifier):
    """(min, max) of a group input in the group's interface, or (None, None)."""
    tree = group_node.node_tree
    item = None
    try:
        if hasattr(tree, "interface"):   # Blender 4.x
            for it in tree.interface.items_tree:
                if getattr(it, "in_out", None) == 'INPUT' and it.identifier == identifier:
                    item = it
                    break
        else:
            for it in tree.inputs:
                if it.identifier == identifier:
                    item = it
                    break
    except (AttributeError, TypeError):
        item = None
    lo, hi = getattr(item, "min_value", None), getattr(item, "max_value", None)
    if lo is None or hi is None or not (abs(lo) < 1e30 and abs(hi) < 1e30):
        return None, None
    return float(lo), float(hi)


def _token(text):
    from .properties import slug
    return slug(text, "input")


class _Builder:
    def __init__(self, mat, exposed_nodes):
        self.mat = mat
        self.graph = Graph(mat)
        self.gnodes = {}          # key -> GNode (None: unsupported, dropped)
        self.exposed_nodes = exposed_nodes   # top-level node name -> (name, min, max)
        self.group_exposes = {}   # key -> (GNode, name, type, min, max)

    # ----------------------------------------------------------- resolution

    def resolve_in(self, ctx, sock, depth=0):
        """What feeds an input socket: (GNode, output identifier), a _Const, or None."""
        if depth > 256:
            return None
        for link in sock.links:
            if not link.is_valid or link.is_muted or not link.from_socket.enabled \
                    or not link.to_socket.enabled:
                continue
            src = self.resolve_out(ctx, link.from_node, link.from_socket, depth + 1)
            if src is not None:
                st = _stype(link.from_socket)
                dt = _stype(sock)
                if (st == "SHADER") != (dt == "SHADER"):
                    self.issue('WARNING', 'WARNING', "the link from '%s' to '%s' joins a shader "
                               "and a value socket: Cycles ignores it"
                               % (link.from_node.name, link.to_node.name))
                    return self.const_of(sock)
            return src if src is not None else self.const_of(sock)
        return self.const_of(sock)

    @staticmethod
    def const_of(sock):
        t = _stype(sock)
        if t is None or t == "SHADER" or not hasattr(sock, "default_value"):
            return None
        return _Const(_tuple(sock.default_value), t)

    def resolve_out(self, ctx, node, sock, depth=0):
        if depth > 256:
            return None
        if node.type == 'REROUTE':
            return self.resolve_in(ctx, node.inputs[0], depth + 1)
        if node.type == 'FRAME':
            return None
        if node.mute:
            for il in node.internal_links:
                if il.to_socket == sock:
                    return self.resolve_in(ctx, il.from_socket, depth + 1)
            return None
        if node.type == 'GROUP':
            tree = node.node_tree
            if tree is None:
                return None
            gout = _group_output(tree)
            if gout is None:
                return None
            inner = next((s for s in gout.inputs if s.identifier == sock.identifier), None)
            if inner is None:
                return None
            return self.resolve_in(ctx + (node,), inner, depth + 1)
        if node.type == 'GROUP_INPUT':
            if not ctx:
                return None
            gnode = ctx[-1]
            outer = next((s for s in gnode.inputs if s.identifier == sock.identifier), None)
            if outer is None:
                return None
            if len(ctx) == 1 and not any(l.is_valid and not l.is_muted for l in outer.links):
                ex = self.group_input_node(gnode, outer)
                if ex is not None:
                    return ex
            return self.resolve_in(ctx[:-1], outer, depth + 1)
        if node.type in ('GROUP_OUTPUT', 'OUTPUT_MATERIAL'):
            return None
        g = self.gnode(ctx, node, depth)
        if g is None:
            return None
        return (g, self.out_identifier(g, sock))

    def out_identifier(self, g, sock):
        return sock.identifier

    # ----------------------------------------------------------- nodes

    def issue(self, severity, code, message, node=None, path=None, bakeable=False):
        self.graph.issues.append(GraphIssue(
            severity, code, message, node=path or (node.name if node is not None else None),
            node_type=node.bl_label if node is not None else None, bakeable=bakeable,
            path=path))

    def drop(self, path, bnode, type_, reason, bakeable=False):
        self.issue('ERROR', 'UNSUPPORTED',
                   "node '%s' (%s) %s" % (path, bnode.bl_label, reason), bnode, path,
                   bakeable=bakeable)
        self.graph.dropped.append((path, type_, reason))

    def group_input_node(self, gnode, outer):
        t = _stype(outer)
        if t not in ("FLOAT", "COLOR"):
            return None
        key = "%s/@%s" % (gnode.name, outer.identifier)
        hit = self.group_exposes.get(key)
        if hit is not None:
            return (hit[0], hit[0].outputs[0][0])
        typ = "Value" if t == "FLOAT" else "RGB"
        g = GNode(key, typ, None, "Group '%s': %s" % (gnode.name, outer.name))
        g.synthetic = True
        sock = "Value" if t == "FLOAT" else "Color"
        val = _tuple(outer.default_value)
        g.outputs.append((sock, t, val if t == "FLOAT" else (val + (1.0,))[:4]))
        lo, hi = _group_interface_range(gnode, outer.identifier) if t == "FLOAT" else (None, None)
        self.group_exposes[key] = (g, outer.name, t, lo, hi)
        self.gnodes[key] = g
        return (g, sock)

    def gnode(self, ctx, node, depth):
        path = "/".join([c.name for c in ctx] + [node.name])
        if path in self.gnodes:
            return self.gnodes[path]
        self.gnodes[path] = None   # a cycle through groups ends here
        typ = node_type(node)
        spec = NODES.get(typ)
        linked_outputs = [s for s in node.outputs if s.enabled]
        bakeable = not ctx and all(_stype(s) != "SHADER" for s in linked_outputs)
        if spec is None:
            reason = "is not supported by the renderer"
            if typ.startswith("Volume") or typ in ("VolumePrincipled", "VolumeInfo"):
                reason = "is a volume shader: volumes are not rendered"
            self.drop(path, node, typ, reason, bakeable)
            return None
        reason = self.check_node(node, typ, spec)
        if reason:
            self.drop(path, node, typ, reason, bakeable)
            return None
        g = GNode(path, typ, node, path)
        self.fill(ctx, g, node, spec, depth)
        self.gnodes[path] = g
        return g

    def check_node(self, node, typ, spec):
        """Why a node of a supported type cannot be written, or None."""
        for pname, (kind, items, _) in spec["props"].items():
            if kind == "enum" and hasattr(node, pname):
                v = getattr(node, pname)
                if v not in items:
                    return "has %s '%s', which the renderer does not know" % (pname, v)
        tm = getattr(node, "texture_mapping", None)
        if tm is not None and not _identity_texture_mapping(tm):
            return "has its own texture mapping (sidebar > Item); use a Mapping node instead"
        if typ == "TexCoord" and node.object is not None and node.outputs["Object"].is_linked:
            return "takes its Object coordinates from object '%s'; only the object's own " \
                   "coordinates are supported" % node.object.name
        if typ == "TexImage":
            img = node.image
            if img is not None and (img.source not in ('FILE', 'GENERATED')
                                    or "<UDIM>" in img.filepath):
                return "uses a %s image; only still images are supported" % img.source.lower()
        # what the renderer refuses when it compiles a graph (native/src/render/shader/
        # compile.c, docs/format-graph.md#validation)
        if getattr(node, "distribution", None) == 'ASHIKHMIN_SHIRLEY':
            return "uses the Ashikhmin-Shirley distribution, which the renderer does not have"
        if typ == "Attribute" and (node.attribute_type != 'GEOMETRY' or node.attribute_name
                                   not in ("", "UVMap", "uv")):
            return "reads the %s attribute '%s': the exported meshes carry one UV map (name " \
                   "it UVMap) and no other attributes" % (node.attribute_type.lower(),
                                                          node.attribute_name)
        if typ == "TexImage":
            if node.projection != 'FLAT':
                return "uses %s projection; the renderer supports flat (UV) projection only" \
                    % node.projection.lower()
            if node.extension != 'REPEAT':
                return "uses extension %s; the renderer repeats images" % node.extension.title()
            if node.interpolation == 'Closest':
                return "uses Closest interpolation; the renderer filters images linearly"
        return None

    def fill(self, ctx, g, node, spec, depth):
        typ = g.type
        for pname, (kind, items, default) in sorted(spec["props"].items()):
            if not hasattr(node, pname):
                g.props.append((pname, default))
                continue
            v = getattr(node, pname)
            if kind == "bool":
                text = "1" if v else "0"
            elif kind == "int":
                text = str(int(v))
            elif kind == "float":
                text = _num(v)
            else:
                text = str(v)
            g.props.append((pname, text))
        table_in = {s[0]: s for s in spec["inputs"]}
        names = V4_SOCKETS.get(typ, {})
        for sock in node.inputs:
            if not sock.enabled:
                continue
            ident = sock.identifier
            if ident not in table_in:
                mapped = names.get(ident, ident)
                if mapped is None or mapped not in table_in:
                    self.v4_ignored(g, typ, sock)
                    continue
                ident = mapped
            t = table_in[ident][2]
            src = self.resolve_in(ctx, sock, depth + 1)
            if isinstance(src, _Const):
                if sock.hide_value:
                    # no value in Blender: the implicit default (coordinates, normal), also when
                    # a constant arrives through a group input or a muted node (Cycles keeps
                    # the socket's default link then: ShaderGraph::remove_proxy_nodes)
                    continue
                g.inputs.append((ident, t, convert(src.value, src.type, t)))
            elif src is not None:
                g.links.append((ident, src[0], src[1]))
        if typ == "Value":
            g.outputs.append(("Value", "FLOAT", _tuple(node.outputs[0].default_value)))
        elif typ == "RGB":
            g.outputs.append(("Color", "COLOR", _tuple(node.outputs[0].default_value)))
        elif typ == "ValToRGB":
            r = node.color_ramp
            g.ramp = (r.interpolation, r.color_mode, r.hue_interpolation,
                      [(float(e.position), _tuple(e.color)) for e in r.elements])
        elif typ in ("RGBCurve", "VectorCurve", "FloatCurve"):
            g.curve = _curve(node.mapping, typ)
        elif typ == "TexImage":
            self.image(g, node)
        if typ == "BsdfPrincipled" and BLENDER_4:
            self.principled_v4(g, node)

    def v4_ignored(self, g, typ, sock):
        neutral = V4_NEUTRAL.get((typ, sock.identifier), "absent")
        if neutral == "absent":
            if sock.is_linked or _stype(sock) == "SHADER":
                self.issue('WARNING', 'WARNING', "input '%s' of node '%s' has no Blender 3.4 "
                           "counterpart and is ignored" % (sock.name, g.key), g.bnode, g.key)
            return
        if sock.is_linked or (hasattr(sock, "default_value") and any(
                abs(a - b) > 1e-6 for a, b in zip(_tuple(sock.default_value), neutral))):
            self.issue('WARNING', 'WARNING', "input '%s' of node '%s' (Blender 4.x) has no "
                       "3.4 counterpart and is ignored" % (sock.name, g.key), g.bnode, g.key)

    def principled_v4(self, g, node):
        """Blender 4.x Principled v2 values to 3.4 meanings (untested: docs/format-graph.md)."""
        vals = dict((i, (t, v)) for i, t, v in g.inputs)
        if "Specular" in vals and "IOR" in vals:
            level = vals["Specular"][1][0]
            ior = vals["IOR"][1][0]
            f0 = ((ior - 1.0) / (ior + 1.0)) ** 2 * 2.0 * level
            spec = min(1.0, max(0.0, f0 / 0.08))
            g.inputs = [(i, t, (spec,) if i == "Specular" else v) for i, t, v in g.inputs]
            self.issue('WARNING', 'WARNING', "node '%s': Blender 4.x Specular IOR Level %g "
                       "written as the 3.4 Specular %g" % (g.key, level, spec), g.bnode, g.key)
        elif any(l[0] == "Specular" for l in g.links):
            self.issue('WARNING', 'WARNING', "node '%s': a linked Blender 4.x Specular IOR Level "
                       "is written as the 3.4 Specular (their scales differ)" % g.key,
                       g.bnode, g.key)

    def image(self, g, node):
        img = node.image
        if img is None:
            self.issue('ERROR', 'ERROR', "Image Texture node '%s' has no image" % g.key,
                       node, g.key)
            return
        if img.packed_file is None:
            if img.source == 'GENERATED':
                self.issue('ERROR', 'ERROR', "image '%s' of node '%s' is neither saved nor "
                           "packed: save it or pack it into the .blend" % (img.name, g.key),
                           node, g.key)
                return
            from .nodes import image_path
            path = image_path(img)
            if not os.path.isfile(path):
                self.issue('ERROR', 'ERROR', "the file '%s' of image '%s' (node '%s') does not "
                           "exist" % (path, img.name, g.key), node, g.key)
                return
        cs = image_colorspace(img)
        name = img.colorspace_settings.name
        if cs is None and name in blender_colorspaces():
            # Filmic Log, Filmic sRGB, XYZ, ACES...: converted to linear by Blender
            g.convert = True
            cs = "linear"
            self.issue('WARNING', 'WARNING', "image '%s' (node '%s', colour space '%s') is "
                       "exported converted to linear (an OpenEXR)" % (img.name, g.key, name),
                       node, g.key)
        if cs is None:
            self.issue('ERROR', 'ERROR', "image '%s' (node '%s') has the colour space '%s', "
                       "which this Blender does not know; use sRGB, Linear (Rec.709) or "
                       "Non-Color" % (img.name, g.key, name), node, g.key)
            return
        g.image = img
        g.colorspace = cs

    # ----------------------------------------------------------- the whole tree

    def run(self):
        mat = self.mat
        tree = mat.node_tree
        out = active_output(tree)
        G = self.graph
        if out is None:
            self.issue('ERROR', 'ERROR', "the node tree has no Material Output node")
            return G
        surf_sock = out.inputs['Surface']
        if not any(l.is_valid and not l.is_muted for l in surf_sock.links):
            self.issue('ERROR', 'ERROR', "nothing is connected to the Surface of the Material "
                       "Output '%s'" % out.name)
            return G
        surf = self.resolve_in((), surf_sock)
        if isinstance(surf, tuple):
            G.surface = surf
        disp_sock = out.inputs.get('Displacement')
        if disp_sock is not None:
            d = self.resolve_in((), disp_sock)
            if isinstance(d, tuple):
                G.displacement = d
                method = getattr(getattr(mat, "cycles", None), "displacement_method", 'BUMP')
                if method != 'BUMP':
                    self.issue('WARNING', 'WARNING', "displacement method %s: the displacement "
                               "is rendered as bump" % method.title())
        vol = out.inputs.get('Volume')
        if vol is not None and any(l.is_valid and not l.is_muted for l in vol.links):
            src = vol.links[0].from_node
            G.volume_dropped = True
            self.issue('WARNING', 'DROPPED', "the Volume of the Material Output (node '%s') is "
                       "dropped: volumes are not rendered" % src.name)
        if G.surface is None:
            # everything that reached the surface was unsupported
            g = GNode("@surface", "Emission", None, "nothing (the surface was dropped)")
            g.synthetic = True
            g.inputs = [("Color", "COLOR", (0.0, 0.0, 0.0, 1.0)), ("Strength", "FLOAT", (0.0,))]
            self.gnodes["@surface"] = g
            G.surface = (g, "Emission")
        self.order()
        self.exposes()
        return G

    def order(self):
        G = self.graph
        live = {}
        stack = [G.surface[0]] + ([G.displacement[0]] if G.displacement else [])
        while stack:
            g = stack.pop()
            if g.key in live:
                continue
            live[g.key] = g
            for _, src, _ in g.links:
                stack.append(src)
        deps = {k: {src.key for _, src, _ in g.links} for k, g in live.items()}
        users = {k: set() for k in live}
        for k, ds in deps.items():
            for d in ds:
                users[d].add(k)
        ready = sorted((k for k, ds in deps.items() if not ds), key=lambda k: k.encode())
        done = []
        import bisect
        while ready:
            k = ready.pop(0)
            done.append(k)
            for u in sorted(users[k], key=lambda x: x.encode()):
                deps[u].discard(k)
                if not deps[u]:
                    keys = [r.encode() for r in ready]
                    ready.insert(bisect.bisect(keys, u.encode()), u)
        for i, k in enumerate(done):
            live[k].id = "n%d" % i
            G.nodes.append(live[k])

    def exposes(self):
        G = self.graph
        used = set()
        out = []
        mp = getattr(self.mat, "synthpipe", None)
        palette = mp.palette_input.strip() if mp is not None and hasattr(mp, "palette_input") \
            else ""
        ids = {g.key: g for g in G.nodes}

        def unique(base, prefix):
            name = base
            if name in used:
                name = "%s.%s" % (prefix, base)
            n = 2
            while name in used:
                name = "%s.%s_%d" % (prefix, base, n)
                n += 1
            used.add(name)
            return name

        for key in sorted(self.group_exposes, key=lambda k: k.encode()):
            g, label, t, lo, hi = self.group_exposes[key]
            if key not in ids:
                continue
            name = unique(_token(label), _token(key.split("/@")[0]))
            out.append(Expose(name, g, g.outputs[0][0], "float" if t == "FLOAT" else "color",
                              min_=lo, max_=hi))
        for node_name in sorted(self.exposed_nodes, key=lambda k: k.encode()):
            g = ids.get(node_name)
            want, lo, hi = self.exposed_nodes[node_name]
            bnode = self.mat.node_tree.nodes.get(node_name)
            if bnode is None:
                self.issue('ERROR', 'ERROR', "the exposed input '%s' names node '%s', which is "
                           "not in the node tree" % (want or node_name, node_name))
                continue
            if bnode.type not in ('VALUE', 'RGB'):
                self.issue('ERROR', 'ERROR', "the exposed input '%s': node '%s' is a %s; only "
                           "Value and RGB nodes can be exposed" % (want or node_name, node_name,
                                                                   bnode.bl_label), bnode)
                continue
            if g is None:
                self.issue('WARNING', 'WARNING', "the exposed input '%s': node '%s' does not "
                           "reach the Material Output and is not exported"
                           % (want or node_name, node_name), bnode)
                continue
            name = unique(_token(want or node_name), "node")
            out.append(Expose(name, g, g.outputs[0][0],
                              "float" if g.type == "Value" else "color", min_=lo, max_=hi))
        if palette:
            hit = [e for e in out if e.name == palette]
            if not hit:
                self.issue('ERROR', 'ERROR', "the palette input '%s' is not an exposed input of "
                           "the material (exposed: %s)" % (palette, ", ".join(
                               e.name for e in out) or "none"))
            elif hit[0].type != "color":
                self.issue('ERROR', 'ERROR', "the palette input '%s' is not a colour" % palette)
            else:
                hit[0].palette = True
        G.exposes = out


def _curve(mapping, typ):
    """A curve node's mapping as Cycles 3.4 renders it: (min_x, max_x, extend, table), the
    table 256 x 3 values sampled at t_i = min_x + i / 255 (max_x - min_x) with
    CurveMapping.evaluate like Cycles' sync (RGB Curves: curve R, G, B of the combined curve
    C of t; Vector Curves: X, Y, Z of t; Float Curve: its curve, repeated in the 3 channels),
    min_x / max_x the first and last point over the curves (docs/format-graph.md, <curve>)."""
    n = {"RGBCurve": 4, "VectorCurve": 3, "FloatCurve": 1}[typ]
    mapping.initialize()
    curves = [mapping.curves[i] for i in range(n)]
    min_x = min(float(c.points[0].location[0]) for c in curves)
    max_x = max(float(c.points[-1].location[0]) for c in curves)
    size = 256
    rng = max_x - min_x
    table = []
    for i in range(size):
        t = min_x + i / (size - 1) * rng
        if typ == "RGBCurve":
            ci = mapping.evaluate(curves[3], t)
            table.extend(mapping.evaluate(curves[c], ci) for c in range(3))
        elif typ == "VectorCurve":
            table.extend(mapping.evaluate(curves[c], t) for c in range(3))
        else:
            v = mapping.evaluate(curves[0], t)
            table.extend((v, v, v))
    return (min_x, max_x, mapping.extend, table)


def _exposed_nodes(mat):
    p = getattr(mat, "synthpipe", None)
    out = {}
    if p is None or not hasattr(p, "exposed"):
        return out
    for it in p.exposed:
        if it.node:
            out[it.node] = (it.name.strip(), it.min if it.use_range else None,
                            it.max if it.use_range else None)
    return out


def build(mat):
    """The Graph of a material's node tree (see the module docstring).  Unsupported nodes
    are left out (their links dropped) and listed in ``dropped`` and as UNSUPPORTED issues:
    the caller decides whether such a graph may be written."""
    b = _Builder(mat, _exposed_nodes(mat))
    if not mat.use_nodes or mat.node_tree is None:
        b.issue('ERROR', 'ERROR', "the material does not use nodes")
        return b.graph
    return b.run()


# --------------------------------------------------------------------------- XML

def _num(x):
    from .xmlout import num
    return num(x)


def _nums(v):
    return " ".join(_num(x) for x in v)


def _q(s):
    from xml.sax.saxutils import quoteattr
    return quoteattr(str(s))


def graph_xml(graph, image_rel, indent="  "):
    """The lines of a <graph> element (and its <expose>/<dropped> siblings). ``image_rel``:
    image -> its path in the database."""
    i1, i2, i3 = indent, indent * 2, indent * 3
    L = [i1 + '<graph format="1">\n']
    for g in graph.nodes:
        head = '%s<node id=%s type=%s label=%s' % (i2, _q(g.id), _q(g.type), _q(g.label))
        body = []
        for name, value in g.props:
            body.append('%s<prop name=%s value=%s/>\n' % (i3, _q(name), _q(value)))
        for ident, t, v in g.inputs:
            body.append('%s<input name=%s value=%s/>\n' % (i3, _q(ident), _q(_nums(v))))
        for ident, t, v in g.outputs:
            body.append('%s<output name=%s value=%s/>\n' % (i3, _q(ident), _q(_nums(v))))
        if g.ramp is not None:
            interp, mode, hue, stops = g.ramp
            body.append('%s<ramp interpolation=%s color_mode=%s hue_interpolation=%s>\n'
                        % (i3, _q(interp), _q(mode), _q(hue)))
            for pos, col in stops:
                body.append('%s%s<stop position=%s color=%s/>\n' % (i3, indent, _q(_num(pos)),
                                                                     _q(_nums(col))))
            body.append('%s</ramp>\n' % i3)
        if g.curve is not None:
            min_x, max_x, extend, table = g.curve
            body.append('%s<curve min_x=%s max_x=%s extend=%s values=%s/>\n'
                        % (i3, _q(_num(min_x)), _q(_num(max_x)), _q(extend), _q(_nums(table))))
        if g.image is not None:
            body.append('%s<image file=%s colorspace=%s/>\n'
                        % (i3, _q(image_rel(g.image, g.convert)), _q(g.colorspace)))
        if body:
            L.append(head + ">\n")
            L.extend(body)
            L.append(i2 + "</node>\n")
        else:
            L.append(head + "/>\n")
    links = []
    for g in graph.nodes:
        for ident, src, sident in g.links:
            links.append('%s<link from=%s to=%s/>\n' % (i2, _q("%s.%s" % (src.id, sident)),
                                                       _q("%s.%s" % (g.id, ident))))
    L.extend(links)
    a = [("surface", "%s.%s" % (graph.surface[0].id, graph.surface[1]))]
    if graph.displacement is not None:
        a.append(("displacement", "%s.%s" % (graph.displacement[0].id, graph.displacement[1])))
    if graph.volume_dropped:
        a.append(("volume", "1"))
    L.append("%s<output%s/>\n" % (i2, "".join(" %s=%s" % (k, _q(v)) for k, v in a)))
    for e in graph.exposes:
        a = [("name", e.name), ("node", e.node.id), ("socket", e.socket), ("type", e.type)]
        if e.palette:
            a.append(("palette", "1"))
        if e.min is not None and e.max is not None:
            a += [("min", _num(e.min)), ("max", _num(e.max))]
        L.append("%s<expose%s/>\n" % (i2, "".join(" %s=%s" % (k, _q(v)) for k, v in a)))
    for node, typ, reason in graph.dropped:
        L.append("%s<dropped node=%s type=%s reason=%s/>\n" % (i2, _q(node), _q(typ), _q(reason)))
    L.append(i1 + "</graph>\n")
    return L


# --------------------------------------------------------------------------- signature

def signature(graph, extra=()):
    """A hex digest of a graph's content (images by their bytes): the bake cache key."""
    h = hashlib.sha256()

    def image_rel(img, convert=False):
        tag = img.colorspace_settings.name if convert else ""
        if img.packed_file is not None:
            return hashlib.sha256(bytes(img.packed_file.data)).hexdigest() + tag
        from .nodes import image_path
        with open(image_path(img), "rb") as f:
            return hashlib.sha256(f.read()).hexdigest() + tag
    if graph.surface is not None:
        for line in graph_xml(graph, image_rel):
            h.update(line.encode("utf-8"))
    for e in extra:
        h.update(repr(e).encode("utf-8"))
    return h.hexdigest()

# SPDX-License-Identifier: GPL-3.0-or-later
"""graph_to_blender.py - build a database material's shader graph (docs/format-graph.md) as a
Blender 3.4 node material, for Cycles.

    from graph_to_blender import build_graph_material
    mat = build_graph_material("name", graph_element, db_dir, sets={"wear": "0.4"})

The inverse of the add-on's export (addon/graph.py): one Blender node per <node> (type
``ShaderNode`` + type, props set before inputs so that the sockets of the node's mode exist),
<input> values on the input sockets of that identifier, <output> values on Value / RGB outputs,
<ramp> stops on the ColorRamp, <curve> tables as curve mappings that reproduce them exactly
(256 points with vector handles at Cycles' sample positions, so that Cycles samples the same
table again), <image> files loaded with their colour space (srgb -> sRGB, linear -> Linear,
non-color -> Non-Color), <link>s between the sockets of those identifiers and <output> on the
Material Output (Surface, Displacement).  ``sets``: exposed input name -> value text (a scene
slot's <graph><set input value/></graph>), applied to the exposed socket.

Used by tests/blender/test_graph.py (the export round trip: the original and the rebuilt
material render the same in Cycles, so Blender's own defaults are kept: the image alpha mode,
float images in their colour space); scene_to_blender.py has its own builder following the
renderer's conventions (docs/cycles-agreement.md) and takes curve_mapping() from here.
"""

import os

import bpy

COLORSPACES = {"srgb": "sRGB", "linear": "Linear", "non-color": "Non-Color"}


class GraphError(Exception):
    pass


def _floats(text, what):
    try:
        return [float(x) for x in text.split()]
    except (AttributeError, ValueError):
        raise GraphError("%s: %r is not a list of numbers" % (what, text))


def _socket(coll, ident, what):
    for s in coll:
        if s.identifier == ident:
            return s
    raise GraphError("%s: no socket '%s'" % (what, ident))


def _set_value(sock, vals, what):
    cur = sock.default_value
    try:
        n = len(cur)
    except TypeError:
        sock.default_value = vals[0]
        return
    v = list(vals[:n]) + list(cur[len(vals):n])
    sock.default_value = v


def _prop(node, name, text, what):
    if not hasattr(node, name):
        raise GraphError("%s: no property '%s'" % (what, name))
    cur = getattr(node, name)
    if isinstance(cur, bool):
        setattr(node, name, text == "1")
    elif isinstance(cur, int):
        setattr(node, name, int(text))
    elif isinstance(cur, float):
        setattr(node, name, float(text))
    else:
        setattr(node, name, text)


def curve_mapping(node, el, what):
    """Give a curve node the mapping that reproduces a <curve> table: 256 points with vector
    handles at Cycles' sample positions (Cycles samples the same table again)."""
    mn, mx = float(el.get("min_x")), float(el.get("max_x"))
    vals = _floats(el.get("values"), what + " <curve values>")
    if len(vals) != 768:
        raise GraphError("%s: <curve values> has %d numbers, not 768" % (what, len(vals)))
    m = node.mapping
    m.use_clip = False
    m.extend = el.get("extend", "EXTRAPOLATED")
    chans = {"ShaderNodeRGBCurve": (0, 1, 2), "ShaderNodeVectorCurve": (0, 1, 2),
             "ShaderNodeFloatCurve": (0,)}[node.bl_idname]
    for c in chans:
        cm = m.curves[c]
        while len(cm.points) > 2:
            cm.points.remove(cm.points[1])
        ts = [mn + i / 255.0 * (mx - mn) for i in range(256)]
        cm.points[0].location = (ts[0], vals[c])
        cm.points[1].location = (ts[-1], vals[3 * 255 + c])
        for i in range(1, 255):
            cm.points.new(ts[i], vals[3 * i + c])
        for p in cm.points:
            p.handle_type = 'VECTOR'
    if node.bl_idname == "ShaderNodeRGBCurve":   # the combined curve: identity over the range
        cm = m.curves[3]
        cm.points[0].location = (mn, mn)
        cm.points[1].location = (mx, mx)
        for p in cm.points:
            p.handle_type = 'VECTOR'
    m.update()


def build_graph_material(name, graph_el, db, sets=None, images=None):
    """A new material from a <graph> element (the database folder ``db`` for images)."""
    sets = sets or {}
    images = {} if images is None else images
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    made = {}
    for i, el in enumerate(graph_el.findall("node")):
        nid, typ = el.get("id"), el.get("type")
        what = "material %r node %r (%s)" % (name, nid, typ)
        try:
            node = nt.nodes.new("ShaderNode" + typ)
        except RuntimeError:
            raise GraphError("%s: Blender has no node ShaderNode%s" % (what, typ))
        node.name = nid
        node.label = el.get("label", "")[:60]
        node.location = (-300 * (i % 8), -250 * (i // 8))
        for p in el.findall("prop"):
            _prop(node, p.get("name"), p.get("value"), what)
        for inp in el.findall("input"):
            _set_value(_socket(node.inputs, inp.get("name"), what),
                       _floats(inp.get("value"), what), what)
        for o in el.findall("output"):
            _set_value(_socket(node.outputs, o.get("name"), what),
                       _floats(o.get("value"), what), what)
        r = el.find("ramp")
        if r is not None:
            cr = node.color_ramp
            cr.interpolation = r.get("interpolation", "LINEAR")
            cr.color_mode = r.get("color_mode", "RGB")
            cr.hue_interpolation = r.get("hue_interpolation", "NEAR")
            stops = r.findall("stop")
            while len(cr.elements) > 1:
                cr.elements.remove(cr.elements[-1])
            for k, s in enumerate(stops):
                e = cr.elements[0] if k == 0 else cr.elements.new(float(s.get("position")))
                e.position = float(s.get("position"))
                e.color = _floats(s.get("color"), what)[:4]
        c = el.find("curve")
        if c is not None:
            curve_mapping(node, c, what)
        im = el.find("image")
        if im is not None:
            path = os.path.normpath(os.path.join(db, im.get("file")))
            key = (path, im.get("colorspace"))
            if key not in images:
                try:
                    img = bpy.data.images.load(os.path.abspath(path), check_existing=False)
                except RuntimeError as exc:
                    raise GraphError("%s: cannot load %s: %s" % (what, path, exc))
                img.colorspace_settings.name = COLORSPACES[im.get("colorspace", "srgb")]
                images[key] = img
            node.image = images[key]
        made[nid] = node

    def ref(text, side, what):
        nid, _, sock = (text or "").partition(".")
        if nid not in made:
            raise GraphError("%s: no node '%s'" % (what, nid))
        return _socket(made[nid].outputs if side == "out" else made[nid].inputs, sock, what)

    for ln in graph_el.findall("link"):
        what = "material %r link %s -> %s" % (name, ln.get("from"), ln.get("to"))
        nt.links.new(ref(ln.get("from"), "out", what), ref(ln.get("to"), "in", what))
    o = graph_el.find("output")
    nt.links.new(ref(o.get("surface"), "out", "output"), out.inputs["Surface"])
    if o.get("displacement"):
        nt.links.new(ref(o.get("displacement"), "out", "output"), out.inputs["Displacement"])
    for e in graph_el.findall("expose"):
        if e.get("name") not in sets:
            continue
        node = made[e.get("node")]
        sock = next((s for s in node.inputs if s.identifier == e.get("socket")), None)
        if sock is None:
            sock = _socket(node.outputs, e.get("socket"), "expose %r" % e.get("name"))
        _set_value(sock, _floats(sets[e.get("name")], "set %r" % e.get("name")), "set")
    return mat

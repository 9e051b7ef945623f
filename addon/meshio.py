# SPDX-License-Identifier: GPL-3.0-or-later
"""Blender meshes to synthpipe .spm files (docs/format-mesh.md), with numpy only.

``mesh_arrays(obj, depsgraph, slot_count)`` evaluates the object (modifiers
applied), triangulates it (``loop_triangles``) and builds one vertex per
distinct (Blender vertex, corner normal, corner UV) over the triangles'
corners: vertices are split exactly where the normals (hard edges, flat
faces, custom normals) or the UVs (seams) differ, and shared everywhere else.
Vertices are numbered in the order of their first use by the triangles.
Geometry is in object space; the triangle's slot is its ``material_index``
(clamped to the object's slots, as Blender does).  No per-vertex Python loop:
every step is a numpy array operation on data read with ``foreach_get``.

Corner normals: Blender's split normals where they mean something of their
own (auto smooth / sharp edges, custom normals); otherwise (plain flat and
smooth faces) they are computed here in numpy, face normals on flat faces and
angle-weighted vertex normals on smooth ones, as Blender weights them.
Blender 3.x sums its vertex normals in threads in no fixed order, so its
normals of one mesh can differ in the last bit between two evaluations; the
numpy sum has a fixed order, and an unchanged mesh exports the same bytes
(the incremental export then leaves its file alone).  Duplicate vertices are
found with one ``np.lexsort`` over the per-corner key columns.

``spm_bytes(...)`` lays the arrays out exactly as in the format;
``parse_spm_header(data)`` reads a header back (tests, tools).
"""

import struct

import bpy
import numpy as np

MAGIC = b"SPMESH1\0"
FLAG_NORMALS = 0x1
FLAG_UVS = 0x2
FLAG_COLORS = 0x4


class MeshError(ValueError):
    pass


def _render_uv_layer(mesh):
    layers = mesh.uv_layers
    if len(layers) == 0:
        return None
    for layer in layers:
        if layer.active_render:
            return layer
    return layers.active or layers[0]


def _blender_corner_normals(mesh, n_loops):
    out = np.empty(n_loops * 3, dtype=np.float32)
    if bpy.app.version >= (4, 1, 0):
        mesh.corner_normals.foreach_get("vector", out)
    else:
        mesh.calc_normals_split()
        mesh.loops.foreach_get("normal", out)
    return out.reshape(-1, 3)


def _plain_normals(mesh):
    """True when the corner normals are just the face normals (flat faces) and the vertex
    normals (smooth faces): no custom normals, no auto smooth / sharp edges."""
    if mesh.has_custom_normals:
        return False
    if bpy.app.version >= (4, 1, 0):
        return mesh.normals_domain in ('POINT', 'FACE')
    return not mesh.use_auto_smooth


def _numpy_corner_normals(mesh, co, loop_vert):
    """The corner normals of a mesh without custom normals or auto smooth, in numpy:
    face normal on flat faces, the angle-weighted vertex normal on smooth faces (Blender's
    weighting).  Blender 3.x sums its vertex normals in threads, in no fixed order, so two
    exports of one mesh could differ in the last bit; this sum has a fixed order."""
    npoly = len(mesh.polygons)
    nl = len(loop_vert)
    start = np.empty(npoly, dtype=np.int32)
    total = np.empty(npoly, dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", start)
    mesh.polygons.foreach_get("loop_total", total)
    pn = np.empty(npoly * 3, dtype=np.float32)
    mesh.polygons.foreach_get("normal", pn)
    pn = pn.reshape(-1, 3)
    smooth = np.empty(npoly, dtype=bool)
    mesh.polygons.foreach_get("use_smooth", smooth)
    nv = len(co)
    p = co[loop_vert]
    k = int(total[0]) if npoly else 0
    if npoly and k >= 3 and np.all(total == k) and \
            np.array_equal(start, np.arange(0, npoly * k, k, dtype=np.int32)):
        # every face has k corners, stored in order (all quads, all triangles): the
        # neighbours of a corner are a roll within its face, no index arrays
        pk = p.reshape(npoly, k, 3)
        d = np.roll(pk, -1, axis=1) - pk                 # corner -> next corner
        dl = np.sqrt(np.einsum("fij,fij->fi", d, d))
        np.divide(d, dl[..., None], out=d, where=dl[..., None] > 0)
        cosang = -np.einsum("fij,fij->fi", np.roll(d, 1, axis=1), d).reshape(-1)
        lpn = np.broadcast_to(pn[:, None, :], (npoly, k, 3)).reshape(-1, 3)
        lsmooth = np.repeat(smooth, k)
    else:
        loop_poly = np.repeat(np.arange(npoly, dtype=np.int32), total)
        idx = np.arange(nl, dtype=np.int32)
        first = start[loop_poly]
        last = first + (total[loop_poly] - 1)
        nxt = idx + 1
        nxt[idx == last] = first[idx == last]
        prv = idx - 1
        prv[idx == first] = last[idx == first]
        d = p[nxt] - p
        dl = np.sqrt(np.einsum("ij,ij->i", d, d))
        np.divide(d, dl[:, None], out=d, where=dl[:, None] > 0)
        cosang = -np.einsum("ij,ij->i", d[prv], d)
        lpn = pn[loop_poly]
        lsmooth = smooth[loop_poly]
    # a zero-length edge gives a zero vector above: angle pi/2, as good as any (its
    # face has no area to speak of)
    angle = np.arccos(np.clip(cosang, -1.0, 1.0))
    vn = np.empty((nv, 3), dtype=np.float32)
    for c in range(3):
        vn[:, c] = np.bincount(loop_vert, weights=lpn[:, c] * angle, minlength=nv)
    length = np.sqrt(np.einsum("ij,ij->i", vn, vn))
    np.divide(vn, length[:, None], out=vn, where=length[:, None] > 0)
    out = vn[loop_vert]
    flat = ~lsmooth
    if flat.any():
        out[flat] = lpn[flat]
    return out


def _loop_colors(mesh, name, loop_vert):
    """The colour attribute ``name`` per loop ((nl, 4) float32, linear), or None when the mesh
    has no colour attribute of that name."""
    a = mesh.attributes.get(name)
    if a is None or a.data_type not in ('FLOAT_COLOR', 'BYTE_COLOR') or \
            a.domain not in ('POINT', 'CORNER'):
        return None
    vals = np.empty(len(a.data) * 4, dtype=np.float32)
    a.data.foreach_get("color", vals)   # linear for both (BYTE_COLOR: decoded from sRGB)
    vals = vals.reshape(-1, 4)
    return vals[loop_vert] if a.domain == 'POINT' else vals


def arrays_from_mesh(mesh, slot_count, color=None):
    """(positions, normals, uvs or None, indices, slots) of a Blender mesh; with ``color`` (a
    colour attribute's name) a sixth array, its RGBA per vertex ((0, 0, 0, 1) where the mesh has
    no such attribute: Cycles' value of a missing attribute)."""
    if slot_count < 1:
        raise MeshError("the model has no material slots")
    if slot_count > 65535:
        raise MeshError("too many material slots: %d (at most 65535)" % slot_count)
    mesh.calc_loop_triangles()
    nt = len(mesh.loop_triangles)
    nv = len(mesh.vertices)
    nl = len(mesh.loops)
    if nt == 0:
        raise MeshError("the mesh has no triangles (no faces after evaluation)")
    co = np.empty(nv * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    co = co.reshape(-1, 3)
    loop_vert = np.empty(nl, dtype=np.int32)
    mesh.loops.foreach_get("vertex_index", loop_vert)
    tri_loops = np.empty(nt * 3, dtype=np.int32)
    mesh.loop_triangles.foreach_get("loops", tri_loops)
    mat_index = np.empty(nt, dtype=np.int32)
    mesh.loop_triangles.foreach_get("material_index", mat_index)
    if _plain_normals(mesh):
        loop_nrm = _numpy_corner_normals(mesh, co, loop_vert)
    else:
        loop_nrm = _blender_corner_normals(mesh, nl)
    uv_layer = _render_uv_layer(mesh)
    loop_uv = None
    if uv_layer is not None:
        loop_uv = np.empty(nl * 2, dtype=np.float32)
        uv_layer.data.foreach_get("uv", loop_uv)
        loop_uv = loop_uv.reshape(-1, 2)

    loop_col = None
    if color is not None:
        loop_col = _loop_colors(mesh, color, loop_vert)
        if loop_col is None:
            loop_col = np.tile(np.array([0, 0, 0, 1], np.float32), (nl, 1))

    # One vertex per distinct (Blender vertex, normal, uv) among the corners.  The key
    # is built per loop (corners of one loop are equal); +0.0 turns -0.0 into 0.0 so that
    # the bit patterns compare like the values.  Sorted with lexsort on the integer
    # columns (much faster than np.unique on rows), groups of equal keys numbered.
    loop_nrm = loop_nrm + np.float32(0.0)
    cols = [loop_vert.astype(np.uint32)]
    cols += [loop_nrm[:, k].view(np.uint32) for k in range(3)]
    if loop_uv is not None:
        loop_uv = loop_uv + np.float32(0.0)
        cols += [loop_uv[:, k].view(np.uint32) for k in range(2)]
    if loop_col is not None:
        loop_col = loop_col + np.float32(0.0)
        cols += [loop_col[:, k].view(np.uint32) for k in range(4)]
    order = np.lexsort(cols[::-1])                      # primary key: the vertex
    new = np.ones(nl, dtype=bool)
    same = np.ones(max(nl - 1, 0), dtype=bool)
    for c in cols:
        sc = c[order]
        same &= sc[1:] == sc[:-1]
    new[1:] = ~same
    group_sorted = np.cumsum(new) - 1
    loop_group = np.empty(nl, dtype=np.int64)
    loop_group[order] = group_sorted
    corner_group = loop_group[tri_loops]
    # number the vertices by first use over the triangles' corners
    _, first, inverse = np.unique(corner_group, return_index=True, return_inverse=True)
    rank_order = np.argsort(first, kind="stable")
    rank = np.empty_like(rank_order)
    rank[rank_order] = np.arange(rank_order.size, dtype=rank_order.dtype)
    corner_loops = tri_loops[first[rank_order]]          # a loop of each new vertex
    indices = rank[inverse.reshape(-1)].astype(np.uint32).reshape(-1, 3)
    positions = co[loop_vert[corner_loops]]
    normals = loop_nrm[corner_loops]
    uvs = loop_uv[corner_loops] if loop_uv is not None else None
    slots = np.clip(mat_index, 0, slot_count - 1).astype(np.uint16)
    if not np.all(np.isfinite(positions)):
        bad = int(np.argmax(~np.all(np.isfinite(positions), axis=1)))
        raise MeshError("vertex %d: position is not finite" % bad)
    if not np.all(np.isfinite(normals)):
        normals = np.where(np.isfinite(normals), normals, np.float32(0.0)).astype(np.float32)
    if uvs is not None and not np.all(np.isfinite(uvs)):
        raise MeshError("a UV coordinate is not finite")
    if positions.shape[0] > 2**31 - 1 or indices.shape[0] > 2**31 - 1:
        raise MeshError("the mesh is too large for the .spm format")
    if color is not None:
        colors = loop_col[corner_loops]
        if not np.all(np.isfinite(colors)):
            raise MeshError("colour attribute '%s': a value is not finite" % color)
        return positions, normals, uvs, indices, slots, colors
    return positions, normals, uvs, indices, slots


def mesh_arrays(obj, depsgraph, slot_count, color=None):
    """The .spm arrays of ``obj`` evaluated in ``depsgraph`` (modifiers applied); with
    ``color`` also the colour attribute of that name (arrays_from_mesh)."""
    obj_eval = obj.evaluated_get(depsgraph)
    mesh = obj_eval.to_mesh(preserve_all_data_layers=False, depsgraph=depsgraph)
    if mesh is None:
        raise MeshError("the object has no mesh")
    try:
        if color is None:
            return arrays_from_mesh(mesh, slot_count)
        return arrays_from_mesh(mesh, slot_count, color)
    finally:
        obj_eval.to_mesh_clear()


def spm_bytes(positions, indices, slots, slot_count, normals=None, uvs=None, colors=None):
    """The bytes of a .spm file (version 1) for the arrays."""
    flags = (FLAG_NORMALS if normals is not None else 0) | (FLAG_UVS if uvs is not None else 0) \
        | (FLAG_COLORS if colors is not None else 0)
    V, T = len(positions), len(indices)
    parts = [MAGIC, np.array([1, flags, V, T, slot_count], dtype="<u4").tobytes(),
             np.ascontiguousarray(positions, dtype="<f4").tobytes()]
    if normals is not None:
        parts.append(np.ascontiguousarray(normals, dtype="<f4").tobytes())
    if uvs is not None:
        parts.append(np.ascontiguousarray(uvs, dtype="<f4").tobytes())
    if colors is not None:
        parts.append(np.ascontiguousarray(colors, dtype="<f4").tobytes())
    parts.append(np.ascontiguousarray(indices, dtype="<u4").tobytes())
    parts.append(np.ascontiguousarray(slots, dtype="<u2").tobytes())
    if T % 2:
        parts.append(b"\0\0")
    return b"".join(parts)


def expected_size(flags, V, T):
    per_vertex = 12 + (12 if flags & FLAG_NORMALS else 0) + (8 if flags & FLAG_UVS else 0) + \
        (16 if flags & FLAG_COLORS else 0)
    return 28 + V * per_vertex + 14 * T + 2 * (T % 2)


def parse_spm_header(data):
    """dict(version, flags, vertex_count, triangle_count, slot_count) of .spm bytes."""
    if len(data) < 28 or data[:8] != MAGIC:
        raise MeshError("not a synthpipe mesh")
    version, flags, V, T, S = struct.unpack_from("<5I", data, 8)
    return dict(version=version, flags=flags, vertex_count=V, triangle_count=T, slot_count=S)

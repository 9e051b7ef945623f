# SPDX-License-Identifier: GPL-3.0-or-later
"""The converter and colour nodes of render/shader/node_math.h and node_color.h against Blender.

    /usr/bin/python3 tests/conv_nodes.py --blender blender --eval build/tests/conv_nodes_eval \
        --oracle tests/blender/node_oracle.py --work DIR [--only PREFIX] [--cpu-kernel auto]

For every node and mode (Math, Vector Math, Map Range, Clamp, Mapping, Mix / MixRGB, ColorRamp,
RGB / Vector / Float Curves, Separate / Combine, Hue/Saturation/Value, Bright/Contrast, Gamma,
Invert, RGB to BW, Blackbody, Wavelength and the implicit socket conversions) it builds cases of
many input values (edge cases included: 0, negative, division by zero, large values, factors
outside [0, 1] with and without clamping), has Blender 3.4 / Cycles compute the node's outputs
(tests/blender/node_oracle.py: the inputs bound to face attributes, the outputs read from AOVs),
evaluates the same inputs with our C functions (tests/conv_nodes_eval.c), and compares.

A value agrees when |ours - Blender's| <= 1e-4 * max(1, |Blender's|): absolute 1e-4 for values
up to 1 in magnitude, relative 1e-4 beyond (a float32 result of 1e6 has an ulp of 0.06, so an
absolute bound means nothing there); NaN agrees with NaN only, an infinity with the same one.
It prints, per node and mode, the number of cases and values, the largest |diff|, the largest
scaled difference and the worst input, and exits 1 if any value disagrees.

The curve nodes' tables are what the exporter writes (docs/format-graph.md, <curve>): Blender's
CurveMapping.evaluate sampled at 256 points as Cycles' sync does; the case's setup code computes
them inside the same Blender session that renders the node, so both sides use the same mapping.
"""

import argparse
import json
import math
import os
import subprocess
import sys

import numpy as np

F32 = np.float32


def f32(x):
    return float(F32(x))


def f32list(v):
    return [f32(x) for x in v]


# --------------------------------------------------------------------------- cases

class Case:
    def __init__(self, group, cid, node, kind, params, c_in, outputs, points, props=None,
                 inputs=None, bind=None, exec_code=None, table_file=None):
        self.group = group          # "Math ADD" etc.: the report's row
        self.id = cid
        self.node = node
        self.kind = kind            # conv_nodes_eval kind
        self.params = params        # conv_nodes_eval parameters (list of numbers)
        self.c_in = c_in            # per C input: a number or "x" "y" "z" "w"
        self.outputs = outputs      # [(blender output, number of values)]
        self.points = np.asarray(points, F32).reshape(-1, 4)
        self.props = props or {}
        self.inputs = inputs or {}
        self.bind = bind or {}
        self.exec_code = exec_code
        self.table_file = table_file  # the curve table the setup code writes

    def spec(self):
        d = {"id": self.id, "node": self.node, "props": self.props,
             "inputs": self.inputs, "bind": self.bind,
             "outputs": [o for o, _ in self.outputs],
             "points": self.points.astype(float).tolist()}
        if self.exec_code:
            d["exec"] = self.exec_code
        return d

    def rows(self):
        comp = {"x": 0, "y": 1, "z": 2, "w": 3}
        cols = []
        for s in self.c_in:
            if isinstance(s, str):
                cols.append(self.points[:, comp[s]])
            else:
                cols.append(np.full(len(self.points), F32(s), F32))
        return np.stack(cols, 1) if cols else np.zeros((len(self.points), 0), F32)


EDGE = [0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 2.0, -2.5, 1e-6, -1e-6, 0.25, 3.0, -7.0, 10.0,
        -100.0, 1000.0, 0.999, 1.001, math.pi, -math.pi / 2, 1e6, -3e5]


def rng_for(name):
    seed = sum((i + 1) * ord(ch) for i, ch in enumerate(name)) % (2 ** 31)
    return np.random.default_rng(seed)


def pts(rng, n, lo, hi, extra=()):
    p = rng.uniform(lo, hi, size=(n, 4)).astype(F32)
    if extra:
        p = np.concatenate([p, np.asarray(extra, F32).reshape(-1, 4)])
    return p


def edge_grid(vals, third=None, w=None):
    out = []
    for a in vals:
        for b in vals:
            out.append([a, b, third if third is not None else a * 0.5 - b,
                        w if w is not None else 0.5])
    return out


MATH_OPS = ['ADD', 'SUBTRACT', 'MULTIPLY', 'DIVIDE', 'MULTIPLY_ADD', 'POWER', 'LOGARITHM', 'SQRT',
            'INVERSE_SQRT', 'ABSOLUTE', 'EXPONENT', 'MINIMUM', 'MAXIMUM', 'LESS_THAN',
            'GREATER_THAN', 'SIGN', 'COMPARE', 'SMOOTH_MIN', 'SMOOTH_MAX', 'ROUND', 'FLOOR', 'CEIL',
            'TRUNC', 'FRACT', 'MODULO', 'WRAP', 'SNAP', 'PINGPONG', 'SINE', 'COSINE', 'TANGENT',
            'ARCSINE', 'ARCCOSINE', 'ARCTANGENT', 'ARCTAN2', 'SINH', 'COSH', 'TANH', 'RADIANS',
            'DEGREES']
# our enum values (node_math.h)
MATH_ENUM = {'ADD': 0, 'SUBTRACT': 1, 'MULTIPLY': 2, 'DIVIDE': 3, 'SINE': 4, 'COSINE': 5,
             'TANGENT': 6, 'ARCSINE': 7, 'ARCCOSINE': 8, 'ARCTANGENT': 9, 'POWER': 10,
             'LOGARITHM': 11, 'MINIMUM': 12, 'MAXIMUM': 13, 'ROUND': 14, 'LESS_THAN': 15,
             'GREATER_THAN': 16, 'MODULO': 17, 'ABSOLUTE': 18, 'ARCTAN2': 19, 'FLOOR': 20,
             'CEIL': 21, 'FRACT': 22, 'SQRT': 23, 'INVERSE_SQRT': 24, 'SIGN': 25, 'EXPONENT': 26,
             'RADIANS': 27, 'DEGREES': 28, 'SINH': 29, 'COSH': 30, 'TANH': 31, 'TRUNC': 32,
             'SNAP': 33, 'WRAP': 34, 'COMPARE': 35, 'MULTIPLY_ADD': 36, 'PINGPONG': 37,
             'SMOOTH_MIN': 38, 'SMOOTH_MAX': 39}
VMATH_ENUM = {'ADD': 0, 'SUBTRACT': 1, 'MULTIPLY': 2, 'DIVIDE': 3, 'CROSS_PRODUCT': 4,
              'PROJECT': 5, 'REFLECT': 6, 'DOT_PRODUCT': 7, 'DISTANCE': 8, 'LENGTH': 9,
              'SCALE': 10, 'NORMALIZE': 11, 'SNAP': 12, 'FLOOR': 13, 'CEIL': 14, 'MODULO': 15,
              'FRACTION': 16, 'ABSOLUTE': 17, 'MINIMUM': 18, 'MAXIMUM': 19, 'WRAP': 20,
              'SINE': 21, 'COSINE': 22, 'TANGENT': 23, 'REFRACT': 24, 'FACEFORWARD': 25,
              'MULTIPLY_ADD': 26}
MAP_RANGE_ENUM = {'LINEAR': 0, 'STEPPED': 1, 'SMOOTHSTEP': 2, 'SMOOTHERSTEP': 3}
MAPPING_ENUM = {'POINT': 0, 'TEXTURE': 1, 'VECTOR': 2, 'NORMAL': 3}
BLEND_ENUM = {'MIX': 0, 'ADD': 1, 'MULTIPLY': 2, 'SUBTRACT': 3, 'SCREEN': 4, 'DIVIDE': 5,
              'DIFFERENCE': 6, 'DARKEN': 7, 'LIGHTEN': 8, 'OVERLAY': 9, 'DODGE': 10, 'BURN': 11,
              'HUE': 12, 'SATURATION': 13, 'VALUE': 14, 'COLOR': 15, 'SOFT_LIGHT': 16,
              'LINEAR_LIGHT': 17}
RAMP_INTERP_ENUM = {'LINEAR': 0, 'EASE': 1, 'B_SPLINE': 2, 'CARDINAL': 3, 'CONSTANT': 4}
RAMP_MODE_ENUM = {'RGB': 0, 'HSV': 1, 'HSL': 2}
RAMP_HUE_ENUM = {'NEAR': 0, 'FAR': 1, 'CW': 2, 'CCW': 3}
COLOR_MODE_ENUM = {'RGB': 0, 'HSV': 1, 'HSL': 2}


def math_points(op, rng):
    """Inputs a, b, c (x, y, z) for one Math operation: edge grid plus random values."""
    p = edge_grid(EDGE)
    if op in ('SINE', 'COSINE', 'TANGENT', 'SINH', 'COSH', 'TANH', 'EXPONENT'):
        p = [[a, b, c, w] for a, b, c, w in p if abs(a) <= 100]
        r = pts(rng, 150, -12, 12)
    elif op in ('ARCSINE', 'ARCCOSINE'):
        r = pts(rng, 150, -1.3, 1.3)
    elif op in ('POWER', 'LOGARITHM'):
        r = pts(rng, 150, -4, 4)
        r[:75, 0] = np.abs(r[:75, 0])
    elif op in ('WRAP', 'SNAP', 'PINGPONG', 'MODULO', 'COMPARE', 'SMOOTH_MIN', 'SMOOTH_MAX'):
        r = pts(rng, 150, -5, 5)
    else:
        r = pts(rng, 150, -10, 10)
    return np.concatenate([np.asarray(p, F32), r])


def build_math(cases):
    for op in MATH_OPS:
        for clamp in (0, 1):
            rng = rng_for("math" + op + str(clamp))
            p = math_points(op, rng)
            if clamp:
                p = p[::2]
            cases.append(Case("Math %s%s" % (op, " clamp" if clamp else ""),
                              "math_%s_%d" % (op.lower(), clamp), "ShaderNodeMath", "math",
                              [MATH_ENUM[op], clamp], ["x", "y", "z"], [("Value", 1)], p,
                              props={"operation": op, "use_clamp": bool(clamp)},
                              bind={"#0": "x", "#1": "y", "#2": "z"}))


VMATH_B = [(0.3, -1.2, 2.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), (-2.0, 0.5, 0.25)]


def build_vector_math(cases):
    for op, code in VMATH_ENUM.items():
        value_out = op in ('DOT_PRODUCT', 'DISTANCE', 'LENGTH')
        out = [("Value", 1)] if value_out else [("Vector", 3)]
        for vi, bconst in enumerate(VMATH_B):
            rng = rng_for("vmath" + op + str(vi))
            lo, hi = (-8, 8) if op not in ('SINE', 'COSINE', 'TANGENT') else (-12, 12)
            p = pts(rng, 120, lo, hi, extra=[[0, 0, 0, 1.0], [1, 0, 0, 1.33], [0, 0, -1, 0.75],
                                            [3, -4, 12, 0.0], [1e-3, 0, 0, -1.5],
                                            [0.3, -1.2, 2.0, 2.0], [-0.3, 1.2, -2.0, 0.5]])
            c_const = (0.5, -0.25, 1.5)
            # a bound (x y z), b constant, c constant, Scale bound (w)
            cases.append(Case("VectorMath %s" % op, "vmath_%s_a%d" % (op.lower(), vi),
                              "ShaderNodeVectorMath", "vector_math", [code],
                              ["x", "y", "z"] + list(bconst) + list(c_const) + ["w"], out, p,
                              props={"operation": op},
                              inputs={"#1": list(bconst), "#2": list(c_const)},
                              bind={"#0": "xyz", "Scale": "w"}))
            if vi >= 2:
                continue
            # b bound, a constant; c bound for the operations that use it
            aconst = (1.5, -0.75, 0.5) if vi == 0 else (0.0, 0.0, 0.0)
            cases.append(Case("VectorMath %s" % op, "vmath_%s_b%d" % (op.lower(), vi),
                              "ShaderNodeVectorMath", "vector_math", [code],
                              list(aconst) + ["x", "y", "z"] + list(c_const) + ["w"], out, p,
                              props={"operation": op},
                              inputs={"#0": list(aconst), "#2": list(c_const)},
                              bind={"#1": "xyz", "Scale": "w"}))
            if op in ('WRAP', 'FACEFORWARD', 'MULTIPLY_ADD'):
                cases.append(Case("VectorMath %s" % op, "vmath_%s_c%d" % (op.lower(), vi),
                                  "ShaderNodeVectorMath", "vector_math", [code],
                                  list(aconst) + list(bconst) + ["x", "y", "z"] + ["w"], out, p,
                                  props={"operation": op},
                                  inputs={"#0": list(aconst), "#1": list(bconst)},
                                  bind={"#2": "xyz", "Scale": "w"}))


def build_map_range(cases):
    for typ, code in MAP_RANGE_ENUM.items():
        for clamp in (0, 1):
            rng = rng_for("mr" + typ + str(clamp))
            # Value x, From Min y, From Max z, Steps w; To Min -1, To Max 3
            p = pts(rng, 150, -2, 3)
            p[:, 3] = rng.uniform(-1, 6, len(p)).astype(F32)
            extra = [[0.5, 1, 1, 4], [0.5, 0, 1, 0], [1.5, 1, 0, 4], [0.25, 1, 0, 3],
                     [-0.5, 0, 1, 4], [2, 0, 1, 4], [0.999, 0, 1, 4], [0, 0, 1, 4],
                     [1, 0, 1, 4], [0.5, 0.2, 0.8, -1]]
            p = np.concatenate([p, np.asarray(extra, F32)])
            group = "MapRange FLOAT %s%s" % (typ, " clamp" if clamp else "")
            cases.append(Case(group, "mrf_%s_%d_a" % (typ.lower(), clamp), "ShaderNodeMapRange",
                              "map_range", [code, clamp], ["x", "y", "z", -1.0, 3.0, "w"],
                              [("Result", 1)], p,
                              props={"data_type": "FLOAT", "interpolation_type": typ,
                                     "clamp": bool(clamp)},
                              inputs={"To Min": -1.0, "To Max": 3.0},
                              bind={"Value": "x", "From Min": "y", "From Max": "z",
                                    "Steps": "w"}))
            # To Min y, To Max z (also reversed), From 0.2 .. 0.9, Steps 3
            cases.append(Case(group, "mrf_%s_%d_b" % (typ.lower(), clamp), "ShaderNodeMapRange",
                              "map_range", [code, clamp], ["x", 0.2, 0.9, "y", "z", 3.0],
                              [("Result", 1)], p,
                              props={"data_type": "FLOAT", "interpolation_type": typ,
                                     "clamp": bool(clamp)},
                              inputs={"From Min": 0.2, "From Max": 0.9, "Steps": 3.0},
                              bind={"Value": "x", "To Min": "y", "To Max": "z"}))
            # vector: Vector bound, the rest constant (a reversed and a degenerate component)
            fmin, fmax = (0.0, 1.0, 0.5), (1.0, -1.0, 0.5)
            tmin, tmax, steps = (0.0, 2.0, -1.0), (1.0, -2.0, 1.0), (4.0, 2.5, 0.0)
            pv = pts(rng, 150, -2, 2, extra=[[0.5, 0.5, 0.5, 0], [0, 0, 0, 0], [1, 1, 1, 0]])
            cases.append(Case("MapRange FLOAT_VECTOR %s%s" % (typ, " clamp" if clamp else ""),
                              "mrv_%s_%d" % (typ.lower(), clamp), "ShaderNodeMapRange",
                              "map_range_vector", [code, clamp],
                              ["x", "y", "z"] + list(fmin) + list(fmax) + list(tmin) +
                              list(tmax) + list(steps), [("Vector", 3)], pv,
                              props={"data_type": "FLOAT_VECTOR", "interpolation_type": typ,
                                     "clamp": bool(clamp)},
                              inputs={"From_Min_FLOAT3": list(fmin), "From_Max_FLOAT3": list(fmax),
                                      "To_Min_FLOAT3": list(tmin), "To_Max_FLOAT3": list(tmax),
                                      "Steps_FLOAT3": list(steps)},
                              bind={"Vector": "xyz"}))


def build_clamp(cases):
    for typ, code in (("MINMAX", 0), ("RANGE", 1)):
        rng = rng_for("clamp" + typ)
        p = pts(rng, 200, -3, 3, extra=edge_grid([0.0, 1.0, -1.0, 0.5], third=0.25))
        cases.append(Case("Clamp %s" % typ, "clamp_%s" % typ.lower(), "ShaderNodeClamp", "clamp",
                          [code], ["x", "y", "z"], [("Result", 1)], p,
                          props={"clamp_type": typ},
                          bind={"Value": "x", "Min": "y", "Max": "z"}))


MAPPING_SETS = [((0.5, -1.0, 2.0), (0.3, -0.7, 1.9), (1.0, 2.0, 0.5)),
                ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1.0, 1.0, 1.0)),
                ((-1.0, 0.25, 0.0), (3.0, 0.5, -2.5), (-2.0, 0.0, 3.0)),
                ((0.0, 0.0, 0.0), (math.pi / 2, 0.0, math.pi), (0.0, 0.0, 0.0))]


def build_mapping(cases):
    for typ, code in MAPPING_ENUM.items():
        for si, (loc, rot, scl) in enumerate(MAPPING_SETS):
            rng = rng_for("mapping" + typ + str(si))
            p = pts(rng, 120, -3, 3, extra=[[0, 0, 0, 0], [1, 0, 0, 0], [0, 0, 1, 0]])
            inputs = {"Rotation": f32list(rot), "Scale": list(scl)}
            if typ in ("POINT", "TEXTURE"):
                inputs["Location"] = list(loc)
            cases.append(Case("Mapping %s" % typ, "mapping_%s_%d" % (typ.lower(), si),
                              "ShaderNodeMapping", "mapping", [code],
                              ["x", "y", "z"] + list(loc) + f32list(rot) + list(scl),
                              [("Vector", 3)], p, props={"vector_type": typ}, inputs=inputs,
                              bind={"Vector": "xyz"}))


def color_points(rng, n):
    p = pts(rng, n, -0.25, 1.25)
    p[:, 3] = rng.uniform(-0.5, 1.5, n).astype(F32)
    extra = [[0, 0, 0, 0.5], [1, 1, 1, 0.5], [0.5, 0.5, 0.5, 0.5], [1, 0, 0, 1], [0, 1, 0, 0],
             [0, 0, 1, 0.3], [0.2, 0.4, 0.6, 1.0], [0.6, 0.4, 0.2, 0.0], [2.0, 0.5, -0.5, 0.7],
             [0.3, 0.3, 0.8, -0.5], [0.9, 0.1, 0.5, 1.5], [0.5, 0.25, 0.0, 0.25],
             [10.0, -3.0, 100.0, 0.5], [-1.0, -2.0, -0.5, 0.8], [1e4, 0.0, 0.5, 2.0]]
    return np.concatenate([p, np.asarray(extra, F32)])


MIX_B = [(0.2, 0.6, 0.9), (0.0, 0.0, 0.0), (1.0, 0.5, 0.0), (0.5, 0.5, 0.5)]


def build_mix(cases):
    for blend, code in BLEND_ENUM.items():
        for cf in (0, 1):
            for cr in (0, 1):
                for vi, other in enumerate(MIX_B[:2] if (cf, cr) != (1, 0) else MIX_B):
                    rng = rng_for("mix" + blend + str(cf) + str(cr) + str(vi))
                    p = color_points(rng, 60)
                    group = "Mix RGBA %s%s%s" % (blend, " clamp_factor" if cf else "",
                                                 " clamp_result" if cr else "")
                    props = {"data_type": "RGBA", "blend_type": blend,
                             "clamp_factor": bool(cf), "clamp_result": bool(cr)}
                    oc = list(other) + [1.0]
                    cases.append(Case(group, "mix_%s_%d%d_a%d" % (blend.lower(), cf, cr, vi),
                                      "ShaderNodeMix", "mix_color", [code, cf, cr],
                                      ["w", "x", "y", "z"] + list(other), [("Result_Color", 3)],
                                      p, props=props, inputs={"B_Color": oc},
                                      bind={"Factor_Float": "w", "A_Color": "xyz"}))
                    cases.append(Case(group, "mix_%s_%d%d_b%d" % (blend.lower(), cf, cr, vi),
                                      "ShaderNodeMix", "mix_color", [code, cf, cr],
                                      ["w"] + list(other) + ["x", "y", "z"], [("Result_Color", 3)],
                                      p, props=props, inputs={"A_Color": oc},
                                      bind={"Factor_Float": "w", "B_Color": "xyz"}))
        # legacy MixRGB: factor always clamped, use_clamp clamps the result
        for uc in (0, 1):
            rng = rng_for("mixrgb" + blend + str(uc))
            p = color_points(rng, 80)
            cases.append(Case("MixRGB %s%s" % (blend, " use_clamp" if uc else ""),
                              "mixrgb_%s_%d" % (blend.lower(), uc), "ShaderNodeMixRGB",
                              "mix_color", [code, 1, uc], ["w", "x", "y", "z"] + list(MIX_B[0]),
                              [("Color", 3)], p,
                              props={"blend_type": blend, "use_clamp": bool(uc)},
                              inputs={"Color2": list(MIX_B[0]) + [1.0]},
                              bind={"Fac": "w", "Color1": "xyz"}))
    # MixRGB's use_alpha (EEVEE multiplies the factor by Color2's alpha): Cycles ignores it
    for blend in ("MIX", "MULTIPLY"):
        rng = rng_for("mixrgb_alpha" + blend)
        p = color_points(rng, 80)
        cases.append(Case("MixRGB %s use_alpha" % blend, "mixrgb_alpha_%s" % blend.lower(),
                          "ShaderNodeMixRGB", "mix_color", [BLEND_ENUM[blend], 1, 0],
                          ["w", "x", "y", "z"] + list(MIX_B[0]), [("Color", 3)], p,
                          props={"blend_type": blend, "use_alpha": True, "use_clamp": False},
                          inputs={"Color2": list(MIX_B[0]) + [0.3]},
                          bind={"Fac": "w", "Color1": "xyz"}))
    for cf in (0, 1):
        rng = rng_for("mixf" + str(cf))
        p = pts(rng, 150, -3, 3)
        p[:, 3] = rng.uniform(-0.5, 1.5, len(p)).astype(F32)
        props = {"data_type": "FLOAT", "clamp_factor": bool(cf)}
        tag = " clamp_factor" if cf else ""
        cases.append(Case("Mix FLOAT" + tag, "mixf_%d" % cf, "ShaderNodeMix", "mix_float", [cf],
                          ["w", "x", "y"], [("Result_Float", 1)], p, props=props,
                          bind={"Factor_Float": "w", "A_Float": "x", "B_Float": "y"}))
        props = {"data_type": "VECTOR", "factor_mode": "UNIFORM", "clamp_factor": bool(cf)}
        bv = [0.5, -2.0, 4.0]
        cases.append(Case("Mix VECTOR UNIFORM" + tag, "mixv_%d" % cf, "ShaderNodeMix",
                          "mix_vector", [cf], ["w", "x", "y", "z"] + bv, [("Result_Vector", 3)],
                          p, props=props, inputs={"B_Vector": bv},
                          bind={"Factor_Float": "w", "A_Vector": "xyz"}))
        props = {"data_type": "VECTOR", "factor_mode": "NON_UNIFORM", "clamp_factor": bool(cf)}
        av = [1.0, 0.0, -3.0]
        pn = pts(rng, 150, -0.5, 1.5)
        cases.append(Case("Mix VECTOR NON_UNIFORM" + tag, "mixvn_%d" % cf, "ShaderNodeMix",
                          "mix_vector_non_uniform", [cf], ["x", "y", "z"] + av + bv,
                          [("Result_Vector", 3)], pn, props=props,
                          inputs={"A_Vector": av, "B_Vector": bv},
                          bind={"Factor_Vector": "xyz"}))


RAMP_STOPS = [
    [(0.0, (0.0, 0.0, 0.0, 1.0)), (1.0, (1.0, 1.0, 1.0, 1.0))],
    [(0.1, (0.9, 0.1, 0.05, 1.0)), (0.35, (0.1, 0.8, 0.3, 0.5)), (0.6, (0.2, 0.3, 0.95, 0.0)),
     (0.85, (1.0, 0.9, 0.2, 1.0))],
    [(0.25, (0.8, 0.2, 0.6, 1.0)), (0.7, (0.05, 0.6, 0.55, 0.25))],
    [(0.4, (0.3, 0.6, 0.9, 0.8))],
    [(0.0, (0.1, 0.2, 0.9, 1.0)), (0.3, (0.95, 0.2, 0.1, 1.0)), (0.5, (0.95, 0.2, 0.1, 1.0)),
     (0.55, (0.2, 0.9, 0.1, 0.3)), (0.9, (0.0, 0.0, 0.0, 1.0)), (1.0, (1.0, 1.0, 1.0, 0.0))],
]


def ramp_exec(interp, mode, hue, stops):
    lines = ["cr = node.color_ramp",
             "cr.interpolation = %r" % interp,
             "cr.color_mode = %r" % mode,
             "cr.hue_interpolation = %r" % hue,
             "els = cr.elements",
             "while len(els) > 1: els.remove(els[len(els) - 1])",
             "els[0].position = %r" % f32(stops[0][0]),
             "els[0].color = %r" % (f32list(stops[0][1]),)]
    for pos, col in stops[1:]:
        lines.append("e = els.new(%r); e.color = %r" % (f32(pos), f32list(col)))
    return "\n".join(lines)


def build_ramp(cases):
    combos = [(i, 'RGB', 'NEAR') for i in RAMP_INTERP_ENUM]
    combos += [('LINEAR', m, h) for m in ('HSV', 'HSL') for h in RAMP_HUE_ENUM]
    combos += [('EASE', 'HSV', 'NEAR'), ('CONSTANT', 'HSL', 'FAR'), ('B_SPLINE', 'HSV', 'CW')]
    fac = np.concatenate([np.linspace(-0.2, 1.2, 281), np.arange(256) / 255.0,
                          [0.1, 0.35, 0.6, 0.85, 0.25, 0.7, 0.4, 0.3, 0.5, 0.55, 0.9]])
    fac = fac.astype(F32)
    p = np.zeros((len(fac), 4), F32)
    p[:, 0] = fac
    for interp, mode, hue in combos:
        for si, stops in enumerate(RAMP_STOPS):
            params = [RAMP_INTERP_ENUM[interp], RAMP_MODE_ENUM[mode], RAMP_HUE_ENUM[hue],
                      len(stops)]
            for pos, col in sorted(stops, key=lambda s: s[0]):
                params += [f32(pos)] + f32list(col)
            cases.append(Case("ColorRamp %s %s %s" % (interp, mode, hue),
                              "ramp_%s_%s_%s_%d" % (interp.lower(), mode.lower(), hue.lower(), si),
                              "ShaderNodeValToRGB", "ramp", params, ["x"],
                              [("Color", 3), ("Alpha", 1)], p,
                              exec_code=ramp_exec(interp, mode, hue, stops), bind={"Fac": "x"}))


# curve set-ups: per curve (index), points [(x, y, handle)] replacing the default two
CURVE_SETS = {
    "RGBCurve": [
        {3: [(0.0, 0.1, 'AUTO'), (0.4, 0.6, 'AUTO'), (1.0, 0.9, 'AUTO')],
         0: [(0.0, 0.0, 'AUTO'), (0.5, 0.7, 'AUTO_CLAMPED'), (1.0, 1.0, 'AUTO')],
         2: [(0.0, 0.2, 'VECTOR'), (0.6, 0.3, 'VECTOR'), (1.0, 0.8, 'AUTO')]},
        {1: [(0.1, 0.0, 'AUTO'), (0.3, 0.5, 'AUTO'), (0.7, 0.4, 'AUTO_CLAMPED'),
             (0.9, 1.0, 'AUTO')]},
        {3: [(-0.5, 0.0, 'AUTO'), (1.5, 1.2, 'AUTO')],
         0: [(0.0, 1.0, 'AUTO'), (1.0, 0.0, 'AUTO')]},
    ],
    "VectorCurve": [
        {0: [(-1.0, -0.5, 'AUTO'), (0.0, 0.3, 'AUTO'), (1.0, 1.0, 'AUTO')],
         2: [(-1.0, 1.0, 'VECTOR'), (0.5, -0.5, 'AUTO_CLAMPED'), (1.0, 0.0, 'AUTO')]},
        {1: [(-0.8, -1.0, 'AUTO'), (-0.2, 0.4, 'AUTO'), (0.9, 0.6, 'AUTO')]},
    ],
    "FloatCurve": [
        {0: [(0.0, 0.0, 'AUTO'), (0.3, 0.8, 'AUTO'), (0.6, 0.2, 'AUTO_CLAMPED'),
             (1.0, 1.0, 'AUTO')]},
        {0: [(-1.0, 2.0, 'VECTOR'), (0.5, -0.5, 'AUTO'), (2.0, 1.0, 'AUTO')]},
    ],
}


def curve_exec(typ, setup, extend, table_file):
    n = {"RGBCurve": 4, "VectorCurve": 3, "FloatCurve": 1}[typ]
    lines = ["import json", "import numpy as _np", "m = node.mapping",
             "m.extend = %r" % extend]
    for ci, points in setup.items():
        lines.append("c = m.curves[%d]" % ci)
        lines.append("while len(c.points) > 2: c.points.remove(c.points[len(c.points) - 1])")
        lines.append("c.points[0].location = (%r, %r)" % (f32(points[0][0]), f32(points[0][1])))
        lines.append("c.points[1].location = (%r, %r)" % (f32(points[-1][0]), f32(points[-1][1])))
        lines.append("c.points[0].handle_type = %r" % points[0][2])
        lines.append("c.points[1].handle_type = %r" % points[-1][2])
        for x, y, h in points[1:-1]:
            lines.append("q = c.points.new(%r, %r); q.handle_type = %r" % (f32(x), f32(y), h))
    # the table as Cycles' sync samples it (and as the exporter writes it)
    lines += ["m.initialize()", "m.update()",
              "cs = [m.curves[i] for i in range(%d)]" % n,
              "lo = _np.float32(min(c.points[0].location[0] for c in cs))",
              "hi = _np.float32(max(c.points[len(c.points) - 1].location[0] for c in cs))",
              "rg = _np.float32(hi - lo)", "tab = []",
              "for i in range(256):",
              "    t = float(lo + _np.float32(i) / _np.float32(255) * rg)"]
    if typ == "RGBCurve":
        lines.append("    tab += [m.evaluate(m.curves[k], m.evaluate(m.curves[3], t))"
                     " for k in range(3)]")
    elif typ == "VectorCurve":
        lines.append("    tab += [m.evaluate(m.curves[k], t) for k in range(3)]")
    else:
        lines.append("    tab.append(m.evaluate(m.curves[0], t))")
    lines.append("pts = [[(float(q.location[0]), float(q.location[1]), q.handle_type) "
                 "for q in c.points] for c in cs]")
    lines.append("clip = [m.clip_min_x, m.clip_min_y, m.clip_max_x, m.clip_max_y]")
    lines.append("json.dump({'min_x': float(lo), 'max_x': float(hi), 'table': tab, "
                 "'points': pts, 'clip': clip, 'use_clip': bool(m.use_clip)}, "
                 "open(%r, 'w'))" % table_file)
    return "\n".join(lines)


def build_curves(cases, work):
    for typ, sets in CURVE_SETS.items():
        for si, setup in enumerate(sets):
            for extend in ("EXTRAPOLATED", "HORIZONTAL"):
                rng = rng_for("curve" + typ + str(si) + extend)
                cid = "curve_%s_%d_%s" % (typ.lower(), si, extend.lower())
                tf = os.path.join(work, cid + ".json")
                code = curve_exec(typ, setup, extend, tf)
                group = "%s %s" % (typ, extend)
                # the same mapping again, our table built from Blender's control points
                cid_p = cid + "_points"
                tf_p = os.path.join(work, cid_p + ".json")
                code_p = curve_exec(typ, setup, extend, tf_p)
                if typ == "FloatCurve":
                    p = pts(rng, 200, -1.5, 2.5)
                    p[:, 3] = rng.uniform(-0.25, 1.25, len(p)).astype(F32)
                    p[:40, 3] = 1.0
                    for g, i, k, c, f in ((group, cid, "float_curve", code, tf),
                                          (group + " from points", cid_p, "float_curve_points",
                                           code_p, tf_p)):
                        cases.append(Case(g, i, "ShaderNodeFloatCurve", k, None, ["w", "x"],
                                          [("Value", 1)], p, exec_code=c, table_file=f,
                                          bind={"Factor": "w", "Value": "x"}))
                else:
                    lo, hi = (-0.5, 1.5) if typ == "RGBCurve" else (-1.5, 1.5)
                    p = pts(rng, 200, lo, hi)
                    p[:, 3] = rng.uniform(-0.25, 1.25, len(p)).astype(F32)
                    p[:40, 3] = 1.0
                    sock = "Color" if typ == "RGBCurve" else "Vector"
                    kind = "rgb_curves" if typ == "RGBCurve" else "vector_curves"
                    for g, i, k, c, f in ((group, cid, kind, code, tf),
                                          (group + " from points", cid_p, kind + "_points",
                                           code_p, tf_p)):
                        cases.append(Case(g, i, "ShaderNode" + typ, k, None,
                                          ["w", "x", "y", "z"], [(sock, 3)], p, exec_code=c,
                                          table_file=f, bind={"Fac": "w", sock: "xyz"}))


def build_color_nodes(cases):
    rng = rng_for("sepcomb")
    cp = color_points(rng, 200)
    cp = np.concatenate([cp, np.asarray([[0.2, 0.2, 0.2, 0], [1.0, 0.5, 0.5, 0],
                                         [0.5, 1.0, 0.5, 0], [0.5, 0.5, 1.0, 0],
                                         [1.5, 1.2, 0.9, 0], [-0.2, 0.3, 0.1, 0]], F32)])
    for mode in ('RGB', 'HSV', 'HSL'):
        cases.append(Case("SeparateColor %s" % mode, "sepcol_%s" % mode.lower(),
                          "ShaderNodeSeparateColor", "separate_color", [COLOR_MODE_ENUM[mode]],
                          ["x", "y", "z"], [("Red", 1), ("Green", 1), ("Blue", 1)], cp,
                          props={"mode": mode}, bind={"Color": "xyz"}))
        hp = pts(rng, 200, -0.2, 1.2, extra=[[0, 1, 1, 0], [1, 1, 1, 0], [0.5, 0, 0.3, 0],
                                             [1 / 6.0, 0.5, 0.5, 0], [0.999, 0.9, 0.6, 0],
                                             [0.3, 1.5, 0.5, 0], [0.7, 0.5, 1.3, 0]])
        cases.append(Case("CombineColor %s" % mode, "combcol_%s" % mode.lower(),
                          "ShaderNodeCombineColor", "combine_color", [COLOR_MODE_ENUM[mode]],
                          ["x", "y", "z"], [("Color", 3)], hp, props={"mode": mode},
                          bind={"Red": "x", "Green": "y", "Blue": "z"}))
    cases.append(Case("SeparateRGB", "seprgb", "ShaderNodeSeparateRGB", "separate_color", [0],
                      ["x", "y", "z"], [("R", 1), ("G", 1), ("B", 1)], cp,
                      bind={"Image": "xyz"}))
    cases.append(Case("CombineRGB", "combrgb", "ShaderNodeCombineRGB", "combine_color", [0],
                      ["x", "y", "z"], [("Image", 3)], cp,
                      bind={"R": "x", "G": "y", "B": "z"}))
    cases.append(Case("SeparateHSV", "sephsv", "ShaderNodeSeparateHSV", "separate_color", [1],
                      ["x", "y", "z"], [("H", 1), ("S", 1), ("V", 1)], cp,
                      bind={"Color": "xyz"}))
    hp = pts(rng, 200, -0.2, 1.2)
    cases.append(Case("CombineHSV", "combhsv", "ShaderNodeCombineHSV", "combine_color", [1],
                      ["x", "y", "z"], [("Color", 3)], hp,
                      bind={"H": "x", "S": "y", "V": "z"}))
    vp = pts(rng, 200, -50, 50)
    cases.append(Case("SeparateXYZ", "sepxyz", "ShaderNodeSeparateXYZ", "identity3", [],
                      ["x", "y", "z"], [("X", 1), ("Y", 1), ("Z", 1)], vp,
                      bind={"Vector": "xyz"}))
    cases.append(Case("CombineXYZ", "combxyz", "ShaderNodeCombineXYZ", "identity3", [],
                      ["x", "y", "z"], [("Vector", 3)], vp,
                      bind={"X": "x", "Y": "y", "Z": "z"}))

    # Hue/Saturation/Value: the colour bound, one of the four scalars bound to w
    consts = {"Hue": 0.5, "Saturation": 1.0, "Value": 1.0, "Fac": 1.0}
    ranges = {"Hue": (-0.5, 1.5), "Saturation": (-0.5, 2.5), "Value": (-0.5, 2.5),
              "Fac": (-0.5, 1.5)}
    for var in ("Hue", "Saturation", "Value", "Fac"):
        for ci, alt in enumerate(({}, {"Hue": 0.3, "Saturation": 1.4, "Value": 0.8, "Fac": 0.7})):
            c = dict(consts)
            c.update(alt)
            p = color_points(rng, 120)
            p[:, 3] = rng.uniform(*ranges[var], len(p)).astype(F32)
            c_in = [("w" if k == var else c[k]) for k in ("Hue", "Saturation", "Value", "Fac")]
            cases.append(Case("HueSaturation (%s varies)" % var, "hsv_%s_%d" % (var.lower(), ci),
                              "ShaderNodeHueSaturation", "hue_saturation", [],
                              c_in + ["x", "y", "z"], [("Color", 3)], p,
                              inputs={k: v for k, v in c.items() if k != var},
                              bind={var: "w", "Color": "xyz"}))
    for var, other, oval in (("Bright", "Contrast", 0.3), ("Contrast", "Bright", -0.1)):
        p = color_points(rng, 200)
        p[:, 3] = rng.uniform(-1.5, 1.5, len(p)).astype(F32)
        c_in = ["x", "y", "z"] + (["w", oval] if var == "Bright" else [oval, "w"])
        cases.append(Case("BrightContrast (%s varies)" % var, "bc_%s" % var.lower(),
                          "ShaderNodeBrightContrast", "bright_contrast", [], c_in,
                          [("Color", 3)], p, inputs={other: oval},
                          bind={var: "w", "Color": "xyz"}))
    p = color_points(rng, 250)
    p[:, 3] = rng.uniform(-1, 4, len(p)).astype(F32)
    p[:10, 3] = 0.0
    cases.append(Case("Gamma", "gamma", "ShaderNodeGamma", "gamma", [], ["x", "y", "z", "w"],
                      [("Color", 3)], p, bind={"Color": "xyz", "Gamma": "w"}))
    p = color_points(rng, 250)
    cases.append(Case("Invert", "invert", "ShaderNodeInvert", "invert", [], ["w", "x", "y", "z"],
                      [("Color", 3)], p, bind={"Fac": "w", "Color": "xyz"}))
    p = pts(rng, 250, -2, 3)
    cases.append(Case("RGBToBW", "rgbtobw", "ShaderNodeRGBToBW", "rgb_to_bw", [],
                      ["x", "y", "z"], [("Val", 1)], p, bind={"Color": "xyz"}))
    t = np.concatenate([np.linspace(-1000, 15000, 400),
                        [799.9, 800, 964.9, 965, 1166.9, 1167, 1448.9, 1449, 1901.9, 1902,
                         3314.9, 3315, 6364.9, 6365, 11999, 12000, 0, 1500, 6500]])
    p = np.zeros((len(t), 4), F32)
    p[:, 0] = t
    cases.append(Case("Blackbody", "blackbody", "ShaderNodeBlackbody", "blackbody", [], ["x"],
                      [("Color", 3)], p, bind={"Temperature": "x"}))
    wl = np.concatenate([np.linspace(300, 850, 441), [374.9, 375.1, 379.9, 380, 380.1, 500,
                                                      779.9, 780, 780.1, 784.9, 785]])
    p = np.zeros((len(wl), 4), F32)
    p[:, 0] = wl
    cases.append(Case("Wavelength", "wavelength", "ShaderNodeWavelength", "wavelength", [],
                      ["x"], [("Color", 3)], p, bind={"Wavelength": "x"}))


ATTR_COLOR = ("a = [n for n in nt.nodes if n.type == 'ATTRIBUTE' and "
              "n.attribute_name == 'sp_pt'][0]\n"
              "nt.links.new(a.outputs['Color'], node.inputs[0])")


def build_conversions(cases):
    rng = rng_for("convert")
    p = pts(rng, 250, -3, 3)
    # vector -> float: the Attribute's Vector into Math ADD's first input (+ 0)
    cases.append(Case("Convert vector->float", "conv_vec_float", "ShaderNodeMath",
                      "vector_to_float", [], ["x", "y", "z"], [("Value", 1)], p,
                      props={"operation": "ADD"}, inputs={"#1": 0.0}, bind={"#0": "xyz"}))
    # colour -> float: the Attribute's Color into Math ADD's first input
    cases.append(Case("Convert color->float", "conv_col_float", "ShaderNodeMath",
                      "color_to_float", [], ["x", "y", "z"], [("Value", 1)], p,
                      props={"operation": "ADD"}, inputs={"#1": 0.0}, exec_code=ATTR_COLOR))
    # float -> colour: a float into Gamma's Color (gamma 1); float -> vector into Vector Math ADD
    cases.append(Case("Convert float->color", "conv_float_col", "ShaderNodeGamma",
                      "float_to_v3", [], ["x"], [("Color", 3)], p, inputs={"Gamma": 1.0},
                      bind={"Color": "x"}))
    cases.append(Case("Convert float->vector", "conv_float_vec", "ShaderNodeVectorMath",
                      "float_to_v3", [], ["x"], [("Vector", 3)], p,
                      props={"operation": "ADD"}, inputs={"#1": [0.0, 0.0, 0.0]},
                      bind={"#0": "x"}))
    # colour -> vector: the Attribute's Color into Vector Math ADD (+ 0)
    cases.append(Case("Convert color->vector", "conv_col_vec", "ShaderNodeVectorMath",
                      "identity3", [], ["x", "y", "z"], [("Vector", 3)], p,
                      props={"operation": "ADD"}, inputs={"#1": [0.0, 0.0, 0.0]},
                      exec_code=ATTR_COLOR))


def all_cases(work):
    cases = []
    build_math(cases)
    build_vector_math(cases)
    build_map_range(cases)
    build_clamp(cases)
    build_mapping(cases)
    build_mix(cases)
    build_ramp(cases)
    build_curves(cases, work)
    build_color_nodes(cases)
    build_conversions(cases)
    return cases


# --------------------------------------------------------------------------- running

def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.stdout.write(r.stdout[-6000:])
        raise SystemExit("conv_nodes: failed (%d): %s" % (r.returncode, " ".join(cmd)))
    return r.stdout


def write_eval_input(cases, path):
    with open(path, "w") as f:
        for c in cases:
            params = c.params
            if c.table_file is not None:
                with open(c.table_file) as tf:
                    t = json.load(tf)
                extr = 1 if "extrapolated" in c.id else 0
                if c.kind.endswith("_points"):
                    kind = {"rgb": 0, "vec": 1, "flo": 2}[c.kind[:3]]
                    params = [kind, 1 if t["use_clip"] else 0] + t["clip"] + [extr]
                    handle = {"AUTO": 0, "AUTO_CLAMPED": 1, "VECTOR": 2}
                    for curve in t["points"]:
                        params.append(len(curve))
                        for x, y, h in curve:
                            params += [x, y, handle[h]]
                else:
                    params = [t["min_x"], t["max_x"], extr] + t["table"]
            rows = c.rows()
            nout = sum(k for _, k in c.outputs)
            if c.kind == "vector_math":
                nout = 4
            if c.kind == "ramp":
                nout = 4
            f.write("case %s %s %d %d %d %d\n" % (c.id, c.kind, len(params), rows.shape[1], nout,
                                                 len(rows)))
            f.write(" ".join(repr(float(F32(x))) for x in params) + "\n")
            for r in rows:
                f.write(" ".join(repr(float(x)) for x in r) + "\n")


def read_eval_output(path):
    out = {}
    with open(path) as f:
        lines = f.read().split("\n")
    i = 0
    while i < len(lines):
        if not lines[i].strip():
            i += 1
            continue
        _, cid, n, k = lines[i].split()
        n, k = int(n), int(k)
        vals = np.asarray([[float(v) for v in lines[i + 1 + j].split()] for j in range(n)],
                          np.float64).reshape(n, k).astype(F32)
        out[cid] = vals
        i += 1 + n
    return out


def ours_for(c, vals):
    """Our values for each of the case's outputs, in the oracle's shapes."""
    res = {}
    if c.kind == "vector_math":
        o = c.outputs[0][0]
        res[o] = vals[:, 3] if o == "Value" else vals[:, :3]
        return res
    if c.kind == "ramp":
        return {"Color": vals[:, :3], "Alpha": vals[:, 3]}
    if c.kind in ("separate_color", "identity3") and len(c.outputs) == 3:
        for j, (o, _) in enumerate(c.outputs):
            res[o] = vals[:, j]
        return res
    o, k = c.outputs[0]
    res[o] = vals[:, 0] if k == 1 else vals[:, :3]
    return res


def compare(ref, ours):
    ref = np.asarray(ref, np.float64)
    ours = np.asarray(ours, np.float64)
    both_nan = np.isnan(ref) & np.isnan(ours)
    same_inf = np.isinf(ref) & (ref == ours)
    d = np.abs(ours - ref)
    d[both_nan | same_inf] = 0.0
    d[np.isnan(d)] = np.inf
    scale = np.maximum(1.0, np.abs(np.where(np.isfinite(ref), ref, 0.0)))
    return d, d / scale


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--blender", default="blender")
    ap.add_argument("--eval", required=True, help="the conv_nodes_eval program")
    ap.add_argument("--oracle", required=True, help="tests/blender/node_oracle.py")
    ap.add_argument("--work", required=True)
    ap.add_argument("--only", default=None, help="only the cases whose id starts so")
    ap.add_argument("--tol", type=float, default=1e-4)
    ap.add_argument("--cpu-kernel", default="auto",
                    help="Cycles' CPU kernel for the oracle (node_oracle.py --cpu-kernel)")
    ap.add_argument("--markdown", default=None,
                    help="also write the agreement per node (a Markdown table) here")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    work = os.path.abspath(args.work)

    cases = all_cases(work)
    if args.only:
        cases = [c for c in cases if c.id.startswith(args.only)]
    spec = os.path.join(work, "cases.json")
    with open(spec, "w") as f:
        json.dump({"cases": [c.spec() for c in cases]}, f)
    npz = os.path.join(work, "blender.npz")
    out = run([args.blender, "-b", "--factory-startup", "--python-exit-code", "1",
               "-P", args.oracle, "--", "--spec", spec, "--out", npz, "--cpu-kernel", args.cpu_kernel])
    for line in out.splitlines():
        if line.startswith("node_oracle:"):
            print(line)
    ref = np.load(npz)
    ein = os.path.join(work, "eval_in.txt")
    eout = os.path.join(work, "eval_out.txt")
    write_eval_input(cases, ein)
    run([args.eval, ein, eout])
    ours = read_eval_output(eout)

    groups = {}
    order = []
    for c in cases:
        mine = ours_for(c, ours[c.id])
        for o, _ in c.outputs:
            d, s = compare(ref[c.id + "/" + o], mine[o])
            if d.ndim == 2:
                dmax_row, smax_row = d.max(1), s.max(1)
            else:
                dmax_row, smax_row = d, s
            g = groups.get(c.group)
            if g is None:
                g = groups[c.group] = {"cases": set(), "values": 0, "maxd": 0.0, "maxs": 0.0,
                                       "worst": None, "bad": 0}
                order.append(c.group)
            g["cases"].add(c.id)
            g["values"] += d.size
            g["bad"] += int((s > args.tol).sum())
            i = int(np.argmax(smax_row))
            if smax_row[i] >= g["maxs"]:
                g["maxs"] = float(smax_row[i])
                g["worst"] = (c.id, o, c.points[i].tolist(),
                              np.asarray(ref[c.id + "/" + o])[i].tolist(),
                              np.asarray(mine[o])[i].tolist())
            g["maxd"] = max(g["maxd"], float(dmax_row.max()))
    failed = 0
    print("%-44s %5s %7s %11s %11s  %s" % ("node / mode", "cases", "values", "max|diff|",
                                          "max scaled", "worst case (id output point: "
                                          "blender / ours)"))
    for name in order:
        g = groups[name]
        w = g["worst"]
        flag = "" if g["bad"] == 0 else "  FAIL (%d values)" % g["bad"]
        failed += g["bad"] > 0
        print("%-44s %5d %7d %11.3g %11.3g  %s %s %s: %s / %s%s" % (
            name, len(g["cases"]), g["values"], g["maxd"], g["maxs"], w[0], w[1],
            fmt(w[2]), fmt(w[3]), fmt(w[4]), flag))
    if args.markdown:
        write_markdown(args.markdown, order, groups)
    print("conv_nodes: %d node/mode groups, %d cases, %d values; %d groups disagree (tolerance "
          "%g, scaled by max(1, |blender|))" % (len(order), len(cases),
                                                sum(g["values"] for g in groups.values()),
                                                failed, args.tol))
    return 1 if failed else 0


def write_markdown(path, order, groups):
    """One row per node: its modes, cases, values, max |diff| and max scaled difference."""
    nodes, norder = {}, []
    for name in order:
        node, _, mode = name.partition(" ")
        if node not in nodes:
            nodes[node] = []
            norder.append(node)
        nodes[node].append((mode, groups[name]))
    lines = ["| node | modes | cases | values | max abs diff | max scaled diff | worst mode |",
             "|---|---|---:|---:|---:|---:|---|"]
    for node in norder:
        rows = nodes[node]
        strip = (" clamp_factor", " clamp_result", " use_clamp", " clamp")
        modes = set()
        for m, _ in rows:
            for t in strip:
                m = m.replace(t, "")
            if m:
                modes.add(m.strip("()").replace(" varies", ""))
        modes = sorted(modes)
        ncase = sum(len(g["cases"]) for _, g in rows)
        nval = sum(g["values"] for _, g in rows)
        maxd = max(g["maxd"] for _, g in rows)
        worst = max(rows, key=lambda r: r[1]["maxs"])
        lines.append("| %s | %s | %d | %d | %.2g | %.2g | %s |" % (
            node, ", ".join(modes) if modes else "-", ncase, nval, maxd, worst[1]["maxs"],
            worst[0] or "-"))
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(tmp, path)


def fmt(v):
    if isinstance(v, list):
        return "(" + ", ".join("%.6g" % x for x in v) + ")"
    return "%.6g" % v


if __name__ == "__main__":
    sys.exit(main())

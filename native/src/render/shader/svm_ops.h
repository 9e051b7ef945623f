/*
 * svm_ops.h - the instruction set shared by the compiler (compile.c) and the
 * VM (svm.c).  Internal to render/shader.
 */
#ifndef SP_SHADER_SVM_OPS_H
#define SP_SHADER_SVM_OPS_H

#include "render/shader/compile.h"

typedef enum sp__svm_op {
    /* structure */
    SP__OP_CONVERT = 0,   /* in[0] -> out[0]; ip[0] from type, ip[1] to type */
    SP__OP_MIXW,          /* in[0] fac, in[1] w -> out[0] w(1-fac), out[1] w fac */
    SP__OP_POINT,         /* ip[0]: evaluation point 0 (P), 1 (P + dPdx), 2 (P + dPdy) */
    SP__OP_SET_N,         /* in[0] -> the default normal (register 0) */
    SP__OP_DISP_HEIGHT,   /* dot(in[0], in[1]) -> out[0] */
    /* closures (weight operand in .weight) */
    SP__OP_PRINCIPLED,
    SP__OP_DIFFUSE,
    SP__OP_GLOSSY,
    SP__OP_ANISOTROPIC,
    SP__OP_GLASS,
    SP__OP_REFRACTION,
    SP__OP_TRANSPARENT,
    SP__OP_TRANSLUCENT,
    SP__OP_EMISSION,
    SP__OP_VELVET,
    SP__OP_SUBSURFACE,
    SP__OP_HOLDOUT,
    /* inputs */
    SP__OP_TEXCOORD,
    SP__OP_GEOMETRY,
    SP__OP_LAYER_WEIGHT,
    SP__OP_FRESNEL,
    SP__OP_LIGHT_PATH,
    SP__OP_ATTRIBUTE,     /* ip[0]: 0 UV */
    SP__OP_TANGENT,       /* ip[0]: 0 radial, 1 UV map; ip[1] axis 0 X 1 Y 2 Z */
    SP__OP_OBJECT_INFO,
    SP__OP_UVMAP,
    /* textures */
    SP__OP_TEX_IMAGE,     /* data: image index */
    SP__OP_TEX_NOISE,
    SP__OP_TEX_VORONOI,
    SP__OP_TEX_MUSGRAVE,
    SP__OP_TEX_WAVE,
    SP__OP_TEX_MAGIC,
    SP__OP_TEX_BRICK,
    SP__OP_TEX_CHECKER,
    SP__OP_TEX_GRADIENT,
    SP__OP_TEX_WHITE_NOISE,
    /* converters and colour */
    SP__OP_MATH,
    SP__OP_VECTOR_MATH,
    SP__OP_MIX_RGB,
    SP__OP_MIX,
    SP__OP_COLOR_RAMP,    /* data: ramp index */
    SP__OP_RGB_CURVE,     /* data: curve index */
    SP__OP_VECTOR_CURVE,
    SP__OP_FLOAT_CURVE,
    SP__OP_MAP_RANGE,
    SP__OP_CLAMP,
    SP__OP_SEPARATE_RGB,
    SP__OP_COMBINE_RGB,
    SP__OP_SEPARATE_HSV,
    SP__OP_COMBINE_HSV,
    SP__OP_SEPARATE_XYZ,
    SP__OP_COMBINE_XYZ,
    SP__OP_SEPARATE_COLOR,
    SP__OP_COMBINE_COLOR,
    SP__OP_HUE_SAT,
    SP__OP_BRIGHT_CONTRAST,
    SP__OP_GAMMA,
    SP__OP_INVERT,
    SP__OP_RGB_TO_BW,
    SP__OP_BLACKBODY,
    SP__OP_WAVELENGTH,
    SP__OP_MAPPING,
    /* vector */
    SP__OP_BUMP,          /* in[2] centre height, in[4] at dPdx, in[5] at dPdy */
    SP__OP_NORMAL_MAP,    /* ip[0] space */
    SP__OP_DISPLACEMENT,  /* ip[0] 0 object 1 world */
    SP__OP_VECTOR_TRANSFORM,
    SP__OP_COUNT
} sp__svm_op;

/* Run one pure instruction (no shading point: converters, colour nodes,
 * procedural textures) on registers r with constants k: constant folding. */
void sp__svm_run_pure(const sp__program *p, const sp__svm_insn *ins, float *r, const float *k);

#endif

/*
 * compile.c - shader graph to register program (compile.h).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "render/shader/compile.h"
#include "render/shader/node_color.h"
#include "render/shader/node_math.h"
#include "render/shader/svm_ops.h"
#include "render/shader/tex_procedural.h"

/* Evaluation contexts: 0 the surface at P, 1 and 2 the surface at the bump
 * offsets, 3..5 the displacement at P and its offsets.  Point = ctx % 3. */
#define NCTX 6
#define REG_N 0 /* registers 0..2: the default normal */

typedef struct op_info {
    const char *type;
    sp__svm_op op;
    int pure;
} op_info;

static const op_info ops[] = {
    {"AddShader", SP__OP_COUNT, 0},
    {"Attribute", SP__OP_ATTRIBUTE, 0},
    {"Blackbody", SP__OP_BLACKBODY, 1},
    {"BrightContrast", SP__OP_BRIGHT_CONTRAST, 1},
    {"BsdfAnisotropic", SP__OP_ANISOTROPIC, 0},
    {"BsdfDiffuse", SP__OP_DIFFUSE, 0},
    {"BsdfGlass", SP__OP_GLASS, 0},
    {"BsdfGlossy", SP__OP_GLOSSY, 0},
    {"BsdfPrincipled", SP__OP_PRINCIPLED, 0},
    {"BsdfRefraction", SP__OP_REFRACTION, 0},
    {"BsdfTranslucent", SP__OP_TRANSLUCENT, 0},
    {"BsdfTransparent", SP__OP_TRANSPARENT, 0},
    {"BsdfVelvet", SP__OP_VELVET, 0},
    {"Bump", SP__OP_BUMP, 0},
    {"Clamp", SP__OP_CLAMP, 1},
    {"CombineColor", SP__OP_COMBINE_COLOR, 1},
    {"CombineHSV", SP__OP_COMBINE_HSV, 1},
    {"CombineRGB", SP__OP_COMBINE_RGB, 1},
    {"CombineXYZ", SP__OP_COMBINE_XYZ, 1},
    {"Displacement", SP__OP_DISPLACEMENT, 0},
    {"Emission", SP__OP_EMISSION, 0},
    {"FloatCurve", SP__OP_FLOAT_CURVE, 1},
    {"Fresnel", SP__OP_FRESNEL, 0},
    {"Gamma", SP__OP_GAMMA, 1},
    {"Holdout", SP__OP_HOLDOUT, 0},
    {"HueSaturation", SP__OP_HUE_SAT, 1},
    {"Invert", SP__OP_INVERT, 1},
    {"LayerWeight", SP__OP_LAYER_WEIGHT, 0},
    {"LightPath", SP__OP_LIGHT_PATH, 0},
    {"MapRange", SP__OP_MAP_RANGE, 1},
    {"Mapping", SP__OP_MAPPING, 1},
    {"Math", SP__OP_MATH, 1},
    {"Mix", SP__OP_MIX, 1},
    {"MixRGB", SP__OP_MIX_RGB, 1},
    {"MixShader", SP__OP_COUNT, 0},
    {"NewGeometry", SP__OP_GEOMETRY, 0},
    {"NormalMap", SP__OP_NORMAL_MAP, 0},
    {"ObjectInfo", SP__OP_OBJECT_INFO, 0},
    {"RGB", SP__OP_COUNT, 0},
    {"RGBCurve", SP__OP_RGB_CURVE, 1},
    {"RGBToBW", SP__OP_RGB_TO_BW, 1},
    {"SeparateColor", SP__OP_SEPARATE_COLOR, 1},
    {"SeparateHSV", SP__OP_SEPARATE_HSV, 1},
    {"SeparateRGB", SP__OP_SEPARATE_RGB, 1},
    {"SeparateXYZ", SP__OP_SEPARATE_XYZ, 1},
    {"SubsurfaceScattering", SP__OP_SUBSURFACE, 0},
    {"Tangent", SP__OP_TANGENT, 0},
    {"TexBrick", SP__OP_TEX_BRICK, 1},
    {"TexChecker", SP__OP_TEX_CHECKER, 1},
    {"TexCoord", SP__OP_TEXCOORD, 0},
    {"TexGradient", SP__OP_TEX_GRADIENT, 1},
    {"TexImage", SP__OP_TEX_IMAGE, 0},
    {"TexMagic", SP__OP_TEX_MAGIC, 1},
    {"TexMusgrave", SP__OP_TEX_MUSGRAVE, 1},
    {"TexNoise", SP__OP_TEX_NOISE, 1},
    {"TexVoronoi", SP__OP_TEX_VORONOI, 1},
    {"TexWave", SP__OP_TEX_WAVE, 1},
    {"TexWhiteNoise", SP__OP_TEX_WHITE_NOISE, 1},
    {"UVMap", SP__OP_UVMAP, 0},
    {"Value", SP__OP_COUNT, 0},
    {"ValToRGB", SP__OP_COLOR_RAMP, 1},
    {"VectorCurve", SP__OP_VECTOR_CURVE, 1},
    {"VectorMath", SP__OP_VECTOR_MATH, 1},
    {"VectorTransform", SP__OP_VECTOR_TRANSFORM, 0},
    {"Wavelength", SP__OP_WAVELENGTH, 1},
};

static const op_info *find_op(const char *type)
{
    for (size_t i = 0; i < sizeof ops / sizeof *ops; i++)
        if (strcmp(ops[i].type, type) == 0)
            return &ops[i];
    return NULL;
}

typedef struct comp {
    const sp__graph *g;
    const char *mat;
    sp_diagnostics *diag;
    int errors, oom;
    sp__program *p;
    size_t code_cap, const_cap, image_cap;
    uint16_t *inconst;        /* [node][input]: the constant of an unlinked input */
    size_t nn;                /* nodes + 1 (the implicit texture coordinate) */
    uint16_t *memo;           /* [ctx][node][out] operand, SP__SVM_NONE: not yet */
    unsigned char *done;      /* [ctx][node] */
    unsigned char *taint;     /* [ctx][node]: an exposed value flows in */
    int point;                /* the evaluation point the code is at */
} comp;

static void cerr(comp *C, int line, const char *fmt, ...) SP__PRINTF(3, 4);
static void cerr(comp *C, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *msg = sp__vasprintf(fmt, ap);
    va_end(ap);
    C->errors++;
    if (!msg || sp_diagnostics_add(C->diag, C->g->file, line, msg) != SP_OK)
        C->oom = 1;
    free(msg);
}

static uint16_t *memo_at(comp *C, int ctx, size_t node)
{
    return &C->memo[((size_t)ctx * C->nn + node) * SP__SVM_MAX_OUT];
}

static sp__svm_insn *emit(comp *C, sp__svm_op op, size_t node)
{
    sp__program *p = C->p;
    if (sp__grow((void **)&p->code, &C->code_cap, p->code_count + 1, sizeof *p->code) != SP_OK) {
        C->oom = 1;
        return NULL;
    }
    sp__svm_insn *in = &p->code[p->code_count++];
    memset(in, 0, sizeof *in);
    in->op = (uint16_t)op;
    in->node = (uint16_t)node;
    for (int i = 0; i < SP__SVM_MAX_IN; i++)
        in->in[i] = SP__SVM_NONE;
    for (int i = 0; i < SP__SVM_MAX_OUT; i++)
        in->out[i] = SP__SVM_NONE;
    in->weight = SP__SVM_NONE;
    in->data = -1;
    return in;
}

/* n floats of constants; returns the operand. */
static uint16_t add_const(comp *C, const float *v, int n)
{
    sp__program *p = C->p;
    if (p->constant_count + (size_t)n >= SP__SVM_CONST ||
        sp__grow((void **)&p->constants, &C->const_cap, p->constant_count + (size_t)n,
                 sizeof *p->constants) != SP_OK) {
        C->oom = 1;
        return SP__SVM_CONST;
    }
    uint16_t at = (uint16_t)p->constant_count;
    memcpy(p->constants + at, v, (size_t)n * sizeof *v);
    p->constant_count += (size_t)n;
    return (uint16_t)(SP__SVM_CONST | at);
}

static uint16_t add_regs(comp *C, int n)
{
    sp__program *p = C->p;
    if ((int)p->reg_count + n > SP__SVM_MAX_REGS) {
        if (!C->errors)
            cerr(C, C->g->line, "material '%s': the graph needs more than %d registers", C->mat,
                 SP__SVM_MAX_REGS);
        C->errors++;
        return 0;
    }
    uint16_t at = p->reg_count;
    p->reg_count = (uint16_t)(p->reg_count + n);
    return at;
}

static void set_point(comp *C, int point)
{
    if (C->point == point)
        return;
    sp__svm_insn *in = emit(C, SP__OP_POINT, 0);
    if (in)
        in->ip[0] = point;
    C->point = point;
}

/* A conversion of operand o from type a to type b. */
static uint16_t convert(comp *C, uint16_t o, sp__socket_type a, sp__socket_type b)
{
    if (a == b || o == SP__SVM_NONE)
        return o;
    if ((a == SP__SOCK_VECTOR && b == SP__SOCK_COLOR) || (a == SP__SOCK_COLOR && b == SP__SOCK_VECTOR)) {
        if (a == SP__SOCK_COLOR)
            return o; /* the first three floats */
    }
    int n = sp__socket_type_size(b);
    sp__svm_insn tmp;
    memset(&tmp, 0, sizeof tmp);
    tmp.op = SP__OP_CONVERT;
    tmp.in[0] = o;
    tmp.ip[0] = (int)a;
    tmp.ip[1] = (int)b;
    if (o & SP__SVM_CONST) { /* fold */
        float r[8] = {0};
        tmp.out[0] = 0;
        tmp.in[0] = o;
        sp__svm_run_pure(C->p, &tmp, r, C->p->constants);
        return add_const(C, r, n);
    }
    sp__svm_insn *in = emit(C, SP__OP_CONVERT, 0);
    if (!in)
        return SP__SVM_NONE;
    in->in[0] = o;
    in->ip[0] = (int)a;
    in->ip[1] = (int)b;
    in->out[0] = add_regs(C, n);
    return in->out[0];
}

static long expose_of_input(const sp__graph *g, size_t node, int sock, int is_output)
{
    for (size_t i = 0; i < g->expose_count; i++)
        if (g->exposes[i].node == node && g->exposes[i].socket == sock &&
            g->exposes[i].is_output == is_output)
            return (long)i;
    return -1;
}

static void emit_node(comp *C, int ctx, size_t n);

/* The implicit Texture Coordinate of unlinked texture vectors. */
static uint16_t implicit_texcoord(comp *C, int ctx, int uv)
{
    size_t v = C->nn - 1;
    uint16_t *m = memo_at(C, ctx, v);
    if (!C->done[(size_t)ctx * C->nn + v]) {
        C->done[(size_t)ctx * C->nn + v] = 1;
        sp__svm_insn *in = emit(C, SP__OP_TEXCOORD, 0);
        if (!in)
            return SP__SVM_NONE;
        m[0] = in->out[0] = add_regs(C, 3); /* Generated */
        m[2] = in->out[2] = add_regs(C, 3); /* UV */
    }
    if (uv)
        C->p->uses_uv = 1;
    return m[uv ? 2 : 0];
}

/* The operand of input `sock` of node n, as type `want`; *taint |= 1 when an
 * exposed value flows in. */
static uint16_t operand(comp *C, int ctx, size_t n, int sock, int *taint)
{
    const sp__graph *g = C->g;
    const sp__graph_node *node = &g->nodes[n];
    const sp__socket_def *sd = &node->def->inputs[sock];
    const sp__graph_link *l = sp__graph_input_link(g, n, sock);
    if (l) {
        emit_node(C, ctx, l->from_node);
        if (C->oom)
            return SP__SVM_NONE;
        *taint |= C->taint[(size_t)ctx * C->nn + l->from_node];
        uint16_t o = memo_at(C, ctx, l->from_node)[l->from_socket];
        sp__socket_type ft = g->nodes[l->from_node].def->outputs[l->from_socket].type;
        return convert(C, o, ft, sd->type);
    }
    const char *type = node->def->type;
    if (sd->type == SP__SOCK_VECTOR &&
        (strcmp(sd->id, "Normal") == 0 || strcmp(sd->id, "Clearcoat Normal") == 0))
        return REG_N;
    if (sd->type == SP__SOCK_VECTOR && strcmp(sd->id, "Tangent") == 0 &&
        (node->def->flags & SP__NODE_CLOSURE))
        return SP__SVM_NONE; /* the default tangent */
    if (sd->type == SP__SOCK_VECTOR && strcmp(sd->id, "Vector") == 0 && strncmp(type, "Tex", 3) == 0)
        return implicit_texcoord(C, ctx, strcmp(type, "TexImage") == 0);
    long x = expose_of_input(g, n, sock, 0);
    uint16_t *ic = &C->inconst[n * SP__SVM_MAX_IN + (size_t)sock];
    if (*ic != SP__SVM_NONE) { /* the same input in another context */
        if (x >= 0)
            *taint = 1;
        return *ic;
    }
    float v[4];
    sp__graph_input_value(g, n, sock, v);
    int size = sp__socket_type_size(sd->type);
    uint16_t o = *ic = add_const(C, v, size ? size : 1);
    if (x >= 0) {
        C->p->expose_const[x] = (uint16_t)(o & ~SP__SVM_CONST);
        C->p->expose_size[x] = size;
        *taint = 1;
    }
    return o;
}

static const char *prop(const sp__graph_node *n, const char *name)
{
    for (size_t i = 0; i < n->prop_count; i++)
        if (strcmp(n->props[i].name, name) == 0)
            return n->props[i].value;
    int k = sp__graph_node_prop(n->def, name);
    return k >= 0 ? n->def->props[k].def : "";
}

typedef int (*parse_fn)(const char *, int *);

/* Parse prop `name` of node n with fn into *out; an error when it fails. */
static void parse_prop(comp *C, const sp__graph_node *n, const char *name, parse_fn fn, int *out)
{
    const char *v = prop(n, name);
    if (fn(v, out) != 0)
        cerr(C, n->line, "node '%s' (%s): %s '%s' is not supported by the renderer", n->id,
             n->def->type, name, v);
}

static int parse_bool(const char *v, int *out)
{
    *out = strcmp(v, "1") == 0;
    return 0;
}

static int parse_dist(const char *v, int *out)
{
    if (strcmp(v, "GGX") == 0)
        *out = 0;
    else if (strcmp(v, "MULTI_GGX") == 0)
        *out = 3; /* Multiscatter GGX (render/shader/microfacet_multi.h) */
    else if (strcmp(v, "BECKMANN") == 0)
        *out = 1;
    else if (strcmp(v, "SHARP") == 0)
        *out = 2;
    else
        return -1; /* ASHIKHMIN_SHIRLEY */
    return 0;
}

static int parse_int(const char *v, int *out)
{
    int64_t x;
    if (sp__parse_int64(v, &x) != 0)
        return -1;
    *out = (int)x;
    return 0;
}

static int parse_normal_space(const char *v, int *out)
{
    static const char *const s[] = {"TANGENT", "OBJECT", "WORLD", "BLENDER_OBJECT", "BLENDER_WORLD"};
    for (int i = 0; i < 5; i++)
        if (strcmp(v, s[i]) == 0) {
            *out = i;
            return 0;
        }
    return -1;
}

static int parse_space3(const char *v, int *out)
{
    static const char *const s[] = {"WORLD", "OBJECT", "CAMERA"};
    for (int i = 0; i < 3; i++)
        if (strcmp(v, s[i]) == 0) {
            *out = i;
            return 0;
        }
    return -1;
}

static int parse_vtype(const char *v, int *out)
{
    static const char *const s[] = {"POINT", "VECTOR", "NORMAL"};
    for (int i = 0; i < 3; i++)
        if (strcmp(v, s[i]) == 0) {
            *out = i;
            return 0;
        }
    return -1;
}

static int parse_xyz(const char *v, int *out)
{
    if (!v[0] || v[1] || v[0] < 'X' || v[0] > 'Z')
        return -1;
    *out = v[0] - 'X';
    return 0;
}

/* Props of node n into the instruction. */
static void node_props(comp *C, const sp__graph_node *n, sp__svm_insn *in, int *ok_pure)
{
    sp__program *p = C->p;
    switch ((sp__svm_op)in->op) {
    case SP__OP_GLOSSY: case SP__OP_ANISOTROPIC: case SP__OP_GLASS: case SP__OP_REFRACTION:
    case SP__OP_PRINCIPLED:
        parse_prop(C, n, "distribution", parse_dist, &in->ip[0]);
        break;
    case SP__OP_ATTRIBUTE: {
        /* synthpipe meshes carry one UV map and at most one colour
         * attribute (docs/format-mesh.md): the UV map's names read the UV
         * map, any other name the colour attribute (the exporter checks that
         * the name is the mesh's colour attribute) */
        const char *name = prop(n, "attribute_name");
        const char *at = prop(n, "attribute_type");
        if (strcmp(at, "GEOMETRY") != 0)
            cerr(C, n->line, "node '%s' (Attribute): attribute type %s is not available "
                 "(only GEOMETRY: the mesh's UV map and colour attribute)", n->id, at);
        if (name[0] == 0 || strcmp(name, "UVMap") == 0 || strcmp(name, "uv") == 0) {
            p->uses_uv = 1;
        } else {
            in->ip[0] = 1;
            p->uses_color = 1;
        }
        break;
    }
    case SP__OP_TANGENT: {
        const char *dt = prop(n, "direction_type");
        in->ip[0] = strcmp(dt, "UV_MAP") == 0;
        parse_prop(C, n, "axis", parse_xyz, &in->ip[1]);
        if (in->ip[0])
            p->uses_uv = p->uses_tangent = 1;
        break;
    }
    case SP__OP_UVMAP:
        p->uses_uv = 1;
        break;
    case SP__OP_TEX_IMAGE: {
        /* the registry accepts only these items */
        static const char *const interp[] = {"Linear", "Closest", "Cubic", "Smart", NULL};
        static const char *const ext[] = {"REPEAT", "EXTEND", "CLIP", "MIRROR", NULL};
        static const char *const proj[] = {"FLAT", "BOX", "SPHERE", "TUBE", NULL};
        const char *vi = prop(n, "interpolation"), *ve = prop(n, "extension"),
                   *vp = prop(n, "projection");
        for (int k = 0; interp[k]; k++)
            if (strcmp(vi, interp[k]) == 0)
                in->ip[0] = k == 3 ? 2 : k; /* Smart is Cubic on Cycles' CPU */
        for (int k = 0; ext[k]; k++)
            if (strcmp(ve, ext[k]) == 0)
                in->ip[1] = k;
        for (int k = 0; proj[k]; k++)
            if (strcmp(vp, proj[k]) == 0)
                in->ip[2] = k;
        double blend = 0;
        in->fp[0] = sp__parse_double(prop(n, "projection_blend"), &blend) == 0 ? (float)blend : 0;
        if (sp__grow((void **)&p->images, &C->image_cap, p->image_count + 1, sizeof *p->images) !=
            SP_OK) {
            C->oom = 1;
            break;
        }
        sp__svm_image *im = &p->images[p->image_count];
        im->file = sp__strdup(n->image->file);
        im->colorspace = (int)n->image->colorspace;
        if (!im->file)
            C->oom = 1;
        in->data = (int32_t)p->image_count++;
        break;
    }
    case SP__OP_TEX_NOISE:
        parse_prop(C, n, "noise_dimensions", sp__svm_noise_dimensions_parse, &in->ip[0]);
        break;
    case SP__OP_TEX_WHITE_NOISE:
        parse_prop(C, n, "noise_dimensions", sp__svm_white_noise_dimensions_parse, &in->ip[0]);
        break;
    case SP__OP_TEX_VORONOI:
        parse_prop(C, n, "voronoi_dimensions", sp__svm_voronoi_dimensions_parse, &in->ip[0]);
        parse_prop(C, n, "feature", sp__svm_voronoi_feature_parse, &in->ip[1]);
        parse_prop(C, n, "distance", sp__svm_voronoi_distance_parse, &in->ip[2]);
        break;
    case SP__OP_TEX_MUSGRAVE:
        parse_prop(C, n, "musgrave_dimensions", sp__svm_musgrave_dimensions_parse, &in->ip[0]);
        parse_prop(C, n, "musgrave_type", sp__svm_musgrave_type_parse, &in->ip[1]);
        break;
    case SP__OP_TEX_WAVE:
        parse_prop(C, n, "wave_type", sp__svm_wave_type_parse, &in->ip[0]);
        parse_prop(C, n, "bands_direction", sp__svm_wave_bands_direction_parse, &in->ip[1]);
        parse_prop(C, n, "rings_direction", sp__svm_wave_rings_direction_parse, &in->ip[2]);
        parse_prop(C, n, "wave_profile", sp__svm_wave_profile_parse, &in->ip[3]);
        break;
    case SP__OP_TEX_MAGIC:
        parse_prop(C, n, "turbulence_depth", parse_int, &in->ip[0]);
        break;
    case SP__OP_TEX_BRICK: {
        parse_prop(C, n, "offset_frequency", parse_int, &in->ip[0]);
        parse_prop(C, n, "squash_frequency", parse_int, &in->ip[1]);
        double d;
        in->fp[0] = sp__parse_double(prop(n, "offset"), &d) == 0 ? (float)d : 0.5f;
        in->fp[1] = sp__parse_double(prop(n, "squash"), &d) == 0 ? (float)d : 1.0f;
        break;
    }
    case SP__OP_TEX_GRADIENT:
        parse_prop(C, n, "gradient_type", sp__svm_gradient_type_parse, &in->ip[0]);
        break;
    case SP__OP_MATH:
        parse_prop(C, n, "operation", sp__svm_math_operation_parse, &in->ip[0]);
        parse_prop(C, n, "use_clamp", parse_bool, &in->ip[1]);
        break;
    case SP__OP_VECTOR_MATH:
        parse_prop(C, n, "operation", sp__svm_vector_math_operation_parse, &in->ip[0]);
        break;
    case SP__OP_MIX_RGB:
        parse_prop(C, n, "blend_type", sp__svm_mix_blend_type_parse, &in->ip[0]);
        parse_prop(C, n, "use_clamp", parse_bool, &in->ip[1]);
        break;
    case SP__OP_MIX:
        parse_prop(C, n, "data_type", sp__svm_mix_data_type_parse, &in->ip[0]);
        parse_prop(C, n, "factor_mode", sp__svm_mix_factor_mode_parse, &in->ip[1]);
        parse_prop(C, n, "blend_type", sp__svm_mix_blend_type_parse, &in->ip[2]);
        parse_prop(C, n, "clamp_factor", parse_bool, &in->ip[3]);
        parse_prop(C, n, "clamp_result", parse_bool, &in->ip[4]);
        break;
    case SP__OP_COLOR_RAMP: {
        const sp__graph_ramp *r = n->ramp;
        sp__svm_colorband band;
        memset(&band, 0, sizeof band);
        int v;
        if (sp__svm_ramp_interpolation_parse(r->interpolation, &v) == 0)
            band.interpolation = (sp__svm_ramp_interpolation)v;
        else
            cerr(C, n->line, "node '%s' (ValToRGB): interpolation '%s' is not supported", n->id,
                 r->interpolation);
        if (sp__svm_ramp_color_mode_parse(r->color_mode, &v) == 0)
            band.color_mode = (sp__svm_ramp_color_mode)v;
        if (sp__svm_ramp_hue_interpolation_parse(r->hue_interpolation, &v) == 0)
            band.hue_interpolation = (sp__svm_ramp_hue_interpolation)v;
        if (r->stop_count > SP__SVM_RAMP_MAX_STOPS)
            cerr(C, n->line, "node '%s' (ValToRGB): %zu stops (at most %d)", n->id, r->stop_count,
                 SP__SVM_RAMP_MAX_STOPS);
        band.stop_count = (int)(r->stop_count < SP__SVM_RAMP_MAX_STOPS ? r->stop_count
                                                                       : SP__SVM_RAMP_MAX_STOPS);
        for (int i = 0; i < band.stop_count; i++) {
            band.stops[i].position = r->stops[i].position;
            memcpy(band.stops[i].color, r->stops[i].color, sizeof band.stops[i].color);
        }
        size_t cap = p->ramp_count;
        if (sp__grow((void **)&p->ramps, &cap, p->ramp_count + 1, sizeof *p->ramps) != SP_OK) {
            C->oom = 1;
            break;
        }
        sp__svm_ramp_table_build(&band, &p->ramps[p->ramp_count]);
        in->data = (int32_t)p->ramp_count++;
        break;
    }
    case SP__OP_RGB_CURVE: case SP__OP_VECTOR_CURVE: case SP__OP_FLOAT_CURVE: {
        const sp__graph_curve *c = n->curve;
        size_t cap = p->curve_count;
        if (sp__grow((void **)&p->curves, &cap, p->curve_count + 1, sizeof *p->curves) != SP_OK) {
            C->oom = 1;
            break;
        }
        sp__svm_curve_table *ct = &p->curves[p->curve_count];
        if (c->values) { /* the exporter's table */
            ct->min_x = c->min_x;
            ct->max_x = c->max_x;
            ct->extrapolate = c->extrapolate;
            for (int i = 0; i < SP__SVM_RAMP_TABLE_SIZE && i < SP__GRAPH_CURVE_SIZE; i++)
                for (int k = 0; k < 3; k++)
                    ct->values[i][k] = c->values[3 * i + k];
        } else { /* from the control points, as Blender computes the table */
            sp__svm_curve_mapping cm;
            memset(&cm, 0, sizeof cm);
            cm.kind = in->op == SP__OP_RGB_CURVE      ? SP__SVM_CURVE_RGB
                      : in->op == SP__OP_VECTOR_CURVE ? SP__SVM_CURVE_VECTOR
                                                      : SP__SVM_CURVE_FLOAT;
            cm.clip_min_x = c->clip[0];
            cm.clip_min_y = c->clip[1];
            cm.clip_max_x = c->clip[2];
            cm.clip_max_y = c->clip[3];
            cm.use_clip = c->use_clip;
            cm.extrapolate = c->extrapolate;
            sp__svm_curve_point pts[4][SP__SVM_CURVE_MAX_POINTS];
            int bad = 0;
            for (size_t k = 0; k < c->map_count && k < 4; k++) {
                const sp__graph_curve_map *gm = &c->maps[k];
                if (gm->point_count > SP__SVM_CURVE_MAX_POINTS) {
                    bad = 1;
                    break;
                }
                for (size_t j = 0; j < gm->point_count; j++) {
                    int hnd = 0;
                    pts[k][j].x = gm->points[j].x;
                    pts[k][j].y = gm->points[j].y;
                    if (sp__svm_curve_handle_parse(gm->points[j].handle, &hnd) != 0)
                        bad = 1;
                    pts[k][j].handle = (sp__svm_curve_handle)hnd;
                }
                cm.curves[k].point_count = (int)gm->point_count;
                cm.curves[k].points = pts[k];
            }
            if (bad || sp__svm_curve_table_from_mapping(&cm, ct) != 0) {
                cerr(C, n->line, "node '%s' (%s): its curve points cannot make a table (at most "
                     "%d points per curve, x ascending)", n->id, n->def->type,
                     SP__SVM_CURVE_MAX_POINTS);
                break;
            }
        }
        in->data = (int32_t)p->curve_count++;
        break;
    }
    case SP__OP_MAP_RANGE:
        parse_prop(C, n, "interpolation_type", sp__svm_map_range_interpolation_type_parse, &in->ip[0]);
        parse_prop(C, n, "data_type", sp__svm_map_range_data_type_parse, &in->ip[1]);
        parse_prop(C, n, "clamp", parse_bool, &in->ip[2]);
        break;
    case SP__OP_CLAMP:
        parse_prop(C, n, "clamp_type", sp__svm_clamp_type_parse, &in->ip[0]);
        break;
    case SP__OP_SEPARATE_COLOR: case SP__OP_COMBINE_COLOR:
        parse_prop(C, n, "mode", sp__svm_color_mode_parse, &in->ip[0]);
        break;
    case SP__OP_MAPPING:
        parse_prop(C, n, "vector_type", sp__svm_mapping_vector_type_parse, &in->ip[0]);
        break;
    case SP__OP_BUMP:
        parse_prop(C, n, "invert", parse_bool, &in->ip[0]);
        break;
    case SP__OP_NORMAL_MAP:
        parse_prop(C, n, "space", parse_normal_space, &in->ip[0]);
        if (in->ip[0] == 0)
            p->uses_uv = p->uses_tangent = 1;
        break;
    case SP__OP_DISPLACEMENT:
        in->ip[0] = strcmp(prop(n, "space"), "WORLD") == 0;
        break;
    case SP__OP_VECTOR_TRANSFORM:
        parse_prop(C, n, "vector_type", parse_vtype, &in->ip[0]);
        parse_prop(C, n, "convert_from", parse_space3, &in->ip[1]);
        parse_prop(C, n, "convert_to", parse_space3, &in->ip[2]);
        break;
    default:
        break;
    }
    (void)ok_pure;
}

/* Whether output k of node n feeds anything (a link or the displacement). */
static int output_used(const sp__graph *g, size_t n, int k)
{
    if (g->has_displacement && g->displacement_node == n && g->displacement_socket == k)
        return 1;
    for (size_t i = 0; i < g->link_count; i++)
        if (g->links[i].from_node == n && g->links[i].from_socket == k)
            return 1;
    return 0;
}

static void emit_node(comp *C, int ctx, size_t n)
{
    size_t di = (size_t)ctx * C->nn + n;
    if (C->done[di] || C->oom)
        return;
    C->done[di] = 1;
    const sp__graph *g = C->g;
    const sp__graph_node *node = &g->nodes[n];
    const sp__node_def *def = node->def;
    uint16_t *m = memo_at(C, ctx, n);
    if (strcmp(def->type, "Value") == 0 || strcmp(def->type, "RGB") == 0) {
        float v[4];
        memcpy(v, def->outputs[0].def, sizeof v);
        for (size_t i = 0; i < node->output_count; i++)
            memcpy(v, node->outputs[i].v, sizeof v);
        int size = sp__socket_type_size(def->outputs[0].type);
        m[0] = add_const(C, v, size);
        long x = expose_of_input(g, n, 0, 1);
        if (x >= 0) {
            C->p->expose_const[x] = (uint16_t)(m[0] & ~SP__SVM_CONST);
            C->p->expose_size[x] = size;
            C->taint[di] = 1;
        }
        return;
    }
    const op_info *oi = find_op(def->type);
    if (!oi || oi->op == SP__OP_COUNT || (def->flags & SP__NODE_CLOSURE)) {
        cerr(C, node->line, "node '%s' (%s) cannot be used as a value", node->id, def->type);
        return;
    }
    int taint = 0;
    uint16_t ins_in[SP__SVM_MAX_IN];
    for (int i = 0; i < SP__SVM_MAX_IN; i++)
        ins_in[i] = SP__SVM_NONE;
    int bump = oi->op == SP__OP_BUMP;
    if (bump && ctx % 3 != 0) {
        /* a Bump inside the height of a bump: its normal passes through */
        m[0] = operand(C, ctx, n, 3, &taint);
        C->taint[di] = (unsigned char)taint;
        return;
    }
    for (int k = 0; k < def->input_count && k < SP__SVM_MAX_IN; k++)
        ins_in[k] = operand(C, ctx, n, k, &taint);
    if (bump) {
        int base = ctx; /* 0 or 3 */
        set_point(C, 1);
        ins_in[4] = operand(C, base + 1, n, 2, &taint);
        set_point(C, 2);
        ins_in[5] = operand(C, base + 2, n, 2, &taint);
        set_point(C, 0);
    }
    if (C->oom || C->errors)
        return;
    sp__svm_insn tmp;
    memset(&tmp, 0, sizeof tmp);
    tmp.op = (uint16_t)oi->op;
    tmp.node = (uint16_t)n;
    memcpy(tmp.in, ins_in, sizeof tmp.in);
    for (int i = 0; i < SP__SVM_MAX_OUT; i++)
        tmp.out[i] = SP__SVM_NONE;
    tmp.weight = SP__SVM_NONE;
    tmp.data = -1;
    node_props(C, node, &tmp, NULL);
    /* registers only for the outputs something reads (the VM skips the
     * work of unused outputs where it can, e.g. a noise's colour) */
    for (int k = 0; k < def->output_count && k < SP__SVM_MAX_OUT; k++)
        if (output_used(g, n, k))
            tmp.out[k] = add_regs(C, sp__socket_type_size(def->outputs[k].type));
    /* Geometry Pointiness (7) and Random Per Island (8): the mesh's topology */
    if (oi->op == SP__OP_GEOMETRY && (tmp.out[7] != SP__SVM_NONE || tmp.out[8] != SP__SVM_NONE))
        C->p->uses_topology = 1;
    if (C->errors || C->oom)
        return;
    int all_const = 1;
    for (int k = 0; k < def->input_count && k < SP__SVM_MAX_IN; k++)
        if (ins_in[k] != SP__SVM_NONE && !(ins_in[k] & SP__SVM_CONST))
            all_const = 0;
    if (oi->pure && all_const && !taint) {
        /* constant folding: run it now, its outputs become constants */
        float *r = calloc(C->p->reg_count, sizeof *r);
        if (!r) {
            C->oom = 1;
            return;
        }
        sp__svm_run_pure(C->p, &tmp, r, C->p->constants);
        for (int k = 0; k < def->output_count && k < SP__SVM_MAX_OUT; k++)
            if (tmp.out[k] != SP__SVM_NONE)
                m[k] = add_const(C, r + tmp.out[k], sp__socket_type_size(def->outputs[k].type));
        free(r);
        return;
    }
    sp__svm_insn *in = emit(C, oi->op, n);
    if (!in)
        return;
    *in = tmp;
    for (int k = 0; k < def->output_count && k < SP__SVM_MAX_OUT; k++)
        m[k] = tmp.out[k];
    C->taint[di] = (unsigned char)taint;
}

/* The closures under shader output socket `sock` of node n, with weight w. */
static void emit_shader(comp *C, size_t n, uint16_t w, int depth)
{
    const sp__graph *g = C->g;
    const sp__graph_node *node = &g->nodes[n];
    const sp__node_def *def = node->def;
    if (C->oom || C->errors)
        return;
    if (depth > 64) {
        cerr(C, node->line, "material '%s': shader nodes nested too deeply", C->mat);
        return;
    }
    if (w & SP__SVM_CONST) {
        float v = C->p->constants[w & ~SP__SVM_CONST];
        if (!(v > 0))
            return; /* a zero weight: nothing of this branch renders */
    }
    if (strcmp(def->type, "MixShader") == 0 || strcmp(def->type, "AddShader") == 0) {
        int mix = def->type[0] == 'M';
        int s1 = mix ? 1 : 0, s2 = mix ? 2 : 1;
        uint16_t w1 = w, w2 = w;
        if (mix) {
            int taint = 0;
            uint16_t fac = operand(C, 0, n, 0, &taint);
            if ((fac & SP__SVM_CONST) && (w & SP__SVM_CONST)) {
                float f = C->p->constants[fac & ~SP__SVM_CONST];
                float wv = C->p->constants[w & ~SP__SVM_CONST];
                f = f < 0 ? 0 : f > 1 ? 1 : f;
                float a = wv * (1.0f - f), b = wv * f;
                w1 = add_const(C, &a, 1);
                w2 = add_const(C, &b, 1);
            } else {
                sp__svm_insn *in = emit(C, SP__OP_MIXW, n);
                if (!in)
                    return;
                in->in[0] = fac;
                in->in[1] = w;
                in->out[0] = w1 = add_regs(C, 1);
                in->out[1] = w2 = add_regs(C, 1);
            }
        }
        const sp__graph_link *l1 = sp__graph_input_link(g, n, s1);
        const sp__graph_link *l2 = sp__graph_input_link(g, n, s2);
        if (l1)
            emit_shader(C, l1->from_node, w1, depth + 1);
        if (l2)
            emit_shader(C, l2->from_node, w2, depth + 1);
        return;
    }
    const op_info *oi = find_op(def->type);
    if (!oi || oi->op == SP__OP_COUNT) {
        cerr(C, node->line, "node '%s' (%s) is not a closure the renderer knows", node->id,
             def->type);
        return;
    }
    int taint = 0;
    uint16_t ins_in[SP__SVM_MAX_IN];
    for (int k = 0; k < SP__SVM_MAX_IN; k++)
        ins_in[k] = SP__SVM_NONE;
    for (int k = 0; k < def->input_count && k < SP__SVM_MAX_IN; k++)
        if (def->inputs[k].type != SP__SOCK_SHADER)
            ins_in[k] = operand(C, 0, n, k, &taint);
    if (C->oom || C->errors)
        return;
    sp__svm_insn *in = emit(C, oi->op, n);
    if (!in)
        return;
    memcpy(in->in, ins_in, sizeof in->in);
    in->weight = w;
    node_props(C, node, in, NULL);
    if (oi->op == SP__OP_EMISSION || oi->op == SP__OP_PRINCIPLED) {
        /* what emitter sampling weighs the triangles by: a constant
         * emission's colour x strength, or "varies" */
        int ci = oi->op == SP__OP_EMISSION ? 0 : sp__graph_node_input(def, "Emission");
        int si = oi->op == SP__OP_EMISSION ? 1 : sp__graph_node_input(def, "Emission Strength");
        if ((in->in[ci] & SP__SVM_CONST) && (in->in[si] & SP__SVM_CONST) && (w & SP__SVM_CONST)) {
            const float *c = C->p->constants + (in->in[ci] & ~SP__SVM_CONST);
            float s = C->p->constants[in->in[si] & ~SP__SVM_CONST] *
                      C->p->constants[w & ~SP__SVM_CONST];
            for (int k = 0; k < 3; k++)
                if (c[k] * s > 0)
                    C->p->emission_rgb[k] += c[k] * s;
        } else {
            C->p->emission_varies = 1;
        }
        if (oi->op == SP__OP_PRINCIPLED) {
            int ai = sp__graph_node_input(def, "Alpha");
            if (!(in->in[ai] & SP__SVM_CONST) || C->p->constants[in->in[ai] & ~SP__SVM_CONST] < 1.0f)
                C->p->has_transparency = 1;
        }
    }
    if (oi->op == SP__OP_TRANSPARENT)
        C->p->has_transparency = 1;
    if (oi->op == SP__OP_HOLDOUT)
        C->p->has_holdout = 1;
}

sp_status sp__program_compile(const sp__graph *g, const char *material_id, sp_diagnostics *diag,
                              sp__program **out)
{
    *out = NULL;
    comp C;
    memset(&C, 0, sizeof C);
    C.g = g;
    C.mat = material_id;
    C.diag = diag;
    C.nn = g->node_count + 1;
    C.p = calloc(1, sizeof *C.p);
    C.memo = malloc(NCTX * C.nn * SP__SVM_MAX_OUT * sizeof *C.memo);
    C.done = calloc(NCTX * C.nn, 1);
    C.taint = calloc(NCTX * C.nn, 1);
    C.inconst = malloc(C.nn * SP__SVM_MAX_IN * sizeof *C.inconst);
    sp__program *p = C.p;
    if (p) {
        p->expose_count = g->expose_count;
        p->expose_const = malloc((g->expose_count ? g->expose_count : 1) * sizeof *p->expose_const);
        p->expose_size = calloc(g->expose_count ? g->expose_count : 1, sizeof *p->expose_size);
    }
    if (!p || !C.memo || !C.done || !C.taint || !C.inconst || !p->expose_const || !p->expose_size) {
        free(C.inconst);
        free(C.memo);
        free(C.done);
        free(C.taint);
        sp__program_free(p);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < NCTX * C.nn * SP__SVM_MAX_OUT; i++)
        C.memo[i] = SP__SVM_NONE;
    for (size_t i = 0; i < C.nn * SP__SVM_MAX_IN; i++)
        C.inconst[i] = SP__SVM_NONE;
    for (size_t i = 0; i < g->expose_count; i++)
        p->expose_const[i] = SP__SVM_NONE;
    p->reg_count = 3; /* the default normal */
    /* displacement, rendered as bump: the height dot(D, N) at three points,
     * Cycles' bump formula, the result the default normal of the surface */
    if (g->has_displacement) {
        size_t dn = g->displacement_node;
        int ds = g->displacement_socket;
        sp__socket_type dt = g->nodes[dn].def->outputs[ds].type;
        uint16_t h[3];
        for (int k = 0; k < 3; k++) {
            set_point(&C, k);
            emit_node(&C, 3 + k, dn);
            if (C.errors || C.oom)
                break;
            uint16_t d = convert(&C, memo_at(&C, 3 + k, dn)[ds], dt, SP__SOCK_VECTOR);
            sp__svm_insn *in = emit(&C, SP__OP_DISP_HEIGHT, dn);
            if (!in)
                break;
            in->in[0] = d;
            in->in[1] = REG_N;
            in->out[0] = h[k] = add_regs(&C, 1);
        }
        set_point(&C, 0);
        if (!C.errors && !C.oom) {
            float one = 1.0f;
            uint16_t k1 = add_const(&C, &one, 1);
            sp__svm_insn *in = emit(&C, SP__OP_BUMP, dn);
            if (in) {
                in->in[0] = k1;  /* Strength */
                in->in[1] = k1;  /* Distance */
                in->in[2] = h[0];
                in->in[3] = REG_N;
                in->in[4] = h[1];
                in->in[5] = h[2];
                in->out[0] = add_regs(&C, 3);
                uint16_t nrm = in->out[0];
                sp__svm_insn *sn = emit(&C, SP__OP_SET_N, dn);
                if (sn)
                    sn->in[0] = nrm;
            }
        }
    }
    if (!C.errors && !C.oom) {
        float one = 1.0f;
        emit_shader(&C, g->surface_node, add_const(&C, &one, 1), 0);
        set_point(&C, 0);
    }
    free(C.memo);
    free(C.done);
    free(C.taint);
    if (C.oom || C.errors) {
        free(C.inconst);
        sp__program_free(p);
        return C.oom ? SP_ERROR_OUT_OF_MEMORY : SP_ERROR_INVALID_INPUT;
    }
    free(C.inconst);
    p->has_emission = p->emission_varies || p->emission_rgb[0] > 0 || p->emission_rgb[1] > 0 ||
                      p->emission_rgb[2] > 0;
    *out = p;
    return SP_OK;
}

void sp__program_free(sp__program *p)
{
    if (!p)
        return;
    free(p->code);
    free(p->constants);
    free(p->expose_const);
    free(p->expose_size);
    free(p->ramps);
    free(p->curves);
    for (size_t i = 0; i < p->image_count; i++)
        free(p->images[i].file);
    free(p->images);
    free(p);
}

void sp__program_constants(const sp__program *p, const sp__graph *g, const char *const *set_names,
                           const float (*set_values)[4], size_t set_count, float *out)
{
    memcpy(out, p->constants, p->constant_count * sizeof *out);
    for (size_t i = 0; i < set_count; i++) {
        long x = sp__graph_find_expose(g, set_names[i]);
        if (x < 0 || p->expose_const[x] == SP__SVM_NONE)
            continue;
        memcpy(out + p->expose_const[x], set_values[i], (size_t)p->expose_size[x] * sizeof *out);
    }
}

/*
 * conv_nodes_eval - evaluates the converter and colour node functions of
 * render/shader/node_math.h and node_color.h at given inputs, for the
 * comparison with Blender (tests/blender/conv_nodes.py; not a test itself).
 *
 *   conv_nodes_eval IN OUT
 *
 * IN is text: any number of cases, each
 *   case ID KIND NPARAM NIN NOUT NROWS
 *   p_1 ... p_NPARAM                      (one line; the node's settings)
 *   NROWS lines of NIN numbers            (the node's inputs at one point)
 * KIND names the function (see eval_row), the parameters are its enum
 * values and tables, the inputs are the sockets' values in the order
 * eval_row reads them.  OUT gets, per case, "case ID NROWS NOUT" and NROWS
 * lines of NOUT numbers (%.9g: float32 round trip).  Exit 2 on bad input.
 */
#include "render/shader/node_color.h"
#include "render/shader/node_math.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define MAX_PARAM (4 + 3 * SP__SVM_RAMP_TABLE_SIZE + 8 * SP__SVM_RAMP_MAX_STOPS)
#define MAX_IN 32
#define MAX_OUT 16

typedef struct evalcase {
    char kind[64];
    int nparam, nin, nout;
    float p[MAX_PARAM];
    sp__svm_ramp_table ramp;
    sp__svm_curve_table curve;
} evalcase;

static sp__v3 V(const float *f) { return sp__v3_make(f[0], f[1], f[2]); }
static void put3(float *o, sp__v3 v)
{
    o[0] = v.x;
    o[1] = v.y;
    o[2] = v.z;
}

static int prepare(evalcase *c)
{
    if (strcmp(c->kind, "ramp") == 0) {
        /* interpolation color_mode hue_interpolation count, then per stop
         * position r g b a */
        sp__svm_colorband band;
        memset(&band, 0, sizeof band);
        band.interpolation = (sp__svm_ramp_interpolation)(int)c->p[0];
        band.color_mode = (sp__svm_ramp_color_mode)(int)c->p[1];
        band.hue_interpolation = (sp__svm_ramp_hue_interpolation)(int)c->p[2];
        band.stop_count = (int)c->p[3];
        if (band.stop_count < 1 || band.stop_count > SP__SVM_RAMP_MAX_STOPS ||
            c->nparam != 4 + 5 * band.stop_count)
            return -1;
        for (int i = 0; i < band.stop_count; i++) {
            band.stops[i].position = c->p[4 + 5 * i];
            memcpy(band.stops[i].color, &c->p[5 + 5 * i], 4 * sizeof(float));
        }
        sp__svm_ramp_table_build(&band, &c->ramp);
    }
    else if (strcmp(c->kind, "rgb_curves") == 0 || strcmp(c->kind, "vector_curves") == 0 ||
             strcmp(c->kind, "float_curve") == 0) {
        /* min_x max_x extrapolate, then the table (3 or 1 values per entry) */
        int per = strcmp(c->kind, "float_curve") == 0 ? 1 : 3;
        if (c->nparam != 3 + per * SP__SVM_RAMP_TABLE_SIZE)
            return -1;
        memset(&c->curve, 0, sizeof c->curve);
        c->curve.min_x = c->p[0];
        c->curve.max_x = c->p[1];
        c->curve.extrapolate = (int)c->p[2];
        for (int i = 0; i < SP__SVM_RAMP_TABLE_SIZE; i++)
            for (int k = 0; k < per; k++)
                c->curve.values[i][k] = c->p[3 + per * i + k];
    }
    else if (strcmp(c->kind, "rgb_curves_points") == 0 ||
             strcmp(c->kind, "vector_curves_points") == 0 ||
             strcmp(c->kind, "float_curve_points") == 0) {
        /* kind use_clip clip_min_x clip_min_y clip_max_x clip_max_y extrapolate, then per
         * curve: count, count x y handle triples */
        sp__svm_curve_mapping m;
        sp__svm_curve_point pts[4][SP__SVM_CURVE_MAX_POINTS];
        memset(&m, 0, sizeof m);
        int k = 0;
        if (c->nparam < 7)
            return -1;
        m.kind = (sp__svm_curve_kind)(int)c->p[k++];
        m.use_clip = (int)c->p[k++];
        m.clip_min_x = c->p[k++];
        m.clip_min_y = c->p[k++];
        m.clip_max_x = c->p[k++];
        m.clip_max_y = c->p[k++];
        m.extrapolate = (int)c->p[k++];
        int nc = m.kind == SP__SVM_CURVE_RGB ? 4 : m.kind == SP__SVM_CURVE_VECTOR ? 3 : 1;
        for (int j = 0; j < nc; j++) {
            if (k >= c->nparam)
                return -1;
            int n = (int)c->p[k++];
            if (n < 0 || n > SP__SVM_CURVE_MAX_POINTS || k + 3 * n > c->nparam)
                return -1;
            for (int i = 0; i < n; i++, k += 3) {
                pts[j][i].x = c->p[k];
                pts[j][i].y = c->p[k + 1];
                pts[j][i].handle = (sp__svm_curve_handle)(int)c->p[k + 2];
            }
            m.curves[j].point_count = n;
            m.curves[j].points = pts[j];
        }
        if (sp__svm_curve_table_from_mapping(&m, &c->curve) != 0)
            return -1;
        c->kind[strlen(c->kind) - strlen("_points")] = '\0'; /* then as the table kinds */
    }
    return 0;
}

/* One point: in[] -> out[]; returns the number of outputs or -1. */
static int eval_row(const evalcase *c, const float *in, float *o)
{
    const char *k = c->kind;
    const float *p = c->p;
    if (strcmp(k, "math") == 0) { /* op use_clamp | a b c */
        o[0] = sp__svm_math((sp__svm_math_op)(int)p[0], in[0], in[1], in[2], (int)p[1]);
        return 1;
    }
    if (strcmp(k, "vector_math") == 0) { /* op | a[3] b[3] c[3] scale -> vector value */
        sp__v3 v;
        float f;
        sp__svm_vector_math((sp__svm_vector_math_op)(int)p[0], V(in), V(in + 3), V(in + 6), in[9],
                            &v, &f);
        put3(o, v);
        o[3] = f;
        return 4;
    }
    if (strcmp(k, "map_range") == 0) { /* type clamp | value fmin fmax tmin tmax steps */
        o[0] = sp__svm_map_range((sp__svm_map_range_type)(int)p[0], in[0], in[1], in[2], in[3],
                                 in[4], in[5], (int)p[1]);
        return 1;
    }
    if (strcmp(k, "map_range_vector") == 0) { /* type clamp | 6 vectors */
        put3(o, sp__svm_map_range_vector((sp__svm_map_range_type)(int)p[0], V(in), V(in + 3),
                                         V(in + 6), V(in + 9), V(in + 12), V(in + 15),
                                         (int)p[1]));
        return 3;
    }
    if (strcmp(k, "clamp") == 0) { /* type | value min max */
        o[0] = sp__svm_clamp((sp__svm_clamp_type)(int)p[0], in[0], in[1], in[2]);
        return 1;
    }
    if (strcmp(k, "mapping") == 0) { /* type | vector location rotation scale */
        put3(o, sp__svm_mapping((sp__svm_mapping_type)(int)p[0], V(in), V(in + 3), V(in + 6),
                                V(in + 9)));
        return 3;
    }
    if (strcmp(k, "mix_color") == 0) { /* blend clamp_fac clamp_res | fac a[3] b[3] */
        put3(o, sp__svm_mix_color((sp__svm_mix_blend)(int)p[0], in[0], V(in + 1), V(in + 4),
                                  (int)p[1], (int)p[2]));
        return 3;
    }
    if (strcmp(k, "mix_float") == 0) { /* clamp_fac | fac a b */
        o[0] = sp__svm_mix_float(in[0], in[1], in[2], (int)p[0]);
        return 1;
    }
    if (strcmp(k, "mix_vector") == 0) { /* clamp_fac | fac a[3] b[3] */
        put3(o, sp__svm_mix_vector(in[0], V(in + 1), V(in + 4), (int)p[0]));
        return 3;
    }
    if (strcmp(k, "mix_vector_non_uniform") == 0) { /* clamp_fac | fac[3] a[3] b[3] */
        put3(o, sp__svm_mix_vector_non_uniform(V(in), V(in + 3), V(in + 6), (int)p[0]));
        return 3;
    }
    if (strcmp(k, "ramp") == 0) { /* | fac -> color alpha */
        sp__v3 col;
        float a;
        sp__svm_color_ramp(&c->ramp, in[0], &col, &a);
        put3(o, col);
        o[3] = a;
        return 4;
    }
    if (strcmp(k, "rgb_curves") == 0) { /* | fac color[3] */
        put3(o, sp__svm_rgb_curves(&c->curve, in[0], V(in + 1)));
        return 3;
    }
    if (strcmp(k, "vector_curves") == 0) {
        put3(o, sp__svm_vector_curves(&c->curve, in[0], V(in + 1)));
        return 3;
    }
    if (strcmp(k, "float_curve") == 0) { /* | fac value */
        o[0] = sp__svm_float_curve(&c->curve, in[0], in[1]);
        return 1;
    }
    if (strcmp(k, "separate_color") == 0) { /* mode | color[3] -> 3 floats */
        put3(o, sp__svm_separate_color((sp__svm_color_space_mode)(int)p[0], V(in)));
        return 3;
    }
    if (strcmp(k, "combine_color") == 0) { /* mode | 3 floats -> color */
        put3(o, sp__svm_combine_color((sp__svm_color_space_mode)(int)p[0], V(in)));
        return 3;
    }
    if (strcmp(k, "identity3") == 0) { /* Separate/Combine XYZ and RGB */
        put3(o, V(in));
        return 3;
    }
    if (strcmp(k, "hue_saturation") == 0) { /* | hue sat val fac color[3] */
        put3(o, sp__svm_hue_saturation_value(in[0], in[1], in[2], in[3], V(in + 4)));
        return 3;
    }
    if (strcmp(k, "bright_contrast") == 0) { /* | color[3] bright contrast */
        put3(o, sp__svm_bright_contrast(V(in), in[3], in[4]));
        return 3;
    }
    if (strcmp(k, "gamma") == 0) { /* | color[3] gamma */
        put3(o, sp__svm_gamma(V(in), in[3]));
        return 3;
    }
    if (strcmp(k, "invert") == 0) { /* | fac color[3] */
        put3(o, sp__svm_invert(in[0], V(in + 1)));
        return 3;
    }
    if (strcmp(k, "rgb_to_bw") == 0) { /* | color[3] */
        o[0] = sp__svm_rgb_to_bw(V(in));
        return 1;
    }
    if (strcmp(k, "blackbody") == 0) {
        put3(o, sp__svm_blackbody(in[0]));
        return 3;
    }
    if (strcmp(k, "wavelength") == 0) {
        put3(o, sp__svm_wavelength(in[0]));
        return 3;
    }
    if (strcmp(k, "color_to_float") == 0) {
        o[0] = sp__svm_color_to_float(V(in));
        return 1;
    }
    if (strcmp(k, "vector_to_float") == 0) {
        o[0] = sp__svm_vector_to_float(V(in));
        return 1;
    }
    if (strcmp(k, "float_to_v3") == 0) {
        put3(o, sp__svm_float_to_v3(in[0]));
        return 3;
    }
    return -1;
}

static int fail(const char *path, const char *what)
{
    fprintf(stderr, "conv_nodes_eval: %s: %s\n", path, what);
    return 2;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: conv_nodes_eval IN OUT\n");
        return 2;
    }
    FILE *in = fopen(argv[1], "r");
    if (!in)
        return fail(argv[1], "cannot open");
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", argv[2]);
    FILE *out = fopen(tmp, "w");
    if (!out) {
        fclose(in);
        return fail(tmp, "cannot create");
    }
    evalcase *c = malloc(sizeof *c);
    int rc = 0;
    char id[256];
    int nrows;
    while (c && fscanf(in, " case %255s %63s %d %d %d %d", id, c->kind, &c->nparam, &c->nin,
                       &c->nout, &nrows) == 6) {
        if (c->nparam < 0 || c->nparam > MAX_PARAM || c->nin < 0 || c->nin > MAX_IN ||
            c->nout < 1 || c->nout > MAX_OUT || nrows < 0) {
            rc = fail(argv[1], "case header out of range");
            break;
        }
        for (int i = 0; i < c->nparam; i++)
            if (fscanf(in, "%f", &c->p[i]) != 1) {
                rc = fail(argv[1], "bad parameter");
                break;
            }
        if (rc || prepare(c) != 0) {
            rc = rc ? rc : fail(id, "bad parameters for its kind");
            break;
        }
        fprintf(out, "case %s %d %d\n", id, nrows, c->nout);
        for (int r = 0; r < nrows && !rc; r++) {
            float x[MAX_IN], o[MAX_OUT];
            for (int i = 0; i < c->nin; i++)
                if (fscanf(in, "%f", &x[i]) != 1)
                    rc = fail(id, "bad input row");
            if (rc)
                break;
            int n = eval_row(c, x, o);
            if (n != c->nout) {
                rc = fail(id, n < 0 ? "unknown kind" : "output count differs from the kind's");
                break;
            }
            for (int i = 0; i < n; i++)
                fprintf(out, i ? " %.9g" : "%.9g", (double)o[i]);
            fputc('\n', out);
        }
        if (rc)
            break;
    }
    if (!c)
        rc = fail(argv[1], "out of memory");
    else if (!rc && !feof(in)) {
        int ch;
        while ((ch = fgetc(in)) != EOF && (ch == ' ' || ch == '\n' || ch == '\t' || ch == '\r'))
            ;
        if (ch != EOF)
            rc = fail(argv[1], "unreadable case header");
    }
    free(c);
    fclose(in);
    if (fclose(out) != 0 && !rc)
        rc = fail(tmp, "write error");
    if (rc) {
        remove(tmp);
        return rc;
    }
    if (rename(tmp, argv[2]) != 0)
        return fail(argv[2], "cannot rename into place");
    return 0;
}

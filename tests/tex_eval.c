/*
 * tex_eval.c - evaluates texture node cases with render/shader/tex_procedural.h, for the
 * comparison with Blender (tests/tex_nodes.py, ctest tex_nodes_blender; not a cmocka test).
 *
 *   tex_eval CASES.txt OUT.txt
 *
 * CASES.txt, written by tests/tex_nodes.py, one case after the other:
 *
 *   case ID NODE NPOINTS          NODE: a Blender bl_idname (ShaderNodeTexNoise, ...)
 *   prop NAME VALUE               a node property, Blender identifier and value
 *   in NAME V1 [V2 V3 [V4]]       an input socket's value (floats, C99 hex or decimal)
 *   out NAME                      an output to evaluate, in order
 *   pt X Y Z W                    NPOINTS lines: the point bound to Vector (x, y, z) and W
 *   end
 *
 * OUT.txt: for each case "case ID", then one line per point with the outputs' components in
 * the order of the `out` lines, as C99 hex floats (exact).  Exit status 2 with
 * "CASES.txt:LINE: what is wrong" for bad input.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/shader/tex_procedural.h"

#define MAX_ITEMS 24
#define MAX_OUTS 8

typedef struct named {
    char name[64];
    char value[64]; /* props */
    float v[4];     /* inputs */
    int n;
} named;

typedef struct tcase {
    char id[128], node[64];
    int npoints;
    named props[MAX_ITEMS], ins[MAX_ITEMS];
    int nprops, nins;
    char outs[MAX_OUTS][64];
    int nouts;
    float (*pts)[4];
} tcase;

static const char *g_file;
static int g_line;

static void fail(const char *msg, const char *arg)
{
    fprintf(stderr, "%s:%d: %s%s%s\n", g_file, g_line, msg, arg ? ": " : "", arg ? arg : "");
    exit(2);
}

static const char *prop(const tcase *c, const char *name)
{
    for (int i = 0; i < c->nprops; i++)
        if (strcmp(c->props[i].name, name) == 0)
            return c->props[i].value;
    fail("missing prop", name);
    return NULL;
}

static int prop_enum(const tcase *c, const char *name, int (*parse)(const char *, int *))
{
    int v;
    const char *s = prop(c, name);
    if (parse(s, &v) != 0)
        fail("unknown enum identifier", s);
    return v;
}

static const float *in(const tcase *c, const char *name, int n)
{
    for (int i = 0; i < c->nins; i++)
        if (strcmp(c->ins[i].name, name) == 0) {
            if (c->ins[i].n < n)
                fail("input has too few values", name);
            return c->ins[i].v;
        }
    fail("missing input", name);
    return NULL;
}
static float inf1(const tcase *c, const char *name) { return in(c, name, 1)[0]; }

/* The evaluated outputs of one point, by name. */
typedef struct outs {
    float fac, dist, w, radius, value;
    float color[3], pos[3];
} outs;

static void emit(FILE *f, const tcase *c, const outs *o)
{
    for (int k = 0; k < c->nouts; k++) {
        const char *n = c->outs[k];
        const float *v = NULL;
        int cnt = 1;
        if (!strcmp(n, "Fac"))
            v = &o->fac;
        else if (!strcmp(n, "Distance"))
            v = &o->dist;
        else if (!strcmp(n, "W"))
            v = &o->w;
        else if (!strcmp(n, "Radius"))
            v = &o->radius;
        else if (!strcmp(n, "Value"))
            v = &o->value;
        else if (!strcmp(n, "Color"))
            v = o->color, cnt = 3;
        else if (!strcmp(n, "Position"))
            v = o->pos, cnt = 3;
        else
            fail("unknown output", n);
        for (int i = 0; i < cnt; i++)
            fprintf(f, "%s%a", (k || i) ? " " : "", (double)v[i]);
    }
    fputc('\n', f);
}

static void eval_case(FILE *f, const tcase *c)
{
    fprintf(f, "case %s\n", c->id);
    const char *node = c->node;
    for (int i = 0; i < c->npoints; i++) {
        const float *p = c->pts[i];
        float co[3] = {p[0], p[1], p[2]}, w = p[3];
        outs o;
        memset(&o, 0, sizeof o);
        if (!strcmp(node, "ShaderNodeTexNoise")) {
            sp__svm_tex_noise(prop_enum(c, "noise_dimensions", sp__svm_noise_dimensions_parse), co,
                              w, inf1(c, "Scale"), inf1(c, "Detail"), inf1(c, "Roughness"),
                              inf1(c, "Distortion"), &o.fac, o.color);
        } else if (!strcmp(node, "ShaderNodeTexVoronoi")) {
            sp__svm_tex_voronoi(
                prop_enum(c, "voronoi_dimensions", sp__svm_voronoi_dimensions_parse),
                prop_enum(c, "feature", sp__svm_voronoi_feature_parse),
                prop_enum(c, "distance", sp__svm_voronoi_distance_parse), co, w,
                inf1(c, "Scale"), inf1(c, "Smoothness"), inf1(c, "Exponent"),
                inf1(c, "Randomness"), &o.dist, o.color, o.pos, &o.w, &o.radius);
        } else if (!strcmp(node, "ShaderNodeTexMusgrave")) {
            o.fac = sp__svm_tex_musgrave(
                prop_enum(c, "musgrave_dimensions", sp__svm_musgrave_dimensions_parse),
                prop_enum(c, "musgrave_type", sp__svm_musgrave_type_parse), co, w,
                inf1(c, "Scale"), inf1(c, "Detail"), inf1(c, "Dimension"), inf1(c, "Lacunarity"),
                inf1(c, "Offset"), inf1(c, "Gain"));
        } else if (!strcmp(node, "ShaderNodeTexWave")) {
            sp__svm_tex_wave(prop_enum(c, "wave_type", sp__svm_wave_type_parse),
                             prop_enum(c, "bands_direction", sp__svm_wave_bands_direction_parse),
                             prop_enum(c, "rings_direction", sp__svm_wave_rings_direction_parse),
                             prop_enum(c, "wave_profile", sp__svm_wave_profile_parse), co,
                             inf1(c, "Scale"), inf1(c, "Distortion"), inf1(c, "Detail"),
                             inf1(c, "Detail Scale"), inf1(c, "Detail Roughness"),
                             inf1(c, "Phase Offset"), o.color, &o.fac);
        } else if (!strcmp(node, "ShaderNodeTexMagic")) {
            sp__svm_tex_magic(atoi(prop(c, "turbulence_depth")), co, inf1(c, "Scale"),
                              inf1(c, "Distortion"), o.color, &o.fac);
        } else if (!strcmp(node, "ShaderNodeTexBrick")) {
            sp__svm_tex_brick((float)strtod(prop(c, "offset"), NULL),
                              atoi(prop(c, "offset_frequency")),
                              (float)strtod(prop(c, "squash"), NULL),
                              atoi(prop(c, "squash_frequency")), co, in(c, "Color1", 3),
                              in(c, "Color2", 3), in(c, "Mortar", 3), inf1(c, "Scale"),
                              inf1(c, "Mortar Size"), inf1(c, "Mortar Smooth"), inf1(c, "Bias"),
                              inf1(c, "Brick Width"), inf1(c, "Row Height"), o.color, &o.fac);
        } else if (!strcmp(node, "ShaderNodeTexChecker")) {
            sp__svm_tex_checker(co, in(c, "Color1", 3), in(c, "Color2", 3), inf1(c, "Scale"),
                                o.color, &o.fac);
        } else if (!strcmp(node, "ShaderNodeTexGradient")) {
            sp__svm_tex_gradient(prop_enum(c, "gradient_type", sp__svm_gradient_type_parse), co,
                                 o.color, &o.fac);
        } else if (!strcmp(node, "ShaderNodeTexWhiteNoise")) {
            sp__svm_tex_white_noise(
                prop_enum(c, "noise_dimensions", sp__svm_white_noise_dimensions_parse), co, w,
                &o.value, o.color);
        } else {
            fail("unknown node", node);
        }
        emit(f, c, &o);
    }
}

/* Splits s at spaces into at most max tokens; returns the count. */
static int split(char *s, char **tok, int max)
{
    int n = 0;
    for (char *t = strtok(s, " \t\r\n"); t && n < max; t = strtok(NULL, " \t\r\n"))
        tok[n++] = t;
    return n;
}

static float num(const char *s)
{
    char *end;
    double d = strtod(s, &end);
    if (end == s || *end)
        fail("not a number", s);
    return (float)d;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: tex_eval CASES.txt OUT.txt\n");
        return 2;
    }
    g_file = argv[1];
    FILE *fi = fopen(argv[1], "r");
    if (!fi) {
        perror(argv[1]);
        return 2;
    }
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s.tmp", argv[2]);
    FILE *fo = fopen(tmp, "w");
    if (!fo) {
        perror(tmp);
        return 2;
    }
    char line[1024];
    char *tok[8];
    tcase *c = calloc(1, sizeof *c);
    if (!c)
        return 2;
    int in_case = 0, npt = 0, ncases = 0;
    while (fgets(line, sizeof line, fi)) {
        g_line++;
        int n = split(line, tok, 8);
        if (n == 0)
            continue;
        if (!strcmp(tok[0], "case")) {
            if (in_case || n != 4)
                fail("bad case line", NULL);
            memset(c, 0, sizeof *c);
            snprintf(c->id, sizeof c->id, "%s", tok[1]);
            snprintf(c->node, sizeof c->node, "%s", tok[2]);
            c->npoints = atoi(tok[3]);
            if (c->npoints <= 0)
                fail("bad point count", tok[3]);
            c->pts = calloc((size_t)c->npoints, sizeof *c->pts);
            if (!c->pts)
                fail("out of memory", NULL);
            in_case = 1;
            npt = 0;
        } else if (!in_case) {
            fail("expected a case line", tok[0]);
        } else if (!strcmp(tok[0], "prop") && n == 3 && c->nprops < MAX_ITEMS) {
            named *p = &c->props[c->nprops++];
            snprintf(p->name, sizeof p->name, "%s", tok[1]);
            snprintf(p->value, sizeof p->value, "%s", tok[2]);
        } else if (!strcmp(tok[0], "in") && n >= 3 && n <= 6 && c->nins < MAX_ITEMS) {
            named *p = &c->ins[c->nins++];
            /* socket names may hold one space ("Mortar Size"): written with '_' for ' ' */
            snprintf(p->name, sizeof p->name, "%s", tok[1]);
            for (char *q = p->name; *q; q++)
                if (*q == '_')
                    *q = ' ';
            p->n = n - 2;
            for (int i = 0; i < p->n; i++)
                p->v[i] = num(tok[2 + i]);
        } else if (!strcmp(tok[0], "out") && n == 2 && c->nouts < MAX_OUTS) {
            snprintf(c->outs[c->nouts++], sizeof c->outs[0], "%s", tok[1]);
        } else if (!strcmp(tok[0], "pt") && n == 5) {
            if (npt >= c->npoints)
                fail("more points than declared", NULL);
            for (int i = 0; i < 4; i++)
                c->pts[npt][i] = num(tok[1 + i]);
            npt++;
        } else if (!strcmp(tok[0], "end") && n == 1) {
            if (npt != c->npoints)
                fail("fewer points than declared", NULL);
            eval_case(fo, c);
            free(c->pts);
            c->pts = NULL;
            in_case = 0;
            ncases++;
        } else {
            fail("bad line", tok[0]);
        }
    }
    fclose(fi);
    if (in_case)
        fail("unterminated case", c->id);
    free(c);
    if (fclose(fo) != 0 || rename(tmp, argv[2]) != 0) {
        perror(argv[2]);
        return 2;
    }
    fprintf(stderr, "tex_eval: %d cases\n", ncases);
    return 0;
}

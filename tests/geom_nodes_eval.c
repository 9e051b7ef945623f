/*
 * geom_nodes_eval - evaluates shader graphs at the shading points of the
 * Blender oracle scene (tests/blender/geom_oracle.py) with the renderer's
 * mesh interpolation (render/mesh.h) and shader VM (render/shader/svm.h),
 * for tests/geom_nodes.py (not a test itself).
 *
 *   geom_nodes_eval IN OUT
 *
 * IN is text:
 *   camera m00 .. m33 lens_mm sensor_mm width height   (Blender's matrix_world)
 *   object NTRI NAME HASCOL
 *   m00 .. m33                                     (the object's matrix_world)
 *   NTRI lines: x y z of the 3 corners, their normals (zero: flat), their uvs,
 *               with HASCOL their colours (RGBA)
 *   case ID GRAPH.xml                              (any number)
 *   pixel OBJ TRI A B                              (any number; A, B Cycles'
 *                                                   Parametric output)
 * Each object becomes an sp__mesh (unshared corners, as the .spm of a mesh
 * whose corners all differ); a pixel's hit is triangle TRI at Embree's
 * barycentrics u = B, v = 1 - A - B (Cycles' Parametric is (1 - u - v, u)).
 * The shading point is built as render.c builds it for graph materials
 * (sp__svm_ctx_for_hit), seen by a camera ray from the camera's position.
 * Each case's graph ends in an Emission node whose Color is the probed
 * output; OUT gets "case ID N" and, per pixel, the emission (%.9g).
 * Exit 2 on bad input.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/graph.h"
#include "render/mesh.h"
#include "render/texture.h"
#include "render/shader/compile.h"
#include "render/shader/svm.h"

#define MAX_OBJECTS 16
#define MAX_CASES 512

typedef struct object {
    sp__mesh mesh;
    sp__xform to_world, to_object;
    char name[128];
    float random;
} object;

typedef struct pixel {
    int obj, tri;
    float a, b;
} pixel;

static int fail(const char *what)
{
    fprintf(stderr, "geom_nodes_eval: %s\n", what);
    return 2;
}

static void xform_from_rows(const float m[16], sp__xform *t)
{
    for (int r = 0; r < 3; r++)
        for (int c = 0; c < 4; c++)
            t->m[4 * r + c] = m[4 * r + c];
}

static int read_floats(FILE *f, float *v, int n)
{
    for (int i = 0; i < n; i++)
        if (fscanf(f, "%f", &v[i]) != 1)
            return -1;
    return 0;
}

static int read_object(FILE *f, object *o, unsigned ntri, int hascol)
{
    float m[16];
    if (read_floats(f, m, 16))
        return -1;
    xform_from_rows(m, &o->to_world);
    if (!sp__xform_inverse(&o->to_world, &o->to_object))
        return -1;
    sp__mesh *me = &o->mesh;
    memset(me, 0, sizeof *me);
    me->vertex_count = 3 * ntri;
    me->triangle_count = ntri;
    me->slot_count = 1;
    me->positions = calloc(9 * (size_t)ntri + 1, sizeof(float));
    me->normals = calloc(9 * (size_t)ntri, sizeof(float));
    me->uvs = calloc(6 * (size_t)ntri, sizeof(float));
    me->colors = hascol ? calloc(12 * (size_t)ntri, sizeof(float)) : NULL;
    me->indices = calloc(3 * (size_t)ntri, sizeof(uint32_t));
    me->slots = calloc(ntri, sizeof(uint16_t));
    if (!me->positions || !me->normals || !me->uvs || !me->indices || !me->slots ||
        (hascol && !me->colors))
        return -1;
    for (int k = 0; k < 3; k++) {
        me->bounds_min[k] = INFINITY;
        me->bounds_max[k] = -INFINITY;
    }
    for (unsigned t = 0; t < ntri; t++) {
        float row[36];
        if (read_floats(f, row, hascol ? 36 : 24))
            return -1;
        if (hascol)
            memcpy(me->colors + 12 * t, row + 24, 12 * sizeof(float));
        memcpy(me->positions + 9 * t, row, 9 * sizeof(float));
        memcpy(me->normals + 9 * t, row + 9, 9 * sizeof(float));
        memcpy(me->uvs + 6 * t, row + 18, 6 * sizeof(float));
        for (int c = 0; c < 3; c++) {
            me->indices[3 * t + c] = 3 * t + c;
            for (int k = 0; k < 3; k++) {
                float x = row[3 * c + k];
                me->bounds_min[k] = x < me->bounds_min[k] ? x : me->bounds_min[k];
                me->bounds_max[k] = x > me->bounds_max[k] ? x : me->bounds_max[k];
            }
        }
    }
    return 0;
}

#define MAX_IMAGES 8

typedef struct loaded {
    sp__program *p;
    sp__texture tex[MAX_IMAGES];
    const sp__texture *ptr[MAX_IMAGES];
} loaded;

/* The program's images, from the graph's folder dir. */
static int load_images(loaded *l, const char *dir)
{
    if (l->p->image_count > MAX_IMAGES)
        return -1;
    for (size_t i = 0; i < l->p->image_count; i++) {
        char path[8192];
        snprintf(path, sizeof path, "%s/%s", dir, l->p->images[i].file);
        sp_colorspace cs = l->p->images[i].colorspace == SP__GRAPH_CS_SRGB ? SP_COLORSPACE_SRGB
                                                                         : SP_COLORSPACE_LINEAR;
        char *err = NULL;
        if (sp__texture_load(path, cs, &l->tex[i], &err) != SP_OK) {
            fprintf(stderr, "geom_nodes_eval: %s\n", err ? err : path);
            free(err);
            return -1;
        }
        l->ptr[i] = &l->tex[i];
    }
    return 0;
}

static sp__program *load_graph(const char *path, const char *dir)
{
    sp_diagnostics *d;
    if (sp_diagnostics_new(&d) != SP_OK)
        return NULL;
    sp__program *p = NULL;
    struct _xmlDoc *doc = sp__xml_read(path, d);
    sp__graph *g = NULL;
    if (doc && sp__graph_parse(sp__xml_root(doc), path, dir, d, &g) == SP_OK &&
        sp__program_compile(g, "case", d, &p) != SP_OK)
        p = NULL;
    if (!p)
        sp_diagnostics_print(d, stderr);
    sp__graph_free(g);
    if (doc)
        sp__xml_free(doc);
    sp_diagnostics_free(d);
    return p;
}

int main(int argc, char **argv)
{
    if (argc != 3)
        return fail("usage: geom_nodes_eval IN OUT");
    FILE *in = fopen(argv[1], "r");
    if (!in)
        return fail("cannot open the input");
    static object objs[MAX_OBJECTS];
    static char case_id[MAX_CASES][128];
    static loaded progs[MAX_CASES];
    int nobj = 0, ncase = 0;
    size_t npix = 0, cappix = 0;
    pixel *pix = NULL;
    float cam[16], lens = 0, sensor = 0, width = 0, height = 0;
    int have_cam = 0, rc = 0;
    char word[64];
    while (fscanf(in, "%63s", word) == 1) {
        if (strcmp(word, "camera") == 0) {
            if (read_floats(in, cam, 16) || fscanf(in, "%f %f %f %f", &lens, &sensor, &width,
                                                   &height) != 4)
                return fail("bad camera line");
            have_cam = 1;
        } else if (strcmp(word, "object") == 0) {
            unsigned ntri;
            int hascol;
            if (nobj == MAX_OBJECTS ||
                fscanf(in, "%u %127s %d", &ntri, objs[nobj].name, &hascol) != 3 || ntri == 0 ||
                ntri > 1000000 || read_object(in, &objs[nobj], ntri, hascol))
                return fail("bad object");
            objs[nobj].random = sp__svm_object_random(objs[nobj].name);
            if (sp__mesh_tangents(&objs[nobj].mesh) != SP_OK)
                return fail("out of memory");
            nobj++;
        } else if (strcmp(word, "case") == 0) {
            char path[4096];
            if (ncase == MAX_CASES || fscanf(in, "%127s %4095s", case_id[ncase], path) != 2)
                return fail("bad case line");
            char dir[4096];
            snprintf(dir, sizeof dir, "%s", path);
            char *slash = strrchr(dir, '/');
            if (slash)
                *slash = 0;
            else
                snprintf(dir, sizeof dir, ".");
            if (!(progs[ncase].p = load_graph(path, dir)))
                return fail("a case's graph does not compile");
            if (load_images(&progs[ncase], dir))
                return fail("a case's image does not load");
            ncase++;
        } else if (strcmp(word, "pixel") == 0) {
            pixel p;
            if (fscanf(in, "%d %d %f %f", &p.obj, &p.tri, &p.a, &p.b) != 4 || p.obj < 0 ||
                p.obj >= nobj || p.tri < 0 || (unsigned)p.tri >= objs[p.obj].mesh.triangle_count)
                return fail("bad pixel line");
            if (npix == cappix) {
                cappix = cappix ? 2 * cappix : 1024;
                pixel *q = realloc(pix, cappix * sizeof *pix);
                if (!q)
                    return fail("out of memory");
                pix = q;
            }
            pix[npix++] = p;
        } else {
            return fail("unknown line");
        }
    }
    fclose(in);
    if (!have_cam)
        return fail("no camera");

    sp__xform cam_to_world, world_to_cam;
    xform_from_rows(cam, &cam_to_world);
    if (!sp__xform_inverse(&cam_to_world, &world_to_cam))
        return fail("singular camera");
    sp__v3 eye = sp__v3_make(cam[3], cam[7], cam[11]);
    double fx = (double)lens / sensor * width;

    FILE *out = fopen(argv[2], "w");
    if (!out)
        return fail("cannot write the output");
    for (int ci = 0; ci < ncase; ci++) {
        fprintf(out, "case %s %zu\n", case_id[ci], npix);
        for (size_t i = 0; i < npix; i++) {
            const object *o = &objs[pix[i].obj];
            float u = pix[i].b, v = 1.0f - pix[i].a - pix[i].b;
            sp__surface s;
            sp__mesh_surface(&o->mesh, (uint32_t)pix[i].tri, u, v, &s);
            sp__svm_hit hit;
            hit.pointiness = 0.5f; /* no Pointiness / Random Per Island cases here */
            hit.island_random = 0.0f;
            hit.p = sp__xform_point(&o->to_world, s.p);
            hit.ng = sp__v3_normalize(sp__xform_normal(&o->to_object, s.ng));
            hit.ns = sp__mesh_normal_world(&o->mesh, (uint32_t)pix[i].tri, u, v, &s,
                                           &o->to_object);
            hit.dpdu = sp__xform_vector(&o->to_world, s.dpdu);
            hit.dpdv = sp__xform_vector(&o->to_world, s.dpdv);
            hit.uv[0] = s.uv[0];
            hit.uv[1] = s.uv[1];
            memcpy(hit.color, s.color, sizeof hit.color);
            hit.has_color = o->mesh.colors != NULL;
            hit.tangent_obj = sp__mesh_tangent_at(&o->mesh, (uint32_t)pix[i].tri, u, v,
                                                  &hit.tangent_sign, &hit.normal_obj);
            hit.bary[0] = u;
            hit.bary[1] = v;
            hit.to_world = &o->to_world;
            hit.to_object = &o->to_object;
            hit.bbox_min = o->mesh.bounds_min;
            hit.bbox_max = o->mesh.bounds_max;
            hit.object_random = o->random;
            sp__v3 wo = sp__v3_sub(eye, hit.p);
            float dist = sp__v3_length(wo);
            wo = sp__v3_scale(wo, 1.0f / dist);
            sp__svm_camera camera = {&world_to_cam, fx, fx, width / 2.0, height / 2.0, width,
                                     height};
            sp__svm_path path = {SP__PATH_CAMERA, dist, 0, 0, 0, 0, 0,
                                 sp__svm_camera_spread(&camera, sp__v3_neg(wo)), dist};
            sp__svm_ctx c;
            sp__svm_ctx_for_hit(&hit, wo, &camera, &path, progs[ci].p->constants,
                                progs[ci].ptr, &c);
            sp__svm_result r;
            sp__svm_eval(progs[ci].p, &c, &r);
            fprintf(out, "%.9g %.9g %.9g\n", r.emission.x, r.emission.y, r.emission.z);
        }
    }
    if (fclose(out) != 0)
        rc = fail("cannot write the output");
    for (int ci = 0; ci < ncase; ci++) {
        for (size_t k = 0; k < progs[ci].p->image_count; k++)
            sp__texture_free(&progs[ci].tex[k]);
        sp__program_free(progs[ci].p);
    }
    for (int k = 0; k < nobj; k++)
        sp__mesh_free(&objs[k].mesh);
    free(pix);
    return rc;
}

/*
 * shading.c - the surface at a hit point: geometry (positions, normals,
 * UVs, object space), parameter materials with textures and effects, and
 * shader-graph materials evaluated by the VM into closures.
 */

#include <math.h>
#include <string.h>

#include "render/shading.h"

/* --- shading -------------------------------------------------------------- */

static void lookup(const sp__rslot *s, int param, const float uv[2], float out[4])
{
    sp__texture_lookup(s->texture[param], &s->params.texture[param], uv, out);
}

void sp__surface_at(const sp_frame *f, const sp__hit *hit, sp__hitinfo *h)
{
    const sp__robject *o = &f->objects[hit->instance];
    sp__surface s;
    sp__mesh_surface(&o->model->mesh, hit->prim, hit->u, hit->v, &s);
    h->obj = o;
    h->slot = s.slot < o->slot_count ? &o->slots[s.slot] : &o->slots[0];
    h->p = sp__xform_point(&o->to_world, s.p);
    h->ng = sp__v3_normalize(sp__xform_normal(&o->to_object, s.ng));
    /* Cycles' smooth normal: the world vertex normals interpolated (differs
     * from the transformed interpolated normal under non-uniform scale) */
    h->ns = sp__mesh_normal_world(&o->model->mesh, hit->prim, hit->u, hit->v, &s, &o->to_object);
    h->dpdu = sp__xform_vector(&o->to_world, s.dpdu);
    h->dpdv = sp__xform_vector(&o->to_world, s.dpdv);
    h->uv[0] = s.uv[0];
    h->uv[1] = s.uv[1];
    h->p_obj = s.p;
    h->n_obj = s.n;
    h->bary[0] = hit->u;
    h->bary[1] = hit->v;
    memcpy(h->color, s.color, sizeof h->color);
    h->prim = hit->prim;
}

/* The slot's surface effects (effects.h), after the textures: they read the
 * textured material and the (normal-mapped) shading normal. */
float sp__apply_effects(const sp__hitinfo *h, sp__bsdf_params *bp, sp__v3 *ns, int *mapped)
{
    const sp__robject *o = h->obj;
    const sp__mesh *m = &o->model->mesh;
    sp__effect_hit eh;
    eh.p_object = h->p_obj;
    eh.p_world = h->p;
    eh.n_object = sp__v3_normalize(h->n_obj);
    eh.ng_world = h->ng;
    eh.ns_world = *ns;
    eh.height_object = sp__effect_height(h->p_obj.z, m->bounds_min[2], m->bounds_max[2]);
    eh.height_world = sp__effect_height(h->p.z, o->world_zmin, o->world_zmax);
    eh.uv[0] = h->uv[0];
    eh.uv[1] = h->uv[1];
    eh.to_world = &o->to_world;
    eh.to_object = &o->to_object;
    return sp__effects_apply(h->slot->effects, h->slot->effect_count, &eh, bp, ns, mapped);
}

/* Material parameters at the hit, textures applied (not the effects). */
void sp__material_textured(const sp__hitinfo *h, sp__bsdf_params *bp, sp__v3 *emission,
                           sp__v3 *ns, int *mapped)
{
    *mapped = 0;
    const sp__rslot *s = h->slot;
    const sp_material_params *p = &s->params;
    float t[4];
    bp->base_color = sp__v3_make(p->base_color[0], p->base_color[1], p->base_color[2]);
    if (s->texture[SP_PARAM_BASE_COLOR]) {
        lookup(s, SP_PARAM_BASE_COLOR, h->uv, t);
        bp->base_color = sp__v3_mul(bp->base_color, sp__v3_make(t[0], t[1], t[2]));
    }
    bp->metallic = p->metallic;
    bp->roughness = p->roughness;
    bp->specular = p->specular;
    bp->ior = p->ior;
    bp->transmission = p->transmission;
    float *scal[] = {&bp->metallic, &bp->roughness, &bp->specular, &bp->ior, &bp->transmission};
    int idx[] = {SP_PARAM_METALLIC, SP_PARAM_ROUGHNESS, SP_PARAM_SPECULAR, SP_PARAM_IOR,
                 SP_PARAM_TRANSMISSION};
    for (int k = 0; k < 5; k++)
        if (s->texture[idx[k]]) {
            lookup(s, idx[k], h->uv, t);
            *scal[k] = t[0];
        }
    *emission = sp__v3_scale(
        sp__v3_make(p->emission_color[0], p->emission_color[1], p->emission_color[2]),
        p->emission_strength);
    if (s->texture[SP_PARAM_EMISSION]) {
        lookup(s, SP_PARAM_EMISSION, h->uv, t);
        *emission = sp__v3_mul(*emission, sp__v3_make(t[0], t[1], t[2]));
    }
    *ns = h->ns;
    if (s->texture[SP_PARAM_NORMAL] && p->normal_strength > 0) {
        lookup(s, SP_PARAM_NORMAL, h->uv, t);
        /* as Cycles' Normal Map node in tangent space (MikkTSpace; the same
         * function as the graphs'), strength as its (clamped to 1 here) */
        sp__v3 tn = sp__v3_make(2 * (t[0] - 0.5f), 2 * (t[1] - 0.5f), 2 * (t[2] - 0.5f));
        const sp__mesh *mesh = &h->obj->model->mesh;
        float sign;
        sp__v3 n0, T = sp__mesh_tangent_at(mesh, h->prim, h->bary[0], h->bary[1], &sign, &n0);
        sp__v3 nm = sp__svm_tangent_space_normal(T, sign, n0, &h->obj->to_object, tn);
        float st = fminf(p->normal_strength, 1.0f);
        if (st != 1.0f)
            nm = sp__v3_normalize(sp__v3_add(h->ns, sp__v3_scale(sp__v3_sub(nm, h->ns), st)));
        if (nm.x == 0 && nm.y == 0 && nm.z == 0) {
            *ns = h->ns;
        } else {
            *ns = nm;
            *mapped = 1;
        }
    }
}

/* Material parameters at the hit: textures, then the slot's effects. */
void sp__material_at(const sp__hitinfo *h, sp__bsdf_params *bp, sp__v3 *emission, sp__v3 *ns,
                     int *mapped)
{
    sp__material_textured(h, bp, emission, ns, mapped);
    if (h->slot->effect_count)
        sp__apply_effects(h, bp, ns, mapped);
}

/* --- shader-graph materials --------------------------------------------- */

/* Effects on a graph material: each Principled closure takes them as a
 * parameter material does; any other closure c is covered by the effect's
 * deposit: c's weight times (1 - coverage), plus a Principled closure with
 * the effect applied to c's colour and roughness, weighted by the coverage. */
static void graph_effects(const sp__hitinfo *h, sp__svm_result *r, int backfacing)
{
    int n = r->closure_count;
    for (int i = 0; i < n; i++) {
        sp__closure_desc *d = &r->closures[i];
        sp__v3 nsd = backfacing ? sp__v3_neg(d->N) : d->N;
        if (d->type == SP__CL_PRINCIPLED) {
            sp__apply_effects(h, &d->p, &nsd, &d->mapped);
            d->N = backfacing ? sp__v3_neg(nsd) : nsd;
            continue;
        }
        if (d->type == SP__CL_TRANSPARENT)
            continue;
        float w = sp__v3_max_component(d->weight);
        if (!(w > 0))
            continue;
        sp__bsdf_params bp;
        bp.base_color = sp__v3_scale(d->weight, 1.0f / w);
        bp.metallic = d->type == SP__CL_GLOSSY ? 1.0f : 0.0f;
        bp.roughness = d->p.roughness;
        bp.specular = 0.5f;
        bp.ior = d->p.ior;
        bp.transmission = d->type == SP__CL_GLASS || d->type == SP__CL_REFRACTION ? 1.0f : 0.0f;
        int mapped = d->mapped;
        float c = sp__apply_effects(h, &bp, &nsd, &mapped);
        if (!(c > 0) || r->closure_count == SP__SVM_MAX_CLOSURES)
            continue;
        sp__closure_desc *e = &r->closures[r->closure_count++];
        *e = *d;
        e->type = SP__CL_PRINCIPLED;
        e->p = bp;
        e->N = backfacing ? sp__v3_neg(nsd) : nsd;
        e->mapped = mapped;
        e->weight = sp__v3_make(w * c, w * c, w * c);
        d->weight = sp__v3_scale(d->weight, 1.0f - c);
    }
}

/* Evaluate a graph slot at h seen from wo.  Returns 0 when the result is
 * one Principled closure of weight 1 (then bp, ns, mapped are set and the
 * plain Principled path renders it, exactly as a parameter material), 1
 * when it is a mixture (mix set; ns the outward shading normal).  Always
 * sets emission and *holdout. */
/* The VM's context for slot graph of h seen from wo. */
static void graph_ctx(const sp_frame *f, const sp__hitinfo *h, sp__v3 wo, const sp__pathinfo *pi,
                      sp__svm_ctx *c)
{
    const sp__rslot *s = h->slot;
    const sp__robject *o = h->obj;
    const sp__mesh *mesh = &o->model->mesh;
    sp__svm_hit sh;
    sh.p = h->p;
    sh.ng = h->ng;
    sh.ns = h->ns;
    sh.dpdu = h->dpdu;
    sh.dpdv = h->dpdv;
    sh.uv[0] = h->uv[0];
    sh.uv[1] = h->uv[1];
    sh.bary[0] = h->bary[0];
    sh.bary[1] = h->bary[1];
    memcpy(sh.color, h->color, sizeof sh.color);
    sh.has_color = mesh->colors != NULL;
    sp__mesh_topology_at(mesh, h->prim, h->bary[0], h->bary[1], &sh.pointiness,
                         &sh.island_random);
    sh.tangent_obj = sp__mesh_tangent_at(mesh, h->prim, h->bary[0], h->bary[1], &sh.tangent_sign,
                                         &sh.normal_obj);
    sh.to_world = &o->to_world;
    sh.to_object = &o->to_object;
    sh.bbox_min = mesh->bounds_min;
    sh.bbox_max = mesh->bounds_max;
    sh.object_random = o->random;
    sp__svm_camera cam = {&f->world_to_cam, f->fx, f->fy, f->cx, f->cy, f->out_width,
                           f->out_height};
    sp__svm_path path = {pi->flags, pi->length, pi->depth, pi->diffuse, pi->glossy,
                         pi->transmission, pi->transparent, pi->spread, pi->distance};
    sp__svm_ctx_for_hit(&sh, wo, &cam, &path, s->consts, s->images, c);
}

sp__v3 sp__graph_transparency(const sp_frame *f, const sp__hitinfo *h, sp__v3 wo,
                              const sp__pathinfo *pi)
{
    sp__svm_ctx c;
    graph_ctx(f, h, wo, pi, &c);
    sp__svm_result r;
    sp__svm_eval(h->slot->prog, &c, &r);
    sp__v3 t = sp__v3_make(0, 0, 0);
    for (int i = 0; i < r.closure_count; i++)
        if (r.closures[i].type == SP__CL_TRANSPARENT)
            t = sp__v3_add(t, r.closures[i].weight);
    return t;
}

int sp__graph_material(const sp_frame *f, const sp__hitinfo *h, sp__v3 wo, const sp__pathinfo *pi,
                       sp__bsdf_params *bp, sp__v3 *emission, sp__v3 *ns, int *mapped,
                       sp__mix *mix, float *holdout)
{
    const sp__rslot *s = h->slot;
    int back = sp__v3_dot(h->ng, wo) < 0;
    sp__svm_ctx c;
    graph_ctx(f, h, wo, pi, &c);
    sp__svm_result r;
    sp__svm_eval(s->prog, &c, &r);
    *emission = r.emission;
    *holdout = r.holdout;
    if (s->effect_count)
        graph_effects(h, &r, back);
    const sp__closure_desc *d0 = &r.closures[0];
    if (r.closure_count == 1 && d0->type == SP__CL_PRINCIPLED && d0->weight.x == 1.0f &&
        d0->weight.y == 1.0f && d0->weight.z == 1.0f && d0->distribution != SP__MF_MULTI_GGX) {
        *bp = d0->p;
        *ns = back ? sp__v3_neg(d0->N) : d0->N;
        *mapped = d0->mapped;
        return 0;
    }
    *ns = back ? sp__v3_neg(r.normal) : r.normal;
    *mapped = 0;
    sp__mix_build(mix, r.closures, r.closure_count, h->ng, wo);
    return 1;
}

float sp__camera_spread(const sp_frame *f, sp__v3 dir)
{
    sp__svm_camera cam = {&f->world_to_cam, f->fx, f->fy, f->cx, f->cy, f->out_width,
                           f->out_height};
    return sp__svm_camera_spread(&cam, dir);
}

/*
 * integrator.c - a unidirectional path tracer with next-event estimation and
 * multiple importance sampling (power heuristic), Russian roulette and a
 * bounce limit; alpha cut-outs; the camera ray; the label passes at the
 * pixel centre.  Every sample is a pure function of (scene, pixel, sample
 * index).
 */

#include <math.h>

#include "render/shading.h"

static inline sp__v3 surf_eval(const sp__surf *s, sp__v3 wo_l, sp__v3 wi_l, sp__v3 wo_w, sp__v3 wi_w,
                               float *pdf)
{
    if (!s->mix)
        return sp__bsdf_eval(s->b, wo_l, wi_l, pdf);
    float c = fabsf(wi_l.z);
    if (!(c >= 1e-7f)) {
        *pdf = 0;
        return sp__v3_make(0, 0, 0);
    }
    return sp__v3_scale(sp__mix_eval(s->mix, wo_w, wi_w, pdf), 1.0f / c);
}

/* Alpha cut-out at 0.5: a surface point with alpha below it is not there. */
int sp__alpha_test(void *user, uint32_t instance, uint32_t prim, float u, float v)
{
    const sp_frame *f = user;
    const sp__robject *o = &f->objects[instance];
    uint32_t k = o->model->mesh.slots[prim];
    const sp__rslot *slot = k < o->slot_count ? &o->slots[k] : &o->slots[0];
    if (!slot->has_alpha)
        return 1;
    float a = slot->params.alpha;
    if (slot->texture[SP_PARAM_ALPHA]) { /* the texture replaces the constant */
        sp__surface s;
        sp__mesh_surface(&o->model->mesh, prim, u, v, &s);
        float t[4];
        sp__texture_lookup(slot->texture[SP_PARAM_ALPHA], &slot->params.texture[SP_PARAM_ALPHA],
                           s.uv, t);
        a = t[0];
    }
    return a >= 0.5f;
}

static float power_heuristic(float a, float b)
{
    float a2 = a * a, b2 = b * b;
    return a2 + b2 > 0 ? a2 / (a2 + b2) : 0;
}

static sp__v3 offset_point(sp__v3 p, sp__v3 ng, sp__v3 dir)
{
    float s = sp__v3_dot(ng, dir) >= 0 ? 1.0f : -1.0f;
    float scale = RAY_EPS * sp__fmaxf(1.0f, sp__fmaxf(fabsf(p.x), sp__fmaxf(fabsf(p.y), fabsf(p.z))));
    return sp__v3_add(p, sp__v3_scale(ng, s * scale));
}

/* Cycles' transparent shadows: a shadow ray from org along dir (unit) up to
 * tmax passes through surfaces whose graph has Transparent closures, times
 * their summed weight (evaluated there as seen along the ray, Light Path
 * Is Shadow Ray set), and stops at anything else.  *T: the throughput;
 * returns 0 when blocked.  At most SHADOW_LAYERS surfaces (Cycles' default
 * for transparent bounces is 8 in the UI; the comparison scenes set 1024,
 * where 64 layers are never reached). */
#define SHADOW_LAYERS 64
static int shadow(const sp_frame *f, sp__v3 org, sp__v3 dir, float tmax, sp__v3 *T)
{
    *T = sp__v3_make(1, 1, 1);
    if (!f->transparent_shadows)
        return !sp__tlas_occluded(f->tlas, org, dir, 0, tmax);
    for (int layer = 0; layer < SHADOW_LAYERS; layer++) {
        sp__hit hit;
        if (!sp__tlas_intersect(f->tlas, org, dir, 0, tmax, &hit))
            return 1;
        sp__hitinfo h;
        sp__surface_at(f, &hit, &h);
        if (!h.slot->prog || !h.slot->prog->has_transparency)
            return 0;
        sp__pathinfo pi = {SP__PATH_SHADOW, hit.t, 0, 0, 0, 0, 0, 0, 0};
        sp__v3 t = sp__graph_transparency(f, &h, sp__v3_neg(dir), &pi);
        *T = sp__v3_mul(*T, t);
        if (!(sp__v3_max_component(*T) > 0))
            return 0;
        org = offset_point(h.p, h.ng, dir);
        if (isfinite(tmax))
            tmax -= sp__v3_length(sp__v3_sub(org, h.p)) + hit.t;
        if (!(tmax > 0))
            return 1;
    }
    return 0;
}

/* shadow(), or a free path for the shadow catcher's estimate of the light
 * without the objects (unoccluded). */
static int lit(const sp_frame *f, sp__v3 org, sp__v3 dir, float tmax, int unoccluded, sp__v3 *T)
{
    if (unoccluded) {
        *T = sp__v3_make(1, 1, 1);
        return 1;
    }
    return shadow(f, org, dir, tmax, T);
}

/* The solid-angle density of sample_sun's directions at cosine c from the
 * sun's centre, which is also the sun's radiance per unit strength there:
 * Cycles 3.4's distant light, a disc of radius tan(angle/2) one unit away
 * sampled uniformly by area (pdf invarea / cos^3, its eval_fac the same),
 * so a direction towards its rim is brighter than one at its centre
 * (1/cos^3 of the half angle: 1.6e-5 more at 0.53 degrees, 4.7 % at 20). */
static float sun_pdf(const sp__rlight *l, float c)
{
    return l->inv_disc_area / (c * c * c);
}

/* A direction towards the sun l, uniform over its disc of radius
 * tan(angle/2) one unit away (Cycles' distant_light_sample; polar mapping of
 * (u1, u2) onto the unit disc); *pdf = sun_pdf of it. */
static sp__v3 sample_sun(const sp__rlight *l, float u1, float u2, float *pdf)
{
    float r = l->tan_half_angle * sqrtf(u1);
    float phi = 2.0f * SP__PI * u2;
    sp__frame fr = sp__frame_from_normal(l->direction);
    sp__v3 d = sp__frame_to_world(&fr, sp__v3_make(r * cosf(phi), r * sinf(phi), 1.0f));
    float c = 1.0f / sqrtf(1.0f + r * r);  /* the cosine to the centre, exactly */
    *pdf = sun_pdf(l, c);
    return sp__v3_scale(d, c);
}

/* Radiance of directions that escape: the environment, plus the sun discs
 * for rays that are not camera rays (a sun is not seen directly). */
static sp__v3 escaped(const sp_frame *f, sp__v3 dir, int sp__camera_ray, float bsdf_pdf, int specular)
{
    sp__v3 L = sp__v3_make(0, 0, 0);
    if (f->env) {
        int mis = !sp__camera_ray && !specular;
        float lp;
        sp__v3 e = sp__envmap_eval_pdf(f->env->envmap, dir, &f->env_rot, f->env_intensity,
                                       mis ? &lp : NULL);
        if (mis)
            e = sp__v3_scale(e, power_heuristic(bsdf_pdf, f->pick_lamp * lp));
        L = sp__v3_add(L, e);
    }
    if (!sp__camera_ray)
        for (size_t i = 0; i < f->light_count; i++) {
            const sp__rlight *l = &f->lights[i];
            float c = sp__v3_dot(dir, l->direction);
            if (l->type != SP__DESC_SUN || c < l->cos_half_angle)
                continue;
            float lp = sun_pdf(l, c);
            float w = specular ? 1.0f : power_heuristic(bsdf_pdf, f->pick_lamp * lp);
            /* the radiance strength * pdf: Cycles' eval_fac = pdf */
            L = sp__v3_add(L, sp__v3_scale(l->color, l->strength * lp * w));
        }
    return L;
}

/* Point lights with a radius, as rays that scattered see them: Cycles 3.4
 * intersects a point light of radius r as a disc of radius r facing the
 * ray's origin (sp__point_disc_hit), of radiance intensity / (pi r^2) (its
 * eval_fac (1/4pi) (1/(pi r^2)) times the power), and the ray goes on past
 * it (a light is not a surface).  After a specular (delta) bounce with the
 * full weight (light sampling cannot reach such paths, Cycles'
 * PATH_RAY_MIS_SKIP), after any other with the power heuristic against
 * direct_light's sampling of the disc: bsdf_pdf the density of the last
 * scattering's direction, t0 the length of the path from that scattering
 * to org (straight through Transparent surfaces); the light's density is
 * taken from the scattering point, as Cycles does (it moves the ray's
 * origin back by mis_ray_t for the light's pdf), of the disc facing it. */
static sp__v3 point_discs(const sp_frame *f, sp__v3 org, sp__v3 dir, float tmax, float t0,
                          float bsdf_pdf, int specular)
{
    sp__v3 L = sp__v3_make(0, 0, 0);
    for (size_t i = 0; i < f->light_count; i++) {
        const sp__rlight *l = &f->lights[i];
        if (l->type != SP__DESC_POINT || !(l->radius > 0) || !(l->intensity > 0))
            continue;
        float t;
        if (!sp__point_disc_hit(l, org, dir, tmax, &t))
            continue;
        float w = 1.0f;
        if (!specular) {
            sp__v3 from = sp__v3_sub(org, sp__v3_scale(dir, t0));
            w = power_heuristic(bsdf_pdf,
                                f->pick_lamp * sp__point_disc_pdf(l, from, dir, t0 + t));
        }
        L = sp__v3_add(L, sp__v3_scale(l->color, l->intensity * l->inv_disc_area * w));
    }
    return L;
}

/* The solid-angle density with which direct_light samples the point of area
 * light l at distance t along a direction meeting its front at cosine cl:
 * a uniform point of its square. */
static float area_light_pdf(const sp__rlight *l, float t, float cl)
{
    float area = 4 * l->half_size * l->half_size;
    return t * t / (cl * area); /* cl > 0 */
}

/* The area lights a ray from org along the unit dir meets before tmax, as a
 * ray that scattered sees them (Cycles 3.4 intersects its area lights with
 * BSDF rays; camera rays never see a light here): one-sided (the front, the
 * side l->direction points to), of radiance l->radiance l->color, and the
 * ray goes on past them (Cycles counts a light hit as a transparent bounce:
 * a light is not a surface).  After a specular (delta) bounce with the full
 * weight (light sampling cannot reach such paths), after any other with the
 * power heuristic against direct_light's sampling of the same point: bsdf_pdf
 * the density of the last scattering's direction, t0 the length of the path
 * from that scattering to org (straight through Transparent surfaces). */
static sp__v3 area_lights(const sp_frame *f, sp__v3 org, sp__v3 dir, float tmax, float t0,
                          float bsdf_pdf, int specular)
{
    sp__v3 L = sp__v3_make(0, 0, 0);
    for (size_t i = 0; i < f->light_count; i++) {
        const sp__rlight *l = &f->lights[i];
        if (l->type != SP__DESC_AREA || !(l->radiance > 0))
            continue;
        float cl = -sp__v3_dot(dir, l->direction);
        if (!(cl > 0)) /* the back or edge on: dark */
            continue;
        float t = sp__v3_dot(sp__v3_sub(org, l->position), l->direction) / cl;
        if (!(t > 0) || !(t < tmax))
            continue;
        sp__v3 q = sp__v3_sub(sp__v3_add(org, sp__v3_scale(dir, t)), l->position);
        if (fabsf(sp__v3_dot(q, l->frame.t)) > l->half_size ||
            fabsf(sp__v3_dot(q, l->frame.b)) > l->half_size)
            continue;
        float w = specular ? 1.0f
                           : power_heuristic(bsdf_pdf,
                                             f->pick_lamp * area_light_pdf(l, t0 + t, cl));
        L = sp__v3_add(L, sp__v3_scale(l->color, l->radiance * w));
    }
    return L;
}

/* A direction is reflected or transmitted by the geometric surface, as in
 * Cycles (which picks reflection or transmission by the side of the true
 * normal): with a shading (interpolated or normal-mapped) normal the two
 * can disagree, and such directions carry no light: no light leaks through
 * the surface from below. */
static int same_side(const sp__hitinfo *h, sp__v3 dir, sp__v3 wi_local, sp__v3 wo_world,
                     sp__v3 wo_local)
{
    float geo = sp__v3_dot(dir, h->ng) * sp__v3_dot(wo_world, h->ng);
    float shading = wi_local.z * wo_local.z;
    return (geo > 0) == (shading > 0);
}

/* The light-strategy density of the MIS weights of emitting triangles at a
 * point at distance t from the shading point, seen at |cos| cl there: Cycles
 * 3.4's (a triangle by area, within the triangle group's pick,
 * sp__frame_light_picks) in solid angle, for the BSDF ray that hits the
 * point and for emitter_light's sample of it alike, so that the two weights
 * still add up to 1 (emitter_light's estimate divides by its own density). */
static float emitter_mis_pdf(const sp_frame *f, float t2, float cl)
{
    return f->pick_emitter_area * t2 / cl; /* cl = 0: infinite, weight 0 */
}

/* The MIS density of hit (a hit of an emitting triangle at distance hit->t
 * along the unit dir, geometric normal ng), for the weight of a BSDF ray
 * that found it; 0 for triangles emitter_light never samples.
 * t: the distance from the last scattering (through Transparent surfaces) */
static float emitter_pdf(const sp_frame *f, const sp__hit *hit, sp__v3 ng, sp__v3 dir, float t)
{
    size_t base = f->emit_base[hit->instance];
    if (base == SIZE_MAX)
        return 0;
    size_t e = base + hit->prim;
    float prob = sp__distribution1d_bin_probability(&f->emit_dist, (int)e);
    if (!(prob > 0) || !(f->emit_area[e] > 0))
        return 0;
    return emitter_mis_pdf(f, t * t, fabsf(sp__v3_dot(ng, dir)));
}

/* One light sample of the emitting triangles: a triangle by its weight
 * (u[0]), a uniform point on it (u[1], u[2]), its emission (both sides, as
 * where a path hits it) towards the shading point, MIS against the BSDF. */
static sp__v3 emitter_light(const sp_frame *f, const sp__hitinfo *h, const sp__surf *b,
                            const sp__frame *sf, sp__v3 wo_local, sp__v3 wo_world,
                            const float u[3])
{
    sp__v3 zero = sp__v3_make(0, 0, 0);
    float prob;
    int e = sp__distribution1d_sample_discrete(&f->emit_dist, u[0], &prob);
    if (!(prob > 0) || !(f->emit_area[e] > 0))
        return zero;
    sp__hit lh;
    lh.instance = f->emit_object[e];
    lh.prim = (uint32_t)((size_t)e - f->emit_base[lh.instance]);
    float r = sqrtf(u[1]);
    lh.u = r * (1.0f - u[2]);
    lh.v = r * u[2];
    lh.t = 0;
    if (!sp__alpha_test((void *)f, lh.instance, lh.prim, lh.u, lh.v))
        return zero; /* a hole: no surface there */
    sp__hitinfo l;
    sp__surface_at(f, &lh, &l);
    sp__bsdf_params lbp;
    sp__v3 Le, lns;
    int lmapped;
    if (l.slot->prog) { /* a graph: its emission towards the shading point */
        static const sp__pathinfo lp = {0, 0, 0, 0, 0, 0, 0, 0, 0};
        sp__mix lmix;
        float lhold;
        sp__v3 to = sp__v3_normalize(sp__v3_sub(h->p, l.p));
        sp__graph_material(f, &l, to, &lp, &lbp, &Le, &lns, &lmapped, &lmix, &lhold);
    } else {
        sp__material_at(&l, &lbp, &Le, &lns, &lmapped);
    }
    if (!(sp__v3_max_component(Le) > 0))
        return zero;
    sp__v3 d = sp__v3_sub(l.p, h->p);
    float d2 = sp__v3_dot(d, d);
    if (!(d2 > 0))
        return zero;
    float dist = sqrtf(d2);
    sp__v3 dir = sp__v3_scale(d, 1.0f / dist);
    float cl = fabsf(sp__v3_dot(l.ng, dir));
    if (!(cl > 0))
        return zero;
    float pdf = prob / f->emit_area[e] * d2 / cl;
    sp__v3 wi = sp__frame_to_local(sf, dir);
    if (!isfinite(pdf) || !same_side(h, dir, wi, wo_world, wo_local))
        return zero;
    float bpdf;
    sp__v3 fv = surf_eval(b, wo_local, wi, wo_world, dir, &bpdf);
    if (!(sp__v3_max_component(fv) > 0))
        return zero;
    /* the shadow ray from the offset origin to the light point itself, so
     * that it stops short of the emitter by its own margin */
    sp__v3 o = offset_point(h->p, h->ng, dir);
    sp__v3 od = sp__v3_sub(l.p, o);
    float odist = sp__v3_length(od);
    sp__v3 T;
    if (!(odist > 0) ||
        !shadow(f, o, sp__v3_scale(od, 1.0f / odist), odist * (1.0f - 1e-4f), &T))
        return zero;
    float w = power_heuristic(emitter_mis_pdf(f, d2, cl), bpdf);
    return sp__v3_mul(T, sp__v3_scale(sp__v3_mul(fv, Le), fabsf(wi.z) * w / pdf));
}

/* Next-event estimation from one surface point: every light once, and the
 * environment by importance sampling, with MIS against the BSDF; the light
 * densities of the weights (here and where BSDF rays find the lights) are
 * times Cycles 3.4's pick probability of the light (sp__frame_light_picks),
 * so that the weights are Cycles', which picks one light per bounce. */
static sp__v3 direct_light(const sp_frame *f, const sp__hitinfo *h, const sp__surf *b,
                           const sp__frame *sf, sp__v3 wo_local, sp__v3 wo_world,
                           const float *u, int *ucount, int unoccluded)
{
    sp__v3 L = sp__v3_make(0, 0, 0);
    int k = 0;
    if (f->env) {
        sp__v3 dir;
        float pdf;
        sp__v3 e = sp__envmap_sample_rotated(f->env->envmap, u[k], u[k + 1], &f->env_rot,
                                             f->env_intensity, &dir, &pdf);
        k += 2;
        if (pdf > 0 && sp__v3_max_component(e) > 0 &&
            same_side(h, dir, sp__frame_to_local(sf, dir), wo_world, wo_local)) {
            sp__v3 wi = sp__frame_to_local(sf, dir);
            float bpdf;
            sp__v3 fv = surf_eval(b, wo_local, wi, wo_world, dir, &bpdf);
            sp__v3 T;
            if (sp__v3_max_component(fv) > 0 &&
                lit(f, offset_point(h->p, h->ng, dir), dir, INFINITY, unoccluded, &T)) {
                float w = power_heuristic(f->pick_lamp * pdf, bpdf);
                L = sp__v3_add(L, sp__v3_mul(T, sp__v3_scale(sp__v3_mul(fv, e),
                                                             fabsf(wi.z) * w / pdf)));
            }
        }
    }
    for (size_t i = 0; i < f->light_count; i++) {
        const sp__rlight *l = &f->lights[i];
        float u1 = u[k], u2 = u[k + 1];
        k += 2;
        sp__v3 dir, Li;
        float dist, pdf = 0;
        int delta = 0;
        if (l->type == SP__DESC_SUN) {
            if (l->strength <= 0)
                continue;
            dir = sample_sun(l, u1, u2, &pdf);
            Li = sp__v3_scale(l->color, l->strength * pdf);
            dist = INFINITY;
        } else if (l->type == SP__DESC_POINT && l->radius > 0) {
            /* Cycles 3.4's disc facing the shading point (lights.c), MIS
             * against the BSDF rays that hit it (point_discs) */
            if (l->intensity <= 0 ||
                !sp__point_disc_sample(l, h->p, u1, u2, &dir, &dist, &pdf))
                continue;
            Li = sp__v3_scale(l->color, l->intensity * l->inv_disc_area);
        } else if (l->type == SP__DESC_POINT) {
            sp__v3 d = sp__v3_sub(l->position, h->p);
            float d2 = sp__v3_dot(d, d);
            if (!(d2 > 0) || l->intensity <= 0)
                continue;
            dist = sqrtf(d2);
            dir = sp__v3_scale(d, 1.0f / dist);
            Li = sp__v3_scale(l->color, l->intensity / d2);
            delta = 1;
        } else {
            if (l->radiance <= 0)
                continue;
            sp__v3 q = sp__v3_add(l->position,
                                  sp__v3_add(sp__v3_scale(l->frame.t, (2 * u1 - 1) * l->half_size),
                                             sp__v3_scale(l->frame.b, (2 * u2 - 1) * l->half_size)));
            sp__v3 d = sp__v3_sub(q, h->p);
            float d2 = sp__v3_dot(d, d);
            if (!(d2 > 0))
                continue;
            dist = sqrtf(d2);
            dir = sp__v3_scale(d, 1.0f / dist);
            float cl = -sp__v3_dot(dir, l->direction);
            if (cl <= 0)
                continue;
            /* solid-angle pdf of uniform area sampling, MIS against the
             * BSDF rays that hit the light (area_lights) */
            pdf = area_light_pdf(l, dist, cl);
            Li = sp__v3_scale(l->color, l->radiance);
        }
        sp__v3 wi = sp__frame_to_local(sf, dir);
        if (!same_side(h, dir, wi, wo_world, wo_local))
            continue;
        float bpdf;
        sp__v3 fv = surf_eval(b, wo_local, wi, wo_world, dir, &bpdf);
        if (!(sp__v3_max_component(fv) > 0))
            continue;
        float tmax = isfinite(dist) ? dist * (1.0f - 1e-4f) : INFINITY;
        sp__v3 T;
        if (!lit(f, offset_point(h->p, h->ng, dir), dir, tmax, unoccluded, &T))
            continue;
        float w = delta ? 1.0f : power_heuristic(f->pick_lamp * pdf, bpdf);
        float scale = fabsf(wi.z) * w / (delta ? 1.0f : pdf);
        L = sp__v3_add(L, sp__v3_mul(T, sp__v3_scale(sp__v3_mul(fv, Li), scale)));
    }
    if (f->emit_count) {
        /* without the objects (the shadow catcher's reference), their
         * emitting triangles are absent too */
        if (!unoccluded)
            L = sp__v3_add(L, emitter_light(f, h, b, sf, wo_local, wo_world, u + k));
        k += 3;
    }
    *ucount = k;
    return L;
}

/* Dimensions per bounce: 2 BSDF + 1 lobe + 1 roulette, then 2 per light. */
static float sample_dim(const sp_frame *f, sp__pixel_seeds *seeds, uint32_t index, uint32_t dim,
                        float cache[4], uint32_t *cached_group)
{
    uint32_t g = dim / 4;
    if (g != *cached_group) {
        sp__pixel_sample4_seeded(&f->sampler, seeds, index, g, cache);
        *cached_group = g;
    }
    return cache[dim % 4];
}

void sp__camera_ray(const sp_frame *f, double px, double py, sp__v3 *org, sp__v3 *dir)
{
    /* film -> output pixel coordinates (exact: whole-pixel offsets) */
    px -= f->os_left;
    py -= f->os_top;
    double yc = (py - f->cy) / f->fy;
    double xc = (px - f->cx - f->skew * yc) / f->fx;
    sp__v3 d = sp__v3_normalize(sp__v3_make((float)xc, (float)-yc, -1.0f));
    *dir = sp__v3_normalize(sp__xform_vector(&f->cam_to_world, d));
    *org = sp__v3_make(f->cam_to_world.m[3], f->cam_to_world.m[7], f->cam_to_world.m[11]);
}

static int is_catcher(const sp_frame *f, const sp__hit *hit)
{
    return f->ground_mode == SP__GROUND_CATCHER && hit->instance == f->object_count;
}

/* The first hit of a camera ray, which the shadow catcher does not stop
 * (hit->t: the distance from org). */
static int camera_hit(const sp_frame *f, sp__v3 org, sp__v3 dir, sp__hit *hit)
{
    if (!sp__tlas_intersect(f->tlas, org, dir, 0, INFINITY, hit))
        return 0;
    if (!is_catcher(f, hit))
        return 1;
    sp__v3 o = offset_point(sp__v3_add(org, sp__v3_scale(dir, hit->t)), sp__v3_make(0, 0, 1), dir);
    if (!sp__tlas_intersect(f->tlas, o, dir, 0, INFINITY, hit))
        return 0;
    hit->t += sp__v3_length(sp__v3_sub(o, org));
    return 1;
}

/* The transparent passes of one path (Cycles' transparent_max_bounces, which
 * the comparison scenes set to this; Blender's UI default is 8): after this
 * many, the next surface only adds its emission. */
#define MAX_TRANSPARENT 1024u

/* The summed weight of a mixture's Transparent closures: what goes on
 * through a surface reached after the last bounce (Cycles keeps only its
 * transparent closure there). */
static sp__v3 transparent_weight(const sp__mix *m)
{
    sp__v3 t = sp__v3_make(0, 0, 0);
    for (int i = 0; i < m->count; i++)
        if (m->c[i].type == SP__CL_TRANSPARENT)
            t = sp__v3_add(t, m->c[i].weight);
    return t;
}

/* Russian roulette from the fourth bounce on: the path survives with
 * probability min(0.95, max component of beta), its weight divided by it. */
static int survives(sp__v3 *beta, float rr, uint32_t bounce)
{
    if (bounce < 3)
        return 1;
    float q = sp__fminf(0.95f, sp__v3_max_component(*beta));
    if (rr >= q)
        return 0;
    *beta = sp__v3_scale(*beta, 1.0f / q);
    return 1;
}

/* One path from org along dir, its random numbers from dimension *dimp on
 * (*dimp: the next unused one on return).
 *
 * Passes through Transparent closures are not bounces (Cycles 3.4's
 * path_state_next): they count in their own transparent_bounce, limited by
 * MAX_TRANSPARENT, keep the ray's Light Path flags and the MIS state of the
 * last scattering, and a path that has made max_bounces bounces still goes on
 * through the transparent part of the surfaces it reaches (Cycles'
 * PATH_RAY_TERMINATE_AFTER_TRANSPARENT), adding their emission.  The camera
 * ray's coverage and crypto item are those of its first hit, and the shadow
 * catcher splits only at the first hit, as before.
 *
 * A camera path (without == NULL) returns its radiance; *alpha: the camera
 * ray's coverage (0 missed, 1 hit, 1 - holdout for a holdout); *item: 0
 * when it missed, else the crypto_item of the slot it hit first.  With cs
 * (a scene with a shadow catcher), a camera ray whose first hit is the
 * catcher records the catcher's paths in cs and goes on through it: the
 * catcher is invisible to camera rays; within a dome's radius the path ends
 * there instead, with the environment seen from the dome's capture point.
 *
 * A catcher path (without != NULL; the ray's first hit is the catcher)
 * returns the radiance the catcher sends along -dir with the objects, and
 * *without the same estimate, with the same numbers, as if there were no
 * objects: the direct light unoccluded (a plane does not shadow itself) and
 * no emitting triangles, the first bounce's ray escaping. */
static sp__v3 trace(const sp_frame *f, sp__pixel_seeds *seeds, uint32_t index, sp__v3 org,
                    sp__v3 dir, uint32_t *dimp, float *alpha, uint32_t *item,
                    sp__catcher_sample *cs, sp__v3 *without)
{
    sp__v3 L = sp__v3_make(0, 0, 0), beta = sp__v3_make(1, 1, 1);
    sp__v3 Lw = L;              /* catcher path: without the objects */
    float last_pdf = 0;
    int specular = 0;
    int camera = 1;             /* no scattering yet: only straight passes (Transparent) */
    float mis_t = 0;            /* the straight passes' length since the last scattering */
    uint32_t dim = *dimp, group = UINT32_MAX;
    float cache[4];
    size_t nlights = f->light_count + (f->env ? 1 : 0);
    sp__pathinfo pi = {SP__PATH_CAMERA, 0, 0, 0, 0, 0, sp__camera_spread(f, dir), 0, 0};
    float alpha0;
    uint32_t item0;
    if (!alpha)
        alpha = &alpha0;
    if (!item)
        item = &item0;
    *alpha = 0;
    *item = 0;
    uint32_t bounce = 0;         /* scatterings (Light Path's Ray Depth) */
    uint32_t tbounce = 0;        /* Transparent passes (Transparent Depth) */
    for (uint32_t hits = 0;; hits++) { /* path vertices */
        sp__hit hit;
        if (without && hits == 1) { /* the objects absent: the first bounce escapes */
            Lw = sp__v3_add(Lw, sp__v3_mul(beta, escaped(f, dir, 0, last_pdf, specular)));
            if (f->area_count)
                Lw = sp__v3_add(Lw, sp__v3_mul(beta, area_lights(f, org, dir, INFINITY, mis_t,
                                                                 last_pdf, specular)));
            if (f->point_disc_count)
                Lw = sp__v3_add(Lw, sp__v3_mul(beta, point_discs(f, org, dir, INFINITY, mis_t,
                                                                 last_pdf, specular)));
        }
        int seen = sp__tlas_intersect(f->tlas, org, dir, 0, INFINITY, &hit);
        if (!camera && f->point_disc_count)
            L = sp__v3_add(L, sp__v3_mul(beta, point_discs(f, org, dir, seen ? hit.t : INFINITY,
                                                           mis_t, last_pdf, specular)));
        if (!camera && f->area_count)
            L = sp__v3_add(L, sp__v3_mul(beta, area_lights(f, org, dir, seen ? hit.t : INFINITY,
                                                           mis_t, last_pdf, specular)));
        if (!seen) {
            L = sp__v3_add(L, sp__v3_mul(beta, escaped(f, dir, camera, last_pdf, specular)));
            break;
        }
        if (hits == 0 && cs && !cs->hit && is_catcher(f, &hit)) {
            /* the catcher's two estimates, then on through it */
            cs->hit = 1;
            cs->with = trace(f, seeds, index, org, dir, &dim, NULL, NULL, NULL, &cs->without);
            group = UINT32_MAX;
            sp__v3 p = sp__v3_add(org, sp__v3_scale(dir, hit.t));
            if (f->dome_radius > 0 &&
                p.x * p.x + p.y * p.y <= f->dome_radius * f->dome_radius) {
                /* the dome: the environment as seen from its capture point */
                p.z = -f->dome_height;
                L = sp__v3_add(L, escaped(f, sp__v3_normalize(p), 1, 0, 0));
                break;
            }
            org = offset_point(sp__v3_add(org, sp__v3_scale(dir, hit.t)), sp__v3_make(0, 0, 1),
                               dir);
            hits--; /* the catcher is not a vertex of the camera path */
            continue;
        }
        sp__hitinfo h;
        sp__surface_at(f, &hit, &h);
        if (hits == 0) {
            *alpha = 1;
            *item = h.slot->crypto_item;
        }
        sp__bsdf_params bp;
        sp__v3 emission, ns;
        int mapped;
        sp__v3 wo = sp__v3_neg(dir);
        int use_mix = 0;
        sp__mix mix;
        if (h.slot->prog) {
            float holdout;
            pi.length = hit.t;
            pi.depth = (int)bounce;
            pi.transparent = (int)tbounce;
            pi.distance += hit.t;
            use_mix = sp__graph_material(f, &h, wo, &pi, &bp, &emission, &ns, &mapped, &mix, &holdout);
            if (hits == 0 && holdout > 0) /* a holdout: transparent in alpha, black */
                *alpha = sp__fmaxf(0.0f, 1.0f - holdout);
        } else {
            sp__material_at(&h, &bp, &emission, &ns, &mapped);
        }
        /* emission counts where hit, on both sides as Cycles does; after a
         * non-specular bounce with the MIS weight against its light
         * sampling (direct_light) */
        if (sp__v3_max_component(emission) > 0) {
            if (!camera && !specular && f->emit_count)
                emission = sp__v3_scale(
                    emission, power_heuristic(last_pdf, emitter_pdf(f, &hit, h.ng, dir,
                                                                    mis_t + hit.t)));
            L = sp__v3_add(L, sp__v3_mul(beta, emission));
            if (without && hits == 0)
                Lw = sp__v3_add(Lw, sp__v3_mul(beta, emission));
        }
        if (tbounce >= MAX_TRANSPARENT)
            break;
        if (bounce >= f->max_bounces) {
            /* past the last bounce: on through the transparent part only */
            sp__v3 t = use_mix ? transparent_weight(&mix) : sp__v3_make(0, 0, 0);
            if (!(sp__v3_max_component(t) > 0))
                break;
            beta = sp__v3_mul(beta, t);
            mis_t += hit.t;
            org = offset_point(h.p, h.ng, dir);
            tbounce++;
            continue;
        }
        /* shading normal on the side of the geometric normal */
        if (sp__v3_dot(ns, h.ng) < 0)
            ns = sp__v3_neg(ns);
        sp__frame sf = sp__frame_from_normal(ns);
        sp__v3 wo_local = sp__frame_to_local(&sf, wo);
        sp__bsdf b;
        if (!use_mix) {
            sp__bsdf_init(&b, &bp);
            if (mapped) /* Cycles' bump shadowing of the diffuse lobe */
                sp__bsdf_set_geometric_normal(&b, sp__frame_to_local(&sf, h.ng));
        }
        sp__surf sb = {&b, use_mix ? &mix : NULL};
        /* the dimensions of a bounce, in order: the BSDF sample (3), the
         * roulette (1), then two per light (the environment first) */
        float u[3] = {sample_dim(f, seeds, index, dim, cache, &group),
                      sample_dim(f, seeds, index, dim + 1, cache, &group),
                      sample_dim(f, seeds, index, dim + 2, cache, &group)};
        float rr = sample_dim(f, seeds, index, dim + 3, cache, &group);
        dim += 4;
        /* light sampling: 2 per light, then 3 for the emitting triangles */
        float lu[2 * 64 + 3];
        size_t nl = nlights < 64 ? nlights : 64;
        size_t nu = 2 * nl + (f->emit_count ? 3 : 0);
        for (size_t i = 0; i < nu; i++)
            lu[i] = sample_dim(f, seeds, index, dim + (uint32_t)i, cache, &group);
        dim += (uint32_t)nu;
        int used;
        sp__v3 Ld = direct_light(f, &h, &sb, &sf, wo_local, wo, lu, &used, 0);
        if (sp__finite3(Ld))
            L = sp__v3_add(L, sp__v3_mul(beta, Ld));
        if (without && hits == 0) {
            sp__v3 Ld0 = direct_light(f, &h, &sb, &sf, wo_local, wo, lu, &used, 1);
            if (sp__finite3(Ld0))
                Lw = sp__v3_add(Lw, sp__v3_mul(beta, Ld0));
        }
        /* continue the path */
        sp__v3 wi;
        float pdf;
        unsigned flags;
        sp__v3 w, next;
        if (!use_mix) {
            w = sp__bsdf_sample(&b, wo_local, u, &wi, &pdf, &flags);
            if (!(sp__v3_max_component(w) > 0) || !sp__finite3(w))
                break;
            next = sp__v3_normalize(sp__frame_to_world(&sf, wi));
        } else {
            w = sp__mix_sample(&mix, wo, u, &next, &pdf, &flags);
            if (!(sp__v3_max_component(w) > 0) || !sp__finite3(w))
                break;
        }
        if (flags & SP__BSDF_STRAIGHT) {
            /* a Transparent closure: the ray goes on as it was (Cycles' transparent
             * bounce): the same ray type for the Light Path node and the lights, the
             * MIS state of the last scattering (lights and emitters reached through
             * transparency are weighted against that scattering's light sampling, which
             * saw them through the transparent shadows) */
            beta = sp__v3_mul(beta, w);
            mis_t += hit.t;
            dir = next;
            org = offset_point(h.p, h.ng, dir);
            if (!survives(&beta, rr, tbounce))
                break;
            tbounce++;
            continue;
        }
        camera = 0;
        mis_t = 0;
        /* what the next hit's Light Path node sees */
        pi.flags = (flags & SP__BSDF_TRANSMIT) ? SP__PATH_TRANSMIT : SP__PATH_REFLECT;
        if (flags & SP__BSDF_DIFFUSE) {
            pi.flags |= SP__PATH_DIFFUSE;
            pi.diffuse++;
        } else {
            pi.flags |= SP__PATH_GLOSSY | ((flags & SP__BSDF_SPECULAR) ? SP__PATH_SINGULAR : 0u);
            pi.glossy++;
        }
        if (flags & SP__BSDF_TRANSMIT)
            pi.transmission++;
        beta = sp__v3_mul(beta, w);
        specular = (flags & SP__BSDF_SPECULAR) != 0;
        last_pdf = pdf;
        dir = next;
        org = offset_point(h.p, h.ng, dir);
        if (!survives(&beta, rr, bounce))
            break;
        bounce++;
    }
    *dimp = dim;
    if (without)
        *without = Lw;
    return L;
}

/* A camera path from dimension 2 on (the pixel position takes 0 and 1). */
sp__v3 sp__trace_path(const sp_frame *f, sp__pixel_seeds *seeds, uint32_t index, sp__v3 org,
                      sp__v3 dir, float *alpha, uint32_t *item, sp__catcher_sample *cs)
{
    uint32_t dim = 2;
    return trace(f, seeds, index, org, dir, &dim, alpha, item, cs, NULL);
}

/* The ground-truth passes, from the ray through the pixel centre. */
void sp__pixel_aovs(sp_frame *f, uint32_t x, uint32_t y)
{
    size_t i = (size_t)y * f->width + x;
    sp__v3 org, dir;
    sp__camera_ray(f, x + 0.5, y + 0.5, &org, &dir);
    sp__hit hit;
    f->depth[i] = INFINITY;
    if (!camera_hit(f, org, dir, &hit))
        return;
    sp__hitinfo h;
    sp__surface_at(f, &hit, &h);
    sp__bsdf_params bp;
    sp__v3 emission, ns;
    int mapped, use_mix = 0;
    sp__mix mix;
    if (h.slot->prog) {
        static const sp__pathinfo pi = {SP__PATH_CAMERA, 0, 0, 0, 0, 0, 0, 0, 0};
        sp__pathinfo p = pi;
        float holdout;
        p.length = p.distance = hit.t;
        p.spread = sp__camera_spread(f, dir);
        use_mix = sp__graph_material(f, &h, sp__v3_neg(dir), &p, &bp, &emission, &ns, &mapped, &mix,
                                 &holdout);
    } else {
        sp__material_at(&h, &bp, &emission, &ns, &mapped);
    }
    sp__v3 view = sp__v3_make(-f->cam_to_world.m[2], -f->cam_to_world.m[6], -f->cam_to_world.m[10]);
    f->depth[i] = hit.t * sp__v3_dot(dir, sp__v3_normalize(view));
    f->normal[3 * i] = ns.x;
    f->normal[3 * i + 1] = ns.y;
    f->normal[3 * i + 2] = ns.z;
    sp__v3 a;
    if (use_mix) {
        a = sp__mix_albedo(&mix, sp__v3_neg(dir));
    } else {
        sp__bsdf b;
        sp__bsdf_init(&b, &bp);
        sp__v3 n = sp__v3_dot(ns, h.ng) < 0 ? sp__v3_neg(ns) : ns;
        sp__frame sf = sp__frame_from_normal(n);
        a = sp__bsdf_albedo(&b, sp__frame_to_local(&sf, sp__v3_neg(dir)));
    }
    f->albedo[3 * i] = a.x;
    f->albedo[3 * i + 1] = a.y;
    f->albedo[3 * i + 2] = a.z;
    f->instance[i] = (float)h.obj->instance;
    f->class_id[i] = (float)h.obj->class_id;
    f->material[i] = (float)h.slot->material_id;
}

float sp__frame_effect_coverage(const sp_frame *f, double px, double py)
{
    sp__v3 org, dir;
    sp__camera_ray(f, px, py, &org, &dir);
    sp__hit hit;
    if (!camera_hit(f, org, dir, &hit))
        return 0.0f;
    sp__hitinfo h;
    sp__surface_at(f, &hit, &h);
    if (!h.slot->effect_count)
        return 0.0f;
    sp__bsdf_params bp;
    sp__v3 emission, ns;
    int mapped;
    if (h.slot->prog) { /* a graph: the coverage over its first closure */
        sp__pathinfo pi = {SP__PATH_CAMERA, hit.t, 0, 0, 0, 0, sp__camera_spread(f, dir), hit.t, 0};
        sp__mix mix;
        float holdout;
        sp__rslot tmp = *h.slot;
        tmp.effect_count = 0; /* evaluate without effects, then measure them */
        sp__hitinfo h2 = h;
        h2.slot = &tmp;
        if (sp__graph_material(f, &h2, sp__v3_neg(dir), &pi, &bp, &emission, &ns, &mapped, &mix,
                           &holdout)) {
            bp.base_color = mix.count ? mix.c[0].weight : sp__v3_make(0, 0, 0);
            bp.metallic = 0;
            bp.roughness = 0.5f;
            bp.specular = 0.5f;
            bp.ior = 1.45f;
            bp.transmission = 0;
        }
    } else {
        sp__material_textured(&h, &bp, &emission, &ns, &mapped);
    }
    return sp__apply_effects(&h, &bp, &ns, &mapped);
}

/* One more sample of `item` in a pixel's Cryptomatte entries. */

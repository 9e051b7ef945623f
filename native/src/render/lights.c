/*
 * lights.c - the scene's lights (sun, point, area, blackbody colours) and the
 * emitter entries of emissive surfaces, for next-event estimation.
 */

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "render/render_internal.h"

/* --- lights ------------------------------------------------------------------ */

/* Linear Rec.709 color of a black body at temperature t (kelvin), scaled to
 * unit luminance: Planck's law integrated against the CIE 1931 2-degree
 * observer (the multi-lobe Gaussian fit of Wyman, Sloan and Shirley 2013),
 * 380..780 nm in 5 nm steps, XYZ to linear sRGB primaries, negatives
 * clipped. */
static sp__v3 blackbody_rgb(double t)
{
    double X = 0, Y = 0, Z = 0;
    for (double nm = 380; nm <= 780; nm += 5) {
        double l = nm * 1e-9;
        double planck = 1.0 / (pow(l, 5) * (exp(1.4387769e-2 / (l * t)) - 1.0));
        double t1 = (nm - 442.0) * (nm < 442.0 ? 0.0624 : 0.0374);
        double t2 = (nm - 599.8) * (nm < 599.8 ? 0.0264 : 0.0323);
        double t3 = (nm - 501.1) * (nm < 501.1 ? 0.0490 : 0.0382);
        double x = 0.362 * exp(-0.5 * t1 * t1) + 1.056 * exp(-0.5 * t2 * t2) -
                   0.065 * exp(-0.5 * t3 * t3);
        double y1 = (nm - 568.8) * (nm < 568.8 ? 0.0213 : 0.0247);
        double y2 = (nm - 530.9) * (nm < 530.9 ? 0.0613 : 0.0322);
        double y = 0.821 * exp(-0.5 * y1 * y1) + 0.286 * exp(-0.5 * y2 * y2);
        double z1 = (nm - 437.0) * (nm < 437.0 ? 0.0845 : 0.0278);
        double z2 = (nm - 459.0) * (nm < 459.0 ? 0.0385 : 0.0725);
        double z = 1.217 * exp(-0.5 * z1 * z1) + 0.681 * exp(-0.5 * z2 * z2);
        X += planck * x;
        Y += planck * y;
        Z += planck * z;
    }
    if (!(Y > 0))
        return sp__v3_make(1, 1, 1);
    X /= Y;
    Z /= Y;
    Y = 1;
    double r = 3.2404542 * X - 1.5371385 * Y - 0.4985314 * Z;
    double g = -0.9692660 * X + 1.8760108 * Y + 0.0415560 * Z;
    double b = 0.0556434 * X - 0.2040259 * Y + 1.0572252 * Z;
    sp__v3 c = sp__v3_make((float)fmax(r, 0), (float)fmax(g, 0), (float)fmax(b, 0));
    float lum = sp__luminance(c);
    return lum > 0 ? sp__v3_scale(c, 1.0f / lum) : sp__v3_make(1, 1, 1);
}

void sp__frame_build_lights(sp_frame *f)
{
    for (size_t i = 0; i < f->desc.light_count; i++) {
        const sp__desc_light *d = &f->desc.lights[i];
        sp__rlight *l = &f->lights[f->light_count++];
        memset(l, 0, sizeof *l);
        l->type = d->type;
        l->color = sp__v3_make((float)d->color[0], (float)d->color[1], (float)d->color[2]);
        if (d->has_temperature)
            l->color = sp__v3_mul(l->color, blackbody_rgb(d->temperature));
        l->direction = sp__v3_normalize(sp__v3_make((float)d->direction[0],
                                                    (float)d->direction[1],
                                                    (float)d->direction[2]));
        l->position = sp__v3_make((float)d->position[0], (float)d->position[1],
                                  (float)d->position[2]);
        switch (d->type) {
        case SP__DESC_SUN: {
            /* Blender's sun: strength = irradiance (W/m^2) on a surface
             * facing it, from the directions within angle/2 of its own.
             * Cycles 3.4's distant light spreads it uniformly over a disc
             * of radius tan(angle/2) one unit away (light.cpp: radius,
             * invarea, cosangle), i.e. the radiance strength * invarea /
             * cos^3 of the angle from the centre (sun_pdf in
             * integrator.c). */
            double half = 0.5 * d->angle * (SP__PI_D / 180.0);
            if (half < 1e-4)
                half = 1e-4;
            double t = tan(half);
            l->cos_half_angle = (float)cos(half);
            l->tan_half_angle = (float)t;
            l->inv_disc_area = (float)(1.0 / (SP__PI_D * t * t));
            l->strength = (float)d->strength;
            break;
        }
        case SP__DESC_POINT:
            /* Blender's convention (Cycles 3.4, measured against it): a
             * point light of power P watts has the radiant intensity
             * P / (4 pi) W/sr. */
            l->intensity = (float)(d->power / (4.0 * SP__PI_D));
            l->radius = d->radius > 0 ? (float)d->radius : 0.0f;
            if (l->radius > 0) {
                /* Cycles 3.4's invarea of the disc (sp__point_disc_sample) */
                l->inv_disc_area = (float)(1.0 / (SP__PI_D * d->radius * d->radius));
                if (l->intensity > 0)
                    f->point_disc_count++;
            }
            break;
        case SP__DESC_AREA: {
            /* Blender's area light (Cycles 3.4, measured against it): power
             * P over area A, one-sided, gives the radiance P / (4 A). */
            double area = d->size * d->size;
            l->radiance = area > 0 ? (float)(d->power / (4.0 * area)) : 0;
            l->half_size = (float)(0.5 * d->size);
            l->frame = sp__frame_from_normal(l->direction);
            if (l->radiance > 0)
                f->area_count++;
            break;
        }
        }
    }
}

/* --- point lights with a radius ------------------------------------------------
 *
 * Cycles 3.4 (kernel/light/light.h, before the 3.5 light tree) makes a point
 * light of radius r > 0 a disc of radius r centred on the light and facing
 * the point it is seen from: its normal is the unit vector from the centre
 * to that point, whichever side of the sphere the point is on (no case for
 * points within r of the centre).  The light's power P is spread uniformly
 * over the disc: the radiance intensity / (pi r^2) (its eval_fac
 * (1/4pi) invarea times the power, invarea = 1/(pi r^2)), the same for every
 * direction that meets the disc.  Light sampling takes a uniform point of
 * the disc; its solid-angle density is invarea t^2 / cos, t the distance
 * to the point and cos the cosine between the disc's normal and the
 * direction back from the point (lamp_light_pdf), which for a disc facing
 * the shading point p is |p - centre| / t, so the density is
 * t^3 / (pi r^2 |p - centre|).  A point at the centre sees no disc. */

int sp__point_disc_sample(const sp__rlight *l, sp__v3 p, float u1, float u2, sp__v3 *dir,
                          float *dist, float *pdf)
{
    sp__v3 c = sp__v3_sub(p, l->position);
    float d2 = sp__v3_dot(c, c);
    if (!(d2 > 0) || !(l->radius > 0))
        return 0;
    float d = sqrtf(d2);
    sp__frame fr = sp__frame_from_normal(sp__v3_scale(c, 1.0f / d));
    /* a uniform point of the disc: polar mapping of (u1, u2), as the sun's */
    float s = l->radius * sqrtf(u1);
    float phi = 2.0f * SP__PI * u2;
    sp__v3 q = sp__v3_add(l->position,
                          sp__v3_add(sp__v3_scale(fr.t, s * cosf(phi)),
                                     sp__v3_scale(fr.b, s * sinf(phi))));
    sp__v3 v = sp__v3_sub(q, p);
    float t2 = sp__v3_dot(v, v);
    if (!(t2 > 0))
        return 0;
    float t = sqrtf(t2);
    *dir = sp__v3_scale(v, 1.0f / t);
    *dist = t;
    /* cos = d / t: the disc is perpendicular to p - centre */
    *pdf = l->inv_disc_area * t2 * t / d;
    return isfinite(*pdf) && *pdf > 0;
}

float sp__point_disc_pdf(const sp__rlight *l, sp__v3 p, sp__v3 dir, float t)
{
    sp__v3 c = sp__v3_sub(p, l->position);
    float d2 = sp__v3_dot(c, c);
    if (!(d2 > 0) || !(t > 0))
        return 0;
    /* the cosine at the disc, between its normal (c / |c|) and -dir */
    float cl = -sp__v3_dot(c, dir) / sqrtf(d2);
    if (!(cl > 0))
        return 0;
    return l->inv_disc_area * t * t / cl;
}

int sp__point_disc_hit(const sp__rlight *l, sp__v3 org, sp__v3 dir, float tmax, float *t)
{
    sp__v3 c = sp__v3_sub(org, l->position);
    float d2 = sp__v3_dot(c, c);
    if (!(d2 > 0) || !(l->radius > 0))
        return 0;
    float d = sqrtf(d2);
    /* the disc faces org: its plane holds the centre, normal c / d */
    float ca = -sp__v3_dot(c, dir) / d;
    if (!(ca > 0))
        return 0;
    float th = d / ca;
    if (!(th > 0) || !(th < tmax))
        return 0;
    sp__v3 q = sp__v3_add(c, sp__v3_scale(dir, th)); /* from the centre */
    if (!(sp__v3_dot(q, q) < l->radius * l->radius))
        return 0;
    *t = th;
    return 1;
}

/* The emission of a slot before its texture: what its triangles weigh. */
static float slot_emission_weight(const sp__rslot *s)
{
    if (s->prog) { /* a graph: its constant emission; 1 at least when it varies */
        if (!s->prog->has_emission)
            return 0;
        sp__v3 g = sp__v3_make(s->prog->emission_rgb[0], s->prog->emission_rgb[1],
                               s->prog->emission_rgb[2]);
        float l = sp__luminance(g);
        if (!(l > 0))
            l = sp__v3_max_component(g);
        if (!isfinite(l) || !(l > 0))
            l = 0;
        return s->prog->emission_varies ? sp__fmaxf(l, 1.0f) : l;
    }
    const sp_material_params *p = &s->params;
    sp__v3 e = sp__v3_scale(
        sp__v3_make(p->emission_color[0], p->emission_color[1], p->emission_color[2]),
        p->emission_strength);
    if (!(sp__v3_max_component(e) > 0) || !isfinite(e.x) || !isfinite(e.y) || !isfinite(e.z))
        return 0;
    float l = sp__luminance(e);
    return l > 0 ? l : sp__v3_max_component(e);
}

/* The emitter entries (render_internal.h): every triangle of each object
 * with an emitting slot.  Nothing emits (emit_count 0) when no slot emits,
 * when the weights add up to 0 or when there would be more entries than a
 * distribution holds: emitters are then only found by BSDF rays. */
sp_status sp__frame_build_emitters(sp_frame *f)
{
    f->emit_count = 0;
    size_t n = 0;
    f->emit_base = malloc((f->object_count + 1) * sizeof *f->emit_base);
    if (!f->emit_base)
        return SP_ERROR_OUT_OF_MEMORY;
    f->emit_base[f->object_count] = SIZE_MAX; /* the ground emits nothing */
    for (size_t i = 0; i < f->object_count; i++) {
        const sp__robject *o = &f->objects[i];
        int emits = 0;
        for (size_t k = 0; k < o->slot_count; k++)
            emits |= slot_emission_weight(&o->slots[k]) > 0;
        f->emit_base[i] = emits ? n : SIZE_MAX;
        if (emits)
            n += o->model->mesh.triangle_count;
    }
    if (n == 0 || n > ((size_t)1 << 28))
        return SP_OK;
    float *weight = malloc(n * sizeof *weight);
    f->emit_object = malloc(n * sizeof *f->emit_object);
    f->emit_area = malloc(n * sizeof *f->emit_area);
    if (!weight || !f->emit_object || !f->emit_area) {
        free(weight);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t i = 0; i < f->object_count; i++) {
        if (f->emit_base[i] == SIZE_MAX)
            continue;
        const sp__robject *o = &f->objects[i];
        const sp__mesh *m = &o->model->mesh;
        for (uint32_t t = 0; t < m->triangle_count; t++) {
            size_t e = f->emit_base[i] + t;
            sp__v3 p[3];
            for (int c = 0; c < 3; c++) {
                const float *q = m->positions + 3 * (size_t)m->indices[3 * (size_t)t + (size_t)c];
                p[c] = sp__xform_point(&o->to_world, sp__v3_make(q[0], q[1], q[2]));
            }
            float area = 0.5f * sp__v3_length(sp__v3_cross(sp__v3_sub(p[1], p[0]),
                                                           sp__v3_sub(p[2], p[0])));
            uint32_t k = m->slots[t];
            const sp__rslot *slot = k < o->slot_count ? &o->slots[k] : &o->slots[0];
            f->emit_object[e] = (uint32_t)i;
            f->emit_area[e] = area;
            weight[e] = isfinite(area) && area > 0 ? area * slot_emission_weight(slot) : 0;
        }
    }
    sp_status st = sp__distribution1d_init(&f->emit_dist, weight, (int)n);
    free(weight);
    if (st != SP_OK)
        return st;
    if (f->emit_dist.sum > 0)
        f->emit_count = n;
    return SP_OK;
}

/* Cycles 3.4's light selection (scene/light.cpp, before the 3.5 light tree):
 * one light per bounce from a distribution over the enabled lamps and the
 * emitting triangles.  A lamp counts when it contributes (a sun, point or
 * area light of strength > 0; the world's background light when it is
 * importance sampled, here an environment map of intensity > 0); each of
 * the n is picked with probability 1/n.  A triangle of an emitting shader
 * is picked by its area, each point of the triangles with density
 * 1/(their total area).  When both groups exist each is halved.  The MIS
 * weights use these picks times the direction densities (docs/renderer.md),
 * while this renderer samples every lamp each bounce. */
void sp__frame_light_picks(sp_frame *f)
{
    size_t lamps = f->env && f->env_intensity > 0 ? 1 : 0;
    for (size_t i = 0; i < f->light_count; i++) {
        const sp__rlight *l = &f->lights[i];
        lamps += l->type == SP__DESC_SUN     ? l->strength > 0
                 : l->type == SP__DESC_POINT ? l->intensity > 0
                                             : l->radiance > 0;
    }
    double area = 0;
    for (size_t e = 0; e < f->emit_count; e++)
        if (sp__distribution1d_bin_probability(&f->emit_dist, (int)e) > 0)
            area += f->emit_area[e];
    double group = lamps && area > 0 ? 0.5 : 1.0;
    f->pick_lamp = lamps ? (float)(group / (double)lamps) : 0.0f;
    f->pick_emitter_area = area > 0 ? (float)(group / area) : 0.0f;
}

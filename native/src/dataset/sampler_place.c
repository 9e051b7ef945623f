/*
 * sampler_place.c - counts, placement and framing of a resolved scene
 * (sampler_place.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/framing.h"
#include "dataset/model_bounds.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_physics.h"
#include "dataset/sampler_geometry.h"
#include "dataset/sampler_place.h"

static int scenario_places(const sp_scenario *sc)
{
    if (sc->cam_aim != SP__AIM_NONE || sc->has_framing)
        return 1;
    for (size_t i = 0; i < sc->object_count; i++)
        if (sc->objects[i].place)
            return 1;
    return 0;
}

void sp__place_bind_free(sp__place_bind *b)
{
    if (!b)
        return;
    free(b->bounds);
    free(b->bounds_ok);
    free(b->surfaces);
    free(b->surface_first);
    sp__place_bind_free_meshes(b);
    sp__bg_geom_free(b->bg, b->bg_count);
    free(b);
}

int sp__sampler_bind_place(sp_sampler *s, sp_diagnostics *diag, const char *path)
{
    const sp_scenario *sc = s->scenario;
    size_t nm = sp_database_model_count(s->db);
    sp__place_bind *b = calloc(1, sizeof *b);
    if (!b)
        return -1;
    s->place_bind = b;
    b->active = scenario_places(sc);
    if (!b->active)
        return 0;
    size_t nsurf = 0;
    for (size_t m = 0; m < nm; m++)
        nsurf += sp_database_model(s->db, m)->support_count;
    b->bounds = calloc(6 * (nm ? nm : 1), sizeof *b->bounds);
    b->bounds_ok = calloc(nm ? nm : 1, 1);
    b->surfaces = calloc(nsurf ? nsurf : 1, sizeof *b->surfaces);
    b->surface_first = calloc(nm + 1, sizeof *b->surface_first);
    if (!b->bounds || !b->bounds_ok || !b->surfaces || !b->surface_first)
        return -1;
    size_t k = 0;
    for (size_t m = 0; m < nm; m++) {
        const sp_model_info *mi = sp_database_model(s->db, m);
        b->surface_first[m] = k;
        for (size_t j = 0; j < mi->support_count; j++, k++) {
            const sp_support_info *su = &mi->supports[j];
            b->surfaces[k] = (sp__surface){{su->min[0], su->min[1]},
                                           {su->max[0], su->max[1]}, su->z};
        }
    }
    b->surface_first[nm] = k;
    int errors = 0;
    for (size_t oi = 0; oi < sc->object_count; oi++) {
        const sp__object *o = &sc->objects[oi];
        const sp__bound *mb = &s->bound[o->model_param];
        for (size_t c = 0; c < mb->ncand; c++) {
            size_t m = mb->cand[c];
            if (b->bounds_ok[m])
                continue;
            const sp_model_info *mi = sp_database_model(s->db, m);
            const char *why = NULL;
            sp_status st = sp__model_bounds(s->db, mi, &b->bounds[6 * m], &b->bounds[6 * m + 3],
                                            &why);
            if (st == SP_ERROR_OUT_OF_MEMORY)
                return -1;
            if (st != SP_OK) {
                sp__diag_addf(diag, path, o->line,
                              "object '%s': model '%s': %s (%s): placement and framing need "
                              "its bounds", o->name, mi->id, why ? why : "cannot read it",
                              mi->mesh_file ? mi->mesh_file : "");
                errors++;
                continue;
            }
            b->bounds_ok[m] = 1;
        }
        if (o->slot != 0 || !o->place || !o->place->on_support)
            continue;
        const sp__object *t = &sc->objects[o->place->support_first];
        const sp__bound *tb = &s->bound[t->model_param];
        for (size_t c = 0; c < tb->ncand; c++) {
            const sp_model_info *mi = sp_database_model(s->db, tb->cand[c]);
            if (mi->support_count == 0) {
                sp__diag_addf(diag, path, o->place->line,
                              "object '%s': <on object=\"%s\">: unknown support: model '%s' "
                              "(%s:%d) declares no <support> surface",
                              o->name, t->name, mi->id, mi->source_file, mi->source_line);
                errors++;
            }
        }
    }
    /* the background's trajectories, planes and occupancy maps */
    int ge = sp__sampler_bind_geometry(s, b, diag, path);
    if (ge < 0)
        return -1;
    errors += ge;
    int pe = errors ? 0 : sp__sampler_bind_physics(s, diag, path);
    return pe < 0 ? -1 : errors + pe;
}

void sp__scene_place_free(sp__scene_place *p)
{
    if (!p)
        return;
    free(p->present);
    free(p->items);
    free(p->attempt);
    free(p);
}

static double value_of(const sp_scene *scene, int param, double def)
{
    return param >= 0 ? scene->values[param].value : def;
}

/* The world bounds of box b. */
static void box_aabb(const sp__box *b, double lo[3], double hi[3])
{
    for (int i = 0; i < 3; i++) {
        double r = 0;
        for (int j = 0; j < 3; j++)
            r += fabs(b->axis[j][i]) * b->e[j];
        lo[i] = b->c[i] - r;
        hi[i] = b->c[i] + r;
    }
}

/* The camera's intrinsics as the scene writes them. */
static void frame_camera(const sp_scene *scene, sp__frame_camera *fc)
{
    const sp_scenario *sc = scene->sampler->scenario;
    memcpy(fc->m, scene->cam_matrix, sizeof fc->m);
    fc->width = sc->width;
    fc->height = sc->height;
    if (sc->has_intrinsics) {
        fc->fx = sc->fx;
        fc->fy = sc->fy;
        fc->cx = sc->cx;
        fc->cy = sc->cy;
        fc->skew = sc->skew;
    } else {
        double f = 0.5 * sc->width / tan(0.5 * scene->cam[SP__CAM_FOV] * (SP__PI_D / 180.0));
        fc->fx = fc->fy = f;
        fc->cx = 0.5 * sc->width;
        fc->cy = 0.5 * sc->height;
        fc->skew = 0;
    }
}

/* Set the camera from try `a` of its parameters (0: the sample's own
 * coordinates, else the rejection sequence with slot 0), then aim it. */
static void camera_try(sp_scene *scene, unsigned a, const double aim[3])
{
    const sp_sampler *s = scene->sampler;
    const sp_scenario *sc = s->scenario;
    for (int f = 0; f < SP__CAM_FIELDS; f++) {
        int q = sc->camera_field[f];
        if (q < 0)
            continue;
        double u = a == 0 ? scene->u[sc->params[q].coord]
                          : sp__rejection_u(s->split->seed, scene->point, 0, a, (uint32_t)f);
        scene->values[q].u = u;
        scene->values[q].value = sp__dist_map(s->bound[q].dist, u);
        scene->cam[f] = scene->values[q].value;
        scene->place->attempt[q] = a;
    }
    if (aim) {
        scene->cam[SP__CAM_TX] = aim[0] + value_of(scene, sc->camera_field[SP__CAM_TX], 0);
        scene->cam[SP__CAM_TY] = aim[1] + value_of(scene, sc->camera_field[SP__CAM_TY], 0);
        scene->cam[SP__CAM_TZ] = aim[2] + value_of(scene, sc->camera_field[SP__CAM_TZ], 0);
    }
    sp__scene_build_camera(scene);
}

static sp_status frame(sp_scene *scene, sp__box *boxes, size_t *index, size_t nb)
{
    const sp_scenario *sc = scene->sampler->scenario;
    sp__scene_place *pl = scene->place;
    pl->framing = 1;
    /* the aim point */
    double aim[3] = {0, 0, 0}, lo[3] = {INFINITY, INFINITY, INFINITY},
           hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    int have = 0, use_aim = sc->cam_aim != SP__AIM_NONE;
    if (sc->cam_aim == SP__AIM_INSTANCE) {
        const sp__object *g = &sc->objects[sc->aim_first];
        size_t live = 0;
        for (uint32_t k = 0; k < g->max; k++)
            live += pl->present[sc->aim_first + k];
        if (live) {
            double u = scene->values[sc->aim_param].u;
            size_t pick = (size_t)(u * (double)live);
            if (pick >= live)
                pick = live - 1;
            for (uint32_t k = 0, w = 0; k < g->max; k++)
                if (pl->present[sc->aim_first + k] && w++ == pick)
                    pl->aim = (long)(sc->aim_first + k);
        }
    }
    for (size_t j = 0; j < nb; j++) {
        const sp__object *o = &sc->objects[index[j]];
        if (pl->aim >= 0 ? (long)index[j] != pl->aim : !o->annotated)
            continue;
        double a[3], b[3];
        box_aabb(&boxes[j], a, b);
        for (int i = 0; i < 3; i++) {
            lo[i] = fmin(lo[i], a[i]);
            hi[i] = fmax(hi[i], b[i]);
        }
        have = 1;
    }
    if (have)
        for (int i = 0; i < 3; i++)
            aim[i] = 0.5 * (lo[i] + hi[i]);
    unsigned tries = sc->has_framing ? sc->framing_attempts : 1;
    double *vis = malloc(2 * (nb ? nb : 1) * sizeof *vis);
    if (!vis)
        return SP_ERROR_OUT_OF_MEMORY;
    double *ins = vis + nb;
    double best = -INFINITY, best_vis = 0, best_in = 0;
    unsigned best_a = 0;
    for (unsigned a = 0; a < tries; a++) {
        camera_try(scene, a, use_aim ? aim : NULL);
        pl->frame_attempts = a + 1;
        if (!sc->has_framing) {
            best_a = a;
            best = 0;
            break;
        }
        sp__frame_camera fc;
        frame_camera(scene, &fc);
        sp__frame_visibility(&fc, boxes, nb, vis, ins);
        double score = INFINITY, mv = 1, mi = 1;
        for (size_t j = 0; j < nb; j++) {
            if (!sc->objects[index[j]].annotated)
                continue;
            double sj = vis[j] - sc->framing_visible;
            if (sc->framing_inside && ins[j] - 1 < sj)
                sj = ins[j] - 1;
            score = fmin(score, sj);
            mv = fmin(mv, vis[j]);
            mi = fmin(mi, ins[j]);
        }
        if (score > best) {
            best = score;
            best_a = a;
            best_vis = mv;
            best_in = mi;
        }
        if (score >= 0)
            break;
    }
    free(vis);
    pl->frame_chosen = best_a;
    pl->frame_ok = best >= 0;
    pl->frame_visible = best_vis;
    pl->frame_inside = best_in;
    if (best_a + 1 != pl->frame_attempts)
        camera_try(scene, best_a, use_aim ? aim : NULL);
    return SP_OK;
}

sp_status sp__scene_resolve_place(sp_scene *scene)
{
    const sp_sampler *s = scene->sampler;
    const sp_scenario *sc = s->scenario;
    const sp__place_bind *pb = s->place_bind;
    size_t n = sc->object_count;
    sp__scene_place *pl = calloc(1, sizeof *pl);
    if (!pl)
        return SP_ERROR_OUT_OF_MEMORY;
    scene->place = pl;
    pl->aim = -1;
    pl->present = calloc(n ? n : 1, 1);
    pl->items = calloc(n ? n : 1, sizeof *pl->items);
    pl->attempt = calloc(sc->param_count ? sc->param_count : 1, sizeof *pl->attempt);
    size_t *supports = calloc(n ? n : 1, sizeof *supports);
    sp__geom_ctx *geom = calloc(n ? n : 1, sizeof *geom);
    if (!pl->present || !pl->items || !pl->attempt || !supports || !geom) {
        free(supports);
        free(geom);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    for (size_t oi = 0; oi < n; oi++)
        pl->items[oi].on = -1;
    /* counts: slot k of an object is present when k < its count */
    for (size_t oi = 0; oi < n; oi++) {
        const sp__object *o = &sc->objects[oi];
        const sp__object *g = &sc->objects[o->first];
        double c = g->count_param >= 0 ? floor(scene->values[g->count_param].value + 0.5)
                                       : (double)g->fixed_count;
        pl->present[oi] = (double)o->slot < c;
        if (o->slot == 0 && g->count_param >= 0)
            scene->values[g->count_param].value = c; /* the count, as an integer */
    }
    if (!pb || !pb->active) {
        free(supports);
        free(geom);
        return SP_OK;
    }
    for (size_t oi = 0; oi < n; oi++) {
        const sp__object *o = &sc->objects[oi];
        const sp__object_res *r = &scene->objects[oi];
        sp__place_item *it = &pl->items[oi];
        it->present = pl->present[oi];
        it->slot = (uint32_t)oi + 1;
        memcpy(it->lo, &pb->bounds[6 * r->model], sizeof it->lo);
        memcpy(it->hi, &pb->bounds[6 * r->model + 3], sizeof it->hi);
        memcpy(it->matrix, r->matrix, sizeof it->matrix);
        it->surfaces = &pb->surfaces[pb->surface_first[r->model]];
        it->surface_count = pb->surface_first[r->model + 1] - pb->surface_first[r->model];
        it->mesh = pb->meshes ? pb->meshes[r->model] : NULL;
        if (!o->place) {
            it->mode = SP__PLACE_FIXED;
            continue;
        }
        const sp__place_decl *d = o->place;
        it->mode = d->on_support ? SP__PLACE_SUPPORT : SP__PLACE_REGION;
        it->region = d->on_support ? NULL : &d->region;
        if (d->on_support) {
            const sp__object *t = &sc->objects[d->support_first];
            for (uint32_t k = 0; k < t->max; k++)
                supports[d->support_first + k] = d->support_first + k;
            it->supports = &supports[d->support_first];
            it->support_count = t->max;
        }
        it->yaw = r->field[SP__OBJ_YAW];
        it->pitch = r->field[SP__OBJ_PITCH];
        it->roll = r->field[SP__OBJ_ROLL];
        it->scale = r->field[SP__OBJ_SCALE];
        it->z = r->field[SP__OBJ_Z];
        it->rest = d->rest;
        it->along = d->along && d->region.kind == SP__REGION_POLYLINE && !d->on_support;
        it->spacing = d->spacing;
        it->collide_mesh = d->collide_mesh;
        it->max_attempts = d->attempts;
        it->s = scene->values[o->place_param[0]].u;
        it->t = scene->values[o->place_param[1]].u;
        it->r = o->place_param[2] >= 0 ? scene->values[o->place_param[2]].u : 0;
        if (scene->has_bg)
            sp__geom_setup(&geom[oi], sp_database_background(s->db, scene->bg),
                           &pb->bg[scene->bg], d, it);
        if (it->present)
            pl->requested++;
    }
    size_t total;
    sp_status st = sp__place_all(pl->items, n, s->split->seed, scene->point, &total);
    free(supports);
    free(geom);
    for (size_t oi = 0; oi < n; oi++) {
        /* the callbacks' context is gone */
        pl->items[oi].where_ctx = pl->items[oi].accept_ctx = NULL;
        pl->items[oi].where = NULL;
        pl->items[oi].accept = NULL;
    }
    if (st != SP_OK)
        return st;
    sp__box *boxes = malloc((n ? n : 1) * sizeof *boxes);
    size_t *index = malloc((n ? n : 1) * sizeof *index);
    if (!boxes || !index) {
        free(boxes);
        free(index);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    size_t nb = 0;
    for (size_t oi = 0; oi < n; oi++) {
        const sp__object *o = &sc->objects[oi];
        sp__object_res *r = &scene->objects[oi];
        sp__place_item *it = &pl->items[oi];
        if (o->place) {
            pl->placed += (size_t)it->placed;
            pl->present[oi] = (unsigned char)it->placed;
            if (it->present) {
                /* the coordinates of the try that was kept (or the last) */
                for (int k = 0; k < 3; k++) {
                    int q = o->place_param[k];
                    if (q < 0)
                        continue;
                    unsigned a = it->attempts ? it->attempts - 1 : 0;
                    double u = a == 0 ? scene->u[sc->params[q].coord]
                                      : sp__rejection_u(s->split->seed, scene->point, it->slot,
                                                        a, (uint32_t)k);
                    scene->values[q].u = u;
                    scene->values[q].value = u;
                    pl->attempt[q] = a;
                }
            }
            if (it->placed) {
                memcpy(r->matrix, it->matrix, sizeof r->matrix);
                r->field[SP__OBJ_X] = it->matrix[3];
                r->field[SP__OBJ_Y] = it->matrix[7];
                r->field[SP__OBJ_Z] = it->matrix[11];
            }
        }
        if (pl->present[oi]) {
            sp__box_from_bounds(it->lo, it->hi, r->matrix, &boxes[nb]);
            index[nb++] = oi;
        }
    }
    st = sp__scene_settle(scene);
    if (st == SP_OK && pl->settled)
        for (size_t j = 0; j < nb; j++)
            sp__box_from_bounds(pl->items[index[j]].lo, pl->items[index[j]].hi,
                                scene->objects[index[j]].matrix, &boxes[j]);
    if (st == SP_OK && (sc->cam_aim != SP__AIM_NONE || sc->has_framing))
        st = frame(scene, boxes, index, nb);
    free(boxes);
    free(index);
    return st;
}

/*
 * sampler_physics.c - collision meshes at binding and settling at
 * resolving (sampler_physics.h).
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/collide_mesh.h"
#include "dataset/sampler_internal.h"
#include "dataset/sampler_physics.h"
#include "dataset/sampler_place.h"
#include "dataset/settle.h"

static int needs_meshes(const sp_scenario *sc)
{
    for (size_t i = 0; i < sc->object_count; i++)
        if (sc->objects[i].place && (sc->objects[i].place->collide_mesh ||
                                     sc->objects[i].place->settle))
            return 1;
    return 0;
}

void sp__place_bind_free_meshes(sp__place_bind *b)
{
    if (!b || !b->meshes)
        return;
    for (size_t m = 0; m < b->model_count; m++)
        sp__cmesh_free(b->meshes[m]);
    free(b->meshes);
    b->meshes = NULL;
}

int sp__sampler_bind_physics(sp_sampler *s, sp_diagnostics *diag, const char *path)
{
    const sp_scenario *sc = s->scenario;
    sp__place_bind *b = s->place_bind;
    if (!b || !b->active || !needs_meshes(sc))
        return 0;
    size_t nm = sp_database_model_count(s->db);
    unsigned char *tried = calloc(nm ? nm : 1, 1);
    b->meshes = calloc(nm ? nm : 1, sizeof *b->meshes);
    b->model_count = nm;
    if (!tried || !b->meshes) {
        free(tried);
        return -1;
    }
    int errors = 0;
    for (size_t oi = 0; oi < sc->object_count; oi++) {
        const sp__object *o = &sc->objects[oi];
        const sp__bound *mb = &s->bound[o->model_param];
        for (size_t c = 0; c < mb->ncand; c++) {
            size_t m = mb->cand[c];
            if (tried[m])
                continue;
            tried[m] = 1;
            const sp_model_info *mi = sp_database_model(s->db, m);
            const char *why = NULL;
            sp_status st = sp__cmesh_load(s->db, mi, &b->meshes[m], &why);
            if (st == SP_ERROR_OUT_OF_MEMORY) {
                free(tried);
                return -1;
            }
            if (st != SP_OK) {
                sp__diag_addf(diag, path, o->line,
                              "object '%s': model '%s': %s (%s): mesh collisions and settling "
                              "need its triangles", o->name, mi->id,
                              why ? why : "cannot read it", mi->mesh_file ? mi->mesh_file : "");
                errors++;
            }
        }
    }
    free(tried);
    return errors;
}

sp_status sp__scene_settle(sp_scene *scene)
{
    const sp_sampler *s = scene->sampler;
    const sp_scenario *sc = s->scenario;
    const sp__place_bind *pb = s->place_bind;
    sp__scene_place *pl = scene->place;
    size_t n = sc->object_count;
    double time = 0;
    for (size_t oi = 0; oi < n; oi++) {
        const sp__place_decl *d = sc->objects[oi].place;
        if (d && d->settle && pl->present[oi] && pl->items[oi].placed)
            time = fmax(time, d->settle_time);
    }
    if (!(time > 0) || !pb->meshes)
        return SP_OK;
    sp__settle_body *bodies = calloc(n, sizeof *bodies);
    size_t *index = calloc(n, sizeof *index);
    if (!bodies || !index) {
        free(bodies);
        free(index);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    /* every present object, in scenario order: the world is built in a
     * fixed order */
    size_t nb = 0;
    for (size_t oi = 0; oi < n; oi++) {
        if (!pl->present[oi])
            continue;
        const sp__object *o = &sc->objects[oi];
        const sp__object_res *r = &scene->objects[oi];
        const sp_model_info *mi = sp_database_model(s->db, r->model);
        sp__settle_body *b = &bodies[nb];
        b->mesh = pb->meshes[r->model];
        if (mi->geometry == SP_GEOMETRY_PRIMITIVE) {
            b->mesh = NULL; /* ODE's own box, sphere, cylinder */
            b->primitive = mi->primitive;
            b->size = (double)mi->primitive_size;
        } else {
            b->primitive = SP_PRIMITIVE_CUBE;
        }
        memcpy(b->lo, &pb->bounds[6 * r->model], sizeof b->lo);
        memcpy(b->hi, &pb->bounds[6 * r->model + 3], sizeof b->hi);
        memcpy(b->matrix, r->matrix, sizeof b->matrix);
        b->dynamic = o->place && o->place->settle && pl->items[oi].placed &&
                     !(mi->geometry == SP_GEOMETRY_PRIMITIVE &&
                       mi->primitive == SP_PRIMITIVE_PLANE);
        pl->settle_bodies += (size_t)b->dynamic;
        pl->settle_colliders += (size_t)!b->dynamic;
        index[nb++] = oi;
    }
    sp__settle_params prm = SP__SETTLE_PARAMS_DEFAULT;
    prm.time = time;
    sp__settle_result res;
    sp_status st = sp__settle_run(bodies, nb, &prm, &res);
    if (st == SP_OK) {
        pl->settled = 1;
        pl->settle_steps = res.steps;
        pl->settle_step = prm.step;
        pl->settle_iterations = prm.iterations;
        pl->settle_resting = res.resting;
        pl->settle_speed = res.speed;
        for (size_t k = 0; k < nb; k++) {
            if (!bodies[k].dynamic)
                continue;
            size_t oi = index[k];
            sp__object_res *r = &scene->objects[oi];
            memcpy(r->matrix, bodies[k].matrix, sizeof r->matrix);
            memcpy(pl->items[oi].matrix, bodies[k].matrix, sizeof r->matrix);
            r->field[SP__OBJ_X] = r->matrix[3];
            r->field[SP__OBJ_Y] = r->matrix[7];
            r->field[SP__OBJ_Z] = r->matrix[11];
        }
    }
    free(bodies);
    free(index);
    return st;
}

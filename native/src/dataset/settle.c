/*
 * settle.c - settling with the Open Dynamics Engine (settle.h).  The only
 * file that includes ODE; without it (SP_HAVE_ODE undefined) settling is
 * reported as unavailable.
 */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/settle.h"

#ifdef SP_HAVE_ODE

#include <ode/ode.h>
#include <pthread.h>

#ifndef dDOUBLE
#error "synthpipe settles with ODE built in double precision (Debian's libode-dev is)"
#endif

/* ODE's global state (collider caches, the solver's random constraint
 * order) is shared by every thread: one simulation at a time. */
static pthread_mutex_t g_ode_lock = PTHREAD_MUTEX_INITIALIZER;

int sp__settle_available(void) { return 1; }

static void quiet(int errnum, const char *msg, va_list ap)
{
    (void)errnum;
    (void)msg;
    (void)ap;
}

typedef struct world {
    dWorldID world;
    dSpaceID space;
    dJointGroupID contacts;
} world;

enum { MAX_CONTACTS = 16 };

static void near_cb(void *data, dGeomID a, dGeomID b)
{
    world *w = data;
    dBodyID ba = dGeomGetBody(a), bb = dGeomGetBody(b);
    if (!ba && !bb)
        return; /* two fixed colliders */
    dContact c[MAX_CONTACTS];
    memset(c, 0, sizeof c);
    int n = dCollide(a, b, MAX_CONTACTS, &c[0].geom, sizeof c[0]);
    for (int i = 0; i < n; i++) {
        c[i].surface.mode = dContactSoftERP | dContactSoftCFM | dContactApprox1;
        c[i].surface.mu = 0.8;
        c[i].surface.soft_erp = 0.2;
        c[i].surface.soft_cfm = 1e-6;
        dJointID j = dJointCreateContact(w->world, w->contacts, &c[i]);
        dJointAttach(j, ba, bb);
    }
}

/* Scale, rotation and centre (the bounds' centre, the centre of mass) of
 * body b's pose. */
static double pose_of(const sp__settle_body *b, dMatrix3 R, double lc[3], double p[3])
{
    const double *m = b->matrix;
    double s = sqrt(m[0] * m[0] + m[4] * m[4] + m[8] * m[8]);
    if (!(s > 0))
        s = 1;
    memset(R, 0, sizeof(dMatrix3));
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            R[4 * i + j] = m[4 * i + j] / s;
    for (int i = 0; i < 3; i++)
        lc[i] = 0.5 * (b->lo[i] + b->hi[i]);
    for (int i = 0; i < 3; i++)
        p[i] = m[4 * i] * lc[0] + m[4 * i + 1] * lc[1] + m[4 * i + 2] * lc[2] + m[4 * i + 3];
    return s;
}

sp_status sp__settle_run(sp__settle_body *bodies, size_t n, const sp__settle_params *p,
                         sp__settle_result *r)
{
    memset(r, 0, sizeof *r);
    dBodyID *body = calloc(n ? n : 1, sizeof *body);
    dTriMeshDataID *tmd = calloc(n ? n : 1, sizeof *tmd);
    double **verts = calloc(n ? n : 1, sizeof *verts);
    double *scale = calloc(n ? n : 1, sizeof *scale);
    double *radius = calloc(n ? n : 1, sizeof *radius);
    if (!body || !tmd || !verts || !scale || !radius) {
        free(body);
        free(tmd);
        free(verts);
        free(scale);
        free(radius);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    sp_status st = SP_OK;
    pthread_mutex_lock(&g_ode_lock);
    if (!dInitODE2(0)) {
        pthread_mutex_unlock(&g_ode_lock);
        free(body);
        free(tmd);
        free(verts);
        free(scale);
        free(radius);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (!dAllocateODEDataForThread(dAllocateMaskAll))
        st = SP_ERROR_OUT_OF_MEMORY;
    dSetMessageHandler(quiet);
    dRandSetSeed(0);
    world w;
    w.world = dWorldCreate();
    w.space = dSimpleSpaceCreate(0);
    w.contacts = dJointGroupCreate(0);
    dWorldSetGravity(w.world, 0, 0, -9.81);
    dWorldSetERP(w.world, 0.2);
    dWorldSetCFM(w.world, 1e-6);
    dWorldSetQuickStepNumIterations(w.world, (int)p->iterations);
    dWorldSetContactSurfaceLayer(w.world, 0.0005);
    dWorldSetContactMaxCorrectingVel(w.world, 0.05);
    dWorldSetDamping(w.world, 0.01, 0.05);
    dWorldSetAutoDisableFlag(w.world, 0);
    dCreatePlane(w.space, 0, 0, 1, 0);
    if (!w.world || !w.space || !w.contacts)
        st = SP_ERROR_OUT_OF_MEMORY;
    for (size_t k = 0; k < n && st == SP_OK; k++) {
        sp__settle_body *b = &bodies[k];
        dMatrix3 R;
        double lc[3], c[3];
        double s = pose_of(b, R, lc, c);
        scale[k] = s;
        dGeomID g = NULL;
        double side[3];
        for (int i = 0; i < 3; i++)
            side[i] = fmax(s * (b->hi[i] - b->lo[i]), 1e-3);
        radius[k] = 0.5 * sqrt(side[0] * side[0] + side[1] * side[1] + side[2] * side[2]);
        if (b->mesh) {
            const sp__cmesh *m = b->mesh;
            verts[k] = malloc(3 * m->nv * sizeof **verts);
            if (!verts[k]) {
                st = SP_ERROR_OUT_OF_MEMORY;
                break;
            }
            for (size_t v = 0; v < m->nv; v++)
                for (int i = 0; i < 3; i++)
                    verts[k][3 * v + i] = s * (m->v[3 * v + i] - lc[i]);
            tmd[k] = dGeomTriMeshDataCreate();
            dGeomTriMeshDataBuildDouble(tmd[k], verts[k], 3 * sizeof(double), (int)m->nv,
                                        m->tri, (int)(3 * m->nt), 3 * sizeof(dTriIndex));
            g = dCreateTriMesh(w.space, tmd[k], NULL, NULL, NULL);
        } else if (b->primitive == SP_PRIMITIVE_SPHERE) {
            g = dCreateSphere(w.space, 0.5 * s * b->size);
        } else if (b->primitive == SP_PRIMITIVE_CYLINDER) {
            g = dCreateCylinder(w.space, 0.5 * s * b->size, s * b->size);
        } else {
            g = dCreateBox(w.space, side[0], side[1], side[2]);
        }
        if (b->dynamic) {
            body[k] = dBodyCreate(w.world);
            dMass mass;
            dMassSetBoxTotal(&mass, 500.0 * side[0] * side[1] * side[2], side[0], side[1],
                             side[2]);
            dBodySetMass(body[k], &mass);
            dBodySetPosition(body[k], c[0], c[1], c[2]);
            dBodySetRotation(body[k], R);
            dGeomSetBody(g, body[k]);
        } else {
            dGeomSetPosition(g, c[0], c[1], c[2]);
            dGeomSetRotation(g, R);
        }
    }
    unsigned steps = p->step > 0 ? (unsigned)ceil(p->time / p->step - 1e-9) : 0;
    unsigned rest_steps = (unsigned)ceil(p->rest_time / p->step - 1e-9), calm = 0;
    double speed = 0;
    for (unsigned i = 0; i < steps && st == SP_OK; i++) {
        dSpaceCollide(w.space, &w, near_cb);
        dWorldQuickStep(w.world, p->step);
        dJointGroupEmpty(w.contacts);
        r->steps = i + 1;
        speed = 0;
        for (size_t k = 0; k < n; k++) {
            if (!body[k])
                continue;
            const dReal *v = dBodyGetLinearVel(body[k]), *a = dBodyGetAngularVel(body[k]);
            double sv = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) +
                        sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]) * radius[k];
            speed = fmax(speed, sv);
        }
        calm = speed < p->rest_speed ? calm + 1 : 0;
        if (calm >= rest_steps && rest_steps > 0)
            break;
    }
    r->resting = speed < p->rest_speed;
    r->speed = speed;
    for (size_t k = 0; k < n && st == SP_OK; k++) {
        if (!body[k])
            continue;
        sp__settle_body *b = &bodies[k];
        const dReal *R = dBodyGetRotation(body[k]), *c = dBodyGetPosition(body[k]);
        double s = scale[k], lc[3];
        for (int i = 0; i < 3; i++)
            lc[i] = 0.5 * (b->lo[i] + b->hi[i]);
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++)
                b->matrix[4 * i + j] = s * R[4 * i + j];
            b->matrix[4 * i + 3] = c[i] - s * (R[4 * i] * lc[0] + R[4 * i + 1] * lc[1] +
                                               R[4 * i + 2] * lc[2]);
        }
        b->matrix[12] = b->matrix[13] = b->matrix[14] = 0;
        b->matrix[15] = 1;
    }
    dJointGroupDestroy(w.contacts);
    dSpaceDestroy(w.space); /* destroys its geoms */
    dWorldDestroy(w.world); /* and the bodies */
    for (size_t k = 0; k < n; k++)
        if (tmd[k])
            dGeomTriMeshDataDestroy(tmd[k]);
    dCleanupODEAllDataForThread();
    dCloseODE();
    pthread_mutex_unlock(&g_ode_lock);
    for (size_t k = 0; k < n; k++)
        free(verts[k]);
    free(body);
    free(tmd);
    free(verts);
    free(scale);
    free(radius);
    return st;
}

#else /* !SP_HAVE_ODE */

int sp__settle_available(void) { return 0; }

sp_status sp__settle_run(sp__settle_body *bodies, size_t n, const sp__settle_params *p,
                         sp__settle_result *r)
{
    (void)bodies;
    (void)n;
    (void)p;
    memset(r, 0, sizeof *r);
    return SP_ERROR_INVALID_INPUT;
}

#endif

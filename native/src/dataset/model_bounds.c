/*
 * model_bounds.c - model bounds from primitives and .spm files
 * (model_bounds.h).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/model_bounds.h"

static uint32_t le32(const unsigned char *b)
{
    return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 | (uint32_t)b[3] << 24;
}

static float lef(const unsigned char *b)
{
    uint32_t u = le32(b);
    float f;
    memcpy(&f, &u, sizeof f);
    return f;
}

sp_status sp__model_bounds(const sp_database *db, const sp_model_info *m, double lo[3],
                           double hi[3], const char **why)
{
    *why = NULL;
    if (m->geometry == SP_GEOMETRY_PRIMITIVE) {
        double h = 0.5 * (double)m->primitive_size;
        for (int i = 0; i < 3; i++) {
            lo[i] = -h;
            hi[i] = h;
        }
        if (m->primitive == SP_PRIMITIVE_PLANE)
            lo[2] = hi[2] = 0;
        return SP_OK;
    }
    if (!m->mesh_file) {
        *why = "the model has no mesh file";
        return SP_ERROR_INVALID_INPUT;
    }
    char *path = sp__asprintf("%s/%s", sp_database_dir(db), m->mesh_file);
    if (!path)
        return SP_ERROR_OUT_OF_MEMORY;
    FILE *f = fopen(path, "rb");
    free(path);
    if (!f) {
        *why = "cannot open the mesh file";
        return SP_ERROR_IO;
    }
    unsigned char head[28];
    sp_status st = SP_OK;
    if (fread(head, 1, sizeof head, f) != sizeof head || memcmp(head, "SPMESH1", 8) != 0 ||
        le32(head + 8) != 1) {
        *why = "not a .spm mesh file (version 1)";
        st = SP_ERROR_INVALID_INPUT;
    }
    uint32_t nv = st == SP_OK ? le32(head + 16) : 0;
    if (st == SP_OK && nv == 0) {
        *why = "the mesh has no vertices";
        st = SP_ERROR_INVALID_INPUT;
    }
    for (int i = 0; i < 3; i++) {
        lo[i] = INFINITY;
        hi[i] = -INFINITY;
    }
    unsigned char buf[12 * 1024];
    uint32_t left = nv;
    while (st == SP_OK && left > 0) {
        uint32_t chunk = left < 1024 ? left : 1024;
        if (fread(buf, 12, chunk, f) != chunk) {
            *why = "the mesh file is truncated";
            st = SP_ERROR_INVALID_INPUT;
            break;
        }
        for (uint32_t k = 0; k < chunk; k++)
            for (int i = 0; i < 3; i++) {
                double v = (double)lef(buf + 12 * k + 4 * (unsigned)i);
                if (!isfinite(v)) {
                    *why = "the mesh has a non-finite position";
                    st = SP_ERROR_INVALID_INPUT;
                    break;
                }
                if (v < lo[i])
                    lo[i] = v;
                if (v > hi[i])
                    hi[i] = v;
            }
        left -= chunk;
    }
    fclose(f);
    return st;
}

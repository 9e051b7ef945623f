/*
 * bench_mesh - what a mesh costs at load: reading the .spm, the UV tangents
 * (MikkTSpace, sp__mesh_tangents) and the topology of Pointiness / Random Per
 * Island (sp__mesh_topology), the last two computed only for models whose
 * material reads them.  bench/README.md; prints figures,
 * never a test.
 *
 * The mesh: a wavy height field of n x n quads (2 n^2 triangles), vertices
 * shared as in an exported mesh, with normals and UVs.  Per size: the time of
 * each step (process CPU time, best of 3 runs, one thread), in ms and in ms per million
 * triangles, and the bytes the step adds.
 *
 * Usage: bench_mesh [--quick]
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "render/mesh.h"

static double now(void)
{
    struct timespec t;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t); /* CPU time: the machine is shared */
    return t.tv_sec + 1e-9 * t.tv_nsec;
}

static void die(const char *what)
{
    fprintf(stderr, "bench_mesh: %s\n", what);
    exit(1);
}

static void grid(uint32_t n, sp__mesh *m)
{
    memset(m, 0, sizeof *m);
    uint32_t nv = (n + 1) * (n + 1);
    m->vertex_count = nv;
    m->triangle_count = 2 * n * n;
    m->slot_count = 1;
    m->positions = malloc((3 * (size_t)nv + 1) * sizeof(float));
    m->normals = malloc(3 * (size_t)nv * sizeof(float));
    m->uvs = malloc(2 * (size_t)nv * sizeof(float));
    m->indices = malloc(3 * (size_t)m->triangle_count * sizeof(uint32_t));
    m->slots = calloc(m->triangle_count, sizeof(uint16_t));
    if (!m->positions || !m->normals || !m->uvs || !m->indices || !m->slots)
        die("out of memory");
    for (uint32_t j = 0; j <= n; j++)
        for (uint32_t i = 0; i <= n; i++) {
            size_t v = (size_t)j * (n + 1) + i;
            float x = (float)i / n, y = (float)j / n;
            float z = 0.05f * sinf(12.0f * x) * cosf(9.0f * y);
            float dzx = 0.6f * cosf(12.0f * x) * cosf(9.0f * y);
            float dzy = -0.45f * sinf(12.0f * x) * sinf(9.0f * y);
            float l = sqrtf(1 + dzx * dzx + dzy * dzy);
            float *p = m->positions + 3 * v, *nn = m->normals + 3 * v, *uv = m->uvs + 2 * v;
            p[0] = x;
            p[1] = y;
            p[2] = z;
            nn[0] = -dzx / l;
            nn[1] = -dzy / l;
            nn[2] = 1 / l;
            uv[0] = 2 * x;
            uv[1] = 2 * y;
        }
    m->positions[3 * (size_t)nv] = 0;
    size_t t = 0;
    for (uint32_t j = 0; j < n; j++)
        for (uint32_t i = 0; i < n; i++) {
            uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            uint32_t q[6] = {a, b, c, a, c, d};
            memcpy(m->indices + 3 * t, q, sizeof q);
            t += 2;
        }
    m->bounds_min[0] = m->bounds_min[1] = 0;
    m->bounds_max[0] = m->bounds_max[1] = 1;
    m->bounds_min[2] = -0.05f;
    m->bounds_max[2] = 0.05f;
    m->bytes = (3 * (size_t)nv + 1 + 3 * (size_t)nv + 2 * (size_t)nv) * sizeof(float) +
               (size_t)m->triangle_count * (3 * sizeof(uint32_t) + sizeof(uint16_t));
}

int main(int argc, char **argv)
{
    int quick = argc > 1 && strcmp(argv[1], "--quick") == 0;
    static const uint32_t full[] = {250, 500, 1000};
    static const uint32_t fast[] = {100, 250};
    const uint32_t *sizes = quick ? fast : full;
    int count = quick ? 2 : 3;
    char path[64];
    snprintf(path, sizeof path, "/tmp/bench_mesh_%ld.spm", (long)getpid());
    printf("%10s %10s | %-22s | %-22s | %-22s | %s\n", "triangles", "vertices",
           "load .spm: ms (ms/M)", "tangents: ms (ms/M)", "topology: ms (ms/M)",
           "bytes: mesh + tangents + topology");
    for (int s = 0; s < count; s++) {
        sp__mesh src;
        grid(sizes[s], &src);
        char *err = NULL;
        if (sp__mesh_write(path, &src, &err) != SP_OK)
            die(err ? err : "write");
        double best_load = 1e30, best_tan = 1e30, best_top = 1e30;
        size_t b0 = 0, b1 = 0, b2 = 0;
        for (int run = 0; run < 3; run++) {
            sp__mesh m;
            double t0 = now();
            if (sp__mesh_load(path, 1, &m, &err) != SP_OK)
                die(err ? err : "load");
            double t1 = now();
            b0 = m.bytes;
            if (sp__mesh_tangents(&m) != SP_OK)
                die("tangents");
            double t2 = now();
            b1 = m.bytes;
            if (sp__mesh_topology(&m) != SP_OK)
                die("topology");
            double t3 = now();
            b2 = m.bytes;
            best_load = fmin(best_load, t1 - t0);
            best_tan = fmin(best_tan, t2 - t1);
            best_top = fmin(best_top, t3 - t2);
            sp__mesh_free(&m);
        }
        double mt = src.triangle_count / 1e6;
        printf("%10u %10u | %8.1f ms (%7.0f) | %8.1f ms (%7.0f) | %8.1f ms (%7.0f) | "
               "%zu + %zu + %zu\n", src.triangle_count, src.vertex_count, 1e3 * best_load,
               1e3 * best_load / mt, 1e3 * best_tan, 1e3 * best_tan / mt, 1e3 * best_top,
               1e3 * best_top / mt, b0, b1 - b0, b2 - b1);
        sp__mesh_free(&src);
        remove(path);
    }
    return 0;
}

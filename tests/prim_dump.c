/*
 * prim_dump.c - write a built-in primitive's tessellation as a `.spm` mesh
 * file, so that a Blender comparison scene (bench/cycles/scene_to_blender.py)
 * gets exactly the geometry the renderer builds in memory.  Not a cmocka
 * test: a helper of the Cycles agreement check (tests/cycles.cmake).
 *
 *   prim_dump SHAPE SIZE OUT.spm
 *
 * SHAPE is plane, cube, sphere or cylinder; SIZE in metres (> 0, finite),
 * read as a double and rounded to float like the scene reader does
 * (native/src/render/scene_reader.c).  The mesh comes from sp__mesh_primitive and is
 * written by sp__mesh_write (native/src/render/mesh.h, docs/format-mesh.md).
 * Exit status: 0 written, 1 write error, 2 bad arguments.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "render/mesh.h"

static void usage(void)
{
    fprintf(stderr, "usage: prim_dump plane|cube|sphere|cylinder SIZE OUT.spm\n");
    exit(2);
}

int main(int argc, char **argv)
{
    if (argc != 4)
        usage();
    static const char *const shapes[SP_PRIMITIVE_COUNT] = {"plane", "cube", "sphere",
                                                           "cylinder"};
    int shape = -1;
    for (int k = 0; k < SP_PRIMITIVE_COUNT; k++)
        if (strcmp(argv[1], shapes[k]) == 0)
            shape = k;
    if (shape < 0) {
        fprintf(stderr, "prim_dump: unknown shape '%s'\n", argv[1]);
        usage();
    }
    char *end;
    errno = 0;
    double size = strtod(argv[2], &end);
    if (errno || end == argv[2] || *end || !isfinite(size) || !(size > 0)) {
        fprintf(stderr, "prim_dump: bad size '%s' (a finite number > 0)\n", argv[2]);
        usage();
    }
    sp__mesh mesh;
    sp_status st = sp__mesh_primitive((sp_primitive)shape, (float)size, &mesh);
    if (st != SP_OK) {
        fprintf(stderr, "prim_dump: %s %s: %s\n", argv[1], argv[2], sp_status_string(st));
        return st == SP_ERROR_INVALID_ARGUMENT ? 2 : 1;
    }
    char *err = NULL;
    st = sp__mesh_write(argv[3], &mesh, &err);
    sp__mesh_free(&mesh);
    if (st != SP_OK) {
        fprintf(stderr, "prim_dump: %s\n", err ? err : sp_status_string(st));
        free(err);
        return 1;
    }
    return 0;
}

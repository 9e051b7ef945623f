/*
 * topology_eval: Geometry Pointiness and Random Per Island of .spm meshes, as the renderer
 * computes them (sp__mesh_topology), for tests/topology.py.
 *
 *   topology_eval MESH.spm OUT.txt
 *
 * OUT.txt: one line per triangle corner, in the file's order: the vertex's pointiness and the
 * triangle's random per island (%.9g).  Exit 0, or 1 when the mesh does not load.
 */
#include <stdio.h>
#include <stdlib.h>

#include "render/mesh.h"

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: topology_eval MESH.spm OUT.txt\n");
        return 2;
    }
    sp__mesh m;
    char *err = NULL;
    if (sp__mesh_load(argv[1], 1, &m, &err) != SP_OK) {
        fprintf(stderr, "topology_eval: %s\n", err ? err : "cannot load");
        free(err);
        return 1;
    }
    if (sp__mesh_topology(&m) != SP_OK) {
        fprintf(stderr, "topology_eval: out of memory\n");
        sp__mesh_free(&m);
        return 1;
    }
    FILE *f = fopen(argv[2], "w");
    if (!f) {
        perror(argv[2]);
        sp__mesh_free(&m);
        return 1;
    }
    for (uint32_t t = 0; t < m.triangle_count; t++)
        for (int c = 0; c < 3; c++)
            fprintf(f, "%.9g %.9g\n", m.pointiness[m.indices[3 * t + c]], m.island_random[t]);
    int bad = fclose(f) != 0;
    sp__mesh_free(&m);
    return bad;
}

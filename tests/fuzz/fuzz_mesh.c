/*
 * fuzz_mesh.c - libFuzzer harness of the .spm mesh reader (render/mesh.c,
 * base/spm.c): an input is a mesh file.
 */
#include "fuzz_common.h"
#include "render/mesh.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char *path;
    if (!path)
        path = fuzz_path("mesh.spm");
    fuzz_write(path, data, size);
    sp__mesh m;
    char *err = NULL;
    if (sp__mesh_load(path, 65535, &m, &err) == SP_OK)
        sp__mesh_free(&m);
    free(err);
    return 0;
}

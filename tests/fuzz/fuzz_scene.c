/*
 * fuzz_scene.c - libFuzzer harness of the scene description reader
 * (render/scene_reader.c), from memory.
 */
#include "fuzz_common.h"
#include "render/scene_reader.h"
#include "synthpipe/status.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    sp_diagnostics *diag = NULL;
    if (sp_diagnostics_new(&diag) != SP_OK)
        abort();
    sp__scene_desc desc;
    if (sp__scene_desc_read_memory((const char *)data, size, "fuzz.xml", diag, &desc) == SP_OK)
        sp__scene_desc_free(&desc);
    sp_diagnostics_free(diag);
    return 0;
}

/*
 * fuzz_database.c - libFuzzer harness of the database reader: a copy of the
 * fixture tests/fixtures/sampler_db in which the input replaces one file,
 * chosen by the input's first byte (database.xml, a material, a model or an
 * environment); then the folder is opened and validated.
 */
#include "fuzz_common.h"
#include "synthpipe/database.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static const char *const targets[] = {
    "database.xml", "materials/fuzz.xml", "models/fuzz.xml", "environments/fuzz.xml"};

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char *root;
    if (!root) {
        root = fuzz_path("db");
        char cmd[512];
        snprintf(cmd, sizeof cmd, "cp -R '%s' '%s'", SP_SOURCE_DIR "/tests/fixtures/sampler_db",
                 root);
        if (system(cmd) != 0)
            abort();
    }
    if (size < 1)
        return 0;
    size_t t = data[0] % (sizeof targets / sizeof *targets);
    char path[512];
    snprintf(path, sizeof path, "%s/%s", root, targets[t]);
    fuzz_write(path, data + 1, size - 1);
    sp_diagnostics *diag = NULL;
    if (sp_diagnostics_new(&diag) != SP_OK)
        abort();
    sp_database *db = NULL;
    if (sp_database_open(root, diag, &db) == SP_OK) {
        for (size_t i = 0; i < sp_database_model_count(db); i++)
            (void)sp_database_model(db, i);
    }
    sp_database_free(db);
    sp_diagnostics_free(diag);
    /* restore the fixture's file (or remove the extra one) */
    if (t == 0) {
        char cmd[1024];
        snprintf(cmd, sizeof cmd, "cp '%s' '%s'",
                 SP_SOURCE_DIR "/tests/fixtures/sampler_db/database.xml", path);
        if (system(cmd) != 0)
            abort();
    } else {
        remove(path);
    }
    return 0;
}

/*
 * fuzz_scenario.c - libFuzzer harness of the scenario reader: an input is a
 * scenario file; when it loads, every split and variant is bound to the
 * bundled database and a few samples are ordered and resolved.
 */
#include "fuzz_common.h"
#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static sp_database *db;

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static char *path;
    sp_diagnostics *diag = NULL;
    if (!path) {
        path = fuzz_path("scenario.xml");
        if (sp_diagnostics_new(&diag) != SP_OK ||
            sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db) != SP_OK)
            abort();
        sp_diagnostics_free(diag);
    }
    fuzz_write(path, data, size);
    if (sp_diagnostics_new(&diag) != SP_OK)
        abort();
    sp_scenario *sc = NULL;
    if (sp_scenario_load(path, diag, &sc) == SP_OK) {
        size_t nsplit = sp_scenario_split_count(sc), nvar = sp_scenario_variant_count(sc);
        for (size_t i = 0; i < (nsplit ? nsplit : 1) && i < 4; i++)
            for (size_t v = 0; v <= nvar && v < 4; v++) {
                sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
                opt.split = nsplit ? sp_scenario_split_name(sc, i) : NULL;
                opt.variant = v ? sp_scenario_variant_name(sc, v - 1) : NULL;
                sp_sampler *s = NULL;
                if (sp_sampler_new(sc, db, &opt, diag, &s) != SP_OK)
                    continue;
                uint64_t n = sp_sampler_count(s), order[8];
                uint64_t k = n < 8 ? n : 8;
                if (sp_sampler_order_range(s, n - k, k, order) != SP_OK)
                    abort();
                for (uint64_t j = 0; j < k && j < 3; j++) {
                    sp_scene *scene = NULL;
                    const char *xml;
                    size_t len;
                    if (sp_sampler_resolve(s, order[j], &scene) == SP_OK)
                        (void)sp_scene_xml(scene, &xml, &len);
                    sp_scene_free(scene);
                }
                sp_sampler_free(s);
            }
    }
    sp_scenario_free(sc);
    sp_diagnostics_free(diag);
    return 0;
}

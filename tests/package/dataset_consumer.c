/*
 * dataset_consumer.c - a program that uses only the data side
 * (synthpipe::dataset, synthpipe-dataset.pc): it samples a scenario into a
 * folder of scene descriptions and a manifest, and reads the manifest back.
 * Its link must not need Embree, OpenImageIO or OpenEXR
 * (tests/package.cmake checks its link line and its shared libraries).
 *
 *   dataset_consumer DB SCENARIO OUT
 */
#include <stdio.h>

#include <synthpipe/database.h>
#include <synthpipe/manifest.h>
#include <synthpipe/sampler.h>
#include <synthpipe/scenario.h>
#include <synthpipe/status.h>

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: dataset_consumer DB SCENARIO OUT\n");
        return 2;
    }
    sp_diagnostics *diag = NULL;
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    sp_sampler *s = NULL;
    sp_manifest *m = NULL, *back = NULL;
    sp_status st = sp_diagnostics_new(&diag);
    if (st == SP_OK)
        st = sp_database_open(argv[1], diag, &db);
    if (st == SP_OK)
        st = sp_scenario_load(argv[2], diag, &sc);
    if (st == SP_OK)
        st = sp_sampler_new(sc, db, NULL, diag, &s);
    if (st == SP_OK)
        st = sp_manifest_create(argv[3], sp_scenario_name(sc), NULL, NULL, sp_sampler_count(s),
                                sp_sampler_dimensions(s), diag, &m);
    for (uint64_t i = 0; st == SP_OK && i < 4; i++) {
        sp_scene *scene = NULL;
        st = sp_sampler_resolve(s, i, &scene);
        if (st == SP_OK)
            st = sp_manifest_add_scene(m, scene, diag);
        sp_scene_free(scene);
    }
    if (st == SP_OK)
        st = sp_manifest_write(m, "manifest.xml", diag);
    if (st == SP_OK)
        st = sp_manifest_read_folder(argv[3], diag, &back);
    int rc = 1;
    if (st != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        fprintf(stderr, "dataset_consumer: %s\n", sp_status_string(st));
    } else {
        printf("%zu scenes of '%s' in %s\n", sp_manifest_scene_count(back),
               sp_manifest_scenario(back), argv[3]);
        rc = sp_manifest_scene_count(back) == 4 ? 0 : 1;
    }
    sp_manifest_free(back);
    sp_manifest_free(m);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    return rc;
}

/*
 * consumer.c - a third-party program on the installed synthpipe package
 * (tests/package.cmake): it samples a scene of a scenario, reads the
 * description back through synthpipe/scene.h, renders it small and prints
 * what it found.  Only public headers; exit 0 when everything worked.
 *
 *   consumer DB SCENARIO
 */
#include <stdio.h>
#include <stdlib.h>

#include <synthpipe/database.h>
#include <synthpipe/numbers.h>
#include <synthpipe/render.h>
#include <synthpipe/sampler.h>
#include <synthpipe/scenario.h>
#include <synthpipe/scene.h>
#include <synthpipe/status.h>
#include <synthpipe/version.h>

static int fail(const char *what, sp_status st, sp_diagnostics *diag)
{
    sp_diagnostics_print(diag, stderr);
    fprintf(stderr, "consumer: %s: %s\n", what, sp_status_string(st));
    return 1;
}

int main(int argc, char **argv)
{
    if (argc != 3) {
        fprintf(stderr, "usage: consumer DB SCENARIO\n");
        return 2;
    }
    sp_diagnostics *diag = NULL;
    sp_database *db = NULL;
    sp_scenario *sc = NULL;
    sp_sampler *s = NULL;
    sp_scene *scene = NULL;
    sp_scene_desc *desc = NULL;
    sp_renderer *r = NULL;
    sp_frame *f = NULL;
    sp_object_annotation *a = NULL;
    size_t n = 0;
    const char *xml;
    size_t len;
    sp_status st;
    int rc = 1;
    if ((st = sp_diagnostics_new(&diag)) != SP_OK)
        return 1;
    if ((st = sp_database_open(argv[1], diag, &db)) != SP_OK) {
        rc = fail("database", st, diag);
        goto done;
    }
    if ((st = sp_scenario_load(argv[2], diag, &sc)) != SP_OK ||
        (st = sp_sampler_new(sc, db, NULL, diag, &s)) != SP_OK ||
        (st = sp_sampler_resolve(s, 0, &scene)) != SP_OK ||
        (st = sp_scene_xml(scene, &xml, &len)) != SP_OK ||
        (st = sp_scene_desc_read_memory(xml, len, "scene_00000000.xml", diag, &desc)) != SP_OK) {
        rc = fail("sampling", st, diag);
        goto done;
    }
    sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
    ro.threads = 1;
    sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
    fs.width = 16;
    fs.height = 12;
    fs.spp = 1;
    if ((st = sp_renderer_new(db, &ro, &r)) != SP_OK ||
        (st = sp_frame_load_memory(r, xml, len, "scene_00000000.xml", diag, &f)) != SP_OK ||
        (st = sp_frame_configure(f, &fs)) != SP_OK ||
        (st = sp_frame_render(f, 0, NULL, NULL)) != SP_OK ||
        (st = sp_frame_annotations(f, &a, &n)) != SP_OK) {
        rc = fail("rendering", st, diag);
        goto done;
    }
    char u0[SP_DOUBLE_BUFSIZE];
    sp_format_double(u0, sp_scene_desc_header(desc)->vector[0]);
    printf("synthpipe %s (headers %s): scene 0 of '%s': %zu objects, first '%s', u0 %s; "
           "rendered %zu annotations\n",
           sp_version_string(), SYNTHPIPE_VERSION_STRING, sp_scene_desc_header(desc)->scenario,
           sp_scene_desc_object_count(desc), sp_scene_desc_object(desc, 0)->model, u0, n);
    rc = n == sp_scene_desc_object_count(desc) ? 0 : 1;
done:
    sp_object_annotations_free(a);
    sp_frame_free(f);
    sp_renderer_free(r);
    sp_scene_desc_free(desc);
    sp_scene_free(scene);
    sp_sampler_free(s);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    return rc;
}

/*
 * test_render_golden.c - the bundled database keeps rendering byte for byte
 * (issue 10: "the bundled database keeps rendering byte-identically where
 * its materials did not change").  Sample 0 of each bundled scenario is
 * resolved (its scene XML hashed) and rendered small (every pass hashed);
 * the hashes were recorded with the renderer of commit f673992, before
 * shader graphs existed (FNV-1a 64 of the bytes), and re-recorded for issue
 * 11 (the Shadow Catcher pass joined the hashed passes, the ground
 * materials shifted the database's material ids, the default scenario was
 * reworked, street.xml and tabletop.xml were added; the beauty of the other
 * scenarios was checked unchanged byte for byte); the image hashes of the
 * three scenarios with a sun (default, street, street-ablation) again when
 * the sun took Cycles' distant-light sampling (uniform over a disc of radius
 * tan(angle/2), docs/renderer.md: other random directions within the same
 * disc, the expected image changed by 1.6e-5 at their 0.53 degrees); and
 * those of the four scenarios with more than one light (default, street,
 * street-ablation, tabletop) when the MIS weights took Cycles 3.4's light
 * pick probabilities (sp__frame_light_picks: other weights of the same
 * unbiased estimators, so other noise, the same expected image; car-hdri and
 * effects-ablation, one light each, unchanged).  A change of the
 * parameter-material path, the sampler or the scene writer shows up here.
 *
 * To record new hashes after an intended change of the images:
 *   SP_GOLDEN_PRINT=1 build/tests/test_render_golden
 */
#define _POSIX_C_SOURCE 200809L
#include <stdarg.h>
#include <stddef.h>
#include <setjmp.h>
#include <stdint.h>
#include <cmocka.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"

static uint64_t fnv(uint64_t h, const void *data, size_t n)
{
    const unsigned char *p = data;
    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001b3ull;
    }
    return h;
}

typedef struct golden {
    const char *scenario, *split;  /* split NULL: the scenario has none */
    uint64_t scene_hash, image_hash;
} golden;

static const golden goldens[] = {
    {"default.xml", NULL, 0x0d87bbd8a9f88e2eull, 0x7f1b0845b46aa6edull},
    {"car-hdri.xml", "train", 0x4d7aaedea377a552ull, 0xc62004a6112fa073ull},
    {"effects-ablation.xml", NULL, 0x33679fa3038ad8d6ull, 0xaf41e844ff47d184ull},
    {"street-ablation.xml", NULL, 0xa5523631c826c54eull, 0xdde1fafb3854c266ull},
    {"street.xml", NULL, 0xdf942523ea38ef3bull, 0x363f4d76b5141841ull},
    {"tabletop.xml", NULL, 0x43e6350bed34d9b1ull, 0xb97e6b2ad4e8fef4ull},
};

static void render_hashes(sp_database *db, const char *scenario, const char *split,
                          uint64_t *scene_hash,
                          uint64_t *image_hash)
{
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    char path[1024];
    snprintf(path, sizeof path, "%s/scenarios/%s", SP_SOURCE_DIR, scenario);
    sp_scenario *scn = NULL;
    sp_sampler *smp = NULL;
    sp_sampler_options so = SP_SAMPLER_OPTIONS_DEFAULT;
    so.split = split;
    if (sp_scenario_load(path, diag, &scn) != SP_OK ||
        sp_sampler_new(scn, db, &so, diag, &smp) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        fail();
    }
    sp_scene *scene = NULL;
    const char *xml;
    size_t len;
    assert_int_equal(sp_sampler_resolve(smp, 0, &scene), SP_OK);
    assert_int_equal(sp_scene_xml(scene, &xml, &len), SP_OK);
    *scene_hash = fnv(0xcbf29ce484222325ull, xml, len);
    sp_render_options ro = SP_RENDER_OPTIONS_DEFAULT;
    ro.threads = 2;
    sp_renderer *r = NULL;
    assert_int_equal(sp_renderer_new(db, &ro, &r), SP_OK);
    sp_frame *f = NULL;
    if (sp_frame_load_memory(r, xml, len, "golden", diag, &f) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        fail();
    }
    sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
    fs.width = 48;
    fs.height = 36;
    fs.spp = 4;
    assert_int_equal(sp_frame_configure(f, &fs), SP_OK);
    assert_int_equal(sp_frame_render(f, 0, NULL, NULL), SP_OK);
    uint64_t h = 0xcbf29ce484222325ull;
    for (int p = 0; p < SP_PASS_COUNT; p++) {
        const float *px;
        int ch;
        assert_int_equal(sp_frame_pass(f, (sp_pass)p, &px, &ch), SP_OK);
        h = fnv(h, px, (size_t)48 * 36 * (size_t)ch * sizeof(float));
    }
    *image_hash = h;
    sp_frame_free(f);
    sp_renderer_free(r);
    sp_scene_free(scene);
    sp_sampler_free(smp);
    sp_scenario_free(scn);
    sp_diagnostics_free(diag);
}

static void test_bundled_golden(void **state)
{
    (void)state;
    sp_diagnostics *diag;
    assert_int_equal(sp_diagnostics_new(&diag), SP_OK);
    sp_database *db = NULL;
    assert_int_equal(sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db), SP_OK);
    int print = getenv("SP_GOLDEN_PRINT") != NULL;
    for (size_t i = 0; i < sizeof goldens / sizeof *goldens; i++) {
        uint64_t sh, ih;
        render_hashes(db, goldens[i].scenario, goldens[i].split, &sh, &ih);
        if (print || sh != goldens[i].scene_hash || ih != goldens[i].image_hash)
            fprintf(stderr, "    {\"%s\", %s%s%s, 0x%016llxull, 0x%016llxull},\n",
                    goldens[i].scenario, goldens[i].split ? "\"" : "",
                    goldens[i].split ? goldens[i].split : "NULL", goldens[i].split ? "\"" : "",
                    (unsigned long long)sh, (unsigned long long)ih);
        if (!print) {
            assert_true(sh == goldens[i].scene_hash);
            assert_true(ih == goldens[i].image_hash);
        }
    }
    sp_database_free(db);
    sp_diagnostics_free(diag);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bundled_golden),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

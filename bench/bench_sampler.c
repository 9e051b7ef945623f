/*
 * bench_sampler - scenes resolved per second for a 32-dimension scenario on
 * one core (goal: 1e5 scenes/s), with and without writing the scene XML.
 * Uses the bundled materials_db.  Prints figures; never a test.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "bench_util.h"

static const char scenario_text[] =
    "<?xml version=\"1.0\"?>\n"
    "<scenario format=\"1\" name=\"bench32\">\n"
    "  <sampling samples=\"1000000\" seed=\"3\" sequence=\"sobol-owen\"/>\n"
    "  <object name=\"obj\">\n"
    "    <model classes=\"crate ball cup book tv road_sign tire table chair car\"/>\n"
    "    <yaw><uniform min=\"0\" max=\"360\"/></yaw>\n"
    "    <pitch><normal mean=\"0\" stddev=\"10\" min=\"-30\" max=\"30\"/></pitch>\n"
    "    <roll><uniform min=\"-5\" max=\"5\"/></roll>\n"
    "    <x><uniform min=\"-1\" max=\"1\"/></x>\n"
    "    <y><uniform min=\"-1\" max=\"1\"/></y>\n"
    "    <z><fixed value=\"0\"/></z>\n"
    "    <scale><loguniform min=\"0.5\" max=\"2\"/></scale>\n"
    "    <material slot=\"*\"/>\n"
    "  </object>\n"
    "  <environment>\n"
    "    <rotation><uniform min=\"0\" max=\"360\"/></rotation>\n"
    "    <intensity><loguniform min=\"0.5\" max=\"2\"/></intensity>\n"
    "  </environment>\n"
    "  <camera>\n"
    "    <azimuth><uniform min=\"0\" max=\"360\"/></azimuth>\n"
    "    <elevation><uniform min=\"0\" max=\"60\"/></elevation>\n"
    "    <distance><uniform min=\"2\" max=\"6\"/></distance>\n"
    "    <target_x><uniform min=\"-0.1\" max=\"0.1\"/></target_x>\n"
    "    <target_y><uniform min=\"-0.1\" max=\"0.1\"/></target_y>\n"
    "    <target_z><uniform min=\"0\" max=\"0.3\"/></target_z>\n"
    "    <roll><normal mean=\"0\" stddev=\"2\"/></roll>\n"
    "    <fov><choice values=\"35 50 65\"/></fov>\n"
    "  </camera>\n"
    "  <light name=\"sun\" type=\"sun\">\n"
    "    <azimuth><uniform min=\"0\" max=\"360\"/></azimuth>\n"
    "    <elevation><uniform min=\"10\" max=\"80\"/></elevation>\n"
    "    <strength><uniform min=\"1\" max=\"4\"/></strength>\n"
    "    <angle><uniform min=\"0.5\" max=\"2\"/></angle>\n"
    "    <temperature><uniform min=\"4000\" max=\"7000\"/></temperature>\n"
    "  </light>\n"
    "  <param name=\"user.dirt_amount\"><uniform min=\"0\" max=\"1\"/></param>\n"
    "  <param name=\"user.dirt_scale\"><loguniform min=\"0.1\" max=\"10\"/></param>\n"
    "  <param name=\"user.rust_amount\"><tabular values=\"0 0.3 0.6\" weights=\"5 2 1\"/></param>\n"
    "  <param name=\"user.scratches_amount\"><uniform min=\"0\" max=\"1\"/></param>\n"
    "  <param name=\"user.post_noise\"><uniform min=\"0\" max=\"0.02\"/></param>\n"
    "  <param name=\"user.post_blur\"><uniform min=\"0\" max=\"1.5\"/></param>\n"
    "  <param name=\"user.post_exposure\"><normal mean=\"0\" stddev=\"0.5\"/></param>\n"
    "</scenario>\n";

int main(void)
{
    sp_diagnostics *diag;
    sp_database *db;
    sp_scenario *sc;
    sp_sampler *s;
    sp_diagnostics_new(&diag);
    if (sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        return 1;
    }
    if (bench_sampler_of_text("bench_sampler", scenario_text, db, diag, &sc, &s) != 0)
        return 1;
    printf("scenario: %u dimensions, %zu parameters\n", sp_scenario_dimensions(sc),
           sp_scenario_param_count(sc));

    const double goal = 1e5;
    for (int with_xml = 0; with_xml < 2; with_xml++) {
        uint64_t n = 0;
        size_t bytes = 0;
        double t0 = bench_now(), t;
        do {
            for (int k = 0; k < 1000; k++, n++) {
                sp_scene *scene;
                if (sp_sampler_resolve(s, n % sp_sampler_count(s), &scene) != SP_OK)
                    return 1;
                if (with_xml) {
                    const char *xml;
                    size_t len;
                    if (sp_scene_xml(scene, &xml, &len) != SP_OK)
                        return 1;
                    bytes += len;
                }
                sp_scene_free(scene);
            }
            t = bench_now() - t0;
        } while (t < 1.0);
        double rate = (double)n / t;
        if (with_xml)
            printf("%-34s %.3g scenes/s", "resolve + scene XML (1 core):", rate);
        else
            printf("%-34s %.3g scenes/s  (goal %.0e: %s)", "resolve (1 core):", rate, goal,
                   rate >= goal ? "PASS" : "BELOW");
        if (with_xml)
            printf("  %.0f bytes/scene", (double)bytes / (double)n);
        printf("\n");
    }
    sp_sampler_free(s);
    sp_scenario_free(sc);
    sp_database_free(db);
    sp_diagnostics_free(diag);
    return 0;
}

/*
 * bench_place - the cost of counts, placement and framing per scene
 * (docs/format-scenario.md#place): one street-like scenario resolved four
 * ways on one core: the same objects at fixed poses (no placement), placed
 * in their regions with spacing and rejection, placed and aimed at the
 * group, placed and framed (<framing> with up to 8 camera tries, the
 * box z-buffer estimate).  Prints microseconds per scene, the placement
 * tries and failures per scene and the camera tries per scene.  Uses the
 * bundled materials_db.  Prints figures; never a test.
 */
#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "dataset/sampler_internal.h"
#include "dataset/sampler_place.h"
#include "synthpipe/database.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "bench_util.h"

static const char head[] =
    "<?xml version=\"1.0\"?>\n"
    "<scenario format=\"1\" name=\"bench-place\">\n"
    "  <sampling samples=\"100000\" seed=\"3\" sequence=\"sobol-owen\"/>\n"
    "  <image width=\"640\" height=\"480\"/>\n";

/* %s: the placement of cars, crates, tires (or fixed poses) */
static const char *const variants[4][4] = {
    {"fixed poses (no placement)",
     "<x><uniform min=\"-12\" max=\"12\"/></x><y><fixed value=\"-1.75\"/></y>",
     "<x><uniform min=\"-3\" max=\"3\"/></x><y><uniform min=\"2\" max=\"6\"/></y>",
     ""},
    {"placed (regions, spacing, rejection)",
     "<place spacing=\"0.5\"><polyline points=\"-15 -1.75 0 -1.75 10 3\" width=\"0.6\"/></place>",
     "<place spacing=\"0.1\"><polygon points=\"-3 2 3 2 3 6 0 8 -3 6\"/></place>",
     ""},
    {"placed + aim=group",
     "<place spacing=\"0.5\"><polyline points=\"-15 -1.75 0 -1.75 10 3\" width=\"0.6\"/></place>",
     "<place spacing=\"0.1\"><polygon points=\"-3 2 3 2 3 6 0 8 -3 6\"/></place>",
     " aim=\"group\""},
    {"placed + aim=group + <framing> (8 tries)",
     "<place spacing=\"0.5\"><polyline points=\"-15 -1.75 0 -1.75 10 3\" width=\"0.6\"/></place>",
     "<place spacing=\"0.1\"><polygon points=\"-3 2 3 2 3 6 0 8 -3 6\"/></place>",
     " aim=\"group\""},
};

int main(void)
{
    sp_diagnostics *diag;
    sp_database *db;
    sp_diagnostics_new(&diag);
    if (sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        return 1;
    }
    printf("%-44s %10s %10s %10s %10s %10s\n", "scenario", "us/scene", "us/+XML", "tries/inst",
           "failed", "cam tries");
    double base = 0;
    for (int v = 0; v < 4; v++) {
        char text[8192];
        snprintf(text, sizeof text,
                 "%s"
                 "  <object name=\"car\" max=\"6\"><model classes=\"car\"/>\n"
                 "    <count><choice values=\"2 3 4 5 6\"/></count>\n"
                 "    <yaw><choice values=\"0 180\"/></yaw>%s<material slot=\"*\"/></object>\n"
                 "  <object name=\"crate\" max=\"10\" annotated=\"false\"><model classes=\"crate\"/>\n"
                 "    <count><uniform min=\"-0.5\" max=\"10.49\"/></count>\n"
                 "    <yaw><uniform min=\"0\" max=\"360\"/></yaw>%s<material slot=\"*\"/></object>\n"
                 "  <object name=\"sign\"><model ids=\"road_sign\"/><x><fixed value=\"-6\"/></x>\n"
                 "    <y><fixed value=\"-3.5\"/></y><z><fixed value=\"1.2\"/></z>\n"
                 "    <material slot=\"*\"/></object>\n"
                 "  <camera%s><azimuth><uniform min=\"0\" max=\"360\"/></azimuth>\n"
                 "    <elevation><uniform min=\"10\" max=\"50\"/></elevation>\n"
                 "    <distance><uniform min=\"12\" max=\"25\"/></distance>%s</camera>\n"
                 "</scenario>\n",
                 head, variants[v][1], variants[v][2], variants[v][3],
                 v == 3 ? "<framing inside=\"true\" visible=\"0.3\" attempts=\"8\"/>" : "");
        sp_scenario *sc;
        sp_sampler *s;
        if (bench_sampler_of_text("bench_place", text, db, diag, &sc, &s) != 0)
            return 1;
        double us[2];
        double tries = 0, insts = 0, failed = 0, cam = 0;
        uint64_t scenes = 0;
        for (int with_xml = 0; with_xml < 2; with_xml++) {
            uint64_t n = 0;
            double t0 = bench_now(), t;
            do {
                for (int k = 0; k < 200; k++, n++) {
                    sp_scene *scene;
                    if (sp_sampler_resolve(s, n % sp_sampler_count(s), &scene) != SP_OK)
                        return 1;
                    if (with_xml) {
                        const char *xml;
                        size_t len;
                        if (sp_scene_xml(scene, &xml, &len) != SP_OK)
                            return 1;
                    } else {
                        const sp__scene_place *pl = scene->place;
                        for (size_t a = 0; a < sc->object_count; a++)
                            if (sc->objects[a].place && pl->items[a].present) {
                                tries += pl->items[a].attempts;
                                insts += 1;
                            }
                        failed += (double)(pl->requested - pl->placed);
                        cam += pl->framing ? pl->frame_attempts : 1;
                        scenes++;
                    }
                    sp_scene_free(scene);
                }
                t = bench_now() - t0;
            } while (t < 1.0);
            us[with_xml] = 1e6 * t / (double)n;
        }
        if (v == 0)
            base = us[0];
        printf("%-44s %10.1f %10.1f %10.2f %10.3f %10.2f", variants[v][0], us[0], us[1],
               insts ? tries / insts : 0, failed / (double)scenes, cam / (double)scenes);
        if (v > 0)
            printf("   (+%.1f us)", us[0] - base);
        printf("\n");
        sp_sampler_free(s);
        sp_scenario_free(sc);
    }
    sp_database_free(db);
    sp_diagnostics_free(diag);
    return 0;
}

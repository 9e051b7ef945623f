/*
 * bench_physics - the cost per scene of exact mesh collisions and of
 * settling with ODE (docs/format-scenario.md#mesh-collisions, #settling):
 * the street scenario of bench_place (up to 6 cars on a lane, up to 10
 * crates in a yard, a sign; the bundled materials_db's meshes) resolved with
 * collide="box" (the default) and collide="mesh", with the scenario's
 * spacings (0.5 m between cars, 0.1 m between crates) and with none, and
 * with settle="true" (every car
 * and crate dropped from where placement put it, 2 s at most), then the
 * drop fixture of tests/test_physics.c (one to three cubes falling from
 * 0.4-0.9 m, 3 s at most).  Prints microseconds per scene, placement tries
 * per instance, failures per scene and, when settling, simulated steps per
 * scene and the share of scenes at rest.  One core, CPU time (the figures
 * hold on a loaded machine).  Prints figures; never
 * a test.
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

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts); /* CPU time: the machine may be shared */
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int run(const char *label, const char *text, const char *path_in, sp_database *db,
               sp_diagnostics *diag, double min_time)
{
    char path[] = "/tmp/sp-bench-physics-XXXXXX";
    const char *use = path_in;
    if (text) {
        int fd = mkstemp(path);
        if (fd < 0 || write(fd, text, strlen(text)) < 0) {
            perror("bench_physics");
            return 1;
        }
        close(fd);
        use = path;
    }
    sp_scenario *sc;
    sp_sampler *s;
    if (sp_scenario_load(use, diag, &sc) != SP_OK ||
        sp_sampler_new(sc, db, NULL, diag, &s) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        if (text)
            remove(path);
        return 1;
    }
    if (text)
        remove(path);
    double tries = 0, insts = 0, failed = 0, steps = 0, resting = 0, settled = 0;
    uint64_t n = 0;
    double t0 = now(), t;
    do {
        for (int k = 0; k < 20; k++, n++) {
            sp_scene *scene;
            if (sp_sampler_resolve(s, n % sp_sampler_count(s), &scene) != SP_OK)
                return 1;
            const sp__scene_place *pl = scene->place;
            for (size_t a = 0; a < sc->object_count; a++)
                if (sc->objects[a].place && pl->items[a].present) {
                    tries += pl->items[a].attempts;
                    insts += 1;
                }
            failed += (double)(pl->requested - pl->placed);
            if (pl->settled) {
                settled++;
                steps += pl->settle_steps;
                resting += pl->settle_resting;
            }
            sp_scene_free(scene);
        }
        t = now() - t0;
    } while (t < min_time);
    printf("%-40s %10.1f %10.2f %8.3f", label, 1e6 * t / (double)n, insts ? tries / insts : 0,
           failed / (double)n);
    if (settled)
        printf(" %8.0f %8.2f", steps / settled, resting / settled);
    printf("\n");
    sp_sampler_free(s);
    sp_scenario_free(sc);
    return 0;
}

int main(void)
{
    sp_diagnostics *diag;
    sp_database *db, *fx;
    sp_diagnostics_new(&diag);
    if (sp_database_open(SP_SOURCE_DIR "/materials_db", diag, &db) != SP_OK ||
        sp_database_open(SP_SOURCE_DIR "/tests/fixtures/physics_db", diag, &fx) != SP_OK) {
        sp_diagnostics_print(diag, stderr);
        return 1;
    }
    printf("%-40s %10s %10s %8s %8s %8s\n", "scenario", "us/scene", "tries/inst", "failed",
           "steps", "resting");
    static const char *const rows[5][4] = {
        {"street, collide=box (default)", "", "0.5", "0.1"},
        {"street, collide=mesh", " collide=\"mesh\"", "0.5", "0.1"},
        {"street, collide=box, spacing 0", "", "0", "0"},
        {"street, collide=mesh, spacing 0", " collide=\"mesh\"", "0", "0"},
        {"street, settle=true (2 s at most)", " settle=\"true\"", "0.5", "0.1"},
    };
    for (int v = 0; v < 5; v++) {
        char text[8192];
        snprintf(text, sizeof text,
                 "<?xml version=\"1.0\"?>\n"
                 "<scenario format=\"1\" name=\"bench-physics\">\n"
                 "  <sampling samples=\"100000\" seed=\"3\" sequence=\"sobol-owen\"/>\n"
                 "  <image width=\"640\" height=\"480\"/>\n"
                 "  <object name=\"car\" max=\"6\"><model classes=\"car\"/>\n"
                 "    <count><choice values=\"2 3 4 5 6\"/></count>\n"
                 "    <yaw><choice values=\"0 180\"/></yaw>\n"
                 "    <place spacing=\"%s\"%s><polyline points=\"-15 -1.75 0 -1.75 10 3\" "
                 "width=\"0.6\"/></place><material slot=\"*\"/></object>\n"
                 "  <object name=\"crate\" max=\"10\" annotated=\"false\"><model classes=\"crate\"/>\n"
                 "    <count><uniform min=\"-0.5\" max=\"10.49\"/></count>\n"
                 "    <yaw><uniform min=\"0\" max=\"360\"/></yaw>\n"
                 "    <place spacing=\"%s\"%s><polygon points=\"-3 2 3 2 3 6 0 8 -3 6\"/></place>"
                 "<material slot=\"*\"/></object>\n"
                 "  <object name=\"sign\"><model ids=\"road_sign\"/><x><fixed value=\"-6\"/></x>\n"
                 "    <y><fixed value=\"-3.5\"/></y><z><fixed value=\"1.2\"/></z>\n"
                 "    <material slot=\"*\"/></object>\n"
                 "  <camera><azimuth><uniform min=\"0\" max=\"360\"/></azimuth>\n"
                 "    <elevation><uniform min=\"10\" max=\"50\"/></elevation>\n"
                 "    <distance><uniform min=\"12\" max=\"25\"/></distance></camera>\n"
                 "</scenario>\n",
                 rows[v][2], rows[v][1], rows[v][3], rows[v][1]);
        if (run(rows[v][0], text, NULL, db, diag, v == 4 ? 5.0 : 1.0))
            return 1;
    }
    if (run("drop fixture (1-3 cubes, settle_time 3)", NULL,
            SP_SOURCE_DIR "/tests/fixtures/scenarios/physics/drop.xml", fx, diag, 5.0) ||
        run("nested Ls fixture, collide=mesh", NULL,
            SP_SOURCE_DIR "/tests/fixtures/scenarios/physics/ells_crowd.xml", fx, diag, 1.0))
        return 1;
    sp_database_free(db);
    sp_database_free(fx);
    sp_diagnostics_free(diag);
    return 0;
}

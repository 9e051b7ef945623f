/*
 * test_cli.c - the synthpipe command line, run as a user runs it: exit
 * statuses, messages, outputs, determinism, shards, ranges and splits.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "testutil.h"

#define CLI SP_CLI_PATH
#define DB SP_SOURCE_DIR "/materials_db"
#define SCEN(x) SP_SOURCE_DIR "/scenarios/" x

static int run(char **out, const char *fmt, ...)
{
    char cmd[4096];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    return tu_run(cmd, out);
}

static void test_version_and_help(void **state)
{
    (void)state;
    char *out = NULL;
    assert_int_equal(run(&out, "%s --version", CLI), 0);
    assert_non_null(strstr(out, "synthpipe 0."));
    free(out);
    assert_int_equal(run(&out, "%s help", CLI), 0);
    assert_non_null(strstr(out, "sample"));
    assert_non_null(strstr(out, "check"));
    free(out);
    assert_int_equal(run(&out, "%s help sample", CLI), 0);
    assert_non_null(strstr(out, "--shard I/N"));
    free(out);
    assert_int_equal(run(&out, "%s sample --help", CLI), 0);
    assert_non_null(strstr(out, "--print-vectors"));
    free(out);
    assert_int_equal(run(&out, "%s frobnicate", CLI), 2);
    assert_non_null(strstr(out, "unknown command 'frobnicate'"));
    free(out);
    assert_int_equal(run(&out, "%s", CLI), 2);
    free(out);
}

static void test_usage_errors(void **state)
{
    (void)state;
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --out /tmp/x", CLI, SCEN("default.xml")), 2);
    assert_non_null(strstr(out, "--db DIR is required"));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --out /tmp/x --shard 3/2", CLI,
                         SCEN("default.xml"), DB), 2);
    assert_non_null(strstr(out, "--shard needs I/N with 0 <= I < N, got '3/2'"));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --out /tmp/x --range 5:2", CLI,
                         SCEN("default.xml"), DB), 2);
    assert_non_null(strstr(out, "--range needs A:B"));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --bogus", CLI, SCEN("default.xml"), DB), 2);
    assert_non_null(strstr(out, "unknown option '--bogus'"));
    free(out);
    assert_int_equal(run(&out, "%s check", CLI), 2);
    assert_non_null(strstr(out, "--db DIR is required"));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db", CLI, SCEN("default.xml")), 2);
    assert_non_null(strstr(out, "missing value for '--db'"));
    free(out);
}

/* --opt=value is the same as --opt value (native/cli/args.c), in every
 * command. */
static void test_opt_equals_value(void **state)
{
    (void)state;
    char *tmp = tu_mkdtemp();
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/a --range 0:3 --quiet", CLI,
                         SCEN("default.xml"), DB, tmp), 0);
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db=%s --out=%s/b --range=0:3 --quiet", CLI,
                         SCEN("default.xml"), DB, tmp), 0);
    free(out);
    assert_int_equal(run(&out, "diff -r %s/a %s/b", tmp, tmp), 0);
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db=%s --out=%s/c --range=0:3 --quiet=1", CLI,
                         SCEN("default.xml"), DB, tmp), 2);
    assert_non_null(strstr(out, "option '--quiet' takes no value"));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db=%s --shard=3/2 --out=%s/c", CLI,
                         SCEN("default.xml"), DB, tmp), 2);
    assert_non_null(strstr(out, "--shard needs I/N with 0 <= I < N, got '3/2'"));
    free(out);
    assert_int_equal(run(&out, "%s check --db=%s --scenario=%s", CLI, DB, SCEN("default.xml")), 0);
    assert_non_null(strstr(out, "default.xml: "));
    free(out);
    assert_int_equal(run(&out, "%s check --db=%s --bogus=1", CLI, DB), 2);
    assert_non_null(strstr(out, "unknown option '--bogus'"));
    free(out);
    assert_int_equal(run(&out, "%s render %s/a --db=%s --out=%s/r --spp=1 --threads=2 --quiet",
                         CLI, tmp, DB, tmp), 0);
    free(out);
    assert_int_equal(run(&out, "ls %s/r/scene_????????.png | wc -l", tmp), 0);
    assert_non_null(strstr(out, "3"));
    free(out);
    assert_int_equal(run(&out, "%s render %s/a --db=%s --out=%s/r --spp=0", CLI, tmp, DB, tmp), 2);
    assert_non_null(strstr(out, "needs a positive integer: '--spp'"));
    free(out);
    tu_rmtree(tmp);
    free(tmp);
}

static void test_check_bundled(void **state)
{
    (void)state;
    char *out = NULL;
    int rc = run(&out, "%s check --db %s --scenario %s --scenario %s --scenario %s --scenario %s",
                 CLI, DB, SCEN("default.xml"), SCEN("car-hdri.xml"), SCEN("pose-restart.xml"),
                 SCEN("street-ablation.xml"));
    if (rc != 0)
        fprintf(stderr, "%s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "materials_db: "));
    assert_non_null(strstr(out, "car-hdri.xml: 256 samples"));
    assert_non_null(strstr(out, "pose-restart.xml: 384 samples"));
    free(out);
    rc = run(&out, "%s check --db %s --scenario %s", CLI, DB, SCEN("effects-ablation.xml"));
    if (rc != 0)
        fprintf(stderr, "%s", out);
    assert_int_equal(rc, 0);
    assert_non_null(strstr(out, "effects-ablation.xml: 32 samples, 35 dimensions"));
    assert_null(strstr(out, "warning"));
    free(out);
}

/* An effect no material accepts: a warning with file:line, exit 0. */
static void test_check_effect_warning(void **state)
{
    (void)state;
    char *out = NULL;
    const char *scen = SP_SOURCE_DIR "/tests/fixtures/scenarios/good/effects.xml";
    int rc = run(&out, "%s check --db %s/tests/fixtures/effects_db --scenario %s", CLI,
                 SP_SOURCE_DIR, scen);
    assert_int_equal(rc, 0);
    char want[1024];
    snprintf(want, sizeof want, "%s:30: warning: effect 'frost' (icing) can apply to no slot", scen);
    assert_non_null(strstr(out, want));
    /* once, though the scenario binds for 2 splits x 5 variants */
    assert_null(strstr(strstr(out, want) + strlen(want), "warning"));
    assert_non_null(strstr(out, "effects.xml: 80 samples"));
    free(out);
}

/* Effects do not change sharding: the shards of the effects example are the
 * whole run, variant included. */
static void test_effect_shards(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/a --variant no-rust --quiet", CLI,
                         SCEN("effects-ablation.xml"), DB, dir), 0);
    free(out);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(run(&out, "%s sample %s --db %s --out %s/s --variant no-rust "
                                   "--shard %d/3 --quiet",
                             CLI, SCEN("effects-ablation.xml"), DB, dir, i), 0);
        free(out);
    }
    assert_int_equal(run(&out, "cd %s && diff -r -x 'manifest*' a s && "
                               "test $(ls a/scene_*.xml | wc -l) = 32 && "
                               "grep -q '<effect type=\"dirt\"' a/scene_*.xml", dir), 0);
    free(out);
    tu_rmtree(dir);
    free(dir);
}

/* A scenario with two problems: both reported with file:line, exit 2, and
 * sample writes nothing. */
static void test_bad_scenario(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    assert_non_null(dir);
    char path[512], outdir[512];
    snprintf(path, sizeof path, "%s/bad.xml", dir);
    snprintf(outdir, sizeof outdir, "%s/out", dir);
    assert_int_equal(tu_write(path,
        "<?xml version=\"1.0\"?>\n"
        "<scenario format=\"1\" name=\"bad\">\n"
        "  <sampling samples=\"4\"/>\n"
        "  <object name=\"o\">\n"
        "    <model classes=\"spaceship\"/>\n"
        "    <yaw coord=\"0\"><uniform min=\"0\" max=\"1\"/></yaw>\n"
        "    <pitch coord=\"0\"><uniform min=\"0\" max=\"1\"/></pitch>\n"
        "  </object>\n"
        "</scenario>\n"), 0);
    char *out = NULL;
    assert_int_equal(run(&out, "%s check --db %s --scenario %s", CLI, DB, path), 2);
    char want[600];
    snprintf(want, sizeof want, "%s:7: coordinate 0 is bound twice", path);
    assert_non_null(strstr(out, want));
    free(out);
    /* fix the coordinate: now the unknown class is reported by binding */
    assert_int_equal(tu_write(path,
        "<?xml version=\"1.0\"?>\n"
        "<scenario format=\"1\" name=\"bad\">\n"
        "  <sampling samples=\"4\"/>\n"
        "  <object name=\"o\">\n"
        "    <model classes=\"spaceship\"/>\n"
        "  </object>\n"
        "</scenario>\n"), 0);
    assert_int_equal(run(&out, "%s check --db %s --scenario %s", CLI, DB, path), 2);
    snprintf(want, sizeof want, "%s:5: o.model: unknown class 'spaceship'", path);
    assert_non_null(strstr(out, want));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s", CLI, path, DB, outdir), 2);
    assert_non_null(strstr(out, want));
    free(out);
    assert_int_equal(run(&out, "test -e %s", outdir), 1); /* nothing written */
    free(out);
    /* not XML at all */
    assert_int_equal(tu_write(path, "<scenario format=\"1\" name=\"x\">\n<sampling samples=\"4\">\n</scenario>\n"), 0);
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s", CLI, path, DB, outdir), 2);
    snprintf(want, sizeof want, "%s:3:", path);
    assert_non_null(strstr(out, want));
    free(out);
    assert_int_equal(run(&out, "test -e %s", outdir), 1);
    free(out);
    /* schema violations are explained in the scenario's terms */
    assert_int_equal(tu_write(path,
        "<?xml version=\"1.0\"?>\n"
        "<scenario format=\"1\" name=\"x\">\n"
        "  <sampling samples=\"4\"/>\n"
        "  <camera><zoom><fixed value=\"2\"/></zoom></camera>\n"
        "  <param name=\"foo.bar\"><uniform min=\"0\" max=\"1\"/></param>\n"
        "  <object name=\"o\"><model classes=\"crate\"/><material slot=\"*\"/>\n"
        "    <yaw><uniform min=\"0\"/></yaw><scale><gauss/></scale></object>\n"
        "</scenario>\n"), 0);
    assert_int_equal(run(&out, "%s check --db %s --scenario %s", CLI, DB, path), 2);
    snprintf(want, sizeof want, "%s:4: unknown parameter <zoom> in <camera>; expected one of: azimuth", path);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "%s:5: unknown parameter 'foo.bar': free parameters are named user.NAME", path);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "%s:7: o.yaw: <uniform> needs the attribute max", path);
    assert_non_null(strstr(out, want));
    snprintf(want, sizeof want, "%s:7: o.scale: <gauss> is not a distribution", path);
    assert_non_null(strstr(out, want));
    assert_null(strstr(out, "failed to validate"));
    free(out);
    /* a missing scenario file */
    assert_int_equal(run(&out, "%s sample %s/none.xml --db %s --out %s", CLI, dir, DB, outdir), 2);
    assert_non_null(strstr(out, "none.xml: cannot read the file"));
    free(out);
    tu_rmtree(dir);
    free(dir);
}

static void test_bad_database(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char db[512], path[600];
    snprintf(db, sizeof db, "%s/db", dir);
    assert_int_equal(tu_copytree(DB, db), 0);
    snprintf(path, sizeof path, "%s/materials/oak_planks.xml", db);
    assert_int_equal(tu_write(path, "<material id=\"oak_planks\" kind=\"universal\">\n  <roughness value=\"0.5\">\n</material>\n"), 0);
    char *out = NULL;
    assert_int_equal(run(&out, "%s check --db %s", CLI, db), 2);
    char want[700];
    snprintf(want, sizeof want, "%s:3:", path);
    assert_non_null(strstr(out, want));
    free(out);
    assert_int_equal(run(&out, "%s check --db %s/nonexistent", CLI, dir), 2);
    assert_non_null(strstr(out, "nonexistent: the database folder does not exist"));
    free(out);
    tu_rmtree(dir);
    free(dir);
}

/* Same inputs, byte-identical outputs; the union of shards is the whole;
 * the shards' manifests concatenate to the whole manifest. */
static void test_determinism_and_shards(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/a --quiet && "
                               "%s sample %s --db %s --out %s/b --quiet && diff -r %s/a %s/b",
                         CLI, SCEN("default.xml"), DB, dir, CLI, SCEN("default.xml"), DB, dir,
                         dir, dir), 0);
    free(out);
    for (int i = 0; i < 3; i++) {
        assert_int_equal(run(&out, "%s sample %s --db %s --out %s/s --shard %d/3 --quiet", CLI,
                             SCEN("default.xml"), DB, dir, i), 0);
        free(out);
    }
    assert_int_equal(run(&out, "cd %s && diff -r -x 'manifest*' a s && test $(ls a/scene_*.xml | wc -l) = 64",
                         dir), 0);
    free(out);
    assert_int_equal(run(&out, "cd %s && grep '<scene ' a/manifest.xml > whole && "
                               "cat s/manifest-shard-0-of-3.xml s/manifest-shard-1-of-3.xml "
                               "s/manifest-shard-2-of-3.xml | grep '<scene ' > joined && "
                               "cmp whole joined", dir), 0);
    free(out);
    /* no temporary files left behind */
    assert_int_equal(run(&out, "find %s -name '*.tmp-*' | grep -q .", dir), 1);
    free(out);
    tu_rmtree(dir);
    free(dir);
}

static void test_range_and_vectors(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/r --range 10:20 --quiet && "
                               "ls %s/r | grep -c scene_", CLI, SCEN("default.xml"), DB, dir, dir), 0);
    assert_int_equal(atoi(out), 10);
    free(out);
    assert_int_equal(run(&out, "test -e %s/r/scene_00000010.xml && test ! -e %s/r/scene_00000020.xml",
                         dir, dir), 0);
    free(out);
    /* plain Sobol: the first points are the textbook ones */
    char path[512];
    snprintf(path, sizeof path, "%s/v.xml", dir);
    assert_int_equal(tu_write(path,
        "<?xml version=\"1.0\"?>\n<scenario format=\"1\" name=\"v\">\n"
        "  <sampling samples=\"4\" sequence=\"sobol\"/>\n"
        "  <param name=\"user.a\"><uniform min=\"0\" max=\"1\"/></param>\n"
        "  <param name=\"user.b\"><uniform min=\"0\" max=\"1\"/></param>\n"
        "</scenario>\n"), 0);
    assert_int_equal(run(&out, "%s sample %s --db %s --print-vectors", CLI, path, DB), 0);
    assert_string_equal(out, "0 0 0\n1 0.5 0.5\n2 0.75 0.25\n3 0.25 0.75\n");
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --print-vectors --range 1:3", CLI, path, DB), 0);
    assert_string_equal(out, "1 0.5 0.5\n2 0.75 0.25\n");
    free(out);
    tu_rmtree(dir);
    free(dir);
}

static void test_splits_and_variants(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/all --quiet", CLI,
                         SCEN("car-hdri.xml"), DB, dir), 0);
    free(out);
    assert_int_equal(run(&out, "ls %s/all/train | grep -c scene_; ls %s/all/test | grep -c scene_",
                         dir, dir), 0);
    assert_string_equal(out, "192\n64\n");
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --split test --out %s/t --quiet && "
                               "diff -r %s/t %s/all/test", CLI, SCEN("car-hdri.xml"), DB, dir,
                         dir, dir), 0);
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --split nope --out %s/n", CLI,
                         SCEN("car-hdri.xml"), DB, dir), 2);
    assert_non_null(strstr(out, "the scenario has no split 'nope'"));
    free(out);
    assert_int_equal(run(&out, "%s sample %s --db %s --variant nope --out %s/n", CLI,
                         SCEN("street-ablation.xml"), DB, dir), 2);
    assert_non_null(strstr(out, "the scenario has no variant 'nope'"));
    free(out);
    /* a variant changes only its parameter's lines */
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/base --quiet && "
                               "%s sample %s --db %s --variant no-dirt --out %s/nd --quiet",
                         CLI, SCEN("street-ablation.xml"), DB, dir, CLI,
                         SCEN("street-ablation.xml"), DB, dir), 0);
    free(out);
    /* no-dirt (<disable effect="dirt"/>): only the dirt <effect> lines go,
     * all of them, the parameters stay */
    assert_int_equal(run(&out, "cd %s && diff base/scene_00000005.xml nd/scene_00000005.xml "
                               "| grep '^[<>]' | grep -v '^< *<effect type=\"dirt\"' "
                               "| grep -v '<scene '",
                         dir), 1);
    free(out);
    assert_int_equal(run(&out, "cd %s && grep -c '<effect type=\"dirt\"' base/scene_00000005.xml",
                         dir), 0);
    char dirt[32];
    snprintf(dirt, sizeof dirt, "%s", out);
    free(out);
    assert_true(atoi(dirt) > 0);
    assert_int_equal(run(&out, "cd %s && diff base/scene_00000005.xml nd/scene_00000005.xml "
                               "| grep -c '^< *<effect type=\"dirt\"'", dir), 0);
    assert_string_equal(out, dirt);
    free(out);
    /* light-dirt (<set>): the amount's <param> line and the dirt effects' */
    assert_int_equal(run(&out, "%s sample %s --db %s --variant light-dirt --out %s/ld --quiet",
                         CLI, SCEN("street-ablation.xml"), DB, dir), 0);
    free(out);
    assert_int_equal(run(&out, "cd %s && diff base/scene_00000005.xml ld/scene_00000005.xml "
                               "| grep '^[<>]' | grep -v 'effect.dirt.amount' "
                               "| grep -v '<effect type=\"dirt\"' | grep -v '<scene '",
                         dir), 1);
    free(out);
    assert_int_equal(run(&out, "cd %s && grep -c '<effect type=\"dirt\" amount=\"0.1\"' "
                               "ld/scene_00000005.xml", dir), 0);
    assert_string_equal(out, dirt);
    free(out);
    tu_rmtree(dir);
    free(dir);
}


/* synthpipe render: the outputs of each frame, the batch's COCO file, and
 * bad resources give exit 2 with a file: message and no outputs. */
static void test_render(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *out = NULL;
    assert_int_equal(run(&out, "%s sample %s --db %s --out %s/s --range 0:3 --quiet", CLI,
                         SCEN("default.xml"), DB, dir), 0);
    free(out);
    assert_int_equal(run(&out, "%s render %s/s --db %s --out %s/r --spp 2 --threads 2", CLI, dir,
                         DB, dir), 0);
    assert_non_null(strstr(out, "rendered 3 scenes into"));
    assert_non_null(strstr(out, "cache: "));
    free(out);
    const char *suffix[] = {".exr", ".png", "_instance.png", "_class.png", ".json"};
    for (int i = 0; i < 3; i++)
        for (int k = 0; k < 5; k++) {
            assert_int_equal(run(&out, "test -s %s/r/scene_%08d%s", dir, i, suffix[k]), 0);
            free(out);
        }
    assert_int_equal(run(&out, "/usr/bin/python3 -c \"import json,sys; d=json.load(open('%s/r/coco_instances.json')); "
                               "assert len(d['images'])==3 and d['categories']; "
                               "a=d['annotations']; assert all(x['area']>0 and len(x['bbox'])==4 for x in a); "
                               "f=json.load(open('%s/r/scene_00000000.json')); assert f['index']==0 and f['objects']\"",
                         dir, dir), 0);
    free(out);
    assert_int_equal(run(&out, "oiiotool --info -v %s/r/scene_00000000.exr", dir), 0);
    assert_non_null(strstr(out, "ViewLayer.Combined.R (half)"));
    assert_non_null(strstr(out, "ViewLayer.Depth.Z (float)"));
    assert_non_null(strstr(out, "ViewLayer.IndexOB.X (uint)"));
    assert_non_null(strstr(out, "ViewLayer.Normal.X (float)"));
    assert_non_null(strstr(out, "ViewLayer.CryptoObject00.r (float)"));
    assert_non_null(strstr(out, "cryptomatte/542cafa/name: \"ViewLayer.CryptoObject\""));
    assert_non_null(strstr(out, "chromaticities: 0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.329"));
    assert_non_null(strstr(out, "worldToNDC: "));
    free(out);
    /* a database whose environment maps are corrupt: exit 2, a message
     * naming the file, nothing written for the frame */
    assert_int_equal(run(&out, "cp -R %s %s/db && for f in %s/db/hdri/*.exr; do "
                               "head -c 100 $f > $f.cut && mv $f.cut $f; done", DB, dir, dir), 0);
    free(out);
    assert_int_equal(run(&out, "%s render %s/s --db %s/db --out %s/bad --quiet", CLI, dir, dir, dir),
                     2);
    assert_non_null(strstr(out, "/db/hdri/"));
    assert_non_null(strstr(out, ".exr: "));
    free(out);
    assert_int_equal(run(&out, "ls %s/bad 2>/dev/null | grep -c scene_", dir), 1);
    free(out);
    assert_int_equal(run(&out, "%s render --db %s --out %s/x", CLI, DB, dir), 2);
    assert_non_null(strstr(out, "at least one scene file or folder is required"));
    free(out);
    assert_int_equal(run(&out, "%s render %s/nothing.xml --db %s --out %s/x", CLI, dir, DB, dir), 2);
    assert_non_null(strstr(out, "nothing.xml: no such scene file or folder"));
    free(out);
    tu_rmtree(dir);
    free(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_version_and_help),
        cmocka_unit_test(test_usage_errors),
        cmocka_unit_test(test_opt_equals_value),
        cmocka_unit_test(test_check_bundled),
        cmocka_unit_test(test_check_effect_warning),
        cmocka_unit_test(test_effect_shards),
        cmocka_unit_test(test_bad_scenario),
        cmocka_unit_test(test_bad_database),
        cmocka_unit_test(test_determinism_and_shards),
        cmocka_unit_test(test_range_and_vectors),
        cmocka_unit_test(test_splits_and_variants),
        cmocka_unit_test(test_render),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/*
 * test_bad_input.c - regressions of the defects found by mutating every
 * input and by fault injection (issue 15, item 6), run as a user runs the
 * command line: names that become paths, exact cache keys, failed writes on
 * a full disk, an output folder in use, counts and sizes that cannot be
 * had, work proportional to a range, one report per duplicate and a capped
 * number of reports per file; and the refusals that already worked (XXE,
 * absolute / '..' / URL references of scene files).
 */
#define _POSIX_C_SOURCE 200809L
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <cmocka.h>
#include <fcntl.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <sys/stat.h>
#include <unistd.h>

#include "testutil.h"

#define CLI SP_CLI_PATH
#define DB SP_SOURCE_DIR "/materials_db"
#define SCEN(x) SP_SOURCE_DIR "/scenarios/" x

static int run(char **out, const char *fmt, ...)
{
    char cmd[16384];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    assert_true(n > 0 && (size_t)n < sizeof cmd);
    return tu_run(cmd, out);
}

static void run0(const char *fmt, ...)
{
    char cmd[16384];
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(cmd, sizeof cmd, fmt, ap);
    va_end(ap);
    assert_true(n > 0 && (size_t)n < sizeof cmd);
    char *out = NULL;
    int rc = tu_run(cmd, &out);
    if (rc != 0)
        fprintf(stderr, "command failed (%d): %s\n%s", rc, cmd, out ? out : "");
    free(out);
    assert_int_equal(rc, 0);
}

static char *cat(const char *a, const char *b)
{
    char *r = malloc(strlen(a) + strlen(b) + 1);
    assert_non_null(r);
    strcpy(r, a);
    strcat(r, b);
    return r;
}

static void write_file(const char *dir, const char *name, const char *text)
{
    char *p = cat(dir, name);
    assert_int_equal(tu_write(p, text), 0);
    free(p);
}

static size_t count_lines(const char *s)
{
    size_t n = 0;
    for (; s && *s; s++)
        n += *s == '\n';
    return n;
}

static size_t count_substr(const char *s, const char *what)
{
    size_t n = 0;
    for (const char *p = s; p && (p = strstr(p, what)); p += strlen(what))
        n++;
    return n;
}

/* A scenario over the bundled database: `body` goes after <sampling>. */
static void write_scenario(const char *path, const char *sampling, const char *body)
{
    size_t cap = strlen(body) + 2048;
    char *t = malloc(cap);
    assert_non_null(t);
    snprintf(t, cap,
             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<scenario format=\"1\" name=\"t\">\n"
             "  %s\n"
             "  <object name=\"o\"><model classes=\"crate ball cup\"/><material slot=\"*\"/></object>\n"
             "%s"
             "</scenario>\n",
             sampling, body);
    assert_int_equal(tu_write(path, t), 0);
    free(t);
}

/* --- names that become paths --------------------------------------------- */

/* A split or variant named '.' or '..' (valid tokens) made `sample` write
 * its scenes and manifest into OUT/.. : refused at parse, file:line, exit 2,
 * nothing written. */
static void test_split_names_confined(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *scen = cat(dir, "/s.xml");
    const char *bodies[] = {
        "  <split name=\"..\" samples=\"2\"/>\n  <split name=\"b\" samples=\"2\"/>\n",
        "  <split name=\".\" samples=\"2\"/>\n  <split name=\"b\" samples=\"2\"/>\n",
        "  <variant name=\"..\"><override param=\"o.model\" classes=\"cup\"/></variant>\n",
    };
    const char *what[] = {"split name '..'", "split name '.'", "variant name '..'"};
    for (int k = 0; k < 3; k++) {
        write_scenario(scen, "<sampling samples=\"2\"/>", bodies[k]);
        char *out = NULL;
        assert_int_equal(run(&out, "cd %s && mkdir -p o/out && %s sample s.xml --db %s --out o/out",
                             dir, CLI, DB), 2);
        assert_non_null(strstr(out, what[k]));
        assert_non_null(strstr(out, "s.xml:5: ")); /* the element's line */
        free(out);
        assert_int_equal(run(&out, "cd %s && find o -type f | wc -l", dir), 0);
        assert_string_equal(out, "0\n");
        free(out);
        assert_int_equal(run(&out, "%s check --db %s --scenario %s", CLI, DB, scen), 2);
        assert_non_null(strstr(out, what[k]));
        free(out);
    }
    free(scen);
    tu_rmtree(dir);
    free(dir);
}

/* --- exact resource-cache keys ------------------------------------------- */

/* Two mesh paths sharing their first ~600 characters: the second scene of a
 * batch rendered the first scene's mesh (keys cut at 512 characters).  The
 * images with long paths must equal those with short paths. */
static void test_cache_keys_exact(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char longdir[1024] = "meshes";
    for (int i = 0; i < 3; i++) {
        strcat(longdir, "/");
        for (int k = 0; k < 200; k++)
            strcat(longdir, "d");
    }
    run0("cd %s && cp -R %s db && mkdir -p db/%s && %s sample %s --db db --out s --range 0:2 "
         "--quiet", dir, DB, longdir, CLI, SP_SOURCE_DIR "/tests/fixtures/scenarios/one-object.xml");
    /* scene 0 and 1 use different meshes: copy each under the long folder */
    run0("cd %s && m0=$(sed -n 's/.*<mesh file=\"\\([^\"]*\\)\".*/\\1/p' s/scene_00000000.xml) && "
         "m1=$(sed -n 's/.*<mesh file=\"\\([^\"]*\\)\".*/\\1/p' s/scene_00000001.xml) && "
         "test \"$m0\" != \"$m1\" && mkdir l && cp db/$m0 db/%s/a.spm && cp db/$m1 db/%s/b.spm && "
         "sed \"s#$m0#%s/a.spm#\" s/scene_00000000.xml > l/scene_00000000.xml && "
         "sed \"s#$m1#%s/b.spm#\" s/scene_00000001.xml > l/scene_00000001.xml",
         dir, longdir, longdir, longdir, longdir);
    run0("cd %s && %s render s --db db --out rs --spp 1 --threads 2 --quiet && "
         "%s render l/scene_00000000.xml l/scene_00000001.xml --db db --out rl --spp 1 "
         "--threads 2 --quiet", dir, CLI, CLI);
    run0("cd %s && cmp rs/scene_00000000.png rl/scene_00000000.png && "
         "cmp rs/scene_00000001.png rl/scene_00000001.png && "
         "cmp rs/scene_00000001_instance.png rl/scene_00000001_instance.png && "
         "cmp rs/scene_00000001_class.png rl/scene_00000001_class.png", dir);
    tu_rmtree(dir);
    free(dir);
}

/* --- failed writes -------------------------------------------------------- */

/* A disk that fills up (tests/fault/fault_write.c: writes to regular files
 * fail with ENOSPC after a byte budget), placed inside every output file of
 * a two-scene render in turn: exit 1 with the reason, every file under a
 * final name complete (identical to an unfaulted render), no temporary
 * file left. */
static void test_full_disk(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    run0("cd %s && %s sample %s --db %s --out s --range 0:2 --quiet && "
         "%s render s --db %s --out ref --spp 1 --threads 2 --quiet", dir, CLI,
         SCEN("default.xml"), DB, CLI, DB);
    /* the files in the order they are written */
    const char *suffix[] = {".exr", ".png", "_instance.png", "_class.png", ".json"};
    char names[11][64];
    long sizes[11];
    int nf = 0;
    for (int s = 0; s < 2; s++)
        for (int k = 0; k < 5; k++, nf++)
            snprintf(names[nf], sizeof names[nf], "scene_%08d%s", s, suffix[k]);
    snprintf(names[nf++], sizeof names[0], "coco_instances.json");
    long total = 0;
    for (int i = 0; i < nf; i++) {
        char path[4096];
        snprintf(path, sizeof path, "%s/ref/%s", dir, names[i]);
        struct stat st;
        assert_int_equal(stat(path, &st), 0);
        sizes[i] = (long)st.st_size;
        total += sizes[i];
    }
    long before = 0;
    for (int i = -1; i < nf; i++) {
        /* budget 0, then the middle of each file */
        long budget = i < 0 ? 0 : before + sizes[i] / 2;
        if (i >= 0)
            before += sizes[i];
        char *out = NULL;
        int rc = run(&out,
                     "cd %s && rm -rf o && SP_FAULT_WRITE_BUDGET=%ld LD_PRELOAD=%s "
                     "ASAN_OPTIONS=$ASAN_OPTIONS:verify_asan_link_order=0 "
                     "%s render s --db %s --out o --spp 1 --threads 2 --quiet",
                     dir, budget, SP_FAULT_LIB, CLI, DB);
        if (rc != 1 || !strstr(out, "No space left on device"))
            fprintf(stderr, "budget %ld (in %s): exit %d\n%s", budget,
                    i < 0 ? names[0] : names[i], rc, out);
        assert_int_equal(rc, 1);
        assert_non_null(strstr(out, "No space left on device"));
        free(out);
        /* nothing but complete files: each identical to the reference */
        assert_int_equal(run(&out, "cd %s/o && for f in *; do test -e \"$f\" || continue; "
                                   "cmp -s \"$f\" ../ref/\"$f\" || echo \"bad: $f\"; done",
                             dir), 0);
        if (out[0])
            fprintf(stderr, "budget %ld: %s", budget, out);
        assert_string_equal(out, "");
        free(out);
        /* and the file being written when the disk filled is absent */
        char path[4096];
        snprintf(path, sizeof path, "%s/o/%s", dir, names[i < 0 ? 0 : i]);
        assert_int_not_equal(access(path, F_OK), 0);
    }
    (void)total;
    tu_rmtree(dir);
    free(dir);
}

/* --- an output folder in use ---------------------------------------------- */

/* While another run holds the output folder, `render` refuses it (exit 1,
 * the reason, nothing written); a lock file left by a finished (or killed)
 * run does not block. */
static void test_output_folder_locked(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    run0("cd %s && %s sample %s --db %s --out s --range 0:1 --quiet && mkdir o", dir, CLI,
         SCEN("default.xml"), DB);
    char *lock = cat(dir, "/o/.synthpipe.lock");
    int fd = open(lock, O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    assert_true(fd >= 0);
    assert_int_equal(flock(fd, LOCK_EX | LOCK_NB), 0);
    char *out = NULL;
    assert_int_equal(run(&out, "cd %s && %s render s --db %s --out o --spp 1 --quiet", dir, CLI,
                         DB), 1);
    assert_non_null(strstr(out, "is in use by another synthpipe render"));
    free(out);
    assert_int_equal(run(&out, "cd %s && ls o | wc -l", dir), 0);
    assert_string_equal(out, "0\n");
    free(out);
    close(fd); /* the other run ends: its lock goes with it, the file stays */
    assert_int_equal(access(lock, F_OK), 0);
    assert_int_equal(run(&out, "cd %s && %s render s --db %s --out o --spp 1 --quiet", dir, CLI,
                         DB), 0);
    free(out);
    /* a lock taken by a process that was killed does not block either */
    pid_t child = fork();
    assert_true(child >= 0);
    if (child == 0) {
        int cfd = open(lock, O_RDWR | O_CLOEXEC);
        if (cfd < 0 || flock(cfd, LOCK_EX | LOCK_NB) != 0)
            _exit(3);
        raise(SIGKILL);
        _exit(4);
    }
    int status = 0;
    assert_int_equal(waitpid(child, &status, 0), child);
    assert_true(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
    assert_int_equal(run(&out, "cd %s && %s render s --db %s --out o --spp 1 --quiet", dir, CLI,
                         DB), 0);
    free(out);
    free(lock);
    tu_rmtree(dir);
    free(dir);
}

/* --- counts and sizes that cannot be had ---------------------------------- */

static void put_u32(unsigned char *p, uint32_t v)
{
    p[0] = (unsigned char)v;
    p[1] = (unsigned char)(v >> 8);
    p[2] = (unsigned char)(v >> 16);
    p[3] = (unsigned char)(v >> 24);
}

/* A mesh header claiming 2^28 triangles: `check` refuses it against the
 * file size (short file); a sparse file of the claimed size is refused by
 * `render` before anything is allocated, with the figure. */
static void test_mesh_counts_vs_size(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    run0("cd %s && cp -R %s db && %s sample %s --db db --out s --range 0:1 --quiet", dir, DB, CLI,
         SCEN("default.xml"));
    /* the mesh of scene 0 */
    char *out = NULL;
    assert_int_equal(run(&out, "cd %s && sed -n 's/.*<mesh file=\"\\([^\"]*\\)\".*/\\1/p' "
                               "s/scene_00000000.xml", dir), 0);
    out[strcspn(out, "\n")] = '\0';
    char *mesh = cat(dir, "/db/");
    char *m2 = cat(mesh, out);
    free(mesh);
    mesh = m2;
    free(out);
    unsigned char h[28] = "SPMESH1";
    put_u32(h + 8, 1);
    put_u32(h + 12, 0);
    put_u32(h + 16, 3);
    put_u32(h + 20, 1u << 28);
    put_u32(h + 24, 1);
    FILE *f = fopen(mesh, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(h, 1, sizeof h, f), sizeof h);
    assert_int_equal(fclose(f), 0);
    assert_int_equal(run(&out, "cd %s && %s check --db db", dir, CLI), 2);
    assert_non_null(strstr(out, "truncated: expected 3758096448 bytes, found 28"));
    free(out);
    /* sparse: the size the header claims (28 + 36 + 14 * 2^28) */
    assert_int_equal(truncate(mesh, 28 + 36 + 14 * (off_t)(1u << 28)), 0);
    assert_int_equal(run(&out, "cd %s && %s check --db db", dir, CLI), 0);
    free(out);
    assert_int_equal(run(&out, "cd %s && %s render s --db db --out o --spp 1 --quiet", dir, CLI),
                     1);
    assert_non_null(strstr(out, "268435456 triangles"));
    assert_non_null(strstr(out, "more than the cache budget"));
    free(out);
    free(mesh);
    tu_rmtree(dir);
    free(dir);
}

/* An image whose frame buffers cannot be had is refused up front with the
 * figure (exit 1), before anything is rendered or written. */
static void test_image_memory_refused(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    run0("cd %s && %s sample %s --db %s --out s --range 0:1 --quiet && "
         "sed -i 's/<image width=\"320\" height=\"240\"/<image width=\"60000\" "
         "height=\"50000\"/' s/scene_00000000.xml && grep -q 60000 s/scene_00000000.xml",
         dir, CLI, SCEN("default.xml"), DB);
    char *out = NULL;
    assert_int_equal(run(&out, "cd %s && %s render s --db %s --out o --quiet", dir, CLI, DB), 1);
    assert_non_null(strstr(out, "60000x50000"));
    assert_non_null(strstr(out, "more than this machine's memory"));
    free(out);
    assert_int_equal(run(&out, "cd %s && ls o 2>/dev/null | grep -c scene_", dir), 1);
    free(out);
    tu_rmtree(dir);
    free(dir);
}

/* --- work proportional to a range ------------------------------------------ */

/* `sample --range 0:2` of a scenario of 2^32 - 1 samples and no <order>: the
 * work (and memory) is that of two samples, not of the whole count; and
 * with an <order>, a range is the full render order restricted to it. */
static void test_range_proportional(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *scen = cat(dir, "/big.xml");
    write_scenario(scen, "<sampling samples=\"4294967295\" seed=\"5\"/>", "");
    char *out = NULL;
    assert_int_equal(run(&out, "cd %s && %s sample big.xml --db %s --out o --range 0:2 --quiet && "
                               "ls o | sort | tr '\\n' ' '", dir, CLI, DB), 0);
    assert_string_equal(out, "manifest.xml scene_00000000.xml scene_00000001.xml ");
    free(out);
    assert_int_equal(run(&out, "cd %s && %s sample big.xml --db %s --range 4294967290:4294967295 "
                               "--shard 1/2 --print-vectors | cut -d' ' -f1 | tr '\\n' ' '",
                         dir, CLI, DB), 0);
    assert_string_equal(out, "4294967292 4294967293 4294967294 ");
    free(out);
    /* the same scenes as the same indices of a small scenario */
    write_scenario(scen, "<sampling samples=\"10\" seed=\"5\"/>", "");
    assert_int_equal(run(&out, "cd %s && %s sample big.xml --db %s --out p --range 0:2 --quiet && "
                               "cmp o/scene_00000001.xml p/scene_00000001.xml", dir, CLI, DB), 0);
    free(out);
    /* the whole order of 2^32 - 1 samples with <order> cannot be had: refused
     * up front with the figure */
    write_scenario(scen, "<sampling samples=\"4294967295\" seed=\"5\"/>\n  <order by=\"o.model\"/>",
                   "");
    assert_int_equal(run(&out, "cd %s && %s sample big.xml --db %s --out q --quiet", dir, CLI, DB),
                     1);
    assert_non_null(strstr(out, "4294967295 samples"));
    assert_non_null(strstr(out, "more than this machine's memory"));
    free(out);
    /* with <order>, a range is the full order restricted to the range */
    assert_int_equal(run(&out, "cd %s && %s sample %s --db %s --out a --quiet && "
                               "%s sample %s --db %s --out b --range 10:30 --quiet && "
                               "grep -o 'index=\"[0-9]*\"' a/manifest.xml | tr -dc '0-9\\n' | "
                               "awk '$1 >= 10 && $1 < 30' > a.txt && "
                               "grep -o 'index=\"[0-9]*\"' b/manifest.xml | tr -dc '0-9\\n' > b.txt && "
                               "cmp a.txt b.txt && wc -l < b.txt",
                         dir, CLI, SCEN("default.xml"), DB, CLI, SCEN("default.xml"), DB), 0);
    assert_string_equal(out, "20\n");
    free(out);
    free(scen);
    tu_rmtree(dir);
    free(dir);
}

/* --- duplicates: each reported once, a capped number of reports per file -- */

static char *repeat(const char *fmt, int n)
{
    size_t cap = (size_t)n * (strlen(fmt) + 16) + 1;
    char *s = malloc(cap), *p = s;
    assert_non_null(s);
    *p = '\0';
    for (int i = 0; i < n; i++)
        p += sprintf(p, fmt, 0);
    return s;
}

static void test_duplicates_reported_once(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    char *scen = cat(dir, "/d.xml");
    const char *fmt[] = {
        "  <effect name=\"e%d\" type=\"dirt\"/>\n",
        "  <object name=\"p%d\"><model classes=\"cup\"/><material slot=\"*\"/></object>\n",
        "  <split name=\"s%d\" samples=\"1\"/>\n",
        "  <light name=\"l%d\" type=\"sun\"/>\n",
    };
    const char *what[] = {"effect 'e0' is already defined at line 5",
                          "object 'p0' is already defined at line 5",
                          "split 's0' is already defined at line 5",
                          "light 'l0' is already defined at line 5"};
    for (int k = 0; k < 4; k++) {
        /* 30 copies: 29 reports, each against the first */
        char *body = repeat(fmt[k], 30);
        write_scenario(scen, "<sampling samples=\"4\"/>", body);
        free(body);
        char *out = NULL;
        assert_int_equal(run(&out, "%s check --db %s --scenario %s", CLI, DB, scen), 2);
        if (count_substr(out, what[k]) != 29)
            fprintf(stderr, "%s", out);
        assert_int_equal(count_substr(out, what[k]), 29);
        /* per duplicate: the element, and its parameters (objects) */
        size_t reports = count_substr(out, "already defined");
        assert_int_equal(reports % 29, 0);
        size_t per = reports / 29;
        free(out);
        /* 3000 copies: at most 100 reports for the file, then the rest
         * counted */
        body = repeat(fmt[k], 3000);
        write_scenario(scen, "<sampling samples=\"4\"/>", body);
        free(body);
        assert_int_equal(run(&out, "%s check --db %s --scenario %s", CLI, DB, scen), 2);
        assert_int_equal(count_substr(out, "already defined"), 100);
        char more[64];
        snprintf(more, sizeof more, "d.xml: ... and %zu more problems", 2999 * per - 100);
        if (!strstr(out, more))
            fprintf(stderr, "expected '%s' in:\n%s", more, out);
        assert_non_null(strstr(out, more));
        assert_true(count_lines(out) <= 102);
        free(out);
    }
    free(scen);
    tu_rmtree(dir);
    free(dir);
}

/* --- refusals that already worked ------------------------------------------ */

/* XXE (an external entity) in a scenario, a database file and a scene
 * description; absolute, '..' and URL references in scene descriptions read
 * by `render`; a URL reference in a database. */
static void test_refusals_kept(void **state)
{
    (void)state;
    char *dir = tu_mkdtemp();
    const char *xxe = "<?xml version=\"1.0\"?>\n<!DOCTYPE scenario [\n"
                      "  <!ENTITY x SYSTEM \"file:///etc/passwd\">\n]>\n"
                      "<scenario format=\"1\" name=\"&x;\"><sampling samples=\"1\"/></scenario>\n";
    write_file(dir, "/xxe.xml", xxe);
    char *out = NULL;
    assert_int_equal(run(&out, "cd %s && %s check --db %s --scenario xxe.xml", dir, CLI, DB), 2);
    assert_non_null(strstr(out, "xxe.xml:"));
    assert_null(strstr(out, "root:"));
    free(out);
    run0("cd %s && cp -R %s db && f=$(ls db/materials/*.xml | head -1) && "
         "{ head -1 $f; echo '<!DOCTYPE material [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>'; "
         "tail -n +2 $f; } > x && mv x $f", dir, DB);
    assert_int_equal(run(&out, "cd %s && %s check --db db", dir, CLI), 2);
    assert_null(strstr(out, "root:"));
    free(out);
    /* a URL reference in a database */
    run0("cd %s && rm -rf db && cp -R %s db && f=$(grep -l '<texture' db/materials/*.xml | "
         "head -1) && sed -i 's#file=\"textures/#file=\"http://example.com/#' $f", dir, DB);
    assert_int_equal(run(&out, "cd %s && %s check --db db", dir, CLI), 2);
    assert_non_null(strstr(out, "URLs and drive letters are not allowed"));
    free(out);
    /* scene descriptions: XXE, and references leaving the database */
    run0("cd %s && %s sample %s --db %s --out s --range 0:1 --quiet", dir, CLI,
         SCEN("default.xml"), DB);
    const char *bad[][2] = {
        {"s#<mesh file=\"[^\"]*\"#<mesh file=\"/etc/passwd\"#", "absolute paths are not allowed"},
        {"s#<mesh file=\"[^\"]*\"#<mesh file=\"meshes/../../x.spm\"#", "'..' is not allowed"},
        {"s#<mesh file=\"[^\"]*\"#<mesh file=\"http://example.com/x.spm\"#",
         "URLs and drive letters are not allowed"},
        {"s#file=\"hdri/#file=\"/tmp/#", "absolute paths are not allowed"},
        {"1a <!DOCTYPE scene [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>", ".xml:"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof *bad; i++) {
        run0("cd %s && sed '%s' s/scene_00000000.xml > bad.xml && ! cmp -s bad.xml "
             "s/scene_00000000.xml", dir, bad[i][0]);
        assert_int_equal(run(&out, "cd %s && %s render bad.xml --db %s --out o%zu --quiet", dir, CLI,
                             DB, i), 2);
        if (!strstr(out, bad[i][1]))
            fprintf(stderr, "%s", out);
        assert_non_null(strstr(out, bad[i][1]));
        free(out);
        assert_int_equal(run(&out, "cd %s && ls o%zu 2>/dev/null | grep -c scene_", dir, i), 1);
        free(out);
    }
    tu_rmtree(dir);
    free(dir);
}

int main(int argc, char **argv)
{
    /* a test name (pattern) as argument runs that test only */
    if (argc > 1)
        cmocka_set_test_filter(argv[1]);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_split_names_confined),
        cmocka_unit_test(test_cache_keys_exact),
        cmocka_unit_test(test_full_disk),
        cmocka_unit_test(test_output_folder_locked),
        cmocka_unit_test(test_mesh_counts_vs_size),
        cmocka_unit_test(test_image_memory_refused),
        cmocka_unit_test(test_range_proportional),
        cmocka_unit_test(test_duplicates_reported_once),
        cmocka_unit_test(test_refusals_kept),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

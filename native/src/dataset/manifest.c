/*
 * manifest.c - output folders of scene sampling: scene files and manifests
 * (synthpipe/manifest.h, docs/format-scene.md "Manifests").
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "synthpipe/manifest.h"

typedef struct manifest_entry {
    uint64_t index;
    char *file;    /* as listed */
    char *path;    /* dir/file */
} manifest_entry;

struct sp_manifest {
    char *dir;
    char *scenario, *split, *variant;
    uint64_t samples;
    uint32_t dimensions;
    int has_range, has_shard;
    uint64_t range_first, range_end, shard_index, shard_count;
    manifest_entry *entries;
    size_t count, capacity;
};

static sp_status push(sp_manifest *m, uint64_t index, const char *file, const char *path)
{
    if (sp__grow((void **)&m->entries, &m->capacity, m->count + 1, sizeof *m->entries) != SP_OK)
        return SP_ERROR_OUT_OF_MEMORY;
    manifest_entry *e = &m->entries[m->count];
    e->index = index;
    e->file = sp__strdup(file);
    e->path = path ? sp__strdup(path) : sp__path_join(m->dir, file);
    if (!e->file || !e->path) {
        free(e->file);
        free(e->path);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    m->count++;
    return SP_OK;
}

void sp_manifest_free(sp_manifest *m)
{
    if (!m)
        return;
    for (size_t i = 0; i < m->count; i++) {
        free(m->entries[i].file);
        free(m->entries[i].path);
    }
    free(m->entries);
    free(m->dir);
    free(m->scenario);
    free(m->split);
    free(m->variant);
    free(m);
}

static int dup_opt(char **dst, const char *s)
{
    if (!s)
        return 0;
    *dst = sp__strdup(s);
    return *dst ? 0 : -1;
}

sp_status sp_manifest_create(const char *dir, const char *scenario, const char *split,
                             const char *variant, uint64_t samples, uint32_t dimensions,
                             sp_diagnostics *diag, sp_manifest **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (!dir || !scenario)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_manifest *m = calloc(1, sizeof *m);
    if (!m || dup_opt(&m->dir, dir) || dup_opt(&m->scenario, scenario) ||
        dup_opt(&m->split, split) || dup_opt(&m->variant, variant)) {
        sp_manifest_free(m);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    m->samples = samples;
    m->dimensions = dimensions;
    sp_status st = sp__mkdirs(dir);
    if (st != SP_OK) {
        sp__diag_addf(diag, dir, 0, "cannot create the folder: %s", strerror(errno));
        sp_manifest_free(m);
        return st;
    }
    *out = m;
    return SP_OK;
}

sp_status sp_manifest_set_range(sp_manifest *m, uint64_t first, uint64_t end)
{
    if (!m || first > end)
        return SP_ERROR_INVALID_ARGUMENT;
    m->has_range = 1;
    m->range_first = first;
    m->range_end = end;
    return SP_OK;
}

sp_status sp_manifest_set_shard(sp_manifest *m, uint64_t index, uint64_t count)
{
    if (!m || count == 0 || index >= count)
        return SP_ERROR_INVALID_ARGUMENT;
    m->has_shard = 1;
    m->shard_index = index;
    m->shard_count = count;
    return SP_OK;
}

static sp_status write_atomic(const char *path, const char *data, size_t len,
                              sp_diagnostics *diag)
{
    sp_status st = sp__write_file_atomic(path, data, len);
    if (st != SP_OK)
        sp__diag_addf(diag, path, 0, "cannot write: %s", strerror(errno));
    return st;
}

sp_status sp_manifest_add_scene(sp_manifest *m, sp_scene *scene, sp_diagnostics *diag)
{
    if (!m || !scene)
        return SP_ERROR_INVALID_ARGUMENT;
    const char *xml;
    size_t len;
    sp_status st = sp_scene_xml(scene, &xml, &len);
    if (st != SP_OK)
        return st;
    char name[40];
    uint64_t index = sp_scene_index(scene);
    snprintf(name, sizeof name, "scene_%08llu.xml", (unsigned long long)index);
    char *path = sp__path_join(m->dir, name);
    if (!path)
        return SP_ERROR_OUT_OF_MEMORY;
    st = write_atomic(path, xml, len, diag);
    if (st == SP_OK)
        st = push(m, index, name, path);
    free(path);
    return st;
}

sp_status sp_manifest_write(const sp_manifest *m, const char *file_name, sp_diagnostics *diag)
{
    if (!m || !file_name || !*file_name || strchr(file_name, '/'))
        return SP_ERROR_INVALID_ARGUMENT;
    sp__buf b = {0};
    sp__buf_puts(&b, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<manifest format=\"1\"");
    sp__buf_puts(&b, " scenario=\"");
    sp__buf_xml_escaped(&b, m->scenario ? m->scenario : "");
    sp__buf_puts(&b, "\"");
    if (m->split) {
        sp__buf_puts(&b, " split=\"");
        sp__buf_xml_escaped(&b, m->split);
        sp__buf_puts(&b, "\"");
    }
    if (m->variant) {
        sp__buf_puts(&b, " variant=\"");
        sp__buf_xml_escaped(&b, m->variant);
        sp__buf_puts(&b, "\"");
    }
    sp__buf_printf(&b, " samples=\"%llu\" dimensions=\"%u\"", (unsigned long long)m->samples,
                   m->dimensions);
    if (m->has_range)
        sp__buf_printf(&b, " range=\"%llu:%llu\"", (unsigned long long)m->range_first,
                       (unsigned long long)m->range_end);
    if (m->has_shard)
        sp__buf_printf(&b, " shard=\"%llu/%llu\"", (unsigned long long)m->shard_index,
                       (unsigned long long)m->shard_count);
    sp__buf_puts(&b, ">\n");
    for (size_t i = 0; i < m->count; i++) {
        sp__buf_printf(&b, "  <scene index=\"%llu\" file=\"", (unsigned long long)m->entries[i].index);
        sp__buf_xml_escaped(&b, m->entries[i].file);
        sp__buf_puts(&b, "\"/>\n");
    }
    sp__buf_puts(&b, "</manifest>\n");
    sp_status st = SP_OK;
    char *path = NULL;
    if (b.failed || !(path = sp__path_join(m->dir, file_name)))
        st = SP_ERROR_OUT_OF_MEMORY;
    else
        st = write_atomic(path, b.data, b.len, diag);
    free(path);
    sp__buf_free(&b);
    return st;
}

/* The folder part of path ("." when it has none). */
static char *dir_of(const char *path)
{
    const char *slash = strrchr(path, '/');
    if (!slash)
        return sp__strdup(".");
    if (slash == path)
        return sp__strdup("/");
    return sp__strndup(path, (size_t)(slash - path));
}

static int parse_u64(const char *s, uint64_t *out)
{
    int64_t v;
    if (!s || sp__parse_int64(s, &v) != 0 || v < 0)
        return -1;
    *out = (uint64_t)v;
    return 0;
}

static int parse_pair(const char *s, char sep, uint64_t *a, uint64_t *b)
{
    const char *p = s ? strchr(s, sep) : NULL;
    if (!p)
        return -1;
    char *first = sp__strndup(s, (size_t)(p - s));
    int rc = first && parse_u64(first, a) == 0 && parse_u64(p + 1, b) == 0 ? 0 : -1;
    free(first);
    return rc;
}

/* Read the manifest at path into m (header when m has none yet, entries
 * appended).  m->dir is the folder. */
static sp_status read_into(sp_manifest *m, const char *path, sp_diagnostics *diag)
{
    struct _xmlDoc *doc = sp__xml_read(path, diag);
    if (!doc)
        return SP_ERROR_INVALID_INPUT;
    if (sp__xml_validate(doc, "manifest", path, diag) != 0) {
        sp__xml_free(doc);
        return SP_ERROR_INVALID_INPUT;
    }
    sp_status st = SP_OK;
    struct _xmlNode *root = sp__xml_root(doc);
    if (!m->scenario) {
        m->scenario = sp__xml_attr(root, "scenario");
        m->split = sp__xml_attr(root, "split");
        m->variant = sp__xml_attr(root, "variant");
        char *v = sp__xml_attr(root, "samples");
        char *dims = sp__xml_attr(root, "dimensions");
        char *range = sp__xml_attr(root, "range");
        char *shard = sp__xml_attr(root, "shard");
        uint64_t d = 0;
        /* the schema checked the forms */
        if (!m->scenario || parse_u64(v, &m->samples) != 0 || parse_u64(dims, &d) != 0 ||
            d > UINT32_MAX)
            st = SP_ERROR_OUT_OF_MEMORY;
        m->dimensions = (uint32_t)d;
        if (range) {
            m->has_range = 1;
            parse_pair(range, ':', &m->range_first, &m->range_end);
        }
        if (shard) {
            m->has_shard = 1;
            parse_pair(shard, '/', &m->shard_index, &m->shard_count);
        }
        free(v);
        free(dims);
        free(range);
        free(shard);
    }
    for (struct _xmlNode *c = sp__xml_first_child(root); c && st == SP_OK; c = sp__xml_next(c)) {
        char *file = sp__xml_attr(c, "file");
        char *index = sp__xml_attr(c, "index");
        const char *why = "missing";
        char *full = NULL;
        uint64_t idx = 0;
        if (!file || sp__path_inside(m->dir, file, &full, &why) != 0) {
            sp__diag_addf(diag, path, sp__xml_line(c), "scene file '%s': %s", file ? file : "",
                          why);
            st = SP_ERROR_INVALID_INPUT;
        } else if (parse_u64(index, &idx) != 0) {
            sp__diag_addf(diag, path, sp__xml_line(c), "scene index '%s' is out of range",
                          index ? index : "");
            st = SP_ERROR_INVALID_INPUT;
        } else {
            st = push(m, idx, file, full);
        }
        free(full);
        free(file);
        free(index);
    }
    sp__xml_free(doc);
    return st;
}

sp_status sp_manifest_read(const char *path, sp_diagnostics *diag, sp_manifest **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (!path || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    sp_manifest *m = calloc(1, sizeof *m);
    if (!m || !(m->dir = dir_of(path))) {
        sp_manifest_free(m);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    sp_status st = read_into(m, path, diag);
    if (st != SP_OK) {
        sp_manifest_free(m);
        return st;
    }
    *out = m;
    return SP_OK;
}

/* The sample index of a file name scene_NNNNNNNN.xml (0 when it is not one). */
static uint64_t index_of_name(const char *name)
{
    uint64_t v = 0;
    const char *s = name + 6;
    size_t n = strspn(s, "0123456789");
    if (n == 0 || n > 19 || strcmp(s + n, ".xml") != 0)
        return 0;
    for (size_t i = 0; i < n; i++)
        v = v * 10 + (uint64_t)(s[i] - '0');
    return v;
}

sp_status sp_manifest_read_folder(const char *dir, sp_diagnostics *diag, sp_manifest **out)
{
    if (!out)
        return SP_ERROR_INVALID_ARGUMENT;
    *out = NULL;
    if (!dir || !diag)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!sp__dir_exists(dir)) {
        sp__diag_addf(diag, dir, 0, "no such folder");
        return SP_ERROR_INVALID_INPUT;
    }
    sp_manifest *m = calloc(1, sizeof *m);
    if (!m || !(m->dir = sp__strdup(dir))) {
        sp_manifest_free(m);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    sp__strlist names = {0};
    sp_status st = sp__list_dir(dir, ".xml", &names);
    int found = 0;
    for (size_t i = 0; i < names.count && st == SP_OK; i++) {
        if (strncmp(names.items[i], "manifest", 8) != 0)
            continue;
        found = 1;
        char *path = sp__path_join(dir, names.items[i]);
        st = path ? read_into(m, path, diag) : SP_ERROR_OUT_OF_MEMORY;
        free(path);
    }
    if (!found)
        for (size_t i = 0; i < names.count && st == SP_OK; i++)
            if (strncmp(names.items[i], "scene_", 6) == 0)
                st = push(m, index_of_name(names.items[i]), names.items[i], NULL);
    sp__strlist_free(&names);
    if (st != SP_OK) {
        sp_manifest_free(m);
        return st;
    }
    *out = m;
    return SP_OK;
}

const char *sp_manifest_dir(const sp_manifest *m) { return m ? m->dir : NULL; }
const char *sp_manifest_scenario(const sp_manifest *m) { return m ? m->scenario : NULL; }
const char *sp_manifest_split(const sp_manifest *m) { return m ? m->split : NULL; }
const char *sp_manifest_variant(const sp_manifest *m) { return m ? m->variant : NULL; }
uint64_t sp_manifest_samples(const sp_manifest *m) { return m ? m->samples : 0; }
uint32_t sp_manifest_dimensions(const sp_manifest *m) { return m ? m->dimensions : 0; }

int sp_manifest_range(const sp_manifest *m, uint64_t *first, uint64_t *end)
{
    if (!m || !m->has_range)
        return 0;
    if (first)
        *first = m->range_first;
    if (end)
        *end = m->range_end;
    return 1;
}

int sp_manifest_shard(const sp_manifest *m, uint64_t *index, uint64_t *count)
{
    if (!m || !m->has_shard)
        return 0;
    if (index)
        *index = m->shard_index;
    if (count)
        *count = m->shard_count;
    return 1;
}

size_t sp_manifest_scene_count(const sp_manifest *m) { return m ? m->count : 0; }

uint64_t sp_manifest_scene_index(const sp_manifest *m, size_t i)
{
    return m && i < m->count ? m->entries[i].index : 0;
}

const char *sp_manifest_scene_file(const sp_manifest *m, size_t i)
{
    return m && i < m->count ? m->entries[i].file : NULL;
}

const char *sp_manifest_scene_path(const sp_manifest *m, size_t i)
{
    return m && i < m->count ? m->entries[i].path : NULL;
}

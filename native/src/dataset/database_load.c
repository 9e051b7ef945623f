/* database_load.c - the loader helpers every item kind of the database
 * uses (database_internal.h). */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dataset/database_internal.h"
#include "dataset/effect_types.h"
#include "base/spm.h"

void sp__db_report(loader *L, const char *file, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *msg = sp__vasprintf(fmt, ap);
    va_end(ap);
    L->errors++;
    if (!msg || sp_diagnostics_add(L->diag, file, line, msg) != SP_OK)
        L->oom = 1;
    free(msg);
}

char *sp__db_strdup(loader *L, const char *s)
{
    size_t n = strlen(s);
    char *r = sp__db_alloc(L->db, n + 1);
    if (!r) {
        L->oom = 1;
        return NULL;
    }
    memcpy(r, s, n + 1);
    return r;
}

/* Attribute `name` copied into the arena, or NULL when absent. */
char *sp__db_attr(loader *L, xml_node *node, const char *name)
{
    char *v = sp__xml_attr(node, name);
    if (!v)
        return NULL;
    char *r = sp__db_strdup(L, v);
    free(v);
    return r;
}

/* Copy the strings of list into a new arena array. */
static const char *const *arena_list(loader *L, const sp__strlist *list)
{
    if (list->count == 0)
        return NULL;
    if (list->count > SIZE_MAX / sizeof(char *)) {
        L->oom = 1;
        return NULL;
    }
    const char **a = sp__db_alloc(L->db, list->count * sizeof *a);
    if (!a) {
        L->oom = 1;
        return NULL;
    }
    for (size_t i = 0; i < list->count; i++)
        a[i] = sp__db_strdup(L, list->items[i]);
    return a;
}

/* The tokens of attribute `name` into *list (empty when absent).  1 when
 * present, 0 when absent. */
static int split_attr(loader *L, xml_node *node, const char *name, sp__strlist *list)
{
    char *text = sp__xml_attr(node, name);
    if (!text)
        return 0;
    if (sp__strlist_split(list, text) != SP_OK)
        L->oom = 1;
    free(text);
    return 1;
}

/* A token list attribute ("tags", "targets"): sorted, unique, in the arena.
 * Returns 1 when present, 0 when absent.  When written is not NULL it gets
 * the tokens as written, de-duplicated, joined with ", " (for messages). */
int sp__db_list(loader *L, xml_node *node, const char *name,
                   const char *const **items, size_t *count, char **written)
{
    *items = NULL;
    *count = 0;
    if (written)
        *written = NULL;
    sp__strlist list = {0};
    if (!split_attr(L, node, name, &list))
        return 0;
    if (written) {
        sp__buf b = {0};
        for (size_t i = 0; i < list.count; i++) {
            int seen = 0;
            for (size_t j = 0; j < i && !seen; j++)
                seen = strcmp(list.items[i], list.items[j]) == 0;
            if (seen)
                continue;
            if (b.len)
                sp__buf_puts(&b, ", ");
            sp__buf_puts(&b, list.items[i]);
        }
        if (b.failed)
            L->oom = 1;
        *written = sp__db_strdup(L, b.data ? b.data : "");
        sp__buf_free(&b);
    }
    sp__strlist_sort_unique(&list);
    *items = arena_list(L, &list);
    *count = *items ? list.count : 0;
    sp__strlist_free(&list);
    return 1;
}

unsigned sp__db_pools(loader *L, xml_node *node)
{
    sp__strlist list = {0};
    if (!split_attr(L, node, "pool", &list))
        return SP_POOL_ALL;
    unsigned pools = 0;
    for (size_t i = 0; i < list.count; i++) {
        const char *p = list.items[i];
        if (strcmp(p, "train") == 0)
            pools |= SP_POOL_TRAIN;
        else if (strcmp(p, "val") == 0)
            pools |= SP_POOL_VAL;
        else if (strcmp(p, "test") == 0)
            pools |= SP_POOL_TEST;
    }
    sp__strlist_free(&list);
    return pools ? pools : SP_POOL_ALL;
}

/* An effect list attribute ("dirt rust"): its SP_EFFECT_* bits.  Unknown
 * names are reported at the node's line.  Returns 1 when present, 0 when
 * absent (*bits = 0). */
int sp__db_effects(loader *L, const char *file, xml_node *node,
                      const char *attr, unsigned *bits)
{
    *bits = 0;
    sp__strlist list = {0};
    if (!split_attr(L, node, attr, &list))
        return 0;
    for (size_t i = 0; i < list.count; i++) {
        sp__effect_type t;
        if (sp__effect_type_parse(list.items[i], &t) == 0)
            *bits |= 1u << t;
        else
            sp__db_report(L, file, sp__xml_line(node),
                          "<%s %s>: unknown effect '%s' (the effects are dirt, rust, "
                          "scratches and icing)", sp__xml_name(node), attr,
                          list.items[i]);
    }
    sp__strlist_free(&list);
    return 1;
}

static int in_range(double v, range_kind r)
{
    switch (r) {
    case RANGE_ANY: return 1;
    case RANGE_UNIT: return v >= 0.0 && v <= 1.0;
    case RANGE_NONNEG: return v >= 0.0;
    case RANGE_AT_LEAST_1: return v >= 1.0;
    case RANGE_POSITIVE: return v > 0.0;
    case RANGE_NONZERO: return v != 0.0;
    }
    return 0;
}

static const char *range_text(range_kind r, size_t n)
{
    switch (r) {
    case RANGE_ANY: return "";
    case RANGE_UNIT: return n > 1 ? "every component must be between 0 and 1"
                                  : "must be between 0 and 1";
    case RANGE_NONNEG: return n > 1 ? "every component must be >= 0"
                                    : "must be >= 0";
    case RANGE_AT_LEAST_1: return "must be >= 1";
    case RANGE_POSITIVE: return n > 1 ? "every component must be > 0"
                                      : "must be > 0";
    case RANGE_NONZERO: return n > 1 ? "no component may be 0"
                                     : "must not be 0";
    }
    return "";
}

/* Attribute `attr` of node as n numbers (n <= 3) in range r, into out.
 * Returns 1 when read, 0 when absent (out unchanged), -1 after reporting a
 * problem. */
int sp__db_numbers(loader *L, const char *file, xml_node *node,
                          const char *attr, size_t n, range_kind r, float *out)
{
    char *text = sp__xml_attr(node, attr);
    if (!text)
        return 0;
    double v[3];
    int rc = 1;
    int line = sp__xml_line(node);
    const char *el = sp__xml_name(node);
    if (sp__parse_doubles(text, v, n) != 0) {
        sp__db_report(L, file, line, "<%s> %s '%s' is not %s", el, attr, text,
                      n == 1 ? "a finite number" : "a list of finite numbers");
        rc = -1;
    } else {
        for (size_t i = 0; i < n && rc == 1; i++) {
            if (fabs(v[i]) > FLT_MAX) {
                sp__db_report(L, file, line, "<%s> %s '%s' is too large", el, attr,
                              text);
                rc = -1;
            } else if (!in_range(v[i], r)) {
                sp__db_report(L, file, line, "<%s> %s '%s' is out of range: %s", el,
                              attr, text, range_text(r, n));
                rc = -1;
            }
        }
        if (rc == 1)
            for (size_t i = 0; i < n; i++)
                out[i] = (float)v[i];
    }
    free(text);
    return rc;
}

/* Check a file reference of an input file: inside the folder and existing.
 * what: "texture file", "mesh file", ...  0 when fine. */
int sp__db_check_file(loader *L, const char *file, int line,
                             const char *what, const char *rel)
{
    const char *why = NULL;
    char *full = NULL;
    if (sp__path_inside(L->db->dir, rel, &full, &why) != 0) {
        sp__db_report(L, file, line, "%s '%s': %s", what, rel, why);
        return -1;
    }
    int exists = full && sp__path_exists(full);
    if (!exists) {
        free(full);
        sp__db_report(L, file, line, "%s '%s' does not exist in the database folder",
                      what, rel);
        return -1;
    }
    /* A mesh's header is checked against its file size here already, so
     * that a header claiming more than the file holds fails the check, not
     * the render (the loader checks it again before allocating). */
    int rc = 0;
    if (strcmp(what, "mesh file") == 0) {
        FILE *f = fopen(full, "rb");
        int e = errno;
        char *bad = NULL;
        sp__spm_header h;
        sp_status st = f ? sp__spm_read_header(f, UINT32_MAX, &h, &bad) : SP_ERROR_IO;
        if (st != SP_OK) {
            sp__db_report(L, file, line, "%s '%s': %s", what, rel,
                          bad ? bad : f ? sp_status_string(st) : strerror(e));
            rc = -1;
        }
        free(bad);
        if (f)
            fclose(f);
    }
    free(full);
    return rc;
}

sp_status sp__db_push(void **items, size_t *count, size_t *capacity,
                             size_t size)
{
    sp_status st = sp__grow(items, capacity, *count + 1, size);
    if (st != SP_OK)
        return st;
    memset((char *)*items + *count * size, 0, size);
    (*count)++;
    return SP_OK;
}

/* Read and validate one file.  expected: the root element it must have;
 * folder: for the message.  NULL after reporting. */
struct _xmlDoc *sp__db_open_file(loader *L, const char *path,
                                        const char *expected, const char *folder)
{
    struct _xmlDoc *doc = sp__xml_read(path, L->diag);
    if (!doc) {
        L->errors++;
        return NULL;
    }
    xml_node *root = sp__xml_root(doc);
    if (!sp__xml_is(root, expected)) {
        sp__db_report(L, path, sp__xml_line(root),
                      "expected a <%s> root element in %s, found <%s>", expected,
                      folder, sp__xml_name(root));
        sp__xml_free(doc);
        return NULL;
    }
    if (sp__xml_validate(doc, "database", path, L->diag) != 0) {
        L->errors++;
        sp__xml_free(doc);
        return NULL;
    }
    return doc;
}

/* Attribute attr of node as one finite double in range r.  1 when read, 0
 * when absent (out unchanged), -1 after reporting. */
int sp__db_double(loader *L, const char *file, xml_node *node, const char *attr,
                         range_kind r, double *out)
{
    char *text = sp__xml_attr(node, attr);
    if (!text)
        return 0;
    double v;
    int rc = 1;
    if (sp__parse_double(text, &v) != 0) {
        sp__db_report(L, file, sp__xml_line(node), "<%s> %s '%s' is not a finite number",
                      sp__xml_name(node), attr, text);
        rc = -1;
    } else if (!in_range(v, r)) {
        sp__db_report(L, file, sp__xml_line(node), "<%s> %s '%s' is out of range: %s",
                      sp__xml_name(node), attr, text, range_text(r, 1));
        rc = -1;
    } else {
        *out = v;
    }
    free(text);
    return rc;
}

/* A file reference attribute, checked (inside the folder, existing); the
 * arena copy or NULL after reporting (or when absent and !required). */
const char *sp__db_file(loader *L, const char *file, xml_node *node, const char *attr,
                               const char *what)
{
    char *ref = sp__db_attr(L, node, attr);
    if (!ref)
        return NULL;
    return sp__db_check_file(L, file, sp__xml_line(node), what, ref) == 0 ? ref : NULL;
}

/* The part of a path after its last '/'. */
const char *sp__db_base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* A field of an item at offset. */
static const char *str_at(const void *item, size_t offset)
{
    const char *v;
    memcpy(&v, (const char *)item + offset, sizeof v);
    return v;
}
static void set_str(void *item, size_t offset, const char *v)
{
    memcpy((char *)item + offset, &v, sizeof v);
}
static int line_at(const sp__db_kind *k, const void *item)
{
    int v;
    memcpy(&v, (const char *)item + k->offset_line, sizeof v);
    return v;
}

void *sp__db_items(const sp_database *db, const sp__db_array *list)
{
    void *v;
    memcpy(&v, (const char *)db + list->offset_items, sizeof v);
    return v;
}

size_t sp__db_count(const sp_database *db, const sp__db_array *list)
{
    size_t v;
    memcpy(&v, (const char *)db + list->offset_count, sizeof v);
    return v;
}

void sp__db_read_item(loader *L, const sp__db_kind *k, const char *path)
{
    struct _xmlDoc *doc = sp__db_open_file(L, path, k->what, k->in);
    if (!doc) {
        if (k->slots_depend)
            L->materials_ok = 0;
        return;
    }
    char *db = (char *)L->db;
    void **items = (void **)(db + k->array.offset_items);
    size_t *count = (size_t *)(db + k->array.offset_count);
    size_t *capacity = (size_t *)(db + k->array.offset_capacity);
    if (sp__db_push(items, count, capacity, k->array.size) != SP_OK) {
        L->oom = 1;
        sp__xml_free(doc);
        return;
    }
    char *item = (char *)*items + (*count - 1) * k->array.size;
    xml_node *root = sp__xml_root(doc);
    int line = sp__xml_line(root);
    set_str(item, k->offset_file, path);
    memcpy(item + k->offset_line, &line, sizeof line);
    const char *id = sp__db_attr(L, root, "id");
    set_str(item, k->array.offset_key, id);
    const char *name = id ? sp__db_attr(L, root, "name") : NULL;
    set_str(item, k->offset_name, name ? name : id);
    if (!id || k->read(L, path, root, item) != 0)
        (*count)--; /* only under OOM: the schema requires the id */
    sp__xml_free(doc);
}

void sp__db_sort_unique(loader *L, const sp__db_kind *k)
{
    size_t *count = (size_t *)((char *)L->db + k->array.offset_count);
    size_t size = k->array.size, key = k->array.offset_key, file = k->offset_file;
    if (*count < 2)
        return;
    char *base = sp__db_items(L->db, &k->array);
    qsort(base, *count, size, k->cmp);
    size_t w = 1, first = 0;
    for (size_t r = 1; r < *count; r++) {
        const void *it = base + r * size;
        const void *f = base + first * size;
        if (strcmp(str_at(it, key), str_at(f, key)) == 0) {
            sp__db_report(L, str_at(it, file), line_at(k, it),
                                 "%s id '%s' is already defined at %s:%d", k->what,
                                 str_at(it, key), sp__db_base_name(str_at(f, file)),
                                 line_at(k, f));
            continue;
        }
        first = r;
        if (w != r)
            memcpy(base + w * size, it, size);
        w++;
    }
    *count = w;
}

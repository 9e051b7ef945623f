/*
 * database.c - reading and validating a materials database folder
 * (docs/format-database.md, docs/schemas/database.rng).
 *
 * Reading order, which is also the order of the diagnostics:
 *   1. database.xml (format, name, classes, meta); classes are then sorted by
 *      name;
 *   2. materials/ *.xml, files in byte-wise name order; then the materials are
 *      sorted by id and duplicate ids reported;
 *   3. models/ *.xml, each checked against the classes and the materials as
 *      soon as it is read (unknown class, missing fixed material, slots
 *      without any candidate); then sorted by id, duplicates reported;
 *   4. environments/ *.xml; sorted by id, duplicates reported.
 * Every file is parsed with sp__xml_read (no DTD, no entities) and validated
 * against the embedded "database" schema before its semantic checks.  A file
 * that fails to parse or validate is skipped, and the checks that would
 * depend on it (class references when database.xml is unusable; fixed
 * materials and candidate checks when a material file is unusable) are left
 * out, so that one mistake does not produce a cascade of follow-on errors.
 *
 * Memory: every string and array handed out lives in an arena owned by the
 * database, so an item that fails half-way needs no clean-up of its own.
 */
#define _POSIX_C_SOURCE 200809L
#include <errno.h>
#include <float.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

#include "synthpipe/database.h"
#include "synthpipe/kitti.h"
#include "dataset/effect_types.h"
#include "dataset/graph.h"
#include "base/internal.h"
#include "base/spm.h"

_Static_assert(SP_EFFECT_DIRT == 1u << SP__EFFECT_DIRT &&
                   SP_EFFECT_RUST == 1u << SP__EFFECT_RUST &&
                   SP_EFFECT_SCRATCHES == 1u << SP__EFFECT_SCRATCHES &&
                   SP_EFFECT_ICING == 1u << SP__EFFECT_ICING &&
                   SP_EFFECT_ALL == (1u << SP__EFFECT_COUNT) - 1,
               "SP_EFFECT_* bits follow sp__effect_type");

typedef struct _xmlNode xml_node;

/* ---------------------------------------------------------------------- */
/* The database and its arena                                             */

typedef struct arena_chunk {
    struct arena_chunk *next;
    size_t used, size;
    max_align_t data[];
} arena_chunk;

struct sp_database {
    char *dir;
    char *name;
    sp_meta_entry *meta;
    size_t meta_count, meta_capacity;
    sp_class_info *classes;
    size_t class_count, class_capacity;
    sp_material_info *materials;
    size_t material_count, material_capacity;
    sp_model_info *models;
    size_t model_count, model_capacity;
    sp_environment_info *environments;
    size_t environment_count, environment_capacity;
    sp_background_info *backgrounds;
    size_t background_count, background_capacity;
    sp__graph **graphs;         /* every graph read (owned), in reading order */
    size_t graph_count, graph_capacity;
    arena_chunk *arena;
};

#define ARENA_CHUNK_SIZE 65536u

/* Zeroed, aligned memory that lives as long as the database; NULL on OOM. */
static void *arena_alloc(sp_database *db, size_t n)
{
    const size_t align = _Alignof(max_align_t);
    if (n == 0)
        n = 1;
    if (n > SIZE_MAX - align - sizeof(arena_chunk))
        return NULL;
    n = (n + align - 1) / align * align;
    arena_chunk *c = db->arena;
    if (!c || c->size - c->used < n) {
        size_t size = n > ARENA_CHUNK_SIZE ? n : ARENA_CHUNK_SIZE;
        c = malloc(sizeof *c + size);
        if (!c)
            return NULL;
        c->size = size;
        c->used = 0;
        if (db->arena && n > ARENA_CHUNK_SIZE) {
            /* A large block: keep filling the current chunk afterwards. */
            c->next = db->arena->next;
            db->arena->next = c;
        } else {
            c->next = db->arena;
            db->arena = c;
        }
    }
    void *p = (char *)c->data + c->used;
    c->used += n;
    memset(p, 0, n);
    return p;
}

void sp_database_free(sp_database *db)
{
    if (!db)
        return;
    arena_chunk *c = db->arena;
    while (c) {
        arena_chunk *next = c->next;
        free(c);
        c = next;
    }
    for (size_t i = 0; i < db->graph_count; i++)
        sp__graph_free(db->graphs[i]);
    free(db->graphs);
    free(db->dir);
    free(db->meta);
    free(db->classes);
    free(db->materials);
    free(db->models);
    free(db->environments);
    free(db->backgrounds);
    free(db);
}

/* ---------------------------------------------------------------------- */
/* Loader state and helpers                                               */

typedef struct loader {
    sp_database *db;
    sp_diagnostics *diag;
    int errors;        /* problems reported so far */
    int oom;           /* an allocation failed */
    int classes_ok;    /* database.xml was usable: class references are checked */
    int materials_ok;  /* every material file was usable: slots are checked */
} loader;

static void report(loader *L, const char *file, int line, const char *fmt, ...)
    SP__PRINTF(4, 5);

static void report(loader *L, const char *file, int line, const char *fmt, ...)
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

static char *arena_strdup(loader *L, const char *s)
{
    size_t n = strlen(s);
    char *r = arena_alloc(L->db, n + 1);
    if (!r) {
        L->oom = 1;
        return NULL;
    }
    memcpy(r, s, n + 1);
    return r;
}

/* Attribute `name` copied into the arena, or NULL when absent. */
static char *get_attr(loader *L, xml_node *node, const char *name)
{
    char *v = sp__xml_attr(node, name);
    if (!v)
        return NULL;
    char *r = arena_strdup(L, v);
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
    const char **a = arena_alloc(L->db, list->count * sizeof *a);
    if (!a) {
        L->oom = 1;
        return NULL;
    }
    for (size_t i = 0; i < list->count; i++)
        a[i] = arena_strdup(L, list->items[i]);
    return a;
}

/* A token list attribute ("tags", "targets"): sorted, unique, in the arena.
 * Returns 1 when present, 0 when absent.  When written is not NULL it gets
 * the tokens as written, de-duplicated, joined with ", " (for messages). */
static int get_list(loader *L, xml_node *node, const char *name,
                    const char *const **items, size_t *count, char **written)
{
    *items = NULL;
    *count = 0;
    if (written)
        *written = NULL;
    char *text = sp__xml_attr(node, name);
    if (!text)
        return 0;
    sp__strlist list = {0};
    if (sp__strlist_split(&list, text) != SP_OK)
        L->oom = 1;
    free(text);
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
        *written = arena_strdup(L, b.data ? b.data : "");
        sp__buf_free(&b);
    }
    sp__strlist_sort_unique(&list);
    *items = arena_list(L, &list);
    *count = *items ? list.count : 0;
    sp__strlist_free(&list);
    return 1;
}

static unsigned get_pools(loader *L, xml_node *node)
{
    char *text = sp__xml_attr(node, "pool");
    if (!text)
        return SP_POOL_ALL;
    sp__strlist list = {0};
    if (sp__strlist_split(&list, text) != SP_OK)
        L->oom = 1;
    free(text);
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
static int get_effects(loader *L, const char *file, xml_node *node,
                       const char *attr, unsigned *bits)
{
    *bits = 0;
    char *text = sp__xml_attr(node, attr);
    if (!text)
        return 0;
    sp__strlist list = {0};
    if (sp__strlist_split(&list, text) != SP_OK)
        L->oom = 1;
    free(text);
    for (size_t i = 0; i < list.count; i++) {
        sp__effect_type t;
        if (sp__effect_type_parse(list.items[i], &t) == 0)
            *bits |= 1u << t;
        else
            report(L, file, sp__xml_line(node),
                   "<%s %s>: unknown effect '%s' (the effects are dirt, rust, "
                   "scratches and icing)", sp__xml_name(node), attr,
                   list.items[i]);
    }
    sp__strlist_free(&list);
    return 1;
}

typedef enum range_kind {
    RANGE_ANY,
    RANGE_UNIT,      /* 0..1 */
    RANGE_NONNEG,    /* >= 0 */
    RANGE_AT_LEAST_1,
    RANGE_POSITIVE,  /* > 0 */
    RANGE_NONZERO
} range_kind;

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
static int get_numbers(loader *L, const char *file, xml_node *node,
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
        report(L, file, line, "<%s> %s '%s' is not %s", el, attr, text,
               n == 1 ? "a finite number" : "a list of finite numbers");
        rc = -1;
    } else {
        for (size_t i = 0; i < n && rc == 1; i++) {
            if (fabs(v[i]) > FLT_MAX) {
                report(L, file, line, "<%s> %s '%s' is too large", el, attr,
                       text);
                rc = -1;
            } else if (!in_range(v[i], r)) {
                report(L, file, line, "<%s> %s '%s' is out of range: %s", el,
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
static int check_file_ref(loader *L, const char *file, int line,
                          const char *what, const char *rel)
{
    const char *why = NULL;
    char *full = NULL;
    if (sp__path_inside(L->db->dir, rel, &full, &why) != 0) {
        report(L, file, line, "%s '%s': %s", what, rel, why);
        return -1;
    }
    int exists = full && sp__path_exists(full);
    if (!exists) {
        free(full);
        report(L, file, line, "%s '%s' does not exist in the database folder",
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
            report(L, file, line, "%s '%s': %s", what, rel,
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

static sp_status push_item(void **items, size_t *count, size_t *capacity,
                           size_t size)
{
    sp_status st = sp__grow(items, capacity, *count + 1, size);
    if (st != SP_OK)
        return st;
    memset((char *)*items + *count * size, 0, size);
    (*count)++;
    return SP_OK;
}

#define PUSH(L, arr, cnt, cap)                                               \
    (push_item((void **)&(arr), &(cnt), &(cap), sizeof *(arr)) == SP_OK      \
         ? &(arr)[(cnt) - 1]                                                 \
         : ((L)->oom = 1, NULL))

/* Read and validate one file.  expected: the root element it must have;
 * folder: for the message.  NULL after reporting. */
static struct _xmlDoc *open_file(loader *L, const char *path,
                                 const char *expected, const char *folder)
{
    struct _xmlDoc *doc = sp__xml_read(path, L->diag);
    if (!doc) {
        L->errors++;
        return NULL;
    }
    xml_node *root = sp__xml_root(doc);
    if (!sp__xml_is(root, expected)) {
        report(L, path, sp__xml_line(root),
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

/* ---------------------------------------------------------------------- */
/* database.xml                                                           */

static int class_name_cmp(const void *a, const void *b)
{
    const sp_class_info *x = a, *y = b;
    return strcmp(x->name, y->name);
}

static void read_database_xml(loader *L)
{
    sp_database *db = L->db;
    char *path = sp__path_join(db->dir, "database.xml");
    if (!path) {
        L->oom = 1;
        return;
    }
    if (!sp__path_exists(path)) {
        report(L, path, 0,
               "missing: every database folder needs a database.xml "
               "(format, name, classes)");
        free(path);
        return;
    }
    const char *why = NULL;
    if (sp__path_inside(db->dir, "database.xml", NULL, &why) != 0) {
        report(L, path, 0, "%s", why);
        free(path);
        return;
    }
    struct _xmlDoc *doc = open_file(L, path, "database", "the database folder");
    if (!doc) {
        free(path);
        return;
    }
    int before = L->errors;
    xml_node *root = sp__xml_root(doc);
    char *format = sp__xml_attr(root, "format");
    if (!format || strcmp(format, "1") != 0)
        report(L, path, sp__xml_line(root),
               "unsupported database format '%s' (this version of synthpipe "
               "reads format 1)", format ? format : "");
    free(format);
    char *name = get_attr(L, root, "name");
    db->name = name;
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        int line = sp__xml_line(n);
        if (sp__xml_is(n, "class")) {
            char *cname = get_attr(L, n, "name");
            char *idtext = sp__xml_attr(n, "id");
            int64_t id = 0;
            if (!cname || !idtext || sp__parse_int64(idtext, &id) != 0 ||
                id < 1 || id > (int64_t)UINT32_MAX) {
                report(L, path, line,
                       "class id '%s' is out of range (1..4294967295; 0 is "
                       "the background)", idtext ? idtext : "");
                free(idtext);
                continue;
            }
            free(idtext);
            int dup = 0;
            for (size_t i = 0; i < db->class_count && !dup; i++) {
                const sp_class_info *c = &db->classes[i];
                if (strcmp(c->name, cname) == 0) {
                    report(L, path, line,
                           "class '%s' is already declared at line %d", cname,
                           c->source_line);
                    dup = 1;
                } else if (c->id == (uint32_t)id) {
                    report(L, path, line,
                           "class id %u of '%s' is already used by class '%s' "
                           "at line %d", (unsigned)id, cname, c->name,
                           c->source_line);
                    dup = 1;
                }
            }
            if (dup)
                continue;
            sp_class_info *c =
                PUSH(L, db->classes, db->class_count, db->class_capacity);
            if (!c)
                break;
            c->name = cname;
            c->id = (uint32_t)id;
            c->source_line = line;
            get_effects(L, path, n, "effects", &c->effects);
        } else if (sp__xml_is(n, "meta")) {
            char *key = get_attr(L, n, "key");
            char *value = get_attr(L, n, "value");
            if (!key || !value)
                continue;
            int dup = 0;
            for (size_t i = 0; i < db->meta_count && !dup; i++)
                dup = strcmp(db->meta[i].key, key) == 0;
            if (dup) {
                report(L, path, line, "meta key '%s' is already defined", key);
                continue;
            }
            sp_meta_entry *m =
                PUSH(L, db->meta, db->meta_count, db->meta_capacity);
            if (!m)
                break;
            m->key = key;
            m->value = value;
        }
    }
    if (db->class_count > 1)
        qsort(db->classes, db->class_count, sizeof *db->classes,
              class_name_cmp);
    if (L->errors == before)
        L->classes_ok = 1;
    sp__xml_free(doc);
    free(path);
}

/* ---------------------------------------------------------------------- */
/* Items: common parts                                                    */

/* The files of DIR/folder, as arena paths.  Reports unreadable folders. */
static void list_folder(loader *L, const char *folder, sp__strlist *names)
{
    char *dir = sp__path_join(L->db->dir, folder);
    if (!dir) {
        L->oom = 1;
        return;
    }
    sp_status st = sp__list_dir(dir, ".xml", names);
    if (st == SP_ERROR_OUT_OF_MEMORY)
        L->oom = 1;
    else if (st != SP_OK)
        report(L, dir, 0, "cannot list the folder");
    free(dir);
}

/* The path of folder/name (arena), after checking it stays inside. */
static char *item_path(loader *L, const char *folder, const char *name)
{
    char *rel = sp__asprintf("%s/%s", folder, name);
    char *full = NULL;
    const char *why = NULL;
    char *r = NULL;
    if (!rel) {
        L->oom = 1;
        return NULL;
    }
    if (sp__path_inside(L->db->dir, rel, &full, &why) != 0) {
        char *shown = sp__path_join(L->db->dir, rel);
        report(L, shown ? shown : rel, 0, "%s", why);
        free(shown);
    } else if (full) {
        r = arena_strdup(L, full);
    }
    free(full);
    free(rel);
    return r;
}

/* The part of a path after its last '/'. */
static const char *base_name(const char *path)
{
    const char *s = strrchr(path, '/');
    return s ? s + 1 : path;
}

/* The item structs all start differently, so duplicates are found with a
 * small accessor table. */
typedef struct item_access {
    const char *what;           /* "material" */
    size_t offset_id, offset_file, offset_line;
} item_access;

#define ITEM_ACCESS(type, what)                                              \
    {what, offsetof(type, id), offsetof(type, source_file),                   \
     offsetof(type, source_line)}

static const char *item_id(const item_access *a, const void *item)
{
    return *(const char *const *)((const char *)item + a->offset_id);
}
static const char *item_file(const item_access *a, const void *item)
{
    return *(const char *const *)((const char *)item + a->offset_file);
}
static int item_line(const item_access *a, const void *item)
{
    return *(const int *)((const char *)item + a->offset_line);
}

/* qsort comparators: by id, then by file and line (the reading order), so
 * the first definition of a duplicated id comes first. */
#define ITEM_CMP(fn, type)                                                   \
    static int fn(const void *a, const void *b)                              \
    {                                                                        \
        const type *x = a, *y = b;                                           \
        int c = strcmp(x->id, y->id);                                        \
        if (c == 0)                                                          \
            c = strcmp(x->source_file, y->source_file);                      \
        if (c == 0)                                                          \
            c = (x->source_line > y->source_line) -                          \
                (x->source_line < y->source_line);                           \
        return c;                                                            \
    }
ITEM_CMP(material_cmp, sp_material_info)
ITEM_CMP(model_cmp, sp_model_info)
ITEM_CMP(environment_cmp, sp_environment_info)
ITEM_CMP(background_cmp, sp_background_info)

/* Sort items, report every later definition of an id, keep the first. */
static void sort_unique_items(loader *L, void *items, size_t *count,
                              size_t size, int (*cmp)(const void *, const void *),
                              const item_access *a)
{
    if (*count < 2)
        return;
    qsort(items, *count, size, cmp);
    char *base = items;
    size_t w = 1, first = 0;
    for (size_t r = 1; r < *count; r++) {
        const void *it = base + r * size;
        const void *f = base + first * size;
        if (strcmp(item_id(a, it), item_id(a, f)) == 0) {
            report(L, item_file(a, it), item_line(a, it),
                   "%s id '%s' is already defined at %s:%d", a->what,
                   item_id(a, it), base_name(item_file(a, f)), item_line(a, f));
            continue;
        }
        first = r;
        if (w != r)
            memcpy(base + w * size, it, size);
        w++;
    }
    *count = w;
}

/* ---------------------------------------------------------------------- */
/* materials/ *.xml                                                        */

void sp_material_params_default(sp_material_params *p)
{
    if (!p)
        return;
    memset(p, 0, sizeof *p);
    p->base_color[0] = p->base_color[1] = p->base_color[2] = 0.8f;
    p->metallic = 0.0f;
    p->roughness = 0.5f;
    p->specular = 0.5f;
    p->ior = 1.45f;
    p->transmission = 0.0f;
    p->emission_strength = 0.0f;
    p->alpha = 1.0f;
    p->normal_strength = 1.0f;
    for (int i = 0; i < SP_PARAM_COUNT; i++) {
        sp_texture_ref *t = &p->texture[i];
        t->file = NULL;
        t->colorspace = (i == SP_PARAM_BASE_COLOR || i == SP_PARAM_EMISSION)
                            ? SP_COLORSPACE_SRGB
                            : SP_COLORSPACE_LINEAR;
        t->scale[0] = t->scale[1] = 1.0f;
        t->offset[0] = t->offset[1] = 0.0f;
        t->rotation = 0.0f;
    }
}

/* The <texture> child of a parameter element, if any.  1 when present. */
static int read_texture(loader *L, const char *file, xml_node *param,
                        sp_material_param which, sp_texture_ref *t)
{
    xml_node *n = sp__xml_first_child(param);
    if (!n || !sp__xml_is(n, "texture"))
        return 0;
    int line = sp__xml_line(n);
    char *ref = get_attr(L, n, "file");
    if (!ref)
        return 0;
    if (check_file_ref(L, file, line, "texture file", ref) == 0)
        t->file = ref;
    char *cs = sp__xml_attr(n, "colorspace");
    if (cs) {
        t->colorspace = strcmp(cs, "srgb") == 0 ? SP_COLORSPACE_SRGB
                                                : SP_COLORSPACE_LINEAR;
        if (which == SP_PARAM_NORMAL && t->colorspace != SP_COLORSPACE_LINEAR)
            report(L, file, line,
                   "a normal map holds data, not colors: its colorspace must "
                   "be 'linear'");
        free(cs);
    }
    get_numbers(L, file, n, "scale", 2, RANGE_NONZERO, t->scale);
    get_numbers(L, file, n, "offset", 2, RANGE_ANY, t->offset);
    get_numbers(L, file, n, "rotation", 1, RANGE_ANY, &t->rotation);
    return 1;
}

typedef struct scalar_param {
    const char *element;
    sp_material_param which;
    size_t offset;   /* of the float in sp_material_params */
    range_kind range;
} scalar_param;

static const scalar_param scalar_params[] = {
    {"metallic", SP_PARAM_METALLIC, offsetof(sp_material_params, metallic), RANGE_UNIT},
    {"roughness", SP_PARAM_ROUGHNESS, offsetof(sp_material_params, roughness), RANGE_UNIT},
    {"specular", SP_PARAM_SPECULAR, offsetof(sp_material_params, specular), RANGE_UNIT},
    {"ior", SP_PARAM_IOR, offsetof(sp_material_params, ior), RANGE_AT_LEAST_1},
    {"transmission", SP_PARAM_TRANSMISSION, offsetof(sp_material_params, transmission), RANGE_UNIT},
    {"alpha", SP_PARAM_ALPHA, offsetof(sp_material_params, alpha), RANGE_UNIT},
};

static void read_params(loader *L, const char *file, xml_node *root,
                        sp_material_params *p)
{
    sp_material_params_default(p);
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        if (sp__xml_is(n, "base_color")) {
            int tex = read_texture(L, file, n, SP_PARAM_BASE_COLOR,
                                   &p->texture[SP_PARAM_BASE_COLOR]);
            if (tex) /* the texture is multiplied by the color: default white */
                p->base_color[0] = p->base_color[1] = p->base_color[2] = 1.0f;
            get_numbers(L, file, n, "value", 3, RANGE_NONNEG, p->base_color);
        } else if (sp__xml_is(n, "emission")) {
            int tex = read_texture(L, file, n, SP_PARAM_EMISSION,
                                   &p->texture[SP_PARAM_EMISSION]);
            if (tex)
                p->emission_color[0] = p->emission_color[1] =
                    p->emission_color[2] = 1.0f;
            get_numbers(L, file, n, "color", 3, RANGE_NONNEG, p->emission_color);
            get_numbers(L, file, n, "strength", 1, RANGE_NONNEG,
                        &p->emission_strength);
        } else if (sp__xml_is(n, "normal")) {
            read_texture(L, file, n, SP_PARAM_NORMAL,
                         &p->texture[SP_PARAM_NORMAL]);
            get_numbers(L, file, n, "strength", 1, RANGE_NONNEG,
                        &p->normal_strength);
        } else {
            for (size_t i = 0; i < sizeof scalar_params / sizeof *scalar_params;
                 i++) {
                const scalar_param *s = &scalar_params[i];
                if (!sp__xml_is(n, s->element))
                    continue;
                read_texture(L, file, n, s->which, &p->texture[s->which]);
                get_numbers(L, file, n, "value", 1, s->range,
                            (float *)((char *)p + s->offset));
                break;
            }
        }
    }
}

/* A material's <graph> (dataset/graph.c reports its problems). */
static void read_graph(loader *L, const char *path, xml_node *n, sp_material_info *m)
{
    sp_database *db = L->db;
    sp__graph *g = NULL;
    size_t before = sp_diagnostics_count(L->diag);
    sp_status st = sp__graph_parse(n, path, db->dir, L->diag, &g);
    if (st == SP_ERROR_OUT_OF_MEMORY) {
        L->oom = 1;
        return;
    }
    if (st != SP_OK) {
        size_t after = sp_diagnostics_count(L->diag);
        L->errors += after > before ? (int)(after - before) : 1;
        return;
    }
    if (sp__grow((void **)&db->graphs, &db->graph_capacity, db->graph_count + 1,
                 sizeof *db->graphs) != SP_OK) {
        sp__graph_free(g);
        L->oom = 1;
        return;
    }
    db->graphs[db->graph_count++] = g;
    m->graph = g;
    /* the graph's "base colour" (its palette input), for palette filters */
    if (g->palette_expose >= 0)
        memcpy(m->params.base_color, g->exposes[g->palette_expose].value,
               sizeof m->params.base_color);
}

static void read_material(loader *L, const char *path)
{
    struct _xmlDoc *doc = open_file(L, path, "material", "materials/");
    if (!doc) {
        L->materials_ok = 0;
        return;
    }
    sp_database *db = L->db;
    xml_node *root = sp__xml_root(doc);
    int line = sp__xml_line(root);
    sp_material_info *m =
        PUSH(L, db->materials, db->material_count, db->material_capacity);
    if (!m) {
        sp__xml_free(doc);
        return;
    }
    m->source_file = path;
    m->source_line = line;
    m->id = get_attr(L, root, "id");
    if (!m->id) {
        db->material_count--; /* only under OOM: the schema requires it */
        sp__xml_free(doc);
        return;
    }
    m->name = get_attr(L, root, "name");
    if (!m->name)
        m->name = m->id;
    char *kind = sp__xml_attr(root, "kind");
    if (!kind || strcmp(kind, "fixed") == 0)
        m->kinds = 0;
    else if (strcmp(kind, "universal") == 0)
        m->kinds = SP_KIND_UNIVERSAL;
    else if (strcmp(kind, "targeted") == 0)
        m->kinds = SP_KIND_TARGETED;
    else
        m->kinds = SP_KIND_UNIVERSAL | SP_KIND_TARGETED;
    int has_tags = get_list(L, root, "tags", &m->tags, &m->tag_count, NULL);
    int has_targets =
        get_list(L, root, "targets", &m->targets, &m->target_count, NULL);
    if ((m->kinds & SP_KIND_UNIVERSAL) && !has_tags)
        report(L, path, line,
               "material '%s' has kind '%s' but no tags: a universal material "
               "needs tags", m->id, kind);
    if ((m->kinds & SP_KIND_TARGETED) && !has_targets)
        report(L, path, line,
               "material '%s' has kind '%s' but no targets: a targeted "
               "material needs targets", m->id, kind);
    if (!(m->kinds & SP_KIND_UNIVERSAL) && has_tags)
        report(L, path, line,
               "material '%s' has kind '%s' and tags: only universal "
               "materials (kind universal or both) have tags", m->id,
               kind ? kind : "");
    if (!(m->kinds & SP_KIND_TARGETED) && has_targets)
        report(L, path, line,
               "material '%s' has kind '%s' and targets: only targeted "
               "materials (kind targeted or both) have targets", m->id,
               kind ? kind : "");
    free(kind);
    m->pools = get_pools(L, root);
    read_params(L, path, root, &m->params);
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n))
        if (sp__xml_is(n, "effects"))
            m->has_effects = get_effects(L, path, n, "accept", &m->effects);
        else if (sp__xml_is(n, "graph"))
            read_graph(L, path, n, m);
    sp__xml_free(doc);
}

/* ---------------------------------------------------------------------- */
/* models/ *.xml                                                           */

static int material_id_cmp(const void *key, const void *elem)
{
    return strcmp(key, ((const sp_material_info *)elem)->id);
}

static const char *const primitive_names[SP_PRIMITIVE_COUNT] = {
    "plane", "cube", "sphere", "cylinder"};

/* The cross-reference checks of one slot against the materials. */
static void check_slot(loader *L, const sp_model_info *m, sp_slot_info *s,
                       const char *written_tags)
{
    sp_database *db = L->db;
    if (!L->materials_ok) {
        s->material = SIZE_MAX;
        return;
    }
    if (s->kind == SP_SLOT_FIXED) {
        const sp_material_info *f =
            db->material_count
                ? bsearch(s->material_id, db->materials, db->material_count,
                          sizeof *db->materials, material_id_cmp)
                : NULL;
        if (f) {
            s->material = (size_t)(f - db->materials);
        } else {
            s->material = SIZE_MAX;
            report(L, m->source_file, s->source_line,
                   "slot '%s' of model '%s': there is no material '%s'",
                   s->name, m->id, s->material_id);
        }
        return;
    }
    s->material = SIZE_MAX;
    for (size_t i = 0; i < db->material_count; i++)
        if (sp_material_fits_slot(&db->materials[i], s))
            return;
    if (s->kind == SP_SLOT_TAGS)
        report(L, m->source_file, s->source_line,
               "slot '%s' of model '%s': no universal material has any of "
               "the tags %s", s->name, m->id, written_tags);
    else
        report(L, m->source_file, s->source_line,
               "slot '%s' of model '%s': no targeted material for target '%s'",
               s->name, m->id, s->target);
}

static void read_model(loader *L, const char *path)
{
    struct _xmlDoc *doc = open_file(L, path, "model", "models/");
    if (!doc)
        return;
    sp_database *db = L->db;
    xml_node *root = sp__xml_root(doc);
    int line = sp__xml_line(root);
    sp_model_info *m = PUSH(L, db->models, db->model_count, db->model_capacity);
    if (!m) {
        sp__xml_free(doc);
        return;
    }
    m->source_file = path;
    m->source_line = line;
    m->id = get_attr(L, root, "id");
    m->class_name = get_attr(L, root, "class");
    if (!m->id || !m->class_name) { /* only under OOM */
        db->model_count--;
        sp__xml_free(doc);
        return;
    }
    m->name = get_attr(L, root, "name");
    if (!m->name)
        m->name = m->id;
    get_list(L, root, "tags", &m->tags, &m->tag_count, NULL);
    m->pools = get_pools(L, root);
    m->class_index = SIZE_MAX;
    if (L->classes_ok) {
        sp_class_info key = {m->class_name, 0, 0, 0};
        const sp_class_info *c =
            db->class_count ? bsearch(&key, db->classes, db->class_count,
                                      sizeof *db->classes, class_name_cmp)
                            : NULL;
        if (c)
            m->class_index = (size_t)(c - db->classes);
        else
            report(L, path, line,
                   "model '%s': class '%s' is not declared in database.xml",
                   m->id, m->class_name);
    }
    m->primitive_size = 1.0f;

    size_t nslots = 0, nsup = 0;
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        nslots += sp__xml_is(n, "slot");
        nsup += sp__xml_is(n, "support");
    }
    sp_support_info *sups = nsup ? arena_alloc(db, nsup * sizeof *sups) : NULL;
    if (nsup && !sups) {
        L->oom = 1;
        sp__xml_free(doc);
        return;
    }
    m->supports = sups;
    sp_slot_info *slots =
        nslots ? arena_alloc(db, nslots * sizeof *slots) : NULL;
    if (nslots && !slots) {
        L->oom = 1;
        sp__xml_free(doc);
        return;
    }
    m->slots = slots;
    size_t k = 0;
    for (xml_node *n = sp__xml_first_child(root); n; n = sp__xml_next(n)) {
        int nline = sp__xml_line(n);
        if (sp__xml_is(n, "mesh")) {
            m->geometry = SP_GEOMETRY_MESH;
            char *ref = get_attr(L, n, "file");
            if (ref && check_file_ref(L, path, nline, "mesh file", ref) == 0)
                m->mesh_file = ref;
        } else if (sp__xml_is(n, "primitive")) {
            m->geometry = SP_GEOMETRY_PRIMITIVE;
            char *shape = sp__xml_attr(n, "shape");
            for (int i = 0; shape && i < SP_PRIMITIVE_COUNT; i++)
                if (strcmp(shape, primitive_names[i]) == 0)
                    m->primitive = (sp_primitive)i;
            free(shape);
            get_numbers(L, path, n, "size", 1, RANGE_POSITIVE,
                        &m->primitive_size);
        } else if (sp__xml_is(n, "support") && m->support_count < nsup) {
            sp_support_info *su = &sups[m->support_count];
            memset(su, 0, sizeof *su);
            su->source_line = nline;
            su->name = get_attr(L, n, "name");
            if (!su->name)
                continue; /* only under OOM */
            get_numbers(L, path, n, "min", 2, RANGE_ANY, su->min);
            get_numbers(L, path, n, "max", 2, RANGE_ANY, su->max);
            get_numbers(L, path, n, "z", 1, RANGE_ANY, &su->z);
            int dup = 0;
            for (size_t j = 0; j < m->support_count && !dup; j++)
                if (strcmp(sups[j].name, su->name) == 0) {
                    report(L, path, nline,
                           "model '%s': support name '%s' is already used at line %d",
                           m->id, su->name, sups[j].source_line);
                    dup = 1;
                }
            if (dup)
                continue;
            if (!(su->min[0] <= su->max[0] && su->min[1] <= su->max[1]))
                report(L, path, nline, "model '%s': support '%s': min must not exceed max",
                       m->id, su->name);
            m->support_count++;
        } else if (sp__xml_is(n, "slot") && k < nslots) {
            sp_slot_info *s = &slots[k];
            memset(s, 0, sizeof *s);
            s->source_line = nline;
            s->name = get_attr(L, n, "name");
            if (!s->name)
                continue; /* only under OOM */
            int dup = 0;
            for (size_t j = 0; j < k && !dup; j++)
                if (strcmp(slots[j].name, s->name) == 0) {
                    report(L, path, nline,
                           "model '%s': slot name '%s' is already used at "
                           "line %d", m->id, s->name, slots[j].source_line);
                    dup = 1;
                }
            if (dup)
                continue;
            char *written = NULL;
            s->material = SIZE_MAX;
            if (get_list(L, n, "tags", &s->tags, &s->tag_count, &written)) {
                s->kind = SP_SLOT_TAGS;
            } else if ((s->target = get_attr(L, n, "target")) != NULL) {
                s->kind = SP_SLOT_TARGET;
            } else if ((s->material_id = get_attr(L, n, "material")) != NULL) {
                s->kind = SP_SLOT_FIXED;
            } else {
                continue; /* only under OOM */
            }
            k++;
            m->slot_count = k;
            check_slot(L, m, s, written ? written : "");
        }
    }
    sp__xml_free(doc);
}

/* ---------------------------------------------------------------------- */
/* environments/ *.xml                                                     */

static int has_suffix_ci(const char *s, const char *suffix)
{
    size_t n = strlen(s), k = strlen(suffix);
    return n > k && strcasecmp(s + n - k, suffix) == 0;
}

static void read_environment(loader *L, const char *path)
{
    struct _xmlDoc *doc = open_file(L, path, "environment", "environments/");
    if (!doc)
        return;
    sp_database *db = L->db;
    xml_node *root = sp__xml_root(doc);
    int line = sp__xml_line(root);
    sp_environment_info *e = PUSH(L, db->environments, db->environment_count,
                                  db->environment_capacity);
    if (!e) {
        sp__xml_free(doc);
        return;
    }
    e->source_file = path;
    e->source_line = line;
    e->id = get_attr(L, root, "id");
    char *ref = get_attr(L, root, "file");
    if (!e->id || !ref) { /* only under OOM */
        db->environment_count--;
        sp__xml_free(doc);
        return;
    }
    e->name = get_attr(L, root, "name");
    if (!e->name)
        e->name = e->id;
    get_list(L, root, "tags", &e->tags, &e->tag_count, NULL);
    e->pools = get_pools(L, root);
    e->intensity = 1.0f;
    get_numbers(L, path, root, "intensity", 1, RANGE_POSITIVE, &e->intensity);
    if (!has_suffix_ci(ref, ".exr") && !has_suffix_ci(ref, ".hdr"))
        report(L, path, line,
               "environment file '%s' must be an OpenEXR (.exr) or Radiance "
               "HDR (.hdr) image", ref);
    else if (check_file_ref(L, path, line, "environment file", ref) == 0)
        e->file = ref;
    sp__xml_free(doc);
}

/* ---------------------------------------------------------------------- */
/* backgrounds/ *.xml                                                      */

/* Attribute attr of node as one finite double in range r.  1 when read, 0
 * when absent (out unchanged), -1 after reporting. */
static int get_double(loader *L, const char *file, xml_node *node, const char *attr,
                      range_kind r, double *out)
{
    char *text = sp__xml_attr(node, attr);
    if (!text)
        return 0;
    double v;
    int rc = 1;
    if (sp__parse_double(text, &v) != 0) {
        report(L, file, sp__xml_line(node), "<%s> %s '%s' is not a finite number",
               sp__xml_name(node), attr, text);
        rc = -1;
    } else if (!in_range(v, r)) {
        report(L, file, sp__xml_line(node), "<%s> %s '%s' is out of range: %s",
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
static const char *get_file(loader *L, const char *file, xml_node *node, const char *attr,
                            const char *what)
{
    char *ref = get_attr(L, node, attr);
    if (!ref)
        return NULL;
    return check_file_ref(L, file, sp__xml_line(node), what, ref) == 0 ? ref : NULL;
}

static void read_background_camera(loader *L, const char *path, xml_node *c,
                                   sp_background_info *b)
{
    int line = sp__xml_line(c);
    const char *kitti = get_file(L, path, c, "kitti", "KITTI calibration file");
    char *kitti_attr = sp__xml_attr(c, "kitti");
    if (kitti_attr) {
        free(kitti_attr);
        if (!kitti)
            return;
        double index = 2;
        if (get_double(L, path, c, "camera", RANGE_NONNEG, &index) < 0)
            return;
        if (index != 0 && index != 1 && index != 2 && index != 3) {
            report(L, path, line, "<camera camera=\"%g\">: KITTI cameras are 0 to 3", index);
            return;
        }
        char *full = sp__path_join(L->db->dir, kitti);
        sp_kitti_calib cal;
        sp_status st = full ? sp_kitti_calib_read(full, L->diag, &cal) : SP_ERROR_OUT_OF_MEMORY;
        free(full);
        if (st == SP_ERROR_OUT_OF_MEMORY) {
            L->oom = 1;
            return;
        }
        double t[3];
        if (st != SP_OK) {
            report(L, path, line, "<camera kitti=\"%s\">: the calibration file is not usable "
                   "(see above)", kitti);
            return;
        }
        if (sp_kitti_camera(cal.P[(int)index], &b->camera, t) != SP_OK)
            report(L, path, line, "<camera>: P%d of '%s' is not K [I | t]", (int)index, kitti);
        return;
    }
    char *conv = sp__xml_attr(c, "convention");
    double v[5] = {0, 0, 0, 0, 0};
    static const char *const names[5] = {"fx", "fy", "cx", "cy", "skew"};
    int bad = 0;
    for (int i = 0; i < 5; i++) {
        int rc = get_double(L, path, c, names[i], i < 2 ? RANGE_POSITIVE : RANGE_ANY, &v[i]);
        if (rc < 0)
            bad = 1;
        else if (rc == 0 && i < 4) {
            report(L, path, line, "<camera> needs fx, fy, cx and cy (or kitti=\"FILE\"); "
                   "%s is missing", names[i]);
            bad = 1;
        }
    }
    int opencv = conv && strcmp(conv, "opencv") == 0;
    if (!conv || (!opencv && strcmp(conv, "synthpipe") != 0)) {
        report(L, path, line, "<camera> needs convention=\"opencv\" (pixel centres at integer "
               "coordinates, as OpenCV and KITTI write K) or convention=\"synthpipe\" (pixel "
               "(i, j) covers [i, i+1) x [j, j+1))");
        bad = 1;
    }
    free(conv);
    if (bad)
        return;
    b->camera = (sp_intrinsics){v[0], v[1], v[2] + (opencv ? 0.5 : 0),
                                v[3] + (opencv ? 0.5 : 0), v[4]};
}

static void read_background(loader *L, const char *path)
{
    struct _xmlDoc *doc = open_file(L, path, "background", "backgrounds/");
    if (!doc)
        return;
    sp_database *db = L->db;
    xml_node *root = sp__xml_root(doc);
    int line = sp__xml_line(root);
    sp_background_info *b = PUSH(L, db->backgrounds, db->background_count,
                                 db->background_capacity);
    if (!b) {
        sp__xml_free(doc);
        return;
    }
    b->source_file = path;
    b->source_line = line;
    b->id = get_attr(L, root, "id");
    b->name = get_attr(L, root, "name");
    if (!b->id) { /* only under OOM: the schema requires it */
        db->background_count--;
        sp__xml_free(doc);
        return;
    }
    if (!b->name)
        b->name = b->id;
    get_list(L, root, "tags", &b->tags, &b->tag_count, NULL);
    b->pools = get_pools(L, root);
    b->depth_scale = 1;
    b->image = get_file(L, path, root, "image", "background image");
    double w = 0, h = 0;
    get_double(L, path, root, "width", RANGE_AT_LEAST_1, &w);
    get_double(L, path, root, "height", RANGE_AT_LEAST_1, &h);
    if (w != floor(w) || h != floor(h) || w > 65536 || h > 65536)
        report(L, path, line, "<background> width and height must be whole numbers of "
               "pixels from 1 to 65536");
    else {
        b->width = (uint32_t)w;
        b->height = (uint32_t)h;
    }
    int cameras = 0, poses = 0, lights = 0, labels = 0;
    size_t ntraj = 0;
    for (xml_node *c = sp__xml_first_child(root); c; c = sp__xml_next(c))
        ntraj += sp__xml_is(c, "trajectory");
    sp_background_trajectory *traj =
        ntraj ? arena_alloc(db, ntraj * sizeof *traj) : NULL;
    if (ntraj && !traj)
        L->oom = 1;
    for (xml_node *c = sp__xml_first_child(root); c && !L->oom; c = sp__xml_next(c)) {
        int cl = sp__xml_line(c);
        if (sp__xml_is(c, "camera")) {
            if (cameras++)
                report(L, path, cl, "<background> has more than one <camera>");
            else
                read_background_camera(L, path, c, b);
        } else if (sp__xml_is(c, "distortion")) {
            static const char *const k[5] = {"k1", "k2", "p1", "p2", "k3"};
            b->has_distortion = 1;
            for (int i = 0; i < 5; i++)
                get_double(L, path, c, k[i], RANGE_ANY, &b->distortion[i]);
        } else if (sp__xml_is(c, "ground") || sp__xml_is(c, "pose")) {
            if (poses++) {
                report(L, path, cl, "<background>: give one <ground> or one <pose>");
                continue;
            }
            if (sp__xml_is(c, "ground")) {
                b->has_ground = 1;
                get_double(L, path, c, "height", RANGE_POSITIVE, &b->ground_height);
                get_double(L, path, c, "pitch", RANGE_ANY, &b->ground_pitch);
                get_double(L, path, c, "roll", RANGE_ANY, &b->ground_roll);
                if (b->ground_height > 0 &&
                    sp_camera_ground_pose(b->ground_height, b->ground_pitch, b->ground_roll,
                                          b->cam_to_world) != SP_OK)
                    report(L, path, cl, "<ground>: the pitch must be within (-90, 90) degrees");
            } else {
                char *text = sp__xml_attr(c, "matrix");
                double m[16];
                if (!text || sp__parse_doubles(text, m, 16) != 0)
                    report(L, path, cl, "<pose matrix>: the camera-to-world matrix, 16 "
                           "numbers, row-major");
                else if (sp_camera_pose_check(m) != SP_OK)
                    report(L, path, cl, "<pose> must be rigid (a rotation and a "
                           "translation, last row 0 0 0 1)");
                else
                    memcpy(b->cam_to_world, m, sizeof m);
                free(text);
            }
        } else if (sp__xml_is(c, "depth")) {
            b->depth = get_file(L, path, c, "file", "depth map");
            get_double(L, path, c, "scale", RANGE_POSITIVE, &b->depth_scale);
        } else if (sp__xml_is(c, "occupancy")) {
            b->occupancy = get_file(L, path, c, "file", "occupancy map");
        } else if (sp__xml_is(c, "trajectory")) {
            sp_background_trajectory *t = &traj[b->trajectory_count++];
            t->name = get_attr(L, c, "name");
            t->source_line = cl;
            char *text = sp__xml_attr(c, "points");
            sp__strlist tok = {0};
            if (text && sp__strlist_split(&tok, text) != SP_OK)
                L->oom = 1;
            size_t n = tok.count;
            double *pts = n ? arena_alloc(db, n * sizeof *pts) : NULL;
            int bad = n < 4 || n % 2 != 0 || !pts;
            for (size_t i = 0; i < n && !bad; i++)
                bad = sp__parse_double(tok.items[i], &pts[i]) != 0;
            if (bad)
                report(L, path, cl, "<trajectory points>: at least two points, each as "
                       "\"u v\" in pixels");
            else {
                for (size_t i = 0; i < n; i += 2)
                    if (b->width && (pts[i] < 0 || pts[i] > b->width || pts[i + 1] < 0 ||
                                     pts[i + 1] > b->height)) {
                        report(L, path, cl, "<trajectory>: point %zu (%g, %g) is outside "
                               "the %ux%u image", i / 2 + 1, pts[i], pts[i + 1], b->width,
                               b->height);
                        bad = 1;
                        break;
                    }
                t->points = pts;
                t->point_count = n / 2;
            }
            sp__strlist_free(&tok);
            free(text);
        } else if (sp__xml_is(c, "lighting")) {
            if (lights++) {
                report(L, path, cl, "<background> has more than one <lighting>");
                continue;
            }
            b->environment = get_attr(L, c, "environment");
            get_double(L, path, c, "rotation", RANGE_ANY, &b->environment_rotation);
            char *sun = sp__xml_attr(c, "sun");
            if (sun) {
                double d[3];
                double len = 0;
                if (sp__parse_doubles(sun, d, 3) == 0)
                    len = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                if (!(len > 0))
                    report(L, path, cl, "<lighting sun>: a direction towards the sun, "
                           "3 numbers, not all 0");
                else {
                    b->has_sun = 1;
                    for (int i = 0; i < 3; i++)
                        b->sun_direction[i] = d[i] / len;
                    b->sun_strength = 1;
                    get_double(L, path, c, "strength", RANGE_NONNEG, &b->sun_strength);
                }
                free(sun);
            }
            if (!b->environment && !b->has_sun)
                report(L, path, cl, "<lighting> needs environment=\"ID\" or sun=\"x y z\"");
        } else if (sp__xml_is(c, "labels")) {
            if (labels++) {
                report(L, path, cl, "<background> has more than one <labels>");
                continue;
            }
            char *coco = sp__xml_attr(c, "coco"), *kit = sp__xml_attr(c, "kitti");
            if (!!coco == !!kit)
                report(L, path, cl, "<labels> needs one of coco=\"FILE\" (with "
                       "image=\"FILE_NAME\") or kitti=\"FILE\"");
            else if (coco) {
                b->labels = SP_BACKGROUND_LABELS_COCO;
                b->labels_file = get_file(L, path, c, "coco", "COCO labels file");
                b->labels_image = get_attr(L, c, "image");
                if (!b->labels_image)
                    report(L, path, cl, "<labels coco>: image=\"FILE_NAME\" names the photo "
                           "in the COCO file");
            } else {
                b->labels = SP_BACKGROUND_LABELS_KITTI;
                b->labels_file = get_file(L, path, c, "kitti", "KITTI label file");
                if (b->labels_file) {
                    char *full = sp__path_join(db->dir, b->labels_file);
                    sp_kitti_label *kl = NULL;
                    size_t kn = 0;
                    sp_status st = full ? sp_kitti_labels_read(full, L->diag, &kl, &kn)
                                        : SP_ERROR_OUT_OF_MEMORY;
                    free(full);
                    sp_kitti_labels_free(kl);
                    if (st == SP_ERROR_OUT_OF_MEMORY)
                        L->oom = 1;
                    else if (st != SP_OK)
                        report(L, path, cl, "<labels kitti=\"%s\">: the label file is not "
                               "usable (see above)", b->labels_file);
                }
            }
            free(coco);
            free(kit);
        }
    }
    b->trajectories = traj;
    if (!cameras)
        report(L, path, line, "<background> '%s' has no <camera>: a background needs the "
               "photo's calibration (fx fy cx cy, or kitti=\"calib file\")", b->id);
    else if (b->width && sp_intrinsics_check(&b->camera, b->width, b->height) != SP_OK &&
             b->camera.fx > 0)
        report(L, path, line, "<background> '%s': the camera is not usable", b->id);
    if (!poses)
        report(L, path, line, "<background> '%s' has neither <ground> nor <pose>: objects "
               "cannot be placed without the camera's position", b->id);
    sp__xml_free(doc);
}

/* Lighting environments refer to environments: checked once both are read. */
static void check_background_refs(loader *L)
{
    sp_database *db = L->db;
    for (size_t i = 0; i < db->background_count; i++) {
        const sp_background_info *b = &db->backgrounds[i];
        size_t k;
        if (b->environment &&
            sp_database_find_environment(db, b->environment, &k) != SP_OK)
            report(L, b->source_file, b->source_line,
                   "<background> '%s': <lighting environment=\"%s\">: no such environment",
                   b->id, b->environment);
    }
}

/* ---------------------------------------------------------------------- */
/* Opening                                                                */

static void read_folder(loader *L, const char *folder,
                        void (*read_one)(loader *, const char *))
{
    sp__strlist names = {0};
    list_folder(L, folder, &names);
    for (size_t i = 0; i < names.count && !L->oom; i++) {
        char *path = item_path(L, folder, names.items[i]);
        if (path)
            read_one(L, path);
        else if (strcmp(folder, "materials") == 0)
            L->materials_ok = 0;
    }
    sp__strlist_free(&names);
}

sp_status sp_database_open(const char *dir, sp_diagnostics *diag,
                           sp_database **out)
{
    if (out)
        *out = NULL;
    if (!dir || !diag || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (!sp__dir_exists(dir)) {
        sp__diag_addf(diag, dir, 0,
                      "the database folder does not exist or is not a folder");
        return SP_ERROR_INVALID_INPUT;
    }
    sp_database *db = calloc(1, sizeof *db);
    if (!db)
        return SP_ERROR_OUT_OF_MEMORY;
    db->dir = sp__strdup(dir);
    if (!db->dir) {
        sp_database_free(db);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    loader L = {db, diag, 0, 0, 0, 1};

    static const item_access material_access =
        ITEM_ACCESS(sp_material_info, "material");
    static const item_access model_access = ITEM_ACCESS(sp_model_info, "model");
    static const item_access environment_access =
        ITEM_ACCESS(sp_environment_info, "environment");
    static const item_access background_access =
        ITEM_ACCESS(sp_background_info, "background");

    read_database_xml(&L);
    if (!db->name && !L.oom)
        db->name = arena_strdup(&L, base_name(dir));
    if (!L.oom)
        read_folder(&L, "materials", read_material);
    if (!L.oom)
        sort_unique_items(&L, db->materials, &db->material_count,
                          sizeof *db->materials, material_cmp,
                          &material_access);
    if (!L.oom)
        read_folder(&L, "models", read_model);
    if (!L.oom)
        sort_unique_items(&L, db->models, &db->model_count, sizeof *db->models,
                          model_cmp, &model_access);
    if (!L.oom)
        read_folder(&L, "environments", read_environment);
    if (!L.oom)
        sort_unique_items(&L, db->environments, &db->environment_count,
                          sizeof *db->environments, environment_cmp,
                          &environment_access);
    if (!L.oom)
        read_folder(&L, "backgrounds", read_background);
    if (!L.oom)
        sort_unique_items(&L, db->backgrounds, &db->background_count,
                          sizeof *db->backgrounds, background_cmp, &background_access);
    if (!L.oom)
        check_background_refs(&L);

    if (L.oom) {
        sp_database_free(db);
        sp__diag_addf(diag, dir, 0, "out of memory while reading the database");
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (L.errors) {
        sp_database_free(db);
        return SP_ERROR_INVALID_INPUT;
    }
    *out = db;
    return SP_OK;
}

/* ---------------------------------------------------------------------- */
/* Accessors                                                              */

void sp_database_warnings(const sp_database *db, sp_diagnostics *diag)
{
    if (!db || !diag)
        return;
    for (size_t i = 0; i < db->material_count; i++)
        if (db->materials[i].graph)
            sp__graph_warnings(db->materials[i].graph, db->materials[i].id, diag);
}

const char *sp_database_dir(const sp_database *db)
{
    return db ? db->dir : NULL;
}

const char *sp_database_name(const sp_database *db)
{
    return db ? db->name : NULL;
}

size_t sp_database_meta_count(const sp_database *db)
{
    return db ? db->meta_count : 0;
}

const sp_meta_entry *sp_database_meta(const sp_database *db, size_t i)
{
    return db && i < db->meta_count ? &db->meta[i] : NULL;
}

size_t sp_database_material_count(const sp_database *db)
{
    return db ? db->material_count : 0;
}

const sp_material_info *sp_database_material(const sp_database *db, size_t i)
{
    return db && i < db->material_count ? &db->materials[i] : NULL;
}

size_t sp_database_model_count(const sp_database *db)
{
    return db ? db->model_count : 0;
}

const sp_model_info *sp_database_model(const sp_database *db, size_t i)
{
    return db && i < db->model_count ? &db->models[i] : NULL;
}

size_t sp_database_environment_count(const sp_database *db)
{
    return db ? db->environment_count : 0;
}

const sp_environment_info *sp_database_environment(const sp_database *db,
                                                   size_t i)
{
    return db && i < db->environment_count ? &db->environments[i] : NULL;
}

size_t sp_database_background_count(const sp_database *db)
{
    return db ? db->background_count : 0;
}

const sp_background_info *sp_database_background(const sp_database *db, size_t i)
{
    return db && i < db->background_count ? &db->backgrounds[i] : NULL;
}

size_t sp_database_class_count(const sp_database *db)
{
    return db ? db->class_count : 0;
}

const sp_class_info *sp_database_class(const sp_database *db, size_t i)
{
    return db && i < db->class_count ? &db->classes[i] : NULL;
}

/* Binary search over an array of structs whose first-named key is a string
 * at `offset`. */
static sp_status find_sorted(const void *items, size_t count, size_t size,
                             size_t offset, const char *key, size_t *index)
{
    size_t lo = 0, hi = count;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        const char *k =
            *(const char *const *)((const char *)items + mid * size + offset);
        int c = strcmp(key, k);
        if (c == 0) {
            *index = mid;
            return SP_OK;
        }
        if (c < 0)
            hi = mid;
        else
            lo = mid + 1;
    }
    return SP_ERROR_NOT_FOUND;
}

sp_status sp_database_find_material(const sp_database *db, const char *id,
                                    size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->materials, db->material_count, sizeof *db->materials,
                       offsetof(sp_material_info, id), id, index);
}

sp_status sp_database_find_model(const sp_database *db, const char *id,
                                 size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->models, db->model_count, sizeof *db->models,
                       offsetof(sp_model_info, id), id, index);
}

sp_status sp_database_find_environment(const sp_database *db, const char *id,
                                       size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->environments, db->environment_count,
                       sizeof *db->environments,
                       offsetof(sp_environment_info, id), id, index);
}

sp_status sp_database_find_background(const sp_database *db, const char *id,
                                      size_t *index)
{
    if (!db || !id || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->backgrounds, db->background_count, sizeof *db->backgrounds,
                       offsetof(sp_background_info, id), id, index);
}

sp_status sp_database_find_class(const sp_database *db, const char *name,
                                 size_t *index)
{
    if (!db || !name || !index)
        return SP_ERROR_INVALID_ARGUMENT;
    return find_sorted(db->classes, db->class_count, sizeof *db->classes,
                       offsetof(sp_class_info, name), name, index);
}

/* ---------------------------------------------------------------------- */
/* The compatibility rule                                                 */

static int sorted_contains(const char *const *items, size_t n, const char *s)
{
    size_t lo = 0, hi = n;
    while (lo < hi) {
        size_t mid = lo + (hi - lo) / 2;
        int c = strcmp(s, items[mid]);
        if (c == 0)
            return 1;
        if (c < 0)
            hi = mid;
        else
            lo = mid + 1;
    }
    return 0;
}

int sp_material_fits_slot(const sp_material_info *material,
                          const sp_slot_info *slot)
{
    if (!material || !slot)
        return 0;
    switch (slot->kind) {
    case SP_SLOT_TAGS:
        return (material->kinds & SP_KIND_UNIVERSAL) &&
               sp__sorted_intersect(material->tags, material->tag_count,
                                    slot->tags, slot->tag_count);
    case SP_SLOT_TARGET:
        return (material->kinds & SP_KIND_TARGETED) && slot->target &&
               sorted_contains(material->targets, material->target_count,
                               slot->target);
    case SP_SLOT_FIXED:
        return slot->material_id && material->id &&
               strcmp(slot->material_id, material->id) == 0;
    }
    return 0;
}

unsigned sp_database_effects_accepted(const sp_material_info *material,
                                      const sp_class_info *cls)
{
    if (!material)
        return 0;
    if (material->has_effects)
        return material->effects & SP_EFFECT_ALL;
    return cls ? cls->effects & SP_EFFECT_ALL : 0;
}

const char *sp_effect_name(unsigned effect_bit)
{
    for (int k = 0; k < SP__EFFECT_COUNT; k++)
        if (effect_bit == 1u << k)
            return sp__effect_type_name((sp__effect_type)k);
    return NULL;
}

sp_status sp_database_slot_candidates(const sp_database *db,
                                      const sp_slot_info *slot,
                                      unsigned pool_mask, size_t *out,
                                      size_t capacity, size_t *count)
{
    if (count)
        *count = 0;
    if (!db || !slot || !count || (!out && capacity > 0))
        return SP_ERROR_INVALID_ARGUMENT;
    if (slot->kind == SP_SLOT_FIXED) {
        if (slot->material >= db->material_count)
            return SP_ERROR_INVALID_ARGUMENT;
        if (capacity > 0)
            out[0] = slot->material;
        *count = 1;
        return SP_OK;
    }
    size_t n = 0;
    for (size_t i = 0; i < db->material_count; i++) {
        const sp_material_info *m = &db->materials[i];
        if (!(m->pools & pool_mask) || !sp_material_fits_slot(m, slot))
            continue;
        if (n < capacity)
            out[n] = i;
        n++;
    }
    *count = n;
    return SP_OK;
}

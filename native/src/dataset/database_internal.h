/*
 * database_internal.h - what the files of the database reader share
 * (database.c and database_*.c; docs/architecture.md, "database").
 *
 * The database struct and its arena, the loader state of one
 * sp_database_open call, and the loader helpers every item kind uses
 * (database_load.c).  Private to those files.
 */
#ifndef SP_DATASET_DATABASE_INTERNAL_H
#define SP_DATASET_DATABASE_INTERNAL_H

#include <stddef.h>
#include <stdint.h>

#include "synthpipe/database.h"
#include "base/internal.h"
#include "dataset/graph.h"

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

/* Zeroed, aligned memory that lives as long as the database; NULL on OOM
 * (database.c). */
void *sp__db_alloc(sp_database *db, size_t n);

/* ---------------------------------------------------------------------- */
/* Loader state                                                           */

typedef struct loader {
    sp_database *db;
    sp_diagnostics *diag;
    int errors;        /* problems reported so far */
    int oom;           /* an allocation failed */
    int classes_ok;    /* database.xml was usable: class references are checked */
    int materials_ok;  /* every material file was usable: slots are checked */
} loader;

/* database.xml (database_classes.c). */
void sp__db_read_database_xml(loader *L);
/* Lighting environments of backgrounds refer to environments: checked once
 * both are read. */
void sp__db_check_background_refs(loader *L);
/* Classes are sorted by name with this comparator. */
int sp__db_class_name_cmp(const void *a, const void *b);

/* ---------------------------------------------------------------------- */
/* Loader helpers (database_load.c)                                       */

/* A problem at file:line; counts as an error. */
void sp__db_report(loader *L, const char *file, int line, const char *fmt, ...)
    SP__PRINTF(4, 5);
/* s copied into the arena; NULL (and L->oom) on OOM. */
char *sp__db_strdup(loader *L, const char *s);
/* Attribute `name` copied into the arena, or NULL when absent. */
char *sp__db_attr(loader *L, xml_node *node, const char *name);
/* A token list attribute ("tags", "targets"): sorted, unique, in the arena.
 * Returns 1 when present, 0 when absent.  When written is not NULL it gets
 * the tokens as written, de-duplicated, joined with ", " (for messages). */
int sp__db_list(loader *L, xml_node *node, const char *name,
                const char *const **items, size_t *count, char **written);
/* The pool attribute as SP_POOL_* bits (SP_POOL_ALL when absent). */
unsigned sp__db_pools(loader *L, xml_node *node);
/* An effect list attribute ("dirt rust"): its SP_EFFECT_* bits.  Unknown
 * names are reported at the node's line.  Returns 1 when present, 0 when
 * absent (*bits = 0). */
int sp__db_effects(loader *L, const char *file, xml_node *node,
                   const char *attr, unsigned *bits);

typedef enum range_kind {
    RANGE_ANY,
    RANGE_UNIT,      /* 0..1 */
    RANGE_NONNEG,    /* >= 0 */
    RANGE_AT_LEAST_1,
    RANGE_POSITIVE,  /* > 0 */
    RANGE_NONZERO
} range_kind;

/* Attribute `attr` of node as n numbers (n <= 3) in range r, into out.
 * Returns 1 when read, 0 when absent (out unchanged), -1 after reporting a
 * problem. */
int sp__db_numbers(loader *L, const char *file, xml_node *node,
                   const char *attr, size_t n, range_kind r, float *out);
/* Attribute attr of node as one finite double in range r.  1 when read, 0
 * when absent (out unchanged), -1 after reporting. */
int sp__db_double(loader *L, const char *file, xml_node *node, const char *attr,
                  range_kind r, double *out);
/* Check a file reference of an input file: inside the folder and existing.
 * what: "texture file", "mesh file", ...  0 when fine. */
int sp__db_check_file(loader *L, const char *file, int line,
                      const char *what, const char *rel);
/* A file reference attribute, checked (inside the folder, existing); the
 * arena copy or NULL after reporting (or when absent and !required). */
const char *sp__db_file(loader *L, const char *file, xml_node *node, const char *attr,
                        const char *what);

/* One more zeroed element at the end of a growing array. */
sp_status sp__db_push(void **items, size_t *count, size_t *capacity, size_t size);
#define PUSH(L, arr, cnt, cap)                                               \
    (sp__db_push((void **)&(arr), &(cnt), &(cap), sizeof *(arr)) == SP_OK      \
         ? &(arr)[(cnt) - 1]                                                 \
         : ((L)->oom = 1, NULL))

/* Read and validate one file.  expected: the root element it must have;
 * folder: for the message.  NULL after reporting. */
struct _xmlDoc *sp__db_open_file(loader *L, const char *path,
                                 const char *expected, const char *folder);

/* The part of a path after its last '/'. */
const char *sp__db_base_name(const char *path);

/* Where a list of the database lives: its array, count and capacity in
 * sp_database, the size of one element and the offset of its key (the id;
 * the name for classes, the key for meta entries). */
typedef struct sp__db_array {
    size_t size;
    size_t offset_items, offset_count, offset_capacity;
    size_t offset_key;
} sp__db_array;

#define SP__DB_ARRAY(type, items, stem, key)                                  \
    {sizeof(type), offsetof(sp_database, items),                             \
     offsetof(sp_database, stem##_count),                                    \
     offsetof(sp_database, stem##_capacity), offsetof(type, key)}

/* One kind of item file: materials/, models/, environments/ and
 * backgrounds/ hold one item each, read by sp__db_read_item: the common
 * part (root element, id, name, source) and then the kind's own. */
typedef struct sp__db_kind {
    sp__db_array array;
    const char *what;    /* "material": the root element, and in messages */
    const char *folder;  /* "materials": in the database folder */
    const char *in;      /* "materials/": in messages */
    size_t offset_name, offset_file, offset_line;
    int slots_depend;    /* an unusable file turns the slot checks off */
    /* qsort comparator: by id, then by file and line (the reading order),
     * so the first definition of a duplicated id comes first
     * (SP__DB_ITEM_CMP). */
    int (*cmp)(const void *, const void *);
    /* The kind's own part of one file; -1 drops the item (only under OOM:
     * the schema requires what it reads). */
    int (*read)(loader *L, const char *path, xml_node *root, void *item);
} sp__db_kind;

#define SP__DB_KIND(type, items, stem, what, folder, slots_depend, cmp, read) \
    {SP__DB_ARRAY(type, items, stem, id), what, folder, folder "/",           \
     offsetof(type, name), offsetof(type, source_file),                      \
     offsetof(type, source_line), slots_depend, cmp, read}

#define SP__DB_ITEM_CMP(fn, type)                                            \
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

/* The kinds, in reading order (database_materials.c, database_models.c,
 * database_environments.c, database_backgrounds.c), and the other lists
 * (database_lookup.c). */
extern const sp__db_kind sp__db_materials, sp__db_models, sp__db_environments,
    sp__db_backgrounds;
extern const sp__db_array sp__db_classes, sp__db_meta;

/* The list's array, and its element count (database_load.c). */
void *sp__db_items(const sp_database *db, const sp__db_array *list);
size_t sp__db_count(const sp_database *db, const sp__db_array *list);

/* Read one item file of kind k: a new item (dropped again when the file is
 * unusable). */
void sp__db_read_item(loader *L, const sp__db_kind *k, const char *path);

/* Sort the items of kind k, report every later definition of an id, keep
 * the first. */
void sp__db_sort_unique(loader *L, const sp__db_kind *k);

#endif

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

/* Reading one kind of item file (database_classes.c, database_materials.c,
 * database_models.c, database_environments.c, database_backgrounds.c). */
void sp__db_read_database_xml(loader *L);
void sp__db_read_material(loader *L, const char *path);
void sp__db_read_model(loader *L, const char *path);
void sp__db_read_environment(loader *L, const char *path);
void sp__db_read_background(loader *L, const char *path);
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

/* The item structs all start differently, so duplicates are found with a
 * small accessor table. */
typedef struct item_access {
    const char *what;           /* "material" */
    size_t offset_id, offset_file, offset_line;
} item_access;

#define ITEM_ACCESS(type, what)                                              \
    {what, offsetof(type, id), offsetof(type, source_file),                   \
     offsetof(type, source_line)}

/* Sort items, report every later definition of an id, keep the first. */
void sp__db_sort_unique(loader *L, void *items, size_t *count, size_t size,
                        int (*cmp)(const void *, const void *), const item_access *a);

#endif

/*
 * internal.h - helpers shared inside libsynthpipe.  Not installed; names are
 * prefixed sp__.  Strings are UTF-8, NUL-terminated; "owned" means the
 * receiver frees it with free().
 */
#ifndef SP_INTERNAL_H
#define SP_INTERNAL_H

#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include "synthpipe/status.h"

#if defined(__GNUC__)
#define SP__PRINTF(a, b) __attribute__((format(printf, a, b)))
#else
#define SP__PRINTF(a, b)
#endif

/* pi as a double (render/vecmath.h has SP__PI, the float) */
#define SP__PI_D 3.14159265358979323846

/* --- strings ----------------------------------------------------------- */
char *sp__strdup(const char *s);                 /* NULL on OOM or NULL s */
char *sp__strndup(const char *s, size_t n);
char *sp__asprintf(const char *fmt, ...) SP__PRINTF(1, 2); /* owned or NULL */
char *sp__vasprintf(const char *fmt, va_list ap);
int sp__strcmp_ptr(const void *a, const void *b); /* qsort on char* arrays */

/* A list of owned strings. */
typedef struct sp__strlist {
    char **items;
    size_t count, capacity;
} sp__strlist;
sp_status sp__strlist_push(sp__strlist *list, const char *s);   /* copies */
void sp__strlist_free(sp__strlist *list);
/* Sort byte-wise and drop duplicates. */
void sp__strlist_sort_unique(sp__strlist *list);
int sp__strlist_contains(const sp__strlist *list, const char *s);
/* Split s on ASCII white space into list (appends). */
sp_status sp__strlist_split(sp__strlist *list, const char *s);
/* 1 when the two sorted lists share an element. */
int sp__sorted_intersect(const char *const *a, size_t na,
                         const char *const *b, size_t nb);

/* A growable byte buffer, always NUL-terminated when data != NULL. */
typedef struct sp__buf {
    char *data;
    size_t len, capacity;
    int failed;   /* set when an allocation failed; later appends are no-ops */
} sp__buf;
void sp__buf_append(sp__buf *b, const char *s, size_t n);
void sp__buf_puts(sp__buf *b, const char *s);
void sp__buf_printf(sp__buf *b, const char *fmt, ...) SP__PRINTF(2, 3);
/* Append s with the five XML special characters escaped (for attributes). */
void sp__buf_xml_escaped(sp__buf *b, const char *s);
/* Append the uncompressed COCO RLE of a width x height mask as a JSON
 * object {"size": [h, w], "counts": [...]}: run lengths in column-major
 * order, starting with a run of zeros; in(ctx, x, y) says whether pixel
 * (x, y) is in the mask. */
void sp__buf_coco_rle(sp__buf *b, uint32_t width, uint32_t height,
                      int (*in)(const void *ctx, uint32_t x, uint32_t y), const void *ctx);
void sp__buf_free(sp__buf *b);

/* Generic growth of an array of `size`-byte elements to hold `need`. */
sp_status sp__grow(void **items, size_t *capacity, size_t need, size_t size);

/* Parse numbers strictly (whole string, finite).  0 on success, -1 else. */
int sp__parse_double(const char *s, double *out);
int sp__parse_int64(const char *s, int64_t *out);
/* "a b c" into exactly n doubles. */
int sp__parse_doubles(const char *s, double *out, size_t n);

/* Formatting doubles so that they read back exactly ("%.17g", trimmed to the
 * shortest of %.9g..%.17g that round-trips). buf must hold 32 bytes. */
void sp__format_double(char *buf, double v);
/* The same for a float: the shortest decimal that reads back to v as a
 * float (so 0.8f is written "0.8"). */
void sp__format_float(char *buf, float v);
/* The double nearest to the shortest decimal form of v: 0.8f -> 0.8. */
double sp__float_decimal(float v);

/* --- size-tagged option structs ------------------------------------------- */
/* The public option structs begin with `size_t struct_size` and are
 * versioned the way OpenEXRCore versions its initializers: fields are only
 * ever appended, and each published layout is one version with its own
 * sizeof.  sizes[] lists the sizeof of every published version, oldest
 * first, the last being sizeof of the current struct (= size).  A caller
 * built against an older version passes its smaller struct_size: its fields
 * are read, the fields it does not know take their value in `defaults`.  A
 * struct_size that is no published size (in particular a larger one, from a
 * newer header than this library) is refused with SP_ERROR_INVALID_ARGUMENT:
 * the caller would expect fields this library cannot honour.  src NULL gives
 * the defaults.  dst receives the current layout, dst->struct_size = size. */
sp_status sp__options_read(void *dst, size_t size, const void *defaults, const void *src,
                           const size_t *sizes, size_t nsizes);

/* --- C-locale numbers ---------------------------------------------------- */
/* Every number the library parses or prints goes through the "C" locale,
 * whatever the host program set with setlocale(LC_NUMERIC) (a comma as
 * decimal point would change files and break determinism): the parsers and
 * formatters above, sp__asprintf/sp__vasprintf, sp__buf_printf and
 * sp__diag_addf switch the calling thread to the C locale (uselocale) for
 * the conversion.  sp__snprintf is snprintf in the C locale. */
int sp__snprintf(char *buf, size_t n, const char *fmt, ...) SP__PRINTF(3, 4);
/* Switch the calling thread to the C locale; returns the previous one for
 * sp__locale_pop (an opaque locale_t; (void *)0 when the switch failed, in
 * which case the conversions run in the current locale). */
void *sp__locale_push(void);
void sp__locale_pop(void *previous);

/* --- diagnostics --------------------------------------------------------- */
void sp__diag_addf(sp_diagnostics *diag, const char *file, int line,
                   const char *fmt, ...) SP__PRINTF(4, 5);

/* --- files and paths ----------------------------------------------------- */
/* Join dir and rel with one '/'. Owned. */
char *sp__path_join(const char *dir, const char *rel);
/* Check that rel (from an input file) is a relative path that stays inside
 * root: no absolute path, no backslash, no empty component, no "..", no
 * symlink that leads out.  On success *out (owned, may be NULL) is root/rel.
 * Returns 0 when safe, -1 with a reason in *why (static string) else.
 * Does not require the file to exist; see sp__path_exists. */
int sp__path_inside(const char *root, const char *rel, char **out,
                    const char **why);
int sp__path_exists(const char *path);     /* regular file */
int sp__dir_exists(const char *path);
/* The regular files in dir whose names end in suffix, sorted byte-wise
 * (names only, owned).  A missing dir gives an empty list and 0. */
sp_status sp__list_dir(const char *dir, const char *suffix, sp__strlist *out);
/* Create dir and its parents (mode 0777 & umask). */
sp_status sp__mkdirs(const char *dir);
/* Write data to path atomically: path.tmp-PID, fsync-free rename. */
sp_status sp__write_file_atomic(const char *path, const char *data, size_t len);
/* The same; on SP_ERROR_IO *stage (when not NULL) says which step failed
 * ("cannot write", "cannot rename the temporary file onto it") and errno
 * why.  On any failure no file is left under path or the temporary name. */
sp_status sp__write_file_atomic_stage(const char *path, const char *data, size_t len,
                                      const char **stage);
/* The machine's physical memory in bytes (0 when unknown): sizes whose
 * memory cannot be had are refused up front against it. */
uint64_t sp__physical_memory(void);
/* Read a whole file (NUL-terminated, owned). */
sp_status sp__read_file(const char *path, char **data, size_t *len);

/* --- XML (libxml2) ------------------------------------------------------- */
/* Opaque to avoid including libxml2 everywhere: xmlDoc / xmlNode. */
struct _xmlDoc;
struct _xmlNode;
/* Parse path safely: no entity expansion, no DTD loading, no network, a
 * DOCTYPE is refused.  Well-formedness errors go to diag as file:line.
 * Returns NULL on failure. */
struct _xmlDoc *sp__xml_read(const char *path, sp_diagnostics *diag);
/* The same for a document in memory; `name` is used in diagnostics. */
struct _xmlDoc *sp__xml_read_memory(const char *data, size_t len,
                                    const char *name, sp_diagnostics *diag);
/* Validate against the embedded schema `schema` ("database", "material",
 * "model", "environment", "scenario", "scene"...: the file names of
 * docs/schemas without .rng).  Each violation goes to diag.  0 when valid. */
int sp__xml_validate(struct _xmlDoc *doc, const char *schema,
                     const char *path, sp_diagnostics *diag);
void sp__xml_free(struct _xmlDoc *doc);
/* Attribute `name` of an element node: owned copy, or NULL when absent. */
char *sp__xml_attr(struct _xmlNode *node, const char *name);
/* The node's 1-based source line (0 when unknown). */
int sp__xml_line(struct _xmlNode *node);
/* First child element, next sibling element (skipping text/comments), or
 * NULL; and whether a node is the element `name`. */
struct _xmlNode *sp__xml_first_child(struct _xmlNode *node);
struct _xmlNode *sp__xml_next(struct _xmlNode *node);
int sp__xml_is(struct _xmlNode *node, const char *name);
const char *sp__xml_name(struct _xmlNode *node);
struct _xmlNode *sp__xml_root(struct _xmlDoc *doc);
/* The embedded schema text, or NULL. */
const char *sp__schema_text(const char *name);
/* Free cached compiled schemas (tests call it before leak checks; the
 * library also registers it with atexit). */
void sp__xml_cleanup(void);

#endif

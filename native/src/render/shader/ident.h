/*
 * ident.h - Blender's enum identifiers ("MULTIPLY", "F1", "LINEAR", ...) to
 * the node libraries' enum values: the one lookup behind every
 * sp__svm_*_parse function of node_math.h, node_color.h and
 * tex_procedural.h.  Static tables, no ownership.
 */
#ifndef SP_SHADER_IDENT_H
#define SP_SHADER_IDENT_H

#include <stddef.h>
#include <string.h>

typedef struct sp__svm_ident {
    const char *name;   /* Blender's RNA enum item identifier */
    int value;          /* the library's enum value */
} sp__svm_ident;

/* 0 and *out for a name of the table, -1 otherwise (also for NULL). */
static inline int sp__svm_ident_lookup(const sp__svm_ident *table, size_t n, const char *id,
                                       int *out)
{
    if (!id || !out)
        return -1;
    for (size_t i = 0; i < n; i++)
        if (strcmp(table[i].name, id) == 0) {
            *out = table[i].value;
            return 0;
        }
    return -1;
}

#define SP__SVM_IDENT_LOOKUP(table, id, out) \
    sp__svm_ident_lookup(table, sizeof(table) / sizeof((table)[0]), id, out)

#endif

/*
 * graph_nodes.c - the node registry (graph_nodes.h); the table itself is
 * generated from Blender 3.4 by scripts/gen_graph_nodes.py.
 */
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/graph_nodes.h"

#include "dataset/graph_nodes_table.inc"

#define NODE_COUNT ((int)(sizeof node_defs / sizeof node_defs[0]))

int sp__socket_type_size(sp__socket_type t)
{
    switch (t) {
    case SP__SOCK_FLOAT: return 1;
    case SP__SOCK_VECTOR: return 3;
    case SP__SOCK_COLOR: return 4;
    default: return 0;
    }
}

const char *sp__socket_type_name(sp__socket_type t)
{
    static const char *const names[] = {"float", "vector", "color", "shader"};
    return (unsigned)t < 4 ? names[t] : "?";
}

static int def_cmp(const void *key, const void *elem)
{
    return strcmp(key, ((const sp__node_def *)elem)->type);
}

const sp__node_def *sp__graph_node_find(const char *type)
{
    if (!type)
        return NULL;
    return bsearch(type, node_defs, (size_t)NODE_COUNT, sizeof node_defs[0], def_cmp);
}

int sp__graph_node_count(void) { return NODE_COUNT; }

const sp__node_def *sp__graph_node_at(int i)
{
    return i >= 0 && i < NODE_COUNT ? &node_defs[i] : NULL;
}

static int find_socket(const sp__socket_def *s, int n, const char *id)
{
    for (int i = 0; i < n; i++)
        if (strcmp(s[i].id, id) == 0)
            return i;
    return -1;
}

int sp__graph_node_input(const sp__node_def *d, const char *id)
{
    return d && id ? find_socket(d->inputs, d->input_count, id) : -1;
}

int sp__graph_node_output(const sp__node_def *d, const char *id)
{
    return d && id ? find_socket(d->outputs, d->output_count, id) : -1;
}

int sp__graph_node_prop(const sp__node_def *d, const char *name)
{
    if (!d || !name)
        return -1;
    for (int i = 0; i < d->prop_count; i++)
        if (strcmp(d->props[i].name, name) == 0)
            return i;
    return -1;
}

int sp__graph_prop_check(const sp__prop_def *p, const char *value)
{
    if (!p || !value)
        return -1;
    switch (p->kind) {
    case SP__PROP_ENUM:
        for (const char *const *it = p->items; *it; it++)
            if (strcmp(*it, value) == 0)
                return 0;
        return -1;
    case SP__PROP_BOOL:
        return strcmp(value, "0") == 0 || strcmp(value, "1") == 0 ? 0 : -1;
    case SP__PROP_INT: {
        int64_t v;
        return sp__parse_int64(value, &v);
    }
    case SP__PROP_FLOAT: {
        double v;
        return sp__parse_double(value, &v);
    }
    case SP__PROP_STRING:
        return 0;
    }
    return -1;
}

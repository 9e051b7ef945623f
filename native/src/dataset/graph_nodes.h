/*
 * graph_nodes.h - the registry of shader-graph node types
 * (docs/format-graph.md): for every supported Blender 3.4 shader node, its
 * input and output sockets (Blender's socket identifiers, names, types and
 * default values) and the properties the file may set (enum items,
 * booleans, ints, floats, strings, with Blender's defaults).  The parser
 * (graph.c) checks every <node>, <prop>, <input> and <link> against it.
 *
 * The table (graph_nodes_table.inc) is generated from Blender itself by
 * scripts/gen_graph_nodes.py.  Everything here is static, read-only data:
 * thread-safe, nothing to free.  Internal (sp__).
 */
#ifndef SP_GRAPH_NODES_H
#define SP_GRAPH_NODES_H

typedef enum sp__socket_type {
    SP__SOCK_FLOAT = 0,   /* one float (Blender VALUE and INT sockets) */
    SP__SOCK_VECTOR,      /* three floats */
    SP__SOCK_COLOR,       /* four floats, RGBA, linear */
    SP__SOCK_SHADER       /* a closure: links only to shader sockets */
} sp__socket_type;

/* The number of floats of a value of this type (shader: 0). */
int sp__socket_type_size(sp__socket_type t);
/* "float", "vector", "color", "shader". */
const char *sp__socket_type_name(sp__socket_type t);

typedef struct sp__socket_def {
    const char *id;          /* Blender's identifier: what the file names */
    const char *name;        /* Blender's display name */
    sp__socket_type type;
    float def[4];            /* default value (inputs; Value/RGB outputs) */
} sp__socket_def;

typedef enum sp__prop_kind {
    SP__PROP_ENUM = 0,       /* one of items */
    SP__PROP_BOOL,           /* "0" or "1" */
    SP__PROP_INT,            /* a decimal integer */
    SP__PROP_FLOAT,          /* a number */
    SP__PROP_STRING          /* free text (attribute / UV map names) */
} sp__prop_kind;

typedef struct sp__prop_def {
    const char *name;        /* Blender RNA identifier */
    sp__prop_kind kind;
    const char *const *items;/* SP__PROP_ENUM: NULL-terminated identifiers */
    const char *def;         /* Blender's default, as the file would write it */
} sp__prop_def;

/* Node flags. */
#define SP__NODE_CLOSURE 1u  /* has a shader output */
#define SP__NODE_RAMP 2u     /* takes a <ramp> child (ValToRGB) */
#define SP__NODE_CURVE 4u    /* takes a <curve> child (RGB/Vector/Float Curves) */
#define SP__NODE_IMAGE 8u    /* takes an <image> child (TexImage) */

typedef struct sp__node_def {
    const char *type;        /* bl_idname without "ShaderNode" */
    const char *label;       /* Blender's bl_label */
    const sp__socket_def *inputs;
    int input_count;
    const sp__socket_def *outputs;
    int output_count;
    const sp__prop_def *props;
    int prop_count;
    unsigned flags;          /* SP__NODE_* */
} sp__node_def;

/* The definition of a node type, or NULL when it is not supported. */
const sp__node_def *sp__graph_node_find(const char *type);
/* The number of node types and the i-th (sorted by type). */
int sp__graph_node_count(void);
const sp__node_def *sp__graph_node_at(int i);
/* Index of the input / output socket with identifier id, or -1. */
int sp__graph_node_input(const sp__node_def *d, const char *id);
int sp__graph_node_output(const sp__node_def *d, const char *id);
/* Index of the property `name`, or -1. */
int sp__graph_node_prop(const sp__node_def *d, const char *name);
/* 0 when value is allowed for property p (an enum item, 0/1, an integer, a
 * number, any string), -1 else. */
int sp__graph_prop_check(const sp__prop_def *p, const char *value);

#endif

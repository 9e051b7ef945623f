/*
 * graph.c - parsing and checking a material's <graph> (graph.h,
 * docs/format-graph.md).
 */
#define _POSIX_C_SOURCE 200809L
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#include "base/internal.h"
#include "dataset/graph.h"

typedef struct _xmlNode xml_node;

typedef struct parser {
    sp__graph *g;
    const char *file;
    const char *db_dir;
    sp_diagnostics *diag;
    int errors;
    int oom;
} parser;

static void err(parser *P, int line, const char *fmt, ...) SP__PRINTF(3, 4);
static void err(parser *P, int line, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *msg = sp__vasprintf(fmt, ap);
    va_end(ap);
    P->errors++;
    if (!msg || sp_diagnostics_add(P->diag, P->file, line, msg) != SP_OK)
        P->oom = 1;
    free(msg);
}

static void *xcalloc(parser *P, size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size);
    if (!p)
        P->oom = 1;
    return p;
}

/* An attribute, owned; NULL when absent. */
static char *attr(xml_node *n, const char *name) { return sp__xml_attr(n, name); }

static size_t count_children(xml_node *e, const char *name)
{
    size_t k = 0;
    for (xml_node *n = sp__xml_first_child(e); n; n = sp__xml_next(n))
        k += sp__xml_is(n, name) ? 1 : 0;
    return k;
}

static int parse_floats(const char *s, float *out, int n)
{
    double d[4];
    if (n < 1 || n > 4 || sp__parse_doubles(s, d, (size_t)n) != 0)
        return -1;
    for (int i = 0; i < n; i++)
        out[i] = (float)d[i];
    return 0;
}

/* How many numbers s holds (white-space separated). */
static int count_numbers(const char *s)
{
    int k = 0, in = 0;
    for (; *s; s++) {
        int sp = *s == ' ' || *s == '\t' || *s == '\n' || *s == '\r';
        if (!sp && !in)
            k++;
        in = !sp;
    }
    return k;
}

/* <input name value> / <output name value> of node n. */
static void read_value(parser *P, sp__graph_node *n, xml_node *e, int output)
{
    int line = sp__xml_line(e);
    char *name = attr(e, "name"), *value = attr(e, "value");
    const sp__node_def *d = n->def;
    int k = output ? sp__graph_node_output(d, name) : sp__graph_node_input(d, name);
    if (k < 0) {
        err(P, line, "node '%s' (%s) has no %s socket '%s'", n->id, d->type,
            output ? "output" : "input", name ? name : "");
    } else {
        const sp__socket_def *s = output ? &d->outputs[k] : &d->inputs[k];
        int size = sp__socket_type_size(s->type);
        sp__graph_value *v = output ? &n->outputs[n->output_count] : &n->inputs[n->input_count];
        memcpy(v->v, s->def, sizeof v->v);
        if (output && strcmp(d->type, "Value") != 0 && strcmp(d->type, "RGB") != 0) {
            err(P, line, "node '%s' (%s): only Value and RGB nodes have output values",
                n->id, d->type);
        } else if (size == 0) {
            err(P, line, "node '%s' (%s): '%s' is a shader socket and has no value", n->id,
                d->type, s->id);
        } else if (!value || count_numbers(value) != size ||
                   parse_floats(value, v->v, size) != 0) {
            err(P, line, "node '%s' (%s): %s '%s' is a %s socket: its value must be %d number%s, "
                "not '%s'", n->id, d->type, output ? "output" : "input", s->id,
                sp__socket_type_name(s->type), size, size > 1 ? "s" : "", value ? value : "");
        } else {
            for (size_t i = 0; i < (output ? n->output_count : n->input_count); i++)
                if ((output ? n->outputs : n->inputs)[i].socket == k)
                    err(P, line, "node '%s' (%s): %s '%s' is given twice", n->id, d->type,
                        output ? "output" : "input", s->id);
            v->socket = k;
            v->line = line;
            if (output)
                n->output_count++;
            else
                n->input_count++;
        }
    }
    free(name);
    free(value);
}

static void read_prop(parser *P, sp__graph_node *n, xml_node *e)
{
    int line = sp__xml_line(e);
    char *name = attr(e, "name"), *value = attr(e, "value");
    int k = sp__graph_node_prop(n->def, name);
    if (k < 0) {
        err(P, line, "node '%s' (%s) has no property '%s'", n->id, n->def->type,
            name ? name : "");
    } else if (sp__graph_prop_check(&n->def->props[k], value ? value : "") != 0) {
        const sp__prop_def *p = &n->def->props[k];
        sp__buf b = {0};
        if (p->kind == SP__PROP_ENUM)
            for (const char *const *it = p->items; *it; it++) {
                sp__buf_puts(&b, it == p->items ? "" : " ");
                sp__buf_puts(&b, *it);
            }
        else
            sp__buf_puts(&b, p->kind == SP__PROP_BOOL ? "0 1" : p->kind == SP__PROP_INT
                                                                 ? "an integer" : "a number");
        err(P, line, "node '%s' (%s): '%s' is not a value of property '%s' (%s)", n->id,
            n->def->type, value ? value : "", p->name, b.data ? b.data : "");
        sp__buf_free(&b);
    } else {
        for (size_t i = 0; i < n->prop_count; i++)
            if (strcmp(n->props[i].name, name) == 0)
                err(P, line, "node '%s' (%s): property '%s' is given twice", n->id,
                    n->def->type, name);
        sp__graph_prop *p = &n->props[n->prop_count++];
        p->name = name;
        p->value = value;
        p->line = line;
        return;
    }
    free(name);
    free(value);
}

static void read_ramp(parser *P, sp__graph_node *n, xml_node *e)
{
    int line = sp__xml_line(e);
    if (!(n->def->flags & SP__NODE_RAMP)) {
        err(P, line, "node '%s' (%s) takes no <ramp>", n->id, n->def->type);
        return;
    }
    if (n->ramp) {
        err(P, line, "node '%s' (%s): more than one <ramp>", n->id, n->def->type);
        return;
    }
    sp__graph_ramp *r = n->ramp = xcalloc(P, 1, sizeof *r);
    if (!r)
        return;
    r->interpolation = attr(e, "interpolation");
    r->color_mode = attr(e, "color_mode");
    r->hue_interpolation = attr(e, "hue_interpolation");
    if (!r->interpolation)
        r->interpolation = sp__strdup("LINEAR");
    if (!r->color_mode)
        r->color_mode = sp__strdup("RGB");
    if (!r->hue_interpolation)
        r->hue_interpolation = sp__strdup("NEAR");
    r->stops = xcalloc(P, count_children(e, "stop"), sizeof *r->stops);
    if (!r->stops)
        return;
    for (xml_node *s = sp__xml_first_child(e); s; s = sp__xml_next(s)) {
        char *pos = attr(s, "position"), *col = attr(s, "color");
        sp__graph_stop *st = &r->stops[r->stop_count];
        if (!pos || parse_floats(pos, &st->position, 1) != 0 || !col ||
            count_numbers(col) != 4 || parse_floats(col, st->color, 4) != 0)
            err(P, sp__xml_line(s), "node '%s' (%s): a <stop> needs position (a number) and "
                "color (4 numbers, RGBA)", n->id, n->def->type);
        else if (r->stop_count && st->position < r->stops[r->stop_count - 1].position)
            err(P, sp__xml_line(s), "node '%s' (%s): ramp stops must be in ascending position",
                n->id, n->def->type);
        else
            r->stop_count++;
        free(pos);
        free(col);
    }
    if (!r->stop_count)
        err(P, line, "node '%s' (%s): a <ramp> needs at least one <stop>", n->id, n->def->type);
}

static void read_curve(parser *P, sp__graph_node *n, xml_node *e)
{
    int line = sp__xml_line(e);
    if (!(n->def->flags & SP__NODE_CURVE)) {
        err(P, line, "node '%s' (%s) takes no <curve>", n->id, n->def->type);
        return;
    }
    if (n->curve) {
        err(P, line, "node '%s' (%s): more than one <curve>", n->id, n->def->type);
        return;
    }
    sp__graph_curve *c = n->curve = xcalloc(P, 1, sizeof *c);
    float *v = c ? xcalloc(P, 3 * SP__GRAPH_CURVE_SIZE, sizeof *v) : NULL;
    if (!v)
        return;
    c->values = v;
    char *mn = attr(e, "min_x"), *mx = attr(e, "max_x"), *ext = attr(e, "extend");
    char *vals = attr(e, "values");
    c->extrapolate = !ext || strcmp(ext, "EXTRAPOLATED") == 0;
    if (!mn || !mx || parse_floats(mn, &c->min_x, 1) != 0 || parse_floats(mx, &c->max_x, 1) != 0 ||
        !(c->max_x > c->min_x)) {
        err(P, line, "node '%s' (%s): <curve> needs min_x < max_x (numbers)", n->id,
            n->def->type);
    } else {
        /* 768 numbers */
        const char *s = vals ? vals : "";
        int k = 0;
        while (k < 3 * SP__GRAPH_CURVE_SIZE) {
            while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
                s++;
            if (!*s)
                break;
            char *end = NULL;
            double d = strtod(s, &end);
            if (end == s || !isfinite(d))
                break;
            v[k++] = (float)d;
            s = end;
        }
        while (*s == ' ' || *s == '\t' || *s == '\n' || *s == '\r')
            s++;
        if (k != 3 * SP__GRAPH_CURVE_SIZE || *s)
            err(P, line, "node '%s' (%s): <curve values> must be %d numbers (%d points of 3 "
                "channels)", n->id, n->def->type, 3 * SP__GRAPH_CURVE_SIZE, SP__GRAPH_CURVE_SIZE);
    }
    free(mn);
    free(mx);
    free(ext);
    free(vals);
}

static void read_image(parser *P, sp__graph_node *n, xml_node *e)
{
    int line = sp__xml_line(e);
    if (!(n->def->flags & SP__NODE_IMAGE)) {
        err(P, line, "node '%s' (%s) takes no <image>", n->id, n->def->type);
        return;
    }
    if (n->image) {
        err(P, line, "node '%s' (%s): more than one <image>", n->id, n->def->type);
        return;
    }
    sp__graph_image *im = n->image = xcalloc(P, 1, sizeof *im);
    if (!im)
        return;
    char *file = attr(e, "file"), *cs = attr(e, "colorspace");
    const char *why = NULL;
    char *full = NULL;
    if (!file || sp__path_inside(P->db_dir, file, &full, &why) != 0)
        err(P, line, "image file '%s': %s", file ? file : "", why ? why : "missing");
    else if (!sp__path_exists(full))
        err(P, line, "image file '%s' does not exist in the database folder", file);
    free(full);
    im->file = file;
    if (!cs || strcmp(cs, "srgb") == 0)
        im->colorspace = SP__GRAPH_CS_SRGB;
    else if (strcmp(cs, "linear") == 0)
        im->colorspace = SP__GRAPH_CS_LINEAR;
    else if (strcmp(cs, "non-color") == 0)
        im->colorspace = SP__GRAPH_CS_NONCOLOR;
    else
        err(P, line, "image '%s': colorspace '%s' is not one of srgb, linear, non-color",
            file ? file : "", cs);
    free(cs);
}

static void read_node(parser *P, sp__graph_node *n, xml_node *e)
{
    n->line = sp__xml_line(e);
    n->id = attr(e, "id");
    n->label = attr(e, "label");
    char *type = attr(e, "type");
    if (!n->id)
        n->id = sp__strdup("");
    n->def = sp__graph_node_find(type);
    if (!n->def) {
        err(P, n->line, "node '%s': unknown node type '%s' (see docs/format-graph.md for the "
            "supported nodes)", n->id, type ? type : "");
        free(type);
        return;
    }
    free(type);
    if (strchr(n->id, '.'))
        err(P, n->line, "node id '%s' contains a '.'", n->id);
    n->props = xcalloc(P, count_children(e, "prop"), sizeof *n->props);
    n->inputs = xcalloc(P, count_children(e, "input"), sizeof *n->inputs);
    n->outputs = xcalloc(P, count_children(e, "output"), sizeof *n->outputs);
    if (P->oom)
        return;
    for (xml_node *c = sp__xml_first_child(e); c; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "prop"))
            read_prop(P, n, c);
        else if (sp__xml_is(c, "input"))
            read_value(P, n, c, 0);
        else if (sp__xml_is(c, "output"))
            read_value(P, n, c, 1);
        else if (sp__xml_is(c, "ramp"))
            read_ramp(P, n, c);
        else if (sp__xml_is(c, "curve"))
            read_curve(P, n, c);
        else if (sp__xml_is(c, "image"))
            read_image(P, n, c);
    }
    if ((n->def->flags & SP__NODE_RAMP) && !n->ramp)
        err(P, n->line, "node '%s' (%s) needs a <ramp>", n->id, n->def->type);
    if ((n->def->flags & SP__NODE_IMAGE) && !n->image)
        err(P, n->line, "node '%s' (%s) needs an <image>", n->id, n->def->type);
    if ((n->def->flags & SP__NODE_CURVE) && !n->curve)
        err(P, n->line, "node '%s' (%s) needs a <curve>", n->id, n->def->type);
}

long sp__graph_find_node(const sp__graph *g, const char *id)
{
    if (!g || !id)
        return -1;
    for (size_t i = 0; i < g->node_count; i++)
        if (g->nodes[i].id && strcmp(g->nodes[i].id, id) == 0)
            return (long)i;
    return -1;
}

/* "NODE.SOCKET" into a node index and a socket index (output or input). */
static int resolve_ref(parser *P, int line, const char *what, const char *ref, int output,
                       size_t *node, int *socket)
{
    const char *dot = ref ? strchr(ref, '.') : NULL;
    if (!dot || dot == ref || !dot[1]) {
        err(P, line, "%s '%s' is not NODE.SOCKET", what, ref ? ref : "");
        return -1;
    }
    char *id = sp__strndup(ref, (size_t)(dot - ref));
    if (!id) {
        P->oom = 1;
        return -1;
    }
    long k = sp__graph_find_node(P->g, id);
    int rc = -1;
    if (k < 0) {
        err(P, line, "%s '%s': there is no node '%s'", what, ref, id);
    } else {
        const sp__graph_node *n = &P->g->nodes[k];
        if (!n->def) {
            rc = -2; /* already reported: unknown type */
        } else {
            int s = output ? sp__graph_node_output(n->def, dot + 1)
                           : sp__graph_node_input(n->def, dot + 1);
            if (s < 0) {
                err(P, line, "%s '%s': node '%s' (%s) has no %s socket '%s'", what, ref, id,
                    n->def->type, output ? "output" : "input", dot + 1);
            } else {
                *node = (size_t)k;
                *socket = s;
                rc = 0;
            }
        }
    }
    free(id);
    return rc;
}

const sp__graph_link *sp__graph_input_link(const sp__graph *g, size_t node, int socket)
{
    for (size_t i = 0; i < g->link_count; i++)
        if (g->links[i].to_node == node && g->links[i].to_socket == socket)
            return &g->links[i];
    return NULL;
}

void sp__graph_input_value(const sp__graph *g, size_t node, int socket, float out[4])
{
    const sp__graph_node *n = &g->nodes[node];
    memcpy(out, n->def->inputs[socket].def, 4 * sizeof(float));
    for (size_t i = 0; i < n->input_count; i++)
        if (n->inputs[i].socket == socket)
            memcpy(out, n->inputs[i].v, 4 * sizeof(float));
}

static void output_value(const sp__graph *g, size_t node, int socket, float out[4])
{
    const sp__graph_node *n = &g->nodes[node];
    memcpy(out, n->def->outputs[socket].def, 4 * sizeof(float));
    for (size_t i = 0; i < n->output_count; i++)
        if (n->outputs[i].socket == socket)
            memcpy(out, n->outputs[i].v, 4 * sizeof(float));
}

static void read_link(parser *P, xml_node *e)
{
    int line = sp__xml_line(e);
    char *from = attr(e, "from"), *to = attr(e, "to");
    sp__graph_link l = {0, 0, 0, 0, line};
    int a = resolve_ref(P, line, "link from", from, 1, &l.from_node, &l.from_socket);
    int b = resolve_ref(P, line, "link to", to, 0, &l.to_node, &l.to_socket);
    if (a == 0 && b == 0) {
        const sp__socket_def *fs = &P->g->nodes[l.from_node].def->outputs[l.from_socket];
        const sp__socket_def *ts = &P->g->nodes[l.to_node].def->inputs[l.to_socket];
        if ((fs->type == SP__SOCK_SHADER) != (ts->type == SP__SOCK_SHADER)) {
            err(P, line, "link from '%s' to '%s': a %s socket cannot link to a %s socket "
                "(shader sockets link only to shader sockets)", from, to,
                sp__socket_type_name(fs->type), sp__socket_type_name(ts->type));
        } else if (sp__graph_input_link(P->g, l.to_node, l.to_socket)) {
            err(P, line, "link to '%s': that input is already linked", to);
        } else {
            P->g->links[P->g->link_count++] = l;
        }
    }
    free(from);
    free(to);
}

/* Depth-first search for a cycle; state 0 new, 1 on the stack, 2 done. */
static int find_cycle(const sp__graph *g, size_t n, unsigned char *state, size_t *path,
                      size_t depth, size_t *len)
{
    state[n] = 1;
    path[depth] = n;
    for (size_t i = 0; i < g->link_count; i++) {
        if (g->links[i].to_node != n)
            continue;
        size_t m = g->links[i].from_node;
        if (state[m] == 1) {
            /* the cycle is path[k .. depth] where path[k] == m */
            size_t k = 0;
            while (path[k] != m)
                k++;
            memmove(path, path + k, (depth - k + 1) * sizeof *path);
            *len = depth - k + 1;
            return 1;
        }
        if (state[m] == 0 && find_cycle(g, m, state, path, depth + 1, len))
            return 1;
    }
    state[n] = 2;
    return 0;
}

static void check_cycles(parser *P)
{
    sp__graph *g = P->g;
    unsigned char *state = xcalloc(P, g->node_count, 1);
    size_t *path = xcalloc(P, g->node_count, sizeof *path);
    for (size_t i = 0; state && path && i < g->node_count; i++) {
        size_t len = 0;
        if (state[i] == 0 && find_cycle(g, i, state, path, 0, &len)) {
            /* path[k + 1] feeds path[k]; print in the direction of the data,
             * from path[0] round to itself */
            sp__buf b = {0};
            sp__buf_puts(&b, g->nodes[path[0]].id);
            for (size_t k = len; k-- > 1;) {
                sp__buf_puts(&b, " -> ");
                sp__buf_puts(&b, g->nodes[path[k]].id);
            }
            sp__buf_puts(&b, " -> ");
            sp__buf_puts(&b, g->nodes[path[0]].id);
            err(P, g->nodes[path[0]].line, "the graph has a cycle: %s", b.data ? b.data : "");
            sp__buf_free(&b);
            break;
        }
    }
    free(state);
    free(path);
}

static void read_output(parser *P, xml_node *e, int *seen)
{
    int line = sp__xml_line(e);
    sp__graph *g = P->g;
    if (*seen) {
        err(P, line, "more than one <output> in the graph");
        return;
    }
    *seen = 1;
    char *surface = attr(e, "surface"), *disp = attr(e, "displacement");
    char *volume = attr(e, "volume");
    if (!surface) {
        err(P, line, "<output> has no surface: a graph material needs a surface shader");
    } else if (resolve_ref(P, line, "output surface", surface, 1, &g->surface_node,
                           &g->surface_socket) == 0) {
        if (g->nodes[g->surface_node].def->outputs[g->surface_socket].type != SP__SOCK_SHADER)
            err(P, line, "output surface '%s' is not a shader socket", surface);
        else
            *seen = 2;
    }
    if (disp && resolve_ref(P, line, "output displacement", disp, 1, &g->displacement_node,
                            &g->displacement_socket) == 0) {
        if (g->nodes[g->displacement_node].def->outputs[g->displacement_socket].type ==
            SP__SOCK_SHADER)
            err(P, line, "output displacement '%s' is a shader socket: it must be a vector "
                "(or float) socket", disp);
        else
            g->has_displacement = 1;
    }
    g->volume_dropped = volume && strcmp(volume, "1") == 0;
    free(surface);
    free(disp);
    free(volume);
}

static void read_expose(parser *P, xml_node *e)
{
    sp__graph *g = P->g;
    int line = sp__xml_line(e);
    char *name = attr(e, "name"), *node = attr(e, "node"), *socket = attr(e, "socket");
    char *type = attr(e, "type"), *palette = attr(e, "palette");
    char *mn = attr(e, "min"), *mx = attr(e, "max");
    sp__graph_expose *x = &g->exposes[g->expose_count];
    long k = sp__graph_find_node(g, node);
    if (!name || !*name) {
        err(P, line, "<expose> needs a name");
    } else if (sp__graph_find_expose(g, name) >= 0) {
        err(P, line, "exposed input '%s' is declared twice", name);
    } else if (k < 0) {
        err(P, line, "exposed input '%s': there is no node '%s'", name, node ? node : "");
    } else if (g->nodes[k].def) {
        const sp__graph_node *n = &g->nodes[k];
        int s = sp__graph_node_input(n->def, socket);
        int is_out = 0;
        if (s < 0 && (strcmp(n->def->type, "Value") == 0 || strcmp(n->def->type, "RGB") == 0)) {
            s = sp__graph_node_output(n->def, socket);
            is_out = s >= 0;
        }
        const sp__socket_def *sd = s < 0 ? NULL : is_out ? &n->def->outputs[s] : &n->def->inputs[s];
        const char *tn = sd ? sp__socket_type_name(sd->type) : "";
        if (!sd) {
            err(P, line, "exposed input '%s': node '%s' (%s) has no input socket '%s'", name,
                n->id, n->def->type, socket ? socket : "");
        } else if (sd->type == SP__SOCK_SHADER) {
            err(P, line, "exposed input '%s': '%s' is a shader socket", name, sd->id);
        } else if (!is_out && sp__graph_input_link(g, (size_t)k, s)) {
            err(P, line, "exposed input '%s': input '%s' of node '%s' is linked, so it has no "
                "value to replace", name, sd->id, n->id);
        } else if (type && strcmp(type, tn) != 0) {
            err(P, line, "exposed input '%s' has type '%s' but socket '%s' of node '%s' is a %s "
                "socket", name, type, sd->id, n->id, tn);
        } else if (palette && strcmp(palette, "1") == 0 && sd->type != SP__SOCK_COLOR) {
            err(P, line, "exposed input '%s': only a color input can be driven by a palette",
                name);
        } else if (palette && strcmp(palette, "1") == 0 && g->palette_expose >= 0) {
            err(P, line, "exposed input '%s': '%s' is already the palette input (at most one)",
                name, g->exposes[g->palette_expose].name);
        } else {
            x->name = name;
            name = NULL;
            x->node = (size_t)k;
            x->socket = s;
            x->is_output = is_out;
            x->type = sd->type;
            x->line = line;
            if (is_out)
                output_value(g, (size_t)k, s, x->value);
            else
                sp__graph_input_value(g, (size_t)k, s, x->value);
            if (mn && parse_floats(mn, &x->min, 1) == 0)
                x->has_min = 1;
            if (mx && parse_floats(mx, &x->max, 1) == 0)
                x->has_max = 1;
            if ((mn && !x->has_min) || (mx && !x->has_max))
                err(P, line, "exposed input '%s': min and max must be numbers", x->name);
            if (palette && strcmp(palette, "1") == 0) {
                x->palette = 1;
                g->palette_expose = (int)g->expose_count;
            }
            g->expose_count++;
        }
    }
    free(name);
    free(node);
    free(socket);
    free(type);
    free(palette);
    free(mn);
    free(mx);
}

long sp__graph_find_expose(const sp__graph *g, const char *name)
{
    if (!g || !name)
        return -1;
    for (size_t i = 0; i < g->expose_count; i++)
        if (strcmp(g->exposes[i].name, name) == 0)
            return (long)i;
    return -1;
}

sp_status sp__graph_parse(xml_node *elem, const char *file, const char *db_dir,
                          sp_diagnostics *diag, sp__graph **out)
{
    *out = NULL;
    parser P = {NULL, file, db_dir, diag, 0, 0};
    sp__graph *g = P.g = calloc(1, sizeof *g);
    if (!g)
        return SP_ERROR_OUT_OF_MEMORY;
    g->file = sp__strdup(file);
    g->line = sp__xml_line(elem);
    g->palette_expose = -1;
    g->nodes = xcalloc(&P, count_children(elem, "node"), sizeof *g->nodes);
    g->links = xcalloc(&P, count_children(elem, "link"), sizeof *g->links);
    g->exposes = xcalloc(&P, count_children(elem, "expose"), sizeof *g->exposes);
    g->dropped = xcalloc(&P, count_children(elem, "dropped"), sizeof *g->dropped);
    if (P.oom || !g->file) {
        sp__graph_free(g);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    /* nodes first, so links may come before the nodes they name */
    for (xml_node *c = sp__xml_first_child(elem); c && !P.oom; c = sp__xml_next(c)) {
        if (!sp__xml_is(c, "node"))
            continue;
        sp__graph_node *n = &g->nodes[g->node_count++];
        read_node(&P, n, c);
        for (size_t i = 0; i + 1 < g->node_count; i++)
            if (strcmp(g->nodes[i].id, n->id) == 0) {
                err(&P, n->line, "node id '%s' is used twice (first at line %d)", n->id,
                    g->nodes[i].line);
                break;
            }
    }
    int seen_output = 0;
    for (xml_node *c = sp__xml_first_child(elem); c && !P.oom; c = sp__xml_next(c)) {
        if (sp__xml_is(c, "link"))
            read_link(&P, c);
        else if (sp__xml_is(c, "output"))
            read_output(&P, c, &seen_output);
        else if (sp__xml_is(c, "dropped")) {
            sp__graph_dropped *d = &g->dropped[g->dropped_count++];
            d->node = attr(c, "node");
            d->type = attr(c, "type");
            d->reason = attr(c, "reason");
            d->line = sp__xml_line(c);
        }
    }
    if (!seen_output)
        err(&P, g->line, "the graph has no <output surface=\"NODE.SOCKET\">: a graph material "
            "needs a surface shader");
    for (xml_node *c = sp__xml_first_child(elem); c && !P.oom; c = sp__xml_next(c))
        if (sp__xml_is(c, "expose"))
            read_expose(&P, c);
    if (!P.oom && !P.errors)
        check_cycles(&P);
    if (P.oom) {
        sp__graph_free(g);
        return SP_ERROR_OUT_OF_MEMORY;
    }
    if (P.errors) {
        sp__graph_free(g);
        return SP_ERROR_INVALID_INPUT;
    }
    *out = g;
    return SP_OK;
}

void sp__graph_warnings(const sp__graph *g, const char *material_id, sp_diagnostics *diag)
{
    if (!g)
        return;
    for (size_t i = 0; i < g->dropped_count; i++) {
        const sp__graph_dropped *d = &g->dropped[i];
        sp__diag_addf(diag, g->file, d->line,
                      "warning: material '%s' lost node '%s' (%s) in the export: %s", material_id,
                      d->node ? d->node : "?", d->type ? d->type : "?",
                      d->reason ? d->reason : "no reason given");
    }
    if (g->volume_dropped)
        sp__diag_addf(diag, g->file, g->line,
                      "warning: material '%s': its Volume shader was dropped (volumes are not "
                      "rendered)", material_id);
}

void sp__graph_free(sp__graph *g)
{
    if (!g)
        return;
    for (size_t i = 0; i < g->node_count; i++) {
        sp__graph_node *n = &g->nodes[i];
        free((char *)n->id);
        free((char *)n->label);
        for (size_t k = 0; k < n->prop_count; k++) {
            free((char *)n->props[k].name);
            free((char *)n->props[k].value);
        }
        free(n->props);
        free(n->inputs);
        free(n->outputs);
        if (n->ramp) {
            free((char *)n->ramp->interpolation);
            free((char *)n->ramp->color_mode);
            free((char *)n->ramp->hue_interpolation);
            free(n->ramp->stops);
            free(n->ramp);
        }
        if (n->curve) {
            free(n->curve->values);
            free(n->curve);
        }
        if (n->image) {
            free((char *)n->image->file);
            free(n->image);
        }
    }
    free(g->nodes);
    free(g->links);
    for (size_t i = 0; i < g->expose_count; i++)
        free((char *)g->exposes[i].name);
    free(g->exposes);
    for (size_t i = 0; i < g->dropped_count; i++) {
        free((char *)g->dropped[i].node);
        free((char *)g->dropped[i].type);
        free((char *)g->dropped[i].reason);
    }
    free(g->dropped);
    free((char *)g->file);
    free(g);
}

/* --- the public view (synthpipe/database.h) -------------------------------- */

size_t sp_graph_expose_count(const sp_graph *graph) { return graph ? graph->expose_count : 0; }

sp_status sp_graph_expose(const sp_graph *graph, size_t i, sp_graph_expose_info *out)
{
    if (!graph || !out)
        return SP_ERROR_INVALID_ARGUMENT;
    if (i >= graph->expose_count)
        return SP_ERROR_OUT_OF_RANGE;
    const sp__graph_expose *x = &graph->exposes[i];
    memset(out, 0, sizeof *out);
    out->name = x->name;
    out->type = x->type == SP__SOCK_COLOR    ? SP_GRAPH_COLOR
                : x->type == SP__SOCK_VECTOR ? SP_GRAPH_VECTOR
                                             : SP_GRAPH_FLOAT;
    out->size = sp__socket_type_size(x->type);
    out->palette = x->palette;
    out->has_min = x->has_min;
    out->has_max = x->has_max;
    out->min = x->min;
    out->max = x->max;
    memcpy(out->value, x->value, sizeof out->value);
    out->source_line = x->line;
    return SP_OK;
}

long sp_graph_palette_expose(const sp_graph *graph)
{
    return graph ? graph->palette_expose : -1;
}

size_t sp_graph_dropped_count(const sp_graph *graph) { return graph ? graph->dropped_count : 0; }

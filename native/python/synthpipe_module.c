/*
 * synthpipe_module.c - the CPython extension `_synthpipe`: the synthpipe C
 * core (database, scenarios, the sampler and the batch path tracer) inside
 * Python, and so inside Blender.  API reference: docs/python-module.md.
 *
 * Multi-phase initialisation (PEP 489); every type is a heap type created
 * per module object and kept, with the exception type, in the module state,
 * so the module can be loaded in several interpreters and reloaded.
 *
 *   Error       exception; .status (e.g. "SP_ERROR_INVALID_INPUT") and
 *               .diagnostics, a list of (file, line, message); str() is the
 *               "file:line: message" lines
 *   Database    sp_database_open
 *   Scenario    sp_scenario_load
 *   Sampler     sp_sampler_new, .scene(i) -> dict (sp_sampler_resolve,
 *               sp_scene_xml, read back with the renderer's scene reader)
 *   Renderer    sp_renderer_new; .load(scene) -> Frame; .render(...) -> Frame
 *   Frame       sp_frame_load_memory / sp_frame_configure / sp_frame_render,
 *               progressive (samples accumulate), cancellable from any thread
 *   Pixels      one pass as a flat float32 buffer (buffer protocol, 'f')
 *   draw_text   the tile labels of the add-on's contact sheet (built-in
 *               6x10 bitmap font, label_font.h)
 *
 * Threads: rendering runs with the GIL released.  The progress callback of
 * sp_frame_render() is called from the rendering thread between passes; it
 * reads the cancel flags (atomics, no GIL) and takes the GIL with
 * PyGILState_Ensure() only to call a Python progress function.  One render
 * per renderer at a time (render.h): a second one raises RuntimeError.
 */
/* The stable ABI of CPython 3.11 (PEP 384): one binary, _synthpipe.abi3.so,
 * for every CPython from 3.11 on, so for every Blender from 4.2 (3.11) to
 * 5.x (3.13).  Only calls of the limited API are used. */
#define Py_LIMITED_API 0x030B0000
#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <math.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "label_font.h"
#include "synthpipe/database.h"
#include "synthpipe/render.h"
#include "synthpipe/sampler.h"
#include "synthpipe/scenario.h"
#include "synthpipe/scene.h"
#include "synthpipe/status.h"

/* --- module state ------------------------------------------------------------ */

typedef struct modstate {
    PyObject *error;
    PyTypeObject *database_type, *scenario_type, *sampler_type;
    PyTypeObject *renderer_type, *frame_type, *pixels_type;
} modstate;

static struct PyModuleDef sp_module_def;

static modstate *state_of_module(PyObject *module)
{
    return (modstate *)PyModule_GetState(module);
}

/* The state of the module that defined the type of `self` (the types
 * cannot be subclassed, so the type is always the module's own). */
static modstate *state_of(PyObject *self)
{
    return (modstate *)PyType_GetModuleState(Py_TYPE(self));
}

/* tp_free of a heap type (PyType_GetSlot: the limited API has no struct
 * members). */
static void type_free(PyTypeObject *tp, void *self)
{
    freefunc f = (freefunc)PyType_GetSlot(tp, Py_tp_free);
    f(self);
}

/* TypeError "MESSAGE, not TYPENAME" for a wrong argument. */
static void type_error(const char *message, PyObject *got)
{
    PyObject *name = PyType_GetName(Py_TYPE(got));
    if (name) {
        PyErr_Format(PyExc_TypeError, "%s, not %.100U", message, name);
        Py_DECREF(name);
    }
}

/* --- errors ---------------------------------------------------------------- */

/* Raise for a failed status: MemoryError, IndexError for OUT_OF_RANGE,
 * KeyError for NOT_FOUND when asked, else Error carrying the diagnostics. */
static PyObject *raise_status(modstate *st, sp_status status, const sp_diagnostics *diag,
                              const char *what)
{
    if (status == SP_ERROR_OUT_OF_MEMORY)
        return PyErr_NoMemory();
    PyObject *list = PyList_New(0);
    PyObject *lines = PyList_New(0);
    if (!list || !lines)
        goto fail;
    size_t n = diag ? sp_diagnostics_count(diag) : 0;
    for (size_t i = 0; i < n; i++) {
        const char *file = sp_diagnostics_file(diag, i);
        int line = sp_diagnostics_line(diag, i);
        const char *msg = sp_diagnostics_message(diag, i);
        PyObject *t = Py_BuildValue("(sis)", file, line, msg);
        PyObject *s = line > 0 ? PyUnicode_FromFormat("%s:%d: %s", file, line, msg)
                               : PyUnicode_FromFormat("%s: %s", file, msg);
        if (!t || !s || PyList_Append(list, t) < 0 || PyList_Append(lines, s) < 0) {
            Py_XDECREF(t);
            Py_XDECREF(s);
            goto fail;
        }
        Py_DECREF(t);
        Py_DECREF(s);
    }
    PyObject *text;
    if (n) {
        PyObject *sep = PyUnicode_FromString("\n");
        text = sep ? PyUnicode_Join(sep, lines) : NULL;
        Py_XDECREF(sep);
    } else {
        text = PyUnicode_FromFormat("%s: %s", what, sp_status_string(status));
    }
    if (!text)
        goto fail;
    PyObject *exc = PyObject_CallFunctionObjArgs(st->error, text, NULL);
    Py_DECREF(text);
    if (!exc)
        goto fail;
    PyObject *stname = PyUnicode_FromString(sp_status_string(status));
    if (!stname || PyObject_SetAttrString(exc, "status", stname) < 0 ||
        PyObject_SetAttrString(exc, "diagnostics", list) < 0) {
        Py_XDECREF(stname);
        Py_DECREF(exc);
        goto fail;
    }
    Py_DECREF(stname);
    PyErr_SetObject(st->error, exc);
    Py_DECREF(exc);
fail:
    Py_XDECREF(list);
    Py_XDECREF(lines);
    return NULL;
}

static sp_diagnostics *new_diag(void)
{
    sp_diagnostics *d = NULL;
    if (sp_diagnostics_new(&d) != SP_OK) {
        PyErr_NoMemory();
        return NULL;
    }
    return d;
}

/* A str or os.PathLike argument as an encoded bytes object (owned). */
static PyObject *fs_path(PyObject *arg)
{
    PyObject *out = NULL;
    if (!PyUnicode_FSConverter(arg, &out))
        return NULL;
    return out;
}

/* --- Database -------------------------------------------------------------- */

typedef struct DatabaseObject {
    PyObject_HEAD
    sp_database *db;
    PyObject *path;   /* str */
} DatabaseObject;

static int Database_init(DatabaseObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", NULL};
    PyObject *arg;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O:Database", kwlist, &arg))
        return -1;
    if (self->db) {
        PyErr_SetString(PyExc_RuntimeError, "Database is already open");
        return -1;
    }
    PyObject *bytes = fs_path(arg);
    if (!bytes)
        return -1;
    sp_diagnostics *diag = new_diag();
    if (!diag) {
        Py_DECREF(bytes);
        return -1;
    }
    sp_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sp_database_open(PyBytes_AsString(bytes), diag, &self->db);
    Py_END_ALLOW_THREADS
    if (status != SP_OK) {
        raise_status(state_of((PyObject *)self), status, diag, PyBytes_AsString(bytes));
        self->db = NULL;
        sp_diagnostics_free(diag);
        Py_DECREF(bytes);
        return -1;
    }
    sp_diagnostics_free(diag);
    self->path = PyUnicode_DecodeFSDefault(PyBytes_AsString(bytes));
    Py_DECREF(bytes);
    return self->path ? 0 : -1;
}

static void Database_dealloc(DatabaseObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    sp_database_free(self->db);
    Py_XDECREF(self->path);
    type_free(tp, self);
    Py_DECREF(tp);
}

static int db_ready(DatabaseObject *self)
{
    if (!self->db) {
        PyErr_SetString(PyExc_ValueError, "Database is not open");
        return 0;
    }
    return 1;
}

static PyObject *str_tuple(const char *const *items, size_t n)
{
    PyObject *t = PyTuple_New((Py_ssize_t)n);
    for (size_t i = 0; t && i < n; i++) {
        PyObject *s = PyUnicode_FromString(items[i]);
        if (!s) {
            Py_CLEAR(t);
            break;
        }
        PyTuple_SetItem(t, (Py_ssize_t)i, s);
    }
    return t;
}

/* dict[key] = value, stealing value; -1 on error (value NULL included). */
static int put(PyObject *d, const char *key, PyObject *value)
{
    if (!value)
        return -1;
    int r = PyDict_SetItemString(d, key, value);
    Py_DECREF(value);
    return r;
}

/* New dict d stored under key in parent (which then holds the only
 * reference); NULL on error. */
static PyObject *child_dict(PyObject *parent, const char *key)
{
    PyObject *d = PyDict_New();
    if (put(parent, key, d) < 0)
        return NULL;
    return d;
}

static PyObject *Database_info(DatabaseObject *self, PyObject *Py_UNUSED(ignored))
{
    if (!db_ready(self))
        return NULL;
    const sp_database *db = self->db;
    PyObject *out = PyDict_New();
    if (!out)
        return NULL;
    PyObject *mats, *models, *envs, *classes;
    if (put(out, "name", PyUnicode_FromString(sp_database_name(db))) < 0 ||
        put(out, "path", Py_NewRef(self->path)) < 0 || !(mats = child_dict(out, "materials")) ||
        !(models = child_dict(out, "models")) || !(envs = child_dict(out, "environments")) ||
        !(classes = child_dict(out, "classes")))
        goto fail;
    for (size_t i = 0; i < sp_database_material_count(db); i++) {
        const sp_material_info *m = sp_database_material(db, i);
        PyObject *d = child_dict(mats, m->id);
        if (!d || put(d, "name", PyUnicode_FromString(m->name)) < 0 ||
            put(d, "tags", str_tuple(m->tags, m->tag_count)) < 0 ||
            put(d, "targets", str_tuple(m->targets, m->target_count)) < 0 ||
            put(d, "universal", PyBool_FromLong(m->kinds & SP_KIND_UNIVERSAL)) < 0 ||
            put(d, "targeted", PyBool_FromLong(m->kinds & SP_KIND_TARGETED)) < 0)
            goto fail;
    }
    for (size_t i = 0; i < sp_database_model_count(db); i++) {
        const sp_model_info *m = sp_database_model(db, i);
        PyObject *d = child_dict(models, m->id);
        PyObject *slots = PyTuple_New((Py_ssize_t)m->slot_count);
        if (!d || put(d, "slots", slots) < 0)
            goto fail;
        for (size_t k = 0; k < m->slot_count; k++) {
            PyObject *sn = PyUnicode_FromString(m->slots[k].name);
            if (!sn)
                goto fail;
            PyTuple_SetItem(slots, (Py_ssize_t)k, sn);
        }
        if (put(d, "name", PyUnicode_FromString(m->name)) < 0 ||
            put(d, "class", PyUnicode_FromString(m->class_name)) < 0)
            goto fail;
    }
    for (size_t i = 0; i < sp_database_environment_count(db); i++) {
        const sp_environment_info *e = sp_database_environment(db, i);
        PyObject *d = child_dict(envs, e->id);
        if (!d || put(d, "name", PyUnicode_FromString(e->name)) < 0 ||
            put(d, "file", PyUnicode_FromString(e->file)) < 0 ||
            put(d, "intensity", PyFloat_FromDouble(e->intensity)) < 0)
            goto fail;
    }
    for (size_t i = 0; i < sp_database_class_count(db); i++) {
        const sp_class_info *c = sp_database_class(db, i);
        if (put(classes, c->name, PyLong_FromUnsignedLong(c->id)) < 0)
            goto fail;
    }
    return out;
fail:
    Py_DECREF(out);
    return NULL;
}

static PyObject *Database_get_path(DatabaseObject *self, void *Py_UNUSED(closure))
{
    if (!db_ready(self))
        return NULL;
    return Py_NewRef(self->path);
}

static PyObject *Database_get_name(DatabaseObject *self, void *Py_UNUSED(closure))
{
    if (!db_ready(self))
        return NULL;
    return PyUnicode_FromString(sp_database_name(self->db));
}

static PyMethodDef Database_methods[] = {
    {"info", (PyCFunction)Database_info, METH_NOARGS,
     "info() -> dict\n\nThe database's content: name, path, materials {id: {name, tags, targets, "
     "universal, targeted}}, models {id: {name, class, slots}}, environments {id: {name, file, "
     "intensity}}, classes {name: id}."},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef Database_getset[] = {
    {"path", (getter)Database_get_path, NULL, "the folder as given to Database()", NULL},
    {"name", (getter)Database_get_name, NULL, "the name of database.xml", NULL},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Database_slots[] = {
    {Py_tp_doc, "Database(path)\n--\n\nA synthpipe materials database (a folder, "
                "docs/format-database.md), opened and validated.  Raises Error with every "
                "problem as file:line: message."},
    {Py_tp_init, Database_init},
    {Py_tp_dealloc, Database_dealloc},
    {Py_tp_methods, Database_methods},
    {Py_tp_getset, Database_getset},
    {Py_tp_new, PyType_GenericNew},
    {0, NULL}};

static PyType_Spec Database_spec = {"_synthpipe.Database", sizeof(DatabaseObject), 0,
                                    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
                                    Database_slots};

/* --- Scenario ---------------------------------------------------------------- */

typedef struct ScenarioObject {
    PyObject_HEAD
    sp_scenario *sc;
} ScenarioObject;

static int Scenario_init(ScenarioObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"path", NULL};
    PyObject *arg;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O:Scenario", kwlist, &arg))
        return -1;
    if (self->sc) {
        PyErr_SetString(PyExc_RuntimeError, "Scenario is already loaded");
        return -1;
    }
    PyObject *bytes = fs_path(arg);
    if (!bytes)
        return -1;
    sp_diagnostics *diag = new_diag();
    if (!diag) {
        Py_DECREF(bytes);
        return -1;
    }
    sp_status status = sp_scenario_load(PyBytes_AsString(bytes), diag, &self->sc);
    if (status != SP_OK) {
        raise_status(state_of((PyObject *)self), status, diag, PyBytes_AsString(bytes));
        self->sc = NULL;
    }
    sp_diagnostics_free(diag);
    Py_DECREF(bytes);
    return status == SP_OK ? 0 : -1;
}

static void Scenario_dealloc(ScenarioObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    sp_scenario_free(self->sc);
    type_free(tp, self);
    Py_DECREF(tp);
}

static int sc_ready(ScenarioObject *self)
{
    if (!self->sc) {
        PyErr_SetString(PyExc_ValueError, "Scenario is not loaded");
        return 0;
    }
    return 1;
}

static PyObject *Scenario_get(ScenarioObject *self, void *closure)
{
    if (!sc_ready(self))
        return NULL;
    const sp_scenario *sc = self->sc;
    const char *which = closure;
    if (!strcmp(which, "name"))
        return PyUnicode_FromString(sp_scenario_name(sc));
    if (!strcmp(which, "path"))
        return PyUnicode_DecodeFSDefault(sp_scenario_path(sc));
    if (!strcmp(which, "dimensions"))
        return PyLong_FromUnsignedLong(sp_scenario_dimensions(sc));
    if (!strcmp(which, "seed"))
        return PyLong_FromUnsignedLongLong(sp_scenario_seed(sc));
    size_t n;
    const char *(*get)(const sp_scenario *, size_t);
    if (!strcmp(which, "params")) {
        n = sp_scenario_param_count(sc);
        get = sp_scenario_param_name;
    } else if (!strcmp(which, "splits")) {
        n = sp_scenario_split_count(sc);
        get = sp_scenario_split_name;
    } else {
        n = sp_scenario_variant_count(sc);
        get = sp_scenario_variant_name;
    }
    PyObject *t = PyTuple_New((Py_ssize_t)n);
    for (size_t i = 0; t && i < n; i++) {
        PyObject *s = PyUnicode_FromString(get(sc, i));
        if (!s) {
            Py_CLEAR(t);
            break;
        }
        PyTuple_SetItem(t, (Py_ssize_t)i, s);
    }
    return t;
}

static PyGetSetDef Scenario_getset[] = {
    {"name", (getter)Scenario_get, NULL, "the scenario's name", "name"},
    {"path", (getter)Scenario_get, NULL, "the file it was read from", "path"},
    {"dimensions", (getter)Scenario_get, NULL, "coordinates of the sample vector", "dimensions"},
    {"seed", (getter)Scenario_get, NULL, "the sequence's seed", "seed"},
    {"params", (getter)Scenario_get, NULL, "canonical parameter names, document order", "params"},
    {"splits", (getter)Scenario_get, NULL, "split names", "splits"},
    {"variants", (getter)Scenario_get, NULL, "variant names", "variants"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Scenario_slots[] = {
    {Py_tp_doc, "Scenario(path)\n--\n\nA scenario file (docs/format-scenario.md), read and "
                "checked on its own (sp_scenario_load).  Raises Error (file:line: message)."},
    {Py_tp_init, Scenario_init},
    {Py_tp_dealloc, Scenario_dealloc},
    {Py_tp_getset, Scenario_getset},
    {Py_tp_new, PyType_GenericNew},
    {0, NULL}};

static PyType_Spec Scenario_spec = {"_synthpipe.Scenario", sizeof(ScenarioObject), 0,
                                    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
                                    Scenario_slots};

/* --- scene descriptions as dicts ------------------------------------------------ */

static PyObject *dtuple(const double *v, int n)
{
    PyObject *t = PyTuple_New(n);
    for (int i = 0; t && i < n; i++) {
        PyObject *f = PyFloat_FromDouble(v[i]);
        if (!f) {
            Py_CLEAR(t);
            break;
        }
        PyTuple_SetItem(t, i, f);
    }
    return t;
}

static PyObject *opt_str(const char *s)
{
    return s ? PyUnicode_FromString(s) : Py_NewRef(Py_None);
}

/* A <param value>: absent -> None, a number -> float, several numbers (a
 * color) -> tuple of float, else the text (an id).  The library reads the
 * numbers (in the C locale, whatever the host's LC_NUMERIC). */
static PyObject *param_value(const sp_scene_param_info *p)
{
    if (!p->value)
        return Py_NewRef(Py_None);
    if (!p->numbers)
        return PyUnicode_FromString(p->value);
    return p->number_count == 1 ? PyFloat_FromDouble(p->numbers[0])
                                : dtuple(p->numbers, (int)p->number_count);
}

/* A slot's procedural effect (docs/effects.md) as a dict (a new
 * reference), or NULL. */
static PyObject *effect_dict(const sp_scene_effect_info *e)
{
    PyObject *d = PyDict_New();
    if (!d || put(d, "type", PyUnicode_FromString(e->type_name)) < 0 ||
        put(d, "amount", PyFloat_FromDouble(e->amount)) < 0 ||
        put(d, "scale", PyFloat_FromDouble(e->scale)) < 0 ||
        put(d, "contrast", PyFloat_FromDouble(e->contrast)) < 0 ||
        put(d, "seed", PyLong_FromUnsignedLong(e->seed)) < 0 ||
        put(d, "color_variation", PyFloat_FromDouble(e->color_variation)) < 0 ||
        put(d, "space", PyUnicode_FromString(e->world_space ? "world" : "object")) < 0 ||
        put(d, "extent", dtuple(e->extent, 2)) < 0 || put(d, "color", dtuple(e->color, 3)) < 0 ||
        put(d, "angle", PyFloat_FromDouble(e->angle)) < 0) {
        Py_XDECREF(d);
        return NULL;
    }
    return d;
}

/* The dict of a scene description (synthpipe/scene.h), as the renderer
 * reads it. */
static PyObject *desc_dict(const sp_scene_desc *sd, const char *xml, size_t len)
{
    const sp_scene_desc_info *d = sp_scene_desc_header(sd);
    PyObject *out = PyDict_New();
    if (!out)
        return NULL;
    if (put(out, "index", PyLong_FromUnsignedLongLong(d->index)) < 0 ||
        put(out, "scenario", opt_str(d->scenario)) < 0 ||
        put(out, "database", opt_str(d->database)) < 0 ||
        put(out, "split", opt_str(d->split)) < 0 || put(out, "variant", opt_str(d->variant)) < 0 ||
        put(out, "sequence", opt_str(d->sequence)) < 0 ||
        put(out, "seed", PyLong_FromUnsignedLongLong(d->seed)) < 0 ||
        put(out, "point", PyLong_FromUnsignedLongLong(d->point)) < 0 ||
        put(out, "vector", dtuple(d->vector, (int)d->dimensions)) < 0)
        goto fail;
    PyObject *params = PyDict_New();
    if (put(out, "params", params) < 0)
        goto fail;
    for (size_t i = 0; i < sp_scene_desc_param_count(sd); i++) {
        const sp_scene_param_info *p = sp_scene_desc_param(sd, i);
        PyObject *pd = child_dict(params, p->name);
        if (!pd || put(pd, "coord", PyLong_FromUnsignedLong(p->coordinate)) < 0 ||
            put(pd, "u", PyFloat_FromDouble(p->u)) < 0 || put(pd, "value", param_value(p)) < 0)
            goto fail;
    }
    PyObject *image = PyDict_New();
    if (put(out, "image", image) < 0 ||
        put(image, "width", PyLong_FromUnsignedLong(d->width)) < 0 ||
        put(image, "height", PyLong_FromUnsignedLong(d->height)) < 0 ||
        put(image, "spp", PyLong_FromUnsignedLong(d->spp)) < 0 ||
        put(image, "max_bounces", PyLong_FromUnsignedLong(d->max_bounces)) < 0)
        goto fail;
    const sp_scene_camera_info *c = sp_scene_desc_camera(sd);
    PyObject *cam = PyDict_New();
    if (put(out, "camera", cam) < 0 || put(cam, "position", dtuple(c->position, 3)) < 0 ||
        put(cam, "target", dtuple(c->target, 3)) < 0 ||
        put(cam, "up", dtuple(c->up, 3)) < 0 ||
        put(cam, "matrix", dtuple(c->matrix, 16)) < 0)
        goto fail;
    if (c->intrinsics) {
        double k[5] = {c->fx, c->fy, c->cx, c->cy, c->skew};
        if (put(cam, "intrinsics", dtuple(k, 5)) < 0)
            goto fail;
    } else if (put(cam, "fov", PyFloat_FromDouble(c->fov)) < 0) {
        goto fail;
    }
    const sp_scene_environment_info *e = sp_scene_desc_environment(sd);
    if (e) {
        PyObject *env = PyDict_New();
        if (put(out, "environment", env) < 0 || put(env, "id", opt_str(e->id)) < 0 ||
            put(env, "file", opt_str(e->file)) < 0 ||
            put(env, "rotation", PyFloat_FromDouble(e->rotation)) < 0 ||
            put(env, "intensity", PyFloat_FromDouble(e->intensity)) < 0)
            goto fail;
    } else if (put(out, "environment", Py_NewRef(Py_None)) < 0) {
        goto fail;
    }
    PyObject *lights = PyList_New(0);
    if (put(out, "lights", lights) < 0)
        goto fail;
    for (size_t i = 0; i < sp_scene_desc_light_count(sd); i++) {
        const sp_scene_light_info *l = sp_scene_desc_light(sd, i);
        PyObject *ld = PyDict_New();
        if (!ld || PyList_Append(lights, ld) < 0) {
            Py_XDECREF(ld);
            goto fail;
        }
        Py_DECREF(ld);
        if (put(ld, "name", opt_str(l->name)) < 0 ||
            put(ld, "type", PyUnicode_FromString(l->type_name)) < 0 ||
            put(ld, "color", dtuple(l->color, 3)) < 0)
            goto fail;
        if (l->type == SP_LIGHT_SUN) {
            if (put(ld, "direction", dtuple(l->direction, 3)) < 0 ||
                put(ld, "strength", PyFloat_FromDouble(l->strength)) < 0 ||
                put(ld, "angle", PyFloat_FromDouble(l->angle)) < 0)
                goto fail;
        } else {
            if (put(ld, "position", dtuple(l->position, 3)) < 0 ||
                put(ld, "power", PyFloat_FromDouble(l->power)) < 0)
                goto fail;
            if (l->type == SP_LIGHT_POINT &&
                put(ld, "radius", PyFloat_FromDouble(l->radius)) < 0)
                goto fail;
            if (l->type == SP_LIGHT_AREA &&
                (put(ld, "size", PyFloat_FromDouble(l->size)) < 0 ||
                 put(ld, "direction", dtuple(l->direction, 3)) < 0))
                goto fail;
        }
        if (l->has_temperature && put(ld, "temperature", PyFloat_FromDouble(l->temperature)) < 0)
            goto fail;
    }
    PyObject *objects = PyList_New(0);
    if (put(out, "objects", objects) < 0)
        goto fail;
    for (size_t i = 0; i < sp_scene_desc_object_count(sd); i++) {
        const sp_scene_object_info *o = sp_scene_desc_object(sd, i);
        int is_mesh = o->geometry == SP_GEOMETRY_MESH;
        PyObject *od = PyDict_New();
        if (!od || PyList_Append(objects, od) < 0) {
            Py_XDECREF(od);
            goto fail;
        }
        Py_DECREF(od);
        PyObject *mats = child_dict(od, "materials");
        if (!mats || put(od, "name", opt_str(o->name)) < 0 ||
            put(od, "instance", PyLong_FromUnsignedLong(o->instance)) < 0 ||
            put(od, "model", opt_str(o->model)) < 0 ||
            put(od, "class", opt_str(o->class_name)) < 0 ||
            put(od, "class_id", PyLong_FromUnsignedLong(o->class_id)) < 0 ||
            put(od, "mesh", is_mesh ? opt_str(o->mesh_file) : Py_NewRef(Py_None)) < 0 ||
            put(od, "primitive", is_mesh ? Py_NewRef(Py_None) : opt_str(o->primitive_name)) < 0 ||
            put(od, "transform", dtuple(o->transform, 16)) < 0)
            goto fail;
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp_scene_slot_info *sl = sp_scene_desc_slot(sd, i, k);
            if (put(mats, sl->name, opt_str(sl->material)) < 0)
                goto fail;
        }
        PyObject *fx = child_dict(od, "effects");
        if (!fx)
            goto fail;
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp_scene_slot_info *sl = sp_scene_desc_slot(sd, i, k);
            if (!sl->effect_count)
                continue;
            PyObject *list = PyList_New(0);
            if (put(fx, sl->name, list) < 0)
                goto fail;
            for (size_t j = 0; j < sl->effect_count; j++) {
                PyObject *ed = effect_dict(sp_scene_desc_effect(sd, i, k, j));
                int r = ed ? PyList_Append(list, ed) : -1;
                Py_XDECREF(ed);
                if (r < 0)
                    goto fail;
            }
        }
    }
    if (put(out, "xml", PyUnicode_DecodeUTF8(xml, (Py_ssize_t)len, "strict")) < 0)
        goto fail;
    return out;
fail:
    Py_DECREF(out);
    return NULL;
}

/* Parse scene XML text into a dict; Error with file:line diagnostics. */
static PyObject *scene_dict_from_xml(modstate *st, const char *xml, size_t len, const char *name)
{
    sp_diagnostics *diag = new_diag();
    if (!diag)
        return NULL;
    sp_scene_desc *desc = NULL;
    sp_status status = sp_scene_desc_read_memory(xml, len, name, diag, &desc);
    PyObject *out = NULL;
    if (status != SP_OK)
        raise_status(st, status, diag, name);
    else
        out = desc_dict(desc, xml, len);
    sp_scene_desc_free(desc);
    sp_diagnostics_free(diag);
    return out;
}

static PyObject *mod_parse_scene(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"xml", "name", NULL};
    const char *xml, *name = "<scene>";
    Py_ssize_t len;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "s#|s:parse_scene", kwlist, &xml, &len, &name))
        return NULL;
    return scene_dict_from_xml(state_of_module(module), xml, (size_t)len, name);
}

/* --- Sampler ------------------------------------------------------------------ */

typedef struct SamplerObject {
    PyObject_HEAD
    sp_sampler *sampler;
    PyObject *scenario, *database;   /* kept alive: the sampler points into them */
} SamplerObject;

static int Sampler_init(SamplerObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"scenario", "database", "split", "variant", NULL};
    modstate *st = state_of((PyObject *)self);
    PyObject *sc, *db;
    const char *split = NULL, *variant = NULL;
    if (!st || !PyArg_ParseTupleAndKeywords(args, kw, "O!O!|zz:Sampler", kwlist,
                                            st->scenario_type, &sc, st->database_type, &db,
                                            &split, &variant))
        return -1;
    if (self->sampler) {
        PyErr_SetString(PyExc_RuntimeError, "Sampler is already bound");
        return -1;
    }
    if (!sc_ready((ScenarioObject *)sc) || !db_ready((DatabaseObject *)db))
        return -1;
    sp_diagnostics *diag = new_diag();
    if (!diag)
        return -1;
    sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
    opt.split = split;
    opt.variant = variant;
    sp_status status = sp_sampler_new(((ScenarioObject *)sc)->sc, ((DatabaseObject *)db)->db,
                                      &opt, diag, &self->sampler);
    if (status != SP_OK) {
        raise_status(st, status, diag, sp_scenario_path(((ScenarioObject *)sc)->sc));
        self->sampler = NULL;
        sp_diagnostics_free(diag);
        return -1;
    }
    sp_diagnostics_free(diag);
    self->scenario = Py_NewRef(sc);
    self->database = Py_NewRef(db);
    return 0;
}

static void Sampler_dealloc(SamplerObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyObject_GC_UnTrack(self);
    sp_sampler_free(self->sampler);
    Py_CLEAR(self->scenario);
    Py_CLEAR(self->database);
    type_free(tp, self);
    Py_DECREF(tp);
}

static int Sampler_traverse(SamplerObject *self, visitproc visit, void *arg)
{
    Py_VISIT((PyObject *)Py_TYPE((PyObject *)self));
    Py_VISIT(self->scenario);
    Py_VISIT(self->database);
    return 0;
}

static int sampler_ready(SamplerObject *self)
{
    if (!self->sampler) {
        PyErr_SetString(PyExc_ValueError, "Sampler is not bound");
        return 0;
    }
    return 1;
}

static Py_ssize_t Sampler_len(SamplerObject *self)
{
    if (!sampler_ready(self))
        return -1;
    uint64_t n = sp_sampler_count(self->sampler);
    if (n > (uint64_t)PY_SSIZE_T_MAX) {
        PyErr_SetString(PyExc_OverflowError, "too many samples for len(); use .count");
        return -1;
    }
    return (Py_ssize_t)n;
}

/* A sample index argument: a non-negative int below count(). */
static int sample_index(SamplerObject *self, PyObject *arg, uint64_t *out)
{
    if (!PyLong_Check(arg)) {
        type_error("sample index must be an int", arg);
        return -1;
    }
    unsigned long long v = PyLong_AsUnsignedLongLong(arg);
    if (v == (unsigned long long)-1 && PyErr_Occurred()) {
        PyErr_Clear();
        PyErr_SetString(PyExc_IndexError, "sample index out of range");
        return -1;
    }
    if (v >= sp_sampler_count(self->sampler)) {
        PyErr_Format(PyExc_IndexError, "sample index %llu out of range (the sampler has %llu)",
                     v, (unsigned long long)sp_sampler_count(self->sampler));
        return -1;
    }
    *out = v;
    return 0;
}

static PyObject *Sampler_scene(SamplerObject *self, PyObject *arg)
{
    uint64_t index;
    if (!sampler_ready(self) || sample_index(self, arg, &index) < 0)
        return NULL;
    modstate *st = state_of((PyObject *)self);
    sp_scene *scene = NULL;
    sp_status status = sp_sampler_resolve(self->sampler, index, &scene);
    const char *xml = NULL;
    size_t len = 0;
    if (status == SP_OK)
        status = sp_scene_xml(scene, &xml, &len);
    PyObject *out = NULL;
    if (status != SP_OK) {
        raise_status(st, status, NULL, "sp_sampler_resolve");
    } else {
        char name[64];
        snprintf(name, sizeof name, "<scene %llu>", (unsigned long long)index);
        out = scene_dict_from_xml(st, xml, len, name);
    }
    sp_scene_free(scene);
    return out;
}

static PyObject *Sampler_xml(SamplerObject *self, PyObject *arg)
{
    uint64_t index;
    if (!sampler_ready(self) || sample_index(self, arg, &index) < 0)
        return NULL;
    sp_scene *scene = NULL;
    sp_status status = sp_sampler_resolve(self->sampler, index, &scene);
    const char *xml = NULL;
    size_t len = 0;
    if (status == SP_OK)
        status = sp_scene_xml(scene, &xml, &len);
    PyObject *out = status == SP_OK ? PyUnicode_DecodeUTF8(xml, (Py_ssize_t)len, "strict")
                                    : raise_status(state_of((PyObject *)self), status, NULL,
                                                   "sp_sampler_resolve");
    sp_scene_free(scene);
    return out;
}

static PyObject *Sampler_vector(SamplerObject *self, PyObject *arg)
{
    uint64_t index;
    if (!sampler_ready(self) || sample_index(self, arg, &index) < 0)
        return NULL;
    uint32_t n = sp_sampler_dimensions(self->sampler);
    double *v = PyMem_Calloc(n ? n : 1, sizeof *v);
    if (!v)
        return PyErr_NoMemory();
    sp_status status = sp_sampler_vector(self->sampler, index, v);
    PyObject *out = status == SP_OK ? dtuple(v, (int)n)
                                    : raise_status(state_of((PyObject *)self), status, NULL,
                                                   "sp_sampler_vector");
    PyMem_Free(v);
    return out;
}

static PyObject *Sampler_order(SamplerObject *self, PyObject *Py_UNUSED(ignored))
{
    if (!sampler_ready(self))
        return NULL;
    uint64_t n = sp_sampler_count(self->sampler);
    if (n > (uint64_t)(PY_SSIZE_T_MAX / 8)) {
        PyErr_SetString(PyExc_OverflowError, "too many samples for order()");
        return NULL;
    }
    uint64_t *o = PyMem_Malloc((n ? n : 1) * sizeof *o);
    if (!o)
        return PyErr_NoMemory();
    sp_status status = sp_sampler_order(self->sampler, o);
    PyObject *out = NULL;
    if (status != SP_OK) {
        raise_status(state_of((PyObject *)self), status, NULL, "sp_sampler_order");
    } else {
        out = PyList_New((Py_ssize_t)n);
        for (uint64_t i = 0; out && i < n; i++) {
            PyObject *v = PyLong_FromUnsignedLongLong(o[i]);
            if (!v) {
                Py_CLEAR(out);
                break;
            }
            PyList_SetItem(out, (Py_ssize_t)i, v);
        }
    }
    PyMem_Free(o);
    return out;
}

static PyObject *Sampler_get(SamplerObject *self, void *closure)
{
    if (!sampler_ready(self))
        return NULL;
    if (!strcmp(closure, "count"))
        return PyLong_FromUnsignedLongLong(sp_sampler_count(self->sampler));
    if (!strcmp(closure, "dimensions"))
        return PyLong_FromUnsignedLong(sp_sampler_dimensions(self->sampler));
    if (!strcmp(closure, "scenario"))
        return Py_NewRef(self->scenario);
    return Py_NewRef(self->database);
}

static PyMethodDef Sampler_methods[] = {
    {"scene", (PyCFunction)Sampler_scene, METH_O,
     "scene(index) -> dict\n\nSample `index` resolved to a scene (sp_sampler_resolve): index, "
     "vector, params {name: value or id}, image, camera, environment, lights, objects (name, "
     "instance, model, class, class_id, mesh/primitive, transform, materials {slot: material "
     "id}) and xml, the scene description text that Renderer.load() and `synthpipe render` "
     "take."},
    {"xml", (PyCFunction)Sampler_xml, METH_O,
     "xml(index) -> str\n\nThe scene description of sample `index` (sp_scene_xml)."},
    {"vector", (PyCFunction)Sampler_vector, METH_O,
     "vector(index) -> tuple of float\n\nThe raw sample vector in [0,1)^dimensions."},
    {"order", (PyCFunction)Sampler_order, METH_NOARGS,
     "order() -> list of int\n\nThe render order (a permutation of the indices)."},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef Sampler_getset[] = {
    {"count", (getter)Sampler_get, NULL, "number of samples", "count"},
    {"dimensions", (getter)Sampler_get, NULL, "dimensions of the sample vector", "dimensions"},
    {"scenario", (getter)Sampler_get, NULL, "the Scenario", "scenario"},
    {"database", (getter)Sampler_get, NULL, "the Database", "database"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Sampler_slots[] = {
    {Py_tp_doc, "Sampler(scenario, database, split=None, variant=None)\n--\n\nA scenario bound "
                "to a database for one split and variant (sp_sampler_new).  len() is the "
                "sample count; Error (file:line: message) when binding fails."},
    {Py_tp_init, Sampler_init},
    {Py_tp_dealloc, Sampler_dealloc},
    {Py_tp_traverse, Sampler_traverse},
    {Py_tp_methods, Sampler_methods},
    {Py_tp_getset, Sampler_getset},
    {Py_sq_length, Sampler_len},
    {Py_tp_new, PyType_GenericNew},
    {0, NULL}};

static PyType_Spec Sampler_spec = {"_synthpipe.Sampler", sizeof(SamplerObject), 0,
                                   Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC |
                                       Py_TPFLAGS_IMMUTABLETYPE,
                                   Sampler_slots};

/* --- Pixels ------------------------------------------------------------------- */

typedef struct PixelsObject {
    PyObject_HEAD
    float *data;
    Py_ssize_t count;          /* floats */
    uint32_t width, height;
    int channels;
    int flipped;
    const char *pass;          /* static */
    Py_ssize_t exports;
} PixelsObject;

static PixelsObject *pixels_new(modstate *st, uint32_t width, uint32_t height, int channels,
                                const char *pass)
{
    PixelsObject *p = PyObject_New(PixelsObject, st->pixels_type);
    if (!p)
        return NULL;
    p->count = (Py_ssize_t)width * height * channels;
    p->data = PyMem_Malloc((p->count ? (size_t)p->count : 1) * sizeof(float));
    p->width = width;
    p->height = height;
    p->channels = channels;
    p->flipped = 0;
    p->pass = pass;
    p->exports = 0;
    if (!p->data) {
        Py_DECREF(p);
        PyErr_NoMemory();
        return NULL;
    }
    return p;
}

static void Pixels_dealloc(PixelsObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyMem_Free(self->data);
    PyObject_Free(self);
    Py_DECREF(tp);
}

static int Pixels_getbuffer(PixelsObject *self, Py_buffer *view, int flags)
{
    if (PyBuffer_FillInfo(view, (PyObject *)self, self->data,
                          self->count * (Py_ssize_t)sizeof(float), 0, flags) < 0)
        return -1;
    view->itemsize = sizeof(float);
    view->format = (flags & PyBUF_FORMAT) ? "f" : NULL;
    if (flags & PyBUF_ND) {
        view->ndim = 1;
        view->shape = &self->count;
    }
    self->exports++;
    return 0;
}

static void Pixels_releasebuffer(PixelsObject *self, Py_buffer *Py_UNUSED(view))
{
    self->exports--;
}

static Py_ssize_t Pixels_len(PixelsObject *self)
{
    return self->count;
}

static PyObject *Pixels_item(PixelsObject *self, Py_ssize_t i)
{
    if (i < 0 || i >= self->count) {
        PyErr_SetString(PyExc_IndexError, "pixel index out of range");
        return NULL;
    }
    return PyFloat_FromDouble(self->data[i]);
}

static PyObject *Pixels_get(PixelsObject *self, void *closure)
{
    if (!strcmp(closure, "width"))
        return PyLong_FromUnsignedLong(self->width);
    if (!strcmp(closure, "height"))
        return PyLong_FromUnsignedLong(self->height);
    if (!strcmp(closure, "channels"))
        return PyLong_FromLong(self->channels);
    if (!strcmp(closure, "flipped"))
        return PyBool_FromLong(self->flipped);
    return PyUnicode_FromString(self->pass);
}

static PyObject *Pixels_repr(PixelsObject *self)
{
    return PyUnicode_FromFormat("<_synthpipe.Pixels %s %ux%u x%d%s>", self->pass,
                                (unsigned)self->width, (unsigned)self->height, self->channels,
                                self->flipped ? " bottom-up" : "");
}

static PyGetSetDef Pixels_getset[] = {
    {"width", (getter)Pixels_get, NULL, "image width", "width"},
    {"height", (getter)Pixels_get, NULL, "image height", "height"},
    {"channels", (getter)Pixels_get, NULL, "floats per pixel", "channels"},
    {"flipped", (getter)Pixels_get, NULL, "True: bottom row first (Blender's order)", "flipped"},
    {"name", (getter)Pixels_get, NULL, "the pass name", "name"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Pixels_slots[] = {
    {Py_tp_doc, "A pass of a rendered frame: width x height x channels float32 values, "
                "row-major, channels interleaved, top row first (or bottom row first when "
                "taken with flip=True).  Supports the buffer protocol as a flat, writable 'f' "
                "buffer: Image.pixels.foreach_set(pixels), numpy.frombuffer(pixels, "
                "numpy.float32), memoryview(pixels).  Its own copy: later renders do not "
                "change it."},
    {Py_tp_dealloc, Pixels_dealloc},
    {Py_bf_getbuffer, Pixels_getbuffer},
    {Py_bf_releasebuffer, Pixels_releasebuffer},
    {Py_sq_length, Pixels_len},
    {Py_sq_item, Pixels_item},
    {Py_tp_getset, Pixels_getset},
    {Py_tp_repr, Pixels_repr},
    {0, NULL}};

static PyType_Spec Pixels_spec = {"_synthpipe.Pixels", sizeof(PixelsObject), 0,
                                  Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE |
                                      Py_TPFLAGS_DISALLOW_INSTANTIATION,
                                  Pixels_slots};

/* --- Renderer and Frame ---------------------------------------------------- */

typedef struct RendererObject {
    PyObject_HEAD
    sp_renderer *renderer;
    PyObject *database;
    atomic_int busy;       /* a render or load runs (the GIL is released) */
    sp_frame *current;     /* the frame rendering now; set and read with the GIL */
} RendererObject;

typedef struct FrameObject {
    PyObject_HEAD
    sp_frame *frame;
    RendererObject *renderer;
} FrameObject;

static int Renderer_init(RendererObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"database", "threads", "cache_mb", NULL};
    modstate *st = state_of((PyObject *)self);
    PyObject *db;
    int threads = 0;
    long long cache_mb = 0;
    if (!st || !PyArg_ParseTupleAndKeywords(args, kw, "O!|$iL:Renderer", kwlist,
                                            st->database_type, &db, &threads, &cache_mb))
        return -1;
    if (self->renderer) {
        PyErr_SetString(PyExc_RuntimeError, "Renderer is already created");
        return -1;
    }
    if (threads < 0 || threads > 4096) {
        PyErr_Format(PyExc_ValueError, "threads must be 0 (one per core) .. 4096, not %d", threads);
        return -1;
    }
    if (cache_mb < 0 || cache_mb > (1LL << 40)) {
        PyErr_Format(PyExc_ValueError, "cache_mb must be >= 0, not %lld", cache_mb);
        return -1;
    }
    if (!db_ready((DatabaseObject *)db))
        return -1;
    sp_render_options opt = SP_RENDER_OPTIONS_DEFAULT;
    opt.threads = (uint32_t)threads;
    opt.cache_bytes = (uint64_t)cache_mb << 20;
    sp_status status = sp_renderer_new(((DatabaseObject *)db)->db, &opt, &self->renderer);
    if (status != SP_OK) {
        self->renderer = NULL;
        raise_status(st, status, NULL, "sp_renderer_new");
        return -1;
    }
    self->database = Py_NewRef(db);
    atomic_init(&self->busy, 0);
    self->current = NULL;
    return 0;
}

static void Renderer_dealloc(RendererObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyObject_GC_UnTrack(self);
    sp_renderer_free(self->renderer);
    Py_CLEAR(self->database);
    type_free(tp, self);
    Py_DECREF(tp);
}

static int Renderer_traverse(RendererObject *self, visitproc visit, void *arg)
{
    Py_VISIT((PyObject *)Py_TYPE((PyObject *)self));
    Py_VISIT(self->database);
    return 0;
}

static int renderer_ready(RendererObject *self)
{
    if (!self->renderer) {
        PyErr_SetString(PyExc_ValueError, "Renderer is not created");
        return 0;
    }
    return 1;
}

static int acquire(RendererObject *r)
{
    int expected = 0;
    if (!atomic_compare_exchange_strong(&r->busy, &expected, 1)) {
        PyErr_SetString(PyExc_RuntimeError,
                        "the renderer is busy in another thread (one render at a time)");
        return 0;
    }
    return 1;
}

static void release(RendererObject *r)
{
    atomic_store(&r->busy, 0);
}

/* The XML text of a scene argument: a dict with "xml" (Sampler.scene), str or
 * bytes.  Returns a new reference to a bytes object. */
static PyObject *scene_bytes(PyObject *scene)
{
    PyObject *x = scene;
    if (PyDict_Check(scene)) {
        x = PyDict_GetItemString(scene, "xml");
        if (!x) {
            PyErr_SetString(PyExc_ValueError, "scene dict has no 'xml' (use Sampler.scene())");
            return NULL;
        }
    }
    if (PyUnicode_Check(x))
        return PyUnicode_AsUTF8String(x);
    if (PyBytes_Check(x))
        return Py_NewRef(x);
    type_error("scene must be a dict from Sampler.scene(), or XML text (str or bytes)", x);
    return NULL;
}

static int check_size(const char *what, long long v, long long max)
{
    if (v < 0 || v > max) {
        PyErr_Format(PyExc_ValueError, "%s must be 0 (the scene's) .. %lld, not %lld", what, max, v);
        return -1;
    }
    return 0;
}

/* Load (and configure) a frame; returns a new Frame or NULL. */
static FrameObject *load_frame(RendererObject *self, PyObject *scene, const char *name,
                               long long width, long long height, long long spp,
                               long long bounces)
{
    modstate *st = state_of((PyObject *)self);
    if (!renderer_ready(self) || check_size("width", width, 65536) < 0 ||
        check_size("height", height, 65536) < 0 || check_size("spp", spp, 1 << 24) < 0 ||
        check_size("max_bounces", bounces, 1024) < 0)
        return NULL;
    if ((width == 0) != (height == 0)) {
        PyErr_SetString(PyExc_ValueError, "give both width and height, or neither");
        return NULL;
    }
    PyObject *bytes = scene_bytes(scene);
    if (!bytes)
        return NULL;
    char namebuf[64];
    if (!name) {
        PyObject *idx = PyDict_Check(scene) ? PyDict_GetItemString(scene, "index") : NULL;
        if (idx && PyLong_Check(idx))
            snprintf(namebuf, sizeof namebuf, "<scene %llu>", PyLong_AsUnsignedLongLong(idx));
        else
            snprintf(namebuf, sizeof namebuf, "<scene>");
        PyErr_Clear();
        name = namebuf;
    }
    sp_diagnostics *diag = new_diag();
    if (!diag || !acquire(self)) {
        sp_diagnostics_free(diag);
        Py_DECREF(bytes);
        return NULL;
    }
    sp_frame *frame = NULL;
    sp_status status;
    const char *xml = PyBytes_AsString(bytes);
    size_t len = (size_t)PyBytes_Size(bytes);
    Py_BEGIN_ALLOW_THREADS
    status = sp_frame_load_memory(self->renderer, xml, len, name, diag, &frame);
    if (status == SP_OK) {
        sp_frame_settings fs = SP_FRAME_SETTINGS_DEFAULT;
        fs.width = (uint32_t)width;
        fs.height = (uint32_t)height;
        fs.spp = (uint32_t)spp;
        fs.max_bounces = (uint32_t)bounces;
        status = sp_frame_configure(frame, &fs);
    }
    Py_END_ALLOW_THREADS
    release(self);
    Py_DECREF(bytes);
    if (status != SP_OK) {
        sp_frame_free(frame);
        raise_status(st, status, diag, name);
        sp_diagnostics_free(diag);
        return NULL;
    }
    sp_diagnostics_free(diag);
    FrameObject *f = PyObject_GC_New(FrameObject, st->frame_type);
    if (!f) {
        sp_frame_free(frame);
        return NULL;
    }
    f->frame = frame;
    f->renderer = (RendererObject *)Py_NewRef((PyObject *)self);
    PyObject_GC_Track(f);
    return f;
}

static PyObject *Renderer_load(RendererObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"scene", "width", "height", "spp", "max_bounces", "name", NULL};
    PyObject *scene;
    long long w = 0, h = 0, spp = 0, b = 0;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$LLLLz:load", kwlist, &scene, &w, &h, &spp,
                                     &b, &name))
        return NULL;
    return (PyObject *)load_frame(self, scene, name, w, h, spp, b);
}

/* --- rendering with the GIL released ----------------------------------------------- */

typedef struct progress_ctx {
    FrameObject *frame;
    PyObject *callback;      /* borrowed; may be NULL */
    uint32_t done_before;    /* samples of this call before the current step */
    uint32_t total;          /* samples of this call */
    uint32_t step;
    int failed;              /* the callback raised: exception saved below */
    PyObject *exc_type, *exc_value, *exc_tb;
    int stop;                /* the callback returned true */
} progress_ctx;

/* sp_progress_fn: called by sp_frame_render() from this (the rendering)
 * thread, without the GIL, between passes. */
static int on_progress(void *user, double fraction)
{
    progress_ctx *c = user;
    if (!c->callback)
        return 0;
    PyGILState_STATE g = PyGILState_Ensure();
    double done = ((double)c->done_before + fraction * c->step) / (c->total ? c->total : 1);
    PyObject *r = PyObject_CallFunction(c->callback, "dI", done,
                                        sp_frame_samples(c->frame->frame));
    int stop = 0;
    if (!r) {
        c->failed = 1;
        PyErr_Fetch(&c->exc_type, &c->exc_value, &c->exc_tb);
        stop = 1;
    } else {
        stop = PyObject_IsTrue(r) == 1;
        Py_DECREF(r);
        PyErr_Clear();
        if (stop)
            c->stop = 1;
    }
    PyGILState_Release(g);
    return stop;
}

/* Render `samples` more samples (0: up to the target) in passes of at most
 * `step` samples; returns 1 when complete, 0 when cancelled, -1 on error. */
static int render_frame(FrameObject *f, uint32_t samples, uint32_t step, PyObject *callback)
{
    modstate *st = state_of((PyObject *)f);
    if (!f->frame) {
        PyErr_SetString(PyExc_ValueError, "Frame is closed");
        return -1;
    }
    if (callback == Py_None)
        callback = NULL;
    if (callback && !PyCallable_Check(callback)) {
        type_error("progress must be callable or None", callback);
        return -1;
    }
    if (!acquire(f->renderer))
        return -1;
    Py_INCREF((PyObject *)f);
    uint32_t have = sp_frame_samples(f->frame), target = sp_frame_target_samples(f->frame);
    if (samples == 0)
        samples = target > have ? target - have : 0;
    if (step == 0)
        step = 1;
    progress_ctx c = {f, callback, 0, samples, 0, 0, NULL, NULL, NULL, 0};
    sp_status status = SP_OK;
    int was_cancelled = 0;
    f->renderer->current = f->frame;
    Py_BEGIN_ALLOW_THREADS
    if (samples == 0) /* nothing to add: the ground-truth passes, if not done yet */
        status = sp_frame_render(f->frame, 0, NULL, NULL);
    while (status == SP_OK && c.done_before < samples) {
        if (c.stop || c.failed)
            break;
        c.step = samples - c.done_before < step ? samples - c.done_before : step;
        status = sp_frame_render(f->frame, c.step, on_progress, &c);
        /* a cancelled step keeps the samples of its finished passes */
        c.done_before = sp_frame_samples(f->frame) - have;
    }
    if (status == SP_ERROR_CANCELLED)
        status = SP_OK;
    if (c.done_before < samples)
        was_cancelled = 1;
    Py_END_ALLOW_THREADS
    f->renderer->current = NULL;
    release(f->renderer);
    Py_DECREF(f);
    if (c.failed) {
        PyErr_Restore(c.exc_type, c.exc_value, c.exc_tb);
        return -1;
    }
    if (status != SP_OK) {
        raise_status(st, status, NULL, "sp_frame_render");
        return -1;
    }
    return was_cancelled ? 0 : 1;
}

static PyObject *Renderer_render(RendererObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"scene", "width", "height", "spp", "max_bounces", "name",
                             "progress", "step", NULL};
    PyObject *scene, *progress = Py_None;
    long long w = 0, h = 0, spp = 0, b = 0, step = 1;
    const char *name = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "O|$LLLLzOL:render", kwlist, &scene, &w, &h, &spp,
                                     &b, &name, &progress, &step))
        return NULL;
    if (step < 1 || step > (1 << 24)) {
        PyErr_Format(PyExc_ValueError, "step must be 1 .. %d, not %lld", 1 << 24, step);
        return NULL;
    }
    if (progress != Py_None && !PyCallable_Check(progress)) {
        type_error("progress must be callable or None", progress);
        return NULL;
    }
    FrameObject *f = load_frame(self, scene, name, w, h, spp, b);
    if (!f)
        return NULL;
    if (render_frame(f, 0, (uint32_t)step, progress) < 0) {
        Py_DECREF(f);
        return NULL;
    }
    return (PyObject *)f;
}

static PyObject *Renderer_cancel(RendererObject *self, PyObject *Py_UNUSED(ignored))
{
    /* current is set and cleared with the GIL held, which this call holds:
     * the frame cannot go away under it */
    if (self->current)
        sp_frame_cancel(self->current);
    Py_RETURN_NONE;
}

static PyObject *Renderer_get(RendererObject *self, void *closure)
{
    if (!renderer_ready(self))
        return NULL;
    if (!strcmp(closure, "database"))
        return Py_NewRef(self->database);
    if (!strcmp(closure, "busy"))
        return PyBool_FromLong(atomic_load(&self->busy));
    sp_cache_stats cs;
    sp_renderer_cache_stats(self->renderer, &cs);
    return Py_BuildValue("{sKsKsKsKsK}", "loads", (unsigned long long)cs.loads, "hits",
                         (unsigned long long)cs.hits, "evictions",
                         (unsigned long long)cs.evictions, "bytes_read",
                         (unsigned long long)cs.bytes_read, "bytes_held",
                         (unsigned long long)cs.bytes_held);
}

static PyMethodDef Renderer_methods[] = {
    {"load", (PyCFunction)(void (*)(void))Renderer_load, METH_VARARGS | METH_KEYWORDS,
     "load(scene, *, width=0, height=0, spp=0, max_bounces=0, name=None) -> Frame\n\n"
     "Load a scene (a dict from Sampler.scene(), or scene XML text) for rendering: "
     "sp_frame_load_memory + sp_frame_configure.  0 keeps the scene's setting.  Bad scenes "
     "raise Error with file:line: message (name, default '<scene N>', is the file name in "
     "messages); bad numbers ValueError."},
    {"render", (PyCFunction)(void (*)(void))Renderer_render, METH_VARARGS | METH_KEYWORDS,
     "render(scene, *, width=0, height=0, spp=0, max_bounces=0, name=None, progress=None, "
     "step=1) -> Frame\n\nload() then Frame.render(): the frame rendered to its spp (unless "
     "cancelled: see Frame.complete)."},
    {"cancel", (PyCFunction)Renderer_cancel, METH_NOARGS,
     "cancel()\n\nStop the render running on this renderer now, from any thread "
     "(sp_frame_cancel): it returns within one image row of work.  No effect when no render "
     "runs."},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef Renderer_getset[] = {
    {"database", (getter)Renderer_get, NULL, "the Database", "database"},
    {"busy", (getter)Renderer_get, NULL, "True while a load or render runs", "busy"},
    {"cache_stats", (getter)Renderer_get, NULL, "the resource cache's counters (dict)", "stats"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Renderer_slots[] = {
    {Py_tp_doc, "Renderer(database, *, threads=0, cache_mb=0)\n--\n\nThe batch path tracer "
                "of `synthpipe render` (sp_renderer): same code, same pixels.  threads 0: one "
                "per core; cache_mb 0: 2 GiB.  One render at a time (RuntimeError otherwise); "
                "rendering releases the GIL."},
    {Py_tp_init, Renderer_init},
    {Py_tp_dealloc, Renderer_dealloc},
    {Py_tp_traverse, Renderer_traverse},
    {Py_tp_methods, Renderer_methods},
    {Py_tp_getset, Renderer_getset},
    {Py_tp_new, PyType_GenericNew},
    {0, NULL}};

static PyType_Spec Renderer_spec = {"_synthpipe.Renderer", sizeof(RendererObject), 0,
                                    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC |
                                        Py_TPFLAGS_IMMUTABLETYPE,
                                    Renderer_slots};

/* --- Frame ------------------------------------------------------------------ */

static void Frame_dealloc(FrameObject *self)
{
    PyTypeObject *tp = Py_TYPE((PyObject *)self);
    PyObject_GC_UnTrack(self);
    if (self->frame) {
        /* another frame of the renderer may be rendering in another thread:
         * a renderer serves one thread at a time, so wait for it */
        int expected = 0;
        while (!atomic_compare_exchange_strong(&self->renderer->busy, &expected, 1)) {
            expected = 0;
            Py_BEGIN_ALLOW_THREADS
            struct timespec ts = {0, 1000000};
            nanosleep(&ts, NULL);
            Py_END_ALLOW_THREADS
        }
        sp_frame_free(self->frame);
        release(self->renderer);
    }
    self->frame = NULL;
    Py_CLEAR(self->renderer);
    PyObject_GC_Del(self);
    Py_DECREF(tp);
}

static int Frame_traverse(FrameObject *self, visitproc visit, void *arg)
{
    Py_VISIT((PyObject *)Py_TYPE((PyObject *)self));
    Py_VISIT(self->renderer);
    return 0;
}

static int frame_ready(FrameObject *self)
{
    if (!self->frame) {
        PyErr_SetString(PyExc_ValueError, "Frame is closed");
        return 0;
    }
    return 1;
}

static PyObject *Frame_render(FrameObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"samples", "progress", "step", NULL};
    long long samples = 0, step = 1;
    PyObject *progress = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|L$OL:render", kwlist, &samples, &progress,
                                     &step))
        return NULL;
    if (samples < 0 || samples > (1 << 24)) {
        PyErr_Format(PyExc_ValueError, "samples must be 0 (up to the target) .. %d, not %lld",
                     1 << 24, samples);
        return NULL;
    }
    if (step < 1 || step > (1 << 24)) {
        PyErr_Format(PyExc_ValueError, "step must be 1 .. %d, not %lld", 1 << 24, step);
        return NULL;
    }
    if (!frame_ready(self))
        return NULL;
    int r = render_frame(self, (uint32_t)samples, (uint32_t)step, progress);
    if (r < 0)
        return NULL;
    return PyBool_FromLong(r);
}

static PyObject *Frame_cancel(FrameObject *self, PyObject *Py_UNUSED(ignored))
{
    if (self->frame)
        sp_frame_cancel(self->frame);
    Py_RETURN_NONE;
}

static const char *const pass_names[SP_PASS_COUNT] = {"beauty",   "depth", "normal",  "albedo",
                                                      "instance", "class", "material", "shadow_catcher"};

static PyObject *frame_pixels(FrameObject *self, int pass, int flip)
{
    modstate *st = state_of((PyObject *)self);
    if (!acquire(self->renderer))
        return NULL;
    const float *src = NULL;
    int ch = 0;
    uint32_t w, h;
    sp_frame_size(self->frame, &w, &h);
    sp_status status = sp_frame_pass(self->frame, (sp_pass)pass, &src, &ch);
    if (status != SP_OK || !src) {
        release(self->renderer);
        return raise_status(st, status != SP_OK ? status : SP_ERROR_INVALID_ARGUMENT, NULL,
                            "sp_frame_pass");
    }
    PixelsObject *p = pixels_new(st, w, h, ch, pass_names[pass]);
    if (p) {
        size_t row = (size_t)w * (size_t)ch;
        for (uint32_t y = 0; y < h; y++)
            memcpy(p->data + row * y, src + row * (flip ? h - 1 - y : y), row * sizeof(float));
        p->flipped = flip;
    }
    release(self->renderer);
    return (PyObject *)p;
}

static int parse_pass(PyObject *name)
{
    if (!PyUnicode_Check(name)) {
        type_error("pass must be a str", name);
        return -1;
    }
    const char *s = PyUnicode_AsUTF8AndSize(name, NULL);
    if (!s)
        return -1;
    for (int i = 0; i < SP_PASS_COUNT; i++)
        if (!strcmp(s, pass_names[i]))
            return i;
    PyErr_Format(PyExc_ValueError,
                 "unknown pass '%s' (beauty, depth, normal, albedo, instance, class, material)", s);
    return -1;
}

static PyObject *Frame_pixels(FrameObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"name", "flip", NULL};
    PyObject *name = NULL;
    int flip = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|O$p:pixels", kwlist, &name, &flip))
        return NULL;
    int pass = SP_PASS_BEAUTY;
    if (name && (pass = parse_pass(name)) < 0)
        return NULL;
    if (!frame_ready(self))
        return NULL;
    return frame_pixels(self, pass, flip);
}

static PyObject *Frame_passes(FrameObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"flip", NULL};
    int flip = 0;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "|$p:passes", kwlist, &flip))
        return NULL;
    if (!frame_ready(self))
        return NULL;
    PyObject *d = PyDict_New();
    for (int i = 0; d && i < SP_PASS_COUNT; i++)
        if (put(d, pass_names[i], frame_pixels(self, i, flip)) < 0)
            Py_CLEAR(d);
    return d;
}

static PyObject *Frame_write(FrameObject *self, PyObject *arg)
{
    if (!frame_ready(self))
        return NULL;
    PyObject *bytes = fs_path(arg);
    if (!bytes)
        return NULL;
    sp_diagnostics *diag = new_diag();
    if (!diag || !acquire(self->renderer)) {
        sp_diagnostics_free(diag);
        Py_DECREF(bytes);
        return NULL;
    }
    sp_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sp_frame_write(self->frame, PyBytes_AsString(bytes), diag);
    Py_END_ALLOW_THREADS
    release(self->renderer);
    PyObject *out = status == SP_OK ? Py_NewRef(Py_None)
                                    : raise_status(state_of((PyObject *)self), status, diag,
                                                   PyBytes_AsString(bytes));
    sp_diagnostics_free(diag);
    Py_DECREF(bytes);
    return out;
}

static PyObject *Frame_close(FrameObject *self, PyObject *Py_UNUSED(ignored))
{
    if (self->frame) {
        if (!acquire(self->renderer))
            return NULL;
        sp_frame_free(self->frame);
        self->frame = NULL;
        release(self->renderer);
    }
    Py_RETURN_NONE;
}

static PyObject *Frame_get(FrameObject *self, void *closure)
{
    if (!frame_ready(self))
        return NULL;
    uint32_t w, h;
    sp_frame_size(self->frame, &w, &h);
    if (!strcmp(closure, "width"))
        return PyLong_FromUnsignedLong(w);
    if (!strcmp(closure, "height"))
        return PyLong_FromUnsignedLong(h);
    if (!strcmp(closure, "size"))
        return Py_BuildValue("(II)", w, h);
    if (!strcmp(closure, "samples"))
        return PyLong_FromUnsignedLong(sp_frame_samples(self->frame));
    if (!strcmp(closure, "target_samples"))
        return PyLong_FromUnsignedLong(sp_frame_target_samples(self->frame));
    if (!strcmp(closure, "complete"))
        return PyBool_FromLong(sp_frame_samples(self->frame) >=
                               sp_frame_target_samples(self->frame));
    return Py_NewRef((PyObject *)self->renderer);
}

static PyMethodDef Frame_methods[] = {
    {"render", (PyCFunction)(void (*)(void))Frame_render, METH_VARARGS | METH_KEYWORDS,
     "render(samples=0, *, progress=None, step=1) -> bool\n\nAdd `samples` samples per pixel "
     "(0: up to the target spp), in sp_frame_render() passes of `step` samples, with the GIL "
     "released.  progress(fraction, samples_so_far) is called after every pass, with the GIL; "
     "a true return value or an exception stops the render (the exception is re-raised).  "
     "Returns True when all samples were taken, False when cancelled (cancel(), "
     "Renderer.cancel() or progress); the film keeps the finished passes and a later render() "
     "continues from them, with the same pixels as one uninterrupted render."},
    {"cancel", (PyCFunction)Frame_cancel, METH_NOARGS,
     "cancel()\n\nStop this frame's render from any thread (sp_frame_cancel): render() "
     "returns False within one image row of work per render thread.  If no render runs, the "
     "next render() stops at once.  The interrupted pass is completed by the next render(), "
     "so the final pixels do not depend on cancellations."},
    {"pixels", (PyCFunction)(void (*)(void))Frame_pixels, METH_VARARGS | METH_KEYWORDS,
     "pixels(name='beauty', *, flip=False) -> Pixels\n\nA copy of one pass: beauty (RGBA), "
     "depth, normal (XYZ), albedo (RGB), instance, class, material.  flip=True: bottom row "
     "first, as Blender's Image.pixels wants."},
    {"passes", (PyCFunction)(void (*)(void))Frame_passes, METH_VARARGS | METH_KEYWORDS,
     "passes(*, flip=False) -> dict\n\nEvery pass: {name: Pixels}."},
    {"write", (PyCFunction)Frame_write, METH_O,
     "write(out_dir)\n\nWrite the outputs of `synthpipe render` (EXR, PNGs, JSON; "
     "docs/format-outputs.md) into out_dir (sp_frame_write)."},
    {"close", (PyCFunction)Frame_close, METH_NOARGS,
     "close()\n\nFree the frame's film and resources now (later calls raise ValueError)."},
    {NULL, NULL, 0, NULL}};

static PyGetSetDef Frame_getset[] = {
    {"width", (getter)Frame_get, NULL, "image width", "width"},
    {"height", (getter)Frame_get, NULL, "image height", "height"},
    {"size", (getter)Frame_get, NULL, "(width, height)", "size"},
    {"samples", (getter)Frame_get, NULL, "samples per pixel taken so far", "samples"},
    {"target_samples", (getter)Frame_get, NULL, "the configured spp", "target_samples"},
    {"complete", (getter)Frame_get, NULL, "samples >= target_samples", "complete"},
    {"renderer", (getter)Frame_get, NULL, "the Renderer", "renderer"},
    {NULL, NULL, NULL, NULL, NULL}};

static PyType_Slot Frame_slots[] = {
    {Py_tp_doc, "A scene loaded for rendering with its film (sp_frame); made by "
                "Renderer.load() or Renderer.render()."},
    {Py_tp_dealloc, Frame_dealloc},
    {Py_tp_traverse, Frame_traverse},
    {Py_tp_methods, Frame_methods},
    {Py_tp_getset, Frame_getset},
    {0, NULL}};

static PyType_Spec Frame_spec = {"_synthpipe.Frame", sizeof(FrameObject), 0,
                                 Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC |
                                     Py_TPFLAGS_IMMUTABLETYPE |
                                     Py_TPFLAGS_DISALLOW_INSTANTIATION,
                                 Frame_slots};

/* --- draw_text ------------------------------------------------------------- */

static PyObject *mod_draw_text(PyObject *Py_UNUSED(module), PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"buffer", "width", "height", "x", "y", "text", "color",
                             "scale", "flip", "background", NULL};
    Py_buffer view;
    int width, height, x, y, scale = 1, flip = 0;
    const char *text;
    float color[4] = {1, 1, 1, 1}, bg[4] = {0, 0, 0, 0};
    PyObject *color_obj = NULL, *bg_obj = NULL;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "w*iiiis|$OipO:draw_text", kwlist, &view, &width,
                                     &height, &x, &y, &text, &color_obj, &scale, &flip, &bg_obj))
        return NULL;
    PyObject *out = NULL;
    int has_bg = 0;
    if (view.itemsize != 4 || (view.format && strcmp(view.format, "f") != 0)) {
        PyErr_SetString(PyExc_TypeError, "buffer must hold float32 ('f') values");
        goto done;
    }
    if (width <= 0 || height <= 0 ||
        (Py_ssize_t)width * height * 4 * 4 != view.len) {
        PyErr_Format(PyExc_ValueError, "buffer must hold width x height x 4 floats (%d x %d x 4)",
                     width, height);
        goto done;
    }
    if (scale < 1 || scale > 64) {
        PyErr_Format(PyExc_ValueError, "scale must be 1 .. 64, not %d", scale);
        goto done;
    }
    PyObject *objs[2] = {color_obj, bg_obj};
    float *dst[2] = {color, bg};
    for (int k = 0; k < 2; k++) {
        if (!objs[k] || objs[k] == Py_None)
            continue;
        PyObject *seq = PySequence_Fast(objs[k], "color must be a sequence of 3 or 4 numbers");
        if (!seq)
            goto done;
        Py_ssize_t n = PySequence_Size(seq);
        if (n != 3 && n != 4) {
            Py_DECREF(seq);
            if (n >= 0)
                PyErr_SetString(PyExc_ValueError, "color must be a sequence of 3 or 4 numbers");
            goto done;
        }
        for (Py_ssize_t i = 0; i < n; i++) {
            PyObject *item = PySequence_GetItem(seq, i);
            double v = item ? PyFloat_AsDouble(item) : -1.0;
            Py_XDECREF(item);
            if (v == -1.0 && PyErr_Occurred()) {
                Py_DECREF(seq);
                goto done;
            }
            dst[k][i] = (float)v;
        }
        Py_DECREF(seq);
        if (k == 1)
            has_bg = 1;
    }
    float *px = view.buf;
    /* (x, y): the top-left corner of the first character, in top-down
     * coordinates; flip: the buffer's rows are bottom row first */
    int cx = x, cy = y;
    for (const unsigned char *s = (const unsigned char *)text; *s; s++) {
        if (*s == '\n') {
            cx = x;
            cy += (SP_LABEL_FONT_H)*scale;
            continue;
        }
        unsigned c = *s >= 32 && *s < 127 ? *s : '?';
        const unsigned char *g = sp_label_font[c - 32];
        for (int gy = 0; gy < SP_LABEL_FONT_H * scale; gy++) {
            int py = cy + gy;
            if (py < 0 || py >= height)
                continue;
            int row = flip ? height - 1 - py : py;
            for (int gx = 0; gx < SP_LABEL_FONT_W * scale; gx++) {
                int pxx = cx + gx;
                if (pxx < 0 || pxx >= width)
                    continue;
                int on = (g[gy / scale] >> (7 - gx / scale)) & 1;
                if (!on && !has_bg)
                    continue;
                float *p = px + 4 * ((size_t)row * width + pxx);
                const float *col = on ? color : bg;
                float a = col[3];
                for (int i = 0; i < 3; i++)
                    p[i] = p[i] * (1 - a) + col[i] * a;
                p[3] = p[3] * (1 - a) + a;
            }
        }
        cx += SP_LABEL_FONT_W * scale;
    }
    out = Py_NewRef(Py_None);
done:
    PyBuffer_Release(&view);
    return out;
}

/* --- the module ---------------------------------------------------------------- */

static PyMethodDef module_methods[] = {
    {"parse_scene", (PyCFunction)(void (*)(void))mod_parse_scene, METH_VARARGS | METH_KEYWORDS,
     "parse_scene(xml, name='<scene>') -> dict\n\nRead scene description text "
     "(docs/format-scene.md) with the renderer's own reader into the dict of "
     "Sampler.scene().  Error (name:line: message) when it is not a valid scene."},
    {"draw_text", (PyCFunction)(void (*)(void))mod_draw_text, METH_VARARGS | METH_KEYWORDS,
     "draw_text(buffer, width, height, x, y, text, *, color=(1, 1, 1, 1), scale=1, "
     "flip=False, background=None)\n\nDraw ASCII text into a writable RGBA float32 buffer "
     "(width x height x 4) with the built-in 6x10 bitmap font (X11 '6x10', public domain), "
     "each font pixel scale x scale.  (x, y): top-left corner, rows counted from the top; "
     "flip=True when the buffer is bottom row first (Blender).  '\\n' starts a new line; "
     "other characters outside ASCII 32..126 draw as '?'.  color/background: RGB(A) blended "
     "over the buffer with their alpha (no background: only the glyph pixels)."},
    {NULL, NULL, 0, NULL}};

static PyTypeObject *make_type(PyObject *module, PyType_Spec *spec)
{
    return (PyTypeObject *)PyType_FromModuleAndSpec(module, spec, NULL);
}

static int module_exec(PyObject *module)
{
    modstate *st = state_of_module(module);
    st->error = PyErr_NewExceptionWithDoc(
        "_synthpipe.Error",
        "A synthpipe call failed.  str(e) is every problem as 'file:line: message' (one a "
        "line); e.status is the sp_status name, e.diagnostics a list of (file, line, message).",
        NULL, NULL);
    if (!st->error || PyModule_AddObjectRef(module, "Error", st->error) < 0)
        return -1;
    struct {
        PyTypeObject **slot;
        PyType_Spec *spec;
        const char *name;
    } types[] = {
        {&st->database_type, &Database_spec, "Database"},
        {&st->scenario_type, &Scenario_spec, "Scenario"},
        {&st->sampler_type, &Sampler_spec, "Sampler"},
        {&st->renderer_type, &Renderer_spec, "Renderer"},
        {&st->frame_type, &Frame_spec, "Frame"},
        {&st->pixels_type, &Pixels_spec, "Pixels"},
    };
    for (size_t i = 0; i < sizeof types / sizeof types[0]; i++) {
        *types[i].slot = make_type(module, types[i].spec);
        if (!*types[i].slot ||
            PyModule_AddObjectRef(module, types[i].name, (PyObject *)*types[i].slot) < 0)
            return -1;
    }
    if (PyModule_AddIntConstant(module, "FONT_WIDTH", SP_LABEL_FONT_W) < 0 ||
        PyModule_AddIntConstant(module, "FONT_HEIGHT", SP_LABEL_FONT_H) < 0)
        return -1;
    PyObject *passes = PyTuple_New(SP_PASS_COUNT);
    for (int i = 0; passes && i < SP_PASS_COUNT; i++) {
        PyObject *s = PyUnicode_FromString(pass_names[i]);
        if (!s) {
            Py_CLEAR(passes);
            break;
        }
        PyTuple_SetItem(passes, i, s);
    }
    if (!passes || PyModule_AddObject(module, "PASSES", passes) < 0) {
        Py_XDECREF(passes);
        return -1;
    }
    return 0;
}

static int module_traverse(PyObject *module, visitproc visit, void *arg)
{
    modstate *st = state_of_module(module);
    Py_VISIT(st->error);
    Py_VISIT(st->database_type);
    Py_VISIT(st->scenario_type);
    Py_VISIT(st->sampler_type);
    Py_VISIT(st->renderer_type);
    Py_VISIT(st->frame_type);
    Py_VISIT(st->pixels_type);
    return 0;
}

static int module_clear(PyObject *module)
{
    modstate *st = state_of_module(module);
    Py_CLEAR(st->error);
    Py_CLEAR(st->database_type);
    Py_CLEAR(st->scenario_type);
    Py_CLEAR(st->sampler_type);
    Py_CLEAR(st->renderer_type);
    Py_CLEAR(st->frame_type);
    Py_CLEAR(st->pixels_type);
    return 0;
}

static void module_free(void *module)
{
    module_clear((PyObject *)module);
}

static PyModuleDef_Slot module_slots[] = {{Py_mod_exec, module_exec}, {0, NULL}};

static struct PyModuleDef sp_module_def = {
    PyModuleDef_HEAD_INIT,
    "_synthpipe",
    "synthpipe's C core in Python: databases, scenarios, the sampler and the batch path tracer "
    "of `synthpipe render` (same code, same pixels).  See docs/python-module.md.",
    sizeof(modstate),
    module_methods,
    module_slots,
    module_traverse,
    module_clear,
    module_free};

PyMODINIT_FUNC PyInit__synthpipe(void);
PyMODINIT_FUNC PyInit__synthpipe(void)
{
    return PyModuleDef_Init(&sp_module_def);
}

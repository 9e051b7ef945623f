/*
 * type_sampler.c - _synthpipe.Sampler: sp_sampler_new, vectors, render
 * order, .scene(i) as a dict, param_map (a parameter's values at given u).
 */
#include "module.h"

#include <string.h>
#include "synthpipe/images.h"

/* --- Sampler ------------------------------------------------------------------ */

typedef struct SamplerObject {
    PyObject_HEAD
    sp_sampler *sampler;
    PyObject *scenario, *database;   /* kept alive: the sampler points into them */
} SamplerObject;

static int Sampler_init(SamplerObject *self, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"scenario", "database", "split", "variant", NULL};
    modstate *st = sp__py_state_of((PyObject *)self);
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
    if (!sp__py_sc_ready((ScenarioObject *)sc) || !sp__py_db_ready((DatabaseObject *)db))
        return -1;
    sp_diagnostics *diag = sp__py_new_diag();
    if (!diag)
        return -1;
    sp_sampler_options opt = SP_SAMPLER_OPTIONS_DEFAULT;
    opt.read_map = sp_image_read_map; /* a background's depth and occupancy maps */
    opt.split = split;
    opt.variant = variant;
    sp_status status = sp_sampler_new(((ScenarioObject *)sc)->sc, ((DatabaseObject *)db)->db,
                                      &opt, diag, &self->sampler);
    if (status != SP_OK) {
        sp__py_raise_status(st, status, diag, sp_scenario_path(((ScenarioObject *)sc)->sc));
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
    sp__py_type_free(tp, self);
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
        sp__py_type_error("sample index must be an int", arg);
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
    modstate *st = sp__py_state_of((PyObject *)self);
    sp_scene *scene = NULL;
    sp_status status = sp_sampler_resolve(self->sampler, index, &scene);
    const char *xml = NULL;
    size_t len = 0;
    if (status == SP_OK)
        status = sp_scene_xml(scene, &xml, &len);
    PyObject *out = NULL;
    if (status != SP_OK) {
        sp__py_raise_status(st, status, NULL, "sp_sampler_resolve");
    } else {
        char name[64];
        snprintf(name, sizeof name, "<scene %llu>", (unsigned long long)index);
        out = sp__py_scene_dict_from_xml(st, xml, len, name);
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
                                    : sp__py_raise_status(sp__py_state_of((PyObject *)self), status, NULL,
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
    PyObject *out = status == SP_OK ? sp__py_dtuple(v, (int)n)
                                    : sp__py_raise_status(sp__py_state_of((PyObject *)self), status, NULL,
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
        sp__py_raise_status(sp__py_state_of((PyObject *)self), status, NULL, "sp_sampler_order");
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

/* param_map(name, us): sp_sampler_param_map for every u of the iterable us. */
static PyObject *Sampler_param_map(SamplerObject *self, PyObject *args)
{
    const char *name;
    PyObject *us;
    if (!sampler_ready(self) || !PyArg_ParseTuple(args, "sO:param_map", &name, &us))
        return NULL;
    PyObject *it = PyObject_GetIter(us);
    if (!it)
        return NULL;
    PyObject *out = PyList_New(0), *item;
    while (out && (item = PyIter_Next(it))) {
        double u = PyFloat_AsDouble(item);
        Py_DECREF(item);
        if (u == -1.0 && PyErr_Occurred()) {
            Py_CLEAR(out);
            break;
        }
        double value;
        const char *id = NULL;
        sp_status status = sp_sampler_param_map(self->sampler, name, u, &value, &id);
        if (status == SP_ERROR_NOT_FOUND) {
            PyErr_Format(PyExc_KeyError, "the scenario has no parameter '%s'", name);
            Py_CLEAR(out);
            break;
        }
        if (status == SP_ERROR_INVALID_ARGUMENT) {
            PyErr_Format(PyExc_ValueError,
                         "'%s' has no distribution of its own (a material rule or palette "
                         "colour: its candidates depend on the model)", name);
            Py_CLEAR(out);
            break;
        }
        if (status != SP_OK) {
            sp__py_raise_status(sp__py_state_of((PyObject *)self), status, NULL,
                                "sp_sampler_param_map");
            Py_CLEAR(out);
            break;
        }
        PyObject *v = id ? PyUnicode_FromString(id) : PyFloat_FromDouble(value);
        if (!v || PyList_Append(out, v) < 0)
            Py_CLEAR(out);
        Py_XDECREF(v);
    }
    Py_DECREF(it);
    if (out && PyErr_Occurred())
        Py_CLEAR(out);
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
    {"param_map", (PyCFunction)Sampler_param_map, METH_VARARGS,
     "param_map(name, us) -> list\n\nThe value parameter `name` takes at each coordinate u of "
     "`us` under this split and variant (sp_sampler_param_map): a float for numbers, the id "
     "(str) for models and environments.  KeyError for an unknown name, ValueError for "
     "material rules and palette colours."},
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

PyType_Spec Sampler_spec = {"_synthpipe.Sampler", sizeof(SamplerObject), 0,
                                   Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC |
                                       Py_TPFLAGS_IMMUTABLETYPE,
                                   Sampler_slots};

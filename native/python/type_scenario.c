/*
 * type_scenario.c - _synthpipe.Scenario: sp_scenario_load and its
 * accessors.
 */
#include "module.h"

#include <string.h>

/* --- Scenario ---------------------------------------------------------------- */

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
    PyObject *bytes = sp__py_fs_path(arg);
    if (!bytes)
        return -1;
    sp_diagnostics *diag = sp__py_new_diag();
    if (!diag) {
        Py_DECREF(bytes);
        return -1;
    }
    sp_status status = sp_scenario_load(PyBytes_AsString(bytes), diag, &self->sc);
    if (status != SP_OK) {
        sp__py_raise_status(sp__py_state_of((PyObject *)self), status, diag, PyBytes_AsString(bytes));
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
    sp__py_type_free(tp, self);
    Py_DECREF(tp);
}

int sp__py_sc_ready(ScenarioObject *self)
{
    if (!self->sc) {
        PyErr_SetString(PyExc_ValueError, "Scenario is not loaded");
        return 0;
    }
    return 1;
}

static PyObject *Scenario_get(ScenarioObject *self, void *closure)
{
    if (!sp__py_sc_ready(self))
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

PyType_Spec Scenario_spec = {"_synthpipe.Scenario", sizeof(ScenarioObject), 0,
                                    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
                                    Scenario_slots};

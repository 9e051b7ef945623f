/*
 * type_database.c - _synthpipe.Database: sp_database_open, its items as
 * dicts; the dict helpers shared by the other types.
 */
#include "module.h"

/* --- Database -------------------------------------------------------------- */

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
    PyObject *bytes = sp__py_fs_path(arg);
    if (!bytes)
        return -1;
    sp_diagnostics *diag = sp__py_new_diag();
    if (!diag) {
        Py_DECREF(bytes);
        return -1;
    }
    sp_status status;
    Py_BEGIN_ALLOW_THREADS
    status = sp_database_open(PyBytes_AsString(bytes), diag, &self->db);
    Py_END_ALLOW_THREADS
    if (status != SP_OK) {
        sp__py_raise_status(sp__py_state_of((PyObject *)self), status, diag, PyBytes_AsString(bytes));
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
    sp__py_type_free(tp, self);
    Py_DECREF(tp);
}

int sp__py_db_ready(DatabaseObject *self)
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
int sp__py_put(PyObject *d, const char *key, PyObject *value)
{
    if (!value)
        return -1;
    int r = PyDict_SetItemString(d, key, value);
    Py_DECREF(value);
    return r;
}

/* New dict d stored under key in parent (which then holds the only
 * reference); NULL on error. */
PyObject *sp__py_child_dict(PyObject *parent, const char *key)
{
    PyObject *d = PyDict_New();
    if (sp__py_put(parent, key, d) < 0)
        return NULL;
    return d;
}

static PyObject *Database_info(DatabaseObject *self, PyObject *Py_UNUSED(ignored))
{
    if (!sp__py_db_ready(self))
        return NULL;
    const sp_database *db = self->db;
    PyObject *out = PyDict_New();
    if (!out)
        return NULL;
    PyObject *mats, *models, *envs, *classes;
    if (sp__py_put(out, "name", PyUnicode_FromString(sp_database_name(db))) < 0 ||
        sp__py_put(out, "path", Py_NewRef(self->path)) < 0 || !(mats = sp__py_child_dict(out, "materials")) ||
        !(models = sp__py_child_dict(out, "models")) || !(envs = sp__py_child_dict(out, "environments")) ||
        !(classes = sp__py_child_dict(out, "classes")))
        goto fail;
    for (size_t i = 0; i < sp_database_material_count(db); i++) {
        const sp_material_info *m = sp_database_material(db, i);
        PyObject *d = sp__py_child_dict(mats, m->id);
        if (!d || sp__py_put(d, "name", PyUnicode_FromString(m->name)) < 0 ||
            sp__py_put(d, "tags", str_tuple(m->tags, m->tag_count)) < 0 ||
            sp__py_put(d, "targets", str_tuple(m->targets, m->target_count)) < 0 ||
            sp__py_put(d, "universal", PyBool_FromLong(m->kinds & SP_KIND_UNIVERSAL)) < 0 ||
            sp__py_put(d, "targeted", PyBool_FromLong(m->kinds & SP_KIND_TARGETED)) < 0)
            goto fail;
    }
    for (size_t i = 0; i < sp_database_model_count(db); i++) {
        const sp_model_info *m = sp_database_model(db, i);
        PyObject *d = sp__py_child_dict(models, m->id);
        PyObject *slots = PyTuple_New((Py_ssize_t)m->slot_count);
        if (!d || sp__py_put(d, "slots", slots) < 0)
            goto fail;
        for (size_t k = 0; k < m->slot_count; k++) {
            PyObject *sn = PyUnicode_FromString(m->slots[k].name);
            if (!sn)
                goto fail;
            PyTuple_SetItem(slots, (Py_ssize_t)k, sn);
        }
        if (sp__py_put(d, "name", PyUnicode_FromString(m->name)) < 0 ||
            sp__py_put(d, "class", PyUnicode_FromString(m->class_name)) < 0)
            goto fail;
    }
    for (size_t i = 0; i < sp_database_environment_count(db); i++) {
        const sp_environment_info *e = sp_database_environment(db, i);
        PyObject *d = sp__py_child_dict(envs, e->id);
        if (!d || sp__py_put(d, "name", PyUnicode_FromString(e->name)) < 0 ||
            sp__py_put(d, "file", PyUnicode_FromString(e->file)) < 0 ||
            sp__py_put(d, "intensity", PyFloat_FromDouble(e->intensity)) < 0)
            goto fail;
    }
    for (size_t i = 0; i < sp_database_class_count(db); i++) {
        const sp_class_info *c = sp_database_class(db, i);
        if (sp__py_put(classes, c->name, PyLong_FromUnsignedLong(c->id)) < 0)
            goto fail;
    }
    return out;
fail:
    Py_DECREF(out);
    return NULL;
}

static PyObject *Database_get_path(DatabaseObject *self, void *Py_UNUSED(closure))
{
    if (!sp__py_db_ready(self))
        return NULL;
    return Py_NewRef(self->path);
}

static PyObject *Database_get_name(DatabaseObject *self, void *Py_UNUSED(closure))
{
    if (!sp__py_db_ready(self))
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

PyType_Spec Database_spec = {"_synthpipe.Database", sizeof(DatabaseObject), 0,
                                    Py_TPFLAGS_DEFAULT | Py_TPFLAGS_IMMUTABLETYPE,
                                    Database_slots};

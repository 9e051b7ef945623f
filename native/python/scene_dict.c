/*
 * scene_dict.c - scene descriptions as dicts (the public scene reader),
 * and _synthpipe.parse_scene().
 */
#include "module.h"

/* --- scene descriptions as dicts ------------------------------------------------ */

PyObject *sp__py_dtuple(const double *v, int n)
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
                                : sp__py_dtuple(p->numbers, (int)p->number_count);
}

/* A slot's procedural effect (docs/effects.md) as a dict (a new
 * reference), or NULL. */
static PyObject *effect_dict(const sp_scene_effect_info *e)
{
    PyObject *d = PyDict_New();
    if (!d || sp__py_put(d, "type", PyUnicode_FromString(e->type_name)) < 0 ||
        sp__py_put(d, "amount", PyFloat_FromDouble(e->amount)) < 0 ||
        sp__py_put(d, "scale", PyFloat_FromDouble(e->scale)) < 0 ||
        sp__py_put(d, "contrast", PyFloat_FromDouble(e->contrast)) < 0 ||
        sp__py_put(d, "seed", PyLong_FromUnsignedLong(e->seed)) < 0 ||
        sp__py_put(d, "color_variation", PyFloat_FromDouble(e->color_variation)) < 0 ||
        sp__py_put(d, "space", PyUnicode_FromString(e->world_space ? "world" : "object")) < 0 ||
        sp__py_put(d, "extent", sp__py_dtuple(e->extent, 2)) < 0 || sp__py_put(d, "color", sp__py_dtuple(e->color, 3)) < 0 ||
        sp__py_put(d, "angle", PyFloat_FromDouble(e->angle)) < 0) {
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
    if (sp__py_put(out, "index", PyLong_FromUnsignedLongLong(d->index)) < 0 ||
        sp__py_put(out, "scenario", opt_str(d->scenario)) < 0 ||
        sp__py_put(out, "database", opt_str(d->database)) < 0 ||
        sp__py_put(out, "split", opt_str(d->split)) < 0 || sp__py_put(out, "variant", opt_str(d->variant)) < 0 ||
        sp__py_put(out, "sequence", opt_str(d->sequence)) < 0 ||
        sp__py_put(out, "seed", PyLong_FromUnsignedLongLong(d->seed)) < 0 ||
        sp__py_put(out, "point", PyLong_FromUnsignedLongLong(d->point)) < 0 ||
        sp__py_put(out, "vector", sp__py_dtuple(d->vector, (int)d->dimensions)) < 0)
        goto fail;
    PyObject *params = PyDict_New();
    if (sp__py_put(out, "params", params) < 0)
        goto fail;
    for (size_t i = 0; i < sp_scene_desc_param_count(sd); i++) {
        const sp_scene_param_info *p = sp_scene_desc_param(sd, i);
        PyObject *pd = sp__py_child_dict(params, p->name);
        if (!pd || sp__py_put(pd, "coord", PyLong_FromUnsignedLong(p->coordinate)) < 0 ||
            sp__py_put(pd, "u", PyFloat_FromDouble(p->u)) < 0 || sp__py_put(pd, "value", param_value(p)) < 0)
            goto fail;
    }
    PyObject *image = PyDict_New();
    if (sp__py_put(out, "image", image) < 0 ||
        sp__py_put(image, "width", PyLong_FromUnsignedLong(d->width)) < 0 ||
        sp__py_put(image, "height", PyLong_FromUnsignedLong(d->height)) < 0 ||
        sp__py_put(image, "spp", PyLong_FromUnsignedLong(d->spp)) < 0 ||
        sp__py_put(image, "max_bounces", PyLong_FromUnsignedLong(d->max_bounces)) < 0)
        goto fail;
    const sp_scene_camera_info *c = sp_scene_desc_camera(sd);
    PyObject *cam = PyDict_New();
    if (sp__py_put(out, "camera", cam) < 0 || sp__py_put(cam, "position", sp__py_dtuple(c->position, 3)) < 0 ||
        sp__py_put(cam, "target", sp__py_dtuple(c->target, 3)) < 0 ||
        sp__py_put(cam, "up", sp__py_dtuple(c->up, 3)) < 0 ||
        sp__py_put(cam, "matrix", sp__py_dtuple(c->matrix, 16)) < 0)
        goto fail;
    if (c->intrinsics) {
        double k[5] = {c->fx, c->fy, c->cx, c->cy, c->skew};
        if (sp__py_put(cam, "intrinsics", sp__py_dtuple(k, 5)) < 0)
            goto fail;
    } else if (sp__py_put(cam, "fov", PyFloat_FromDouble(c->fov)) < 0) {
        goto fail;
    }
    const sp_scene_environment_info *e = sp_scene_desc_environment(sd);
    if (e) {
        PyObject *env = PyDict_New();
        if (sp__py_put(out, "environment", env) < 0 || sp__py_put(env, "id", opt_str(e->id)) < 0 ||
            sp__py_put(env, "file", opt_str(e->file)) < 0 ||
            sp__py_put(env, "rotation", PyFloat_FromDouble(e->rotation)) < 0 ||
            sp__py_put(env, "intensity", PyFloat_FromDouble(e->intensity)) < 0)
            goto fail;
    } else if (sp__py_put(out, "environment", Py_NewRef(Py_None)) < 0) {
        goto fail;
    }
    const sp_scene_ground_info *g = sp_scene_desc_ground(sd);
    if (g) {
        PyObject *gd = PyDict_New();
        if (sp__py_put(out, "ground", gd) < 0 ||
            sp__py_put(gd, "mode", PyUnicode_FromString(g->mode_name)) < 0 ||
            sp__py_put(gd, "size", PyFloat_FromDouble(g->size)) < 0 ||
            sp__py_put(gd, "material", g->slot ? opt_str(g->slot->material) : Py_NewRef(Py_None)) < 0)
            goto fail;
        if (g->dome_radius > 0) {
            PyObject *dome = PyDict_New();
            if (sp__py_put(gd, "dome", dome) < 0 ||
                sp__py_put(dome, "radius", PyFloat_FromDouble(g->dome_radius)) < 0 ||
                sp__py_put(dome, "height", PyFloat_FromDouble(g->dome_height)) < 0)
                goto fail;
        } else if (sp__py_put(gd, "dome", Py_NewRef(Py_None)) < 0) {
            goto fail;
        }
    } else if (sp__py_put(out, "ground", Py_NewRef(Py_None)) < 0) {
        goto fail;
    }
    const sp_scene_placement_info *pl = sp_scene_desc_placement(sd);
    if (pl) {
        PyObject *pd = PyDict_New(), *failed = NULL;
        if (sp__py_put(out, "placement", pd) < 0 ||
            sp__py_put(pd, "requested", PyLong_FromUnsignedLong(pl->requested)) < 0 ||
            sp__py_put(pd, "placed", PyLong_FromUnsignedLong(pl->placed)) < 0 ||
            sp__py_put(pd, "failed", failed = PyList_New(0)) < 0)
            goto fail;
        for (size_t i = 0; i < pl->failure_count; i++) {
            const sp_scene_placement_failure *pf = &pl->failures[i];
            PyObject *fd = PyDict_New();
            if (!fd || PyList_Append(failed, fd) < 0) {
                Py_XDECREF(fd);
                goto fail;
            }
            Py_DECREF(fd);
            if (sp__py_put(fd, "object", opt_str(pf->object)) < 0 ||
                sp__py_put(fd, "instance", PyLong_FromUnsignedLong(pf->instance)) < 0 ||
                sp__py_put(fd, "reason", opt_str(pf->reason)) < 0 ||
                sp__py_put(fd, "attempts", PyLong_FromUnsignedLong(pf->attempts)) < 0)
                goto fail;
        }
    } else if (sp__py_put(out, "placement", Py_NewRef(Py_None)) < 0) {
        goto fail;
    }
    const sp_scene_background_info *bg = sp_scene_desc_background(sd);
    if (bg) {
        PyObject *bd = PyDict_New();
        static const char *const labels[] = {NULL, "coco", "kitti"};
        const char *lab = (unsigned)bg->labels < 3 ? labels[bg->labels] : NULL;
        if (sp__py_put(out, "background", bd) < 0 || sp__py_put(bd, "id", opt_str(bg->id)) < 0 ||
            sp__py_put(bd, "image", opt_str(bg->image)) < 0 ||
            sp__py_put(bd, "width", PyLong_FromUnsignedLong(bg->width)) < 0 ||
            sp__py_put(bd, "height", PyLong_FromUnsignedLong(bg->height)) < 0 ||
            sp__py_put(bd, "depth", opt_str(bg->depth)) < 0 ||
            sp__py_put(bd, "depth_scale", PyFloat_FromDouble(bg->depth_scale)) < 0 ||
            sp__py_put(bd, "occupancy", opt_str(bg->occupancy)) < 0 ||
            sp__py_put(bd, "distortion", bg->has_distortion ? sp__py_dtuple(bg->distortion, 5)
                                                            : Py_NewRef(Py_None)) < 0 ||
            sp__py_put(bd, "labels", opt_str(lab)) < 0 ||
            sp__py_put(bd, "labels_file", opt_str(bg->labels_file)) < 0 ||
            sp__py_put(bd, "labels_image", opt_str(bg->labels_image)) < 0 ||
            sp__py_put(bd, "colour_match",
                       PyUnicode_FromString(bg->colour_match == SP_COLOUR_MATCH_STATISTICS
                                                ? "statistics" : "none")) < 0)
            goto fail;
    } else if (sp__py_put(out, "background", Py_NewRef(Py_None)) < 0) {
        goto fail;
    }
    PyObject *lights = PyList_New(0);
    if (sp__py_put(out, "lights", lights) < 0)
        goto fail;
    for (size_t i = 0; i < sp_scene_desc_light_count(sd); i++) {
        const sp_scene_light_info *l = sp_scene_desc_light(sd, i);
        PyObject *ld = PyDict_New();
        if (!ld || PyList_Append(lights, ld) < 0) {
            Py_XDECREF(ld);
            goto fail;
        }
        Py_DECREF(ld);
        if (sp__py_put(ld, "name", opt_str(l->name)) < 0 ||
            sp__py_put(ld, "type", PyUnicode_FromString(l->type_name)) < 0 ||
            sp__py_put(ld, "color", sp__py_dtuple(l->color, 3)) < 0)
            goto fail;
        if (l->type == SP_LIGHT_SUN) {
            if (sp__py_put(ld, "direction", sp__py_dtuple(l->direction, 3)) < 0 ||
                sp__py_put(ld, "strength", PyFloat_FromDouble(l->strength)) < 0 ||
                sp__py_put(ld, "angle", PyFloat_FromDouble(l->angle)) < 0)
                goto fail;
        } else {
            if (sp__py_put(ld, "position", sp__py_dtuple(l->position, 3)) < 0 ||
                sp__py_put(ld, "power", PyFloat_FromDouble(l->power)) < 0)
                goto fail;
            if (l->type == SP_LIGHT_POINT &&
                sp__py_put(ld, "radius", PyFloat_FromDouble(l->radius)) < 0)
                goto fail;
            if (l->type == SP_LIGHT_AREA &&
                (sp__py_put(ld, "size", PyFloat_FromDouble(l->size)) < 0 ||
                 sp__py_put(ld, "direction", sp__py_dtuple(l->direction, 3)) < 0))
                goto fail;
        }
        if (l->has_temperature && sp__py_put(ld, "temperature", PyFloat_FromDouble(l->temperature)) < 0)
            goto fail;
    }
    PyObject *objects = PyList_New(0);
    if (sp__py_put(out, "objects", objects) < 0)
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
        PyObject *mats = sp__py_child_dict(od, "materials");
        if (!mats || sp__py_put(od, "name", opt_str(o->name)) < 0 ||
            sp__py_put(od, "instance", PyLong_FromUnsignedLong(o->instance)) < 0 ||
            sp__py_put(od, "model", opt_str(o->model)) < 0 ||
            sp__py_put(od, "class", opt_str(o->class_name)) < 0 ||
            sp__py_put(od, "class_id", PyLong_FromUnsignedLong(o->class_id)) < 0 ||
            sp__py_put(od, "mesh", is_mesh ? opt_str(o->mesh_file) : Py_NewRef(Py_None)) < 0 ||
            sp__py_put(od, "primitive", is_mesh ? Py_NewRef(Py_None) : opt_str(o->primitive_name)) < 0 ||
            sp__py_put(od, "transform", sp__py_dtuple(o->transform, 16)) < 0 ||
            sp__py_put(od, "annotated", PyBool_FromLong(o->annotated)) < 0 ||
            sp__py_put(od, "random", PyFloat_FromDouble(o->random)) < 0)
            goto fail;
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp_scene_slot_info *sl = sp_scene_desc_slot(sd, i, k);
            if (sp__py_put(mats, sl->name, opt_str(sl->material)) < 0)
                goto fail;
        }
        PyObject *fx = sp__py_child_dict(od, "effects");
        if (!fx)
            goto fail;
        for (size_t k = 0; k < o->slot_count; k++) {
            const sp_scene_slot_info *sl = sp_scene_desc_slot(sd, i, k);
            if (!sl->effect_count)
                continue;
            PyObject *list = PyList_New(0);
            if (sp__py_put(fx, sl->name, list) < 0)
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
    if (sp__py_put(out, "xml", PyUnicode_DecodeUTF8(xml, (Py_ssize_t)len, "strict")) < 0)
        goto fail;
    return out;
fail:
    Py_DECREF(out);
    return NULL;
}

/* Parse scene XML text into a dict; Error with file:line diagnostics. */
PyObject *sp__py_scene_dict_from_xml(modstate *st, const char *xml, size_t len, const char *name)
{
    sp_diagnostics *diag = sp__py_new_diag();
    if (!diag)
        return NULL;
    sp_scene_desc *desc = NULL;
    sp_status status = sp_scene_desc_read_memory(xml, len, name, diag, &desc);
    PyObject *out = NULL;
    if (status != SP_OK)
        sp__py_raise_status(st, status, diag, name);
    else
        out = desc_dict(desc, xml, len);
    sp_scene_desc_free(desc);
    sp_diagnostics_free(diag);
    return out;
}

PyObject *sp__py_mod_parse_scene(PyObject *module, PyObject *args, PyObject *kw)
{
    static char *kwlist[] = {"xml", "name", NULL};
    const char *xml, *name = "<scene>";
    Py_ssize_t len;
    if (!PyArg_ParseTupleAndKeywords(args, kw, "s#|s:parse_scene", kwlist, &xml, &len, &name))
        return NULL;
    return sp__py_scene_dict_from_xml(sp__py_state_of_module(module), xml, (size_t)len, name);
}

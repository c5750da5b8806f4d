/* The extension's Python entry points: step(), wrenches(), solve(), workspace(), vertex_limit(). */
#include "kernel.h"

/* -- the Python entry point of one step ----------------------------------------------------------- */

static int get_buffer(PyObject *obj, Py_buffer *b, char kind, Py_ssize_t row, int writable,
                      const char *name) {
    int flags = PyBUF_FORMAT | PyBUF_C_CONTIGUOUS | (writable ? PyBUF_WRITABLE : 0);
    if (PyObject_GetBuffer(obj, b, flags) < 0) {
        b->obj = NULL;
        return 0;
    }
    const char *f = b->format ? b->format : "B";
    if (*f == '<' || *f == '=' || *f == '@') f++;
    int type_ok = kind == 'd' ? strcmp(f, "d") == 0 : (strcmp(f, "l") == 0 || strcmp(f, "q") == 0);
    int shape_ok = row == 0 ? b->ndim == 1 : (b->ndim == 2 && (row < 0 || b->shape[1] == row));
    if (!type_ok || b->itemsize != 8 || !shape_ok) {
        PyErr_Format(PyExc_ValueError, "%s: expected a C-contiguous %s array%s", name,
                     kind == 'd' ? "float64" : "int64", row == 0 ? " of one axis" : " of shape (rows, p)");
        PyBuffer_Release(b);
        b->obj = NULL;
        return 0;
    }
    return 1;
}

static void release(Py_buffer *b) {
    if (b->obj) PyBuffer_Release(b);
}

static PyObject *py_step(PyObject *self, PyObject *args) {
    PyObject *vo, *fo, *no, *uo, *oo, *do_, *eo, *io, *mo;
    Py_buffer vb = {0}, fb = {0}, nb = {0}, ub = {0}, ob = {0}, db = {0}, eb = {0}, ib = {0};
    Py_buffer mb = {0};
    Py_ssize_t n_slots, index, seed;
    double eps, scale;
    Scratch scratch = {0};
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOOOOOnnndd", &vo, &fo, &no, &uo, &oo, &do_, &eo, &io, &mo,
                          &n_slots, &index, &seed, &eps, &scale))
        return NULL;
    PyObject *result = NULL;
    if (!get_buffer(uo, &ub, 'd', -1, 1, "normals")) goto done;
    Py_ssize_t capacity = ub.shape[0], p = ub.shape[1];
    if (!get_buffer(vo, &vb, 'd', p, 0, "vertices") || !get_buffer(fo, &fb, 'l', p, 1, "facets") ||
        !get_buffer(no, &nb, 'l', p, 1, "neighbors") || !get_buffer(oo, &ob, 'd', 0, 1, "offsets") ||
        !get_buffer(do_, &db, 'd', 0, 1, "distances") || !get_buffer(eo, &eb, 'd', 0, 1, "errors") ||
        !get_buffer(io, &ib, 'd', 0, 0, "interior") || !get_buffer(mo, &mb, 'd', 0, 0, "metric"))
        goto done;
    if (p < 2 || p > MAX_DIMENSION || fb.shape[0] != capacity || nb.shape[0] != capacity ||
        ob.shape[0] != capacity || db.shape[0] != capacity || eb.shape[0] != capacity ||
        ib.shape[0] != p || mb.shape[0] != p || n_slots < 0 || n_slots > capacity || index < 0 ||
        index >= vb.shape[0] || seed >= n_slots || seed < -1 || !(eps >= 0.0) || !(scale > 0.0)) {
        PyErr_SetString(PyExc_ValueError, "inconsistent polytope arrays or arguments");
        goto done;
    }
    Poly P = {p, capacity, n_slots, vb.shape[0], vb.shape[0], vb.buf, fb.buf, nb.buf, ub.buf, ob.buf,
              db.buf, eb.buf, ib.buf, mb.buf, 1};
    if (!neighbors_in_range(&P)) {
        PyErr_SetString(PyExc_ValueError, "neighbors: a facet index is outside [0, n_slots)");
        goto done;
    }
    Py_ssize_t n_seen, n_new, nearest = -1;
    int status = poly_step(&P, &scratch, index, seed, eps, scale, &n_seen, &n_new);
    if (status == NO_MEMORY) {
        PyErr_NoMemory();
        goto done;
    }
    if (status == OK) nearest = least_distance(&P, n_slots + n_new);
    result = Py_BuildValue("innn", status, n_seen, n_new, nearest);
done:
    scratch_free(&scratch);
    release(&vb), release(&fb), release(&nb), release(&ub), release(&ob), release(&db);
    release(&eb), release(&ib), release(&mb);
    return result;
}

/* -- primitive wrenches ----------------------------------------------------------------------------- */

static PyObject *py_wrenches(PyObject *self, PyObject *args) {
    PyObject *ao, *no, *to, *mo, *go, *lo, *co, *wo, *so, *bo = Py_None;
    Py_ssize_t n, edges;
    int contact;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOOOninOO|O", &ao, &no, &to, &mo, &go, &lo, &co, &n, &contact,
                          &edges, &wo, &so, &bo))
        return NULL;
    Py_buffer ab = {0}, nb = {0}, tb = {0}, mb = {0}, gb = {0}, lb = {0}, cb = {0}, wb = {0}, sb = {0};
    Py_buffer bb = {0};
    PyObject *result = NULL;
    if (!get_buffer(ao, &ab, 'd', -1, 0, "arms")) goto done;
    Py_ssize_t N = ab.shape[0], d = ab.shape[1], p = d == 2 ? 3 : 6;
    if (!get_buffer(no, &nb, 'd', d, 0, "normals") || !get_buffer(mo, &mb, 'd', 0, 0, "mu") ||
        !get_buffer(lo, &lb, 'd', 0, 0, "lam") || !get_buffer(co, &cb, 'd', 2, 0, "cos_sin") ||
        !get_buffer(wo, &wb, 'd', p, 1, "wrenches") || !get_buffer(so, &sb, 'd', p, 1, "metric") ||
        (to != Py_None && !get_buffer(to, &tb, 'd', d, 0, "tangents")) ||
        (go != Py_None && !get_buffer(go, &gb, 'd', 0, 0, "torsion")) ||
        (bo != Py_None && !get_buffer(bo, &bb, 'd', p, 1, "basis")))
        goto done;
    Py_ssize_t G = n > 0 ? N / n : 0, k = local_dimension(d, contact);
    Py_ssize_t m = contact == CONTACT_FRICTIONLESS ? 1 : d == 2 ? 2 : contact == CONTACT_SOFT ? 2 * edges : edges;
    if ((d != 2 && d != 3) || n < 1 || G * n != N || edges < 1 || contact < CONTACT_FRICTIONLESS ||
        contact > CONTACT_SOFT || (contact == CONTACT_SOFT && (d != 3 || !gb.obj)) ||
        nb.shape[0] != N || mb.shape[0] != N || lb.shape[0] != G || (gb.obj && gb.shape[0] != N) ||
        (tb.obj && (d != 3 || tb.shape[0] != 2 * N)) || (d == 3 && contact != CONTACT_FRICTIONLESS && cb.shape[0] < edges) ||
        wb.shape[0] != N * m || sb.shape[0] != G || (bb.obj && bb.shape[0] != N * k)) {
        PyErr_SetString(PyExc_ValueError, "wrenches: inconsistent arrays or settings");
        goto done;
    }
    const double *A = ab.buf, *Nr = nb.buf, *T = tb.obj ? tb.buf : NULL, *Mu = mb.buf;
    const double *Ga = gb.obj ? gb.buf : NULL, *L = lb.buf, *CS = cb.buf;
    double *W = wb.buf, *S = sb.buf, *Bs = bb.obj ? bb.buf : NULL;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t g = 0; g < G; g++) {
        double root_lam = sqrt(L[g]);
        for (Py_ssize_t i = g * n; i < (g + 1) * n; i++)
            contact_wrenches(d, contact, edges, A + i * d, Nr + i * d, T ? T + i * 2 * d : NULL, Mu[i],
                             Ga ? Ga[i] : 0.0, root_lam, CS, W + i * m * p, Bs ? Bs + i * k * p : NULL);
        wrench_metric(W + g * n * m * p, n * m, p, S + g * p);
    }
    Py_END_ALLOW_THREADS
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release(&ab), release(&nb), release(&tb), release(&mb), release(&gb), release(&lb);
    release(&cb), release(&wb), release(&sb), release(&bb);
    return result;
}

/* -- the whole loop ----------------------------------------------------------------------------------- */

/* The names of the solve statuses, by code (graspopt.methods.exact._compiled reads them). */
static const char *const solve_status_names[] = {
    [S_OPTIMAL] = "optimal", [S_NOT_FORCE_CLOSURE] = "not_force_closure", [S_DEGENERATE] = "degenerate",
    [S_MAX_ITERATIONS] = "max_iterations", [S_TIME_LIMIT] = "time_limit", [S_FALLBACK] = "fallback",
    [S_NO_MEMORY] = "no_memory", [S_CLOSURE_CHECK] = "closure_check",
};

/* A workspace owned by Python (a capsule, made by workspace()): the memory of the loop, kept
 * between calls of solve() by whoever holds it, so that a one-grasp call starts from the arrays
 * the last one grew instead of allocating and growing them again (at 4 x 8 L-infinity about 50 us
 * of a 200 us call). graspopt keeps one per thread. A call finding it in use (by another thread)
 * works in a workspace of its own; arrays past KEPT_ROWS facet rows are not kept. */
#define KEPT_ROWS 65536
#define WORKSPACE_CAPSULE "graspopt.methods.exact._kernel.Workspace"

typedef struct {
    Workspace ws;
    int busy;
} HeldWorkspace;

static void workspace_capsule_free(PyObject *capsule) {
    HeldWorkspace *held = PyCapsule_GetPointer(capsule, WORKSPACE_CAPSULE);
    if (!held) return;
    workspace_free(&held->ws);
    free(held);
}

static PyObject *py_workspace(PyObject *self, PyObject *unused) {
    (void)self, (void)unused;
    HeldWorkspace *held = calloc(1, sizeof(HeldWorkspace));
    if (!held) return PyErr_NoMemory();
    PyObject *capsule = PyCapsule_New(held, WORKSPACE_CAPSULE, workspace_capsule_free);
    if (!capsule) free(held);
    return capsule;
}

/* The loop's settings, read by name from a Python object (graspopt.methods.exact._compiled.
 * KernelSettings); 0 with an exception set if one is missing or of the wrong type. */
static int read_settings(PyObject *obj, Settings *cfg) {
    struct { const char *name; double *value; } reals[] = {
        {"tol", &cfg->tol}, {"time_limit", &cfg->time_limit}, {"rank_rtol", &cfg->rank_rtol},
        {"visible_rtol", &cfg->visible_rtol}, {"noise_rtol", &cfg->noise_rtol},
        {"retry_factor", &cfg->retry_factor},
    };
    struct { const char *name; Py_ssize_t *value; } counts[] = {
        {"max_iterations", &cfg->max_iterations}, {"retries", &cfg->retries},
        {"initial_rows", &cfg->initial_rows}, {"closure_check_after", &cfg->closure_check_after},
        {"tear_repairs", &cfg->tear_repairs},
    };
    for (size_t k = 0; k < sizeof(reals) / sizeof(reals[0]); k++) {
        PyObject *v = PyObject_GetAttrString(obj, reals[k].name);
        if (!v) return 0;
        *reals[k].value = PyFloat_AsDouble(v);
        Py_DECREF(v);
        if (*reals[k].value == -1.0 && PyErr_Occurred()) return 0;
    }
    for (size_t k = 0; k < sizeof(counts) / sizeof(counts[0]); k++) {
        PyObject *v = PyObject_GetAttrString(obj, counts[k].name);
        if (!v) return 0;
        *counts[k].value = PyLong_AsSsize_t(v);
        Py_DECREF(v);
        if (*counts[k].value == -1 && PyErr_Occurred()) return 0;
    }
    if (cfg->max_iterations < 1 || !(cfg->time_limit > 0) || !(cfg->tol >= 0) || cfg->retries < 0 ||
        cfg->initial_rows < 1 || cfg->closure_check_after < 0 || cfg->tear_repairs < 0) {
        PyErr_SetString(PyExc_ValueError, "solve: settings out of range");
        return 0;
    }
    return 1;
}

/* The outputs of solve(), one row per grasp, read by name from a Python object
 * (graspopt.methods.exact._compiled.Outcomes): its arrays, written in place. */
enum { OUT_STATUS, OUT_LOWER, OUT_UPPER, OUT_DIRECTION, OUT_ITERATIONS, OUT_VERTICES, OUT_FACETS,
       OUT_SECONDS, OUT_SCALED_LOWER, OUT_SCALED_UPPER, N_OUTPUTS };
static const struct { const char *name; char kind; int per_coordinate; } outputs[N_OUTPUTS] = {
    [OUT_STATUS] = {"status", 'l', 0}, [OUT_LOWER] = {"lower", 'd', 0}, [OUT_UPPER] = {"upper", 'd', 0},
    [OUT_DIRECTION] = {"direction", 'd', 1}, [OUT_ITERATIONS] = {"iterations", 'l', 0},
    [OUT_VERTICES] = {"vertices", 'l', 0}, [OUT_FACETS] = {"facets", 'l', 0},
    [OUT_SECONDS] = {"seconds", 'd', 0}, [OUT_SCALED_LOWER] = {"scaled_lower", 'd', 0},
    [OUT_SCALED_UPPER] = {"scaled_upper", 'd', 0},
};

static int get_output(PyObject *out, int k, Py_ssize_t G, Py_ssize_t p, Py_buffer *b) {
    PyObject *array = PyObject_GetAttrString(out, outputs[k].name);
    if (!array) return 0;
    int ok = get_buffer(array, b, outputs[k].kind, outputs[k].per_coordinate ? p : 0, 1, outputs[k].name);
    Py_DECREF(array);
    if (ok && b->shape[0] != G) {
        PyErr_Format(PyExc_ValueError, "solve: %s has %zd rows for %zd grasps", outputs[k].name,
                     b->shape[0], G);
        ok = 0;
    }
    return ok;
}

/* The exact cones of a stack (solve()'s basis, mu, torsion): each contact's wrench basis as k rows of
 * p (k = 3 hard, 4 soft fingers), friction and torsion per contact; 0 with an exception set if they
 * are inconsistent. */
static int get_cones(PyObject *bo, PyObject *uo, PyObject *go, Py_ssize_t G, Py_ssize_t n, Py_ssize_t p,
                     Py_buffer *bb, Py_buffer *ub, Py_buffer *gb, Py_ssize_t *k) {
    if (!get_buffer(bo, bb, 'd', p, 0, "basis") || !get_buffer(uo, ub, 'd', 0, 0, "mu") ||
        (go != Py_None && !get_buffer(go, gb, 'd', 0, 0, "torsion")))
        return 0;
    *k = G * n > 0 ? bb->shape[0] / (G * n) : 0;
    if ((*k != 3 && *k != 4) || bb->shape[0] != G * n * *k || ub->shape[0] != G * n ||
        (*k == 4) != (gb->obj != NULL) || (gb->obj && gb->shape[0] != G * n)) {
        PyErr_SetString(PyExc_ValueError, "solve: inconsistent exact cones (basis, mu, torsion)");
        return 0;
    }
    return 1;
}

static PyObject *py_solve(PyObject *self, PyObject *args, PyObject *kwargs) {
    static char *keywords[] = {"wrenches", "n", "m", "kind", "limits", "metric", "tau", "settings",
                               "out", "workspace", "basis", "mu", "torsion", "vertices", NULL};
    PyObject *wo, *lo, *mo, *to, *settings, *out, *capsule = Py_None;
    PyObject *bo = Py_None, *uo = Py_None, *go = Py_None, *vo = Py_None;
    Py_ssize_t n, m, k = 0;
    int kind;
    (void)self;
    if (!PyArg_ParseTupleAndKeywords(args, kwargs, "OnniOOOOO|O$OOOO", keywords, &wo, &n, &m, &kind, &lo,
                                     &mo, &to, &settings, &out, &capsule, &bo, &uo, &go, &vo))
        return NULL;
    Py_buffer wb = {0}, lb = {0}, mb = {0}, tb = {0}, ob[N_OUTPUTS] = {{0}};
    Py_buffer bb = {0}, ub = {0}, gb = {0}, vb = {0};
    PyObject *result = NULL;
    Settings cfg;
    HeldWorkspace *held = NULL;
    if (capsule != Py_None && !(held = PyCapsule_GetPointer(capsule, WORKSPACE_CAPSULE))) return NULL;
    if (!read_settings(settings, &cfg) || !get_buffer(mo, &mb, 'd', -1, 0, "metric")) goto done;
    Py_ssize_t G = mb.shape[0], p = mb.shape[1];
    if (!get_buffer(wo, &wb, 'd', p, 0, "wrenches") || !get_buffer(to, &tb, 'd', 0, 0, "tau")) goto done;
    for (int j = 0; j < N_OUTPUTS; j++)
        if (!get_output(out, j, G, p, &ob[j])) goto done;
    if (kind == SET_WEIGHTED && !get_buffer(lo, &lb, 'd', n, 0, "limits")) goto done;
    if (bo != Py_None && !get_cones(bo, uo, go, G, n, p, &bb, &ub, &gb, &k)) goto done;
    if (vo != Py_None && (!get_buffer(vo, &vb, 'd', p, 1, "vertices") || G != 1)) {
        if (vb.obj) PyErr_SetString(PyExc_ValueError, "solve: vertices are kept for one grasp only");
        goto done;
    }
    if (p < 2 || p > MAX_DIMENSION || n < 1 || m < 1 || wb.shape[0] != G * n * m || tb.shape[0] != G ||
        (kind == SET_WEIGHTED && lb.shape[0] != G) || kind < SET_L1 || kind > SET_WEIGHTED) {
        PyErr_SetString(PyExc_ValueError, "solve: inconsistent arrays");
        goto done;
    }
    double *columns = malloc(sizeof(double) * (size_t)(n * m * p));
    if (!columns) {
        PyErr_NoMemory();
        goto done;
    }
    Workspace own = {0}, *ws = &own;
    if (held && !held->busy) held->busy = 1, ws = &held->ws; /* (taken while the GIL is held) */
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t g = 0; g < G; g++) {
        WrenchSet S = {n, m, p, (const double *)wb.buf + g * n * m * p, kind,
                       kind == SET_WEIGHTED ? (const double *)lb.buf + g * n : NULL, columns,
                       k, k ? (const double *)bb.buf + g * n * k * p : NULL,
                       k ? (const double *)ub.buf + g * n : NULL,
                       k == 4 ? (const double *)gb.buf + g * n : NULL};
        if (!k) wrench_columns(&S);
        Outcome o = {0};
        o.direction = (double *)ob[OUT_DIRECTION].buf + g * p;
        solve_one(&S, (const double *)mb.buf + g * p, ((const double *)tb.buf)[g], &cfg, ws, &o);
        ((int64_t *)ob[OUT_STATUS].buf)[g] = o.status;
        ((double *)ob[OUT_LOWER].buf)[g] = o.lower;
        ((double *)ob[OUT_UPPER].buf)[g] = o.upper;
        ((int64_t *)ob[OUT_ITERATIONS].buf)[g] = o.iterations;
        ((int64_t *)ob[OUT_VERTICES].buf)[g] = o.vertices;
        ((int64_t *)ob[OUT_FACETS].buf)[g] = o.facets;
        ((double *)ob[OUT_SECONDS].buf)[g] = o.seconds;
        ((double *)ob[OUT_SCALED_LOWER].buf)[g] = o.scaled_lower;
        ((double *)ob[OUT_SCALED_UPPER].buf)[g] = o.scaled_upper;
        /* a step it could not repair: the polytope's vertices and the point it did not add (row
         * o.vertices), scaled, for the Python loop to rebuild with qhull and go on from */
        if (vb.obj && o.status == S_FALLBACK && o.vertices < vb.shape[0])
            memcpy(vb.buf, ws->P.vertices, sizeof(double) * (size_t)((o.vertices + 1) * p));
    }
    Py_END_ALLOW_THREADS
    if (ws != &own) {
        if (ws->allocated && ws->P.capacity > KEPT_ROWS) workspace_free(ws);
        held->busy = 0;
    }
    workspace_free(&own);
    free(columns);
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release(&wb), release(&lb), release(&mb), release(&tb), release(&bb), release(&ub), release(&gb);
    release(&vb);
    for (int j = 0; j < N_OUTPUTS; j++) release(&ob[j]);
    return result;
}

static PyObject *py_vertex_limit(PyObject *self, PyObject *arg) {
    (void)self;
    Py_ssize_t p = PyLong_AsSsize_t(arg);
    if (p == -1 && PyErr_Occurred()) return NULL;
    return PyLong_FromLongLong(vertex_limit(p));
}

static PyMethodDef methods[] = {
    {"step", py_step, METH_VARARGS,
     "step(vertices, facets, neighbors, normals, offsets, distances, interior, metric, n_slots, "
     "index, seed, eps) -> (status, seen, new, nearest)\n\nOne beneath-beyond step in place; see "
     "graspopt.methods.exact._step.step_numpy for the contract."},
    {"solve", (PyCFunction)(void (*)(void))py_solve, METH_VARARGS | METH_KEYWORDS,
     "solve(wrenches, n, m, kind, limits, metric, tau, settings, out, workspace=None, *, basis=None, "
     "mu=None, torsion=None, vertices=None) -> None\n\n"
     "The exact method for a stack of grasps of one shape: settings and out are read by name (the "
     "loop's settings; the output arrays, written in place), workspace is one made by "
     "workspace(); basis, mu (and torsion for soft fingers) make the cones exact; vertices (one "
     "grasp) gets the polytope of a step the loop could not repair; see "
     "graspopt.methods.exact._compiled."},
    {"workspace", py_workspace, METH_NOARGS,
     "workspace() -> a workspace for solve(), whose memory is kept between the calls given it."},
    {"wrenches", py_wrenches, METH_VARARGS,
     "wrenches(arms, normals, tangents, mu, torsion, lam, cos_sin, n, contact, edges, wrenches, "
     "metric, basis=None) -> None\n\nThe primitive wrenches and scaling metric of a stack of grasps "
     "(written in place), and each contact's wrench basis as k rows if basis is given; see "
     "graspopt.methods.exact._compiled.stack_wrenches."},
    {"vertex_limit", py_vertex_limit, METH_O,
     "vertex_limit(p) -> int: vertex indices below it fit a sub-ridge key (0: no limit)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_kernel", "graspopt's exact method, compiled.", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__kernel(void) {
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    struct { const char *name; long value; } ints[] = {
        {"OK", OK}, {"NOT_SEEN", NOT_SEEN}, {"TORN", TORN}, {"FULL", FULL},
        {"TOO_MANY_VERTICES", TOO_MANY_VERTICES}, {"MAX_DIMENSION", MAX_DIMENSION},
        {"SOLVE_OPTIMAL", S_OPTIMAL}, {"SOLVE_NOT_FORCE_CLOSURE", S_NOT_FORCE_CLOSURE},
        {"SOLVE_DEGENERATE", S_DEGENERATE}, {"SOLVE_MAX_ITERATIONS", S_MAX_ITERATIONS},
        {"SOLVE_TIME_LIMIT", S_TIME_LIMIT}, {"SOLVE_FALLBACK", S_FALLBACK},
        {"SOLVE_NO_MEMORY", S_NO_MEMORY}, {"SOLVE_CLOSURE_CHECK", S_CLOSURE_CHECK}, {"SET_L1", SET_L1}, {"SET_LINF", SET_LINF},
        {"SET_WEIGHTED", SET_WEIGHTED}, {"CONTACT_FRICTIONLESS", CONTACT_FRICTIONLESS},
        {"CONTACT_HARD", CONTACT_HARD}, {"CONTACT_SOFT", CONTACT_SOFT},
    };
    for (size_t k = 0; k < sizeof(ints) / sizeof(ints[0]); k++)
        if (PyModule_AddIntConstant(m, ints[k].name, ints[k].value)) {
            Py_DECREF(m);
            return NULL;
        }
    struct { const char *name; double value; } floats[] = {
        {"FLAT_RTOL", FLAT_RTOL}, {"ROUNDING", ROUNDING}, {"PLANE_RTOL", PLANE_RTOL},
        {"SOLVE_RTOL", SOLVE_RTOL}, {"METRIC_LOW", METRIC_LOW}, {"METRIC_HIGH", METRIC_HIGH},
    };
    for (size_t k = 0; k < sizeof(floats) / sizeof(floats[0]); k++)
        if (PyModule_AddObject(m, floats[k].name, PyFloat_FromDouble(floats[k].value))) {
            Py_DECREF(m);
            return NULL;
        }
    PyObject *names = PyTuple_New(sizeof(solve_status_names) / sizeof(solve_status_names[0]));
    for (Py_ssize_t k = 0; names && k < PyTuple_GET_SIZE(names); k++)
        PyTuple_SET_ITEM(names, k, PyUnicode_FromString(solve_status_names[k]));
    if (!names || PyModule_AddObject(m, "SOLVE_STATUSES", names)) {
        Py_XDECREF(names);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}

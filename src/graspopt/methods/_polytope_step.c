/* One beneath-beyond step of graspopt's inner polytope, compiled.
 *
 * This is the C twin of graspopt.methods.polytope_step.step_numpy; the two have the same contract and
 * are tested against each other. The polytope lives in NumPy arrays owned by Python (rows beyond
 * n_slots are spare capacity); this function only reads and rewrites them:
 *
 *   vertices  (V, p) float64   x = vertices[index] is the point being added
 *   facets    (F, p) int64     sorted vertex indices of each facet
 *   neighbors (F, p) int64     neighbors[f, j]: the facet across the ridge opposite facets[f, j]
 *   normals   (F, p) float64   unit outward normals; 0 on dead rows
 *   offsets   (F,)   float64   a.x <= b on the polytope; +inf on dead rows
 *
 * The seen region is the set of facets beyond x by more than eps that is connected to `seed`
 * (every such facet when seed < 0). Its horizon ridges are coned to x: the new facets get their
 * planes from the pencil of the two facets meeting at the ridge, d_S (a_O, b_O) - d_O (a_S, b_S)
 * with d = a.x - b, and are paired with each other across the sub-ridges through x. Nothing is
 * written unless the whole step is consistent.
 *
 * Every buffer's type and layout, and every neighbour index of the rows in use, is checked before
 * anything runs, so inconsistent arrays raise ValueError instead of reading out of bounds.
 *
 * Returns (status, seen, new, nearest): status 0 on success (then `new` rows were appended at
 * n_slots, `seen` rows killed, and `nearest` is the first row of least offset), NOT_SEEN (1) when
 * no facet sees x, TORN (2) when the horizon is not a closed ridge cycle or a new plane is flat,
 * FULL (3) when fewer than `new` spare rows are left, and TOO_MANY_VERTICES (4) when vertex
 * indices no longer fit the ridge keys; nearest is -1 unless the status is 0.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { OK = 0, NOT_SEEN = 1, TORN = 2, FULL = 3, TOO_MANY_VERTICES = 4, NO_MEMORY = -1, CORRUPT = -2 };

/* The contract's constants, exported to Python (a test asserts they equal the NumPy twin's). */
#define FLAT_RTOL 1e-13
#define MAX_DIMENSION 64

/* Bits per vertex index in a sub-ridge key: p - 2 indices packed into 64 bits. */
static int key_bits(Py_ssize_t p) { return p > 2 ? (int)(64 / (p - 2)) : 64; }

/* Vertex indices 0 .. vertex_limit(p) - 1 fit a key (0: no limit below 2^63). */
static long long vertex_limit(Py_ssize_t p) {
    int bits = key_bits(p);
    return bits < 63 ? (long long)1 << bits : 0;
}

typedef struct {
    Py_ssize_t p, n_slots, capacity;
    const double *x;
    int64_t *facets, *neighbors;
    double *normals, *offsets;
    /* scratch: n_slots long (beyond, state, region), then one entry per horizon ridge */
    double *beyond;
    char *state;     /* UNVISITED, SEEN or VISITED (beyond computed, not seen) */
    int64_t *region; /* the seen facets, in index order once marked */
    Py_ssize_t n_region;
    int64_t *inner, *outer, *slot, *outer_slot;
    double *new_normals, *new_offsets;
    uint64_t *keys;  /* sub-ridge h * (p - 1) + k: ridge h without its vertex k, plus x */
    int64_t *partner; /* the other sub-ridge with the same key */
} Step;

enum { UNVISITED = 0, SEEN = 1, VISITED = 2 };

static double beyond(const Step *s, int64_t f) {
    double d = -s->offsets[f];
    for (Py_ssize_t k = 0; k < s->p; k++) d += s->normals[f * s->p + k] * s->x[k];
    return d;
}

/* Mark the seen region; returns its size. From a seed, a breadth-first search through seen
 * facets: only they and their neighbours are ever measured (dead rows are at -inf). */
static Py_ssize_t mark_seen(Step *s, Py_ssize_t seed, double eps) {
    Py_ssize_t p = s->p, count = 0;
    memset(s->state, UNVISITED, (size_t)s->n_slots);
    if (seed < 0) {
        for (Py_ssize_t f = 0; f < s->n_slots; f++) {
            s->beyond[f] = beyond(s, f);
            s->state[f] = s->beyond[f] > eps ? SEEN : VISITED;
            if (s->state[f] == SEEN) s->region[count++] = f;
        }
        return s->n_region = count;
    }
    s->beyond[seed] = beyond(s, seed);
    if (!(s->beyond[seed] > eps)) return 0;
    s->state[seed] = SEEN;
    s->region[count++] = seed;
    for (Py_ssize_t i = 0; i < count; i++) {
        int64_t f = s->region[i];
        for (Py_ssize_t j = 0; j < p; j++) {
            int64_t g = s->neighbors[f * p + j];
            if (s->state[g] != UNVISITED) continue;
            s->beyond[g] = beyond(s, g);
            s->state[g] = s->beyond[g] > eps ? SEEN : VISITED;
            if (s->state[g] == SEEN) s->region[count++] = g;
        }
    }
    count = 0; /* (listed again in index order, as the NumPy kernel has them) */
    for (Py_ssize_t f = 0; f < s->n_slots; f++)
        if (s->state[f] == SEEN) s->region[count++] = f;
    return s->n_region = count;
}

static Py_ssize_t count_horizon(const Step *s) {
    Py_ssize_t p = s->p, h = 0;
    for (Py_ssize_t i = 0; i < s->n_region; i++)
        for (Py_ssize_t j = 0; j < p; j++)
            h += s->state[s->neighbors[s->region[i] * p + j]] != SEEN;
    return h;
}

/* Every neighbour index of the rows in use lies in [0, n_slots): checked once, before anything
 * reads through them. */
static int neighbors_in_range(const Step *s) {
    for (Py_ssize_t k = 0; k < s->n_slots * s->p; k++)
        if (s->neighbors[k] < 0 || s->neighbors[k] >= s->n_slots) return 0;
    return 1;
}

/* The horizon ridges (seen facet, slot, unseen facet), seen facets in index order. */
static void find_horizon(Step *s) {
    Py_ssize_t p = s->p, h = 0;
    for (Py_ssize_t i = 0; i < s->n_region; i++) {
        int64_t f = s->region[i];
        for (Py_ssize_t j = 0; j < p; j++) {
            int64_t g = s->neighbors[f * p + j];
            if (s->state[g] != SEEN) s->inner[h] = f, s->slot[h] = j, s->outer[h] = g, h++;
        }
    }
}

/* Scratch for h horizon ridges, in one block (freed with s->inner). */
static int alloc_horizon(Step *s, Py_ssize_t h) {
    Py_ssize_t p = s->p;
    size_t ints = sizeof(int64_t) * h, doubles = sizeof(double) * h;
    char *block = malloc(4 * ints + (p + 1) * doubles + 2 * sizeof(int64_t) * h * (p - 1));
    if (!block) return 0;
    s->inner = (int64_t *)block, s->outer = s->inner + h, s->slot = s->outer + h;
    s->outer_slot = s->slot + h;
    s->new_normals = (double *)(s->outer_slot + h), s->new_offsets = s->new_normals + h * p;
    s->keys = (uint64_t *)(s->new_offsets + h), s->partner = (int64_t *)(s->keys + h * (p - 1));
    return 1;
}

static int new_planes(Step *s, Py_ssize_t h_count) {
    Py_ssize_t p = s->p;
    for (Py_ssize_t h = 0; h < h_count; h++) {
        int64_t S = s->inner[h], O = s->outer[h];
        double dS = s->beyond[S], dO = s->beyond[O], length = 0.0;
        double *a = s->new_normals + h * p;
        for (Py_ssize_t k = 0; k < p; k++) {
            a[k] = dS * s->normals[O * p + k] - dO * s->normals[S * p + k];
            length += a[k] * a[k];
        }
        length = sqrt(length);
        if (length <= FLAT_RTOL * (dS > 1e-300 ? dS : 1e-300) || dO > dS) return TORN;
        for (Py_ssize_t k = 0; k < p; k++) a[k] /= length;
        s->new_offsets[h] = (dS * s->offsets[O] - dO * s->offsets[S]) / length;
        /* the outer facet's slot that faces the seen one */
        Py_ssize_t t = 0;
        while (t < p && s->neighbors[O * p + t] != S) t++;
        if (t == p) return TORN;
        s->outer_slot[h] = t;
    }
    return OK;
}

/* Ridge vertices of horizon h: facet inner[h] without its vertex at slot[h]. */
static void ridge_of(const Step *s, Py_ssize_t h, int64_t *ridge) {
    Py_ssize_t p = s->p, r = 0;
    const int64_t *f = s->facets + s->inner[h] * p;
    for (Py_ssize_t k = 0; k < p; k++)
        if (k != s->slot[h]) ridge[r++] = f[k];
}

static uint64_t mix(uint64_t key) { /* splitmix64's finaliser */
    key = (key ^ (key >> 30)) * 0xbf58476d1ce4e5b9ULL;
    key = (key ^ (key >> 27)) * 0x94d049bb133111ebULL;
    return key ^ (key >> 31);
}

/* Pair the new facets across their sub-ridges, each of which must occur exactly twice: a hash
 * table of the keys (vertex indices packed into 64 bits), linear probing. */
static int pair_subridges(Step *s, Py_ssize_t h_count, Py_ssize_t n_vertices) {
    Py_ssize_t p = s->p, m = p - 1, n_subs = h_count * m;
    int bits = key_bits(p);
    long long limit = vertex_limit(p);
    if (limit > 0 && n_vertices > limit) return TOO_MANY_VERTICES;
    if (n_subs % 2) return TORN;
    int64_t ridge[64];
    for (Py_ssize_t h = 0; h < h_count; h++) {
        ridge_of(s, h, ridge);
        for (Py_ssize_t k = 0; k < m; k++) {
            uint64_t key = 0;
            for (Py_ssize_t i = 0; i < m; i++)
                if (i != k) key = (bits < 64 ? key << bits : 0) | (uint64_t)ridge[i];
            s->keys[h * m + k] = key;
        }
    }
    size_t size = 16;
    while (size < 2 * (size_t)n_subs) size *= 2;
    int64_t *table = malloc(sizeof(int64_t) * size);
    if (!table) return NO_MEMORY;
    memset(table, 0xff, sizeof(int64_t) * size); /* all -1 */
    int status = OK;
    for (Py_ssize_t i = 0; i < n_subs && status == OK; i++) {
        s->partner[i] = -1;
        size_t slot = mix(s->keys[i]) & (size - 1);
        while (table[slot] >= 0 && s->keys[table[slot]] != s->keys[i]) slot = (slot + 1) & (size - 1);
        int64_t j = table[slot];
        if (j < 0)
            table[slot] = i;
        else if (s->partner[j] >= 0)
            status = TORN; /* a third facet on one sub-ridge */
        else
            s->partner[j] = i, s->partner[i] = j;
    }
    for (Py_ssize_t i = 0; i < n_subs && status == OK; i++)
        if (s->partner[i] < 0) status = TORN; /* a sub-ridge on one new facet only */
    free(table);
    return status;
}

static void commit(Step *s, Py_ssize_t h_count, Py_ssize_t index) {
    Py_ssize_t p = s->p, m = p - 1, first = s->n_slots;
    int64_t ridge[64];
    for (Py_ssize_t h = 0; h < h_count; h++) {
        Py_ssize_t row = first + h;
        ridge_of(s, h, ridge);
        for (Py_ssize_t k = 0; k < m; k++) s->facets[row * p + k] = ridge[k];
        s->facets[row * p + m] = index;
        for (Py_ssize_t k = 0; k < p; k++) s->normals[row * p + k] = s->new_normals[h * p + k];
        s->offsets[row] = s->new_offsets[h];
        s->neighbors[row * p + m] = s->outer[h];
        s->neighbors[s->outer[h] * p + s->outer_slot[h]] = row;
    }
    for (Py_ssize_t a = 0; a < h_count * m; a++) {
        int64_t b = s->partner[a];
        s->neighbors[(first + a / m) * p + a % m] = first + b / m;
    }
    for (Py_ssize_t i = 0; i < s->n_region; i++) {
        int64_t f = s->region[i];
        s->offsets[f] = INFINITY;
        for (Py_ssize_t k = 0; k < p; k++) s->normals[f * p + k] = 0.0;
    }
}

static Py_ssize_t least_offset(const Step *s, Py_ssize_t rows) {
    Py_ssize_t best = 0;
    for (Py_ssize_t f = 1; f < rows; f++)
        if (s->offsets[f] < s->offsets[best]) best = f;
    return best;
}

static int run_step(Step *s, Py_ssize_t index, Py_ssize_t seed, double eps, Py_ssize_t *n_seen,
                    Py_ssize_t *n_new) {
    if (!neighbors_in_range(s)) return CORRUPT;
    *n_seen = mark_seen(s, seed, eps);
    if (*n_seen == 0) return NOT_SEEN;
    Py_ssize_t h_count = count_horizon(s);
    *n_new = h_count;
    if (h_count < s->p) return TORN;
    if (s->n_slots + h_count > s->capacity) return FULL;
    if (!alloc_horizon(s, h_count)) return NO_MEMORY;
    find_horizon(s);
    int status = new_planes(s, h_count);
    if (status == OK) status = pair_subridges(s, h_count, index + 1);
    if (status == OK) commit(s, h_count, index);
    return status;
}

/* A writable C-contiguous buffer of float64 ('d') or int64 ('l'/'q') items: 1-D when row == 0,
 * else 2-D with `row` columns (any number of columns when row < 0). */
static int get_buffer(PyObject *obj, Py_buffer *b, char kind, Py_ssize_t row, const char *name) {
    if (PyObject_GetBuffer(obj, b, PyBUF_WRITABLE | PyBUF_FORMAT | PyBUF_C_CONTIGUOUS) < 0) {
        b->obj = NULL;
        return 0;
    }
    const char *f = b->format ? b->format : "B";
    if (*f == '<' || *f == '=' || *f == '@') f++;
    int type_ok = kind == 'd' ? strcmp(f, "d") == 0 : (strcmp(f, "l") == 0 || strcmp(f, "q") == 0);
    int shape_ok = row == 0 ? b->ndim == 1 : (b->ndim == 2 && (row < 0 || b->shape[1] == row));
    if (!type_ok || b->itemsize != 8 || !shape_ok) {
        PyErr_Format(PyExc_ValueError, "%s: expected a writable C-contiguous %s array%s", name,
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

static PyObject *step(PyObject *self, PyObject *args) {
    PyObject *vo, *fo, *no, *uo, *oo;
    Py_buffer vb = {0}, fb = {0}, nb = {0}, ub = {0}, ob = {0};
    Py_ssize_t n_slots, index, seed;
    double eps;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOnnnd", &vo, &fo, &no, &uo, &oo, &n_slots, &index, &seed,
                          &eps))
        return NULL;
    PyObject *result = NULL;
    Step s = {0};
    if (!get_buffer(uo, &ub, 'd', -1, "normals")) goto done;
    Py_ssize_t capacity = ub.shape[0], p = ub.shape[1];
    if (!get_buffer(vo, &vb, 'd', p, "vertices") || !get_buffer(fo, &fb, 'l', p, "facets") ||
        !get_buffer(no, &nb, 'l', p, "neighbors") || !get_buffer(oo, &ob, 'd', 0, "offsets"))
        goto done;
    if (p < 2 || p > MAX_DIMENSION || fb.shape[0] != capacity || nb.shape[0] != capacity ||
        ob.shape[0] != capacity || n_slots < 0 || n_slots > capacity || index < 0 ||
        index >= vb.shape[0] || seed >= n_slots || seed < -1 || !(eps >= 0.0)) {
        PyErr_SetString(PyExc_ValueError, "inconsistent polytope arrays or arguments");
        goto done;
    }
    s.p = p, s.n_slots = n_slots, s.capacity = capacity;
    s.x = (const double *)vb.buf + index * p;
    s.facets = fb.buf, s.neighbors = nb.buf, s.normals = ub.buf, s.offsets = ob.buf;
    Py_ssize_t n = n_slots > 0 ? n_slots : 1;
    char *block = malloc((sizeof(double) + sizeof(int64_t) + 1) * n);
    if (!block) {
        PyErr_NoMemory();
        goto done;
    }
    s.beyond = (double *)block, s.region = (int64_t *)(s.beyond + n);
    s.state = (char *)(s.region + n);
    Py_ssize_t n_seen = 0, n_new = 0;
    int status = run_step(&s, index, seed, eps, &n_seen, &n_new);
    if (status == NO_MEMORY) {
        PyErr_NoMemory();
        goto done;
    }
    if (status == CORRUPT) {
        PyErr_SetString(PyExc_ValueError, "neighbors: a facet index is outside [0, n_slots)");
        goto done;
    }
    Py_ssize_t nearest = status == OK ? least_offset(&s, n_slots + n_new) : -1;
    result = Py_BuildValue("innn", status, n_seen, n_new, nearest);
done:
    free(s.beyond), free(s.inner); /* (the two scratch blocks) */
    release(&vb), release(&fb), release(&nb), release(&ub), release(&ob);
    return result;
}

static PyObject *py_vertex_limit(PyObject *self, PyObject *arg) {
    (void)self;
    Py_ssize_t p = PyLong_AsSsize_t(arg);
    if (p == -1 && PyErr_Occurred()) return NULL;
    return PyLong_FromLongLong(vertex_limit(p));
}

static PyMethodDef methods[] = {
    {"step", step, METH_VARARGS,
     "step(vertices, facets, neighbors, normals, offsets, n_slots, index, seed, eps)"
     " -> (status, seen, new, nearest)\n\nOne beneath-beyond step in place; see "
     "graspopt.methods.polytope_step.step_numpy for the contract."},
    {"vertex_limit", py_vertex_limit, METH_O,
     "vertex_limit(p) -> int: vertex indices below it fit a sub-ridge key (0: no limit)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_polytope_step", "Compiled beneath-beyond step of the inner polytope.",
    -1, methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__polytope_step(void) {
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    if (PyModule_AddIntConstant(m, "OK", OK) || PyModule_AddIntConstant(m, "NOT_SEEN", NOT_SEEN) ||
        PyModule_AddIntConstant(m, "TORN", TORN) || PyModule_AddIntConstant(m, "FULL", FULL) ||
        PyModule_AddIntConstant(m, "TOO_MANY_VERTICES", TOO_MANY_VERTICES) ||
        PyModule_AddIntConstant(m, "MAX_DIMENSION", MAX_DIMENSION) ||
        PyModule_AddObject(m, "FLAT_RTOL", PyFloat_FromDouble(FLAT_RTOL))) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}

/* graspopt's exact method, compiled.
 *
 * Two entry points, each the C twin of a Python reference it is tested against:
 *
 *   step(...)   one beneath-beyond step of the inner polytope, in place, on arrays owned by Python:
 *               the twin of graspopt.methods.polytope_step.step_numpy (same contract, statuses and
 *               constants, which this module exports);
 *   solve(...)  the whole loop of graspopt.methods.exact for polyhedral wrench sets with closed-form
 *               support (L1, L-infinity and weighted sets over pyramids): the starting simplex, the
 *               support points, the steps, the certified bracket. It takes a batch of grasps of one
 *               shape and releases the GIL while it works, so threads can split a batch.
 *
 * The polytope lives in scaled coordinates y = D w (metric = the diagonal of D). A facet is
 * a.y <= b with unit a; its distance from the origin in the original metric is b / |D a|. New facet
 * planes are computed from their own vertices: (Y - c) a' = 1 with c the interior point. The loop
 * keeps lower = the largest nearest-facet distance seen (a certified inner ball: P only grows) and
 * upper = the least support value h(u) asked, and stops as the Python loop does. Where the Python
 * loop would rebuild the polytope with qhull (a step torn after its retries), solve() reports
 * FALLBACK for that grasp and the Python loop runs it instead.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

/* step statuses (graspopt.methods.polytope_step) */
enum { OK = 0, NOT_SEEN = 1, TORN = 2, FULL = 3, TOO_MANY_VERTICES = 4, NO_MEMORY = -1, CORRUPT = -2 };
/* solve statuses (graspopt.methods.compiled) */
enum {
    S_OPTIMAL = 0, S_NOT_FORCE_CLOSURE = 1, S_DEGENERATE = 2, S_MAX_ITERATIONS = 3,
    S_TIME_LIMIT = 4, S_FALLBACK = 5, S_NO_MEMORY = 6
};
/* force sets solve() handles */
enum { SET_L1 = 0, SET_LINF = 1, SET_WEIGHTED = 2 };

/* The contract's constants, exported to Python (a test asserts they equal the NumPy twin's). */
#define FLAT_RTOL 1e-13
#define MAX_DIMENSION 64
#define ROUNDING (2 * 2.220446049250313e-16)
#define PLANE_RTOL 1e-13
#define SOLVE_RTOL (64 * 2.220446049250313e-16)
#define METRIC_LOW 0x1p-500 /* graspopt.core.tolerances.METRIC_SIZES */
#define METRIC_HIGH 0x1p500
/* The loop's constants (graspopt.methods.exact / .polytope), passed in so that one place sets them. */

static int key_bits(Py_ssize_t p) { return p > 2 ? (int)(64 / (p - 2)) : 64; }

/* Vertex indices 0 .. vertex_limit(p) - 1 fit a key (0: no limit below 2^63). */
static long long vertex_limit(Py_ssize_t p) {
    int bits = key_bits(p);
    return bits < 63 ? (long long)1 << bits : 0;
}

#if defined(__GNUC__) || defined(__clang__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

/* -- the polytope and one step ------------------------------------------------------------------ */

typedef struct {
    Py_ssize_t p, capacity, n_slots, n_vertices, vertex_capacity;
    double *vertices;
    int64_t *facets, *neighbors;
    double *normals, *offsets, *distances, *errors;
    const double *interior, *metric;
    int zero_dead; /* dead rows' normals are zeroed, as the NumPy twin's arrays keep them */
} Poly;

/* An entry of the sub-ridge hash table (8 bytes): the step that wrote it and the sub-ridge it came
 * from (its new facet is index / (p - 1); PAIRED is set once the second one is met). The key is
 * the step's keys[index]: the table stays half the size, and in the first cache level. */
struct TableEntry {
    uint32_t stamp;
    uint32_t index;
};

#define PAIRED 0x80000000u

/* Scratch memory of the steps, kept between them (the whole loop) or made for one (py_step). */
typedef struct {
    Py_ssize_t facet_room, horizon_room;
    double *beyond;
    char *state;
    uint64_t *seen_bits; /* a bit a row: the seen region's, while a step lists it (else all 0) */
    int64_t *region, *touched;
    char *horizon_block;
    struct TableEntry *table; /* the sub-ridge hash table: an entry is in use when its stamp is current */
    size_t table_size;
    int table_bits;
    uint32_t stamp;
} Scratch;

typedef struct {
    const Poly *P;
    const double *x;
    double scale;
    double *beyond;
    char *state; /* UNVISITED, SEEN or VISITED (beyond computed, not seen); reset after use */
    uint64_t *seen_bits;
    int64_t *region, *touched;
    Py_ssize_t n_region, n_touched;
    int64_t *inner, *outer, *slot, *outer_slot, *ridges;
    double *new_normals, *new_offsets, *new_errors;
    int64_t *partner;
    uint64_t *keys; /* the sub-ridges' keys */
    Scratch *scratch;
} Step;

enum { UNVISITED = 0, SEEN = 1, VISITED = 2 };

/* a.b as two interleaved sums, of the even and of the odd terms, added at the end: with SSE2 the
 * two run side by side in one register, without it the same sums in the same order (the NumPy twin
 * sums in its own order: the twins agree to rounding). */
static ALWAYS_INLINE double dot(const Py_ssize_t p, const double *a, const double *b) {
    Py_ssize_t k = 0;
#if defined(__SSE2__)
    __m128d sum = _mm_setzero_pd();
    for (; k + 1 < p; k += 2) sum = _mm_add_pd(sum, _mm_mul_pd(_mm_loadu_pd(a + k), _mm_loadu_pd(b + k)));
    double even = _mm_cvtsd_f64(sum), odd = _mm_cvtsd_f64(_mm_unpackhi_pd(sum, sum));
#else
    double even = 0.0, odd = 0.0;
    for (; k + 1 < p; k += 2) even += a[k] * b[k], odd += a[k + 1] * b[k + 1];
#endif
    if (k < p) even += a[k] * b[k];
    return even + odd;
}

/* a = x b - y c for p-vectors, and |a|^2 (summed as dot sums). */
static ALWAYS_INLINE double combine(const Py_ssize_t p, double *a, double x, const double *b, double y,
                                    const double *c) {
    Py_ssize_t k = 0;
#if defined(__SSE2__)
    __m128d xs = _mm_set1_pd(x), ys = _mm_set1_pd(y), sum = _mm_setzero_pd();
    for (; k + 1 < p; k += 2) {
        __m128d v = _mm_sub_pd(_mm_mul_pd(xs, _mm_loadu_pd(b + k)), _mm_mul_pd(ys, _mm_loadu_pd(c + k)));
        _mm_storeu_pd(a + k, v);
        sum = _mm_add_pd(sum, _mm_mul_pd(v, v));
    }
    double even = _mm_cvtsd_f64(sum), odd = _mm_cvtsd_f64(_mm_unpackhi_pd(sum, sum));
#else
    double even = 0.0, odd = 0.0;
    for (; k + 1 < p; k += 2) {
        a[k] = x * b[k] - y * c[k], a[k + 1] = x * b[k + 1] - y * c[k + 1];
        even += a[k] * a[k], odd += a[k + 1] * a[k + 1];
    }
#endif
    if (k < p) a[k] = x * b[k] - y * c[k], even += a[k] * a[k];
    return even + odd;
}

/* a *= x for a p-vector. */
static ALWAYS_INLINE void scale_in_place(const Py_ssize_t p, double *a, double x) {
    Py_ssize_t k = 0;
#if defined(__SSE2__)
    __m128d xs = _mm_set1_pd(x);
    for (; k + 1 < p; k += 2) _mm_storeu_pd(a + k, _mm_mul_pd(xs, _mm_loadu_pd(a + k)));
#endif
    for (; k < p; k++) a[k] *= x;
}

static ALWAYS_INLINE double beyond_of(const Py_ssize_t p, const Step *s, int64_t f) {
    const Poly *P = s->P;
    return dot(p, P->normals + f * p, s->x) - P->offsets[f];
}

/* Ascending order: insertion sort for the short lists a step makes (a seen region is a few dozen
 * facets), heap sort past that. */
static ALWAYS_INLINE void sort_indices(int64_t *x, Py_ssize_t count) {
    if (count > 32) {
        for (Py_ssize_t start = count / 2 - 1, end = count;;) {
            int64_t v;
            Py_ssize_t i;
            if (start >= 0) {
                i = start--;
            } else {
                if (--end <= 0) break;
                v = x[end], x[end] = x[0], x[0] = v;
                i = 0;
            }
            v = x[i];
            for (Py_ssize_t c = 2 * i + 1; c < end; i = c, c = 2 * i + 1) {
                if (c + 1 < end && x[c + 1] > x[c]) c++;
                if (x[c] <= v) break;
                x[i] = x[c];
            }
            x[i] = v;
        }
        return;
    }
    for (Py_ssize_t i = 1; i < count; i++) {
        int64_t v = x[i];
        Py_ssize_t j = i;
        for (; j > 0 && x[j - 1] > v; j--) x[j] = x[j - 1];
        x[j] = v;
    }
}

static ALWAYS_INLINE int lowest_bit(uint64_t x) { /* (x != 0) */
#if defined(__GNUC__) || defined(__clang__)
    return __builtin_ctzll(x);
#else
    int n = 0;
    for (; !(x & 1); x >>= 1) n++;
    return n;
#endif
}

/* Mark the seen region (state is all UNVISITED on entry; every entry set is listed in touched).
 * From a seed, a breadth-first search through seen facets: only they and their neighbours are
 * measured. A neighbour met before is measured again, to the same value, rather than branched
 * around (whether it was met is a coin toss for the branch predictor: at 12 x 16 L-infinity the
 * search took 6 % less time so); low .. high spans the rows measured. The region is then listed in
 * row order, as the NumPy kernel lists it: from a bitmap of its rows, set as they are found and
 * cleared as it is read (a sort only when the rows measured spread over 4096 times as many). */
static ALWAYS_INLINE Py_ssize_t mark_seen(const Py_ssize_t p, Step *s, Py_ssize_t seed, double eps) {
    const Poly *P = s->P;
    Py_ssize_t count = 0;
    s->n_touched = 0;
    if (seed < 0) {
        for (Py_ssize_t f = 0; f < P->n_slots; f++) {
            s->beyond[f] = beyond_of(p, s, f);
            s->state[f] = s->beyond[f] > eps ? SEEN : VISITED;
            s->touched[s->n_touched++] = f;
            if (s->state[f] == SEEN) s->region[count++] = f;
        }
        return s->n_region = count;
    }
    s->beyond[seed] = beyond_of(p, s, seed);
    s->state[seed] = s->beyond[seed] > eps ? SEEN : VISITED;
    s->touched[s->n_touched++] = seed;
    if (s->state[seed] != SEEN) return s->n_region = 0;
    s->region[count++] = seed;
    s->seen_bits[seed >> 6] |= (uint64_t)1 << (seed & 63);
    int64_t low = seed, high = seed;
    for (Py_ssize_t i = 0; i < count; i++) {
        int64_t f = s->region[i];
        for (Py_ssize_t j = 0; j < p; j++) {
            int64_t g = P->neighbors[f * p + j];
            int fresh = s->state[g] == UNVISITED;
            double beyond = beyond_of(p, s, g);
            int seen = beyond > eps;
            s->beyond[g] = beyond;
            s->state[g] = seen ? SEEN : VISITED;
            s->touched[s->n_touched] = g, s->n_touched += fresh;
            s->region[count] = g, count += fresh & seen;
            s->seen_bits[g >> 6] |= (uint64_t)(fresh & seen) << (g & 63);
            low = g < low ? g : low, high = g > high ? g : high;
        }
    }
    if (high - low < 4096 * count) {
        Py_ssize_t k = 0;
        for (int64_t w = low >> 6; w <= high >> 6; w++) {
            uint64_t bits = s->seen_bits[w];
            s->seen_bits[w] = 0;
            for (; bits; bits &= bits - 1) s->region[k++] = 64 * w + lowest_bit(bits);
        }
    } else {
        for (Py_ssize_t i = 0; i < count; i++) s->seen_bits[s->region[i] >> 6] = 0;
        sort_indices(s->region, count);
    }
    return s->n_region = count;
}

static void reset_state(Step *s) {
    for (Py_ssize_t i = 0; i < s->n_touched; i++) s->state[s->touched[i]] = UNVISITED;
    s->n_touched = 0;
}

static int neighbors_in_range(const Poly *P) {
    for (Py_ssize_t k = 0; k < P->n_slots * P->p; k++)
        if (P->neighbors[k] < 0 || P->neighbors[k] >= P->n_slots) return 0;
    return 1;
}

/* The horizon ridges (seen facet, slot, unseen facet), seen facets in index order, and each
 * ridge's vertices: the seen facet's without the one at the slot (sorted, as the facet's are).
 * Returns their number (the scratch has room for one per slot of the region). */
static ALWAYS_INLINE Py_ssize_t find_horizon(const Py_ssize_t p, Step *s) {
    Py_ssize_t h = 0;
    for (Py_ssize_t i = 0; i < s->n_region; i++) {
        int64_t f = s->region[i];
        for (Py_ssize_t j = 0; j < p; j++) { /* (written in any case, kept if g is unseen: no branch) */
            int64_t g = s->P->neighbors[f * p + j];
            s->inner[h] = f, s->slot[h] = j, s->outer[h] = g;
            h += s->state[g] != SEEN;
        }
    }
    for (Py_ssize_t t = 0; t < h; t++) {
        const int64_t *vertices = s->P->facets + s->inner[t] * p;
        int64_t *ridge = s->ridges + t * (p - 1);
        Py_ssize_t j = s->slot[t];
        for (Py_ssize_t k = 0; k < p - 1; k++) ridge[k] = vertices[k + (k >= j)];
    }
    return h;
}

/* Scratch for h horizon ridges, in one block kept in the scratch (grown when short). */
static ALWAYS_INLINE int alloc_horizon(const Py_ssize_t p, Step *s, Scratch *scratch, Py_ssize_t h) {
    if (h > scratch->horizon_room) {
        Py_ssize_t room = 2 * h;
        size_t bytes = sizeof(int64_t) * 4 * room + sizeof(double) * (p + 2) * room +
                       3 * sizeof(int64_t) * room * (p - 1);
        char *block = realloc(scratch->horizon_block, bytes);
        if (!block) return 0;
        scratch->horizon_block = block, scratch->horizon_room = room;
    }
    Py_ssize_t room = scratch->horizon_room;
    s->inner = (int64_t *)scratch->horizon_block, s->outer = s->inner + room;
    s->slot = s->outer + room, s->outer_slot = s->slot + room;
    s->new_normals = (double *)(s->outer_slot + room), s->new_offsets = s->new_normals + room * p;
    s->new_errors = s->new_offsets + room;
    s->partner = (int64_t *)(s->new_errors + room);
    s->ridges = s->partner + room * (p - 1);
    s->keys = (uint64_t *)(s->ridges + room * (p - 1));
    return 1;
}

/* Ridge vertices of horizon h: facet inner[h] without its vertex at slot[h]. */
static ALWAYS_INLINE const int64_t *ridge_of(const Py_ssize_t p, const Step *s, Py_ssize_t h) { return s->ridges + h * (p - 1); }

/* The plane a.y = b through the p points Y (rows), oriented away from c: (Y - c) a' = 1 solved by
 * Gaussian elimination with partial pivoting; a = a'/|a'|, b = (1 + a'.c)/|a'|. Returns 0 when the
 * points are (nearly) affinely dependent or the plane passes (nearly) through c: |a'| max|Y - c|
 * FLAT_RTOL > 1, as graspopt.methods.polytope_step.vertex_planes decides. */
static int plane_through(Py_ssize_t p, const double *const *Y, const double *c, double *a, double *b) {
    double M[MAX_DIMENSION * (MAX_DIMENSION + 1)];
    double peak = 0.0;
    Py_ssize_t w = p + 1;
    for (Py_ssize_t i = 0; i < p; i++) {
        for (Py_ssize_t k = 0; k < p; k++) {
            double v = Y[i][k] - c[k];
            M[i * w + k] = v;
            if (fabs(v) > peak) peak = fabs(v);
        }
        M[i * w + p] = 1.0;
    }
    for (Py_ssize_t col = 0; col < p; col++) {
        Py_ssize_t best = col;
        for (Py_ssize_t r = col + 1; r < p; r++)
            if (fabs(M[r * w + col]) > fabs(M[best * w + col])) best = r;
        if (M[best * w + col] == 0.0) return 0;
        if (best != col)
            for (Py_ssize_t k = col; k < w; k++) {
                double t = M[col * w + k];
                M[col * w + k] = M[best * w + k], M[best * w + k] = t;
            }
        for (Py_ssize_t r = col + 1; r < p; r++) {
            double factor = M[r * w + col] / M[col * w + col];
            if (factor == 0.0) continue;
            for (Py_ssize_t k = col; k < w; k++) M[r * w + k] -= factor * M[col * w + k];
        }
    }
    double length = 0.0, along = 0.0;
    for (Py_ssize_t i = p - 1; i >= 0; i--) {
        double v = M[i * w + p];
        for (Py_ssize_t k = i + 1; k < p; k++) v -= M[i * w + k] * a[k];
        a[i] = v / M[i * w + i];
    }
    for (Py_ssize_t k = 0; k < p; k++) length += a[k] * a[k], along += a[k] * c[k];
    length = sqrt(length);
    if (!(length * peak * FLAT_RTOL <= 1.0)) return 0;
    for (Py_ssize_t k = 0; k < p; k++) a[k] /= length;
    *b = (1.0 + along) / length;
    return 1;
}

static ALWAYS_INLINE double metric_distance(const Py_ssize_t p, const Poly *P, const double *a, double b) {
    double scaled[MAX_DIMENSION];
    for (Py_ssize_t k = 0; k < p; k++) scaled[k] = a[k] * P->metric[k];
    return b / sqrt(dot(p, scaled, scaled));
}

/* The new facets' planes: the pencil plane d_S (a_O, b_O) - d_O (a_S, b_S) while the error bound
 * it inherits stays within PLANE_RTOL scale, else the plane through the facet's own vertices (as
 * graspopt.methods.polytope_step._new_planes does); then convexity at the old ridges. */
static ALWAYS_INLINE int new_planes(const Py_ssize_t p, Step *s, Py_ssize_t h_count, double eps) {
    const Poly *P = s->P;
    const double *Y[MAX_DIMENSION];
    for (Py_ssize_t h = 0; h < h_count; h++) {
        int64_t S = s->inner[h], O = s->outer[h];
        Py_ssize_t t = p; /* (the first slot of O back to S, without a branch on where it is) */
        for (Py_ssize_t k = p - 1; k >= 0; k--) t = P->neighbors[O * p + k] == S ? k : t;
        if (t == p) return TORN;
        s->outer_slot[h] = t;
    }
    for (Py_ssize_t h = 0; h < h_count; h++) {
        int64_t S = s->inner[h], O = s->outer[h];
        double dS = s->beyond[S], dO = s->beyond[O];
        double *a = s->new_normals + h * p;
        double length = sqrt(combine(p, a, dS, P->normals + O * p, dO, P->normals + S * p));
        double error = fabs(dS) * P->errors[O] + fabs(dO) * P->errors[S] +
                       ROUNDING * (fabs(dS) + fabs(dO)) * s->scale;
        error /= length > 0 ? length : 1.0;
        if (length > 0 && error <= PLANE_RTOL * s->scale) {
            double inverse = 1.0 / length;
            scale_in_place(p, a, inverse);
            s->new_offsets[h] = (dS * P->offsets[O] - dO * P->offsets[S]) * inverse;
            s->new_errors[h] = error;
            continue;
        }
        const int64_t *ridge = ridge_of(p, s, h);
        for (Py_ssize_t k = 0; k < p - 1; k++) Y[k] = P->vertices + ridge[k] * p;
        Y[p - 1] = s->x;
        if (!plane_through(p, Y, P->interior, a, &s->new_offsets[h])) return TORN;
        s->new_errors[h] = SOLVE_RTOL * s->scale;
    }
    for (Py_ssize_t h = 0; h < h_count; h++) { /* convex at the ridge: O's far vertex inside */
        int64_t O = s->outer[h];
        const double *far = P->vertices + P->facets[O * p + s->outer_slot[h]] * p;
        if (dot(p, s->new_normals + h * p, far) - s->new_offsets[h] > eps) return TORN;
    }
    return OK;
}

/* Room in the scratch's hash table for n_subs keys (a power of two at least twice that). */
static int table_room(Scratch *scratch, Py_ssize_t n_subs) {
    size_t size = scratch->table_size ? scratch->table_size : 64;
    while (size < 2 * (size_t)n_subs) size *= 2;
    if (size == scratch->table_size) return 1;
    free(scratch->table);
    scratch->table = calloc(size, sizeof(struct TableEntry));
    scratch->table_size = size, scratch->stamp = 0;
    for (scratch->table_bits = 0; ((size_t)1 << scratch->table_bits) < size; scratch->table_bits++) {}
    return scratch->table != NULL;
}

/* Pair the new facets across their sub-ridges, each of which must occur exactly twice: a hash
 * table of the keys (vertex indices packed into 64 bits; Fibonacci hashing), linear probing. The
 * sub-ridge i = h (p - 1) + k of new facet h is its ridge without ridge vertex k; `partner[i]`
 * becomes the new facet across it. As each pair is found, the ridge they share must be convex:
 * the vertex each one has and the other has not (the ridge vertex it dropped for the sub-ridge)
 * lies inside the other's plane (graspopt.methods.polytope_step.step_numpy's `bend`). */
static ALWAYS_INLINE int pair_subridges(const Py_ssize_t p, Step *s, Py_ssize_t h_count, Py_ssize_t n_vertices,
                                        double eps) {
    const Poly *P = s->P;
    Py_ssize_t m = p - 1, n_subs = h_count * m, matched = 0;
    int bits = key_bits(p);
    long long limit = vertex_limit(p);
    if (limit > 0 && n_vertices > limit) return TOO_MANY_VERTICES;
    if (n_subs % 2) return TORN;
    if (n_subs > INT32_MAX) return NO_MEMORY;
    Scratch *scratch = s->scratch;
    if (!table_room(scratch, n_subs)) return NO_MEMORY;
    size_t mask = scratch->table_size - 1;
    int shift = 64 - scratch->table_bits;
    if (++scratch->stamp == 0) { /* (wrapped: no entry may look current) */
        memset(scratch->table, 0, scratch->table_size * sizeof(struct TableEntry));
        scratch->stamp = 1;
    }
    uint32_t stamp = scratch->stamp;
    struct TableEntry *table = scratch->table;
    for (Py_ssize_t h = 0; h < h_count; h++) {
        const int64_t *ridge = ridge_of(p, s, h);
        /* sub-ridge k lists the ridge's vertices but vertex k, packed first to last: vertex i < k
         * is shifted by bits (m - 2 - i), vertex i > k by bits (m - 1 - i) */
        uint64_t *keys = s->keys + h * m, low = 0;
        for (Py_ssize_t k = m - 1; k >= 0; k--) {
            keys[k] = low;
            if (k > 0) low |= (uint64_t)ridge[k] << (bits * (m - 1 - k));
        }
        uint64_t high = 0;
        for (Py_ssize_t k = 0; k < m; k++) {
            keys[k] |= high;
            if (k < m - 1) high |= (uint64_t)ridge[k] << (bits * (m - 2 - k));
        }
        for (Py_ssize_t k = 0; k < m; k++) {
            uint64_t key = keys[k];
            Py_ssize_t i = h * m + k;
            size_t slot = (size_t)((key * 0x9e3779b97f4a7c15ULL) >> shift);
            struct TableEntry *e = table + slot;
            while (e->stamp == stamp && s->keys[e->index & ~PAIRED] != key) slot = (slot + 1) & mask, e = table + slot;
            if (e->stamp != stamp) {
                e->stamp = stamp, e->index = (uint32_t)i;
                continue;
            }
            if (e->index & PAIRED) return TORN; /* a third facet on one sub-ridge */
            Py_ssize_t j = e->index, g = j / m;
            e->index |= PAIRED, matched++;
            s->partner[i] = g, s->partner[j] = h;
            if (dot(p, s->new_normals + h * p, P->vertices + s->ridges[j] * p) - s->new_offsets[h] > eps ||
                dot(p, s->new_normals + g * p, P->vertices + ridge[k] * p) - s->new_offsets[g] > eps)
                return TORN;
        }
    }
    if (2 * matched != n_subs) return TORN; /* a sub-ridge on one new facet only */
    return OK;
}

static ALWAYS_INLINE void commit(const Py_ssize_t p, Step *s, Py_ssize_t h_count, Py_ssize_t index) {
    Poly *P = (Poly *)s->P;
    Py_ssize_t m = p - 1, first = P->n_slots;
    for (Py_ssize_t h = 0; h < h_count; h++) {
        Py_ssize_t row = first + h;
        const int64_t *ridge = ridge_of(p, s, h);
        for (Py_ssize_t k = 0; k < m; k++) P->facets[row * p + k] = ridge[k];
        P->facets[row * p + m] = index;
        for (Py_ssize_t k = 0; k < p; k++) P->normals[row * p + k] = s->new_normals[h * p + k];
        P->offsets[row] = s->new_offsets[h];
        P->errors[row] = s->new_errors[h];
        P->distances[row] = metric_distance(p, P, s->new_normals + h * p, s->new_offsets[h]);
        P->neighbors[row * p + m] = s->outer[h];
        P->neighbors[s->outer[h] * p + s->outer_slot[h]] = row;
    }
    for (Py_ssize_t h = 0, a = 0; h < h_count; h++)
        for (Py_ssize_t k = 0; k < m; k++, a++) /* (the sub-ridge without ridge vertex k) */
            P->neighbors[(first + h) * p + k] = first + s->partner[a];
    for (Py_ssize_t i = 0; i < s->n_region; i++) {
        int64_t f = s->region[i];
        P->offsets[f] = INFINITY;
        P->distances[f] = INFINITY;
        if (P->zero_dead) /* (the whole loop tells dead rows by their offset alone) */
            for (Py_ssize_t k = 0; k < p; k++) P->normals[f * p + k] = 0.0;
    }
}

static Py_ssize_t least_distance(const Poly *P, Py_ssize_t rows) {
    Py_ssize_t best = 0;
    for (Py_ssize_t f = 1; f < rows; f++)
        if (P->distances[f] < P->distances[best]) best = f;
    return best;
}

static void scratch_free(Scratch *scratch) {
    free(scratch->beyond), free(scratch->state), free(scratch->region), free(scratch->touched);
    free(scratch->seen_bits);
    free(scratch->horizon_block), free(scratch->table);
    memset(scratch, 0, sizeof(*scratch));
}

/* Room for `rows` facet rows in the per-facet scratch (state stays all UNVISITED, the seen bits 0). */
static int scratch_room(Scratch *scratch, Py_ssize_t rows) {
    if (rows <= scratch->facet_room) return 1;
    Py_ssize_t room = 2 * rows, old = scratch->facet_room;
    double *beyond = realloc(scratch->beyond, sizeof(double) * room);
    if (beyond) scratch->beyond = beyond;
    char *state = realloc(scratch->state, (size_t)room);
    if (state) scratch->state = state;
    int64_t *region = realloc(scratch->region, sizeof(int64_t) * room);
    if (region) scratch->region = region;
    int64_t *touched = realloc(scratch->touched, sizeof(int64_t) * room);
    if (touched) scratch->touched = touched;
    size_t words = (size_t)(room + 63) / 64, old_words = (size_t)(old + 63) / 64;
    uint64_t *seen_bits = realloc(scratch->seen_bits, sizeof(uint64_t) * words);
    if (seen_bits) scratch->seen_bits = seen_bits;
    if (!beyond || !state || !region || !touched || !seen_bits) return 0;
    memset(scratch->state + old, UNVISITED, (size_t)(room - old));
    memset(scratch->seen_bits + old_words, 0, sizeof(uint64_t) * (words - old_words));
    scratch->facet_room = room;
    return 1;
}

/* One step (no nearest facet: the caller finds it); on OK the caller adds n_new to n_slots. */
static ALWAYS_INLINE int poly_step_impl(const Py_ssize_t p, Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                     double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new) {
    Step s = {0};
    s.P = P;
    s.x = P->vertices + index * p;
    s.scale = scale;
    s.scratch = scratch;
    *n_seen = *n_new = 0;
    if (!scratch_room(scratch, P->n_slots + 1)) return NO_MEMORY; /* (+1: mark_seen writes one past) */
    s.beyond = scratch->beyond, s.state = scratch->state;
    s.region = scratch->region, s.touched = scratch->touched, s.seen_bits = scratch->seen_bits;
    int status = OK;
    *n_seen = mark_seen(p, &s, seed, eps);
    if (*n_seen == 0) status = NOT_SEEN;
    Py_ssize_t h_count = 0;
    if (status == OK) {
        if (!alloc_horizon(p, &s, scratch, s.n_region * p)) status = NO_MEMORY;
        else h_count = *n_new = find_horizon(p, &s);
        if (status == OK && h_count < p) status = TORN;
        else if (status == OK && P->n_slots + h_count > P->capacity) status = FULL;
    }
    if (status == OK) {
        status = new_planes(p, &s, h_count, eps);
        if (status == OK) status = pair_subridges(p, &s, h_count, index + 1, eps);
        if (status == OK) commit(p, &s, h_count, index);
    }
    reset_state(&s);
    return status;
}

/* The step, compiled once for each common wrench-space dimension (planar 3, spatial 6) so that its
 * loops have a constant trip count the compiler unrolls, and once for any other p. */
static int poly_step_3(Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                       double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new) {
    return poly_step_impl(3, P, scratch, index, seed, eps, scale, n_seen, n_new);
}

static int poly_step_6(Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                       double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new) {
    return poly_step_impl(6, P, scratch, index, seed, eps, scale, n_seen, n_new);
}

static int poly_step_any(Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                         double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new) {
    return poly_step_impl(P->p, P, scratch, index, seed, eps, scale, n_seen, n_new);
}

static int poly_step(Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                     double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new) {
    if (P->p == 6) return poly_step_6(P, scratch, index, seed, eps, scale, n_seen, n_new);
    if (P->p == 3) return poly_step_3(P, scratch, index, seed, eps, scale, n_seen, n_new);
    return poly_step_any(P, scratch, index, seed, eps, scale, n_seen, n_new);
}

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

/* contact models (graspopt.core.contacts.CONTACT_MODELS) */
enum { CONTACT_FRICTIONLESS = 0, CONTACT_HARD = 1, CONTACT_SOFT = 2 };

/* The default spatial tangents of a unit normal n (graspopt.core.contacts.tangent_basis): t1 the
 * coordinate axis least aligned with n (the first on ties) made orthogonal to n and normalised,
 * t2 = n x t1. */
static void default_tangents(const double *n, double *t1, double *t2) {
    int k = 0;
    for (int j = 1; j < 3; j++)
        if (fabs(n[j]) < fabs(n[k])) k = j;
    double along = n[k], length = 0.0;
    for (int j = 0; j < 3; j++) {
        t1[j] = (j == k ? 1.0 : 0.0) - along * n[j];
        length += t1[j] * t1[j];
    }
    length = sqrt(length);
    for (int j = 0; j < 3; j++) t1[j] /= length;
    for (int j = 0; j < 3; j++) t2[j] = n[(j + 1) % 3] * t1[(j + 2) % 3] - n[(j + 2) % 3] * t1[(j + 1) % 3];
}

/* One contact's m primitive wrenches (graspopt.core.wrench.GraspStack.wrenches): the columns of
 * its wrench basis B -- each local force direction with its torque sqrt(lam) r x f, and for a soft
 * finger the twist (0, sqrt(lam) n) -- combined with the generators e_j = (1, mu cos, mu sin
 * [, +-gamma]) (planar: (1, +-mu)), summed in the order of the basis columns. */
static void contact_wrenches(Py_ssize_t d, int contact, Py_ssize_t edges, const double *r,
                             const double *n, const double *tangents, double mu, double gamma,
                             double root_lam, const double *cos_sin, double *out) {
    Py_ssize_t p = d == 2 ? 3 : 6, k_count = contact == CONTACT_FRICTIONLESS ? 1 : d;
    double B[4][6] = {{0}}, t[2][3];
    if (d == 2) {
        t[0][0] = -n[1], t[0][1] = n[0];
    } else if (tangents) {
        memcpy(t[0], tangents, sizeof(double) * 3), memcpy(t[1], tangents + 3, sizeof(double) * 3);
    } else {
        default_tangents(n, t[0], t[1]);
    }
    for (Py_ssize_t k = 0; k < k_count; k++) {
        const double *f = k == 0 ? n : t[k - 1];
        for (Py_ssize_t j = 0; j < d; j++) B[k][j] = f[j];
        if (d == 2) {
            B[k][2] = root_lam * (r[0] * f[1] - r[1] * f[0]);
        } else {
            B[k][3] = root_lam * (r[1] * f[2] - r[2] * f[1]);
            B[k][4] = root_lam * (r[2] * f[0] - r[0] * f[2]);
            B[k][5] = root_lam * (r[0] * f[1] - r[1] * f[0]);
        }
    }
    if (contact == CONTACT_SOFT) {
        for (Py_ssize_t j = 0; j < 3; j++) B[3][3 + j] = root_lam * n[j];
        k_count = 4;
    }
    Py_ssize_t m = contact == CONTACT_FRICTIONLESS ? 1 : d == 2 ? 2 : contact == CONTACT_SOFT ? 2 * edges : edges;
    for (Py_ssize_t j = 0; j < m; j++) {
        double e[4] = {1.0, 0.0, 0.0, 0.0};
        if (d == 2 && contact != CONTACT_FRICTIONLESS) {
            e[1] = j == 0 ? mu : mu * -1.0;
        } else if (contact != CONTACT_FRICTIONLESS) {
            Py_ssize_t a = j % edges;
            e[1] = mu * cos_sin[2 * a], e[2] = mu * cos_sin[2 * a + 1];
            e[3] = j < edges ? gamma : gamma * -1.0;
        }
        double *w = out + j * p;
        for (Py_ssize_t q = 0; q < p; q++) {
            double v = 0.0;
            for (Py_ssize_t k = 0; k < k_count; k++) v += B[k][q] * e[k];
            w[q] = v;
        }
    }
}

/* The scaling metric of one grasp's wrenches (rows, p): 1 / the largest force-part and
 * torque-part norms kept within [METRIC_LOW, METRIC_HIGH], 1 for a part that is zero
 * (graspopt.core.tolerances.scaling_metric and METRIC_SIZES).
 * Each part's largest |entry| is divided out before the squares, which then neither overflow nor
 * underflow (wrenches of 1e200 or 1e-200 have their true size). */
static void wrench_metric(const double *W, Py_ssize_t rows, Py_ssize_t p, double *metric) {
    Py_ssize_t split = p == 3 ? 2 : p / 2;
    for (int part = 0; part < 2; part++) {
        Py_ssize_t from = part ? split : 0, to = part ? p : split;
        double top = 0.0, most = 0.0;
        for (Py_ssize_t i = 0; i < rows; i++)
            for (Py_ssize_t k = from; k < to; k++) top = fmax(top, fabs(W[i * p + k]));
        if (top > 0 && isfinite(top))
            for (Py_ssize_t i = 0; i < rows; i++) {
                double v = 0.0;
                for (Py_ssize_t k = from; k < to; k++) v += (W[i * p + k] / top) * (W[i * p + k] / top);
                if (v > most) most = v;
            }
        double size = top > 0 && isfinite(top) ? top * sqrt(most) : top;
        size = size < METRIC_LOW ? METRIC_LOW : size > METRIC_HIGH ? METRIC_HIGH : size;
        for (Py_ssize_t k = from; k < to; k++) metric[k] = top > 0 ? 1.0 / size : 1.0;
    }
}

static PyObject *py_wrenches(PyObject *self, PyObject *args) {
    PyObject *ao, *no, *to, *mo, *go, *lo, *co, *wo, *so;
    Py_ssize_t n, edges;
    int contact;
    (void)self;
    if (!PyArg_ParseTuple(args, "OOOOOOOninOO", &ao, &no, &to, &mo, &go, &lo, &co, &n, &contact,
                          &edges, &wo, &so))
        return NULL;
    Py_buffer ab = {0}, nb = {0}, tb = {0}, mb = {0}, gb = {0}, lb = {0}, cb = {0}, wb = {0}, sb = {0};
    PyObject *result = NULL;
    if (!get_buffer(ao, &ab, 'd', -1, 0, "arms")) goto done;
    Py_ssize_t N = ab.shape[0], d = ab.shape[1], p = d == 2 ? 3 : 6;
    if (!get_buffer(no, &nb, 'd', d, 0, "normals") || !get_buffer(mo, &mb, 'd', 0, 0, "mu") ||
        !get_buffer(lo, &lb, 'd', 0, 0, "lam") || !get_buffer(co, &cb, 'd', 2, 0, "cos_sin") ||
        !get_buffer(wo, &wb, 'd', p, 1, "wrenches") || !get_buffer(so, &sb, 'd', p, 1, "metric") ||
        (to != Py_None && !get_buffer(to, &tb, 'd', d, 0, "tangents")) ||
        (go != Py_None && !get_buffer(go, &gb, 'd', 0, 0, "torsion")))
        goto done;
    Py_ssize_t G = n > 0 ? N / n : 0;
    Py_ssize_t m = contact == CONTACT_FRICTIONLESS ? 1 : d == 2 ? 2 : contact == CONTACT_SOFT ? 2 * edges : edges;
    if ((d != 2 && d != 3) || n < 1 || G * n != N || edges < 1 || contact < CONTACT_FRICTIONLESS ||
        contact > CONTACT_SOFT || (contact == CONTACT_SOFT && (d != 3 || !gb.obj)) ||
        nb.shape[0] != N || mb.shape[0] != N || lb.shape[0] != G || (gb.obj && gb.shape[0] != N) ||
        (tb.obj && (d != 3 || tb.shape[0] != 2 * N)) || (d == 3 && contact != CONTACT_FRICTIONLESS && cb.shape[0] < edges) ||
        wb.shape[0] != N * m || sb.shape[0] != G) {
        PyErr_SetString(PyExc_ValueError, "wrenches: inconsistent arrays or settings");
        goto done;
    }
    const double *A = ab.buf, *Nr = nb.buf, *T = tb.obj ? tb.buf : NULL, *Mu = mb.buf;
    const double *Ga = gb.obj ? gb.buf : NULL, *L = lb.buf, *CS = cb.buf;
    double *W = wb.buf, *S = sb.buf;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t g = 0; g < G; g++) {
        double root_lam = sqrt(L[g]);
        for (Py_ssize_t i = g * n; i < (g + 1) * n; i++)
            contact_wrenches(d, contact, edges, A + i * d, Nr + i * d, T ? T + i * 2 * d : NULL, Mu[i],
                             Ga ? Ga[i] : 0.0, root_lam, CS, W + i * m * p);
        wrench_metric(W + g * n * m * p, n * m, p, S + g * p);
    }
    Py_END_ALLOW_THREADS
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release(&ab), release(&nb), release(&tb), release(&mb), release(&gb), release(&lb);
    release(&cb), release(&wb), release(&sb);
    return result;
}

/* -- the whole loop for polyhedral closed-form support ---------------------------------------------- */

typedef struct { /* one grasp's wrench set */
    Py_ssize_t n, m, p;
    const double *W;      /* (n m, p) generator wrenches, contact-major */
    int kind;             /* SET_L1, SET_LINF, SET_WEIGHTED */
    const double *limits; /* (n,) for SET_WEIGHTED */
    double *columns;      /* (n, p, m) the same wrenches, each contact's by component */
} WrenchSet;

/* Each contact's wrenches by component (columns[(i p + k) m + j] = W[(i m + j) p + k]), so that
 * the support point's products u.w run over the generators side by side (each sum in the same
 * order as one row's: bit for bit the same scores). */
static void wrench_columns(WrenchSet *S) {
    Py_ssize_t n = S->n, m = S->m, p = S->p;
    for (Py_ssize_t i = 0; i < n; i++)
        for (Py_ssize_t j = 0; j < m; j++)
            for (Py_ssize_t k = 0; k < p; k++) S->columns[(i * p + k) * m + j] = S->W[(i * m + j) * p + k];
}

typedef struct { /* the loop's settings (graspopt.methods.exact and .polytope) */
    double tol, time_limit, rank_rtol, visible_rtol, noise_rtol, retry_factor;
    Py_ssize_t max_iterations, retries, initial_rows;
} Settings;

typedef struct { /* what the loop ends with */
    int status;
    double lower, upper, seconds;
    double scaled_lower, scaled_upper; /* the scaled set's inradius bounds (force closure) */
    double *direction; /* (p,) */
    Py_ssize_t iterations, vertices, facets;
} Outcome;

/* The best generator of contact i along u (the first of the largest u.w) and its score; the
 * scores are summed over the components in order, as one row's dot product would be, four
 * generators side by side. */
static ALWAYS_INLINE Py_ssize_t best_generator(const Py_ssize_t p, const WrenchSet *S, Py_ssize_t i,
                                               const double *u, double *score) {
    Py_ssize_t m = S->m, best = 0, j = 0;
    const double *column = S->columns + i * p * m;
    double top = -INFINITY;
    for (; j + 4 <= m; j += 4) {
        double v0 = 0.0, v1 = 0.0, v2 = 0.0, v3 = 0.0;
        for (Py_ssize_t k = 0; k < p; k++) {
            const double *c = column + k * m + j;
            double uk = u[k];
            v0 += c[0] * uk, v1 += c[1] * uk, v2 += c[2] * uk, v3 += c[3] * uk;
        }
        if (v0 > top) top = v0, best = j;
        if (v1 > top) top = v1, best = j + 1;
        if (v2 > top) top = v2, best = j + 2;
        if (v3 > top) top = v3, best = j + 3;
    }
    for (; j < m; j++) {
        double v = 0.0;
        for (Py_ssize_t k = 0; k < p; k++) v += column[k * m + j] * u[k];
        if (v > top) top = v, best = j;
    }
    *score = top;
    return best;
}

/* A support point w*(u) of the set in `point`, and h(u) = u.w*; or, with `one_contact`, the
 * support point of the one-contact subset W1 = conv(0, b_i w_ij) instead, b_i the weighted set's
 * limits or 1: b_k w_kj for the largest b_i (w_ij.u), the first on ties, or 0 when none is
 * positive (for L1 that is w*(u) itself; graspopt.core.support_function.SupportOracle.
 * one_contact_subset). */
static ALWAYS_INLINE double support_point_impl(const Py_ssize_t p, const WrenchSet *S,
                                               const double *u, double *point, int one_contact) {
    Py_ssize_t m = S->m, best_row = 0;
    double best_value = -INFINITY, best_weight = 1.0;
    int single = one_contact || S->kind == SET_L1;
    memset(point, 0, sizeof(double) * p);
    for (Py_ssize_t i = 0; i < S->n; i++) {
        double top;
        Py_ssize_t j = best_generator(p, S, i, u, &top);
        double limit = S->kind == SET_WEIGHTED ? S->limits[i] : 1.0;
        double value = S->kind == SET_WEIGHTED ? limit * top : top;
        if (value > best_value) best_value = value, best_row = i * m + j, best_weight = limit;
        if (!single && top > 0 && limit != 0.0)
            for (Py_ssize_t k = 0; k < p; k++) point[k] += limit * S->W[(i * m + j) * p + k];
    }
    if (single && best_value > 0)
        for (Py_ssize_t k = 0; k < p; k++) point[k] = best_weight * S->W[best_row * p + k];
    double h = 0.0;
    for (Py_ssize_t k = 0; k < p; k++) h += u[k] * point[k];
    return h;
}

static double support_point_3(const WrenchSet *S, const double *u, double *point, int one_contact) {
    return support_point_impl(3, S, u, point, one_contact);
}

static double support_point_6(const WrenchSet *S, const double *u, double *point, int one_contact) {
    return support_point_impl(6, S, u, point, one_contact);
}

static double support_point(const WrenchSet *S, const double *u, double *point, int one_contact) {
    if (S->p == 6) return support_point_6(S, u, point, one_contact);
    if (S->p == 3) return support_point_3(S, u, point, one_contact);
    return support_point_impl(S->p, S, u, point, one_contact);
}

/* Greedy pivoted Gram-Schmidt over the rows of C (count, p): the indices picked, farthest first
 * from the span of those before (ties: the first); stops below tol. Returns the rank; Q gets the
 * orthonormal rows, each orthogonalised twice against those before. Same as
 * graspopt.methods.exact.greedy_span. */
static Py_ssize_t greedy_span(const double *C, Py_ssize_t count, Py_ssize_t p, double tol,
                              Py_ssize_t *picked, double *Q, double *R) {
    memcpy(R, C, sizeof(double) * count * p);
    Py_ssize_t rank = 0;
    for (; rank < p; rank++) {
        Py_ssize_t best = -1;
        double top = -1.0;
        for (Py_ssize_t i = 0; i < count; i++) {
            double v = 0.0;
            for (Py_ssize_t k = 0; k < p; k++) v += R[i * p + k] * R[i * p + k];
            v = sqrt(v);
            if (v > top) top = v, best = i;
        }
        if (!(top > tol)) break;
        picked[rank] = best;
        double *q = Q + rank * p, length = 0.0;
        for (Py_ssize_t k = 0; k < p; k++) q[k] = R[best * p + k] / top;
        for (Py_ssize_t r = 0; r < rank; r++) { /* (the second pass: twice is enough) */
            double d = 0.0;
            for (Py_ssize_t k = 0; k < p; k++) d += Q[r * p + k] * q[k];
            for (Py_ssize_t k = 0; k < p; k++) q[k] -= d * Q[r * p + k];
        }
        for (Py_ssize_t k = 0; k < p; k++) length += q[k] * q[k];
        length = sqrt(length);
        for (Py_ssize_t k = 0; k < p; k++) q[k] /= length;
        for (Py_ssize_t i = 0; i < count; i++) {
            double d = 0.0;
            for (Py_ssize_t k = 0; k < p; k++) d += R[i * p + k] * q[k];
            for (Py_ssize_t k = 0; k < p; k++) R[i * p + k] -= d * q[k];
        }
    }
    return rank;
}

/* A unit vector orthogonal to the rows of Q (rank of them): the coordinate axis with the largest
 * residual, made orthogonal. Same as graspopt.methods.exact.normal_to_span. */
static void normal_to_span(const double *Q, Py_ssize_t rank, Py_ssize_t p, double *normal) {
    double best[MAX_DIMENSION], top = -1.0;
    for (Py_ssize_t j = 0; j < p; j++) {
        double e[MAX_DIMENSION] = {0};
        e[j] = 1.0;
        for (int pass = 0; pass < 2; pass++) /* (twice, as in greedy_span) */
            for (Py_ssize_t r = 0; r < rank; r++) {
                double d = 0.0;
                for (Py_ssize_t k = 0; k < p; k++) d += e[k] * Q[r * p + k];
                for (Py_ssize_t k = 0; k < p; k++) e[k] -= d * Q[r * p + k];
            }
        double v = 0.0;
        for (Py_ssize_t k = 0; k < p; k++) v += e[k] * e[k];
        if (v > top) top = v, memcpy(best, e, sizeof(double) * p);
    }
    top = sqrt(top);
    for (Py_ssize_t k = 0; k < p; k++) normal[k] = best[k] / top;
}

static double max_abs(const double *x, Py_ssize_t count) {
    double m = 0.0;
    for (Py_ssize_t k = 0; k < count; k++)
        if (fabs(x[k]) > m) m = fabs(x[k]);
    return m;
}

/* The starting simplex (p + 1 rows, 0 first) in scaled coordinates, of support points of the
 * one-contact subset W1 (which has W's span); 0 if W is degenerate (then `normal` is the
 * certificate, in the original coordinates). */
static int starting_simplex(const WrenchSet *S, const double *metric, const Settings *cfg,
                            double *simplex, double *normal) {
    Py_ssize_t p = S->p, count = 2 * p, cap = 4 * p + 2;
    double C[(4 * MAX_DIMENSION + 2) * MAX_DIMENSION], Q[MAX_DIMENSION * MAX_DIMENSION];
    double R[(4 * MAX_DIMENSION + 2) * MAX_DIMENSION], u[MAX_DIMENSION], point[MAX_DIMENSION];
    Py_ssize_t picked[MAX_DIMENSION];
    for (Py_ssize_t d = 0; d < count; d++) {
        memset(u, 0, sizeof(double) * p);
        u[d % p] = d < p ? 1.0 : -1.0;
        support_point(S, u, point, 1);
        for (Py_ssize_t k = 0; k < p; k++) C[d * p + k] = point[k] * metric[k];
    }
    for (Py_ssize_t round = 0; round <= p; round++) {
        double tol = cfg->rank_rtol * fmax(max_abs(C, count * p), 1e-300);
        Py_ssize_t rank = greedy_span(C, count, p, tol, picked, Q, R);
        if (rank == p) {
            memset(simplex, 0, sizeof(double) * p);
            for (Py_ssize_t r = 0; r < p; r++)
                memcpy(simplex + (r + 1) * p, C + picked[r] * p, sizeof(double) * p);
            return 1;
        }
        double normal_y[MAX_DIMENSION], length = 0.0;
        normal_to_span(Q, rank, p, normal_y);
        for (Py_ssize_t k = 0; k < p; k++) normal[k] = normal_y[k] * metric[k], length += normal[k] * normal[k];
        length = sqrt(length);
        for (Py_ssize_t k = 0; k < p; k++) normal[k] /= length;
        double off = 0.0;
        for (int side = 0; side < 2 && count + 1 < cap; side++) {
            for (Py_ssize_t k = 0; k < p; k++) u[k] = side ? -normal[k] : normal[k];
            support_point(S, u, point, 1);
            double d = 0.0;
            for (Py_ssize_t k = 0; k < p; k++) C[count * p + k] = point[k] * metric[k], d += C[count * p + k] * normal_y[k];
            if (fabs(d) > off) off = fabs(d);
            count++;
        }
        if (off <= tol) return 0;
    }
    return 0;
}

static double now(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

/* Owned arrays of a polytope, grown by doubling. */
static int poly_alloc(Poly *P, Py_ssize_t p, Py_ssize_t rows, Py_ssize_t vertex_rows) {
    P->p = p, P->capacity = rows, P->n_slots = 0, P->n_vertices = 0, P->vertex_capacity = vertex_rows;
    P->vertices = calloc((size_t)(vertex_rows * p), sizeof(double));
    P->facets = malloc(sizeof(int64_t) * rows * p);
    P->neighbors = malloc(sizeof(int64_t) * rows * p);
    P->normals = calloc((size_t)(rows * p), sizeof(double));
    P->offsets = malloc(sizeof(double) * rows);
    P->distances = malloc(sizeof(double) * rows);
    P->errors = calloc((size_t)rows, sizeof(double));
    if (!P->vertices || !P->facets || !P->neighbors || !P->normals || !P->offsets || !P->distances ||
        !P->errors)
        return 0;
    for (Py_ssize_t f = 0; f < rows; f++) P->offsets[f] = P->distances[f] = INFINITY;
    return 1;
}

static void poly_free(Poly *P) {
    free(P->vertices), free(P->facets), free(P->neighbors), free(P->normals), free(P->offsets);
    free(P->distances), free(P->errors);
}

static int grow(void **array, size_t old_bytes, size_t new_bytes) {
    void *grown = realloc(*array, new_bytes);
    if (!grown) return 0;
    memset((char *)grown + old_bytes, 0, new_bytes - old_bytes);
    *array = grown;
    return 1;
}

static int grow_facets(Poly *P) {
    Py_ssize_t old = P->capacity, rows = 2 * old, p = P->p;
    if (!grow((void **)&P->facets, sizeof(int64_t) * old * p, sizeof(int64_t) * rows * p) ||
        !grow((void **)&P->neighbors, sizeof(int64_t) * old * p, sizeof(int64_t) * rows * p) ||
        !grow((void **)&P->normals, sizeof(double) * old * p, sizeof(double) * rows * p) ||
        !grow((void **)&P->offsets, sizeof(double) * old, sizeof(double) * rows) ||
        !grow((void **)&P->distances, sizeof(double) * old, sizeof(double) * rows) ||
        !grow((void **)&P->errors, sizeof(double) * old, sizeof(double) * rows))
        return 0;
    for (Py_ssize_t f = old; f < rows; f++) P->offsets[f] = P->distances[f] = INFINITY;
    P->capacity = rows;
    return 1;
}

/* Drop dead rows and renumber neighbours (graspopt.methods.polytope.InnerPolytope._compact). */
static int compact(Poly *P, Py_ssize_t *n_facets) {
    Py_ssize_t p = P->p, live = 0;
    int64_t *renumber = malloc(sizeof(int64_t) * (P->n_slots > 0 ? P->n_slots : 1));
    if (!renumber) return 0;
    for (Py_ssize_t f = 0; f < P->n_slots; f++) renumber[f] = isfinite(P->offsets[f]) ? live++ : -1;
    for (Py_ssize_t f = 0; f < P->n_slots; f++) {
        Py_ssize_t to = renumber[f];
        if (to < 0) continue;
        for (Py_ssize_t k = 0; k < p; k++) {
            P->facets[to * p + k] = P->facets[f * p + k];
            P->neighbors[to * p + k] = renumber[P->neighbors[f * p + k]];
            P->normals[to * p + k] = P->normals[f * p + k];
        }
        P->offsets[to] = P->offsets[f], P->distances[to] = P->distances[f];
        P->errors[to] = P->errors[f];
    }
    for (Py_ssize_t f = live; f < P->n_slots; f++) P->offsets[f] = P->distances[f] = INFINITY;
    P->n_slots = *n_facets = live;
    free(renumber);
    return 1;
}

/* The facets of the starting simplex: facet f omits vertex p - f (as
 * graspopt.methods.polytope.simplex_facets lists them), and the facet across vertex v omits v. */
static int simplex_polytope(Poly *P, const double *simplex) {
    Py_ssize_t p = P->p;
    double *interior = (double *)P->interior;
    memcpy(P->vertices, simplex, sizeof(double) * (p + 1) * p);
    P->n_vertices = p + 1;
    for (Py_ssize_t k = 0; k < p; k++) {
        interior[k] = 0.0;
        for (Py_ssize_t v = 0; v <= p; v++) interior[k] += simplex[v * p + k];
        interior[k] /= (double)(p + 1);
    }
    const double *Y[MAX_DIMENSION];
    for (Py_ssize_t f = 0; f <= p; f++) {
        Py_ssize_t omit = p - f, r = 0;
        for (Py_ssize_t v = 0; v <= p; v++) {
            if (v == omit) continue;
            P->facets[f * p + r] = v;
            Y[r++] = simplex + v * p;
        }
        for (Py_ssize_t j = 0; j < p; j++) P->neighbors[f * p + j] = p - P->facets[f * p + j];
        if (!plane_through(p, Y, interior, P->normals + f * p, &P->offsets[f])) return 0;
        P->distances[f] = metric_distance(p, P, P->normals + f * p, P->offsets[f]);
    }
    double scale = fmax(max_abs(simplex, (p + 1) * p), 1e-300);
    for (Py_ssize_t f = 0; f <= p; f++) P->errors[f] = SOLVE_RTOL * scale;
    P->n_slots = p + 1;
    return 1;
}

/* The nearest live facet, kept in a radix heap of (distance, row) with lazy deletion: an entry
 * whose row has died since it was pushed is dropped when it is met. The nearest distance only
 * grows while the loop runs (P only grows, and so does its inradius), which a radix heap asks:
 * bucket 0 holds the entries at most `last`, the distance last taken out of a higher bucket, and
 * bucket b > 0 those above it whose IEEE bits first differ from last's at bit b - 1 (for
 * non-negative doubles the bits order as the values do, so every entry of bucket b lies below
 * every entry of bucket b + 1). A push is one append; each entry then moves down a few buckets at
 * most, instead of the log n sifts of a binary heap a dead top costs (at 12 x 16 L-infinity a step
 * kills some 90 facets, most of them near the top). Ties go to the lower row, as argmin's first
 * index does in the Python loop. A rounding that puts a new facet below `last` sends it to bucket
 * 0, which is searched in full. */
typedef struct {
    double distance;
    int64_t row;
} Entry;

typedef struct {
    Entry *items;
    Py_ssize_t size, room;
} Bucket;

#define HEAP_BUCKETS 65

typedef struct {
    Bucket buckets[HEAP_BUCKETS];
    double last;
} Heap;

static ALWAYS_INLINE uint64_t distance_bits(double x) {
    uint64_t bits;
    memcpy(&bits, &x, sizeof(bits));
    return bits;
}

static ALWAYS_INLINE int bit_length(uint64_t x) {
#if defined(__GNUC__) || defined(__clang__)
    return x ? 64 - __builtin_clzll(x) : 0;
#else
    int n = 0;
    for (; x; x >>= 1) n++;
    return n;
#endif
}

static ALWAYS_INLINE int bucket_of(double last, double distance) {
    return distance > last ? bit_length(distance_bits(distance) ^ distance_bits(last)) : 0;
}

static ALWAYS_INLINE int bucket_append(Bucket *b, Entry e) {
    if (b->size == b->room) {
        Py_ssize_t room = b->room ? 2 * b->room : 64;
        Entry *items = realloc(b->items, sizeof(Entry) * room);
        if (!items) return 0;
        b->items = items, b->room = room;
    }
    b->items[b->size++] = e;
    return 1;
}

static ALWAYS_INLINE int entry_less(Entry a, Entry b) {
    return a.distance < b.distance || (a.distance == b.distance && a.row < b.row);
}

static ALWAYS_INLINE int entry_live(Entry e, const Poly *P) {
    return isfinite(P->offsets[e.row]) && P->distances[e.row] == e.distance;
}

static void heap_clear(Heap *H) {
    for (int b = 0; b < HEAP_BUCKETS; b++) H->buckets[b].size = 0;
    H->last = 0.0;
}

static void heap_free(Heap *H) {
    for (int b = 0; b < HEAP_BUCKETS; b++) free(H->buckets[b].items);
    memset(H, 0, sizeof(*H));
}

static int heap_push(Heap *H, double distance, int64_t row) {
    Entry e = {distance, row};
    return bucket_append(&H->buckets[bucket_of(H->last, distance)], e);
}

/* Drop the dead entries of a bucket; returns the index of its least live entry (-1 if none). */
static Py_ssize_t bucket_least(Bucket *b, const Poly *P) {
    Py_ssize_t kept = 0, best = -1;
    for (Py_ssize_t i = 0; i < b->size; i++) {
        Entry e = b->items[i];
        if (!entry_live(e, P)) continue;
        if (best < 0 || entry_less(e, b->items[best])) best = kept;
        b->items[kept++] = e;
    }
    b->size = kept;
    return best;
}

/* The nearest live row (-1 if none, -2 out of memory). It stays in the heap. */
static Py_ssize_t heap_nearest(Heap *H, const Poly *P) {
    for (;;) {
        Py_ssize_t best = bucket_least(&H->buckets[0], P);
        if (best >= 0) return H->buckets[0].items[best].row;
        int b = 1;
        while (b < HEAP_BUCKETS && H->buckets[b].size == 0) b++;
        if (b == HEAP_BUCKETS) return -1;
        Bucket *from = &H->buckets[b];
        best = bucket_least(from, P);
        if (best < 0) continue;
        H->last = from->items[best].distance;
        for (Py_ssize_t i = 0; i < from->size; i++) /* (each to a lower bucket: b's entries >= last) */
            if (!bucket_append(&H->buckets[bucket_of(H->last, from->items[i].distance)], from->items[i]))
                return -2;
        from->size = 0;
    }
}

/* Push the live rows from `from` on whose distance is at most `limit`. The loop's limit is upper
 * (the least support value asked, with a margin for rounding): the nearest facet is never farther
 * than Q <= upper, so a row beyond upper is never the nearest while the loop runs (upper only
 * falls), and most rows a step makes are (at 4 x 8 L-infinity the heap gets 40 % of them). */
static int heap_fill(Heap *H, const Poly *P, Py_ssize_t from, double limit) {
    for (Py_ssize_t f = from; f < P->n_slots; f++)
        if (isfinite(P->offsets[f]) && P->distances[f] <= limit && !heap_push(H, P->distances[f], f))
            return 0;
    return 1;
}

/* The nearest live row, from the heap, which holds every live row within `limit` (filled with all
 * of them when rounding put the nearest beyond the limit, or none is left); -1 if there is none,
 * -2 out of memory. */
static Py_ssize_t nearest_row(Heap *H, const Poly *P, double limit) {
    Py_ssize_t row = heap_nearest(H, P);
    if (row == -2 || (row >= 0 && P->distances[row] <= limit)) return row;
    heap_clear(H);
    if (!heap_fill(H, P, 0, INFINITY)) return -2;
    return heap_nearest(H, P);
}

/* The heap's limit: upper and a margin for the rounding of the distances. */
static double heap_limit(double upper) { return upper + 1e-9 * fabs(upper); }

/* The memory of the loop, allocated by the first grasp of a batch and reused by the others: the
 * polytope's arrays (grown, never shrunk), the step's scratch and the heap. Between grasps (and past
 * the live rows after a compaction) every row the last one used is marked dead (offset and
 * distance +inf); nothing reads the rest of a row past n_slots, which the step that makes the row
 * writes in full. */
typedef struct {
    Poly P;
    Scratch scratch;
    Heap heap;
    double *origin_keys; /* per row: the scaled support value along its normal (NaN: not yet) */
    Py_ssize_t origin_room;
    int allocated;
} Workspace;

static int workspace_ready(Workspace *ws, Py_ssize_t p, const Settings *cfg) {
    if (ws->allocated && ws->P.p == p) return 1;
    if (ws->allocated) { /* (a kept workspace of another dimension: the step's scratch is per p too) */
        poly_free(&ws->P);
        scratch_free(&ws->scratch);
        ws->allocated = 0;
    }
    Py_ssize_t rows = cfg->initial_rows > 4 * (p + 1) ? cfg->initial_rows : 4 * (p + 1);
    Py_ssize_t vrows = rows / 8 > 2 * (p + 1) ? rows / 8 : 2 * (p + 1);
    if (poly_alloc(&ws->P, p, rows, vrows)) return ws->allocated = 1;
    poly_free(&ws->P);
    memset(&ws->P, 0, sizeof(ws->P));
    return 0;
}

static void workspace_reset(Workspace *ws) {
    Poly *P = &ws->P;
    for (Py_ssize_t f = 0; f < P->n_slots; f++) P->offsets[f] = P->distances[f] = INFINITY;
    P->n_slots = 0, P->n_vertices = 0;
    heap_clear(&ws->heap);
}

static void workspace_free(Workspace *ws) {
    if (ws->allocated) poly_free(&ws->P);
    scratch_free(&ws->scratch);
    heap_free(&ws->heap);
    free(ws->origin_keys);
    memset(ws, 0, sizeof(*ws));
}

/* Room for a key per facet row (at least `rows`); rows from .. to - 1 are marked not computed. */
static int origin_keys_ready(Workspace *ws, Py_ssize_t rows, Py_ssize_t from, Py_ssize_t to) {
    if (rows > ws->origin_room) {
        double *keys = realloc(ws->origin_keys, sizeof(double) * rows);
        if (!keys) return 0;
        ws->origin_keys = keys, ws->origin_room = rows;
    }
    for (Py_ssize_t f = from; f < to; f++) ws->origin_keys[f] = NAN;
    return 1;
}

/* The unit direction u = D a / |D a| of facet f's normal a in the wrench coordinates (D the
 * scaling metric): the direction the loop asks the support function along. */
static void facet_direction(const Poly *P, Py_ssize_t f, double *u) {
    Py_ssize_t p = P->p;
    double len = 0.0;
    for (Py_ssize_t k = 0; k < p; k++) u[k] = P->normals[f * p + k] * P->metric[k], len += u[k] * u[k];
    len = sqrt(len);
    for (Py_ssize_t k = 0; k < p; k++) u[k] /= len;
}

/* While the origin (vertex 0 of the starting simplex) is a vertex of P, the facet the loop expands
 * is not the nearest (they all pass through the origin, at distance 0) but, of the live facets
 * through the origin, the one whose normal a has the least scaled support value a.(D w*(u)) (the
 * first on ties): the direction in which the set is thinnest at the origin, where a separating
 * direction is found, or the origin buried, soonest (graspopt.methods.exact.origin_facet). The
 * values are cached per row. Returns -1 when no live facet passes through the origin. */
static Py_ssize_t origin_facet(const WrenchSet *S, const Poly *P, double *keys) {
    Py_ssize_t p = P->p, best = -1;
    double top = INFINITY, u[MAX_DIMENSION], point[MAX_DIMENSION];
    for (Py_ssize_t f = 0; f < P->n_slots; f++) {
        if (P->facets[f * p] != 0 || !isfinite(P->offsets[f])) continue;
        double key = keys[f];
        if (isnan(key)) {
            facet_direction(P, f, u);
            support_point(S, u, point, 0);
            key = 0.0;
            for (Py_ssize_t k = 0; k < p; k++) key += P->normals[f * p + k] * (point[k] * P->metric[k]);
            keys[f] = key;
        }
        if (best < 0 || key < top) top = key, best = f;
    }
    return best;
}

/* y = D w, its largest |component| in `size`; returns how far y lies beyond facet f. */
static double scaled_beyond(const Poly *P, Py_ssize_t f, const double *w, double *y, double *size) {
    Py_ssize_t p = P->p;
    double beyond = -P->offsets[f];
    *size = 0.0;
    for (Py_ssize_t k = 0; k < p; k++) {
        y[k] = w[k] * P->metric[k];
        beyond += P->normals[f * p + k] * y[k];
        if (fabs(y[k]) > *size) *size = fabs(y[k]);
    }
    return beyond;
}

/* One grasp, the whole loop, in the workspace. `out->direction` must have room for p doubles. */
static void solve_one(const WrenchSet *S, const double *metric, double tau, const Settings *cfg,
                      Workspace *ws, Outcome *out) {
    Py_ssize_t p = S->p;
    double simplex[(MAX_DIMENSION + 1) * MAX_DIMENSION], interior[MAX_DIMENSION];
    double u[MAX_DIMENSION], point[MAX_DIMENSION], y[MAX_DIMENSION];
    double started = now(), deadline = started + cfg->time_limit;
    out->lower = 0.0, out->upper = INFINITY, out->iterations = 0, out->vertices = 0, out->facets = 0;
    out->seconds = 0.0, out->scaled_lower = 0.0, out->scaled_upper = INFINITY;
    if (!starting_simplex(S, metric, cfg, simplex, out->direction)) {
        out->status = S_DEGENERATE, out->upper = 0.0, out->seconds = now() - started;
        out->scaled_upper = 0.0;
        return;
    }
    if (!workspace_ready(ws, p, cfg)) {
        out->status = S_NO_MEMORY;
        return;
    }
    Poly P = ws->P; /* (a copy of the handles: grown arrays are handed back at the end) */
    Scratch scratch = ws->scratch;
    Heap heap = ws->heap;
    P.metric = metric, P.interior = interior;
    if (!simplex_polytope(&P, simplex)) {
        P.n_slots = p + 1, ws->P = P, workspace_reset(ws);
        out->status = S_DEGENERATE, out->upper = 0.0;
        return;
    }
    double scale = max_abs(simplex, (p + 1) * p);
    Py_ssize_t n_facets = P.n_slots;
    int status = S_MAX_ITERATIONS;
    if (!heap_fill(&heap, &P, 0, INFINITY)) status = S_NO_MEMORY;
    Py_ssize_t nearest = heap_nearest(&heap, &P);
    if (nearest < 0) status = S_NO_MEMORY, nearest = 0; /* (the simplex's rows are live) */
    int origin_phase = origin_keys_ready(ws, P.capacity, 0, P.n_slots);
    if (!origin_phase) status = S_NO_MEMORY;
    facet_direction(&P, nearest, out->direction); /* (the first nearest facet's, as the Python loop starts with) */
    for (Py_ssize_t it = 1; it <= cfg->max_iterations && status != S_NO_MEMORY; it++) {
        out->iterations = it;
        Py_ssize_t f = nearest;
        double distance = P.distances[nearest];
        if (origin_phase) {
            Py_ssize_t g = origin_facet(S, &P, ws->origin_keys);
            if (g >= 0) f = g;
            else origin_phase = 0;
        }
        facet_direction(&P, f, u);
        if (distance > out->lower) out->lower = distance;
        double h = support_point(S, u, point, 0), stretch = 0.0;
        if (h < out->upper) {
            out->upper = h;
            memcpy(out->direction, u, sizeof(double) * p);
        }
        for (Py_ssize_t k = 0; k < p; k++) stretch += (u[k] / metric[k]) * (u[k] / metric[k]);
        if (h / sqrt(stretch) < out->scaled_upper) out->scaled_upper = h / sqrt(stretch);
        if (out->scaled_upper <= tau) {
            status = S_NOT_FORCE_CLOSURE;
            break;
        }
        if (out->lower > 0 && out->upper - out->lower <= cfg->tol * out->upper) {
            status = S_OPTIMAL;
            break;
        }
        double size, seed_beyond = scaled_beyond(&P, f, point, y, &size);
        if (seed_beyond <= cfg->noise_rtol * fmax(scale, 1.0)) {
            status = S_OPTIMAL;
            break;
        }
        if (P.n_vertices == P.vertex_capacity) {
            if (!grow((void **)&P.vertices, sizeof(double) * P.vertex_capacity * p,
                      sizeof(double) * 2 * P.vertex_capacity * p)) {
                status = S_NO_MEMORY;
                break;
            }
            P.vertex_capacity *= 2;
        }
        Py_ssize_t index = P.n_vertices;
        memcpy(P.vertices + index * p, y, sizeof(double) * p);
        double eps = cfg->visible_rtol * fmax(scale, size), step_scale = fmax(fmax(scale, size), 1e-300);
        int step = TORN;
        for (Py_ssize_t attempt = 0; attempt <= cfg->retries; attempt++) {
            Py_ssize_t n_seen, n_new, first = P.n_slots;
            while ((step = poly_step(&P, &scratch, index, f, eps, step_scale, &n_seen, &n_new)) == FULL)
                if (!grow_facets(&P)) {
                    step = NO_MEMORY;
                    break;
                }
            if (step == OK) {
                P.n_vertices++;
                if (size > scale) scale = size;
                P.n_slots += n_new;
                n_facets += n_new - n_seen;
                if (P.n_slots - n_facets > 2 * n_facets + 64) {
                    if (!compact(&P, &n_facets)) {
                        step = NO_MEMORY;
                        break;
                    }
                    heap_clear(&heap);
                    first = 0;
                }
                if (origin_phase && !origin_keys_ready(ws, P.capacity, first, P.n_slots)) step = NO_MEMORY;
                double limit = heap_limit(out->upper);
                if (!heap_fill(&heap, &P, first, limit)) step = NO_MEMORY;
                nearest = nearest_row(&heap, &P, limit);
                if (nearest < 0) step = NO_MEMORY; /* (there are live rows: only memory fails) */
                break;
            }
            if (step != TORN) break;
            double next = eps * cfg->retry_factor, half = 0.5 * seed_beyond;
            eps = next < half ? next : half;
        }
        if (step == NOT_SEEN) { /* (cannot be: the seed is beyond by more than eps) */
            status = S_OPTIMAL;
            break;
        }
        if (step != OK) {
            status = step == NO_MEMORY ? S_NO_MEMORY : S_FALLBACK;
            break;
        }
        if (now() > deadline) {
            status = S_TIME_LIMIT;
            break;
        }
    }
    out->status = status, out->vertices = P.n_vertices, out->facets = n_facets;
    if (status != S_NOT_FORCE_CLOSURE) { /* the scaled inradius of the final polytope */
        double least = INFINITY;
        for (Py_ssize_t f = 0; f < P.n_slots; f++)
            if (isfinite(P.offsets[f]) && P.offsets[f] < least) least = P.offsets[f];
        out->scaled_lower = least > 0 && isfinite(least) ? least : 0.0;
    }
    out->seconds = now() - started;
    ws->P = P, ws->scratch = scratch, ws->heap = heap;
    workspace_reset(ws);
}

/* The workspace a call of solve() leaves, for the next call: taken and given back while the GIL
 * is held, so one call at a time has it (a concurrent one makes its own). A one-grasp call then
 * starts from the arrays the last one grew instead of allocating and growing them again (at
 * 4 x 8 L-infinity about 50 us of a 200 us call). Kept only up to KEPT_ROWS facet rows. */
static Workspace kept_workspace;
static int workspace_kept = 0;
#define KEPT_ROWS 65536

static PyObject *py_solve(PyObject *self, PyObject *args) {
    PyObject *wo, *lo, *mo, *to, *so, *lowo, *upo, *dio, *ito, *vo, *fo, *seco, *slo, *suo;
    Py_ssize_t n, m, max_iterations, retries, initial_rows;
    int kind;
    double tol, time_limit, rank_rtol, visible_rtol, noise_rtol, retry_factor;
    (void)self;
    if (!PyArg_ParseTuple(args, "OnniOOOddnddddnnOOOOOOOOOO", &wo, &n, &m, &kind, &lo, &mo, &to,
                          &tol, &time_limit, &max_iterations, &rank_rtol, &visible_rtol, &noise_rtol,
                          &retry_factor, &retries, &initial_rows, &so, &lowo, &upo, &dio, &ito, &vo,
                          &fo, &seco, &slo, &suo))
        return NULL;
    Py_buffer wb = {0}, lb = {0}, mb = {0}, tb = {0}, sb = {0}, lowb = {0}, upb = {0}, dib = {0};
    Py_buffer itb = {0}, vb = {0}, fb = {0}, secb = {0}, slb = {0}, sub = {0};
    PyObject *result = NULL;
    if (!get_buffer(mo, &mb, 'd', -1, 0, "metric")) goto done;
    Py_ssize_t G = mb.shape[0], p = mb.shape[1];
    if (!get_buffer(wo, &wb, 'd', p, 0, "wrenches") || !get_buffer(to, &tb, 'd', 0, 0, "tau") ||
        !get_buffer(so, &sb, 'l', 0, 1, "status") || !get_buffer(lowo, &lowb, 'd', 0, 1, "lower") ||
        !get_buffer(upo, &upb, 'd', 0, 1, "upper") || !get_buffer(dio, &dib, 'd', p, 1, "direction") ||
        !get_buffer(ito, &itb, 'l', 0, 1, "iterations") || !get_buffer(vo, &vb, 'l', 0, 1, "vertices") ||
        !get_buffer(fo, &fb, 'l', 0, 1, "facets") || !get_buffer(seco, &secb, 'd', 0, 1, "seconds") ||
        !get_buffer(slo, &slb, 'd', 0, 1, "scaled_lower") ||
        !get_buffer(suo, &sub, 'd', 0, 1, "scaled_upper"))
        goto done;
    if (kind == SET_WEIGHTED && !get_buffer(lo, &lb, 'd', n, 0, "limits")) goto done;
    if (p < 2 || p > MAX_DIMENSION || n < 1 || m < 1 || wb.shape[0] != G * n * m ||
        tb.shape[0] != G || sb.shape[0] != G || lowb.shape[0] != G || upb.shape[0] != G ||
        dib.shape[0] != G || itb.shape[0] != G || vb.shape[0] != G || fb.shape[0] != G ||
        secb.shape[0] != G || slb.shape[0] != G || sub.shape[0] != G ||
        (kind == SET_WEIGHTED && lb.shape[0] != G) || kind < SET_L1 || kind > SET_WEIGHTED ||
        max_iterations < 1 || !(time_limit > 0) || !(tol >= 0)) {
        PyErr_SetString(PyExc_ValueError, "solve: inconsistent arrays or settings");
        goto done;
    }
    Settings cfg = {tol, time_limit, rank_rtol, visible_rtol, noise_rtol, retry_factor,
                    max_iterations, retries, initial_rows};
    double *columns = malloc(sizeof(double) * (size_t)(n * m * p));
    if (!columns) {
        PyErr_NoMemory();
        goto done;
    }
    Workspace ws = {0};
    if (workspace_kept) ws = kept_workspace, workspace_kept = 0;
    Py_BEGIN_ALLOW_THREADS
    for (Py_ssize_t g = 0; g < G; g++) {
        WrenchSet S = {n, m, p, (const double *)wb.buf + g * n * m * p, kind,
                       kind == SET_WEIGHTED ? (const double *)lb.buf + g * n : NULL, columns};
        wrench_columns(&S);
        Outcome out = {0};
        out.direction = (double *)dib.buf + g * p;
        solve_one(&S, (const double *)mb.buf + g * p, ((const double *)tb.buf)[g], &cfg, &ws, &out);
        ((int64_t *)sb.buf)[g] = out.status;
        ((double *)lowb.buf)[g] = out.lower;
        ((double *)upb.buf)[g] = out.upper;
        ((int64_t *)itb.buf)[g] = out.iterations;
        ((int64_t *)vb.buf)[g] = out.vertices;
        ((int64_t *)fb.buf)[g] = out.facets;
        ((double *)secb.buf)[g] = out.seconds;
        ((double *)slb.buf)[g] = out.scaled_lower;
        ((double *)sub.buf)[g] = out.scaled_upper;
    }
    Py_END_ALLOW_THREADS
    if (!workspace_kept && ws.allocated && ws.P.capacity <= KEPT_ROWS) kept_workspace = ws, workspace_kept = 1;
    else workspace_free(&ws);
    free(columns);
    Py_INCREF(Py_None);
    result = Py_None;
done:
    release(&wb), release(&lb), release(&mb), release(&tb), release(&sb), release(&lowb);
    release(&upb), release(&dib), release(&itb), release(&vb), release(&fb), release(&secb);
    release(&slb), release(&sub);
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
     "graspopt.methods.polytope_step.step_numpy for the contract."},
    {"solve", py_solve, METH_VARARGS,
     "solve(wrenches, n, m, kind, limits, metric, tau, tol, time_limit, max_iterations, rank_rtol, "
     "visible_rtol, noise_rtol, retry_factor, retries, initial_rows, status, lower, upper, "
     "direction, iterations, vertices, facets, seconds, scaled_lower, scaled_upper) -> None\n\nThe exact method for a batch of grasps "
     "(outputs written in place); see graspopt.methods.compiled."},
    {"wrenches", py_wrenches, METH_VARARGS,
     "wrenches(arms, normals, tangents, mu, torsion, lam, cos_sin, n, contact, edges, wrenches, "
     "metric) -> None\n\nThe primitive wrenches and scaling metric of a stack of grasps (written in "
     "place); see graspopt.methods.compiled.stack_wrenches."},
    {"vertex_limit", py_vertex_limit, METH_O,
     "vertex_limit(p) -> int: vertex indices below it fit a sub-ridge key (0: no limit)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_exact", "graspopt's exact method, compiled.", -1, methods,
    NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC PyInit__exact(void) {
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    struct { const char *name; long value; } ints[] = {
        {"OK", OK}, {"NOT_SEEN", NOT_SEEN}, {"TORN", TORN}, {"FULL", FULL},
        {"TOO_MANY_VERTICES", TOO_MANY_VERTICES}, {"MAX_DIMENSION", MAX_DIMENSION},
        {"SOLVE_OPTIMAL", S_OPTIMAL}, {"SOLVE_NOT_FORCE_CLOSURE", S_NOT_FORCE_CLOSURE},
        {"SOLVE_DEGENERATE", S_DEGENERATE}, {"SOLVE_MAX_ITERATIONS", S_MAX_ITERATIONS},
        {"SOLVE_TIME_LIMIT", S_TIME_LIMIT}, {"SOLVE_FALLBACK", S_FALLBACK},
        {"SOLVE_NO_MEMORY", S_NO_MEMORY}, {"SET_L1", SET_L1}, {"SET_LINF", SET_LINF},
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
    return m;
}

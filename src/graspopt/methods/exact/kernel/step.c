/* One beneath-beyond step of the inner polytope, in place (the twin of
 * graspopt.methods.exact._step.step_numpy). */
#include "kernel.h"

/* An entry of the sub-ridge hash table (8 bytes): the step that wrote it and the sub-ridge it came
 * from (its new facet is index / (p - 1); PAIRED is set once the second one is met). The key is
 * the step's keys[index]: the table stays half the size, and in the first cache level. */
struct TableEntry {
    uint32_t stamp;
    uint32_t index;
};

#define PAIRED 0x80000000u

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

KERNEL_HIDDEN int neighbors_in_range(const Poly *P) {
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
KERNEL_HIDDEN int plane_through(Py_ssize_t p, const double *const *Y, const double *c, double *a, double *b) {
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
 * lies inside the other's plane (graspopt.methods.exact._step.step_numpy's `bend`). */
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

KERNEL_HIDDEN Py_ssize_t least_distance(const Poly *P, Py_ssize_t rows) {
    Py_ssize_t best = 0;
    for (Py_ssize_t f = 1; f < rows; f++)
        if (P->distances[f] < P->distances[best]) best = f;
    return best;
}

KERNEL_HIDDEN void scratch_free(Scratch *scratch) {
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

KERNEL_HIDDEN int poly_step(Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                     double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new) {
    if (P->p == 6) return poly_step_6(P, scratch, index, seed, eps, scale, n_seen, n_new);
    if (P->p == 3) return poly_step_3(P, scratch, index, seed, eps, scale, n_seen, n_new);
    return poly_step_any(P, scratch, index, seed, eps, scale, n_seen, n_new);
}

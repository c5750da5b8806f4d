/* graspopt's exact method, compiled: what the kernel's files share.
 *
 * The extension graspopt.methods.exact._kernel is built from these files (setup.py):
 *
 *   step.c      one beneath-beyond step of the inner polytope (the twin of
 *               graspopt.methods.exact._step.step_numpy: same contract, statuses and constants)
 *   wrenches.c  the primitive wrenches and scaling metric of a stack of grasps
 *   support.c   support points of L1, L-infinity and weighted sets over pyramids and over exact
 *               cones (hard or soft fingers), and the starting simplex
 *   heap.c      the radix heap of facets by distance
 *   loop.c      the polytope's memory and the whole loop for one grasp (solve_one)
 *   module.c    the Python entry points: step(), wrenches(), solve(), workspace()
 *
 * The polytope lives in scaled coordinates y = D w (metric = the diagonal of D). A facet is
 * a.y <= b with unit a; its distance from the origin in the original metric is b / |D a|. New facet
 * planes are computed from their own vertices: (Y - c) a' = 1 with c the interior point. The loop
 * keeps lower = the largest nearest-facet distance seen (a certified inner ball: P only grows) and
 * upper = the least support value h(u) asked, and stops as the Python loop does. A step of a curved
 * set torn after its retries is tried again with other points of W beyond the same facet
 * (Settings.tear_repairs: graspopt.methods.exact._compiled.TEAR_REPAIRS). Where the Python
 * loop would rebuild the polytope with qhull (a step still torn), solve() reports
 * FALLBACK for that grasp (and, for one grasp, can hand over the polytope's vertices) and the
 * Python loop goes on from there. Where the Python loop would put a
 * curved set to the force-closure program (still undecided after closure_check_after steps),
 * solve() reports CLOSURE_CHECK with the bracket so far: the caller asks the program, and if it
 * cannot certify a miss runs the grasp again with the check off.
 */
#ifndef GRASPOPT_KERNEL_H
#define GRASPOPT_KERNEL_H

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

/* step statuses (graspopt.methods.exact._step) */
enum { OK = 0, NOT_SEEN = 1, TORN = 2, FULL = 3, TOO_MANY_VERTICES = 4, NO_MEMORY = -1, CORRUPT = -2 };
/* solve statuses (graspopt.methods.exact._compiled; their names: solve_status_names in module.c) */
enum {
    S_OPTIMAL = 0, S_NOT_FORCE_CLOSURE = 1, S_DEGENERATE = 2, S_MAX_ITERATIONS = 3,
    S_TIME_LIMIT = 4, S_FALLBACK = 5, S_NO_MEMORY = 6, S_CLOSURE_CHECK = 7
};
/* force sets solve() handles */
enum { SET_L1 = 0, SET_LINF = 1, SET_WEIGHTED = 2 };

/* The contract's constants, exported to Python (a test asserts they equal the NumPy twin's). */
#define FLAT_RTOL 1e-13
#define MAX_DIMENSION 64
#define ROUNDING (2 * 2.220446049250313e-16)
#define PLANE_RTOL 1e-13
#define SOLVE_RTOL (64 * 2.220446049250313e-16)
#define METRIC_LOW 0x1p-500 /* graspopt.core._tolerances.METRIC_SIZES */
#define METRIC_HIGH 0x1p500

static inline int key_bits(Py_ssize_t p) { return p > 2 ? (int)(64 / (p - 2)) : 64; }

/* Vertex indices 0 .. vertex_limit(p) - 1 fit a key (0: no limit below 2^63). */
static inline long long vertex_limit(Py_ssize_t p) {
    int bits = key_bits(p);
    return bits < 63 ? (long long)1 << bits : 0;
}

#if defined(__GNUC__) || defined(__clang__)
#define ALWAYS_INLINE inline __attribute__((always_inline))
#else
#define ALWAYS_INLINE inline
#endif

/* Functions shared between the kernel's files, not exported from the extension. */
#if defined(__GNUC__) || defined(__clang__)
#define KERNEL_HIDDEN __attribute__((visibility("hidden")))
#else
#define KERNEL_HIDDEN
#endif

/* contact models (graspopt.core._contacts.CONTACT_MODELS) */
enum { CONTACT_FRICTIONLESS = 0, CONTACT_HARD = 1, CONTACT_SOFT = 2 };

/* Local force coordinates per contact (graspopt.core._contacts.local_dimension): 1 frictionless,
 * d hard, 4 soft (spatial only). */
static inline Py_ssize_t local_dimension(Py_ssize_t d, int contact) {
    return contact == CONTACT_FRICTIONLESS ? 1 : contact == CONTACT_SOFT ? 4 : d;
}

/* -- the polytope and one step ------------------------------------------------------------------ */

typedef struct {
    Py_ssize_t p, capacity, n_slots, n_vertices, vertex_capacity;
    double *vertices;
    int64_t *facets, *neighbors;
    double *normals, *offsets, *distances, *errors;
    const double *interior, *metric;
    int zero_dead; /* dead rows' normals are zeroed, as the NumPy twin's arrays keep them */
} Poly;

/* The sub-ridge hash table's entries (step.c). */
struct TableEntry;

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

/* -- the whole loop for closed-form support ---------------------------------------------------------- */

typedef struct { /* one grasp's wrench set */
    Py_ssize_t n, m, p;
    const double *W;      /* (n m, p) generator wrenches, contact-major (of the inscribed pyramid for
                             exact cones: only the scaling metric is taken from them then) */
    int kind;             /* SET_L1, SET_LINF, SET_WEIGHTED */
    const double *limits; /* (n,) for SET_WEIGHTED */
    double *columns;      /* (n, p, m) the same wrenches, each contact's by component (pyramids) */
    /* exact cones (curved sets) when k > 0: each contact's wrench basis B_i as k rows of p (the wrench
     * of the unit normal force, of the unit tangent forces t1, t2 and, for a soft finger, of the unit
     * torsional moment: graspopt.core._wrench.contact_wrench_basis, transposed), friction mu_i and,
     * for k = 4, the torsion coefficient gamma_i */
    Py_ssize_t k;         /* 0 (pyramids), 3 (hard fingers) or 4 (soft fingers) */
    const double *basis;  /* (n k, p) */
    const double *mu, *torsion; /* (n,) each */
} WrenchSet;

typedef struct { /* the loop's settings (graspopt.methods.exact and .polytope) */
    double tol, time_limit, rank_rtol, visible_rtol, noise_rtol, retry_factor;
    Py_ssize_t max_iterations, retries, initial_rows;
    Py_ssize_t closure_check_after; /* curved sets: CLOSURE_CHECK after this many steps (0: never) */
    Py_ssize_t tear_repairs; /* curved sets: other support points tried at a torn step before FALLBACK */
} Settings;

typedef struct { /* what the loop ends with */
    int status;
    double lower, upper, seconds;
    double scaled_lower, scaled_upper; /* the scaled set's inradius bounds (force closure) */
    double *direction; /* (p,) */
    Py_ssize_t iterations, vertices, facets;
} Outcome;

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

/* The distance from the origin, in the original metric, of the facet a.y <= b (unit a). */
static ALWAYS_INLINE double metric_distance(const Py_ssize_t p, const Poly *P, const double *a, double b) {
    double scaled[MAX_DIMENSION];
    for (Py_ssize_t k = 0; k < p; k++) scaled[k] = a[k] * P->metric[k];
    return b / sqrt(dot(p, scaled, scaled));
}

/* step.c */
KERNEL_HIDDEN int plane_through(Py_ssize_t p, const double *const *Y, const double *c, double *a, double *b);
KERNEL_HIDDEN int poly_step(Poly *P, Scratch *scratch, Py_ssize_t index, Py_ssize_t seed, double eps,
                            double scale, Py_ssize_t *n_seen, Py_ssize_t *n_new);
KERNEL_HIDDEN Py_ssize_t least_distance(const Poly *P, Py_ssize_t rows);
KERNEL_HIDDEN int neighbors_in_range(const Poly *P);
KERNEL_HIDDEN void scratch_free(Scratch *scratch);

/* wrenches.c */
KERNEL_HIDDEN void contact_wrenches(Py_ssize_t d, int contact, Py_ssize_t edges, const double *r,
                                    const double *n, const double *tangents, double mu, double torsion,
                                    double root_lam, const double *cos_sin, double *out, double *basis);
KERNEL_HIDDEN void wrench_metric(const double *W, Py_ssize_t rows, Py_ssize_t p, double *metric);

/* support.c */
KERNEL_HIDDEN void wrench_columns(WrenchSet *S);
KERNEL_HIDDEN double support_point(const WrenchSet *S, const double *u, double *point, int one_contact);
KERNEL_HIDDEN int starting_simplex(const WrenchSet *S, const double *metric, const Settings *cfg,
                                   double *simplex, double *normal);
KERNEL_HIDDEN double max_abs(const double *x, Py_ssize_t count);

/* heap.c */
KERNEL_HIDDEN void heap_clear(Heap *H);
KERNEL_HIDDEN void heap_free(Heap *H);
KERNEL_HIDDEN int heap_fill(Heap *H, const Poly *P, Py_ssize_t from, double limit);
KERNEL_HIDDEN Py_ssize_t heap_nearest(Heap *H, const Poly *P);
KERNEL_HIDDEN Py_ssize_t nearest_row(Heap *H, const Poly *P, double limit);
KERNEL_HIDDEN double heap_limit(double upper);

/* loop.c */
KERNEL_HIDDEN void solve_one(const WrenchSet *S, const double *metric, double tau, const Settings *cfg,
                             Workspace *ws, Outcome *out);
KERNEL_HIDDEN void workspace_free(Workspace *ws);

#endif

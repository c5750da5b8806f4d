/* The polytope's memory, and the whole loop for one grasp in a workspace. */
#include "kernel.h"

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

KERNEL_HIDDEN void workspace_free(Workspace *ws) {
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

/* Q <= h(u), and the scaled set reaches h(u) / |D^-1 u| along D^-1 u: the bracket's upper bounds
 * (graspopt.methods.exact._bracket.Bracket.bound_above). Returns the scaled upper bound. */
static double bound_above(Py_ssize_t p, double h, const double *u, const double *metric, Outcome *out) {
    double stretch = 0.0;
    if (h < out->upper) {
        out->upper = h;
        memcpy(out->direction, u, sizeof(double) * p);
    }
    for (Py_ssize_t k = 0; k < p; k++) stretch += (u[k] / metric[k]) * (u[k] / metric[k]);
    if (h / sqrt(stretch) < out->scaled_upper) out->scaled_upper = h / sqrt(stretch);
    return out->scaled_upper;
}

/* v = u turned by the angle `turn` towards vertex `which` % p of facet f (its part across u, in the
 * original coordinates; away from it for `which` >= p), unit; 0 when that vertex lies on the line
 * of u (the origin, say). */
static int turned_direction(const Poly *P, Py_ssize_t f, const double *u, Py_ssize_t which, double turn,
                            double *v) {
    Py_ssize_t p = P->p;
    const double *y = P->vertices + P->facets[f * p + which % p] * p;
    double along = 0.0, across = 0.0;
    for (Py_ssize_t k = 0; k < p; k++) v[k] = y[k] / P->metric[k], along += v[k] * u[k];
    for (Py_ssize_t k = 0; k < p; k++) v[k] -= along * u[k], across += v[k] * v[k];
    across = sqrt(across);
    if (!(across > 0) || !(turn > 0)) return 0;
    double c = cos(turn), s = which / p % 2 ? -sin(turn) : sin(turn);
    for (Py_ssize_t k = 0; k < p; k++) v[k] = c * u[k] + s * v[k] / across;
    return 1;
}

/* The centroid of facet f's vertices (scaled coordinates). */
static void facet_centroid(const Poly *P, Py_ssize_t f, double *c) {
    Py_ssize_t p = P->p;
    memset(c, 0, sizeof(double) * p);
    for (Py_ssize_t j = 0; j < p; j++)
        for (Py_ssize_t k = 0; k < p; k++) c[k] += P->vertices[P->facets[f * p + j] * p + k];
    for (Py_ssize_t k = 0; k < p; k++) c[k] /= (double)p;
}

/* Add the scaled point y (size: its largest |component|; it lies beyond facet f by seed_beyond) to
 * the polytope as vertex P->n_vertices, seen from f: a torn horizon is retried with stricter
 * visibility (graspopt.methods.exact._polytope.InnerPolytope.add). On OK the heap and `nearest` are
 * brought up to date. Returns the step's status (TORN after the retries). */
static int insert_point(Poly *P, Scratch *scratch, Heap *heap, Workspace *ws, const Settings *cfg,
                        Py_ssize_t f, const double *y, double size, double seed_beyond, double *scale,
                        Py_ssize_t *n_facets, int origin_phase, double upper, Py_ssize_t *nearest) {
    Py_ssize_t p = P->p;
    if (P->n_vertices == P->vertex_capacity) {
        if (!grow((void **)&P->vertices, sizeof(double) * P->vertex_capacity * p,
                  sizeof(double) * 2 * P->vertex_capacity * p))
            return NO_MEMORY;
        P->vertex_capacity *= 2;
    }
    Py_ssize_t index = P->n_vertices;
    memcpy(P->vertices + index * p, y, sizeof(double) * p);
    double eps = cfg->visible_rtol * fmax(*scale, size), step_scale = fmax(fmax(*scale, size), 1e-300);
    int step = TORN;
    for (Py_ssize_t attempt = 0; attempt <= cfg->retries; attempt++) {
        Py_ssize_t n_seen, n_new, first = P->n_slots;
        while ((step = poly_step(P, scratch, index, f, eps, step_scale, &n_seen, &n_new)) == FULL)
            if (!grow_facets(P)) return NO_MEMORY;
        if (step == OK) {
            P->n_vertices++;
            if (size > *scale) *scale = size;
            P->n_slots += n_new;
            *n_facets += n_new - n_seen;
            if (P->n_slots - *n_facets > 2 * *n_facets + 64) {
                if (!compact(P, n_facets)) return NO_MEMORY;
                heap_clear(heap);
                first = 0;
            }
            if (origin_phase && !origin_keys_ready(ws, P->capacity, first, P->n_slots)) return NO_MEMORY;
            double limit = heap_limit(upper);
            if (!heap_fill(heap, P, first, limit)) return NO_MEMORY;
            *nearest = nearest_row(heap, P, limit);
            return *nearest < 0 ? NO_MEMORY : OK; /* (there are live rows: only memory fails) */
        }
        if (step != TORN) return step;
        double next = eps * cfg->retry_factor, half = 0.5 * seed_beyond;
        eps = next < half ? next : half;
    }
    return step;
}

/* One grasp, the whole loop, in the workspace. `out->direction` must have room for p doubles. */
KERNEL_HIDDEN void solve_one(const WrenchSet *S, const double *metric, double tau, const Settings *cfg,
                      Workspace *ws, Outcome *out) {
    Py_ssize_t p = S->p;
    double simplex[(MAX_DIMENSION + 1) * MAX_DIMENSION], interior[MAX_DIMENSION];
    double u[MAX_DIMENSION], v[MAX_DIMENSION], point[MAX_DIMENSION], y[MAX_DIMENSION];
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
        double h = support_point(S, u, point, 0);
        if (bound_above(p, h, u, metric, out) <= tau) {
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
        if (S->k && it == cfg->closure_check_after && P.offsets[nearest] <= tau) {
            status = S_CLOSURE_CHECK; /* (a curved set still undecided: the caller asks the program) */
            break;
        }
        int step = insert_point(&P, &scratch, &heap, ws, cfg, f, y, size, seed_beyond, &scale, &n_facets,
                                origin_phase, out->upper, &nearest);
        for (Py_ssize_t repair = 0; step == TORN && S->k && repair < cfg->tear_repairs; repair++) {
            /* a curved set: another point of W beyond facet f. First the support point along u
             * turned towards one of f's vertices (or away from it), by an angle whose cosine costs
             * it about half the lead; the last two tries, y pulled half and three quarters of the way
             * towards f's centroid (in P, so the point stays in W), which leaves the facets about
             * f, near-coplanar with y, clearly below it. */
            double turned, *target = y;
            Py_ssize_t pulls = cfg->tear_repairs > 2 ? 2 : cfg->tear_repairs;
            if (repair >= cfg->tear_repairs - pulls) {
                double pull = repair == cfg->tear_repairs - pulls ? 0.5 : 0.75;
                facet_centroid(&P, f, v);
                for (Py_ssize_t k = 0; k < p; k++) v[k] += (1.0 - pull) * (y[k] - v[k]);
                turned = dot(p, P.normals + f * p, v) - P.offsets[f], size = max_abs(v, p), target = v;
                if (!(turned > cfg->noise_rtol * fmax(scale, 1.0))) continue;
            } else {
                if (!turned_direction(&P, f, u, repair, sqrt(seed_beyond / fmax(scale, 1.0)), v)) continue;
                h = support_point(S, v, point, 0);
                if (bound_above(p, h, v, metric, out) <= tau) {
                    status = S_NOT_FORCE_CLOSURE;
                    break;
                }
                if (out->lower > 0 && out->upper - out->lower <= cfg->tol * out->upper) {
                    status = S_OPTIMAL;
                    break;
                }
                turned = scaled_beyond(&P, f, point, point, &size); /* (point becomes D w) */
                if (turned <= cfg->noise_rtol * fmax(scale, 1.0) || turned == seed_beyond) continue;
                target = point;
            }
            step = insert_point(&P, &scratch, &heap, ws, cfg, f, target, size, turned, &scale, &n_facets,
                                origin_phase, out->upper, &nearest);
        }
        if (status == S_NOT_FORCE_CLOSURE || status == S_OPTIMAL) break;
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

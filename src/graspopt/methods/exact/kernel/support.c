/* Support points of L1, L-infinity and weighted sets over pyramids and over exact cones (closed
 * forms), and the starting simplex of the loop. */
#include "kernel.h"

/* Each contact's wrenches by component (columns[(i p + k) m + j] = W[(i m + j) p + k]), so that
 * the support point's products u.w run over the generators side by side (each sum in the same
 * order as one row's: bit for bit the same scores). */
KERNEL_HIDDEN void wrench_columns(WrenchSet *S) {
    Py_ssize_t n = S->n, m = S->m, p = S->p;
    for (Py_ssize_t i = 0; i < n; i++)
        for (Py_ssize_t j = 0; j < m; j++)
            for (Py_ssize_t k = 0; k < p; k++) S->columns[(i * p + k) * m + j] = S->W[(i * m + j) * p + k];
}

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
 * positive (for L1 that is w*(u) itself; graspopt.core._support_function.SupportOracle.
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

/* -- exact cones (graspopt.core._support_function.SupportOracle.support_points) --------------------- */

/* Contact i's local components a = B_i^T u (normal, tangents[, torsion]) in `local`, its tangential
 * size |a_t| in `tangential`, and its score, the most it pushes along u with unit normal force:
 * a_n + mu |a_t| (+ gamma |a_tau| for a soft finger, whose torsion is bounded apart from the
 * tangential force: |tau_n| <= gamma f_n). */
static ALWAYS_INLINE double cone_score(const Py_ssize_t p, const WrenchSet *S, Py_ssize_t i, const double *u,
                                       double *local, double *tangential) {
    const double *B = S->basis + i * S->k * p;
    for (Py_ssize_t c = 0; c < S->k; c++) local[c] = dot(p, B + c * p, u);
    *tangential = hypot(local[1], local[2]);
    double score = local[0] + S->mu[i] * *tangential;
    if (S->k == 4) score += S->torsion[i] * fabs(local[3]);
    return score;
}

/* point += weight B_i f with contact i's maximiser on the section f_n = 1: the unit normal force, mu
 * along the unit tangential direction a_t / |a_t| (none when a_t = 0) and, for a soft finger, the
 * torsion gamma sign(a_tau). */
static ALWAYS_INLINE void add_cone_force(const Py_ssize_t p, const WrenchSet *S, Py_ssize_t i,
                                         const double *local, double tangential, double weight,
                                         double *point) {
    double f[4] = {1.0, 0.0, 0.0, 0.0};
    if (tangential > 0) f[1] = local[1] / tangential * S->mu[i], f[2] = local[2] / tangential * S->mu[i];
    if (S->k == 4) f[3] = S->torsion[i] * (local[3] > 0 ? 1.0 : local[3] < 0 ? -1.0 : 0.0);
    const double *B = S->basis + i * S->k * p;
    for (Py_ssize_t c = 0; c < S->k; c++) {
        double scaled = weight * f[c];
        for (Py_ssize_t q = 0; q < p; q++) point[q] += scaled * B[c * p + q];
    }
}

/* A support point w*(u) of an exact-cone set and h(u) = u.w*: for L1 the best contact's maximiser
 * (the first on ties) if its score is positive, else 0; for L-infinity and weighted sets the sum of
 * the maximisers of the contacts with a positive score, times their limits. (The starting simplex of
 * a curved set is built from the set's own support points, as the Python loop builds it: the
 * one-contact subset is the pyramids'.) */
static ALWAYS_INLINE double cone_support_impl(const Py_ssize_t p, const WrenchSet *S, const double *u,
                                              double *point) {
    double local[4], tangential, best_score = -INFINITY;
    Py_ssize_t best = -1;
    memset(point, 0, sizeof(double) * p);
    for (Py_ssize_t i = 0; i < S->n; i++) {
        double score = cone_score(p, S, i, u, local, &tangential);
        if (S->kind == SET_L1) {
            if (score > best_score) best_score = score, best = i;
            continue;
        }
        double limit = S->kind == SET_WEIGHTED ? S->limits[i] : 1.0;
        if (score > 0 && limit != 0.0) add_cone_force(p, S, i, local, tangential, limit, point);
    }
    if (S->kind == SET_L1 && best >= 0 && best_score > 0) {
        cone_score(p, S, best, u, local, &tangential);
        add_cone_force(p, S, best, local, tangential, 1.0, point);
    }
    double h = 0.0;
    for (Py_ssize_t k = 0; k < p; k++) h += u[k] * point[k];
    return h;
}

static double cone_support_6(const WrenchSet *S, const double *u, double *point) {
    return cone_support_impl(6, S, u, point);
}

KERNEL_HIDDEN double support_point(const WrenchSet *S, const double *u, double *point, int one_contact) {
    if (S->k) return S->p == 6 ? cone_support_6(S, u, point) : cone_support_impl(S->p, S, u, point);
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

KERNEL_HIDDEN double max_abs(const double *x, Py_ssize_t count) {
    double m = 0.0;
    for (Py_ssize_t k = 0; k < count; k++)
        if (fabs(x[k]) > m) m = fabs(x[k]);
    return m;
}

/* The starting simplex (p + 1 rows, 0 first) in scaled coordinates, of support points of the
 * one-contact subset W1 (which has W's span; of W itself for exact cones); 0 if W is degenerate (then `normal` is the
 * certificate, in the original coordinates). */
KERNEL_HIDDEN int starting_simplex(const WrenchSet *S, const double *metric, const Settings *cfg,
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

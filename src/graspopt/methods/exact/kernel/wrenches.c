/* The primitive wrenches and the scaling metric of a stack of grasps (graspopt.core._wrench,
 * graspopt.core._tolerances.scaling_metric: the same numbers to rounding). */
#include "kernel.h"

/* The default spatial tangents of a unit normal n (graspopt.core._contacts.tangent_basis): t1 the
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

/* One contact's wrench basis B (graspopt.core._wrench.contact_wrench_basis, transposed): k rows of p,
 * the wrench of each local force direction with its torque sqrt(lam) r x f -- the normal, then the
 * tangents -- and for a soft finger the twist (0, sqrt(lam) n). Returns k. */
static Py_ssize_t contact_basis(Py_ssize_t d, int contact, const double *r, const double *n,
                                const double *tangents, double root_lam, double B[4][6]) {
    Py_ssize_t k_count = contact == CONTACT_FRICTIONLESS ? 1 : d;
    double t[2][3];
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
    return k_count;
}

/* One contact's m primitive wrenches (graspopt.core._wrench.GraspStack.wrenches): the columns of
 * its wrench basis B combined with the generators e_j = (1, mu cos, mu sin [, +-gamma]) (planar:
 * (1, +-mu)), summed in the order of the basis columns; and B itself, as k rows of p, in `basis`
 * unless that is NULL. */
KERNEL_HIDDEN void contact_wrenches(Py_ssize_t d, int contact, Py_ssize_t edges, const double *r,
                             const double *n, const double *tangents, double mu, double gamma,
                             double root_lam, const double *cos_sin, double *out, double *basis) {
    Py_ssize_t p = d == 2 ? 3 : 6;
    double B[4][6] = {{0}};
    Py_ssize_t k_count = contact_basis(d, contact, r, n, tangents, root_lam, B);
    if (basis)
        for (Py_ssize_t k = 0; k < k_count; k++) memcpy(basis + k * p, B[k], sizeof(double) * p);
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
 * (graspopt.core._tolerances.scaling_metric and METRIC_SIZES).
 * Each part's largest |entry| is divided out before the squares, which then neither overflow nor
 * underflow (wrenches of 1e200 or 1e-200 have their true size). */
KERNEL_HIDDEN void wrench_metric(const double *W, Py_ssize_t rows, Py_ssize_t p, double *metric) {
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

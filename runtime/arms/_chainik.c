/* The kinematics of a serial arm (revolute and prismatic joints) in C: FK, and the damped
 * Gauss-Newton iteration of runtime/arms/ik_fast.py (FastIK._descend) with its pull to the
 * seed, so that a solve makes one call instead of a dozen numpy and pinocchio calls per step.
 *
 * A chain is a float64 buffer: n, then for each joint its placement in the previous joint's
 * frame (R row by row, 9; p, 3), its unit axis (3) and its kind (0 revolute, 1 prismatic),
 * then the flange's placement in the last joint's frame (12), the lower and upper limits (n
 * each) and the inverse squared joint weights (n).  Poses are 4x4 row-major float64 buffers.
 * No numpy headers: buffers through the buffer protocol.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

#define MAXJ 12

typedef struct {
    int n;
    double R[MAXJ][9], p[MAXJ][3], a[MAXJ][3];
    int prismatic[MAXJ];
    double FR[9], Fp[3];
    double lo[MAXJ], hi[MAXJ], winv[MAXJ];
} Chain;

/* The iteration's constants (ik_fast.py's). */
static double DONE = 1e-10, NEAR = 1e-2, PULL_TOL2 = 1e-10;
static int PULL_STEPS = 8, ITERATIONS = 60;

static int parse_chain(const double *b, Py_ssize_t len, Chain *c) {
    if (len < 1) return -1;
    int n = (int)b[0];
    if (n < 1 || n > MAXJ || len != 1 + 16 * n + 12 + 3 * n) return -1;
    c->n = n;
    const double *x = b + 1;
    for (int i = 0; i < n; i++, x += 16) {
        memcpy(c->R[i], x, 9 * sizeof(double));
        memcpy(c->p[i], x + 9, 3 * sizeof(double));
        memcpy(c->a[i], x + 12, 3 * sizeof(double));
        c->prismatic[i] = x[15] != 0.0;
    }
    memcpy(c->FR, x, 9 * sizeof(double));
    memcpy(c->Fp, x + 9, 3 * sizeof(double));
    x += 12;
    memcpy(c->lo, x, n * sizeof(double));
    memcpy(c->hi, x + n, n * sizeof(double));
    memcpy(c->winv, x + 2 * n, n * sizeof(double));
    return 0;
}

/* C = A B for 3x3 row-major; c = A b. */
static void mul33(const double *A, const double *B, double *C) {
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++)
            C[3 * i + j] = A[3 * i] * B[j] + A[3 * i + 1] * B[3 + j] + A[3 * i + 2] * B[6 + j];
}
static void mul3(const double *A, const double *b, double *c) {
    for (int i = 0; i < 3; i++) c[i] = A[3 * i] * b[0] + A[3 * i + 1] * b[1] + A[3 * i + 2] * b[2];
}

/* The flange's pose (R, p) at q; with z, o non-NULL each joint's axis and origin (world). */
static void fk(const Chain *c, const double *q, double *R, double *p, double (*z)[3],
               double (*o)[3]) {
    double Rc[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1}, pc[3] = {0, 0, 0}, T[9], t[3];
    for (int i = 0; i < c->n; i++) {
        /* the joint's frame: the placement after the previous one */
        mul3(Rc, c->p[i], t);
        pc[0] += t[0]; pc[1] += t[1]; pc[2] += t[2];
        mul33(Rc, c->R[i], T);
        memcpy(Rc, T, sizeof T);
        const double *a = c->a[i];
        double w[3];
        mul3(Rc, a, w);
        if (z) { memcpy(z[i], w, sizeof w); memcpy(o[i], pc, sizeof pc); }
        if (c->prismatic[i]) {
            pc[0] += q[i] * w[0]; pc[1] += q[i] * w[1]; pc[2] += q[i] * w[2];
        } else {
            /* Rc = Rc Rot(a, q) (Rodrigues in the joint's frame) */
            double s = sin(q[i]), k = 1.0 - cos(q[i]);
            double x = a[0], y = a[1], zz = a[2];
            double M[9] = {1 - k * (y * y + zz * zz), -s * zz + k * x * y, s * y + k * x * zz,
                           s * zz + k * x * y, 1 - k * (x * x + zz * zz), -s * x + k * y * zz,
                           -s * y + k * x * zz, s * x + k * y * zz, 1 - k * (x * x + y * y)};
            mul33(Rc, M, T);
            memcpy(Rc, T, sizeof T);
        }
    }
    mul3(Rc, c->Fp, t);
    p[0] = pc[0] + t[0]; p[1] = pc[1] + t[1]; p[2] = pc[2] + t[2];
    mul33(Rc, c->FR, R);
}

/* The rotation vector of R (row-major), exact near 0 and robust near π. */
static void log3(const double *R, double *w) {
    double vx = R[7] - R[5], vy = R[2] - R[6], vz = R[3] - R[1];
    double s = 0.5 * sqrt(vx * vx + vy * vy + vz * vz);
    double cth = 0.5 * (R[0] + R[4] + R[8] - 1.0);
    double th = atan2(s, cth);
    if (th < 1e-6) {                     /* θ/sin θ = 1 + θ²/6 */
        double f = 0.5 * (1.0 + th * th / 6.0);
        w[0] = f * vx; w[1] = f * vy; w[2] = f * vz;
        return;
    }
    if (th < M_PI - 1e-3) {
        double f = th / (2.0 * s);
        w[0] = f * vx; w[1] = f * vy; w[2] = f * vz;
        return;
    }
    /* near π: the axis from R + Rᵀ's largest diagonal, signed by the antisymmetric part */
    double B[9];
    double k = 1.0 - cth;
    for (int i = 0; i < 9; i++) B[i] = 0.5 * (R[i] + R[(i % 3) * 3 + i / 3]);
    int m = 0;
    if (B[4] > B[0]) m = 1;
    if (B[8] > B[3 * m + m]) m = 2;
    double ax[3];
    double d = sqrt(fmax((B[3 * m + m] - cth) / k, 0.0));
    if (d < 1e-12) { w[0] = w[1] = w[2] = 0.0; return; }
    for (int i = 0; i < 3; i++) ax[i] = (i == m) ? d : B[3 * m + i] / (k * d);
    double sg = ax[0] * vx + ax[1] * vy + ax[2] * vz;
    if (sg < 0) { ax[0] = -ax[0]; ax[1] = -ax[1]; ax[2] = -ax[2]; }
    double nrm = sqrt(ax[0] * ax[0] + ax[1] * ax[1] + ax[2] * ax[2]);
    w[0] = th * ax[0] / nrm; w[1] = th * ax[1] / nrm; w[2] = th * ax[2] / nrm;
}

/* The pose error and, if J, the Jacobian (6 x n) of the flange at q.  With `local`, as
 * pinocchio's log6(oMf⁻¹ Mt) and LOCAL frame Jacobian (rows [v; ω] in the flange's axes:
 * ik_fast.py's iteration); else e = [p_t − p; log(R_t Rᵀ)] in the world's axes (the
 * verification's).  Returns |e|. */
static double error_jac(const Chain *c, const double *q, const double *Tt, double *e,
                        double (*J)[MAXJ], int local) {
    double R[9], p[3], z[MAXJ][3], o[MAXJ][3];
    fk(c, q, R, p, J ? z : NULL, J ? o : NULL);
    double Rt[9] = {Tt[0], Tt[1], Tt[2], Tt[4], Tt[5], Tt[6], Tt[8], Tt[9], Tt[10]};
    double E[9], RT[9] = {R[0], R[3], R[6], R[1], R[4], R[7], R[2], R[5], R[8]};
    double d[3] = {Tt[3] - p[0], Tt[7] - p[1], Tt[11] - p[2]};
    if (local) {
        double pe[3], *w = e + 3;
        mul33(RT, Rt, E);
        mul3(RT, d, pe);
        log3(E, w);
        /* v = V⁻¹(ω) pe, V⁻¹ = I − ½[ω]× + k [ω]×², k = (1 − θ sin θ / (2 (1 − cos θ))) / θ² */
        double th2 = w[0] * w[0] + w[1] * w[1] + w[2] * w[2], th = sqrt(th2), k;
        if (th < 1e-4) k = 1.0 / 12.0 + th2 / 720.0;
        else k = (1.0 - th * sin(th) / (2.0 * (1.0 - cos(th)))) / th2;
        double wx[3] = {w[1] * pe[2] - w[2] * pe[1], w[2] * pe[0] - w[0] * pe[2],
                        w[0] * pe[1] - w[1] * pe[0]};
        double wwx[3] = {w[1] * wx[2] - w[2] * wx[1], w[2] * wx[0] - w[0] * wx[2],
                         w[0] * wx[1] - w[1] * wx[0]};
        for (int i = 0; i < 3; i++) e[i] = pe[i] - 0.5 * wx[i] + k * wwx[i];
    } else {
        mul33(Rt, RT, E);
        e[0] = d[0]; e[1] = d[1]; e[2] = d[2];
        log3(E, e + 3);
    }
    if (J) {
        for (int i = 0; i < c->n; i++) {
            const double *w = z[i];
            double jv[3], jw[3];
            if (c->prismatic[i]) {
                jv[0] = w[0]; jv[1] = w[1]; jv[2] = w[2];
                jw[0] = jw[1] = jw[2] = 0.0;
            } else {
                double rx = p[0] - o[i][0], ry = p[1] - o[i][1], rz = p[2] - o[i][2];
                jv[0] = w[1] * rz - w[2] * ry;
                jv[1] = w[2] * rx - w[0] * rz;
                jv[2] = w[0] * ry - w[1] * rx;
                jw[0] = w[0]; jw[1] = w[1]; jw[2] = w[2];
            }
            if (local) {
                double a[3], b[3];
                mul3(RT, jv, a);
                mul3(RT, jw, b);
                memcpy(jv, a, sizeof a);
                memcpy(jw, b, sizeof b);
            }
            J[0][i] = jv[0]; J[1][i] = jv[1]; J[2][i] = jv[2];
            J[3][i] = jw[0]; J[4][i] = jw[1]; J[5][i] = jw[2];
        }
    }
    double s = 0.0;
    for (int i = 0; i < 6; i++) s += e[i] * e[i];
    return sqrt(s);
}

/* Solve A y = b (m x m, m <= 6, symmetric positive definite, Cholesky; A is overwritten). */
static int chol_solve(double A[6][6], const double *b, double *y, int m) {
    for (int j = 0; j < m; j++) {
        double d = A[j][j];
        for (int k = 0; k < j; k++) d -= A[j][k] * A[j][k];
        if (!(d > 0.0)) return -1;
        d = sqrt(d);
        A[j][j] = d;
        for (int i = j + 1; i < m; i++) {
            double s = A[i][j];
            for (int k = 0; k < j; k++) s -= A[i][k] * A[j][k];
            A[i][j] = s / d;
        }
    }
    double t[6];
    for (int i = 0; i < m; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= A[i][k] * t[k];
        t[i] = s / A[i][i];
    }
    for (int i = m - 1; i >= 0; i--) {
        double s = t[i];
        for (int k = i + 1; k < m; k++) s -= A[k][i] * y[k];
        y[i] = s / A[i][i];
    }
    return 0;
}

/* A task: its error (m rows) and Jacobian at q; returns |e|. */
typedef struct {
    int m;
    double (*eval)(const Chain *c, const double *q, const void *task, double *e,
                   double (*J)[MAXJ]);
    const void *data;
} Task;

static double pose_task(const Chain *c, const double *q, const void *T, double *e,
                        double (*J)[MAXJ]) {
    return error_jac(c, q, (const double *)T, e, J, 1);
}

/* ik_fast.py's FastIK._descend: from start, pulled to seed once near (unless seed is NULL),
 * joints clipped to the limits if `limits`; gives up after `far` steps still far.  q is the
 * result; returns the pose error there. */
static double descend_task(const Chain *c, const Task *task, const double *start,
                           const double *seed, int limits, int far, double *q) {
    int n = c->n, rows = task->m;
    double winv[MAXJ], e[6], J[6][MAXJ], A[6][6], b[6], y[6], dq[MAXJ], d0[MAXJ];
    memcpy(winv, c->winv, n * sizeof(double));
    memcpy(q, start, n * sizeof(double));
    double err = INFINITY, lam_far = 1e-3, prev = INFINITY, pull = 1.0, prev_near = INFINITY;
    int settle = PULL_STEPS;
    for (int k = 0; k < ITERATIONS; k++) {
        err = task->eval(c, q, task->data, e, J);
        for (int i = 0; i < rows; i++)
            for (int j = 0; j <= i; j++) {
                double s = 0.0;
                for (int m = 0; m < n; m++) s += J[i][m] * winv[m] * J[j][m];
                A[i][j] = A[j][i] = s;
            }
        if (err > NEAR || !seed) {
            if (err < DONE || (k >= far && err > 10 * NEAR)) break;
            lam_far = err < prev ? lam_far * 0.5 : lam_far * 4.0;
            prev = err;
            for (int i = 0; i < rows; i++) A[i][i] += lam_far + 0.5 * err * err;
            if (chol_solve(A, e, y, rows)) return err;
            for (int m = 0; m < n; m++) {
                double s = 0.0;
                for (int i = 0; i < rows; i++) s += J[i][m] * y[i];
                dq[m] = winv[m] * s;
            }
        } else {
            if (err < DONE) {
                if (--settle < 0) break;
            } else if (err > prev_near) {
                pull *= 0.5;
            }
            prev_near = err;
            for (int m = 0; m < n; m++) d0[m] = pull * (seed[m] - q[m]);
            for (int i = 0; i < rows; i++) {
                double s = e[i];
                for (int m = 0; m < n; m++) s -= J[i][m] * d0[m];
                b[i] = s;
                A[i][i] += 1e-14;
            }
            if (chol_solve(A, b, y, rows)) return err;
            double step2 = 0.0;
            for (int m = 0; m < n; m++) {
                double s = 0.0;
                for (int i = 0; i < rows; i++) s += J[i][m] * y[i];
                dq[m] = d0[m] + winv[m] * s;
                step2 += dq[m] * dq[m];
            }
            if (err < DONE && step2 < PULL_TOL2) break;
        }
        int out = 0;
        for (int m = 0; m < n; m++) {
            q[m] += dq[m];
            if (limits && (q[m] < c->lo[m] || q[m] > c->hi[m])) out = 1;
        }
        if (out) {
            for (int m = 0; m < n; m++) {
                int held = 0;
                if (q[m] > c->hi[m]) { q[m] = c->hi[m]; held = 1; }
                else if (q[m] < c->lo[m]) { q[m] = c->lo[m]; held = 1; }
                /* near the pose, a joint at its limit is held there */
                if (held && err <= NEAR && seed) winv[m] = 0.0;
            }
        }
    }
    return err;
}

static double descend(const Chain *c, const double *Tt, const double *start, const double *seed,
                      int limits, int far, double *q) {
    Task t = {6, pose_task, Tt};
    return descend_task(c, &t, start, seed, limits, far, q);
}

/* --- The Franka arm's closed form for a given q7 (runtime/arms/fr3_ik.py's `solutions`,
 * the same arithmetic in the same order) ------------------------------------------------ */
#define D1 0.333
#define D3 0.316
#define D5 0.384
#define A4 0.0825
#define A5 (-0.0825)
#define A7 0.088
#define FLANGE 0.107
static double F_K, F_R, F_PHI;

static double wrap(double x) {
    if (-M_PI < x && x <= M_PI) return x;
    x = fmod(x + M_PI, 2 * M_PI);
    return x > 0 ? x - M_PI : x + M_PI;
}
/* x, or x moved by a turn, inside [lo, hi]; NAN if neither is. */
static double into(double x, double lo, double hi) {
    if (x < lo) { x += 2 * M_PI; return x <= hi ? x : NAN; }
    if (x > hi) { x -= 2 * M_PI; return x >= lo ? x : NAN; }
    return x;
}

/* Up to 8 solutions into out (7 each); returns how many. */
static int fr3_solutions(const double *R, const double *p, double q7, const double *lo,
                         const double *hi, double (*out)[7]) {
    double r00 = R[0], r01 = R[1], r02 = R[2], r10 = R[3], r11 = R[4], r12 = R[5], r20 = R[6],
           r21 = R[7], r22 = R[8];
    double c7 = cos(q7), s7 = sin(q7);
    double x6x = c7 * r00 - s7 * r01, x6y = c7 * r10 - s7 * r11, x6z = c7 * r20 - s7 * r21;
    double wx = p[0] - FLANGE * r02 - A7 * x6x;
    double wy = p[1] - FLANGE * r12 - A7 * x6y;
    double wz = p[2] - FLANGE * r22 - A7 * x6z;
    double y6x = -r02, y6y = -r12, y6z = -r22;
    double z6x = s7 * r00 + c7 * r01, z6y = s7 * r10 + c7 * r11, z6z = s7 * r20 + c7 * r21;
    double dx = -wx, dy = -wy, dz = D1 - wz;
    double vx = x6x * dx + x6y * dy + x6z * dz;
    double vy = y6x * dx + y6y * dy + y6z * dz;
    double vz = z6x * dx + z6y * dy + z6z * dz;
    double L2 = dx * dx + dy * dy + dz * dz;
    double c = (L2 - F_K) / F_R;
    int k = 0;
    if (c > 1.0 || c < -1.0) return 0;
    double a = acos(c);
    double h = hypot(vx, vy);
    if (h < 1e-12) return 0;
    double g6 = atan2(vy, vx);
    double q4s[2] = {F_PHI + a, F_PHI - a};
    for (int i4 = 0; i4 < (a > 0 ? 2 : 1); i4++) {
        double q4 = into(wrap(a > 0 ? q4s[i4] : F_PHI), lo[3], hi[3]);
        if (isnan(q4)) continue;
        double c4 = cos(q4), s4 = sin(q4);
        double ux = -A4 * c4 - D3 * s4, uy = A4 * s4 - D3 * c4, uz = 0.0;
        double wx5 = ux - A5, wy5 = -uz, wz5 = uy;
        double t = (wz5 - D5) / h;
        if (t > 1.0 || t < -1.0) continue;
        double b = asin(t);
        double ths[2] = {b, M_PI - b};
        for (int i6 = 0; i6 < 2; i6++) {
            double q6 = into(wrap(ths[i6] - g6), lo[5], hi[5]);
            if (isnan(q6)) continue;
            double c6 = cos(q6), s6 = sin(q6);
            double q5 = into(wrap(atan2(wy5, wx5) - atan2(-vz, c6 * vx - s6 * vy)), lo[4], hi[4]);
            if (isnan(q5)) continue;
            double c5 = cos(q5), s5 = sin(q5);
            double c4c5 = c4 * c5, s4c5 = s4 * c5;
            double a0 = c4c5 * c6 - s4 * s6, a1 = -c4c5 * s6 - s4 * c6, a2 = c4 * s5;
            double b0 = s5 * c6, b1 = -s5 * s6, b2 = -c5;
            double e0 = s4c5 * c6 + c4 * s6, e1 = -s4c5 * s6 + c4 * c6, e2 = s4 * s5;
            double cz = x6z * e0 + y6z * e1 + z6z * e2;
            cz = cz > 1.0 ? 1.0 : (cz < -1.0 ? -1.0 : cz);
            double q2 = acos(cz);
            if (q2 < 1e-9) continue;
            double q1 = atan2(x6y * e0 + y6y * e1 + z6y * e2, x6x * e0 + y6x * e1 + z6x * e2);
            double q3 = atan2(x6z * b0 + y6z * b1 + z6z * b2, -(x6z * a0 + y6z * a1 + z6z * a2));
            double sets[2][3] = {{q1, q2, q3}, {q1 + M_PI, -q2, q3 + M_PI}};
            for (int j = 0; j < 2; j++) {
                double Q1 = into(wrap(sets[j][0]), lo[0], hi[0]);
                if (isnan(Q1)) continue;
                double Q2 = into(sets[j][1], lo[1], hi[1]);
                if (isnan(Q2)) continue;
                double Q3 = into(wrap(sets[j][2]), lo[2], hi[2]);
                if (isnan(Q3)) continue;
                double *o = out[k++];
                o[0] = Q1; o[1] = Q2; o[2] = Q3; o[3] = q4; o[4] = q5; o[5] = q6; o[6] = q7;
            }
        }
    }
    return k;
}

static int floats(PyObject *seq, double *x, Py_ssize_t n) {
    PyObject *f = PySequence_Fast(seq, "expected a sequence of numbers");
    if (!f) return -1;
    if (PySequence_Fast_GET_SIZE(f) != n) {
        Py_DECREF(f);
        PyErr_SetString(PyExc_ValueError, "a sequence of the wrong length");
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        x[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(f, i));
        if (x[i] == -1.0 && PyErr_Occurred()) { Py_DECREF(f); return -1; }
    }
    Py_DECREF(f);
    return 0;
}

/* R (3 rows of 3, or 9 numbers), p, lo, hi (3, 7, 7 numbers) into r, p, lo, hi. */
static int pose_limits(PyObject *R, PyObject *P, PyObject *L, PyObject *H, double *r, double *p,
                       double *lo, double *hi) {
    PyObject *rows = PySequence_Fast(R, "R must be a sequence");
    if (!rows) return -1;
    int bad = 0;
    if (PySequence_Fast_GET_SIZE(rows) == 3) {
        for (int i = 0; i < 3 && !bad; i++)
            bad = floats(PySequence_Fast_GET_ITEM(rows, i), r + 3 * i, 3);
    } else {
        bad = floats(rows, r, 9);
    }
    Py_DECREF(rows);
    return bad || floats(P, p, 3) || floats(L, lo, 7) || floats(H, hi, 7) ? -1 : 0;
}

/* solutions(R, p, q7, lo, hi) as fr3_ik.solutions: R 3 rows of 3 (or 9 numbers), p, lo, hi
 * sequences; a list of lists of 7 floats. */
static PyObject *py_fr3_solutions(PyObject *mod, PyObject *args) {
    PyObject *R, *P, *L, *H;
    double q7, r[9], p[3], lo[7], hi[7], out[8][7];
    if (!PyArg_ParseTuple(args, "OOdOO", &R, &P, &q7, &L, &H)) return NULL;
    if (pose_limits(R, P, L, H, r, p, lo, hi)) return NULL;
    int k = fr3_solutions(r, p, q7, lo, hi, out);
    PyObject *list = PyList_New(k);
    if (!list) return NULL;
    for (int i = 0; i < k; i++) {
        PyObject *s = PyList_New(7);
        if (!s) { Py_DECREF(list); return NULL; }
        for (int j = 0; j < 7; j++) PyList_SET_ITEM(s, j, PyFloat_FromDouble(out[i][j]));
        PyList_SET_ITEM(list, i, s);
    }
    return list;
}

/* Of the k solutions in sols, the index of the nearest ``near`` (weighted by w2, the first
 * of equal ones: ik_fast.py's FrankaIK._pick, its sum in its order); -1 if there is none. */
static int fr3_pick(double (*sols)[7], int k, const double *near, const double *w2) {
    int best = -1;
    double best_d = INFINITY;
    for (int i = 0; i < k; i++) {
        double d = 0.0;
        for (int j = 0; j < 7; j++) {
            double x = sols[i][j] - near[j];
            d += w2[j] * x * x;
        }
        if (d < best_d) { best = i; best_d = d; }
    }
    return best;
}

/* The nearest ``near`` of fr3_solutions(r, p, q7, lo, hi) into out; 0 if there is none. */
static int fr3_nearest(const double *r, const double *p, double q7, const double *lo,
                       const double *hi, const double *near, const double *w2, double *out) {
    double sols[8][7];
    int k = fr3_solutions(r, p, q7, lo, hi, sols), best = fr3_pick(sols, k, near, w2);
    if (best < 0) return 0;
    memcpy(out, sols[best], 7 * sizeof(double));
    return 1;
}

/* fr3_nearest(R, p, q7, lo, hi, near, w2): of fr3_solutions(R, p, q7, lo, hi) the nearest
 * ``near`` (weighted by w2, the first of equal ones), as a list; None if there is none
 * (ik_fast.py's FrankaIK._pick of the solutions, in one call). */
static PyObject *py_fr3_nearest(PyObject *mod, PyObject *args) {
    PyObject *R, *P, *L, *H, *N, *W;
    double q7, r[9], p[3], lo[7], hi[7], near[7], w2[7], out[7];
    if (!PyArg_ParseTuple(args, "OOdOOOO", &R, &P, &q7, &L, &H, &N, &W)) return NULL;
    if (pose_limits(R, P, L, H, r, p, lo, hi) || floats(N, near, 7) || floats(W, w2, 7))
        return NULL;
    if (!fr3_nearest(r, p, q7, lo, hi, near, w2, out)) Py_RETURN_NONE;
    PyObject *sol = PyList_New(7);
    if (!sol) return NULL;
    for (int j = 0; j < 7; j++) PyList_SET_ITEM(sol, j, PyFloat_FromDouble(out[j]));
    return sol;
}

/* --- Touches (runtime/arms/touch_any.py) -------------------------------------------------
 * DrakeIK.solve_touch's first SNOPT program, cost for cost: Drake's PositionCost
 * |t(q) − P|² (the point `off` of the flange at P), AngleBetweenVectorsCost 1 − (R(q)u)·d,
 * and the QuadraticErrorCost Σ k_j (q_j − s_j)² pulling to the seed s, inside the joint
 * limits.  touch_min finds a local minimum by a projected Newton iteration on the exact
 * Hessian (the chain's second derivatives); touch_near goes from there onto an exact touch
 * (the tip at P, the pointer along d), which shows where the pointer's shaft is.  (SNOPT's own
 * path may end in another local minimum: the touch's joints stay SNOPT's.) */
typedef struct { double P[3], d[3], off[3], u[3], k[MAXJ], s[MAXJ]; } TouchCost;

static void cross3(const double *a, const double *b, double *c) {
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

/* The tip t and pointer a at q, and their first (and with H, second) derivatives; returns
 * the cost; g (n) and H (n x n) if non-NULL.  task: the cost without the pull. */
static double touch_eval(const Chain *c, const TouchCost *tc, const double *q, double *g,
                         double (*H)[MAXJ], double *task) {
    int n = c->n;
    double R[9], p[3], z[MAXJ][3], o[MAXJ][3], r[3], t[3], a[3], e[3];
    fk(c, q, R, p, z, o);
    mul3(R, tc->off, r);
    mul3(R, tc->u, a);
    for (int i = 0; i < 3; i++) { t[i] = p[i] + r[i]; e[i] = t[i] - tc->P[i]; }
    double f = e[0] * e[0] + e[1] * e[1] + e[2] * e[2]
               + (1.0 - (a[0] * tc->d[0] + a[1] * tc->d[1] + a[2] * tc->d[2]));
    if (task) *task = f;
    for (int j = 0; j < n; j++) f += tc->k[j] * (q[j] - tc->s[j]) * (q[j] - tc->s[j]);
    if (!g) return f;
    double Jt[MAXJ][3], Ja[MAXJ][3], lt[MAXJ][3];   /* lt: t − o_j */
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < 3; i++) lt[j][i] = t[i] - o[j][i];
        if (c->prismatic[j]) {
            memcpy(Jt[j], z[j], sizeof Jt[j]);
            Ja[j][0] = Ja[j][1] = Ja[j][2] = 0.0;
        } else {
            cross3(z[j], lt[j], Jt[j]);
            cross3(z[j], a, Ja[j]);
        }
        g[j] = 2.0 * (e[0] * Jt[j][0] + e[1] * Jt[j][1] + e[2] * Jt[j][2])
               - (tc->d[0] * Ja[j][0] + tc->d[1] * Ja[j][1] + tc->d[2] * Ja[j][2])
               + 2.0 * tc->k[j] * (q[j] - tc->s[j]);
    }
    if (!H) return f;
    for (int i = 0; i < n; i++)
        for (int j = i; j < n; j++) {
            double h = 2.0 * (Jt[i][0] * Jt[j][0] + Jt[i][1] * Jt[j][1] + Jt[i][2] * Jt[j][2]);
            if (!c->prismatic[i]) {
                /* i <= j: d²t/dq_i dq_j = z_i × ∂t/∂q_j (revolute i); d²a = z_i × ∂a/∂q_j */
                double tt[3], aa[3];
                cross3(z[i], Jt[j], tt);
                cross3(z[i], Ja[j], aa);
                h += 2.0 * (e[0] * tt[0] + e[1] * tt[1] + e[2] * tt[2])
                     - (tc->d[0] * aa[0] + tc->d[1] * aa[1] + tc->d[2] * aa[2]);
            }
            if (i == j) h += 2.0 * tc->k[i];
            H[i][j] = H[j][i] = h;
        }
    return f;
}

/* Solve (A + lam I) y = b, m x m (m <= MAXJ), by Cholesky; -1 if not positive definite. */
static int chol_n(double (*A)[MAXJ], double lam, const double *b, double *y, int m) {
    double L[MAXJ][MAXJ], t[MAXJ];
    for (int j = 0; j < m; j++) {
        double d = A[j][j] + lam;
        for (int k = 0; k < j; k++) d -= L[j][k] * L[j][k];
        if (!(d > 0.0)) return -1;
        d = sqrt(d);
        L[j][j] = d;
        for (int i = j + 1; i < m; i++) {
            double s = A[i][j];
            for (int k = 0; k < j; k++) s -= L[i][k] * L[j][k];
            L[i][j] = s / d;
        }
    }
    for (int i = 0; i < m; i++) {
        double s = b[i];
        for (int k = 0; k < i; k++) s -= L[i][k] * t[k];
        t[i] = s / L[i][i];
    }
    for (int i = m - 1; i >= 0; i--) {
        double s = t[i];
        for (int k = i + 1; k < m; k++) s -= L[k][i] * y[k];
        y[i] = s / L[i][i];
    }
    return 0;
}

#define TOUCH_STEPS 200

/* The cost's local minimum from start (clipped to the limits) into q: Newton steps on the
 * joints not held at a limit (a joint at a limit whose gradient pushes out of it is held),
 * the Hessian shifted until positive definite where it is not, a backtracking line search
 * along the clipped path.  Returns the steps taken, or -1 if it did not settle. */
static int touch_min(const Chain *c, const TouchCost *tc, const double *start, double *q,
                     double *task, int steps) {
    int n = c->n;
    double g[MAXJ], H[MAXJ][MAXJ], Hf[MAXJ][MAXJ], gf[MAXJ], y[MAXJ], dq[MAXJ], qn[MAXJ];
    int idx[MAXJ];
    for (int j = 0; j < n; j++) q[j] = start[j] < c->lo[j] ? c->lo[j] : (start[j] > c->hi[j] ? c->hi[j] : start[j]);
    double f = touch_eval(c, tc, q, g, H, task);
    for (int it = 0; it < steps; it++) {
        int m = 0;
        double gmax = 0.0;
        for (int j = 0; j < n; j++) {
            if ((q[j] <= c->lo[j] && g[j] > 0.0) || (q[j] >= c->hi[j] && g[j] < 0.0)) continue;
            idx[m++] = j;
            if (fabs(g[j]) > gmax) gmax = fabs(g[j]);
        }
        if (gmax < 1e-14) return it;
        for (int a = 0; a < m; a++) {
            gf[a] = -g[idx[a]];
            for (int b = 0; b < m; b++) Hf[a][b] = H[idx[a]][idx[b]];
        }
        double lam = 0.0;
        while (chol_n(Hf, lam, gf, y, m)) {
            lam = lam == 0.0 ? 1e-8 : lam * 10.0;
            if (lam > 1e8) return -1;
        }
        for (int j = 0; j < n; j++) dq[j] = 0.0;
        for (int a = 0; a < m; a++) dq[idx[a]] = y[a];
        double alpha = 1.0, fn = f, tn = 0.0;
        int ok = 0, moved = 0;
        for (int ls = 0; ls < 40; ls++) {
            double slope = 0.0;
            moved = 0;
            for (int j = 0; j < n; j++) {
                double x = q[j] + alpha * dq[j];
                x = x < c->lo[j] ? c->lo[j] : (x > c->hi[j] ? c->hi[j] : x);
                if (x != q[j]) moved = 1;
                qn[j] = x;
                slope += g[j] * (x - q[j]);
            }
            if (!moved) break;
            fn = touch_eval(c, tc, qn, NULL, NULL, &tn);
            if (fn <= f + 1e-4 * slope || (fn <= f && alpha < 1e-3)) { ok = 1; break; }
            alpha *= 0.5;
        }
        if (!moved) return it;                       /* the step is below rounding */
        if (!ok) return gmax < 1e-9 ? it : -1;       /* no descent: settled to rounding */
        memcpy(q, qn, n * sizeof(double));
        f = touch_eval(c, tc, q, g, H, task);
    }
    return -1;
}

/* DrakeIK.polish's steps on the chain: weighted minimum-norm Newton steps onto the pose Tt
 * (4x4), joints clipped to the limits, until the position and angle errors are both below
 * 1e-12 (at most `iters` steps); with `hold`, a joint once clipped is held at its limit after.
 * Returns 0, or -1 if a step could not be solved. */
static int pose_polish(const Chain *c, const double *Tt, double *q, int iters, int hold) {
    int n = c->n;
    double e[6], J[6][MAXJ], A[6][6], y[6], w[MAXJ];
    memcpy(w, c->winv, n * sizeof(double));
    for (int it = 0; it < iters; it++) {
        error_jac(c, q, Tt, e, J, 0);
        if (sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) < 1e-12
            && sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]) < 1e-12) break;
        for (int i = 0; i < 6; i++)
            for (int j = 0; j <= i; j++) {
                double s = 0.0;
                for (int m = 0; m < n; m++) s += J[i][m] * w[m] * J[j][m];
                A[i][j] = A[j][i] = s + (i == j ? 1e-14 : 0.0);
            }
        if (chol_solve(A, e, y, 6)) return -1;
        for (int m = 0; m < n; m++) {
            double s = 0.0;
            for (int i = 0; i < 6; i++) s += J[i][m] * y[i];
            q[m] += w[m] * s;
            if (q[m] < c->lo[m]) { q[m] = c->lo[m]; if (hold) w[m] = 0.0; }
            if (q[m] > c->hi[m]) { q[m] = c->hi[m]; if (hold) w[m] = 0.0; }
        }
    }
    return 0;
}

/* The touch's pose at q: the flange turned so that the pointer lies along d (the least
 * rotation, about R u × d), the tip at P (4x4 row-major into Tt). */
static void touch_pose(const Chain *c, const TouchCost *tc, const double *q, double *Tt) {
    double R[9], p[3], a[3], x[3], K[9], KK[9], M[9], Rm[9], off[3];
    fk(c, q, R, p, NULL, NULL);
    mul3(R, tc->u, a);
    cross3(a, tc->d, x);
    double s = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
    double cs = a[0] * tc->d[0] + a[1] * tc->d[1] + a[2] * tc->d[2];
    if (s > 1e-300) { x[0] /= s; x[1] /= s; x[2] /= s; }
    K[0] = 0; K[1] = -x[2]; K[2] = x[1]; K[3] = x[2]; K[4] = 0; K[5] = -x[0];
    K[6] = -x[1]; K[7] = x[0]; K[8] = 0;
    mul33(K, K, KK);
    for (int i = 0; i < 9; i++) M[i] = (i % 4 == 0 ? 1.0 : 0.0) + s * K[i] + (1.0 - cs) * KK[i];
    mul33(M, R, Rm);
    mul3(Rm, tc->off, off);
    for (int i = 0; i < 3; i++) {
        Tt[4 * i] = Rm[3 * i]; Tt[4 * i + 1] = Rm[3 * i + 1]; Tt[4 * i + 2] = Rm[3 * i + 2];
        Tt[4 * i + 3] = tc->P[i] - off[i];
    }
    Tt[12] = Tt[13] = Tt[14] = 0.0; Tt[15] = 1.0;
}

/* An exact touch near q1, without SNOPT (any one shows where the straight pointer's shaft is:
 * runtime/arms/touch_any.py): Gauss-Newton minimum-norm steps onto the task
 * (the tip at P, the pointer along d: 5 rows), then the polish onto the pose whose shaft is
 * turned onto d; a joint that reaches a limit is held there.  Returns the pose error left
 * (m + rad), INFINITY if a step failed. */
static double touch_near(const Chain *c, const TouchCost *tc, const double *q1, double *q) {
    int n = c->n;
    double R[9], p[3], z[MAXJ][3], o[MAXJ][3], r[3], t[3], a[3], e[5], J[6][MAXJ];
    double A[6][6], y[6], Tt[16], w[MAXJ];
    memcpy(q, q1, n * sizeof(double));
    for (int m = 0; m < n; m++) w[m] = 1.0;
    for (int it = 0; it < 30; it++) {
        fk(c, q, R, p, z, o);
        mul3(R, tc->off, r);
        mul3(R, tc->u, a);
        for (int i = 0; i < 3; i++) { t[i] = p[i] + r[i]; e[i] = tc->P[i] - t[i]; }
        double h[3] = {1.0, 0.0, 0.0}, b1[3], b2[3], x[3];
        if (fabs(a[0]) > 0.6) { h[0] = 0.0; h[1] = 1.0; }
        cross3(a, h, b1);
        double nb = sqrt(b1[0] * b1[0] + b1[1] * b1[1] + b1[2] * b1[2]);
        b1[0] /= nb; b1[1] /= nb; b1[2] /= nb;
        cross3(a, b1, b2);
        cross3(a, tc->d, x);
        double sn = sqrt(x[0] * x[0] + x[1] * x[1] + x[2] * x[2]);
        double cs = a[0] * tc->d[0] + a[1] * tc->d[1] + a[2] * tc->d[2];
        double fct = sn > 1e-300 ? atan2(sn, cs) / sn : 1.0;
        e[3] = fct * (b1[0] * x[0] + b1[1] * x[1] + b1[2] * x[2]);
        e[4] = fct * (b2[0] * x[0] + b2[1] * x[1] + b2[2] * x[2]);
        for (int j = 0; j < n; j++) {
            double jv[3], jw[3] = {0.0, 0.0, 0.0}, l[3] = {t[0] - o[j][0], t[1] - o[j][1], t[2] - o[j][2]};
            if (c->prismatic[j]) memcpy(jv, z[j], sizeof jv);
            else { cross3(z[j], l, jv); memcpy(jw, z[j], sizeof jw); }
            J[0][j] = jv[0]; J[1][j] = jv[1]; J[2][j] = jv[2];
            J[3][j] = b1[0] * jw[0] + b1[1] * jw[1] + b1[2] * jw[2];
            J[4][j] = b2[0] * jw[0] + b2[1] * jw[1] + b2[2] * jw[2];
        }
        double err = 0.0;
        for (int i = 0; i < 5; i++) err += e[i] * e[i];
        if (sqrt(err) < 1e-13) break;
        for (int i = 0; i < 5; i++)
            for (int j = 0; j <= i; j++) {
                double s = 0.0;
                for (int m = 0; m < n; m++) s += J[i][m] * w[m] * J[j][m];
                A[i][j] = A[j][i] = s + (i == j ? 1e-14 : 0.0);
            }
        if (chol_solve(A, e, y, 5)) return INFINITY;
        for (int m = 0; m < n; m++) {   /* a joint clipped to its limit is held there */
            double s = 0.0;
            for (int i = 0; i < 5; i++) s += J[i][m] * y[i];
            q[m] += w[m] * s;
            if (q[m] < c->lo[m]) { q[m] = c->lo[m]; w[m] = 0.0; }
            if (q[m] > c->hi[m]) { q[m] = c->hi[m]; w[m] = 0.0; }
        }
    }
    touch_pose(c, tc, q, Tt);
    if (pose_polish(c, Tt, q, 30, 1)) return INFINITY;
    double ee[6];
    error_jac(c, q, Tt, ee, NULL, 0);
    return sqrt(ee[0] * ee[0] + ee[1] * ee[1] + ee[2] * ee[2]) + sqrt(ee[3] * ee[3] + ee[4] * ee[4] + ee[5] * ee[5]);
}

/* --- Python --------------------------------------------------------------------------- */

typedef struct { Py_buffer b; int ok; } Buf;

static int get(PyObject *o, Buf *x, Py_ssize_t n, int writable) {
    x->ok = 0;
    if (PyObject_GetBuffer(o, &x->b, PyBUF_C_CONTIGUOUS | PyBUF_FORMAT | (writable ? PyBUF_WRITABLE : 0)))
        return -1;
    x->ok = 1;
    if (!x->b.format || strcmp(x->b.format, "d") != 0 || (n >= 0 && x->b.len != n * (Py_ssize_t)sizeof(double))) {
        PyErr_SetString(PyExc_ValueError, "expected a contiguous float64 buffer of the right size");
        return -1;
    }
    return 0;
}
static void rel(Buf *x) { if (x->ok) PyBuffer_Release(&x->b); }

static int chain_of(PyObject *o, Chain *c) {
    Buf b;
    if (get(o, &b, -1, 0)) { rel(&b); return -1; }
    int r = parse_chain((const double *)b.b.buf, b.b.len / (Py_ssize_t)sizeof(double), c);
    rel(&b);
    if (r) PyErr_SetString(PyExc_ValueError, "not a chain");
    return r;
}

/* A parsed chain, kept (parsing it each call would cost more than the call). */
typedef struct { PyObject_HEAD Chain c; } ChainObject;
static PyTypeObject ChainType;

static PyObject *chain_new(PyTypeObject *type, PyObject *args, PyObject *kw) {
    PyObject *o;
    if (!PyArg_ParseTuple(args, "O", &o)) return NULL;
    ChainObject *self = (ChainObject *)type->tp_alloc(type, 0);
    if (!self) return NULL;
    if (chain_of(o, &self->c)) { Py_DECREF(self); return NULL; }
    return (PyObject *)self;
}

/* descend(target, start, seed or None, limits, far, out) -> error */
static PyObject *chain_descend(ChainObject *self, PyObject *args) {
    PyObject *T, *S, *D, *O;
    int limits, far;
    if (!PyArg_ParseTuple(args, "OOOiiO", &T, &S, &D, &limits, &far, &O)) return NULL;
    int n = self->c.n;
    Buf bt, bs, bd, bo;
    bd.ok = 0;
    double err = 0.0;
    if (get(T, &bt, 16, 0) || get(S, &bs, n, 0) || (D != Py_None && get(D, &bd, n, 0))
        || get(O, &bo, n, 1)) {
        rel(&bt); rel(&bs); rel(&bd); rel(&bo);
        return NULL;
    }
    err = descend(&self->c, (const double *)bt.b.buf, (const double *)bs.b.buf,
                  D == Py_None ? NULL : (const double *)bd.b.buf, limits, far, (double *)bo.b.buf);
    rel(&bt); rel(&bs); rel(&bd); rel(&bo);
    return PyFloat_FromDouble(err);
}

/* errors(q, target) -> (position error, angle error): of our FK at q. */
static PyObject *chain_errors(ChainObject *self, PyObject *args) {
    PyObject *Q, *T;
    if (!PyArg_ParseTuple(args, "OO", &Q, &T)) return NULL;
    Buf bq, bt;
    bt.ok = 0;
    if (get(Q, &bq, self->c.n, 0) || get(T, &bt, 16, 0)) { rel(&bq); rel(&bt); return NULL; }
    double e[6];
    error_jac(&self->c, (const double *)bq.b.buf, (const double *)bt.b.buf, e, NULL, 0);
    rel(&bq); rel(&bt);
    return Py_BuildValue("(dd)", sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]),
                         sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]));
}

/* fk(q, out16) -> whether q is finite: the flange's pose at q into out (4x4 row-major). */
static PyObject *chain_fk(ChainObject *self, PyObject *args) {
    PyObject *Q, *O;
    if (!PyArg_ParseTuple(args, "OO", &Q, &O)) return NULL;
    Buf bq, bo;
    bo.ok = 0;
    if (get(Q, &bq, self->c.n, 0) || get(O, &bo, 16, 1)) { rel(&bq); rel(&bo); return NULL; }
    double R[9], p[3], *M = (double *)bo.b.buf, sum = 0.0;
    const double *q = (const double *)bq.b.buf;
    for (int i = 0; i < self->c.n; i++) sum += q[i];
    fk(&self->c, q, R, p, NULL, NULL);
    for (int i = 0; i < 3; i++) {
        M[4 * i] = R[3 * i]; M[4 * i + 1] = R[3 * i + 1]; M[4 * i + 2] = R[3 * i + 2];
        M[4 * i + 3] = p[i];
    }
    M[12] = M[13] = M[14] = 0.0; M[15] = 1.0;
    rel(&bq); rel(&bo);
    return PyBool_FromLong(isfinite(sum));
}

/* quick(target, seed, far, out, pos_tol, rot_tol) -> 1, 0 or -1: the common case of a solve
 * in one call.  -1 if the arguments are not of the common kind (the target not a finite
 * rigid transform to 1e-12, as an FK makes it; bottom row 0 0 0 1; the seed not finite):
 * nothing done (the general path re-orthonormalises such a target).  Else
 * the seed clipped to the limits, the iteration from it pulled to it, and 1 if its answer
 * (in out) is verified: error below 1e-9, every joint within 1e-12 of its limits, FK within
 * pos_tol and rot_tol of the target; 0 if not. */
static PyObject *chain_quick(ChainObject *self, PyObject *args) {
    PyObject *T, *S, *O;
    int far;
    double pos_tol, rot_tol;
    if (!PyArg_ParseTuple(args, "OOiOdd", &T, &S, &far, &O, &pos_tol, &rot_tol)) return NULL;
    const Chain *c = &self->c;
    int n = c->n, r = -1;
    Buf bt, bs, bo;
    bs.ok = bo.ok = 0;
    if (get(T, &bt, 16, 0) || get(S, &bs, n, 0) || get(O, &bo, n, 1)) {
        rel(&bt); rel(&bs); rel(&bo);
        return NULL;
    }
    const double *M = (const double *)bt.b.buf, *sd = (const double *)bs.b.buf;
    double *q = (double *)bo.b.buf, seed[MAXJ], e[6];
    double sum = 0.0;
    for (int i = 0; i < 12; i++) sum += M[i];
    for (int i = 0; i < n; i++) sum += sd[i];
    if (M[12] != 0.0 || M[13] != 0.0 || M[14] != 0.0 || M[15] != 1.0 || !isfinite(sum)) goto done;
    {
        double a = M[0], b = M[1], cc = M[2], d = M[4], ee = M[5], f = M[6], g = M[8], h = M[9],
               i = M[10];
        double off = fmax(fmax(fabs(a * a + d * d + g * g - 1.0), fabs(b * b + ee * ee + h * h - 1.0)),
                          fmax(fabs(cc * cc + f * f + i * i - 1.0), fabs(a * b + d * ee + g * h)));
        off = fmax(off, fmax(fabs(a * cc + d * f + g * i), fabs(b * cc + ee * f + h * i)));
        if (!(off <= 1e-12) || !(a * (ee * i - f * h) - b * (d * i - f * g) + cc * (d * h - ee * g) > 0))
            goto done;
    }
    for (int m = 0; m < n; m++) seed[m] = sd[m] < c->lo[m] ? c->lo[m] : (sd[m] > c->hi[m] ? c->hi[m] : sd[m]);
    r = 0;
    if (!(descend(c, M, seed, seed, 1, far, q) < 1e-9)) goto done;
    for (int m = 0; m < n; m++)
        if (!(q[m] >= c->lo[m] - 1e-12 && q[m] <= c->hi[m] + 1e-12)) goto done;
    error_jac(c, q, M, e, NULL, 0);
    if (sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) <= pos_tol
        && sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]) <= rot_tol)
        r = 1;
done:
    rel(&bt); rel(&bs); rel(&bo);
    return PyLong_FromLong(r);
}

/* The least weighted step from q that the Jacobian at q says reaches the target (1e-14 of
 * damping) into dq: 0, or -1 if it cannot say. */
static int least_step(const Chain *c, const double *Tt, const double *q, double *dq) {
    int n = c->n;
    double e[6], J[6][MAXJ], A[6][6], y[6];
    error_jac(c, q, Tt, e, J, 1);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j <= i; j++) {
            double s = 0.0;
            for (int m = 0; m < n; m++) s += J[i][m] * c->winv[m] * J[j][m];
            A[i][j] = A[j][i] = s + (i == j ? 1e-14 : 0.0);
        }
    if (chol_solve(A, e, y, 6)) return -1;
    for (int m = 0; m < n; m++) {
        double s = 0.0;
        for (int i = 0; i < 6; i++) s += J[i][m] * y[i];
        dq[m] = c->winv[m] * s;
    }
    return 0;
}

/* The self-motion's direction x at q of a 7-joint chain (J x = 0, x7 = 1: J's first six
 * columns solved against the seventh, by Gaussian elimination with partial pivoting): 0, or
 * -1 at a singularity. */
static int null7(const Chain *c, const double *q, double *x) {
    double R[9], p[3], z[MAXJ][3], o[MAXJ][3], M[6][7];
    fk(c, q, R, p, z, o);
    for (int i = 0; i < 7; i++) {
        const double *w = z[i];
        if (c->prismatic[i]) {
            M[0][i] = w[0]; M[1][i] = w[1]; M[2][i] = w[2]; M[3][i] = M[4][i] = M[5][i] = 0.0;
        } else {
            double rx = p[0] - o[i][0], ry = p[1] - o[i][1], rz = p[2] - o[i][2];
            M[0][i] = w[1] * rz - w[2] * ry; M[1][i] = w[2] * rx - w[0] * rz;
            M[2][i] = w[0] * ry - w[1] * rx;
            M[3][i] = w[0]; M[4][i] = w[1]; M[5][i] = w[2];
        }
    }
    for (int i = 0; i < 6; i++) M[i][6] = -M[i][6];     /* the right-hand side */
    for (int k = 0; k < 6; k++) {
        int piv = k;
        for (int i = k + 1; i < 6; i++) if (fabs(M[i][k]) > fabs(M[piv][k])) piv = i;
        if (!(fabs(M[piv][k]) > 1e-300)) return -1;
        if (piv != k) for (int j = 0; j < 7; j++) { double t = M[k][j]; M[k][j] = M[piv][j]; M[piv][j] = t; }
        for (int i = k + 1; i < 6; i++) {
            double f = M[i][k] / M[k][k];
            for (int j = k; j < 7; j++) M[i][j] -= f * M[k][j];
        }
    }
    for (int i = 5; i >= 0; i--) {
        double s = M[i][6];
        for (int j = i + 1; j < 6; j++) s -= M[i][j] * x[j];
        x[i] = s / M[i][i];
    }
    x[6] = 1.0;
    return 0;
}

/* step(target, q, out) -> 0, or -1 if it cannot say: the least weighted step from q that
 * the Jacobian at q says reaches the target (1e-14 of damping), into out. */
static PyObject *chain_step(ChainObject *self, PyObject *args) {
    PyObject *T, *Q, *O;
    if (!PyArg_ParseTuple(args, "OOO", &T, &Q, &O)) return NULL;
    const Chain *c = &self->c;
    int n = c->n, r = -1;
    Buf bt, bq, bo;
    bq.ok = bo.ok = 0;
    if (get(T, &bt, 16, 0) || get(Q, &bq, n, 0) || get(O, &bo, n, 1)) {
        rel(&bt); rel(&bq); rel(&bo);
        return NULL;
    }
    r = least_step(c, (const double *)bt.b.buf, (const double *)bq.b.buf, (double *)bo.b.buf);
    rel(&bt); rel(&bq); rel(&bo);
    return PyLong_FromLong(r);
}

/* null(q, out) -> 0, or -1 at a singularity: the self-motion's direction n at q of a 7-joint
 * chain (J n = 0, n7 = 1: J's first six columns solved against the seventh, by Gaussian
 * elimination with partial pivoting). */
static PyObject *chain_null(ChainObject *self, PyObject *args) {
    PyObject *Q, *O;
    if (!PyArg_ParseTuple(args, "OO", &Q, &O)) return NULL;
    const Chain *c = &self->c;
    int n = c->n, r = -1;
    Buf bq, bo;
    bo.ok = 0;
    if (n != 7) { PyErr_SetString(PyExc_ValueError, "null() is for 7 joints"); return NULL; }
    if (get(Q, &bq, n, 0) || get(O, &bo, n, 1)) { rel(&bq); rel(&bo); return NULL; }
    r = null7(c, (const double *)bq.b.buf, (double *)bo.b.buf);
    rel(&bq); rel(&bo);
    return PyLong_FromLong(r);
}

/* --- The FR3's solution nearest the seed by its closed form ----------------------------
 * ik_fast.py's FrankaIK._closed, _along, _pick and _predict, transcribed: the same
 * floating-point operations in the same order (Python's floats are IEEE doubles; built
 * with -ffp-contract=off), so that it gives the same bits as the Python; min(max(x, lo), hi)
 * as Python's (lo > x ? lo : x, then hi < that ? hi : that). */
#define FR3_STEP7 1e-4
#define FR3_ENOUGH 1e-2

static double clamp_py(double x, double lo, double hi) {
    double m = lo > x ? lo : x;
    return hi < m ? hi : m;
}

/* fr3_ik._into with a flag: 0 where it gives None. */
static int into_py(double x, double lo, double hi, double *out) {
    double tau = 2 * M_PI;
    if (x < lo) { x += tau; *out = x; return x <= hi; }
    if (x > hi) { x -= tau; *out = x; return x >= lo; }
    *out = x;
    return 1;
}

/* FrankaIK._along: from the solution q (in place) along the self-motion to the one nearest s. */
static void fr3_along(const Chain *c, const double *r, const double *p, double *q,
                      const double *s, const double *lo, const double *hi, const double *w2,
                      double enough) {
    int have_last = 0;
    double last0 = 0.0, last1 = 0.0, n[7], q2[7];
    for (int it = 0; it < 8; it++) {
        if (null7(c, q, n)) break;
        double num = 0.0, den = 0.0;
        for (int i = 0; i < 7; i++) {
            num += w2[i] * (q[i] - s[i]) * n[i];
            den += w2[i] * n[i] * n[i];
        }
        double step = -num / den;
        if (have_last && num != last1) {
            double secant = -num * (q[6] - last0) / (num - last1);
            double ratio = secant / step;
            if (0.0 < ratio && ratio < 4.0) step = secant;
        }
        last0 = q[6]; last1 = num; have_last = 1;
        if (fabs(step) < FR3_STEP7) break;
        int found = 0;
        for (int j = 0; j < 3; j++) {
            double q7 = clamp_py(q[6] + step, lo[6], hi[6]);
            if (fr3_nearest(r, p, q7, lo, hi, q, w2, q2)) { found = 1; break; }
            step *= 0.5;
        }
        if (!found) break;
        if (fabs(q2[6] - q[6]) < 1e-12) break;
        memcpy(q, q2, 7 * sizeof(double));
        if (fabs(step) < enough) break;
    }
}

/* FrankaIK._closed: into out the solution nearest seed inside the limits (1), or 0.  Tt the
 * target in the world, TB in the arm's base (4x4 row-major each); w2 the squared weights;
 * grid the q7 of the grid over joint 7's range. */
static int fr3_closed(const Chain *c, const double *Tt, const double *TB, const double *seed,
                      const double *w2, const double *grid, int ngrid, double *out) {
    const double r[9] = {TB[0], TB[1], TB[2], TB[4], TB[5], TB[6], TB[8], TB[9], TB[10]};
    const double p[3] = {TB[3], TB[7], TB[11]};
    const double *lo = c->lo, *hi = c->hi, *s = seed;
    double dq[MAXJ], q[7], g7 = 0.0;
    /* _predict */
    int guess = least_step(c, Tt, seed, dq) == 0;
    if (guess) {
        g7 = clamp_py(seed[6] + dq[6], lo[6], hi[6]);
        double d2 = 0.0;
        for (int i = 0; i < 7; i++) d2 += dq[i] * dq[i] * w2[i];
        double length = sqrt(d2);
        if (fr3_nearest(r, p, g7, lo, hi, s, w2, q)) {
            double d = 0.0;
            for (int i = 0; i < 7; i++) {
                double x = q[i] - s[i];
                d += w2[i] * x * x;
            }
            volatile double two = 2.0;   /* Python's ** 2 is libm's pow: not folded to x * x */
            if (d <= pow(2.0 * length + 0.05, two)) {
                fr3_along(c, r, p, q, s, lo, hi, w2, FR3_ENOUGH);
                memcpy(out, q, 7 * sizeof(double));
                return 1;
            }
        }
    }
    /* the seed's branch without the limits (each angle within half a turn of the seed's) */
    double lo_s[7], hi_s[7], sols[26][7];
    for (int i = 0; i < 7; i++) { lo_s[i] = s[i] - M_PI; hi_s[i] = s[i] + M_PI; }
    lo_s[6] = lo[6]; hi_s[6] = hi[6];
    int k = fr3_solutions(r, p, s[6], lo_s, hi_s, sols);
    if (guess) k += fr3_solutions(r, p, g7, lo_s, hi_s, sols + k);
    int b = fr3_pick(sols, k, s, w2);
    if (b >= 0) {
        memcpy(q, sols[b], 7 * sizeof(double));
        fr3_along(c, r, p, q, s, lo_s, hi_s, w2, 0.0);
        int ok = 1;
        double v[7];
        for (int i = 0; i < 7; i++) ok &= into_py(q[i], lo[i], hi[i], &v[i]);
        if (ok) { memcpy(out, v, 7 * sizeof(double)); return 1; }
    }
    /* inside the limits: the seed's q7 and the grid */
    int m = 0;
    if (fr3_nearest(r, p, s[6], lo, hi, s, w2, sols[m])) m++;
    for (int g = 0; g < ngrid; g++)
        if (fr3_nearest(r, p, grid[g], lo, hi, s, w2, sols[m])) m++;
    b = fr3_pick(sols, m, s, w2);
    if (b < 0) return 0;
    memcpy(q, sols[b], 7 * sizeof(double));
    fr3_along(c, r, p, q, s, lo, hi, w2, 0.0);
    memcpy(out, q, 7 * sizeof(double));
    return 1;
}

/* fr3_closed(target, TB, seed, w2, grid, out) -> whether out holds FrankaIK._closed's answer
 * (7 joints; 25 at most in the grid). */
static PyObject *chain_fr3_closed(ChainObject *self, PyObject *args) {
    PyObject *T, *TBo, *S, *W, *G, *O;
    if (!PyArg_ParseTuple(args, "OOOOOO", &T, &TBo, &S, &W, &G, &O)) return NULL;
    const Chain *c = &self->c;
    if (c->n != 7) { PyErr_SetString(PyExc_ValueError, "fr3_closed() is for 7 joints"); return NULL; }
    Buf bt, btb, bs, bw, bg, bo;
    btb.ok = bs.ok = bw.ok = bg.ok = bo.ok = 0;
    int r = 0;
    if (get(T, &bt, 16, 0) || get(TBo, &btb, 16, 0) || get(S, &bs, 7, 0) || get(W, &bw, 7, 0)
        || get(G, &bg, -1, 0) || get(O, &bo, 7, 1)) {
        rel(&bt); rel(&btb); rel(&bs); rel(&bw); rel(&bg); rel(&bo);
        return NULL;
    }
    Py_ssize_t ng = bg.b.len / (Py_ssize_t)sizeof(double);
    if (ng > 25) {
        PyErr_SetString(PyExc_ValueError, "fr3_closed(): at most 25 grid points");
        r = -1;
    } else {
        r = fr3_closed(c, (const double *)bt.b.buf, (const double *)btb.b.buf,
                       (const double *)bs.b.buf, (const double *)bw.b.buf,
                       (const double *)bg.b.buf, (int)ng, (double *)bo.b.buf);
    }
    rel(&bt); rel(&btb); rel(&bs); rel(&bw); rel(&bg); rel(&bo);
    return r < 0 ? NULL : PyBool_FromLong(r);
}

/* verified(q, target, pos_tol, rot_tol): every joint within 1e-12 of its limits, the FK
 * within the tolerances of the target (world axes). */
static int verified(const Chain *c, const double *q, const double *Tt, double pos_tol,
                    double rot_tol) {
    double e[6];
    for (int m = 0; m < c->n; m++)
        if (!(q[m] >= c->lo[m] - 1e-12 && q[m] <= c->hi[m] + 1e-12)) return 0;
    error_jac(c, q, Tt, e, NULL, 0);
    return sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) <= pos_tol
           && sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]) <= rot_tol;
}

/* --- Restarts from the stored samples nearest the target and the seed ------------------ */

/* restarts_near(target, seed, table_q, table_pose, k, starts, out, best, pos_tol, rot_tol,
 * far, rho2, beta) -> (k, least error): FastIK.solve's restarts from the `k` rows of table_q
 * (joints inside the limits) of least
 *     |p - p_t|² + rho2 (3 - tr(R_tᵀ R)) + beta Σ w² (q - seed)²
 * (table_pose: each row's flange pose, R row by row then p, 12 numbers), least first, then
 * from the rows of `starts`: the iteration from each without the pull (Levenberg-Marquardt,
 * given up after `far` steps still far), the first verified answer (error below 1e-9) into
 * out and its number (1, 2, …) returned; -1 if none (`best` then holds the joints of the
 * least error; out and best may be one buffer).  The seed is clipped to the limits.  A sample near the target pose converges in a few steps where a random one
 * mostly does not, and one near the seed ends near it. */
#define MAXK 32
static PyObject *chain_restarts_near(ChainObject *self, PyObject *args) {
    PyObject *T, *S, *TQ, *TP, *St, *O, *B;
    double pos_tol, rot_tol, rho2, beta;
    int far, kk;
    if (!PyArg_ParseTuple(args, "OOOOiOOOddidd", &T, &S, &TQ, &TP, &kk, &St, &O, &B, &pos_tol,
                          &rot_tol, &far, &rho2, &beta))
        return NULL;
    const Chain *c = &self->c;
    int n = c->n, r = -1;
    Buf bt, bs, btq, btp, bst, bo, bb;
    bs.ok = btq.ok = btp.ok = bst.ok = bo.ok = bb.ok = 0;
    if (get(T, &bt, 16, 0) || get(S, &bs, n, 0) || get(TQ, &btq, -1, 0) || get(TP, &btp, -1, 0)
        || get(St, &bst, -1, 0) || get(O, &bo, n, 1) || get(B, &bb, n, 1)) {
        rel(&bt); rel(&bs); rel(&btq); rel(&btp); rel(&bst); rel(&bo); rel(&bb);
        return NULL;
    }
    const double *Tt = (const double *)bt.b.buf, *sd = (const double *)bs.b.buf,
                 *tq = (const double *)btq.b.buf, *tp = (const double *)btp.b.buf,
                 *st = (const double *)bst.b.buf;
    double *q = (double *)bo.b.buf, *best = (double *)bb.b.buf, q1[MAXJ], besterr = INFINITY,
           w2[MAXJ], seed[MAXJ];
    for (int j = 0; j < n; j++)   /* (the seed clipped to the limits) */
        seed[j] = sd[j] < c->lo[j] ? c->lo[j] : (sd[j] > c->hi[j] ? c->hi[j] : sd[j]);
    Py_ssize_t nt = btq.b.len / (Py_ssize_t)(n * sizeof(double));
    Py_ssize_t np_ = btp.b.len / (Py_ssize_t)(12 * sizeof(double));
    Py_ssize_t m = bst.b.len / (Py_ssize_t)(n * sizeof(double));
    if (np_ < nt) nt = np_;
    if (kk > MAXK) kk = MAXK;
    if (kk < 0) kk = 0;
    for (int j = 0; j < n; j++) w2[j] = 1.0 / c->winv[j];
    /* the kk least rows, least first (insertion into a short sorted list; the first of
     * equal ones first) */
    Py_ssize_t idx[MAXK];
    double dist[MAXK];
    int have = 0;
    const double Rt[9] = {Tt[0], Tt[1], Tt[2], Tt[4], Tt[5], Tt[6], Tt[8], Tt[9], Tt[10]};
    for (Py_ssize_t i = 0; i < nt && kk > 0; i++) {
        const double *P = tp + 12 * i, *Q = tq + n * i;
        double dx = P[9] - Tt[3], dy = P[10] - Tt[7], dz = P[11] - Tt[11], tr = 0.0, jd = 0.0;
        for (int j = 0; j < 9; j++) tr += P[j] * Rt[j];
        for (int j = 0; j < n; j++) jd += w2[j] * (Q[j] - seed[j]) * (Q[j] - seed[j]);
        double dd = dx * dx + dy * dy + dz * dz + rho2 * (3.0 - tr) + beta * jd;
        if (have == kk && !(dd < dist[kk - 1])) continue;
        int j = have < kk ? have++ : kk - 1;
        while (j > 0 && dist[j - 1] > dd) { dist[j] = dist[j - 1]; idx[j] = idx[j - 1]; j--; }
        dist[j] = dd; idx[j] = i;
    }
    for (Py_ssize_t k = 0; k < have + m; k++) {
        const double *start = k < have ? tq + idx[k] * n : st + (k - have) * n;
        double err = descend(c, Tt, start, NULL, 1, far, q1);
        if (err < 1e-9 && verified(c, q1, Tt, pos_tol, rot_tol)) {
            memcpy(q, q1, n * sizeof(double));
            r = (int)k + 1;
            break;
        }
        if (err < besterr) { besterr = err; memcpy(best, q1, n * sizeof(double)); }
    }
    rel(&bt); rel(&bs); rel(&btq); rel(&btp); rel(&bst); rel(&bo); rel(&bb);
    return Py_BuildValue("(id)", r, besterr);
}

/* The touch's cost from Python's buffers: point, d, offset (3 each), pull k, seed (n). */
static int touch_cost(const Chain *c, PyObject *Pt, PyObject *D, PyObject *Of, PyObject *K,
                      PyObject *S, TouchCost *tc) {
    Buf b[5];
    PyObject *o[5] = {Pt, D, Of, K, S};
    Py_ssize_t len[5] = {3, 3, 3, c->n, c->n};
    int bad = 0;
    for (int i = 0; i < 5; i++) b[i].ok = 0;
    for (int i = 0; i < 5 && !bad; i++) bad = get(o[i], &b[i], len[i], 0);
    if (!bad) {
        memcpy(tc->P, b[0].b.buf, sizeof tc->P);
        memcpy(tc->d, b[1].b.buf, sizeof tc->d);
        memcpy(tc->off, b[2].b.buf, sizeof tc->off);
        memcpy(tc->k, b[3].b.buf, c->n * sizeof(double));
        memcpy(tc->s, b[4].b.buf, c->n * sizeof(double));
        double L = sqrt(tc->off[0] * tc->off[0] + tc->off[1] * tc->off[1] + tc->off[2] * tc->off[2]);
        if (L > 1e-9) { tc->u[0] = tc->off[0] / L; tc->u[1] = tc->off[1] / L; tc->u[2] = tc->off[2] / L; }
        else { tc->u[0] = 0.0; tc->u[1] = 0.0; tc->u[2] = 1.0; }
    }
    for (int i = 0; i < 5; i++) rel(&b[i]);
    return bad;
}

/* touch_min(point, d, offset, k, seed, start, out) -> (steps or -1, the task's cost at out) */
static PyObject *chain_touch_min(ChainObject *self, PyObject *args) {
    PyObject *Pt, *D, *Of, *K, *S, *St, *O;
    int steps = TOUCH_STEPS;
    if (!PyArg_ParseTuple(args, "OOOOOOO|i", &Pt, &D, &Of, &K, &S, &St, &O, &steps)) return NULL;
    TouchCost tc;
    if (touch_cost(&self->c, Pt, D, Of, K, S, &tc)) return NULL;
    Buf bs, bo;
    bo.ok = 0;
    if (get(St, &bs, self->c.n, 0) || get(O, &bo, self->c.n, 1)) { rel(&bs); rel(&bo); return NULL; }
    double task = INFINITY;
    int r = touch_min(&self->c, &tc, (const double *)bs.b.buf, (double *)bo.b.buf, &task, steps);
    rel(&bs); rel(&bo);
    return Py_BuildValue("(id)", r, task);
}

/* touch_near(point, d, offset, q1, out) -> the tip's error plus the pointer's at out */
static PyObject *chain_touch_near(ChainObject *self, PyObject *args) {
    PyObject *Pt, *D, *Of, *Q, *O;
    if (!PyArg_ParseTuple(args, "OOOOO", &Pt, &D, &Of, &Q, &O)) return NULL;
    TouchCost tc;
    if (touch_cost(&self->c, Pt, D, Of, Q, Q, &tc)) return NULL;
    Buf bq, bo;
    bo.ok = 0;
    if (get(Q, &bq, self->c.n, 0) || get(O, &bo, self->c.n, 1)) { rel(&bq); rel(&bo); return NULL; }
    double r = touch_near(&self->c, &tc, (const double *)bq.b.buf, (double *)bo.b.buf);
    rel(&bq); rel(&bo);
    return PyFloat_FromDouble(r);
}

/* reach(out3) -> r: the first joint's origin (world) into out, and r, a bound on how far the
 * flange's origin can be from it (the lengths of the links after it, the flange's offset, and
 * each prismatic joint's longest travel): no configuration puts the flange farther. */
static PyObject *chain_reach(ChainObject *self, PyObject *args) {
    PyObject *O;
    if (!PyArg_ParseTuple(args, "O", &O)) return NULL;
    Buf bo;
    if (get(O, &bo, 3, 1)) { rel(&bo); return NULL; }
    const Chain *c = &self->c;
    double *o = (double *)bo.b.buf, r = 0.0;
    memcpy(o, c->p[0], 3 * sizeof(double));
    for (int i = 0; i < c->n; i++) {
        if (i > 0) r += sqrt(c->p[i][0] * c->p[i][0] + c->p[i][1] * c->p[i][1] + c->p[i][2] * c->p[i][2]);
        if (c->prismatic[i]) r += fmax(fabs(c->lo[i]), fabs(c->hi[i]));
    }
    r += sqrt(c->Fp[0] * c->Fp[0] + c->Fp[1] * c->Fp[1] + c->Fp[2] * c->Fp[2]);
    rel(&bo);
    return PyFloat_FromDouble(r);
}

static PyMethodDef chain_methods[] = {
    {"reach", (PyCFunction)chain_reach, METH_VARARGS,
     "reach(out3) -> r: the first joint's origin into out; the flange is never farther from it"},
    {"touch_min", (PyCFunction)chain_touch_min, METH_VARARGS,
     "touch_min(point, d, offset, k, seed, start, out[, steps]) -> (steps or -1, the task's cost)"},
    {"touch_near", (PyCFunction)chain_touch_near, METH_VARARGS,
     "touch_near(point, d, offset, q1, out) -> the error left at out"},
    {"restarts_near", (PyCFunction)chain_restarts_near, METH_VARARGS,
     "restarts_near(target, seed, table_q, table_pose, k, starts, out, best, pos_tol, rot_tol, far, rho2, beta) -> (k, least error)"},
    {"fr3_closed", (PyCFunction)chain_fr3_closed, METH_VARARGS,
     "fr3_closed(target, TB, seed, w2, grid, out) -> whether out holds FrankaIK._closed's answer"},
    {"null", (PyCFunction)chain_null, METH_VARARGS,
     "null(q, out) -> 0 (the self-motion's direction, n7 = 1, in out) or -1"},
    {"step", (PyCFunction)chain_step, METH_VARARGS,
     "step(target, q, out) -> 0 (the least weighted step to the target in out), -1"},
    {"quick", (PyCFunction)chain_quick, METH_VARARGS,
     "quick(target, seed, far, out, pos_tol, rot_tol) -> 1 solved, 0 not, -1 not the common kind"},
    {"descend", (PyCFunction)chain_descend, METH_VARARGS,
     "descend(target, start, seed or None, limits, far, out) -> the pose error at out"},
    {"errors", (PyCFunction)chain_errors, METH_VARARGS,
     "errors(q, target) -> (position error m, angle error rad)"},
    {"fk", (PyCFunction)chain_fk, METH_VARARGS,
     "fk(q, out) -> whether q is finite: the flange's pose at q into out, 4x4"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject ChainType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "pointing.runtime.arms._chainik.Chain",
    .tp_basicsize = sizeof(ChainObject),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "A serial chain's kinematics (runtime/arms/_chainik.c)",
    .tp_methods = chain_methods,
    .tp_new = chain_new,
};

static PyMethodDef module_methods[] = {
    {"fr3_nearest", py_fr3_nearest, METH_VARARGS,
     "fr3_nearest(R, p, q7, lo, hi, near, w2): the nearest of fr3_solutions, or None"},
    {"fr3_solutions", py_fr3_solutions, METH_VARARGS,
     "fr3_solutions(R, p, q7, lo, hi): runtime/arms/fr3_ik.py's solutions, compiled"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module = {PyModuleDef_HEAD_INIT, "_chainik",
                                    "A serial arm's FK and damped Gauss-Newton IK in C", -1,
                                    module_methods};

PyMODINIT_FUNC PyInit__chainik(void) {
    if (PyType_Ready(&ChainType) < 0) return NULL;
    {   /* fr3_ik.py's constants, computed as it computes them */
        F_K = 2 * A4 * A4 + D5 * D5 + D3 * D3;
        double P = 2 * D3 * D5 - 2 * A4 * A4, Q = -2 * A4 * (D5 + D3);
        F_R = hypot(P, Q);
        F_PHI = atan2(Q, P);
    }
    PyObject *m = PyModule_Create(&module);
    if (!m) return NULL;
    Py_INCREF(&ChainType);
    if (PyModule_AddObject(m, "Chain", (PyObject *)&ChainType) < 0) {
        Py_DECREF(&ChainType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}

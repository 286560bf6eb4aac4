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

/* fr3_nearest(R, p, q7, lo, hi, near, w2): of fr3_solutions(R, p, q7, lo, hi) the nearest
 * ``near`` (weighted by w2, the first of equal ones), as a list; None if there is none
 * (ik_fast.py's FrankaIK._pick of the solutions, in one call). */
static PyObject *py_fr3_nearest(PyObject *mod, PyObject *args) {
    PyObject *R, *P, *L, *H, *N, *W;
    double q7, r[9], p[3], lo[7], hi[7], near[7], w2[7], out[8][7];
    if (!PyArg_ParseTuple(args, "OOdOOOO", &R, &P, &q7, &L, &H, &N, &W)) return NULL;
    if (pose_limits(R, P, L, H, r, p, lo, hi) || floats(N, near, 7) || floats(W, w2, 7))
        return NULL;
    int k = fr3_solutions(r, p, q7, lo, hi, out), best = -1;
    double best_d = INFINITY;
    for (int i = 0; i < k; i++) {
        double d = 0.0;
        for (int j = 0; j < 7; j++) {
            double x = out[i][j] - near[j];
            d += w2[j] * x * x;
        }
        if (d < best_d) { best = i; best_d = d; }
    }
    if (best < 0) Py_RETURN_NONE;
    PyObject *sol = PyList_New(7);
    if (!sol) return NULL;
    for (int j = 0; j < 7; j++) PyList_SET_ITEM(sol, j, PyFloat_FromDouble(out[best][j]));
    return sol;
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
    double e[6], J[6][MAXJ], A[6][6], y[6], *dq = (double *)bo.b.buf;
    error_jac(c, (const double *)bq.b.buf, (const double *)bt.b.buf, e, J, 1);
    for (int i = 0; i < 6; i++)
        for (int j = 0; j <= i; j++) {
            double s = 0.0;
            for (int m = 0; m < n; m++) s += J[i][m] * c->winv[m] * J[j][m];
            A[i][j] = A[j][i] = s + (i == j ? 1e-14 : 0.0);
        }
    if (!chol_solve(A, e, y, 6)) {
        for (int m = 0; m < n; m++) {
            double s = 0.0;
            for (int i = 0; i < 6; i++) s += J[i][m] * y[i];
            dq[m] = c->winv[m] * s;
        }
        r = 0;
    }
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
    double R[9], p[3], z[MAXJ][3], o[MAXJ][3], M[6][7], *x = (double *)bo.b.buf;
    fk(c, (const double *)bq.b.buf, R, p, z, o);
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
        if (!(fabs(M[piv][k]) > 1e-300)) goto done;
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
    r = 0;
done:
    rel(&bq); rel(&bo);
    return PyLong_FromLong(r);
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

static PyMethodDef chain_methods[] = {
    {"restarts_near", (PyCFunction)chain_restarts_near, METH_VARARGS,
     "restarts_near(target, seed, table_q, table_pose, k, starts, out, best, pos_tol, rot_tol, far, rho2, beta) -> (k, least error)"},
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

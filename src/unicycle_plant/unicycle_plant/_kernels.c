/*
 * Compiled hot path of the linear plant (issue 13 item 3): the same floating-point
 * operations, in the same order, as the Python reference code they replace, so the
 * results are bit-identical (test/test_kernels.py pins it on random inputs and on whole
 * closed-loop runs).
 *
 *   linear_advance  -- LinearizedDynamics.advance (unicycle_plant/dynamics.py): one RK4
 *                      segment of the linearized rigid body
 *   linear_substep, nonlinear_substep
 *                   -- Plant._substep (unicycle_plant/plant.py) with a Coulomb tire and a
 *                      constant-level drive train, one loop for both models: the mode
 *                      selection of YawAxisFriction.select (unicycle_plant/friction.py) with
 *                      the model's hold_torques (nonlinear: the generated constrained),
 *                      the segments and the zero-slip events of one sub-step
 *   filter_substep  -- SensorSuite.substep's filter update (unicycle_plant/sensors.py):
 *                      the seven 2nd-order anti-aliasing filters, one sub-step
 *   threebody_rk4   -- the nonlinear model's RK4 step (unicycle_model/threebody_generated
 *                      rk4), translated from its syntax tree into _threebody_rk4.h by
 *                      unicycle_plant/kernels_codegen.py
 *
 * Built without contraction into fused multiply-adds and without the sin/cos -> sincos
 * rewrite (setup.py: -ffp-contract=off, -fno-builtin-*): every product and sum is
 * rounded as CPython rounds it, and sin/cos are the libm calls that math.sin/math.cos
 * make.  An infinite sin/cos argument raises ValueError("math domain error"), as
 * math.cos does.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <string.h>

static int
get_doubles(PyObject *seq, double *out, Py_ssize_t n, const char *what)
{
    if (!PyTuple_Check(seq) || PyTuple_GET_SIZE(seq) != n) {
        PyErr_Format(PyExc_TypeError, "%s: expected a tuple of %zd floats", what, n);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        double v = PyFloat_AsDouble(PyTuple_GET_ITEM(seq, i));
        if (v == -1.0 && PyErr_Occurred())
            return -1;
        out[i] = v;
    }
    return 0;
}

#define KERNEL_ZERO_DIVISION 1
#define KERNEL_DOMAIN 2

/* CPython's float division and math.sin/math.cos, with their errors as codes */
static inline double
pdiv(double a, double b, int *err)
{
    if (b == 0.0 && !*err)
        *err = KERNEL_ZERO_DIVISION;
    return a / b;
}

static inline double
psin(double x, int *err)
{
    if (isinf(x) && !*err)
        *err = KERNEL_DOMAIN;
    return sin(x);
}

static inline double
pcos(double x, int *err)
{
    if (isinf(x) && !*err)
        *err = KERNEL_DOMAIN;
    return cos(x);
}

#include "_threebody_rk4.h"

/* the error of CPython's operation behind a kernel's error code, set; NULL */
static PyObject *
kernel_error(int err)
{
    if (err == KERNEL_ZERO_DIVISION)
        PyErr_SetString(PyExc_ZeroDivisionError, "float division by zero");
    else
        PyErr_SetString(PyExc_ValueError, "math domain error");
    return NULL;
}

static PyObject *
float_tuple(const double *v, int n)
{
    PyObject *res = PyTuple_New(n);
    if (res == NULL)
        return NULL;
    for (int i = 0; i < n; i++) {
        PyObject *f = PyFloat_FromDouble(v[i]);
        if (f == NULL) {
            Py_DECREF(res);
            return NULL;
        }
        PyTuple_SET_ITEM(res, i, f);
    }
    return res;
}

/* One RK4 segment of the linearized rigid body (LinearizedDynamics.advance): the state
 * s[12] (p, phi, r, psi, wt, beta, omega, q, theta, alpha, x, y) after h into out[12];
 * m[4] the mode's coefficients, c[19] the constants.  Returns 0 or a kernel error code. */
static int
linear_rk4(const double *c, const double *m, double h, const double *w, const double *g,
           int yaw_locked, int tt_locked, double fy, double ft, const double *s, double *out)
{
    const double cry = m[0], crb = m[1], cwy = m[2], cwb = m[3];
    const double l00 = c[0], l01 = c[1], l02 = c[2], l10 = c[3], l11 = c[4], l12 = c[5];
    const double l20 = c[6], l21 = c[7], l22 = c[8], lb0 = c[9], lb1 = c[10], lb2 = c[11];
    const double kphi = c[12], kr = c[13], fv = c[14], iw = c[15], mnt = c[16], ct = c[17];
    const double rw = c[18];
    const double tw0 = w[0], twm = w[1], tw1 = w[2];
    const double g0 = g[0], gm = g[1], g1 = g[2];
    const double p0 = s[0], phi0 = s[1], r0 = s[2], psi0 = s[3], wt0 = s[4], be0 = s[5];
    const double W0 = s[6], q0 = s[7], th0 = s[8], al0 = s[9], x0 = s[10], y0 = s[11];
    const double hh = 0.5 * h;
    const double u0m = lb0 * twm, u1m = lb1 * twm, u2m = lb2 * twm;
    const double qbm = mnt * gm + ft;
    double p, phi, r, psi, wt, W, q, th, qp, qb, v, cs, sn;
    int err = 0;

    /* stage 1 */
    double k1W = l00 * W0 + l01 * q0 + l02 * th0 + lb0 * tw0;
    double k1q = l10 * W0 + l11 * q0 + l12 * th0 + lb1 * tw0;
    double k1th = l20 * W0 + l21 * q0 + l22 * th0 + lb2 * tw0;
    double k1p = kphi * phi0 + kr * W0 * r0;
    qp = fy - fv * r0 - iw * W0 * p0;
    qb = mnt * g0 + ft - ct * wt0;
    double k1r = cry * qp + crb * qb;
    double k1wt = cwy * qp + cwb * qb;
    v = rw * (W0 + q0);
    cs = pcos(psi0, &err);
    sn = psin(psi0, &err);
    double k1x = v * cs, k1y = v * sn;
    /* stage 2 */
    p = p0 + hh * k1p; phi = phi0 + hh * p0; r = r0 + hh * k1r; psi = psi0 + hh * r0;
    wt = wt0 + hh * k1wt; W = W0 + hh * k1W; q = q0 + hh * k1q; th = th0 + hh * k1th;
    double k2W = l00 * W + l01 * q + l02 * th + u0m;
    double k2q = l10 * W + l11 * q + l12 * th + u1m;
    double k2th = l20 * W + l21 * q + l22 * th + u2m;
    double k2p = kphi * phi + kr * W * r;
    qp = fy - fv * r - iw * W * p;
    qb = qbm - ct * wt;
    double k2r = cry * qp + crb * qb;
    double k2wt = cwy * qp + cwb * qb;
    v = rw * (W + q);
    cs = pcos(psi, &err);
    sn = psin(psi, &err);
    double k2x = v * cs, k2y = v * sn;
    double k2phi = p, k2psi = r, k2be = wt, k2al = W;
    /* stage 3 */
    p = p0 + hh * k2p; phi = phi0 + hh * k2phi; r = r0 + hh * k2r; psi = psi0 + hh * k2psi;
    wt = wt0 + hh * k2wt; W = W0 + hh * k2W; q = q0 + hh * k2q; th = th0 + hh * k2th;
    double k3W = l00 * W + l01 * q + l02 * th + u0m;
    double k3q = l10 * W + l11 * q + l12 * th + u1m;
    double k3th = l20 * W + l21 * q + l22 * th + u2m;
    double k3p = kphi * phi + kr * W * r;
    qp = fy - fv * r - iw * W * p;
    qb = qbm - ct * wt;
    double k3r = cry * qp + crb * qb;
    double k3wt = cwy * qp + cwb * qb;
    v = rw * (W + q);
    cs = pcos(psi, &err);
    sn = psin(psi, &err);
    double k3x = v * cs, k3y = v * sn;
    double k3phi = p, k3psi = r, k3be = wt, k3al = W;
    /* stage 4 */
    p = p0 + h * k3p; phi = phi0 + h * k3phi; r = r0 + h * k3r; psi = psi0 + h * k3psi;
    wt = wt0 + h * k3wt; W = W0 + h * k3W; q = q0 + h * k3q; th = th0 + h * k3th;
    double k4W = l00 * W + l01 * q + l02 * th + lb0 * tw1;
    double k4q = l10 * W + l11 * q + l12 * th + lb1 * tw1;
    double k4th = l20 * W + l21 * q + l22 * th + lb2 * tw1;
    double k4p = kphi * phi + kr * W * r;
    qp = fy - fv * r - iw * W * p;
    qb = mnt * g1 + ft - ct * wt;
    double k4r = cry * qp + crb * qb;
    double k4wt = cwy * qp + cwb * qb;
    v = rw * (W + q);
    cs = pcos(psi, &err);
    sn = psin(psi, &err);
    double k4x = v * cs, k4y = v * sn;
    double k4phi = p, k4psi = r, k4be = wt, k4al = W;

    const double h6 = h / 6.0;
    out[0] = p0 + h6 * (k1p + 2.0 * (k2p + k3p) + k4p);
    out[1] = phi0 + h6 * (p0 + 2.0 * (k2phi + k3phi) + k4phi);
    out[2] = yaw_locked ? 0.0 : r0 + h6 * (k1r + 2.0 * (k2r + k3r) + k4r);
    out[3] = psi0 + h6 * (r0 + 2.0 * (k2psi + k3psi) + k4psi);
    out[4] = tt_locked ? 0.0 : wt0 + h6 * (k1wt + 2.0 * (k2wt + k3wt) + k4wt);
    out[5] = be0 + h6 * (wt0 + 2.0 * (k2be + k3be) + k4be);
    out[6] = W0 + h6 * (k1W + 2.0 * (k2W + k3W) + k4W);
    out[7] = q0 + h6 * (k1q + 2.0 * (k2q + k3q) + k4q);
    out[8] = th0 + h6 * (k1th + 2.0 * (k2th + k3th) + k4th);
    out[9] = al0 + h6 * (W0 + 2.0 * (k2al + k3al) + k4al);
    out[10] = x0 + h6 * (k1x + 2.0 * (k2x + k3x) + k4x);
    out[11] = y0 + h6 * (k1y + 2.0 * (k2y + k3y) + k4y);
    return err;
}

/* linear_advance(consts[19], modes[4], h, wheel[3], turntable[3], yaw_locked,
 *                turntable_locked, yaw_friction, turntable_friction, state[12])
 * -> the state after h, as a 12-tuple (p, phi, r, psi, wt, beta, omega, q, theta,
 *    alpha, x, y); the caller has checked h > 0. */
static PyObject *
linear_advance(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError, "linear_advance expects 10 arguments");
        return NULL;
    }
    double c[19], m[4], w[3], g[3], s[12], out[12];
    if (get_doubles(args[0], c, 19, "consts") || get_doubles(args[1], m, 4, "modes")
        || get_doubles(args[3], w, 3, "wheel_torque")
        || get_doubles(args[4], g, 3, "turntable_torque")
        || get_doubles(args[9], s, 12, "state"))
        return NULL;
    double h = PyFloat_AsDouble(args[2]);
    if (h == -1.0 && PyErr_Occurred())
        return NULL;
    int yaw_locked = PyObject_IsTrue(args[5]);
    int tt_locked = PyObject_IsTrue(args[6]);
    if (yaw_locked < 0 || tt_locked < 0)
        return NULL;
    double fy = PyFloat_AsDouble(args[7]);
    if (fy == -1.0 && PyErr_Occurred())
        return NULL;
    double ft = PyFloat_AsDouble(args[8]);
    if (ft == -1.0 && PyErr_Occurred())
        return NULL;
    int err = linear_rk4(c, m, h, w, g, yaw_locked, tt_locked, fy, ft, s, out);
    if (err)
        return kernel_error(err);
    return float_tuple(out, 12);
}

/* _quadratic of unicycle_plant/plant.py: the parabola through y at 0, 1/2, 1, at a,
 * (a + b)/2 and b */
static inline double
quad_at(const double *y, double t)
{
    return y[0] * (2.0 * t - 1.0) * (t - 1.0) + y[1] * 4.0 * t * (1.0 - t)
           + y[2] * t * (2.0 * t - 1.0);
}

static inline void
quadratic(const double *y, double a, double b, double *out)
{
    out[0] = quad_at(y, a);
    out[1] = quad_at(y, 0.5 * (a + b));
    out[2] = quad_at(y, b);
}

/* _excess of unicycle_plant/friction.py */
static inline double
excess(double hold, double breakaway)
{
    double magnitude = fabs(hold);
    if (breakaway > 0.0)
        return magnitude / breakaway - 1.0;
    return magnitude > 0.0 ? INFINITY : 0.0;
}

/* The stick-slip state of the two yaw-axis contacts (StickSlipContact: stuck, direction,
 * torque), tire and turntable */
typedef struct {
    int stuck[2];
    double direction[2];
    double torque[2];
} contacts_t;

/* The hold torques of the stuck contacts (RigidBodyDynamics.hold_torques) of a model:
 * (turntable motor torque, yaw_locked, turntable_locked, yaw friction, turntable friction)
 * -> *hy, *ht; returns 0 or a kernel error code */
typedef int (*hold_fn)(void *model, double g0, int ys, int ts, double yf, double tf,
                       double *hy, double *ht);

/* The linearized model (LinearizedDynamics): its advance() constants c[19], the mode
 * coefficients of (yaw_locked, turntable_locked) = (F, F), (F, T), (T, F), (T, T), the
 * hold_torques constants hold[7] = (I2w, n_t, c_t, b, d, a, f) and the state s[12] */
typedef struct {
    const double *c;
    const double (*modes)[4];
    const double *hold;
    double *s;
} linear_model_t;

/* LinearizedDynamics.hold_torques */
static int
linear_hold(void *model, double g0, int ys, int ts, double yf, double tf, double *hy,
            double *ht)
{
    const linear_model_t *m = (const linear_model_t *)model;
    const double *hold = m->hold, *s = m->s;
    const double i2w = hold[0], nt = hold[1], ct = hold[2], b = hold[3], d = hold[4];
    const double a = hold[5], f = hold[6];
    const double W = s[6], r = s[2], wt = s[4], p = s[0];
    int err = 0;
    const double gyro = i2w * W * p;
    if (ys && ts) {
        *hy = gyro;
        *ht = nt * g0;
    } else if (ys) {
        const double q_beta = -nt * g0 + tf - ct * wt;
        *hy = gyro + pdiv(b, d, &err) * q_beta;
        *ht = tf;
    } else if (ts) {
        const double q_psi = yf - f * r - gyro;
        *hy = yf;
        *ht = nt * g0 + pdiv(b, a, &err) * q_psi;
    } else {
        *hy = yf;
        *ht = tf;
    }
    return err;
}

/* LinearizedDynamics.advance, in place */
static int
linear_segment(void *model, double h, const double *w, const double *g, int yl, int tl,
               double fy, double ft)
{
    linear_model_t *m = (linear_model_t *)model;
    if (h <= 0.0)
        return 0;
    return linear_rk4(m->c, m->modes[2 * yl + tl], h, w, g, yl, tl, fy, ft, m->s, m->s);
}

/* The nonlinear three-body model (NonlinearDynamics): the generated functions' constants
 * k[26], r_w, whether the longitudinal speeds are free, the state s[13] (psi, phi, theta,
 * alpha, beta, x, y, u1, ..., u5, wheel_torque) and the cache of the last hold_torques
 * (its key: phi, theta, u1..u5, wheel torque, turntable motor torque, yaw and turntable
 * friction, and the two locks; its five accelerations) */
typedef struct {
    const double *k;
    double r_w;
    int free_lon;
    double *s;
    int key_valid;
    double key[11];
    int key_locks[2];
    double acc[5];
} nonlinear_model_t;

/* NonlinearDynamics.hold_torques (the generated constrained accelerations) */
static int
nonlinear_hold(void *model, double g0, int ys, int ts, double yf, double tf, double *hy,
               double *ht)
{
    nonlinear_model_t *m = (nonlinear_model_t *)model;
    double *s = m->s;
    if (!(ys || ts)) {
        *hy = yf;
        *ht = tf;
        return 0;
    }
    const double phi = s[1], theta = s[2];
    const double fy = ys ? 0.0 : yf, ft = ts ? 0.0 : tf;
    int err = 0;
    const double sphi = psin(phi, &err), cphi = pcos(phi, &err);
    const double sth = psin(theta, &err), cth = pcos(theta, &err);
    if (err)
        return err;
    double out[7];
    err = threebody_constrained(sphi, cphi, sth, cth, s[7], s[8], s[9], s[10], s[11], s[12],
                                g0, fy, ft, !ys, m->free_lon, !ts, m->k, out);
    if (err)
        return err;
    const double key[11] = {phi, theta, s[7], s[8], s[9], s[10], s[11], s[12], g0, fy, ft};
    memcpy(m->key, key, sizeof key);
    m->key_locks[0] = ys;
    m->key_locks[1] = ts;
    m->key_valid = 1;
    memcpy(m->acc, out, sizeof m->acc);
    *hy = ys ? out[5] : yf;
    *ht = ts ? out[6] : tf;
    return 0;
}

/* NonlinearDynamics.advance, in place (the first stage from the hold_torques cache when
 * its key is this segment's start, as there) */
static int
nonlinear_segment(void *model, double h, const double *w, const double *g, int yl, int tl,
                  double yf, double tf)
{
    nonlinear_model_t *m = (nonlinear_model_t *)model;
    double *s = m->s;
    if (h <= 0.0)
        return 0;
    const double fy = yl ? 0.0 : yf, ft = tl ? 0.0 : tf;
    const double now[11] = {s[1], s[2], s[7], s[8], s[9], s[10], s[11], w[0], g[0], fy, ft};
    int same = m->key_valid && m->key_locks[0] == yl && m->key_locks[1] == tl;
    for (int i = 0; same && i < 11; i++)
        same = m->key[i] == now[i];
    double out[12];
    int err = threebody_rk4(h, s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8], s[9],
                            s[10], s[11], m->r_w, w[0], w[1], w[2], g[0], g[1], g[2], fy, ft,
                            !yl, m->free_lon, !tl, same ? m->acc : NULL, m->k, out);
    if (err)
        return err;
    memcpy(s, out, 7 * sizeof(double));
    s[7] = yl ? 0.0 : out[7];
    s[8] = out[8];
    s[9] = out[9];
    s[10] = out[10];
    s[11] = tl ? 0.0 : out[11];
    s[12] = w[2];
    return 0;
}

/* A model as the sub-step loop sees it: state length, where the yaw rate, the turntable
 * speed and the wheel speed are in it, its hold torques and its segment */
typedef struct {
    int n, yaw_rate, turntable_speed, wheel_speed;
    hold_fn hold;
    int (*segment)(void *model, double h, const double *w, const double *g, int yl, int tl,
                   double fy, double ft);
    void *model;
    double *s;
} model_t;

/* YawAxisFriction.select for a TireYawFriction tire and a drive train of constant levels
 * (no asymmetric stall, no high spot): the modes and the sliding torques of the next
 * segment.  fr[5] = (tire coefficient, tire maximum, tire stiction ratio, turntable
 * sliding, turntable break-away); W, r, wt: wheel speed, yaw rate, turntable speed at the
 * segment start; hold: the model's hold torques.  Returns 0 or a kernel error code. */
static int
select_plain(const double *fr, double scale, double W, double r, double wt, double g0,
             double ext, contacts_t *c, hold_fn hold, void *model, int *yaw_locked,
             int *tt_locked, double *fy_out, double *ft_out)
{
    int err = 0;
    /* capped_inverse_speed_level (unicycle_model.friction_laws) */
    double speed = fabs(W), sy;
    if (speed * fr[1] > fr[0])
        sy = pdiv(scale * fr[0], speed, &err);
    else
        sy = scale * fr[1];
    const double by = fr[2] * sy;
    int ys = c->stuck[0], ts = c->stuck[1];
    if (!ys) {
        if (r > 0.0)
            c->direction[0] = 1.0;
        else if (r < 0.0)
            c->direction[0] = -1.0;
    }
    if (!ts) {
        if (wt > 0.0)
            c->direction[1] = 1.0;
        else if (wt < 0.0)
            c->direction[1] = -1.0;
    }
    double fy = ys ? 0.0 : -(sy * c->direction[0]);
    const double tsl = fr[3], tbr = fr[4];
    double ft = ts ? 0.0 : -(tsl * c->direction[1]);
    while (ys || ts) {
        double hy, ht;
        int e = hold(model, g0, ys, ts, fy + ext, ft, &hy, &ht);
        if (e)
            return e;
        if (ys)
            hy -= ext;
        const double over_y = ys ? excess(hy, by) : 0.0;
        double impending, over_t;
        if (ts) {
            impending = ht > 0.0 ? -1.0 : 1.0;
            over_t = excess(ht, tbr);
        } else {
            impending = c->direction[1];
            over_t = 0.0;
        }
        if (over_y <= 0.0 && over_t <= 0.0) {
            if (ys)
                c->torque[0] = hy;
            if (ts)
                c->torque[1] = ht;
            break;
        }
        if (over_y >= over_t) {
            c->stuck[0] = ys = 0;
            c->direction[0] = hy > 0.0 ? -1.0 : 1.0;
            fy = -(sy * c->direction[0]);
        } else {
            c->stuck[1] = ts = 0;
            c->direction[1] = impending;
            ft = -(tsl * c->direction[1]);
        }
    }
    if (!ys)
        c->torque[0] = fy;
    if (!ts)
        c->torque[1] = ft;
    *yaw_locked = ys;
    *tt_locked = ts;
    *fy_out = ys ? 0.0 : fy + ext;
    *ft_out = ft;
    return err;
}

/* YawAxisFriction.crossing: the earliest zero crossing of a sliding contact's slip
 * velocity; 0 for none, else 1 with *fraction and *contact set */
static int
crossing(const contacts_t *c, double vy0, double vt0, double vy1, double vt1,
         double *fraction, int *contact, int *err)
{
    int found = 0;
    if (!c->stuck[0]) {
        const double d = c->direction[0];
        if (!(vy1 * d > 0.0)) {
            const double a0 = vy0 * d;
            *fraction = a0 <= 0.0 ? (vy1 != 0.0 ? 0.0 : 1.0) : pdiv(a0, a0 - vy1 * d, err);
            *contact = 0;
            found = 1;
        }
    }
    if (!c->stuck[1]) {
        const double d = c->direction[1];
        if (!(vt1 * d > 0.0)) {
            const double a0 = vt0 * d;
            const double fr = a0 <= 0.0 ? (vt1 != 0.0 ? 0.0 : 1.0)
                                        : pdiv(a0, a0 - vt1 * d, err);
            if (!found || fr < *fraction) {
                *fraction = fr;
                *contact = 1;
                found = 1;
            }
        }
    }
    return found;
}

/* Plant._substep with a Coulomb tire and a constant-level drive train (no angle
 * tracking): the segments of one sub-step of h and the zero-slip events inside it (at most
 * max_events), the torques w3/g3 at its start, middle and end.  Returns 0 or a kernel
 * error code (the state is then partly advanced: the caller discards it). */
static int
substep_loop(const model_t *md, const double *fr, double scale, double h, const double *w3,
             const double *g3, double ext, contacts_t *k, long max_events, int *events)
{
    double *s = md->s;
    double tau = 0.0, w[3] = {w3[0], w3[1], w3[2]}, g[3] = {g3[0], g3[1], g3[2]};
    double snap[13], fy, ft, fraction = 0.0;
    int err = 0, yl, tl, contact = 0;
    const size_t bytes = (size_t)md->n * sizeof(double);
    for (;;) {
        const double duration = h - tau;
        err = select_plain(fr, scale, s[md->wheel_speed], s[md->yaw_rate],
                           s[md->turntable_speed], g[0], ext, k, md->hold, md->model, &yl,
                           &tl, &fy, &ft);
        if (err)
            return err;
        if (yl && tl)              /* nothing can cross zero slip */
            return md->segment(md->model, duration, w, g, 1, 1, fy, ft);
        memcpy(snap, s, bytes);
        const double vy0 = s[md->yaw_rate], vt0 = s[md->turntable_speed];
        if ((err = md->segment(md->model, duration, w, g, yl, tl, fy, ft)))
            return err;
        if (*events >= max_events)
            return 0;
        if (!crossing(k, vy0, vt0, s[md->yaw_rate], s[md->turntable_speed], &fraction,
                      &contact, &err) || err)
            return err;
        const double a = pdiv(tau, h, &err), b = pdiv(tau + fraction * duration, h, &err);
        memcpy(s, snap, bytes);
        if (fraction > 0.0) {
            double wq[3], gq[3];
            quadratic(w3, a, b, wq);
            quadratic(g3, a, b, gq);
            if ((err = md->segment(md->model, fraction * duration, wq, gq, yl, tl, fy, ft)))
                return err;
        }
        s[contact == 0 ? md->yaw_rate : md->turntable_speed] = 0.0;   /* stop_slip */
        k->stuck[contact] = 1;                                         /* capture */
        (*events)++;
        tau += fraction * duration;
        if (tau >= h * (1.0 - 1e-12))
            return err;
        const double t0 = pdiv(tau, h, &err);
        quadratic(w3, t0, 1.0, w);
        quadratic(g3, t0, 1.0, g);
        if (err)
            return err;
    }
}

/* the arguments both sub-step functions share: friction[5], tire_scale, h, wheel[3],
 * turntable[3], external_yaw, contacts (6-tuple), max_events */
typedef struct {
    double fr[5], scale, h, w3[3], g3[3], ext;
    contacts_t k;
    long max_events;
} substep_args_t;

static int
get_substep_args(PyObject *const *args, substep_args_t *a)
{
    if (get_doubles(args[0], a->fr, 5, "friction")
        || get_doubles(args[3], a->w3, 3, "wheel_torque")
        || get_doubles(args[4], a->g3, 3, "turntable_torque"))
        return -1;
    a->scale = PyFloat_AsDouble(args[1]);
    a->h = PyFloat_AsDouble(args[2]);
    a->ext = PyFloat_AsDouble(args[5]);
    a->max_events = PyLong_AsLong(args[7]);
    if (PyErr_Occurred())
        return -1;
    PyObject *ct = args[6];
    if (!PyTuple_Check(ct) || PyTuple_GET_SIZE(ct) != 6) {
        PyErr_SetString(PyExc_TypeError, "contacts: expected a 6-tuple");
        return -1;
    }
    for (int i = 0; i < 2; i++) {
        a->k.stuck[i] = PyObject_IsTrue(PyTuple_GET_ITEM(ct, 3 * i));
        a->k.direction[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(ct, 3 * i + 1));
        a->k.torque[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(ct, 3 * i + 2));
        if (a->k.stuck[i] < 0 || PyErr_Occurred())
            return -1;
    }
    return 0;
}

static PyObject *
contacts_tuple(const contacts_t *k)
{
    return Py_BuildValue("(OddOdd)", k->stuck[0] ? Py_True : Py_False, k->direction[0],
                         k->torque[0], k->stuck[1] ? Py_True : Py_False, k->direction[1],
                         k->torque[1]);
}

/* linear_substep(friction[5], tire_scale, h, wheel[3], turntable[3], external_yaw,
 *                contacts, max_events, consts[19], modes[4][4], hold[7], state[12])
 * -> (state[12], contacts, events): Plant._substep of the linearized model.  friction:
 * (tire coefficient, tire maximum, tire stiction ratio, turntable sliding, turntable
 * break-away); contacts: (tire stuck, tire direction, tire torque, turntable stuck,
 * turntable direction, turntable torque); modes of (yaw_locked, turntable_locked) =
 * (F, F), (F, T), (T, F), (T, T).  On an error nothing is returned (the caller's state is
 * left as it was before the sub-step). */
static PyObject *
linear_substep(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 12) {
        PyErr_SetString(PyExc_TypeError, "linear_substep expects 12 arguments");
        return NULL;
    }
    substep_args_t a;
    double c[19], modes[4][4], hold[7], s[12];
    if (get_substep_args(args, &a) || get_doubles(args[8], c, 19, "consts")
        || get_doubles(args[10], hold, 7, "hold") || get_doubles(args[11], s, 12, "state"))
        return NULL;
    if (!PyTuple_Check(args[9]) || PyTuple_GET_SIZE(args[9]) != 4) {
        PyErr_SetString(PyExc_TypeError, "modes: expected a tuple of 4 mode tuples");
        return NULL;
    }
    for (int i = 0; i < 4; i++)
        if (get_doubles(PyTuple_GET_ITEM(args[9], i), modes[i], 4, "modes"))
            return NULL;
    linear_model_t lm = {c, (const double (*)[4])modes, hold, s};
    model_t md = {12, 2, 4, 6, linear_hold, linear_segment, &lm, s};
    int events = 0;
    int err = substep_loop(&md, a.fr, a.scale, a.h, a.w3, a.g3, a.ext, &a.k, a.max_events,
                           &events);
    if (err)
        return kernel_error(err);
    PyObject *state = float_tuple(s, 12);
    if (state == NULL)
        return NULL;
    return Py_BuildValue("(NNi)", state, contacts_tuple(&a.k), events);
}

/* nonlinear_substep(friction[5], tire_scale, h, wheel[3], turntable[3], external_yaw,
 *                   contacts, max_events, k[26], r_w, free_lon, state[13], hold_key,
 *                   hold_acc)
 * -> (state[13], contacts, events, hold_key, hold_acc): Plant._substep of the nonlinear
 * model; hold_key / hold_acc: NonlinearDynamics' cache of its last hold_torques (None: no
 * entry; the key as NonlinearDynamics keeps it, a 13-tuple ending with the two locks). */
static PyObject *
nonlinear_substep(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 14) {
        PyErr_SetString(PyExc_TypeError, "nonlinear_substep expects 14 arguments");
        return NULL;
    }
    substep_args_t a;
    double k[26], s[13];
    nonlinear_model_t nm;
    memset(&nm, 0, sizeof nm);
    if (get_substep_args(args, &a) || get_doubles(args[8], k, 26, "constants")
        || get_doubles(args[11], s, 13, "state"))
        return NULL;
    nm.k = k;
    nm.s = s;
    nm.r_w = PyFloat_AsDouble(args[9]);
    if (PyErr_Occurred())
        return NULL;
    if ((nm.free_lon = PyObject_IsTrue(args[10])) < 0)
        return NULL;
    if (args[12] != Py_None) {
        PyObject *key = args[12];
        if (!PyTuple_Check(key) || PyTuple_GET_SIZE(key) != 13) {
            PyErr_SetString(PyExc_TypeError, "hold_key: expected a 13-tuple or None");
            return NULL;
        }
        for (int i = 0; i < 11; i++)
            nm.key[i] = PyFloat_AsDouble(PyTuple_GET_ITEM(key, i));
        nm.key_locks[0] = PyObject_IsTrue(PyTuple_GET_ITEM(key, 11));
        nm.key_locks[1] = PyObject_IsTrue(PyTuple_GET_ITEM(key, 12));
        if (PyErr_Occurred() || nm.key_locks[0] < 0 || nm.key_locks[1] < 0
            || get_doubles(args[13], nm.acc, 5, "hold_acc"))
            return NULL;
        nm.key_valid = 1;
    }
    model_t md = {13, 7, 11, 10, nonlinear_hold, nonlinear_segment, &nm, s};
    int events = 0;
    int err = substep_loop(&md, a.fr, a.scale, a.h, a.w3, a.g3, a.ext, &a.k, a.max_events,
                           &events);
    if (err)
        return kernel_error(err);
    PyObject *state = float_tuple(s, 13);
    if (state == NULL)
        return NULL;
    if (!nm.key_valid)
        return Py_BuildValue("(NNiOO)", state, contacts_tuple(&a.k), events, Py_None,
                             Py_None);
    PyObject *key = Py_BuildValue("(dddddddddddOO)", nm.key[0], nm.key[1], nm.key[2],
                                  nm.key[3], nm.key[4], nm.key[5], nm.key[6], nm.key[7],
                                  nm.key[8], nm.key[9], nm.key[10],
                                  nm.key_locks[0] ? Py_True : Py_False,
                                  nm.key_locks[1] ? Py_True : Py_False);
    if (key == NULL) {
        Py_DECREF(state);
        return NULL;
    }
    return Py_BuildValue("(NNiNN)", state, contacts_tuple(&a.k), events, key,
                         float_tuple(nm.acc, 5));
}

/* filter_substep(coeffs[6] = (a11, a12, a21, a22, b1, b2), x[14] list, u[7] list)
 * -> the filter states after one sub-step, a new list of 14 floats. */
static PyObject *
filter_substep(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 3) {
        PyErr_SetString(PyExc_TypeError, "filter_substep expects 3 arguments");
        return NULL;
    }
    double k[6], x[14], u[7];
    if (get_doubles(args[0], k, 6, "coeffs"))
        return NULL;
    PyObject *xs = args[1], *us = args[2];
    if (!PyList_Check(xs) || PyList_GET_SIZE(xs) != 14 || !PyList_Check(us)
        || PyList_GET_SIZE(us) != 7) {
        PyErr_SetString(PyExc_TypeError, "filter_substep: x must be a list of 14 floats, "
                                         "u a list of 7");
        return NULL;
    }
    for (Py_ssize_t i = 0; i < 14; i++) {
        x[i] = PyFloat_AsDouble(PyList_GET_ITEM(xs, i));
        if (x[i] == -1.0 && PyErr_Occurred())
            return NULL;
    }
    for (Py_ssize_t i = 0; i < 7; i++) {
        u[i] = PyFloat_AsDouble(PyList_GET_ITEM(us, i));
        if (u[i] == -1.0 && PyErr_Occurred())
            return NULL;
    }
    const double a11 = k[0], a12 = k[1], a21 = k[2], a22 = k[3], b1 = k[4], b2 = k[5];
    PyObject *res = PyList_New(14);
    if (res == NULL)
        return NULL;
    for (int i = 0; i < 7; i++) {
        double x1 = a11 * x[2 * i] + a12 * x[2 * i + 1] + b1 * u[i];
        double x2 = a21 * x[2 * i] + a22 * x[2 * i + 1] + b2 * u[i];
        PyObject *f1 = PyFloat_FromDouble(x1);
        PyObject *f2 = f1 ? PyFloat_FromDouble(x2) : NULL;
        if (f2 == NULL) {
            Py_XDECREF(f1);
            Py_DECREF(res);
            return NULL;
        }
        PyList_SET_ITEM(res, 2 * i, f1);
        PyList_SET_ITEM(res, 2 * i + 1, f2);
    }
    return res;
}

/* threebody_rk4(k[26], h, state[12] = (psi, phi, theta, alpha, beta, x, y, u1..u5),
 *               r_w, wheel[3], turntable[3], T_y, T_t, free0, free23, free4, start)
 * -> the new 12-tuple, as unicycle_model.threebody_generated's rk4 returns it. */
static PyObject *
threebody_rk4_py(PyObject *self, PyObject *const *args, Py_ssize_t nargs)
{
    (void)self;
    if (nargs != 12) {
        PyErr_SetString(PyExc_TypeError, "threebody_rk4 expects 12 arguments");
        return NULL;
    }
    double k[26], s[12], w[3], g[3], st[5], sc[4], out[12];
    if (get_doubles(args[0], k, 26, "constants") || get_doubles(args[2], s, 12, "state")
        || get_doubles(args[4], w, 3, "wheel_torque")
        || get_doubles(args[5], g, 3, "turntable_torque"))
        return NULL;
    sc[0] = PyFloat_AsDouble(args[1]);
    sc[1] = PyFloat_AsDouble(args[3]);
    sc[2] = PyFloat_AsDouble(args[6]);
    sc[3] = PyFloat_AsDouble(args[7]);
    if (PyErr_Occurred())
        return NULL;
    int f0 = PyObject_IsTrue(args[8]), f23 = PyObject_IsTrue(args[9]);
    int f4 = PyObject_IsTrue(args[10]);
    if (f0 < 0 || f23 < 0 || f4 < 0)
        return NULL;
    const double *start = NULL;
    if (args[11] != Py_None) {
        if (get_doubles(args[11], st, 5, "start"))
            return NULL;
        start = st;
    }
    int err = threebody_rk4(sc[0], s[0], s[1], s[2], s[3], s[4], s[5], s[6], s[7], s[8],
                            s[9], s[10], s[11], sc[1], w[0], w[1], w[2], g[0], g[1], g[2],
                            sc[2], sc[3], f0, f23, f4, start, k, out);
    if (err)
        return kernel_error(err);
    return float_tuple(out, 12);
}

static PyMethodDef methods[] = {
    {"linear_advance", (PyCFunction)(void (*)(void))linear_advance, METH_FASTCALL,
     "One RK4 segment of the linearized rigid body (LinearizedDynamics.advance)."},
    {"linear_substep", (PyCFunction)(void (*)(void))linear_substep, METH_FASTCALL,
     "Plant._substep of the linearized model, plain contact laws (bit-identical)."},
    {"nonlinear_substep", (PyCFunction)(void (*)(void))nonlinear_substep, METH_FASTCALL,
     "Plant._substep of the nonlinear model, plain contact laws (bit-identical)."},
    {"filter_substep", (PyCFunction)(void (*)(void))filter_substep, METH_FASTCALL,
     "One sub-step of the seven anti-aliasing filters (SensorSuite.substep)."},
    {"threebody_rk4", (PyCFunction)(void (*)(void))threebody_rk4_py, METH_FASTCALL,
     "One RK4 step of the nonlinear three-body model (threebody_generated rk4)."},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_kernels",
    "Compiled hot path of the linear plant, bit-identical to the Python reference.", -1,
    methods, NULL, NULL, NULL, NULL,
};

PyMODINIT_FUNC
PyInit__kernels(void)
{
    return PyModule_Create(&module);
}

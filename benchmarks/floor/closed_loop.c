/*
 * The floor of issue 6: the paper's closed loop as one plain C program, no FMI, no Python.
 *
 * Robot (49): the plant's own physics (plant_models/TwoLinkRobot/model.c, compiled in, called
 * directly, no FMI glue), integrated exactly like fmrac_cosim/slaves/rk4.py: RK4 with
 * substeps, time events cut the step, state events bisected to event_tol taking the right end
 * point, then the event update. Reference models: RK4 with substeps, r at the stage times.
 * Controller: FMRAC or RAC per docs/controllers.md, sampled at t_k (Gauss-Seidel order ctrl,
 * robot, reference), held over [t_k, t_k + h). Rows like the generic path's CSV, every
 * output_every steps, columns: time, q1 dq1 q2 dq2 m2_effective, qm1 dqm1 qm2 dqm2 r1 r2,
 * then (FMRAC) tau1 tau2 us1 us2 theta1_norm theta2_norm or (RAC) tau1 tau2 S1 S2 m1_hat m2_hat.
 *
 * Usage: closed_loop PARAMS_FILE OUT_CSV   (PARAMS_FILE: "key value" lines, see read_params)
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "model.h"

/* The glue's only service model.c uses. */
void model_log_event(const ModelInstance *m, const char *format, ...)
{
    (void)m;
    (void)format;
}

typedef struct {
    double stop_time, step, event_tol, payload_mass, payload_time, coulomb_eps;
    int n_steps, output_every, substeps, ref_substeps, coulomb, rac, step_signal;
    double gp[2], gi[2], delta[2], p[4]; /* FMRAC; p: P row-major */
    double b_lower[2], b_coupling[2], d_bar[2], beta[2];
    double lam[2], kd[2], gamma[2], d0[2], rdelta[2], sigma0, m0, theta0[2]; /* RAC */
    double amp[2];
} Params;

static int read_params(const char *path, Params *p)
{
    FILE *f = fopen(path, "r");
    if (!f) return 0;
    char key[64];
    double a, b;
    char line[256];
    while (fgets(line, sizeof line, f)) {
        int n = sscanf(line, "%63s %lf %lf", key, &a, &b);
        if (n < 2) continue;
        double *pair = NULL;
#define SCALAR(name, field) else if (!strcmp(key, name)) p->field = a;
#define PAIR(name, field) else if (!strcmp(key, name)) pair = p->field;
        if (0) {}
        SCALAR("stop_time", stop_time) SCALAR("step", step) SCALAR("event_tol", event_tol)
        SCALAR("payload_mass", payload_mass) SCALAR("payload_time", payload_time)
        SCALAR("coulomb_eps", coulomb_eps) SCALAR("n_steps", n_steps)
        SCALAR("output_every", output_every) SCALAR("substeps", substeps)
        SCALAR("ref_substeps", ref_substeps) SCALAR("coulomb", coulomb) SCALAR("rac", rac)
        SCALAR("step_signal", step_signal) SCALAR("sigma0", sigma0) SCALAR("M0", m0)
        PAIR("gamma_p", gp) PAIR("gamma_i", gi) PAIR("delta", delta) PAIR("b_lower", b_lower)
        PAIR("b_coupling", b_coupling) PAIR("d_bar", d_bar) PAIR("beta", beta)
        PAIR("lambda", lam) PAIR("kd", kd) PAIR("gamma", gamma) PAIR("d0", d0)
        PAIR("rac_delta", rdelta) PAIR("theta0", theta0) PAIR("amplitude", amp)
        PAIR("P0", p) PAIR("P1", p + 2)
        if (pair) {
            pair[0] = a;
            pair[1] = n == 3 ? b : a;
        }
    }
    fclose(f);
    return 1;
}

/* ---- reference models ---------------------------------------------------------------- */
static void signal_r(const Params *p, double t, double r[2])
{
    if (p->step_signal) {
        r[0] = t >= 0.0 ? p->amp[0] : 0.0;
        r[1] = t >= 0.0 ? p->amp[1] : 0.0;
        return;
    }
    r[0] = M_PI * (sin(t / 2) + 0.1 * sin(2 * t));
    r[1] = M_PI * (0.5 * sin(t) + 0.1 * sin(3 * t));
}

/* xm = [qm1, dqm1, qm2, dqm2]; r_end: r at t + h (the output). */
static void reference_advance(const Params *p, double xm[4], double t, double h, double r_end[2])
{
    enum { MAX_STAGES = 2 * 64 + 1 };
    const int n2 = 2 * p->ref_substeps;
    double rs[2][MAX_STAGES];
    for (int j = 0; j <= n2; j++) {
        double r[2];
        signal_r(p, t + h * ((double)j / n2), r);
        rs[0][j] = r[0];
        rs[1][j] = r[1];
    }
    const double a0 = 16.0, a1 = 8.0, b = 16.0, hs = h / p->ref_substeps, half = 0.5 * hs;
    for (int link = 0; link < 2; link++) {
        double q = xm[2 * link], dq = xm[2 * link + 1];
        const double *r = rs[link];
        for (int j = 0; j < p->ref_substeps; j++) {
            const double r0 = r[2 * j], rh = r[2 * j + 1], r1 = r[2 * j + 2];
            const double k1q = dq, k1v = -a0 * q - a1 * dq + b * r0;
            const double q2 = q + half * k1q, v2 = dq + half * k1v;
            const double k2q = v2, k2v = -a0 * q2 - a1 * v2 + b * rh;
            const double q3 = q + half * k2q, v3 = dq + half * k2v;
            const double k3q = v3, k3v = -a0 * q3 - a1 * v3 + b * rh;
            const double q4 = q + hs * k3q, v4 = dq + hs * k3v;
            const double k4q = v4, k4v = -a0 * q4 - a1 * v4 + b * r1;
            q = q + hs / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
            dq = dq + hs / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        }
        xm[2 * link] = q;
        xm[2 * link + 1] = dq;
    }
    r_end[0] = rs[0][n2];
    r_end[1] = rs[1][n2];
}

/* ---- FMRAC ----------------------------------------------------------------------------- */
typedef struct {
    double phi[2][3][5], xz[2][3][5], s[2];
} Fmrac;

static double clip01(double v) { return fmin(fmax(v, 0.0), 1.0); }

/* out: tau1 tau2 us1 us2 theta1_norm theta2_norm; then phi advanced by h. */
static void fmrac_step(const Params *p, Fmrac *c, const double x[4], const double xm[4],
                       const double r[2], double h, double out[6])
{
    const double span = M_PI / 2;
    double energy[2], uf[2], g[2], tn[2], xi[2][3];
    for (int i = 0; i < 2; i++) {
        const double e0 = xm[2 * i] - x[2 * i], e1 = xm[2 * i + 1] - x[2 * i + 1];
        const double s = p->p[2] * e0 + p->p[3] * e1;
        c->s[i] = s;
        energy[i] = e0 * (p->p[0] * e0 + p->p[1] * e1) + e1 * (p->p[2] * e0 + p->p[3] * e1);
        const double v = x[2 * i];
        const double mu[3] = {clip01(-v / span), fmax(0.0, 1.0 - fabs(v) / span), clip01(v / span)};
        const double total = mu[0] + mu[1] + mu[2];
        const double z[5] = {x[0], x[1], x[2], x[3], r[i]};
        /* Theta = gp s xi^T z^T + phi (37); uf = xi Theta z (5) and |Theta|_F, summed in order */
        const double gain = p->gp[i] * s;
        double sum_uf = 0.0, sum_th = 0.0;
        for (int j = 0; j < 3; j++) {
            xi[i][j] = mu[j] / total;
            for (int k = 0; k < 5; k++) {
                const double xz = xi[i][j] * z[k];
                const double th = gain * xz + c->phi[i][j][k];
                c->xz[i][j][k] = xz;
                sum_uf += xi[i][j] * th * z[k];
                sum_th += th * th;
            }
        }
        uf[i] = sum_uf;
        tn[i] = sqrt(sum_th);
        const double b = p->b_lower[i];
        g[i] = p->beta[i] * fabs(x[3]) / (2.0 * (b * b)) * energy[i];
    }
    const double b11 = p->b_lower[0], b22 = p->b_lower[1];
    const double c12 = p->b_coupling[0], c21 = p->b_coupling[1];
    const double v1 = c12 * (fabs(uf[1]) + g[1]) + b11 * p->d_bar[0] + b11 * g[0];
    const double v2 = c21 * (fabs(uf[0]) + g[0]) + b22 * p->d_bar[1] + b22 * g[1];
    const double det = b11 * b22 - c12 * c21;
    const double ks[2] = {(b22 * v1 + c12 * v2) / det, (c21 * v1 + b11 * v2) / det};
    const double bound[2] = {fabs(uf[0]) + ks[0] + g[0], fabs(uf[1]) + ks[1] + g[1]};
    const double gain[2] = {(1.0 / b11) * c12 * bound[1] + p->d_bar[0],
                            (1.0 / b22) * c21 * bound[0] + p->d_bar[1]};
    for (int i = 0; i < 2; i++) {
        const double d = p->delta[i], s = c->s[i];
        const double us = gain[i] * (1.0 + d / d) * s / (fabs(s) + d) + g[i];
        out[i] = uf[i] + us;
        out[2 + i] = us;
        out[4 + i] = tn[i];
        const double a = h * p->gi[i] * s;
        for (int j = 0; j < 3; j++)
            for (int k = 0; k < 5; k++) c->phi[i][j][k] += a * c->xz[i][j][k];
    }
}

/* ---- RAC ------------------------------------------------------------------------------- */
static double sat(double v) { return fmin(fmax(v, -1.0), 1.0); }

/* out: tau1 tau2 S1 S2 m1_hat m2_hat (theta used); then theta advanced by h. */
static void rac_step(const Params *p, double th[2], const double x[4], const double xm[4],
                     const double ddqm[2], double h, double out[6])
{
    const double l2 = 1.0, gl = 9.41, kv1 = 0.3, kv2 = 0.5;
    const double e1 = x[0] - xm[0], e2 = x[2] - xm[2];
    const double de1 = x[1] - xm[1], de2 = x[3] - xm[3];
    const double dqr[2] = {xm[1] - p->lam[0] * e1, xm[3] - p->lam[1] * e2};
    const double ddqr[2] = {ddqm[0] - p->lam[0] * de1, ddqm[1] - p->lam[1] * de2};
    const double s1 = x[1] - dqr[0], s2 = x[3] - dqr[1];
    const double c1 = cos(x[0]), c2 = cos(x[2]), sn2 = sin(x[2]), cc = cos(x[0] + x[2]);
    const double y11 = l2 / 3.0 * ddqr[0] + gl * c1 / 2.0;
    const double y12 = (4.0 / 3.0 + c2) * l2 * ddqr[0] + (1.0 / 3.0 + c2 / 2.0) * l2 * ddqr[1] -
                       l2 * sn2 * (x[3] * dqr[0] + x[3] * dqr[1] / 2.0) + gl * (c1 + cc / 2.0);
    const double y22 = (1.0 / 3.0 + c2 / 2.0) * l2 * ddqr[0] + l2 / 3.0 * ddqr[1] +
                       l2 * sn2 * x[1] * dqr[0] / 2.0 + gl * cc / 2.0;
    const double m1 = th[0], m2 = th[1];
    out[0] = y11 * m1 + y12 * m2 + kv1 * x[1] - p->kd[0] * s1 - p->d0[0] * sat(s1 / p->rdelta[0]);
    out[1] = 0.0 * m1 + y22 * m2 + kv2 * x[3] - p->kd[1] * s2 - p->d0[1] * sat(s2 / p->rdelta[1]);
    out[2] = s1, out[3] = s2, out[4] = m1, out[5] = m2;
    const double norm = hypot(m1, m2);
    const double sigma = norm < p->m0 ? 0.0 : norm < 2.0 * p->m0 ? p->sigma0 * (norm / p->m0 - 1.0)
                                                                  : p->sigma0;
    th[0] = m1 + h * (-p->gamma[0] * (y11 * s1 + 0.0 * s2) - sigma * p->gamma[0] * m1);
    th[1] = m2 + h * (-p->gamma[1] * (y12 * s1 + y22 * s2) - sigma * p->gamma[1] * m2);
}

/* ---- robot integrator (Rk4 of slaves/integrators.py) ------------------------------------- */
typedef struct {
    ModelInstance m;
    double x[NX], z[NZ], xs[NX];
    double next_event; /* < 0: none */
} Robot;

static void deriv(Robot *r, double t, const double *x, double *dx)
{
    r->m.time = t;
    model_set_states(&r->m, x);
    model_derivatives(&r->m, dx);
}

/* RK4 from (t, x0) over h into r->xs. */
static void rk4(Robot *r, double t, const double *x0, double h)
{
    double k1[NX], k2[NX], k3[NX], k4[NX], xs[NX];
    if (h <= 0.0) {
        memcpy(r->xs, x0, sizeof xs);
        return;
    }
    deriv(r, t, x0, k1);
    for (int i = 0; i < NX; i++) xs[i] = k1[i] * (0.5 * h) + x0[i];
    deriv(r, t + 0.5 * h, xs, k2);
    for (int i = 0; i < NX; i++) xs[i] = k2[i] * (0.5 * h) + x0[i];
    deriv(r, t + 0.5 * h, xs, k3);
    for (int i = 0; i < NX; i++) xs[i] = k3[i] * h + x0[i];
    deriv(r, t + h, xs, k4);
    for (int i = 0; i < NX; i++) r->xs[i] = x0[i] + (((k2[i] + k3[i]) * 2.0 + k1[i]) + k4[i]) * (h / 6.0);
}

static int crossed(const double *a, const double *b)
{
    for (int i = 0; i < NZ; i++)
        if ((a[i] > 0.0) != (b[i] > 0.0)) return 1;
    return 0;
}

static void set_point(Robot *r, double t, const double *x)
{
    r->m.time = t;
    memmove(r->x, x, sizeof r->x);
    model_set_states(&r->m, r->x);
}

static double locate(Robot *r, double tol, double t, double t_right, const double *x_old,
                     const double *z_old)
{
    double left = t, right = t_right, x_right[NX], z[NX];
    memcpy(x_right, r->xs, sizeof x_right);
    while (right - left > tol * fmax(1.0, fabs(right))) {
        const double mid = 0.5 * (left + right);
        rk4(r, t, x_old, mid - t);
        r->m.time = mid;
        model_set_states(&r->m, r->xs);
        model_event_indicators(&r->m, z);
        if (crossed(z_old, z)) {
            right = mid;
            memcpy(x_right, r->xs, sizeof x_right);
        } else {
            left = mid;
        }
    }
    set_point(r, right, x_right);
    model_event_indicators(&r->m, r->z);
    return right;
}

static void event_iteration(Robot *r)
{
    EventUpdate u = {false, false, false, 0.0};
    model_event_update(&r->m, &u);
    r->next_event = u.nextEventTimeDefined ? u.nextEventTime : -1.0;
    model_get_states(&r->m, r->x);
    model_event_indicators(&r->m, r->z);
}

static double substep(Robot *r, double tol, double t, double t_end)
{
    const double te = r->next_event, slack = tol * fmax(1.0, fabs(t_end));
    const int time_event = te >= 0.0 && te <= t_end + slack;
    const double t_next = !time_event || te >= t_end - slack ? t_end : fmax(te, t);
    double z_old[NZ], x_old[NX];
    memcpy(z_old, r->z, sizeof z_old);
    memcpy(x_old, r->x, sizeof x_old);
    rk4(r, t, x_old, t_next - t);
    set_point(r, t_next, r->xs);
    model_event_indicators(&r->m, r->z);
    double reached = t_next;
    int state_event = 0;
    if (crossed(z_old, r->z)) {
        reached = locate(r, tol, t, t_next, x_old, z_old);
        state_event = 1;
    }
    if (time_event || state_event) event_iteration(r);
    return reached;
}

static void robot_advance(Robot *r, const Params *p, double t0, double t1)
{
    double t = t0;
    for (int i = 1; i <= p->substeps; i++) {
        const double t_end = i == p->substeps ? t1 : t0 + (t1 - t0) * i / p->substeps;
        while (t < t_end) t = substep(r, p->event_tol, t, t_end);
    }
}

static void robot_init(Robot *r, const Params *p)
{
    memset(r, 0, sizeof *r);
    model_set_start_values(&r->m.data);
    r->m.data.coulomb = p->coulomb;
    r->m.data.coulomb_eps = p->coulomb_eps;
    r->m.data.payload_mass = p->payload_mass;
    r->m.data.payload_time = p->payload_time;
    const char *problem = model_initialize(&r->m);
    if (problem) {
        fprintf(stderr, "robot: %s\n", problem);
        exit(2);
    }
    event_iteration(r);
    set_point(r, 0.0, r->x);
}

/* ---- the loop ---------------------------------------------------------------------------- */
static void write_row(FILE *f, double t, const Robot *r, const double xm[4], const double rr[2],
                      const double u[6])
{
    const ModelData *d = &r->m.data;
    const double m2e = d->payload_attached ? d->m2 + d->payload_mass : d->m2;
    fprintf(f, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", t, d->q1, d->dq1, d->q2, d->dq2, m2e);
    for (int i = 0; i < 4; i++) fprintf(f, ",%.17g", xm[i]);
    fprintf(f, ",%.17g,%.17g", rr[0], rr[1]);
    for (int i = 0; i < 6; i++) fprintf(f, ",%.17g", u[i]);
    fputc('\n', f);
}

int main(int argc, char **argv)
{
    Params p = {.step = 5e-5, .event_tol = 1e-10, .coulomb_eps = 0.01, .substeps = 1,
                .ref_substeps = 1, .payload_time = 50.0, .gp = {7, 300}, .gi = {7, 300},
                .delta = {0.1, 0.1}, .b_lower = {1.7, 2.0}, .b_coupling = {1.3, 1.3},
                .d_bar = {1.36, 2.46}, .beta = {0.8, 6.5}, .lam = {20, 15}, .kd = {2, 2},
                .gamma = {0.05, 0.05}, .d0 = {0.2, 0.5}, .rdelta = {0.1, 0.1}, .sigma0 = 0.1,
                .m0 = 5.0, .theta0 = {0.8, 1.2}, .amp = {M_PI / 2, M_PI / 2}, .output_every = 1};
    if (argc != 3 || !read_params(argv[1], &p)) {
        fprintf(stderr, "usage: %s PARAMS_FILE OUT_CSV\n", argv[0]);
        return 2;
    }
    FILE *f = fopen(argv[2], "w");
    if (!f) return 2;
    static char buffer[1 << 16];
    setvbuf(f, buffer, _IOFBF, sizeof buffer);
    fprintf(f, "time,robot.q1,robot.dq1,robot.q2,robot.dq2,robot.m2_effective,reference.qm1,"
               "reference.dqm1,reference.qm2,reference.dqm2,reference.r1,reference.r2,%s\n",
            p.rac ? "ctrl.tau1,ctrl.tau2,ctrl.S1,ctrl.S2,ctrl.m1_hat,ctrl.m2_hat"
                  : "ctrl.tau1,ctrl.tau2,ctrl.us1,ctrl.us2,ctrl.theta1_norm,ctrl.theta2_norm");
    static Robot robot;
    robot_init(&robot, &p);
    Fmrac fm;
    memset(&fm, 0, sizeof fm);
    double th[2] = {p.theta0[0], p.theta0[1]}, xm[4] = {0, 0, 0, 0}, rr[2], u[6] = {0};
    if (p.rac) u[4] = th[0], u[5] = th[1];
    signal_r(&p, 0.0, rr);
    write_row(f, 0.0, &robot, xm, rr, u);
    for (int k = 0; k < p.n_steps; k++) {
        const double t = k * p.step;
        const double x[4] = {robot.m.data.q1, robot.m.data.dq1, robot.m.data.q2, robot.m.data.dq2};
        if (p.rac) {
            const double ddqm[2] = {-16.0 * xm[0] - 8.0 * xm[1] + 16.0 * rr[0],
                                    -16.0 * xm[2] - 8.0 * xm[3] + 16.0 * rr[1]};
            rac_step(&p, th, x, xm, ddqm, p.step, u);
        } else {
            fmrac_step(&p, &fm, x, xm, rr, p.step, u);
        }
        robot.m.data.tau1 = u[0];
        robot.m.data.tau2 = u[1];
        robot_advance(&robot, &p, t, t + p.step);
        reference_advance(&p, xm, t, p.step, rr);
        if ((k + 1) % p.output_every == 0 || k + 1 == p.n_steps)
            write_row(f, k + 1 == p.n_steps ? p.stop_time : (k + 1) * p.step, &robot, xm, rr, u);
    }
    fclose(f);
    return 0;
}

/* The 3-DOF (or 2-DOF) typical section. */
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/structure.h"

#define PI 3.14159265358979323846

struct aeroserv_structure {
    aeroserv__err err;
    aeroserv_structure_params p;
    int n;
    double M[9], K[9], C[9];   /* row-major n x n in the leading block */
    double Minv[9];
    double wa;                 /* omega_alpha, flow time */
    double fscale;             /* 4 M^2 / (pi mu) */
};

void aeroserv_structure_params_init(aeroserv_structure_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->n_dof = 3;
    p->a = -0.2;
    p->x_alpha = 0.2;
    p->r_alpha2 = 0.29;
    p->omega_h_ratio = 0.3434;
    p->mu = 100.0;
    p->c_beta = 0.5;
    p->x_beta = 0.008;
    p->r_beta2 = 0.0036;
    p->omega_beta_ratio = 1.5;
    p->eta = 1.0;
    p->mach = 0.8;
    p->u_reduced = 2.0;
}

void aeroserv_structure_destroy(aeroserv_structure *s) { free(s); }

const char *aeroserv_structure_last_error(const aeroserv_structure *s) { return s ? s->err.text : ""; }

int aeroserv_structure_get_ndof(const aeroserv_structure *s) { return s ? s->n : 0; }

double aeroserv_structure_get_omega_alpha(const aeroserv_structure *s) { return s ? s->wa : 0.0; }

double aeroserv_structure_get_mach(const aeroserv_structure *s) { return s ? s->p.mach : 0.0; }

double aeroserv_structure_get_eta(const aeroserv_structure *s) { return s ? s->p.eta : 0.0; }

int aeroserv_structure_has_servo(const aeroserv_structure *s) { return s && s->n == 3 && s->p.flap_servo; }

aeroserv_status aeroserv_structure_get_servo_torque(const aeroserv_structure *s, const double *x,
                                                    const double *beta_a, double *ct)
{
    if (!s || !x || !beta_a || !ct || !aeroserv_structure_has_servo(s)) return AEROSERV_ERR_INVALID_ARG;
    const double f = s->wa * s->wa * s->K[8] * (beta_a[0] - x[2]) + s->C[8] * (beta_a[1] - x[5]);
    *ct = f / (2.0 * s->fscale);
    return AEROSERV_OK;
}

/* A refusal of the parameter `fld`. */
#define RANGE(fld, cond, fmt, ...)                                                                      \
    do {                                                                                                \
        if (!(cond)) {                                                                                  \
            st = aeroserv__fail_field(&e, AEROSERV_ERR_OUT_OF_RANGE, fld, "structure: " fmt, __VA_ARGS__); \
            goto fail;                                                                                  \
        }                                                                                               \
    } while (0)

aeroserv_status aeroserv_structure_create(const aeroserv_structure_params *pp, aeroserv_structure **out)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!pp || pp->struct_size < offsetof(aeroserv_structure_params, flap_inertia)) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_structure_params p;
    aeroserv_structure_params_init(&p);
    memcpy(&p, pp, pp->struct_size < sizeof p ? pp->struct_size : sizeof p);
    p.struct_size = sizeof p;
    aeroserv__err_init(&e, p.log, p.log_user);
    aeroserv_status st = AEROSERV_OK;
    aeroserv_structure *s = NULL;
    RANGE("n_dof", p.n_dof == 2 || p.n_dof == 3, "n_dof = %d: must be 2 or 3", p.n_dof);
    RANGE("mu", isfinite(p.mu) && p.mu > 0, "mu = %g: must be > 0", p.mu);
    RANGE("u_reduced", isfinite(p.u_reduced) && p.u_reduced > 0, "u_reduced = %g: must be > 0", p.u_reduced);
    RANGE("mach", isfinite(p.mach) && p.mach > 0 && p.mach < 5, "mach = %g: out of range (0, 5)", p.mach);
    RANGE("omega_h_ratio", isfinite(p.omega_h_ratio) && p.omega_h_ratio > 0, "omega_h_ratio = %g: must be > 0", p.omega_h_ratio);
    RANGE("r_alpha2", isfinite(p.r_alpha2) && p.r_alpha2 > 0, "r_alpha2 = %g: must be > 0", p.r_alpha2);
    RANGE(isfinite(p.a) && fabs(p.a) < 10 ? "x_alpha" : "a", isfinite(p.a) && fabs(p.a) < 10 && isfinite(p.x_alpha) && fabs(p.x_alpha) < 10,
          "a = %g, x_alpha = %g: out of range (-10, 10)", p.a, p.x_alpha);
    RANGE("eta", isfinite(p.eta) && p.eta >= 0 && p.eta <= 1, "eta = %g: out of range [0, 1]", p.eta);
    RANGE(!(p.zeta_h >= 0 && isfinite(p.zeta_h)) ? "zeta_h" : !(p.zeta_alpha >= 0 && isfinite(p.zeta_alpha)) ? "zeta_alpha" : "zeta_beta", p.zeta_h >= 0 && p.zeta_alpha >= 0 && p.zeta_beta >= 0 && isfinite(p.zeta_h + p.zeta_alpha + p.zeta_beta),
          "damping ratios (%g, %g, %g): must be >= 0", p.zeta_h, p.zeta_alpha, p.zeta_beta);
    if (p.n_dof == 3) {
        RANGE("c_beta", isfinite(p.c_beta) && p.c_beta > -1 && p.c_beta < 1, "c_beta = %g: out of range (-1, 1)", p.c_beta);
        RANGE("r_beta2", isfinite(p.r_beta2) && p.r_beta2 > 0, "r_beta2 = %g: must be > 0", p.r_beta2);
        RANGE("omega_beta_ratio", isfinite(p.omega_beta_ratio) && p.omega_beta_ratio > 0, "omega_beta_ratio = %g: must be > 0",
              p.omega_beta_ratio);
        RANGE("x_beta", isfinite(p.x_beta), "x_beta = %g: must be finite", p.x_beta);
    }
    RANGE(p.flap_servo ? "flap_servo" : "hold_section", p.n_dof == 3 || (!p.flap_servo && !p.hold_section),
          "flap_servo = %d, hold_section = %d with n_dof = 2: a servo and a held section need the flap as a "
          "degree of freedom (n_dof = 3)",
          p.flap_servo, p.hold_section);
    s = calloc(1, sizeof *s);
    if (!s) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "structure: out of memory");
        goto fail;
    }
    s->err = e;
    s->p = p;
    s->n = p.n_dof;
    int n = s->n;
    double c12 = p.r_beta2 + p.x_beta * (p.c_beta - p.a);
    double M3[9] = {1, p.x_alpha, p.x_beta, p.x_alpha, p.r_alpha2, c12, p.x_beta, c12, p.r_beta2};
    double K3[3] = {p.omega_h_ratio * p.omega_h_ratio, p.r_alpha2,
                    p.omega_beta_ratio * p.omega_beta_ratio * p.r_beta2};
    double C3[3] = {2 * p.zeta_h * p.omega_h_ratio, 2 * p.zeta_alpha * p.r_alpha2,
                    2 * p.zeta_beta * p.omega_beta_ratio * p.r_beta2};
    s->wa = 2.0 * p.mach / p.u_reduced;
    s->fscale = 4.0 * p.mach * p.mach / (PI * p.mu);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            s->M[i * n + j] = M3[i * 3 + j];
            s->K[i * n + j] = i == j ? K3[i] : 0.0;
            s->C[i * n + j] = i == j ? C3[i] * s->wa : 0.0;
        }
    /* positive definite mass matrix: Cholesky, then the inverse */
    memcpy(s->Minv, s->M, sizeof s->M);
    lapack_int info = LAPACKE_dpotrf(LAPACK_ROW_MAJOR, 'L', n, s->Minv, n);
    if (info > 0) {
        if (n == 2 || p.r_alpha2 <= p.x_alpha * p.x_alpha)
            st = aeroserv__fail_field(&e, AEROSERV_ERR_NONPHYSICAL, "r_alpha2",
                                "structure: mass matrix not positive definite (r_alpha2 = %g <= x_alpha^2 = %g)",
                                p.r_alpha2, p.x_alpha * p.x_alpha);
        else
            st = aeroserv__fail_field(&e, AEROSERV_ERR_NONPHYSICAL, "x_beta",
                                "structure: mass matrix not positive definite (leading minor %d; check x_beta = %g, "
                                "r_beta2 = %g, c_beta = %g)",
                                (int)info, p.x_beta, p.r_beta2, p.c_beta);
        goto fail;
    }
    if (info < 0 || LAPACKE_dpotri(LAPACK_ROW_MAJOR, 'L', n, s->Minv, n) != 0) {
        st = aeroserv__fail(&e, AEROSERV_ERR_LAPACK, "structure: LAPACK failed inverting the mass matrix");
        goto fail;
    }
    for (int i = 0; i < n; i++)
        for (int j = i + 1; j < n; j++) s->Minv[i * n + j] = s->Minv[j * n + i];
    *out = s;
    return AEROSERV_OK;
fail:
    free(s);
    aeroserv__export_error(&e, p.error_text, p.error_text_size); /* p: the caller's, defaults past struct_size */
    aeroserv__export_field(&e, p.error_field);
    return st;
}

aeroserv_status aeroserv_structure_get_frequencies(const aeroserv_structure *s, double *omega, double *modes)
{
    if (!s || !omega) return AEROSERV_ERR_INVALID_ARG;
    int n = s->n;
    double A[9], B[9], w[3];
    memcpy(A, s->K, sizeof A);
    memcpy(B, s->M, sizeof B);
    lapack_int info = LAPACKE_dsygv(LAPACK_ROW_MAJOR, 1, 'V', 'L', n, A, n, B, n, w);
    if (info != 0)
        return AEROSERV_ERR_LAPACK; /* a const call records no message: const calls may run concurrently */
    for (int i = 0; i < n; i++) omega[i] = sqrt(w[i]);
    if (modes) memcpy(modes, A, (size_t)(n * n) * sizeof *modes);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_structure_get_force(const aeroserv_structure *s, const aeroserv_structure_loads *L,
                                             double *f)
{
    if (!s || !L || !f) return AEROSERV_ERR_INVALID_ARG;
    f[0] = -s->fscale * L->cl;
    f[1] = 2.0 * s->fscale * L->cm;
    if (s->n == 3) f[2] = 2.0 * s->p.eta * s->fscale * L->ch;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_structure_get_derivative(const aeroserv_structure *s, const double *x,
                                                  const aeroserv_structure_loads *L, const double *beta, double *xdot)
{
    if (!s || !x || !xdot) return AEROSERV_ERR_INVALID_ARG;
    int n = s->n;
    double rhs[3] = {0, 0, 0};
    if (L) aeroserv_structure_get_force(s, L, rhs);
    const double wa2 = s->wa * s->wa;
    for (int i = 0; i < n; i++) {
        double r = rhs[i];
        for (int j = 0; j < n; j++) r -= s->C[i * n + j] * x[n + j] + wa2 * s->K[i * n + j] * x[j];
        rhs[i] = r;
    }
    if (n == 2 && beta && s->p.flap_inertia) {
        double c12 = s->p.r_beta2 + s->p.x_beta * (s->p.c_beta - s->p.a);
        rhs[0] -= s->p.x_beta * beta[2];
        rhs[1] -= c12 * beta[2];
    }
    if (n == 3 && beta && s->p.flap_servo) rhs[2] += wa2 * s->K[8] * beta[0] + s->C[8] * beta[1];
    if (n == 3 && s->p.hold_section) {
        /* the section clamped: its rows are constraints, the flap row alone moves */
        for (int i = 0; i < 2; i++) xdot[i] = xdot[n + i] = 0.0;
        xdot[2] = x[5];
        xdot[5] = rhs[2] / s->M[8];
        return AEROSERV_OK;
    }
    for (int i = 0; i < n; i++) {
        double a = 0;
        for (int j = 0; j < n; j++) a += s->Minv[i * n + j] * rhs[j];
        xdot[i] = x[n + i];
        xdot[n + i] = a;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_structure_get_energy(const aeroserv_structure *s, const double *x, double *energy)
{
    if (!s || !x || !energy) return AEROSERV_ERR_INVALID_ARG;
    int n = s->n;
    double t = 0, v = 0;
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++) {
            t += x[n + i] * s->M[i * n + j] * x[n + j];
            v += x[i] * s->K[i * n + j] * x[j];
        }
    *energy = 0.5 * t + 0.5 * s->wa * s->wa * v;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_structure_step(const aeroserv_structure *s, double *x, double dt,
                                        const aeroserv_structure_loads *L)
{
    if (!s || !x || !(dt > 0)) return AEROSERV_ERR_INVALID_ARG;
    int m = 2 * s->n;
    double x0[6], xk[6], d[6];
    memcpy(x0, x, (size_t)m * sizeof *x);
    memcpy(xk, x, (size_t)m * sizeof *x);
    for (int k = 0; k < 5; k++) {
        aeroserv_structure_get_derivative(s, xk, L, NULL, d);
        for (int i = 0; i < m; i++) xk[i] = x0[i] + aeroserv__rk5_alpha[k] * dt * d[i];
    }
    memcpy(x, xk, (size_t)m * sizeof *x);
    return AEROSERV_OK;
}

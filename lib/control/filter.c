/* Digital Butterworth low-pass filters (sine and tangent forms) as cascaded sections.
 * Derivation of the sine-Butterworth poles: docs/control-filter-actuator.md. */
#include <cblas.h>
#include <complex.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/filter.h"
#include "control_internal.h"

#define PI 3.14159265358979323846
#define MAX_SECTIONS ((AEROSERV_FILTER_MAX_ORDER + 1) / 2)

/* (b0 + b1 w + b2 w^2) / (1 + a1 w + a2 w^2), w = z^-1; nz zeros at z = -1 (b = b0 (1 + w)^nz)
 * or none (nz = 0: b = b0). */
typedef struct section {
    double b0, b1, b2, a1, a2;
    int nz;
    int order;      /* 1 or 2 */
    double s1, s2;  /* transposed direct form II state */
} section;

#define NMAX AEROSERV_FILTER_MAX_ORDER

/* The analog kind: x' = A x + B u, y = x[n-1] (the last section's output), stepped exactly
 * for an input linear over each step: x+ = Phi x + G0 u_prev + G1 (u - u_prev). */
typedef struct analog {
    double Phi[NMAX * NMAX], G0[NMAX], G1[NMAX];
    double x[NMAX], xn[NMAX];  /* state and scratch */
    double zeta[MAX_SECTIONS]; /* damping sin(psi_k) of each pair, for the response */
    int out;                   /* index of the output state */
} analog;

struct aeroserv_filter {
    aeroserv__err err;
    aeroserv_filter_params p;
    int n_sec;
    section sec[MAX_SECTIONS];
    double pole_re[AEROSERV_FILTER_MAX_ORDER], pole_im[AEROSERV_FILTER_MAX_ORDER];
    analog an;
    /* the input seen so far: set by the analog step and by aeroserv_filter_feed() */
    struct {
        int started;    /* 0 until instant 0 */
        double x_prev;  /* input at the previous sample (the end of the previous interval) */
        double pos;     /* feed, digital: time since the latest own instant, units of dt, in [0, 1) */
        double y_held;  /* feed, digital: output of the latest own instant */
    } in;
};

void aeroserv_filter_params_init(aeroserv_filter_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->kind = AEROSERV_FILTER_SINE_BUTTERWORTH;
    p->order = 10;
    p->dt = 0.05;
    p->omega_c = 1.0;
}

void aeroserv_filter_destroy(aeroserv_filter *f) { free(f); }

const char *aeroserv_filter_last_error(const aeroserv_filter *f) { return f ? f->err.text : ""; }

int aeroserv_filter_get_section_count(const aeroserv_filter *f) { return f ? f->n_sec : 0; }

/* Second-order section from the pole p (upper half-plane) and its conjugate, given
 * delta = 1 - p computed without cancellation. */
static void set_pair(section *s, double complex delta)
{
    double dr = creal(delta), di = cimag(delta);
    s->a1 = -2.0 + 2.0 * dr;                                  /* -2 Re p */
    s->a2 = (1.0 - dr) * (1.0 - dr) + di * di;                /* |p|^2 */
    s->order = 2;
}

/* Sine-Butterworth: roots of 1 + u(z)^n, u(z) = -(z - 1)^2 / (4 z s^2), s = sin(theta_c/2).
 * For u_k = exp(i pi (2k+1)/n): z^2 - (2 - 4 s^2 u_k) z + 1 = 0, roots p and 1/p,
 * p = 1 - 2 s^2 u - 2 s sqrt(-u (1 - s^2 u)) (sign chosen so that |p| < 1). */
static void design_sine(aeroserv_filter *f, int n, double theta_c)
{
    double s = sin(0.5 * theta_c);
    int m = 0, np = 0;
    for (int k = n / 2 - 1; k >= 0; k--) {  /* least resonant pair first */
        double ang = PI * (double)(2 * k + 1) / (double)n;
        double complex u = cos(ang) + I * sin(ang);
        double complex w = csqrt(-u * (1.0 - s * s * u));
        double complex d1 = 2.0 * s * s * u + 2.0 * s * w;   /* 1 - p for the root p = 1 - d1 */
        double complex d2 = 2.0 * s * s * u - 2.0 * s * w;
        double complex delta = cabs(1.0 - d1) < cabs(1.0 - d2) ? d1 : d2;
        double complex p = 1.0 - delta;
        if (cimag(p) < 0) {
            p = conj(p);
            delta = conj(delta);
        }
        section *sc = &f->sec[m++];
        set_pair(sc, delta);
        sc->nz = 0;
        sc->b0 = (1.0 + sc->a1) + sc->a2;  /* unit DC gain (exact sum when p is near 1) */
        sc->b1 = sc->b2 = 0.0;
        f->pole_re[np] = creal(p), f->pole_im[np++] = cimag(p);
        f->pole_re[np] = creal(p), f->pole_im[np++] = -cimag(p);
    }
    if (n % 2) {  /* u = -1: real pole p = 1 + 2 s^2 - 2 s sqrt(1 + s^2) */
        double delta = 2.0 * s * (sqrt(1.0 + s * s) - s);
        section *sc = &f->sec[m++];
        sc->a1 = -(1.0 - delta);
        sc->a2 = 0.0;
        sc->b0 = 1.0 + sc->a1;
        sc->b1 = sc->b2 = 0.0;
        sc->nz = 0;
        sc->order = 1;
        f->pole_re[np] = 1.0 - delta, f->pole_im[np++] = 0.0;
    }
    f->n_sec = m;
}

/* Tangent (bilinear) Butterworth: analog prototype poles W exp(i phi_k) with W = tan(theta_c/2),
 * phi_k = pi/2 + pi (2k+1)/(2n), mapped by s = (z - 1)/(z + 1). */
static void design_tangent(aeroserv_filter *f, int n, double theta_c)
{
    double W = tan(0.5 * theta_c);
    int m = 0, np = 0;
    for (int k = n / 2 - 1; k >= 0; k--) {
        double psi = PI * (double)(2 * k + 1) / (double)(2 * n);  /* -cos(phi_k) = sin(psi) */
        double a0 = 1.0 + 2.0 * W * sin(psi) + W * W;
        section *sc = &f->sec[m++];
        sc->a1 = 2.0 * (W * W - 1.0) / a0;
        sc->a2 = (1.0 - 2.0 * W * sin(psi) + W * W) / a0;
        double g = 0.25 * ((1.0 + sc->a1) + sc->a2);  /* = W^2 / a0: unit DC gain */
        sc->b0 = g, sc->b1 = 2.0 * g, sc->b2 = g;
        sc->nz = 2;
        sc->order = 2;
        double complex sa = W * (-sin(psi) + I * cos(psi));
        double complex p = (1.0 + sa) / (1.0 - sa);
        f->pole_re[np] = creal(p), f->pole_im[np++] = fabs(cimag(p));
        f->pole_re[np] = creal(p), f->pole_im[np++] = -fabs(cimag(p));
    }
    if (n % 2) {
        section *sc = &f->sec[m++];
        sc->a1 = -(1.0 - W) / (1.0 + W);
        sc->a2 = 0.0;
        double g = 0.5 * (1.0 + sc->a1);  /* = W / (1 + W) */
        sc->b0 = g, sc->b1 = g, sc->b2 = 0.0;
        sc->nz = 1;
        sc->order = 1;
        f->pole_re[np] = (1.0 - W) / (1.0 + W), f->pole_im[np++] = 0.0;
    }
    f->n_sec = m;
}

/* ---- the analog Butterworth, stepped exactly under a piecewise-linear input ----------- */

/* exp(M) of an m x m row-major matrix by scaling and squaring of its Taylor series: M is
 * scaled by 2^-s to a 1-norm <= 1/2, where 24 terms leave a remainder below 1e-30 of the
 * sum; then s squarings (Moler and Van Loan's method 3). work: 3 m^2 doubles. */
static void expm(int m, const double *M, double *E, double *work)
{
    const size_t mm = (size_t)m * (size_t)m;
    double nrm = 0;
    for (int j = 0; j < m; j++) {
        double c = 0;
        for (int i = 0; i < m; i++) c += fabs(M[(size_t)i * (size_t)m + (size_t)j]);
        if (c > nrm) nrm = c;
    }
    int sq = 0;
    double scale = 1.0;
    while (nrm * scale > 0.5 && sq < 1000) scale *= 0.5, sq++;
    double *T = work, *P = work + mm, *Q = work + 2 * mm;
    for (size_t k = 0; k < mm; k++) T[k] = M[k] * scale;
    memset(E, 0, mm * sizeof *E);
    for (int i = 0; i < m; i++) E[(size_t)i * (size_t)m + (size_t)i] = 1.0;
    memcpy(P, E, mm * sizeof *P);  /* the current term T^k / k! */
    for (int k = 1; k <= 24; k++) {
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, m, m, m, 1.0 / (double)k, P, m, T, m, 0.0, Q, m);
        memcpy(P, Q, mm * sizeof *P);
        for (size_t i = 0; i < mm; i++) E[i] += P[i];
    }
    for (int k = 0; k < sq; k++) {
        cblas_dgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, m, m, m, 1.0, E, m, E, m, 0.0, Q, m);
        memcpy(E, Q, mm * sizeof *E);
    }
}

/* Analog prototype in cascade form, scaled states: a pair (ψ_k = π(2k+1)/(2n), damping
 * ζ = sin ψ_k) as z1' = ωc z2, z2' = ωc (v - z1) - 2 ζ ωc z2 (output z1), the first-order
 * section as z' = ωc (v - z); v is the previous section's output, u for the first. The
 * section order is the digital one's (least resonant pair first, the real pole last). The
 * exact step for u linear over [0, h] comes from the exponential of Van Loan's augmented
 * matrix [[A h, B h, 0], [0, 0, 1], [0, 0, 0]]: x(h) = Phi x(0) + G0 u(0) + G1 (u(h) - u(0)). */
static void design_analog(aeroserv_filter *f, int n, double wc, double h)
{
    double A[NMAX * NMAX] = {0}, B[NMAX] = {0};
    int i = 0, v = -1, np = 0, m = 0;
    for (int k = n / 2 - 1; k >= 0; k--) {
        double psi = PI * (double)(2 * k + 1) / (double)(2 * n);
        A[i * n + i + 1] = wc;
        A[(i + 1) * n + i] = -wc;
        A[(i + 1) * n + i + 1] = -2.0 * sin(psi) * wc;
        if (v < 0)
            B[i + 1] = wc;
        else
            A[(i + 1) * n + v] = wc;
        v = i;
        i += 2;
        f->pole_re[np] = -wc * sin(psi), f->pole_im[np++] = wc * cos(psi);
        f->pole_re[np] = -wc * sin(psi), f->pole_im[np++] = -wc * cos(psi);
        f->an.zeta[m] = sin(psi);
        f->sec[m].order = 2, m++;
    }
    if (n % 2) {
        A[i * n + i] = -wc;
        if (v < 0)
            B[i] = wc;
        else
            A[i * n + v] = wc;
        v = i;
        f->pole_re[np] = -wc, f->pole_im[np++] = 0.0;
        f->sec[m].order = 1, m++;
    }
    f->n_sec = m;
    f->an.out = v;
    const int ma = n + 2;
    double M[(NMAX + 2) * (NMAX + 2)] = {0}, E[(NMAX + 2) * (NMAX + 2)], work[3 * (NMAX + 2) * (NMAX + 2)];
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < n; c++) M[r * ma + c] = A[r * n + c] * h;
        M[r * ma + n] = B[r] * h;
    }
    M[n * ma + n + 1] = 1.0;
    expm(ma, M, E, work);
    for (int r = 0; r < n; r++) {
        for (int c = 0; c < n; c++) f->an.Phi[r * n + c] = E[r * ma + c];
        f->an.G0[r] = E[r * ma + n];
        f->an.G1[r] = E[r * ma + n + 1];
    }
}

#define RANGE(cond, fmt, ...)                                                             \
    do {                                                                                  \
        if (!(cond)) {                                                                    \
            st = aeroserv__fail(&e, AEROSERV_ERR_OUT_OF_RANGE, "filter: " fmt, __VA_ARGS__); \
            goto fail;                                                                    \
        }                                                                                 \
    } while (0)

aeroserv_status aeroserv_filter_create(const aeroserv_filter_params *pp, aeroserv_filter **out)
{
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!pp || pp->struct_size < offsetof(aeroserv_filter_params, log)) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_filter_params p;
    aeroserv_filter_params_init(&p);
    memcpy(&p, pp, pp->struct_size < sizeof p ? pp->struct_size : sizeof p);
    p.struct_size = sizeof p;
    aeroserv__err e;
    aeroserv__err_init(&e, p.log, p.log_user);
    aeroserv_status st = AEROSERV_OK;
    aeroserv_filter *f = NULL;
    RANGE(p.kind == AEROSERV_FILTER_SINE_BUTTERWORTH || p.kind == AEROSERV_FILTER_TANGENT_BUTTERWORTH ||
              p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH,
          "kind = %d: unknown (0 = sine-Butterworth, 1 = tangent-Butterworth, 2 = analog Butterworth)", (int)p.kind);
    RANGE(p.order >= 1 && p.order <= AEROSERV_FILTER_MAX_ORDER, "order = %d: out of range [1, %d]", p.order,
          AEROSERV_FILTER_MAX_ORDER);
    RANGE(isfinite(p.dt) && p.dt > 0, "dt = %g: must be > 0", p.dt);
    if (p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH)
        RANGE(isfinite(p.omega_c) && p.omega_c > 0 && p.omega_c * p.dt <= 1e6,
              "omega_c = %g: out of range (0, 1e6/dt = %g]", p.omega_c, 1e6 / p.dt);
    else
        RANGE(isfinite(p.omega_c) && p.omega_c > 0 && p.omega_c * p.dt < PI,
              "omega_c = %g: out of range (0, pi/dt = %g)", p.omega_c, PI / p.dt);
    f = calloc(1, sizeof *f);
    if (!f) {
        st = aeroserv__fail(&e, AEROSERV_ERR_NO_MEMORY, "filter: out of memory");
        goto fail;
    }
    f->err = e;
    f->p = p;
    if (p.kind == AEROSERV_FILTER_SINE_BUTTERWORTH)
        design_sine(f, p.order, p.omega_c * p.dt);
    else if (p.kind == AEROSERV_FILTER_TANGENT_BUTTERWORTH)
        design_tangent(f, p.order, p.omega_c * p.dt);
    else
        design_analog(f, p.order, p.omega_c, p.dt);
    *out = f;
    return AEROSERV_OK;
fail:
    free(f);
    aeroserv__export_error(&e, pp->struct_size >= offsetof(aeroserv_filter_params, error_text_size) + sizeof(size_t)
                                   ? pp->error_text
                                   : NULL,
                           pp->struct_size >= offsetof(aeroserv_filter_params, error_text_size) + sizeof(size_t)
                               ? pp->error_text_size
                               : 0);
    return st;
}

aeroserv_status aeroserv_filter_step(aeroserv_filter *f, double x, double *y)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (!y) return aeroserv__fail(&f->err, AEROSERV_ERR_INVALID_ARG, "filter: step: y is NULL");
    if (!isfinite(x)) return aeroserv__fail(&f->err, AEROSERV_ERR_INVALID_ARG, "filter: step: x = %g: not finite", x);
    if (f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH) {
        analog *an = &f->an;
        const int n = f->p.order;
        if (f->in.started) {
            const double x0 = f->in.x_prev;
            cblas_dgemv(CblasRowMajor, CblasNoTrans, n, n, 1.0, an->Phi, n, an->x, 1, 0.0, an->xn, 1);
            cblas_daxpy(n, x0, an->G0, 1, an->xn, 1);
            cblas_daxpy(n, x - x0, an->G1, 1, an->xn, 1);
            memcpy(an->x, an->xn, (size_t)n * sizeof an->x[0]);
        }
        f->in.started = 1;
        f->in.x_prev = x;
        *y = an->x[an->out];
        return AEROSERV_OK;
    }
    double v = x;
    for (int j = 0; j < f->n_sec; j++) {
        section *s = &f->sec[j];
        double out = s->b0 * v + s->s1;
        s->s1 = s->b1 * v - s->a1 * out + s->s2;
        s->s2 = s->b2 * v - s->a2 * out;
        v = out;
    }
    *y = v;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_filter_feed(aeroserv_filter *f, double x, double span, double *y)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (!y) return aeroserv__fail(&f->err, AEROSERV_ERR_INVALID_ARG, "filter: feed: y is NULL");
    if (!isfinite(x)) return aeroserv__fail(&f->err, AEROSERV_ERR_INVALID_ARG, "filter: feed: x = %g: not finite", x);
    const double dt = f->p.dt;
    if (f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH) {
        if (f->in.started && !(fabs(span - dt) <= 1e-9 * dt))
            return aeroserv__fail(&f->err, AEROSERV_ERR_OUT_OF_RANGE,
                                  "filter: feed: span = %.17g: the analog filter steps exactly over dt = %.17g only",
                                  span, dt);
        return aeroserv_filter_step(f, x, y);
    }
    if (!f->in.started) { /* instant 0 */
        aeroserv_status st = aeroserv_filter_step(f, x, &f->in.y_held);
        if (st != AEROSERV_OK) return st;
        f->in.started = 1;
        f->in.x_prev = x;
        f->in.pos = 0.0;
        *y = f->in.y_held;
        return AEROSERV_OK;
    }
    if (!(span > 0 && isfinite(span)))
        return aeroserv__fail(&f->err, AEROSERV_ERR_OUT_OF_RANGE, "filter: feed: span = %g: must be > 0", span);
    const double r = span / dt;
    if (!(r <= 1e7))
        return aeroserv__fail(&f->err, AEROSERV_ERR_OUT_OF_RANGE,
                              "filter: feed: span = %g: more than 1e7 filter intervals of dt = %g", span, dt);
    const double p0 = f->in.pos, x0 = f->in.x_prev;
    double pe = p0 + r;
    /* an end within 1e-9 of an own instant is that instant: the sampling instants of a
     * caller whose step divides a whole number of filter intervals meet one exactly */
    const double near = floor(pe + 0.5);
    if (near >= 1.0 && fabs(pe - near) <= 1e-9) pe = near;
    for (double j = 1.0; j <= pe; j += 1.0) {
        const double s = (j - p0) / (pe - p0);
        aeroserv_status st = aeroserv_filter_step(f, s >= 1.0 ? x : x0 + s * (x - x0), &f->in.y_held);
        if (st != AEROSERV_OK) return st;
    }
    f->in.pos = pe - floor(pe);
    f->in.x_prev = x;
    *y = f->in.y_held;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_filter_reset(aeroserv_filter *f)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    for (int j = 0; j < f->n_sec; j++) f->sec[j].s1 = f->sec[j].s2 = 0.0;
    memset(f->an.x, 0, sizeof f->an.x);
    memset(&f->in, 0, sizeof f->in);
    aeroserv__err_clear(&f->err);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_filter_get_response(const aeroserv_filter *f, double omega, double *magnitude,
                                             double *phase)
{
    if (!f) return AEROSERV_ERR_INVALID_ARG;
    if (f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH) {
        if (!(omega >= 0) || isinf(omega)) return AEROSERV_ERR_OUT_OF_RANGE;
        const double wc = f->p.omega_c;
        double mag = 1.0, ph = 0.0;
        for (int j = 0; j < f->n_sec; j++) {
            const section *s = &f->sec[j];
            if (s->order == 2) { /* wc^2 / (wc^2 - w^2 + 2 i zeta wc w): arg of the denominator in [0, pi] */
                double dr = wc * wc - omega * omega, di = 2.0 * f->an.zeta[j] * wc * omega;
                mag *= wc * wc / hypot(dr, di);
                ph -= atan2(di, dr);
            } else {
                mag *= wc / hypot(wc, omega);
                ph -= atan2(omega, wc);
            }
        }
        if (magnitude) *magnitude = mag;
        if (phase) *phase = ph;
        return AEROSERV_OK;
    }
    double th = omega * f->p.dt;
    if (!(omega >= 0) || th > PI) {
        /* const handle: the message cannot be recorded; the status says it all */
        return AEROSERV_ERR_OUT_OF_RANGE;
    }
    double c1 = cos(th), s1 = sin(th), c2 = cos(2.0 * th), s2 = sin(2.0 * th);
    double mag = 1.0, ph = 0.0;
    for (int j = 0; j < f->n_sec; j++) {
        const section *s = &f->sec[j];
        /* denominator 1 + a1 e^{-i th} + a2 e^{-2 i th}: its argument lies in (-pi, pi) because
         * each factor 1 - p e^{-i th} (|p| < 1) has a positive real part */
        double dr = 1.0 + s->a1 * c1 + s->a2 * c2, di = -(s->a1 * s1 + s->a2 * s2);
        mag *= s->b0 / hypot(dr, di);
        ph -= atan2(di, dr);
        if (s->nz > 0) {  /* b0 (1 + e^{-i th})^nz = b0 (2 cos(th/2))^nz e^{-i nz th/2} */
            mag *= pow(2.0 * cos(0.5 * th), (double)s->nz);
            ph -= 0.5 * (double)s->nz * th;
        }
    }
    if (magnitude) *magnitude = th >= PI && f->p.kind == AEROSERV_FILTER_TANGENT_BUTTERWORTH ? 0.0 : fabs(mag);
    if (phase) *phase = ph;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_filter_get_sections(const aeroserv_filter *f, double *sos, size_t n_sections)
{
    if (!f || !sos) return AEROSERV_ERR_INVALID_ARG;
    if (f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH) return AEROSERV_ERR_UNSUPPORTED;
    if (n_sections != (size_t)f->n_sec) return AEROSERV_ERR_SIZE_MISMATCH;
    for (int j = 0; j < f->n_sec; j++) {
        const section *s = &f->sec[j];
        double *r = sos + (size_t)j * AEROSERV_FILTER_SECTION_COEFFS;
        r[0] = s->b0, r[1] = s->b1, r[2] = s->b2, r[3] = 1.0, r[4] = s->a1, r[5] = s->a2;
    }
    return AEROSERV_OK;
}

aeroserv_status aeroserv_filter_get_poles(const aeroserv_filter *f, double *re, double *im, size_t n)
{
    if (!f || !re || !im) return AEROSERV_ERR_INVALID_ARG;
    if (n != (size_t)f->p.order) return AEROSERV_ERR_SIZE_MISMATCH;
    for (size_t k = 0; k < n; k++) re[k] = f->pole_re[k], im[k] = f->pole_im[k];
    return AEROSERV_OK;
}

/* ---- checkpoint state: the two delay values of each section ---------------------------- */

size_t aeroserv__filter_state_len(const aeroserv_filter *f)
{
    /* analog: the state, the previous input and the started flag */
    /* digital: the sections' delays and the feed state (started, previous input, phase, held output) */
    return f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH ? (size_t)f->p.order + 2 : 2 * (size_t)f->n_sec + 4;
}

void aeroserv__filter_state_save(const aeroserv_filter *f, double *v)
{
    if (f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH) {
        const int n = f->p.order;
        for (int i = 0; i < n; i++) v[i] = f->an.x[i];
        v[n] = f->in.x_prev;
        v[n + 1] = (double)f->in.started;
        return;
    }
    for (int j = 0; j < f->n_sec; j++) {
        v[2 * j] = f->sec[j].s1;
        v[2 * j + 1] = f->sec[j].s2;
    }
    double *w = v + 2 * f->n_sec;
    w[0] = (double)f->in.started, w[1] = f->in.x_prev, w[2] = f->in.pos, w[3] = f->in.y_held;
}

void aeroserv__filter_state_load(aeroserv_filter *f, const double *v)
{
    if (f->p.kind == AEROSERV_FILTER_ANALOG_BUTTERWORTH) {
        const int n = f->p.order;
        for (int i = 0; i < n; i++) f->an.x[i] = v[i];
        f->in.x_prev = v[n];
        f->in.started = v[n + 1] != 0.0;
        return;
    }
    for (int j = 0; j < f->n_sec; j++) {
        f->sec[j].s1 = v[2 * j];
        f->sec[j].s2 = v[2 * j + 1];
    }
    const double *w = v + 2 * f->n_sec;
    f->in.started = w[0] != 0.0, f->in.x_prev = w[1], f->in.pos = w[2], f->in.y_held = w[3];
}

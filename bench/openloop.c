/* bench/openloop: 3-DOF NACA 64A006 section of the paper's Fig. 10 (a -0.2, x_alpha 0.2,
 * r_alpha 0.55, omega_h/omega_alpha 0.3, mu 50, flap c_beta 0.5, x_beta 0.008, r_beta 0.06,
 * omega_beta/omega_alpha 1.5) at M = 0.85, U = 3, plunge-velocity impulse -0.01 c omega_a,
 * on the paper-size mesh: dual time for `periods` structural periods, explicit for
 * `explicit_periods` (its cost per period is then extrapolated).
 *   openloop [NACA64A006:ns:nl] [periods=15] [explicit_periods=0.5] [steps_per_period=64] [inner]
 * inner: "default" (the library's dual-time defaults: Newton-Krylov, the held JST switch,
 * 4 orders, at most 30, the inner iterations started from the extrapolated state), "w^n"
 * (the same started from w^n, as before the predictor) or "0.2" (LU-SGS, the switch of the
 * iterate, 2 orders, at most 100, from w^n: the figures of bench/README.md before 0.3). */
#include <aeroserv/coupled.h>
#include <aeroserv/deform.h>
#include <math.h>
#include <string.h>

#include "bench_common.h"

typedef struct run {
    double wall, periods, h, alpha, beta;
    long steps, inner, capped, krylov;
} run;

static run simulate(const char *spec, int scheme, double periods, int spp, int old_inner, int from_wn)
{
    aeroserv_mesh *m = bench_mesh(spec);
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = 0.85;
    fp.moment_x = 0.4;
    if (old_inner) fp.jst_switch = AEROSERV_JST_SWITCH_CURRENT;
    aeroserv_flow *f = NULL;
    if (aeroserv_flow_create(&fp, &f) != AEROSERV_OK) exit(1);
    aeroserv_flow_steady_opts so;
    aeroserv_flow_steady_opts_init(&so);
    so.orders = 8;
    aeroserv_flow_solve_steady(f, &so, NULL);
    aeroserv_structure_params sp;
    aeroserv_structure_params_init(&sp);
    sp.n_dof = 3;
    sp.r_alpha2 = 0.3025;
    sp.omega_h_ratio = 0.3;
    sp.mu = 50;
    sp.mach = 0.85;
    sp.u_reduced = 3.0;
    aeroserv_structure *s = NULL;
    if (aeroserv_structure_create(&sp, &s) != AEROSERV_OK) exit(1);
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = m;
    dp.pivot_x = 0.4;
    aeroserv_deformer *d = NULL;
    if (aeroserv_deformer_create(&dp, &d) != AEROSERV_OK) exit(1);
    const double wa = aeroserv_structure_get_omega_alpha(s), period = 2 * 3.14159265358979323846 / wa;
    double dt;
    if (scheme == AEROSERV_COUPLED_DUAL)
        dt = period / spp;
    else
        aeroserv_flow_get_stable_dt(f, &dt);
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    cp.flow = f;
    cp.structure = s;
    cp.deformer = d;
    cp.scheme = scheme;
    cp.dt = dt;
    cp.pivot_x = 0.4;
    if (old_inner) { /* the coupled defaults until 0.3 */
        cp.dual_max_inner = 100;
        cp.dual_orders = 2;
        cp.dual_scheme = AEROSERV_STEADY_LUSGS;
    }
    if (old_inner || from_wn) cp.dual_start = AEROSERV_DUAL_START_PREVIOUS;
    aeroserv_coupled *c = NULL;
    if (aeroserv_coupled_create(&cp, &c) != AEROSERV_OK) exit(1);
    double dq[3] = {-0.01 * wa / 0.5, 0, 0};
    aeroserv_coupled_add_velocity(c, dq);
    run r;
    memset(&r, 0, sizeof r);
    long n = (long)ceil(periods * period / dt);
    const long krylov0 = aeroserv_flow_get_krylov_total(f);
    double t0 = bench_now();
    for (long k = 0; k < n; k++) {
        if (aeroserv_coupled_step(c) != AEROSERV_OK) {
            fprintf(stderr, "%s\n", aeroserv_coupled_last_error(c));
            exit(1);
        }
        aeroserv_coupled_report rep;
        aeroserv_coupled_get_report(c, &rep);
        r.inner += rep.inner;
    }
    r.wall = bench_now() - t0;
    r.krylov = aeroserv_flow_get_krylov_total(f) - krylov0;
    r.steps = n;
    r.capped = aeroserv_coupled_get_unconverged(c);
    r.periods = (double)n * dt / period;
    double q[3];
    aeroserv_coupled_get_state(c, q, NULL);
    r.h = q[0];
    r.alpha = q[1] * 180 / 3.14159265358979323846;
    r.beta = q[2] * 180 / 3.14159265358979323846;
    aeroserv_coupled_destroy(c);
    aeroserv_deformer_destroy(d);
    aeroserv_structure_destroy(s);
    aeroserv_flow_destroy(f);
    aeroserv_mesh_destroy(m);
    return r;
}

int main(int argc, char **argv)
{
    const char *spec = argc > 1 ? argv[1] : "NACA64A006:128:32";
    double periods = argc > 2 ? atof(argv[2]) : 15, pexp = argc > 3 ? atof(argv[3]) : 0.5;
    int spp = argc > 4 ? atoi(argv[4]) : 64;
    const int old_inner = argc > 5 && strcmp(argv[5], "0.2") == 0;
    const int from_wn = argc > 5 && strcmp(argv[5], "w^n") == 0;
    run dual = simulate(spec, AEROSERV_COUPLED_DUAL, periods, spp, old_inner, from_wn);
    printf("mesh           %s\n", spec);
    printf("dual time      %.2f periods, %ld steps (%d per period), inner iterations %s: %.1f per step, %ld steps at "
           "the cap: %.2f s, %.2f s per period\n",
           dual.periods, dual.steps, spp, old_inner ? "of 0.2 (LU-SGS, 2 orders, at most 100)"
           : from_wn ? "at the defaults, started from w^n"
                     : "at the defaults",
           (double)dual.inner / (double)dual.steps, dual.capped, dual.wall, dual.wall / dual.periods);
    if (dual.krylov > 0)
        printf("               GMRES: %.1f iterations per inner iteration, %.1f per step\n",
               (double)dual.krylov / (double)dual.inner, (double)dual.krylov / (double)dual.steps);
    printf("               final h/b %+.5f, alpha %+.4f deg, beta %+.4f deg\n", dual.h, dual.alpha, dual.beta);
    if (pexp > 0) {
        run ex = simulate(spec, AEROSERV_COUPLED_EXPLICIT, pexp, 0, 0, 0);
        printf("explicit RK5   %.2f periods, %ld steps: %.2f s, %.2f s per period (%.0f s for %g periods)\n", ex.periods,
               ex.steps, ex.wall, ex.wall / ex.periods, ex.wall / ex.periods * periods, periods);
        printf("speed-up       %.1fx per period\n", (ex.wall / ex.periods) / (dual.wall / dual.periods));
    }
    printf("peak memory    %.1f MiB\n", bench_peak_mib());
    return 0;
}

/* aeroserv openloop: the free response of the typical section in Euler flow (the paper's
 * Figs. 7-9 and 11), and the helpers shared with aeroserv flutter and linflutter. */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/checkpoint.h"
#include "app.h"
#include "openloop.h"
#include "outputs.h"
#include "progress.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MAX_SNAPSHOTS 64

/* ---- the section and the coupled system of a case --------------------------------- */

static void report_at(const aeroserv_case *c, const char *section, const char *key, const char *why)
{
    char origin[1024];
    app_key_origin(c, section, key, origin, sizeof origin);
    app_error("%s: %s", origin, why);
}

int ol_config_read(const aeroserv_case *c, ol_config *cfg)
{
    memset(cfg, 0, sizeof *cfg);
    cfg->c = c;
    aeroserv_structure_params *sp = &cfg->sp;
    aeroserv_case_get_structure_params(c, sp);
    cfg->x_ea = 0.5 * (1.0 + sp->a);
    cfg->x_hinge = 0.5 * (1.0 + sp->c_beta);
    cfg->dual = strcmp(app_string(c, "openloop", "scheme"), "dual") == 0;
    cfg->steps_per_period = app_int(c, "openloop", "steps_per_period");
    cfg->periods = app_real(c, "openloop", "periods");
    cfg->max_inner = (int)app_int(c, "openloop", "dual_max_inner");
    cfg->orders = app_real(c, "openloop", "dual_orders");
    cfg->dual_scheme = app_dual_scheme(c, "openloop");
    cfg->dual_cfl = app_real(c, "openloop", "dual_cfl");
    cfg->q0[0] = app_real(c, "openloop", "h0");
    cfg->q0[1] = app_real(c, "openloop", "alpha0") * DEG;
    cfg->q0[2] = app_real(c, "openloop", "beta0") * DEG;
    /* dh/dt = hdot0 c omega_alpha, so d(h/b)/d(omega_alpha t) = hdot0 c / b = 2 hdot0 */
    cfg->qd0_scaled[0] = 2.0 * app_real(c, "openloop", "hdot0");
    cfg->qd0_scaled[1] = app_real(c, "openloop", "alphadot0") * DEG;
    cfg->qd0_scaled[2] = 0.0;
    cfg->start_steady = strcmp(app_string(c, "openloop", "start"), "steady") == 0;
    if (sp->n_dof == 2 && cfg->q0[2] != 0) {
        report_at(c, "openloop", "beta0", "an initial flap angle needs [structure] n_dof = 3 (the 2-DOF flap is locked at 0)");
        return -1;
    }
    return 0;
}

aeroserv_structure *ol_create_structure(const aeroserv_case *c, const ol_config *cfg, double mach, double u,
                                        char *err, size_t err_size)
{
    aeroserv_structure_params sp = cfg->sp;
    sp.mach = mach;
    sp.u_reduced = u;
    return app_create_structure(c, &sp, err, err_size);
}

aeroserv_flow *ol_create_flow(const aeroserv_case *c, const aeroserv_mesh *mesh, double mach)
{
    aeroserv_flow_params fp;
    aeroserv_case_get_flow_params(c, AEROSERV_CASE_BIND_FLOW_AEROELASTIC, &fp);
    fp.mesh = mesh;
    fp.mach = mach;
    return app_create_flow_with(c, AEROSERV_CASE_BIND_FLOW_AEROELASTIC, &fp);
}

aeroserv_deformer *ol_create_deformer(const aeroserv_case *c, const aeroserv_mesh *mesh)
{
    return app_create_deformer(c, mesh, AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC);
}

/* ---- one run ------------------------------------------------------------------------ */

const char *ol_kind_name(aeroserv_response_kind k)
{
    switch (k) {
    case AEROSERV_RESPONSE_DECAYING: return "decaying";
    case AEROSERV_RESPONSE_GROWING: return "flutter (growing)";
    case AEROSERV_RESPONSE_LIMIT_CYCLE: return "limit cycle";
    case AEROSERV_RESPONSE_DIVERGENCE: return "divergence";
    case AEROSERV_RESPONSE_NEUTRAL: return "neutral";
    default: return "unknown";
    }
}

int ol_unstable(const ol_run *r)
{
    return r->unstable;
}

void ol_row(const ol_run *r, long step, double v[OL_NCOL])
{
    aeroserv_openloop_row w;
    memset(&w, 0, sizeof w);
    aeroserv_openloop_get_row(r->ol, step, &w);
    v[OL_T] = w.t;
    v[OL_WT] = w.t * r->omega_a / (2.0 * PI);
    v[OL_H] = w.h;
    v[OL_ALPHA] = w.alpha / DEG;
    v[OL_BETA] = w.beta / DEG;
    v[OL_CL] = w.cl;
    v[OL_CM] = w.cm;
    v[OL_CH] = w.ch;
}

/* The run is the library's (aeroserv_openloop, include/aeroserv/openloop.h), kept for its
 * history until ol_run_free. */
int ol_run_exec(ol_run *r)
{
    ol_run_free(r); /* an earlier run of this record */
    const ol_config *cfg = r->cfg;
    r->status = AEROSERV_OK;
    r->msg[0] = '\0';
    r->fail_step = 0;
    r->stopped = 0;
    r->rows = 0;
    r->step0 = 0;
    r->inner_total = 0;
    r->unconverged = 0;
    r->halved = 0;
    r->inner_last = 0;
    r->classified = 0;
    r->unstable = 0;
    r->breakdown = r->breakdown_growing = 0;
    r->kind = AEROSERV_RESPONSE_UNKNOWN;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_openloop_params op; /* [openloop], the velocities by this run's omega_alpha */
    aeroserv_case_get_openloop_params(cfg->c, r->st, &op);
    op.flow = r->flow;
    op.structure = r->st;
    op.deformer = r->def;
    op.periods = r->periods;
    op.error_text = err;
    op.error_text_size = sizeof err;
    aeroserv_openloop *ol = NULL;
    aeroserv_status st = aeroserv_openloop_create(&op, &ol);
    if (st != AEROSERV_OK) {
        snprintf(r->msg, sizeof r->msg, "%s", err[0] ? err : aeroserv_strerror(st));
        return -1;
    }
    r->ol = ol;
    r->omega_a = aeroserv_openloop_get_omega_alpha(ol);
    r->period = 2.0 * PI / r->omega_a;
    r->dt = aeroserv_openloop_get_dt(ol);
    r->dt_stable = aeroserv_openloop_get_stable_dt(ol);
    r->spp = aeroserv_openloop_get_steps_per_period(ol);
    r->total = aeroserv_openloop_get_total_steps(ol);
    if (r->restart_path && r->restart_path[0]) {
        if (aeroserv_openloop_checkpoint_read(ol, r->restart_path) != AEROSERV_OK) {
            snprintf(r->msg, sizeof r->msg, "restart: %s", aeroserv_openloop_last_error(ol));
            ol_run_free(r);
            return -1;
        }
        r->step0 = aeroserv_openloop_get_step_count(ol);
    }
    r->rows = (size_t)r->step0 + 1;
    r->cpl = aeroserv_openloop_get_coupled(ol);
    if (r->on_step && r->on_step(r->user, r, r->step0)) r->stopped = 1;
    const double t0 = progress_now();
    for (long s = r->step0 + 1; s <= r->total && !r->stopped; s++) {
        st = aeroserv_openloop_step(ol);
        if (st != AEROSERV_OK) {
            r->status = st;
            r->fail_step = s;
            snprintf(r->msg, sizeof r->msg, "%s", aeroserv_openloop_last_error(ol));
            break;
        }
        aeroserv_coupled_report rep;
        aeroserv_coupled_get_report(r->cpl, &rep);
        r->inner_last = rep.inner;
        r->rows = (size_t)s + 1;
        if (r->checkpoint_path && r->checkpoint_every > 0 && (s % r->checkpoint_every == 0 || s == r->total) &&
            (st = aeroserv_openloop_checkpoint_write(ol, r->checkpoint_path)) != AEROSERV_OK) {
            r->status = st;
            r->fail_step = s;
            snprintf(r->msg, sizeof r->msg, "%s", aeroserv_openloop_last_error(ol));
            break;
        }
        if (r->on_step && r->on_step(r->user, r, s)) r->stopped = 1;
    }
    r->wall_s = progress_now() - t0;
    aeroserv_openloop_result res;
    res.struct_size = sizeof res;
    if (aeroserv_openloop_get_result(ol, &res) == AEROSERV_OK) {
        r->inner_total = res.inner_total;
        r->unconverged = res.unconverged;
        r->halved = res.halved;
        r->classified = res.classified;
        r->kind = res.kind;
        r->dom = res.dominant;
        r->lco_amp = res.lco_amplitude / DEG;
        r->unstable = res.unstable;
        r->modal_classified = res.modal_classified;
        r->modal = res.modal;
        r->verdict_modal = res.verdict_modal;
        r->verdict = res.verdict;
        r->verdict_zeta = res.verdict_zeta;
        r->verdict_omega = res.verdict_omega;
        r->breakdown = res.breakdown;
        r->breakdown_growing = res.breakdown_growing;
    }
    r->spring_unconverged = aeroserv_coupled_get_spring_unconverged(r->cpl);
    r->cpl = NULL;
    return r->msg[0] ? 1 : 0;
}

void ol_run_free(ol_run *r)
{
    aeroserv_openloop_destroy(r->ol);
    r->ol = NULL;
    r->cpl = NULL;
    r->rows = 0;
}

/* ---- aeroserv openloop ----------------------------------------------------------------- */

typedef struct ol_app {
    progress prog;
    const aeroserv_mesh *mesh;
    const char *dir;
    int vtu;
    long snap_step[MAX_SNAPSHOTS];
    char snap_label[MAX_SNAPSHOTS][32];
    int n_snap;
    int failed;           /* a snapshot could not be written */
    double t_start;
    app_fields fields;    /* [output] fields_every: the series */
} ol_app;

/* [openloop] snapshots: comma-separated times in pitch periods, >= 0. */
static int parse_snapshots(const aeroserv_case *c, double *when, char labels[][32], int *n)
{
    const char *s = app_string(c, "openloop", "snapshots");
    *n = 0;
    while (*s) {
        while (*s == ' ' || *s == ',') s++;
        if (!*s) break;
        char *end;
        double v = strtod(s, &end);
        const char *q = end;
        while (*q == ' ') q++;
        if (end == s || !(v >= 0 && v <= 1e6) || (*q && *q != ',') || *n == MAX_SNAPSHOTS) {
            char why[160];
            snprintf(why, sizeof why, "expected at most %d comma-separated times in pitch periods, each >= 0",
                     MAX_SNAPSHOTS);
            report_at(c, "openloop", "snapshots", why);
            return -1;
        }
        snprintf(labels[*n], 32, "%.*s", (int)(end - s), s);
        when[(*n)++] = v;
        s = q;
    }
    return 0;
}

static int openloop_step(void *user, const ol_run *r, long step)
{
    ol_app *a = user;
    for (int k = 0; k < a->n_snap; k++) {
        if (a->snap_step[k] != step || !a->vtu) continue;
        char name[128], path[4200];
        snprintf(name, sizeof name, "flow_period_%s.vtu", a->snap_label[k]);
        app_path(path, sizeof path, a->dir, name);
        if (aeroserv_flow_write_vtu(r->flow, path) != AEROSERV_OK) {
            progress_clear(&a->prog);
            app_error("%s", aeroserv_flow_last_error(r->flow));
            a->failed = 1;
            return 1;
        }
    }
    double v[OL_NCOL];
    ol_row(r, step, v);
    if (app_fields_add(&a->fields, r->flow, step, v[OL_T]) != 0) {
        progress_clear(&a->prog);
        a->failed = 1;
        return 1;
    }
    if (a->prog.enabled && step > r->step0) {
        double el = progress_now() - a->t_start, rate = el > 0 ? (double)(step - r->step0) / el : 0;
        char eta[32];
        progress_format_time(rate > 0 ? (double)(r->total - step) / rate : -1, eta, sizeof eta);
        progress_show(&a->prog, step == r->total,
                      "step %ld/%ld  period %.2f/%g  t %.4g  inner %d  alpha %+.3f deg  h/b %+.4f  ETA %s", step,
                      r->total, v[OL_WT], r->periods, v[OL_T], r->inner_last, v[OL_ALPHA], v[OL_H], eta);
    }
    return 0;
}

static int write_history(const char *dir, const ol_run *r)
{
    out_file o;
    if (!out_open(&o, dir, "openloop_history.csv")) return -1;
    fprintf(o.f, "t,omega_alpha_t_over_2pi,h_over_b,alpha_deg,beta_deg,cl,cm,ch");
    out_conv_header(o.f, "");
    fputc('\n', o.f);
    for (size_t k = 0; k < r->rows; k++) {
        double v[OL_NCOL];
        ol_row(r, (long)k, v);
        fprintf(o.f, "%.10g,%.8f,%.12g,%.12g,%.12g,%.12g,%.12g,%.12g", v[OL_T], v[OL_WT], v[OL_H], v[OL_ALPHA],
                v[OL_BETA], v[OL_CL], v[OL_CM], v[OL_CH]);
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        if (aeroserv_openloop_get_step_convergence(r->ol, (long)k, &c) != AEROSERV_OK) c.known = 0;
        out_conv_row(o.f, &c);
        fputc('\n', o.f);
    }
    return out_close(&o);
}

static int write_plot(const char *dir, const char *name, int n_dof, const ol_run *r, double mach, double u)
{
    char png[4096], tmp[4200], hist[4200], script[8000];
    app_path(hist, sizeof hist, dir, "openloop_history.csv");
    out_png_paths(dir, "history.png", png, sizeof png, tmp, sizeof tmp);
    int len = snprintf(script, sizeof script,
                       "set terminal pngcairo size 1200,%d font 'sans,14'\n"
                       "set output '%s'\n"
                       "set datafile separator ','\n"
                       "set grid\n"
                       "set multiplot layout %d,1 title \"%s: M = %g, U = %g, %s\" noenhanced\n"
                       "set xlabel 'NONDIMENSIONAL TIME: {/Symbol w}_{/Symbol a}t/2{/Symbol p}'\n"
                       "set ylabel 'h/b'; plot '%s' skip 1 using 2:3 with lines lw 2 lc rgb '#c03020' notitle\n"
                       "set ylabel '{/Symbol a} (deg)'; plot '%s' skip 1 using 2:4 with lines lw 2 lc rgb '#3060a0' "
                       "notitle\n",
                       n_dof == 3 ? 1200 : 900, tmp, n_dof == 3 ? 3 : 2, name, mach, u,
                       r->classified ? ol_kind_name(r->kind) : "not classified", hist, hist);
    if (n_dof == 3)
        len += snprintf(script + len, sizeof script - (size_t)len,
                        "set ylabel '{/Symbol b} (deg)'; plot '%s' skip 1 using 2:5 with lines lw 2 lc rgb '#208040' "
                        "notitle\n",
                        hist);
    snprintf(script + len, sizeof script - (size_t)len, "unset multiplot\n");
    return app_gnuplot(script, tmp, png);
}

int cmd_openloop(const app_options *o)
{
    aeroserv_case *c = app_load_case(o);
    if (!c) return 1;
    int rc = 1;
    aeroserv_mesh *m = NULL;
    aeroserv_flow *flow = NULL;
    aeroserv_deformer *def = NULL;
    aeroserv_structure *st = NULL;
    char *sum = NULL;
    ol_run run;
    memset(&run, 0, sizeof run);
    ol_config cfg;
    ol_app app;
    memset(&app, 0, sizeof app);
    progress_init(&app.prog, 0);
    char dir[4096], chk[4200], restart[4096] = "";
    double snap_when[MAX_SNAPSHOTS];
    if (ol_config_read(c, &cfg) != 0) goto out;
    if (parse_snapshots(c, snap_when, app.snap_label, &app.n_snap) != 0) goto out;
    const double M = app_real(c, "flow", "mach"), U = cfg.sp.u_reduced;
    st = ol_create_structure(c, &cfg, M, U, NULL, 0);
    if (!st) goto out;
    if (aeroserv_case_get_path(c, "openloop", "restart", restart, sizeof restart) != AEROSERV_OK) {
        app_error("%s", aeroserv_case_last_error(c));
        goto out;
    }
    if (app_output_dir(c, dir, sizeof dir) != 0) goto out;
    m = app_build_mesh(c);
    if (!m) goto out;
    flow = ol_create_flow(c, m, M);
    if (!flow) goto out;
    def = ol_create_deformer(c, m);
    if (!def) goto out;
    aeroserv_mesh_counts nc;
    aeroserv_mesh_get_counts(m, &nc);
    const char *name = app_string(c, "case", "name");
    int vtu = 1, png = 1;
    aeroserv_case_get_bool(c, "output", "vtu", &vtu);
    aeroserv_case_get_bool(c, "output", "png", &png);

    /* the initial flow: steady about the section at rest on the undeformed grid */
    aeroserv_flow_steady_report srep;
    memset(&srep, 0, sizeof srep);
    double swall = 0;
    int sst = AEROSERV_OK;
    const int start_steady = cfg.start_steady && !restart[0];
    if (start_steady) {
        sst = app_run_steady(c, flow, o->quiet, "start: ", &srep, &swall, dir);
        if (sst != AEROSERV_OK && sst != AEROSERV_ERR_NOT_CONVERGED) goto out;
    }

    run.cfg = &cfg;
    run.flow = flow;
    run.def = def;
    run.st = st;
    run.periods = cfg.periods;
    run.on_step = openloop_step;
    run.user = &app;
    app_path(chk, sizeof chk, dir, "openloop.checkpoint");
    run.checkpoint_path = chk;
    run.checkpoint_every = app_int(c, "openloop", "checkpoint_every");
    run.restart_path = restart[0] ? restart : NULL;
    app.mesh = m;
    app.dir = dir;
    app.vtu = vtu;
    if (app_fields_open(c, dir, "openloop_fields", &app.fields) != 0) goto out;
    /* snapshot steps need the step count: periods * steps per period, known once the
     * step is; the run computes it the same way */
    {
        const double wa = aeroserv_structure_get_omega_alpha(st), period = 2 * PI / wa;
        double dts = 0;
        aeroserv_flow_get_stable_dt(flow, &dts);
        long spp = cfg.steps_per_period ? cfg.steps_per_period : cfg.dual ? 64 : (long)fmax(1, ceil(period / dts));
        for (int k = 0; k < app.n_snap; k++) app.snap_step[k] = lround(snap_when[k] * (double)spp);
    }
    progress_init(&app.prog, progress_wanted(c, o->quiet));
    app.t_start = progress_now();
    int er = ol_run_exec(&run);
    progress_clear(&app.prog);
    if (er < 0) {
        app_error("%s", run.msg);
        goto out;
    }
    if (app.failed) goto out;
    if (er > 0) app_error("%s", run.msg);
    if (write_history(dir, &run) != 0) goto out;

    if (cfg.dual && run.unconverged > 0)
        app_error("warning: %ld of %ld dual-time steps stopped at the inner-iteration cap ([openloop] dual_max_inner "
                  "= %d) short of the %g orders asked (docs/theory.md §7.1)",
                  run.unconverged, run.rows > 1 ? (long)run.rows - 1 : 0L, cfg.max_inner, cfg.orders);
    if (run.spring_unconverged > 0)
        app_error("warning: %ld grid moves stopped the flap-spring solve at its cap (100 000 sweeps) short of 1e-10",
                  run.spring_unconverged);
    /* summary */
    size_t cap = 8192, len = 0;
    sum = malloc(cap);
    if (!sum) {
        app_error("out of memory");
        goto out;
    }
#define ADD(...) app_appendf(sum, cap, &len, __VA_ARGS__)
    const aeroserv_structure_params *sp = &cfg.sp;
    ADD("aeroserv openloop: %s\n", name);
    ADD("  mesh           %zu nodes, %zu cells, %zu wall nodes\n", nc.n_nodes, nc.n_cells, nc.n_wall_nodes);
    ADD("  section        %d DOF: a %g, x_alpha %g, r_alpha^2 %g, omega_h/omega_alpha %g, mu %g\n", sp->n_dof, sp->a,
        sp->x_alpha, sp->r_alpha2, sp->omega_h_ratio, sp->mu);
    if (sp->n_dof == 3)
        ADD("  flap           c_beta %g, x_beta %g, r_beta^2 %g, omega_beta/omega_alpha %g, eta %g\n", sp->c_beta,
            sp->x_beta, sp->r_beta2, sp->omega_beta_ratio, sp->eta);
    ADD("  axes           elastic axis x/c = %g, hinge x/c = %g\n", cfg.x_ea, cfg.x_hinge);
    ADD("  flight         M %g, U %g (U/sqrt(mu) = %.5g), omega_alpha = %.6g a_inf/c, pitch period %.6g c/a_inf\n", M,
        U, U / sqrt(sp->mu), run.omega_a, run.period);
    if (run.restart_path)
        ADD("  initial        restarted from %s at step %ld\n", run.restart_path, run.step0);
    else
        ADD("  initial        h/b %g, alpha %g deg, beta %g deg; dh/dt %g c omega_alpha, dalpha/d(omega_alpha t) %g "
            "deg\n",
            cfg.q0[0], cfg.q0[1] / DEG, cfg.q0[2] / DEG, cfg.qd0_scaled[0] / 2, cfg.qd0_scaled[1] / DEG);
    ADD("  time step      %.6g (%ld per pitch period; explicit stable estimate %.6g), %g periods, %ld steps\n", run.dt,
        run.spp, run.dt_stable, run.periods, run.total);
    if (cfg.dual)
        ADD("  scheme         dual time (BDF2, %s), %.1f inner iterations per step on average (at most %d, %g "
            "orders); %ld redone as two halves; %ld of %ld steps stopped at the cap unconverged\n",
            cfg.dual_scheme == AEROSERV_STEADY_NEWTON ? "Newton-Krylov" : "LU-SGS",
            run.rows > 1 ? (double)run.inner_total / (double)(run.rows - 1) : 0.0, cfg.max_inner, cfg.orders,
            run.halved, run.unconverged, run.rows > 1 ? (long)run.rows - 1 : 0L);
    if (cfg.dual && run.ol) {
        long ent = 0;
        for (size_t k = 1; k < run.rows; k++) {
            aeroserv_step_convergence sc = {.struct_size = sizeof sc};
            if (aeroserv_openloop_get_step_convergence(run.ol, (long)k, &sc) == AEROSERV_OK && sc.known)
                ent += sc.entropy_redone;
        }
        char el[256];
        out_entropy_line(el, sizeof el, "", ent);
        ADD("%s", el);
    }
    else
        ADD("  scheme         explicit five-stage Runge-Kutta, flow and structure in the same stages (the paper's)\n");
    if (run.restart_path)
        ADD("  start          flow of the checkpoint\n");
    else if (start_steady)
        ADD("  start          steady flow at rest: %d iterations, %.2f orders%s, %.2f s\n", srep.iterations,
            srep.orders, sst == AEROSERV_OK ? "" : " (NOT converged)", swall);
    else
        ADD("  start          uniform freestream\n");
    ADD("  wall time      %.2f s (%.1f steps/s)\n", run.wall_s,
        run.wall_s > 0 ? (double)(run.rows - 1 - (size_t)run.step0) / run.wall_s : 0.0);
    if (er > 0) ADD("  BREAKDOWN      %s\n", run.msg);
    if (run.classified) {
        ADD("  response       %s", ol_kind_name(run.kind));
        if (run.kind == AEROSERV_RESPONSE_LIMIT_CYCLE) ADD(", pitch amplitude %.4g deg", run.lco_amp);
        ADD(": zeta %+.5f, omega/omega_alpha %.4f (fit confidence %.3f)\n", run.dom.zeta, run.dom.omega,
            run.dom.confidence);
    } else {
        ADD("  response       not classified (%zu samples)\n", run.rows);
    }
    if (run.modal_classified) {
        double w[3] = {0, 0, 0};
        aeroserv_structure_get_frequencies(run.st, w, NULL);
        ADD("  modes          every structural mode (in vacuo frequency): first half -> end of the record\n");
        for (int i = 0; i < run.modal.n_modes; i++) {
            const aeroserv_mode_response *md = &run.modal.modes[i];
            ADD("    mode %d (%.4g omega_alpha): %s, zeta %+.4f -> %s, zeta %+.5f; %.1f %% of the energy at the end%s\n",
                i + 1, w[i], ol_kind_name(md->transient), md->zeta_transient, ol_kind_name(md->end_state),
                md->zeta_end, 100.0 * md->energy_share, i == run.modal.dominant ? "  (dominant)" : "");
        }
        if (run.modal.n_poles > 0) {
            ADD("  aeroelastic    the poles of all coordinates (fit confidence %.3f), omega/omega_alpha, zeta, energy:",
                run.modal.pole_confidence);
            for (int i = 0; i < run.modal.n_poles; i++)
                ADD("%s %.4g %+.5f %.2g%s", i ? ";" : "", run.modal.poles[i].omega, run.modal.poles[i].zeta,
                    run.modal.poles[i].energy_share, run.modal.poles[i].significant ? "" : " (not counted)");
            ADD("\n");
        }
        ADD("  end state      %s -> %s: last cycle |h/b| %.4g, |alpha| %.4g deg", ol_kind_name(run.modal.transient),
            ol_kind_name(run.modal.end_state), run.modal.end_amplitude[0], run.modal.end_amplitude[1] / DEG);
        if (run.modal.n_modes == 3) ADD(", |beta| %.4g deg", run.modal.end_amplitude[2] / DEG);
        ADD("\n");
    }
    if (run.classified) {
        int by_poles = run.verdict_modal && run.modal.first_half_fitted;
        for (int i = 0; run.verdict_modal && i < run.modal.n_poles; i++) by_poles |= run.modal.poles[i].significant;
        ADD("  verdict        %s: %s, zeta %+.5f at omega/omega_alpha %.4f (docs/identify.md, \"The verdict\")\n",
            run.unstable ? "UNSTABLE" : "stable",
            by_poles ? "the least stable aeroelastic mode"
                     : run.verdict_modal ? "the dominant structural mode" : "the pitch history",
            run.verdict_zeta, run.verdict_omega);
    }
    double amax = 0, hmax = 0, last[OL_NCOL] = {0};
    for (size_t k = 0; k < run.rows; k++) {
        ol_row(&run, (long)k, last);
        amax = fmax(amax, fabs(last[OL_ALPHA]));
        hmax = fmax(hmax, fabs(last[OL_H]));
    }
    ADD("  final          omega_alpha t/2pi %.3f: h/b %+.5g, alpha %+.5g deg, beta %+.5g deg; max |h/b| %.4g, "
        "max |alpha| %.4g deg\n",
        last[OL_WT], last[OL_H], last[OL_ALPHA], last[OL_BETA], hmax, amax);
    if (run.checkpoint_every > 0) ADD("  checkpoint     %s every %ld steps\n", chk, run.checkpoint_every);
#undef ADD
    int wrc = out_write_text(dir, "summary.txt", sum);
    if (!o->quiet) {
        fputs(sum, stdout);
        printf("  results in     %s/\n", dir);
    }
    if (wrc != 0) goto out;
    if (png && !o->no_png && write_plot(dir, name, sp->n_dof, &run, M, U) < 0) goto out;
    rc = er == 0 ? 0 : 1;
out:
    progress_clear(&app.prog);
    app_fields_close(&app.fields);
    free(sum);
    ol_run_free(&run);
    aeroserv_structure_destroy(st);
    aeroserv_deformer_destroy(def);
    aeroserv_flow_destroy(flow);
    aeroserv_mesh_destroy(m);
    aeroserv_case_destroy(c);
    return rc;
}

/* aeroserv forced: a prescribed pitch, plunge and flap motion on a deforming mesh. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/deform.h"
#include "app.h"
#include "outputs.h"
#include "progress.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
#define MAX_SNAPSHOTS 64

static aeroserv_deformer *create_deformer(const aeroserv_case *c, const aeroserv_mesh *mesh)
{
    return app_create_deformer(c, mesh, AEROSERV_CASE_BIND_DEFORMER);
}

/* Parse [motion] snapshots: comma-separated phases in degrees, [0, 360]. */
static int parse_snapshots(const aeroserv_case *c, double *ph, char labels[][32], int *n)
{
    const char *s = app_string(c, "motion", "snapshots");
    *n = 0;
    while (*s) {
        while (*s == ' ' || *s == ',') s++;
        if (!*s) break;
        char *end;
        double v = strtod(s, &end);
        const char *q = end;
        while (*q == ' ') q++;
        if (end == s || !(v >= 0 && v <= 360) || (*q && *q != ',') || *n == MAX_SNAPSHOTS) {
            char origin[1024];
            app_key_origin(c, "motion", "snapshots", origin, sizeof origin);
            app_error("%s: expected at most %d comma-separated phases in degrees, each in [0, 360]", origin,
                      MAX_SNAPSHOTS);
            return -1;
        }
        snprintf(labels[*n], 32, "%.*s", (int)(end - s), s);
        ph[(*n)++] = v;
        s = q;
    }
    return 0;
}

/* Freestream state of [flow]. */
static int write_plots(const char *dir, const char *hist, const char *name, int xcol, const char *xlabel,
                       long first_row, long total)
{
    char png[4096], tmp[4200], script[16000];
    const char *files[3] = {"cl_alpha.png", "cm_alpha.png", "history.png"};
    for (int k = 0; k < 3; k++) {
        out_png_paths(dir, files[k], png, sizeof png, tmp, sizeof tmp);
        int len = snprintf(script, sizeof script,
                           "set terminal pngcairo size 1200,%d font 'sans,14'\n"
                           "set output '%s'\n"
                           "set datafile separator ','\n"
                           "set grid\n",
                           k == 2 ? 1200 : 900, tmp);
        if (k < 2) {
            snprintf(script + len, sizeof script - (size_t)len,
                     "set title \"%s: last cycle\" noenhanced\n"
                     "set xlabel '%s'; set ylabel '%s'\n"
                     "plot '%s' skip 1 every ::%ld using %d:%d with lines lw 2 lc rgb '#c03020' notitle\n",
                     name, xlabel, k == 0 ? "C_l" : "C_m", hist, first_row, xcol, k == 0 ? 6 : 8);
        } else {
            snprintf(script + len, sizeof script - (size_t)len,
                     "set multiplot layout 3,1 title \"%s: %ld steps\" noenhanced\n"
                     "set xlabel '{/Symbol w}t/2{/Symbol p}'\n"
                     "set ylabel 'C_l'; plot '%s' skip 1 using 2:6 with lines lw 2 lc rgb '#c03020' notitle\n"
                     "set ylabel 'C_m'; plot '%s' skip 1 using 2:8 with lines lw 2 lc rgb '#3060a0' notitle\n"
                     "set ylabel 'C_h'; plot '%s' skip 1 using 2:9 with lines lw 2 lc rgb '#208040' notitle\n"
                     "unset multiplot\n",
                     name, total, hist, hist, hist);
        }
        int g = app_gnuplot(script, tmp, png);
        if (g != 0) return g;
    }
    return 0;
}

static int write_history(const char *dir, const aeroserv_forced *run, double period)
{
    out_file o;
    if (!out_open(&o, dir, "forced_history.csv")) return -1;
    fprintf(o.f, "t,omega_t_over_2pi,alpha_deg,h_over_b,beta_deg,cl,cd,cm,ch");
    out_conv_header(o.f, "");
    fputc('\n', o.f);
    const long n = aeroserv_forced_get_step_count(run);
    for (long s = 1; s <= n; s++) {
        aeroserv_forced_row v;
        aeroserv_forced_get_row(run, s, &v);
        fprintf(o.f, "%.10g,%.8f,%.10g,%.10g,%.10g,%.12g,%.12g,%.12g,%.12g", v.t, v.t / period, v.alpha / DEG, v.h,
                v.beta / DEG, v.cl, v.cd, v.cm, v.ch);
        aeroserv_step_convergence c = {.struct_size = sizeof c};
        if (aeroserv_forced_get_step_convergence(run, s, &c) != AEROSERV_OK) c.known = 0;
        out_conv_row(o.f, &c);
        fputc('\n', o.f);
    }
    return out_close(&o);
}

static int write_snapshot(aeroserv_flow *flow, const aeroserv_mesh *m, const char *dir, const char *label, int vtu)
{
    char name[128], path[4200];
    if (vtu) {
        snprintf(name, sizeof name, "flow_phase_%s.vtu", label);
        app_path(path, sizeof path, dir, name);
        if (aeroserv_flow_write_vtu(flow, path) != AEROSERV_OK) {
            app_error("%s", aeroserv_flow_last_error(flow));
            return -1;
        }
    }
    out_wall w;
    if (out_wall_get(flow, m, &w) != 0) return -1;
    snprintf(name, sizeof name, "wall_cp_phase_%s.csv", label);
    int rc = out_write_wall_cp(&w, dir, name);
    out_wall_free(&w);
    return rc;
}

/* Progress, snapshots: after every step of the run. */
typedef struct forced_ctx {
    progress *prog;
    double t_run, period;
    long total, spc, cycles, snap_step[MAX_SNAPSHOTS];
    int n_snap, vtu, failed;
    char (*snap_label)[32];
    const aeroserv_mesh *m;
    const char *dir;
    aeroserv_flow *flow;
    app_fields *fields;   /* [output] fields_every: the series */
} forced_ctx;

static int after_step(void *user, const aeroserv_forced *run, long s)
{
    forced_ctx *x = user;
    for (int k = 0; k < x->n_snap; k++)
        if (x->snap_step[k] == s && write_snapshot(x->flow, x->m, x->dir, x->snap_label[k], x->vtu) != 0) {
            x->failed = 1;
            return 1;
        }
    aeroserv_forced_row v;
    aeroserv_forced_get_row(run, s, &v);
    if (app_fields_add(x->fields, x->flow, s, v.t) != 0) {
        progress_clear(x->prog);
        x->failed = 1;
        return 1;
    }
    if (x->prog->enabled) {
        double el = progress_now() - x->t_run, rate = el > 0 ? (double)s / el : 0;
        char eta[32];
        progress_format_time(rate > 0 ? (double)(x->total - s) / rate : -1, eta, sizeof eta);
        progress_show(x->prog, s == x->total,
                      "step %ld/%ld  cycle %ld/%ld  t %.4g (omega t/2pi %.3f)  Cl %.5f  %.0f steps/s  ETA %s", s,
                      x->total, (s - 1) / x->spc + 1, x->cycles, v.t, v.t / x->period, v.cl, rate, eta);
    }
    return 0;
}

int cmd_forced(const app_options *o)
{
    aeroserv_case *c = app_load_case(o);
    if (!c) return 1;
    int rc = 1;
    aeroserv_mesh *m = NULL;
    aeroserv_flow *flow = NULL;
    aeroserv_deformer *def = NULL;
    aeroserv_forced *run = NULL;
    app_fields fields = {NULL, 0, 0, 0};
    char dir[4096];
    double snap_ph[MAX_SNAPSHOTS];
    char snap_label[MAX_SNAPSHOTS][32];
    int n_snap = 0;
    progress prog;
    progress_init(&prog, 0);
    if (parse_snapshots(c, snap_ph, snap_label, &n_snap) != 0) goto out;
    if (app_output_dir(c, dir, sizeof dir) != 0) goto out;
    m = app_build_mesh(c);
    if (!m) goto out;
    flow = app_create_flow(c, m);
    if (!flow) goto out;
    def = create_deformer(c, m);
    if (!def) goto out;
    aeroserv_mesh_counts nc;
    aeroserv_mesh_get_counts(m, &nc);

    /* the run: the grid at the motion's starting position, the freestream there */
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    const char *field = NULL;
    aeroserv_forced_params fp;
    aeroserv_case_get_forced_params(c, &fp);
    fp.flow = flow;
    fp.deformer = def;
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    fp.error_field = &field;
    aeroserv_status st = aeroserv_forced_create(&fp, &run);
    if (st != AEROSERV_OK) {
        app_refusal(c, AEROSERV_CASE_BIND_FORCED, field, err[0] ? err : aeroserv_strerror(st));
        goto out;
    }
    const double M = app_real(c, "flow", "mach"), kred = app_real(c, "motion", "k");
    int vtu = 1, png = 1;
    aeroserv_case_get_bool(c, "output", "vtu", &vtu);
    aeroserv_case_get_bool(c, "output", "png", &png);
    const char *name = app_string(c, "case", "name");

    const int start_steady = strcmp(app_string(c, "motion", "start"), "steady") == 0;
    aeroserv_flow_steady_report srep;
    memset(&srep, 0, sizeof srep);
    double swall = 0;
    int sst = AEROSERV_OK;
    if (start_steady) {
        sst = app_run_steady(c, flow, o->quiet, "start: ", &srep, &swall, dir);
        if (sst != AEROSERV_OK && sst != AEROSERV_ERR_NOT_CONVERGED) goto out;
    }

    /* time step: an explicit step above the stable one is refused naming its key */
    const double period = 2.0 * PI / fp.omega;
    const int dual = fp.scheme == AEROSERV_COUPLED_DUAL;
    double dt_stable = 0;
    if ((st = aeroserv_flow_get_stable_dt(flow, &dt_stable)) != AEROSERV_OK) {
        app_report_flow_error(c, flow, st);
        goto out;
    }
    if (!dual && fp.steps_per_cycle > 0 &&
        app_check_explicit_step(c, "motion", "steps_per_cycle", "period", fp.steps_per_cycle, period, dt_stable) != 0)
        goto out;
    if ((st = aeroserv_forced_begin(run)) != AEROSERV_OK) {
        app_refusal(c, AEROSERV_CASE_BIND_FORCED, NULL, aeroserv_forced_last_error(run));
        goto out;
    }
    const long spc = aeroserv_forced_get_steps_per_cycle(run), total = aeroserv_forced_get_total_steps(run);
    const long cycles = fp.cycles;
    const double dt = aeroserv_forced_get_dt(run);
    forced_ctx x = {.prog = &prog, .period = period, .total = total, .spc = spc, .cycles = cycles, .n_snap = n_snap,
                    .vtu = vtu, .snap_label = snap_label, .m = m, .dir = dir, .flow = flow};
    for (int k = 0; k < n_snap; k++) x.snap_step[k] = (cycles - 1) * spc + lround(snap_ph[k] / 360.0 * (double)spc);

    progress_init(&prog, progress_wanted(c, o->quiet));
    for (int k = 0; k < n_snap; k++)
        if (x.snap_step[k] == 0 && write_snapshot(flow, m, dir, snap_label[k], vtu) != 0) goto out;
    if (app_fields_open(c, dir, "forced_fields", &fields) != 0) goto out;
    x.fields = &fields;
    {
        aeroserv_forced_row v0;
        aeroserv_forced_get_row(run, 0, &v0);
        if (app_fields_add(&fields, flow, 0, v0.t) != 0) goto out;
    }
    x.t_run = progress_now();
    st = aeroserv_forced_run(run, after_step, &x);
    if (x.failed) goto out;
    if (st != AEROSERV_OK) {
        progress_clear(&prog);
        app_error("%s", aeroserv_forced_last_error(run));
        write_history(dir, run, period);
        goto out;
    }
    const double run_s = progress_now() - x.t_run;
    progress_clear(&prog);
    if (write_history(dir, run, period) != 0) goto out;

    /* cycle summary */
    static const char *const ref_names[3] = {"alpha(t)", "h(t)/b", "beta(t)"};
    aeroserv_forced_cycle cy0;
    cy0.struct_size = sizeof cy0;
    aeroserv_forced_get_cycle(run, 0, &cy0);
    const long unconverged = aeroserv_forced_get_unconverged(run);
    if (dual && unconverged > 0)
        app_error("warning: %ld of %ld dual-time steps stopped at the inner-iteration cap ([motion] dual_max_inner = "
                  "%d) short of the %g orders asked (docs/theory.md §7.1)",
                  unconverged, total, fp.dual_max_inner, fp.dual_orders);
    if (aeroserv_forced_get_spring_unconverged(run) > 0)
        app_error("warning: %ld grid moves stopped the flap-spring solve at its cap (100 000 sweeps) short of 1e-10",
                  aeroserv_forced_get_spring_unconverged(run));
    size_t cap = 4096 + 160 * (size_t)cycles;
    char *sum = malloc(cap);
    if (!sum) {
        app_error("out of memory");
        goto out;
    }
    size_t len = 0;
#define ADD(...) app_appendf(sum, cap, &len, __VA_ARGS__)
    ADD("aeroserv forced: %s\n", name);
    ADD("  mesh           %zu nodes, %zu cells, %zu wall nodes\n", nc.n_nodes, nc.n_cells, nc.n_wall_nodes);
    ADD("  Mach           %g (freestream alpha %g deg)\n", M, app_real(c, "flow", "alpha"));
    ADD("  motion         alpha = %g + %g sin(wt) deg about (%g, %g); h/b = %g sin(wt + %g deg); "
        "beta = %g + %g sin(wt + %g deg)\n",
        fp.alpha0 / DEG, fp.alpha1 / DEG, app_real(c, "motion", "pivot_x"), app_real(c, "motion", "pivot_y"), fp.h1,
        fp.phase_h / DEG, fp.beta0 / DEG, fp.beta1 / DEG, fp.phase_beta / DEG);
    ADD("  frequency      k = %g, omega = %.6g, period %.6g (flow time c/a_inf)\n", kred, fp.omega, period);
    ADD("  time step      %.6g (%ld per cycle; explicit stable estimate %.6g), %ld cycles, %ld steps\n", dt, spc,
        dt_stable, cycles, total);
    if (dual)
        ADD("  scheme         dual time (BDF2, %s), %.1f inner iterations per step on average (at most %d, %g "
            "orders); %ld redone as two halves; %ld of %ld steps stopped at the cap unconverged\n",
            fp.dual_scheme == AEROSERV_STEADY_NEWTON ? "Newton-Krylov" : "LU-SGS",
            (double)aeroserv_forced_get_inner_total(run) / (double)total, fp.dual_max_inner, fp.dual_orders,
            aeroserv_forced_get_halved(run), unconverged, total);
    if (dual) {
        long ent = 0;
        for (long s = 1; s <= aeroserv_forced_get_step_count(run); s++) {
            aeroserv_step_convergence sc = {.struct_size = sizeof sc};
            if (aeroserv_forced_get_step_convergence(run, s, &sc) == AEROSERV_OK) ent += sc.entropy_redone;
        }
        char el[256];
        out_entropy_line(el, sizeof el, "", ent);
        ADD("%s", el);
    }
    else
        ADD("  scheme         explicit five-stage Runge-Kutta (the paper's)\n");
    if (start_steady)
        ADD("  start          steady flow: %d iterations, %.2f orders%s, %.2f s\n", srep.iterations, srep.orders,
            sst == AEROSERV_OK ? "" : " (NOT converged)", swall);
    else
        ADD("  start          uniform freestream\n");
    ADD("  wall time      %.2f s (%.0f steps/s)\n", run_s, run_s > 0 ? (double)total / run_s : 0.0);
    ADD("  cycle summary: y = mean + amp sin(omega t + phase), phase in degrees relative to %s;\n"
        "  dAmp = relative change of the Cl amplitude from the previous cycle\n",
        ref_names[cy0.reference]);
    ADD("  cycle     Cl mean     Cl amp  Cl phase     Cm mean     Cm amp  Cm phase     Ch mean     Ch amp  Ch phase"
        "      dAmp\n");
    double prev_amp = 0;
    for (long k = 0; k < cycles; k++) {
        aeroserv_forced_cycle cy;
        cy.struct_size = sizeof cy;
        aeroserv_forced_get_cycle(run, k, &cy);
        const aeroserv_forced_harmonic *hq[3] = {&cy.cl, &cy.cm, &cy.ch};
        ADD("  %5ld", k + 1);
        for (int q = 0; q < 3; q++) ADD("  %+10.6f %10.6f %9.2f", hq[q]->mean, hq[q]->amplitude, hq[q]->phase / DEG);
        if (k > 0 && prev_amp > 0)
            ADD("  %+8.3f%%\n", 100.0 * (cy.cl.amplitude - prev_amp) / prev_amp);
        else
            ADD("         -\n");
        prev_amp = cy.cl.amplitude;
    }
#undef ADD
    int wrc = out_write_text(dir, "summary.txt", sum);
    if (!o->quiet) {
        fputs(sum, stdout);
        printf("  results in     %s/\n", dir);
    }
    free(sum);
    if (wrc != 0) goto out;

    if (png && !o->no_png) {
        char histpath[4200];
        app_path(histpath, sizeof histpath, dir, "forced_history.csv");
        int xcol = fp.alpha1 != 0 ? 3 : fp.beta1 != 0 ? 5 : fp.h1 != 0 ? 4 : 3;
        const char *xl = xcol == 3 ? "{/Symbol a} (deg)" : xcol == 5 ? "{/Symbol b} (deg)" : "h/b";
        long first = cycles > 1 ? (cycles - 1) * spc - 1 : 0;
        if (write_plots(dir, histpath, name, xcol, xl, first, total) < 0) goto out;
    }
    rc = 0;
out:
    progress_clear(&prog);
    app_fields_close(&fields);
    aeroserv_forced_destroy(run);
    aeroserv_deformer_destroy(def);
    aeroserv_flow_destroy(flow);
    aeroserv_mesh_destroy(m);
    aeroserv_case_destroy(c);
    return rc;
}

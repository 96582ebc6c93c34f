/* aeroserv closedloop: adaptive flutter suppression of the 2-DOF section of [structure],
 * the flap driven by the actuator ([control]; docs/closed-loop.md), and the same
 * disturbance in open loop for comparison; checkpoints of both loops and restart;
 * --seeds N: an ensemble of learning-excitation seeds, spread over MPI ranks. */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/adaptive.h"
#include "aeroserv/closedloop.h"
#include "app.h"
#include "flutter_mpi.h"
#include "outputs.h"
#include "progress.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)

/* What the case says, read once. */
typedef struct cl_cfg {
    aeroserv_structure_params sp;
    double mach, omega_a, period;  /* pitch period 2 pi/omega_alpha, flow time */
    double x_ea, x_hinge;          /* chords */
    double te;                     /* sampling time, flow time */
    double dt;                     /* flow step */
    double dt_stable;              /* explicit stable step of the steady flow */
    long nps, samples;
    int dual, max_inner, dual_scheme, dual_passes, dual_start, dual_halvings;
    double orders, dual_cfl;
    int compare;
    aeroserv_adaptive_params ap;   /* without the handles */
    const aeroserv_mesh *mesh;
    aeroserv_mesh_counts nc;
    double *w0;                    /* steady state, 4 n (NULL until steady_start) */
    size_t n;
    long checkpoint_every;         /* flow steps; 0 = no checkpoints */
    int quiet;
    const char *fields_dir;        /* [output] fields_every's series go there (NULL: none, as in ensembles) */
} cl_cfg;

/* Where a run writes its checkpoints and where it continues from. */
typedef struct cl_ckpt {
    const char *write;             /* checkpoint file of this run (NULL: none) */
    const char *restart;           /* checkpoint to continue from (NULL: from the steady state) */
    int optional;                  /* a restart file that is absent or refused: start afresh */
} cl_ckpt;

/* What a run produced. */
typedef struct cl_result {
    aeroserv_adaptive_sample *s;
    aeroserv_adaptive_step_record *w;
    aeroserv_step_convergence *conv; /* nw: how each step's inner iterations went */
    long ns, nw;
    aeroserv_status status;
    char msg[2048];
    long inner_total;
    long unconverged;              /* dual steps whose inner iterations stopped at the cap */
    long spring_unconverged;       /* grid moves whose flap-spring solve stopped at its cap */
    long halved;                   /* dual steps (or halves) at the cap redone as two halves */
    double wall_s;
    long restart_step;             /* flow steps restored from the checkpoint; -1: a fresh start */
    aeroserv_adaptive_envelope env; /* the pitch envelope and verdict of the record */
    aeroserv_adaptive_loads loads;  /* what the actuator delivers */
} cl_result;

typedef struct log_ctx {
    progress *prog;
} log_ctx;

static void log_cb(void *user, aeroserv_log_level level, const char *msg)
{
    log_ctx *l = user;
    if (level != AEROSERV_LOG_WARNING) return; /* failures are reported by the caller */
    progress_clear(l->prog);
    app_error("warning: %s", msg);
}

static void read_structure(const aeroserv_case *c, cl_cfg *g)
{
    aeroserv_structure_params *sp = &g->sp;
    aeroserv_case_get_structure_params(c, sp);
    if (!sp->flap_servo) sp->n_dof = 2; /* kinematic: the flap is the actuator's output, its inertia neglected */
    g->x_ea = 0.5 * (1.0 + sp->a);
    g->x_hinge = 0.5 * (1.0 + sp->c_beta);
}

static aeroserv_flow *create_flow(const aeroserv_case *c, const cl_cfg *g)
{
    /* C_m about the elastic axis, C_h about the hinge of [structure] */
    aeroserv_flow_params fp;
    aeroserv_case_get_flow_params(c, AEROSERV_CASE_BIND_FLOW_AEROELASTIC, &fp);
    fp.mesh = g->mesh;
    return app_create_flow_with(c, AEROSERV_CASE_BIND_FLOW_AEROELASTIC, &fp);
}

static aeroserv_deformer *create_deformer(const aeroserv_case *c, const cl_cfg *g)
{
    return app_create_deformer(c, g->mesh, AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC);
}

static aeroserv_structure *create_structure(const aeroserv_case *c, const cl_cfg *g)
{
    return app_create_structure(c, &g->sp, NULL, 0);
}

/* The [control] parameters of the loop (handles and dt set per run). */
static void read_control(const aeroserv_case *c, cl_cfg *g)
{
    aeroserv_case_get_adaptive_params(c, &g->ap);
    g->samples = g->ap.max_samples;
}

/* The steady start (once): the steady flow about the section at rest, and the explicit
 * stable time step of it. 0 done, -1 an error (reported). */
static int steady_start(const aeroserv_case *c, cl_cfg *g)
{
    if (g->w0) return 0;
    aeroserv_flow *flow = create_flow(c, g);
    if (!flow) return -1;
    int rc = -1;
    aeroserv_flow_steady_report srep;
    memset(&srep, 0, sizeof srep);
    double swall = 0;
    int sst = app_run_steady(c, flow, g->quiet, "steady start: ", &srep, &swall, NULL);
    if (sst != AEROSERV_OK && sst != AEROSERV_ERR_NOT_CONVERGED) goto out;
    double *w0 = malloc(4 * g->n * sizeof *w0);
    if (!w0) {
        app_error("out of memory");
        goto out;
    }
    aeroserv_flow_get_state(flow, w0, w0 + g->n, w0 + 2 * g->n, w0 + 3 * g->n, g->n);
    aeroserv_status s = aeroserv_flow_get_stable_dt(flow, &g->dt_stable);
    if (s != AEROSERV_OK) {
        app_report_flow_error(c, flow, s);
        free(w0);
        goto out;
    }
    g->w0 = w0;
    rc = 0;
out:
    aeroserv_flow_destroy(flow);
    return rc;
}

/* Progress of a run on the terminal (the library's per-step callback). */
typedef struct run_progress {
    progress *prog;
    const cl_cfg *g;
    const char *label;
    long step0, total;
    double t0;
    aeroserv_flow *flow;
    app_fields fields;    /* [output] fields_every: the series */
    int failed;
} run_progress;

static int show_progress(void *user, const aeroserv_closedloop *run, long step)
{
    run_progress *rp = user;
    const aeroserv_adaptive *ad = aeroserv_closedloop_get_adaptive(run);
    aeroserv_adaptive_step_record w;
    aeroserv_adaptive_get_step_record(ad, step - 1, &w);
    if (app_fields_add(&rp->fields, rp->flow, step, w.t) != 0) {
        progress_clear(rp->prog);
        rp->failed = 1;
        return 1;
    }
    if (!rp->prog->enabled) return 0;
    const long k = aeroserv_adaptive_get_sample_count(ad);
    double el = progress_now() - rp->t0, rate = el > 0 ? (double)(step - rp->step0) / el : 0;
    char eta[32];
    progress_format_time(rate > 0 ? (double)(rp->total - step) / rate : -1, eta, sizeof eta);
    progress_show(rp->prog, step == rp->total, "%s: sample %ld/%ld  omega t/2pi %.2f  alpha %+.3f deg  beta %+.3f deg  ETA %s",
                  rp->label, k, rp->g->samples, w.t / rp->g->period, w.alpha / DEG, w.beta / DEG, eta);
    return 0;
}

/* One run of the loop from the steady state, or continued from a checkpoint (the library's
 * aeroserv_closedloop), added to ens when given (an ensemble's member); 0 completed, 1 a step failed (r->msg, the records up to it kept),
 * -1 set-up error (reported), -2 an optional restart refused (reported as a warning;
 * nothing run). */
static int run_loop(const aeroserv_case *c, cl_cfg *g, int open_loop, const cl_ckpt *ck, cl_result *r,
                    progress *prog, const char *label, aeroserv_closedloop_ensemble *ens)
{
    memset(r, 0, sizeof *r);
    r->restart_step = -1;
    int rc = -1;
    const int restart = ck->restart != NULL;
    if (!restart && steady_start(c, g) != 0) return -1;
    aeroserv_flow *flow = NULL;
    aeroserv_structure *st = NULL;
    aeroserv_deformer *def = NULL;
    aeroserv_closedloop *run = NULL;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    log_ctx lc = {prog};
    aeroserv_status s;
    if (!(flow = create_flow(c, g))) goto out;
    const size_t n = g->n;
    if (!restart &&
        (s = aeroserv_flow_set_state(flow, g->w0, g->w0 + n, g->w0 + 2 * n, g->w0 + 3 * n, n)) != AEROSERV_OK) {
        app_report_flow_error(c, flow, s);
        goto out;
    }
    if (!(st = create_structure(c, g))) goto out;
    if (!(def = create_deformer(c, g))) goto out;
    aeroserv_closedloop_params cp;
    aeroserv_closedloop_params_init(&cp);
    cp.flow = flow;
    cp.structure = st;
    cp.deformer = def;
    cp.adaptive = &g->ap; /* T_e and the cutoff: the binding's, in flow time */
    cp.open_loop = open_loop;
    cp.scheme = g->dual ? AEROSERV_COUPLED_DUAL : AEROSERV_COUPLED_EXPLICIT;
    cp.steps_per_sample = g->nps;
    cp.dual_max_inner = g->max_inner;
    cp.dual_orders = g->orders;
    cp.dual_scheme = g->dual_scheme;
    cp.dual_cfl = g->dual_cfl;
    cp.dual_passes = g->dual_passes;
    cp.dual_start = g->dual_start;
    cp.dual_halvings = g->dual_halvings;
    cp.checkpoint_path = ck->write;
    cp.checkpoint_every = ck->write ? g->checkpoint_every : 0;
    cp.log = log_cb;
    cp.log_user = &lc;
    cp.error_text = err;
    cp.error_text_size = sizeof err;
    const char *field = NULL;
    cp.error_field = &field;
    if ((s = aeroserv_closedloop_create(&cp, &run)) != AEROSERV_OK) {
        app_refusal(c, AEROSERV_CASE_BIND_ADAPTIVE, field, err[0] ? err : aeroserv_strerror(s));
        goto out;
    }
    aeroserv_adaptive *ad = aeroserv_closedloop_get_adaptive(run);
    aeroserv_closedloop_result res = {.struct_size = sizeof res};
    if (restart) {
        s = aeroserv_closedloop_checkpoint_read(run, ck->restart);
        if (s != AEROSERV_OK) {
            /* the loop's own refusal as it words it; the run's (not a closed-loop checkpoint) as the run's */
            const int loop_refused = aeroserv_adaptive_last_error(ad)[0] != '\0';
            const char *why = loop_refused ? aeroserv_adaptive_last_error(ad) : aeroserv_closedloop_last_error(run);
            const char *hint = s == AEROSERV_ERR_SIZE_MISMATCH ? " (a longer run than [control] samples)" : "";
            if (ck->optional) {
                progress_clear(prog);
                app_error("warning: %s: %s%s: starting it afresh", label, why, hint);
                rc = -2;
            } else {
                app_error("%s: restart: %s%s", label, why, hint);
            }
            goto out;
        }
        aeroserv_closedloop_get_result(run, &res);
        r->restart_step = res.restart_step;
    }
    r->s = malloc((size_t)g->samples * sizeof *r->s);
    r->w = malloc((size_t)(g->samples * g->nps) * sizeof *r->w);
    r->conv = malloc((size_t)(g->samples * g->nps) * sizeof *r->conv);
    if (!r->s || !r->w || !r->conv) {
        app_error("out of memory (%ld samples of %ld steps)", g->samples, g->nps);
        goto out;
    }
    run_progress rp = {prog, g, label, aeroserv_adaptive_get_step_count(ad), g->samples * g->nps, progress_now(),
                       flow, {NULL, 0, 0, 0}, 0};
    if (g->fields_dir) {
        /* the closed and the open loop's fields, each a series of its own (not for ensembles);
         * the first snapshot at the run's start (the restart step after a restart) */
        aeroserv_adaptive_step_record w0 = {0};
        if (rp.step0 > 0) aeroserv_adaptive_get_step_record(ad, rp.step0 - 1, &w0);
        if (app_fields_open(c, g->fields_dir, open_loop ? "closedloop_open_fields" : "closedloop_fields", &rp.fields) != 0 ||
            app_fields_add(&rp.fields, flow, rp.step0, w0.t) != 0) {
            app_fields_close(&rp.fields);
            rc = -1;
            goto out;
        }
    }
    rc = 0;
    s = aeroserv_closedloop_run(run, show_progress, &rp);
    app_fields_close(&rp.fields);
    if (rp.failed) {
        rc = -1;
        goto out;
    }
    if (s != AEROSERV_OK) {
        r->status = s;
        snprintf(r->msg, sizeof r->msg, "%s", aeroserv_closedloop_last_error(run));
        rc = 1;
    }
    r->wall_s = progress_now() - rp.t0;
    progress_clear(prog);
    aeroserv_closedloop_get_result(run, &res);
    r->ns = res.samples;
    r->nw = res.steps;
    r->inner_total = res.inner_total;
    r->unconverged = res.unconverged;
    r->spring_unconverged = res.spring_unconverged;
    r->halved = res.halved;
    r->env = res.envelope;
    r->loads = res.loads;
    for (long k = 0; k < r->ns; k++) aeroserv_adaptive_get_sample(ad, k, &r->s[k]);
    for (long i = 0; i < r->nw; i++) {
        aeroserv_adaptive_get_step_record(ad, i, &r->w[i]);
        r->conv[i].struct_size = sizeof r->conv[i];
        if (aeroserv_adaptive_get_step_convergence(ad, i, &r->conv[i]) != AEROSERV_OK) r->conv[i].known = 0;
    }
    if (ens && aeroserv_closedloop_ensemble_add_run(ens, run, rc == 1, r->wall_s) != AEROSERV_OK) {
        app_error("%s: %s", label, aeroserv_closedloop_ensemble_last_error(ens));
        rc = -1;
    }
out:
    aeroserv_closedloop_destroy(run);
    aeroserv_deformer_destroy(def);
    aeroserv_structure_destroy(st);
    aeroserv_flow_destroy(flow);
    return rc;
}

static void result_free(cl_result *r)
{
    free(r->s);
    free(r->w);
    free(r->conv);
}

static const char *phase_name(int ph)
{
    switch (ph) {
    case AEROSERV_ADAPTIVE_LEARNING: return "learning";
    case AEROSERV_ADAPTIVE_ENGAGED: return "engaged";
    case AEROSERV_ADAPTIVE_OPEN_LOOP: return "open";
    case AEROSERV_ADAPTIVE_LAW: return "law";
    default: return "hold";
    }
}

static int write_samples(const char *dir, const cl_cfg *g, const cl_result *r, const cl_result *o)
{
    out_file f;
    if (!out_open(&f, dir, "closedloop_samples.csv")) return -1;
    const int nt = 4 * g->ap.n_modes;
    fprintf(f.f, "k,step,t,omega_t_over_2pi,phase,y,y_filtered,command_deg,beta_deg,h_over_b,alpha_deg,"
                 "prediction_error,gain_norm,saturated,disturbed");
    for (int j = 0; j < nt; j++) fprintf(f.f, ",%s_%d", j < nt / 2 ? "a" : "b", j < nt / 2 ? j + 1 : j - nt / 2 + 1);
    if (o) fprintf(f.f, ",y_filtered_open,h_over_b_open,alpha_deg_open");
    fprintf(f.f, ",beta_actuator_deg");
    fputc('\n', f.f);
    for (long k = 0; k < r->ns; k++) {
        const aeroserv_adaptive_sample *s = &r->s[k];
        fprintf(f.f, "%ld,%ld,%.10g,%.8f,%s,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g,%d,%d", s->k, s->step, s->t,
                s->t / g->period, phase_name(s->phase), s->y, s->y_filtered, s->command / DEG, s->beta / DEG, s->h,
                s->alpha / DEG, s->prediction_error, s->gain_norm, s->saturated, s->disturbed);
        for (int j = 0; j < nt; j++) fprintf(f.f, ",%.10g", s->theta[j]);
        if (o && k < o->ns)
            fprintf(f.f, ",%.10g,%.10g,%.10g", o->s[k].y_filtered, o->s[k].h, o->s[k].alpha / DEG);
        else if (o)
            fprintf(f.f, ",,,");
        fprintf(f.f, ",%.10g", s->beta_actuator / DEG);
        fputc('\n', f.f);
    }
    return out_close(&f);
}

static int write_steps(const char *dir, const cl_cfg *g, const cl_result *r, const cl_result *o)
{
    out_file f;
    if (!out_open(&f, dir, "closedloop_steps.csv")) return -1;
    fprintf(f.f, "step,t,omega_t_over_2pi,h_over_b,alpha_deg,beta_deg,command_deg,y,y_filtered");
    if (o) fprintf(f.f, ",h_over_b_open,alpha_deg_open,y_filtered_open");
    fprintf(f.f, ",ch,beta_rate_deg,torque_coeff,power_coeff,beta_actuator_deg");
    out_conv_header(f.f, "");
    if (o) out_conv_header(f.f, "_open");
    fputc('\n', f.f);
    fprintf(f.f, "0,0,0.00000000,0,0,0,0,%.10g,%.10g", r->ns ? r->s[0].y : 0.0, r->ns ? r->s[0].y_filtered : 0.0);
    if (o) fprintf(f.f, ",0,0,%.10g", o->ns ? o->s[0].y_filtered : 0.0);
    /* at rest: the kinematic flap's torque balances eta C_h; the servo's spring is unstretched */
    const double tq0 = r->ns && !g->sp.flap_servo ? -g->sp.eta * r->s[0].ch : 0.0;
    fprintf(f.f, ",%.10g,0,%.10g,0,0", r->ns ? r->s[0].ch : 0.0, tq0);
    out_conv_row(f.f, NULL);
    if (o) out_conv_row(f.f, NULL);
    fputc('\n', f.f);
    for (long i = 0; i < r->nw; i++) {
        const aeroserv_adaptive_step_record *w = &r->w[i];
        fprintf(f.f, "%ld,%.10g,%.8f,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g", w->step, w->t, w->t / g->period, w->h,
                w->alpha / DEG, w->beta / DEG, w->command / DEG, w->y, w->y_filtered);
        if (o && i < o->nw)
            fprintf(f.f, ",%.10g,%.10g,%.10g", o->w[i].h, o->w[i].alpha / DEG, o->w[i].y_filtered);
        else if (o)
            fprintf(f.f, ",,,");
        fprintf(f.f, ",%.10g,%.10g,%.10g,%.10g,%.10g", w->ch, w->beta_rate / DEG, w->torque,
                w->torque * w->actuator_rate, w->beta_actuator / DEG);
        out_conv_row(f.f, &r->conv[i]);
        if (o) out_conv_row(f.f, i < o->nw ? &o->conv[i] : NULL);
        fputc('\n', f.f);
    }
    return out_close(&f);
}

/* The verdicts: the library's, and a run that a failed step stopped. */
enum {
    CL_SUPPRESSED = AEROSERV_ADAPTIVE_SUPPRESSED,
    CL_NOT_SUPPRESSED = AEROSERV_ADAPTIVE_NOT_SUPPRESSED,
    CL_UNDECIDED_EARLY = AEROSERV_ADAPTIVE_UNDECIDED_EARLY,
    CL_UNDECIDED_SHORT = AEROSERV_ADAPTIVE_UNDECIDED_SHORT,
    CL_FAILED = 4
};

static const char *verdict_text(int v)
{
    switch (v) {
    case CL_SUPPRESSED: return "suppressed";
    case CL_NOT_SUPPRESSED: return "not suppressed";
    case CL_UNDECIDED_EARLY: return "undecided (the run ends before the disturbance)";
    case CL_UNDECIDED_SHORT: return "undecided (the run ends less than 2 pitch periods after the disturbance)";
    default: return "failed (a step failed)";
    }
}

static const char *verdict_short(int v)
{
    return v == CL_SUPPRESSED ? "suppressed" : v == CL_NOT_SUPPRESSED ? "not suppressed" : v == CL_FAILED ? "failed" : "undecided";
}


static int write_plot(const char *dir, const char *name, int open)
{
    char png[4096], tmp[4200], csv[4200], script[8192];
    out_png_paths(dir, "comparison.png", png, sizeof png, tmp, sizeof tmp);
    app_path(csv, sizeof csv, dir, "closedloop_steps.csv");
    int len = snprintf(script, sizeof script,
                       "set terminal pngcairo size 1200,1200 font 'sans,14'\n"
                       "set output '%s'\n"
                       "set datafile separator ','\n"
                       "set grid\n"
                       "set key top left\n"
                       "set multiplot layout 3,1 title \"%s\" noenhanced\n"
                       "set xlabel '{/Symbol w}_{/Symbol a} t/2{/Symbol p}'\n",
                       tmp, name);
    const char *panels[3][2] = {{"{/Symbol a} (deg)", "5"}, {"h/b", "4"}, {"{/Symbol b} (deg)", "6"}};
    const int open_col[3] = {11, 10, 0};
    for (int k = 0; k < 3; k++) {
        char extra[256] = "";
        if (open && open_col[k])
            snprintf(extra, sizeof extra, ", '' skip 1 using 3:%d with lines lw 1.5 dt 2 lc rgb '#808080' title 'open loop'",
                     open_col[k]);
        len += snprintf(script + len, sizeof script - (size_t)len,
                        "set ylabel '%s'; plot '%s' skip 1 using 3:%s with lines lw 2 lc rgb '#c03020' title 'closed "
                        "loop'%s\n",
                        panels[k][0], csv, panels[k][1], extra);
    }
    snprintf(script + len, sizeof script - (size_t)len, "unset multiplot\n");
    return app_gnuplot(script, tmp, png);
}

/* Where a run's checkpoints are, for its summary. */
typedef struct cl_paths {
    const char *restart, *restart_open; /* the files it continued from */
    const char *chk, *chk_open;         /* the files it writes ("" when none) */
} cl_paths;

#define ADD(...) app_appendf(sum, cap, len, __VA_ARGS__)

/* The set-up lines of a summary (mesh to disturbance), the same for every seed. */
static void setup_lines(char *sum, size_t cap, size_t *len, const aeroserv_case *c, const cl_cfg *g)
{
    aeroserv_actuator_params acp;
    aeroserv_actuator_params_init(&acp);
    acp.rate_max = g->ap.rate_max;
    acp.tau = g->ap.tau;
    acp.beta_max = g->ap.beta_max;
    aeroserv_actuator *act = NULL;
    double dmax = 0;
    if (aeroserv_actuator_create(&acp, &act) == AEROSERV_OK) aeroserv_actuator_get_max_change(act, g->te, &dmax);
    aeroserv_actuator_destroy(act);
    ADD("  mesh           %zu nodes, %zu cells, %zu wall nodes\n", g->nc.n_nodes, g->nc.n_cells, g->nc.n_wall_nodes);
    ADD("  flight         M %g, U %g, mu %g, omega_alpha %.6g (flow time), pitch period %.6g\n", g->mach,
        g->sp.u_reduced, g->sp.mu, g->omega_a, g->period);
    if (g->sp.flap_servo) {
        ADD("  section        3 DOF: a %g, x_alpha %g, r_alpha2 %g, omega_h/omega_alpha %g; flap hinge c_beta %g "
            "(x = %.4g c), x_beta %g, r_beta2 %g\n",
            g->sp.a, g->sp.x_alpha, g->sp.r_alpha2, g->sp.omega_h_ratio, g->sp.c_beta, g->x_hinge, g->sp.x_beta,
            g->sp.r_beta2);
        ADD("  servo          omega_s/omega_alpha %g, zeta_s %g, eta %g: the flap on the servo, loaded by eta C_h\n",
            g->sp.omega_beta_ratio, g->sp.zeta_beta, g->sp.eta);
    } else {
        ADD("  section        2 DOF: a %g, x_alpha %g, r_alpha2 %g, omega_h/omega_alpha %g; flap hinge c_beta %g "
            "(x = %.4g c), driven by the actuator\n",
            g->sp.a, g->sp.x_alpha, g->sp.r_alpha2, g->sp.omega_h_ratio, g->sp.c_beta, g->x_hinge);
    }
    if (g->sp.eta != 1.0 && !g->sp.flap_servo)
        ADD("  eta            %g: no effect on the motion (the 2-DOF equations have no hinge-moment equation; the flap "
            "is kinematic); it scales the actuator torque\n",
            g->sp.eta);
    ADD("  sampling       T_e %.6g (%g pi/omega_alpha), %ld flow steps of %.6g, %s\n", g->te,
        app_real(c, "control", "t_e"), g->nps, g->dt, g->dual ? "dual time stepping" : "explicit five-stage Runge-Kutta");
    char filt[96];
    if (g->ap.filter_model == AEROSERV_ADAPTIVE_FILTER_ANALOG)
        snprintf(filt, sizeof filt, "analog Butterworth filter order %d", g->ap.filter_order);
    else
        snprintf(filt, sizeof filt, "digital sine-Butterworth filter order %d at %d samples per T_e", g->ap.filter_order,
                 g->ap.filter_rate);
    ADD("  sensor         %s at x = %g c, %s, cutoff %.6g (%g of pi/T_e)%s\n", app_string(c, "control", "sensor"),
        g->ap.sensor_x, filt, app_real(c, "control", "cutoff_fraction") * PI / g->te,
        app_real(c, "control", "cutoff_fraction"),
        g->ap.filter_model == AEROSERV_ADAPTIVE_FILTER_ANALOG ? ", stepped exactly with the flow" : "");
    ADD("  actuator       beta_max %g deg, rate %.6g deg per flow time, tau %g; at most %.4g deg per T_e\n",
        g->ap.beta_max / DEG, g->ap.rate_max / DEG, g->ap.tau, dmax / DEG);
    ADD("  disturbance    %s %g at sample %ld (omega_alpha t/2pi = %.3f)\n", app_string(c, "control", "disturbance"),
        app_real(c, "control", "disturbance_size"), g->ap.disturbance_sample,
        (double)g->ap.disturbance_sample * g->te / g->period);
}

static const char *dual_name(const cl_cfg *g)
{
    return g->dual_scheme == AEROSERV_STEADY_NEWTON ? "Newton-Krylov" : "LU-SGS";
}

/* The terminal warning of a run (who: "closed loop", "open loop", "seed N") whose dual-time
 * steps stopped at the inner cap; nothing when none did. */
static void warn_capped(const char *who, const cl_result *r, const cl_cfg *g)
{
    if (g->dual && r->unconverged > 0)
        app_error("warning: %s: %ld of %ld dual-time steps stopped at the inner-iteration cap ([control] "
                  "dual_max_inner = %d) short of the %g orders asked (docs/theory.md §7.1)",
                  who, r->unconverged, r->nw, g->max_inner, g->orders);
}

/* The summary of a run (r, and op: the open loop, or NULL) into sum[cap]. */
static void summary_text(char *sum, size_t cap, const aeroserv_case *c, const cl_cfg *g, const cl_result *r,
                         const cl_result *op, const cl_paths *pp)
{
    const aeroserv_adaptive_envelope ec = r->env, eo = op ? op->env : r->env;
    long engaged_at = -1;
    for (long k = 0; k < r->ns; k++)
        if (r->s[k].phase == AEROSERV_ADAPTIVE_ENGAGED || r->s[k].phase == AEROSERV_ADAPTIVE_LAW) {
            engaged_at = k;
            break;
        }
    size_t n = 0, *len = &n;
    ADD("aeroserv closedloop: %s\n", app_string(c, "case", "name"));
    setup_lines(sum, cap, len, c, g);
    if (g->dual)
        ADD("  dual time      %s, %.1f inner iterations per step on average (at most %d, %g orders); %ld redone "
            "as two halves (at most %d deep); %ld of %ld steps stopped at the cap unconverged\n",
            dual_name(g), r->nw ? (double)r->inner_total / (double)r->nw : 0.0, g->max_inner, g->orders, r->halved,
            g->dual_halvings, r->unconverged, r->nw);
    if (g->dual && op)
        ADD("  dual time      open loop: %.1f inner iterations per step on average; %ld redone as two halves; %ld "
            "of %ld steps stopped at the cap unconverged\n",
            op->nw ? (double)op->inner_total / (double)op->nw : 0.0, op->halved, op->unconverged, op->nw);
    for (int k = 0; g->dual && k < (op ? 2 : 1); k++) {
        const cl_result *q = k ? op : r;
        long ent = 0;
        for (long i = 0; i < q->nw; i++) ent += q->conv[i].known ? q->conv[i].entropy_redone : 0;
        char el[256];
        out_entropy_line(el, sizeof el, k ? "open loop: " : "", ent);
        ADD("%s", el);
    }
    ADD("  controller     M %d, lambda %g, r_u %g; learning %d samples within +-%g deg (seed %lu); engaged at "
        "sample %ld\n",
        g->ap.n_modes, g->ap.lambda, g->ap.r_u, g->ap.learning_samples, g->ap.random_amplitude / DEG, g->ap.seed,
        engaged_at);
    ADD("  run            %ld samples (%ld steps), omega_alpha t/2pi up to %.3f, %.1f s%s\n", r->ns, r->nw,
        r->nw ? r->w[r->nw - 1].t / g->period : 0.0, r->wall_s, r->status == AEROSERV_OK ? "" : " (STOPPED)");
    if (r->restart_step >= 0) {
        ADD("  restart        closed loop restarted from %s at step %ld", pp->restart, r->restart_step);
        if (op && op->restart_step >= 0)
            ADD("; open loop from %s at step %ld\n", pp->restart_open, op->restart_step);
        else
            ADD("%s\n", op ? "; open loop from the start" : "");
    }
    if (g->checkpoint_every > 0)
        ADD("  checkpoint     %s%s%s every %ld steps and at the end\n", pp->chk, op ? " and " : "",
            op ? pp->chk_open : "", g->checkpoint_every);
    if (r->status != AEROSERV_OK) ADD("  stopped        %s\n", r->msg);
    ADD("  pitch amplitude (max |alpha| over one pitch period, deg):\n");
    ADD("                 before disturbance  first period after  last period  time to halve (periods)\n");
    char th[32];
    if (ec.t_half >= 0) snprintf(th, sizeof th, "%.2f", ec.t_half);
    else snprintf(th, sizeof th, "not halved");
    ADD("  closed loop    %18.4f  %18.4f  %11.4f  %s\n", ec.before / DEG, ec.first_after / DEG, ec.last / DEG, th);
    if (op) {
        if (eo.t_half >= 0) snprintf(th, sizeof th, "%.2f", eo.t_half);
        else snprintf(th, sizeof th, "not halved");
        ADD("  open loop      %18.4f  %18.4f  %11.4f  %s%s\n", eo.before / DEG, eo.first_after / DEG, eo.last / DEG, th,
            op->status == AEROSERV_OK ? "" : " (STOPPED)");
    }
    ADD("  flap           peak |beta| %.4f deg; command limited at %ld of %ld samples; flap at the limit at %ld\n",
        ec.beta_peak / DEG, ec.saturated, r->ns, ec.at_limit);
    {
        /* in physical units for the [control] chord, speed of sound and density, per foot of span */
        const aeroserv_adaptive_loads *l = &r->loads;
        const double cft = app_real(c, "control", "chord_ft"), aft = app_real(c, "control", "a_inf_ft_s");
        const double rho = app_real(c, "control", "rho_slug_ft3"), uft = g->mach * aft;
        const double q = 0.5 * rho * uft * uft, tq = q * cft * cft, pw = q * cft * aft, rate = aft / cft / DEG;
        if (g->sp.flap_servo)
            ADD("  actuator loads servo: the torque of the servo's spring and damper on the flap (eta %g; flap inertia "
                "included)\n",
                l->eta);
        else
            ADD("  actuator loads kinematic flap: the torque balances the aerodynamic hinge moment eta C_h (eta %g; "
                "flap inertia not included)\n",
                l->eta);
        ADD("                 C_h peak %.4g, RMS %.4g; torque C_T peak %.4g, RMS %.4g; power C_T dbeta_a/dt "
            "peak %.3g, RMS %.3g, mean %+.3g (per q c^2, q c^2 a/c)\n",
            l->ch_peak, l->ch_rms, l->torque_peak, l->torque_rms, l->power_peak, l->power_rms, l->power_mean);
        ADD("                 for c = %g ft, a = %g ft/s, rho = %g slug/ft^3 (q = %.4g lbf/ft^2): torque peak %.4g, RMS "
            "%.4g lbf ft per ft of span; flap rate peak %.4g deg/s; power peak %.4g, mean %+.4g hp per ft of span\n",
            cft, aft, rho, q, l->torque_peak * tq, l->torque_rms * tq, l->rate_peak * rate, l->power_peak * pw / 550.0,
            l->power_mean * pw / 550.0);
    }
    ADD("  verdict        %s\n", verdict_text(ec.verdict));
    if (op) ADD("  open loop      %s\n", verdict_text(eo.verdict));
}

/* ---- ensembles (--seeds N): one run per learning-excitation seed, spread over ranks ---- */

static int verdict_of(const aeroserv_closedloop_member *m) { return m->failed ? CL_FAILED : m->envelope.verdict; }

#define CL_SEED_HEAD 13            /* doubles before the envelope in a message */
#define CL_TAG_SEED 31

/* A member as doubles (a message between ranks of the same machine kind). */
static double *member_pack(const aeroserv_closedloop_member *e, size_t *bytes)
{
    const size_t n = CL_SEED_HEAD + (size_t)e->n_periods;
    double *b = malloc(n * sizeof *b);
    if (!b) return NULL;
    const aeroserv_adaptive_envelope *v = &e->envelope;
    const double head[CL_SEED_HEAD] = {(double)e->seed, e->failed, v->before, v->first_after, v->last, v->t_half,
                                       v->beta_peak, (double)e->unconverged, (double)e->steps,
                                       (double)e->inner_total, e->wall_s, (double)v->verdict, (double)e->halved};
    memcpy(b, head, sizeof head);
    if (e->n_periods) memcpy(b + CL_SEED_HEAD, e->period_max, (size_t)e->n_periods * sizeof *b);
    *bytes = n * sizeof *b;
    return b;
}

/* The member of a message; its period_max points into buf. */
static int member_unpack(const void *buf, size_t bytes, aeroserv_closedloop_member *e)
{
    memset(e, 0, sizeof *e);
    if (bytes < CL_SEED_HEAD * sizeof(double) || bytes % sizeof(double)) return -1;
    const double *b = buf;
    e->struct_size = sizeof *e;
    e->seed = (long)b[0];
    e->failed = (int)b[1];
    e->envelope.struct_size = sizeof e->envelope;
    e->envelope.before = b[2];
    e->envelope.first_after = b[3];
    e->envelope.last = b[4];
    e->envelope.t_half = b[5];
    e->envelope.beta_peak = b[6];
    e->unconverged = (long)b[7];
    e->steps = (long)b[8];
    e->inner_total = (long)b[9];
    e->wall_s = b[10];
    e->envelope.verdict = (int)b[11];
    e->halved = (long)b[12];
    e->n_periods = (long)(bytes / sizeof(double) - CL_SEED_HEAD);
    e->period_max = b + CL_SEED_HEAD;
    return 0;
}

static void stat_line(char *sum, size_t cap, size_t *len, const char *label, aeroserv_closedloop_stat s, double scale)
{
    const long n = s.n; /* scale > 0 */
    if (n == 0) ADD("  %-28s (none)\n", label);
    else if (n == 1)
        ADD("  %-28s %10.4f %10s %10s %10.4f %10.4f  (1 run)\n", label, s.mean * scale, "-", "-", s.min * scale,
            s.max * scale);
    else
        ADD("  %-28s %10.4f %10.4f %10.4f %10.4f %10.4f  (%ld runs)\n", label, s.mean * scale, s.sd * scale,
            s.std_error * scale, s.min * scale, s.max * scale, n);
}

static int write_ensemble_runs(const char *dir, const aeroserv_closedloop_ensemble *ens)
{
    out_file f;
    if (!out_open(&f, dir, "ensemble_runs.csv")) return -1;
    fprintf(f.f, "seed,verdict,before_deg,first_period_after_deg,last_period_deg,t_half_periods,beta_peak_deg,"
                 "unconverged_steps,steps,inner_per_step,wall_s,halved_steps\n");
    for (long i = 0; i < aeroserv_closedloop_ensemble_get_member_count(ens); i++) {
        aeroserv_closedloop_member m = {.struct_size = sizeof m};
        aeroserv_closedloop_ensemble_get_member(ens, i, &m);
        const aeroserv_adaptive_envelope *v = &m.envelope;
        fprintf(f.f, "%ld,%s,%.8g,%.8g,%.8g,%.6g,%.8g,%ld,%ld,%.4g,%.3f,%ld\n", m.seed, verdict_short(verdict_of(&m)),
                v->before / DEG, v->first_after / DEG, v->last / DEG, v->t_half, v->beta_peak / DEG, m.unconverged,
                m.steps, m.steps ? (double)m.inner_total / (double)m.steps : 0.0, m.wall_s, m.halved);
    }
    return out_close(&f);
}

/* per pitch period (by its end, omega_alpha t/2pi): mean, sd, min, max over the seeds, the
 * open loop, each seed */
static int write_ensemble_envelope(const char *dir, const aeroserv_closedloop_ensemble *ens,
                                   const aeroserv_closedloop_member *open)
{
    const long n = aeroserv_closedloop_ensemble_get_member_count(ens), ne = aeroserv_closedloop_ensemble_get_period_count(ens);
    const long np = open && open->n_periods > ne ? open->n_periods : ne;
    aeroserv_closedloop_member *e = calloc(n ? (size_t)n : 1, sizeof *e);
    out_file f;
    if (!e || !out_open(&f, dir, "ensemble_envelope.csv")) {
        if (!e) app_error("out of memory");
        free(e);
        return -1;
    }
    for (long i = 0; i < n; i++) {
        e[i].struct_size = sizeof e[i];
        aeroserv_closedloop_ensemble_get_member(ens, i, &e[i]);
    }
    fprintf(f.f, "omega_t_over_2pi_end,mean_deg,sd_deg,min_deg,max_deg,open_loop_deg");
    for (long i = 0; i < n; i++) fprintf(f.f, ",seed_%ld_deg", e[i].seed);
    fputc('\n', f.f);
    for (long p = 0; p < np; p++) {
        aeroserv_closedloop_stat s;
        fprintf(f.f, "%ld", p + 1);
        if (p < ne && aeroserv_closedloop_ensemble_get_period_stat(ens, p, &s) == AEROSERV_OK)
            fprintf(f.f, ",%.8g,%.8g,%.8g,%.8g", s.mean / DEG, s.sd / DEG, s.min / DEG, s.max / DEG);
        else fprintf(f.f, ",,,,");
        if (open && p < open->n_periods) fprintf(f.f, ",%.8g", open->period_max[p] / DEG);
        else fprintf(f.f, ",");
        for (long i = 0; i < n; i++) {
            if (p < e[i].n_periods) fprintf(f.f, ",%.8g", e[i].period_max[p] / DEG);
            else fprintf(f.f, ",");
        }
        fputc('\n', f.f);
    }
    free(e);
    return out_close(&f);
}

static int write_ensemble_plot(const char *dir, const char *name, long n, int open, double t_dist)
{
    char png[4096], tmp[4200], csv[4200], script[4096 * 3];
    out_png_paths(dir, "ensemble.png", png, sizeof png, tmp, sizeof tmp);
    app_path(csv, sizeof csv, dir, "ensemble_envelope.csv");
    snprintf(script, sizeof script,
             "set terminal pngcairo size 1200,700 font 'sans,14'\n"
             "set output '%s'\n"
             "set datafile separator ','\n"
             "set grid\n"
             "set key top left\n"
             "set title \"%s: %ld seeds\" noenhanced\n"
             "set xlabel 'pitch period {/Symbol w}_{/Symbol a} t/2{/Symbol p}'\n"
             "set ylabel 'max |{/Symbol a}| over the period (deg)'\n"
             "set arrow from %.6g, graph 0 to %.6g, graph 1 nohead dt 3 lc rgb '#404040'\n"
             "plot for [k=7:%ld] '%s' skip 1 using 1:k with lines lw 1 lc rgb '#d8b0a8' notitle, \\\n"
             "  '' skip 1 using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.25 lc rgb '#c03020' "
             "title 'mean +- sd', \\\n"
             "  '' skip 1 using 1:2 with lines lw 3 lc rgb '#c03020' title 'closed loop, mean'%s\n",
             tmp, name, n, t_dist, t_dist, 6 + n, csv,
             open ? ", \\\n  '' skip 1 using 1:6 with lines lw 2 dt 2 lc rgb '#404040' title 'open loop'" : "");
    return app_gnuplot(script, tmp, png);
}

static void seed_line(const aeroserv_closedloop_member *e)
{
    char th[48] = "";
    if (e->envelope.t_half >= 0) snprintf(th, sizeof th, ", halved after %.2f periods", e->envelope.t_half);
    printf("  seed %-6ld %-15s last period %8.4f deg%s; %ld halved, %ld of %ld steps unconverged; %.1f s\n",
           e->seed, verdict_short(verdict_of(e)), e->envelope.last / DEG, th, e->halved, e->unconverged, e->steps,
           e->wall_s);
    fflush(stdout);
}

/* Member `seed` of ens (its period_max valid until the next add). 0 found, -1 not. */
static int member_find(const aeroserv_closedloop_ensemble *ens, long seed, aeroserv_closedloop_member *m)
{
    for (long i = 0; i < aeroserv_closedloop_ensemble_get_member_count(ens); i++) {
        m->struct_size = sizeof *m;
        if (aeroserv_closedloop_ensemble_get_member(ens, i, m) == AEROSERV_OK && m->seed == seed) return 0;
    }
    return -1;
}

/* One seed's run into dir/seed_<s>/ (its CSV, summary and plot, without the open loop),
 * added to ens. */
static int ensemble_member(const app_options *o, const aeroserv_case *c, cl_cfg *g, const char *dir, long seed,
                           progress *prog, aeroserv_closedloop_ensemble *ens)
{
    char sub[4200], name[64], label[96], chk[4300];
    snprintf(name, sizeof name, "seed_%ld", seed);
    if (app_subdir(sub, sizeof sub, dir, name) != 0) return -1;
    app_path(chk, sizeof chk, sub, "closedloop.checkpoint");
    g->ap.seed = (unsigned long)seed;
    snprintf(label, sizeof label, "seed %ld", seed);
    cl_result r;
    const cl_ckpt ck = {g->checkpoint_every > 0 ? chk : NULL, NULL, 0};
    int rc = -1;
    if (run_loop(c, g, 0, &ck, &r, prog, label, ens) < 0) goto out;
    if (r.status != AEROSERV_OK) app_error("seed %ld: %s", seed, r.msg);
    warn_capped(label, &r, g);
    if (write_samples(sub, g, &r, NULL) != 0 || write_steps(sub, g, &r, NULL) != 0) goto out;
    char sum[8192];
    const cl_paths pp = {"", "", chk, ""};
    summary_text(sum, sizeof sum, c, g, &r, NULL, &pp);
    if (out_write_text(sub, "summary.txt", sum) != 0) goto out;
    int png = 1;
    aeroserv_case_get_bool(c, "output", "png", &png);
    if (png && !o->no_png && write_plot(sub, app_string(c, "case", "name"), 0) < 0) goto out;
    rc = 0;
out:
    result_free(&r);
    return rc;
}

/* The ensemble: the seeds [control] seed ... seed + N - 1, seed j on rank j mod size; rank
 * 0 runs the open loop once (the flap held: no seed in it), gathers, writes and prints.
 * 0 every run completed; 1 all ran, some step failed; -1 an error (reported). */
static int run_ensemble(const app_options *o, const aeroserv_case *c, cl_cfg *g, const char *dir, progress *prog,
                        int rank, int size)
{
    const long n = o->seeds, s0 = (long)g->ap.seed;
    if (s0 > 2147483647L - (n - 1)) {
        app_error("[control] seed %ld and --seeds %ld: seeds beyond 2147483647", s0, n);
        return -1;
    }
    int rc = -1;
    aeroserv_closedloop_ensemble *ens = NULL, *ens_open = NULL; /* the seeds; the open loop alone */
    aeroserv_closedloop_member open = {.struct_size = sizeof open}, m;
    cl_result ro;
    memset(&ro, 0, sizeof ro);
    if (aeroserv_closedloop_ensemble_create(&ens) != AEROSERV_OK ||
        aeroserv_closedloop_ensemble_create(&ens_open) != AEROSERV_OK) {
        app_error("out of memory");
        goto out;
    }
    if (rank == 0 && !o->quiet) {
        printf("aeroserv closedloop: %s: %ld seeds (%ld to %ld)%s\n", app_string(c, "case", "name"), n, s0, s0 + n - 1,
               size > 1 ? " over MPI ranks" : "");
        fflush(stdout);
    }
    if (rank == 0 && g->compare) {
        char sub[4200];
        const cl_ckpt ck = {NULL, NULL, 0};
        if (app_subdir(sub, sizeof sub, dir, "open_loop") != 0 || run_loop(c, g, 1, &ck, &ro, prog, "open loop", ens_open) < 0)
            goto out;
        if (ro.status != AEROSERV_OK) app_error("open loop: %s", ro.msg);
        warn_capped("open loop", &ro, g);
        if (write_samples(sub, g, &ro, NULL) != 0 || write_steps(sub, g, &ro, NULL) != 0 ||
            aeroserv_closedloop_ensemble_get_member(ens_open, 0, &open) != AEROSERV_OK)
            goto out;
    }
    for (long j = rank; j < n; j += size) {
        if (ensemble_member(o, c, g, dir, s0 + j, prog, ens) != 0 || member_find(ens, s0 + j, &m) != 0) {
            if (size > 1) fmpi_abort(1);
            goto out;
        }
        if (rank == 0 && !o->quiet) seed_line(&m);
        if (rank > 0) {
            size_t bytes = 0;
            double *b = member_pack(&m, &bytes);
            if (!b) {
                app_error("MPI rank %d: out of memory", rank);
                fmpi_abort(1);
            }
            fmpi_send(0, CL_TAG_SEED, b, bytes);
            free(b);
        }
    }
    if (rank > 0) {
        rc = 0;
        goto out;
    }
    for (long got = 0, want = n - (n + size - 1) / size; got < want; got++) {
        int src = 0, tag = 0;
        void *buf = NULL;
        size_t bytes = 0;
        if (fmpi_recv(1, &src, &tag, &buf, &bytes) < 0 || tag != CL_TAG_SEED || member_unpack(buf, bytes, &m) != 0 ||
            m.seed < s0 || m.seed >= s0 + n || aeroserv_closedloop_ensemble_add(ens, &m) != AEROSERV_OK) {
            app_error("MPI rank %d: unexpected message (tag %d, %zu bytes)", src, tag, bytes);
            free(buf);
            fmpi_abort(1);
        }
        if (!o->quiet) seed_line(&m);
        free(buf);
    }
    /* the tables, the plot, the summary */
    aeroserv_closedloop_ensemble_summary es = {.struct_size = sizeof es};
    if (write_ensemble_runs(dir, ens) != 0 || write_ensemble_envelope(dir, ens, g->compare ? &open : NULL) != 0 ||
        aeroserv_closedloop_ensemble_get_summary(ens, &es) != AEROSERV_OK)
        goto out;
    char sum[8192];
    const size_t cap = sizeof sum;
    size_t nlen = 0, *len = &nlen;
    ADD("aeroserv closedloop: %s: an ensemble of %ld seeds (%ld to %ld)%s\n", app_string(c, "case", "name"), n, s0,
        s0 + n - 1, size > 1 ? " over MPI ranks" : "");
    setup_lines(sum, cap, len, c, g);
    if (g->dual)
        ADD("  dual time      %s, %.1f inner iterations per step on average (at most %d, %g orders); %ld redone "
            "as two halves (at most %d deep); %ld of %ld steps stopped at the cap unconverged (all seeds)\n",
            dual_name(g), es.steps ? (double)es.inner_total / (double)es.steps : 0.0, g->max_inner, g->orders,
            es.halved, g->dual_halvings, es.unconverged, es.steps);
    ADD("  runs           %.1f s of runs in all\n", es.wall_s);
    ADD("  verdicts       %ld suppressed, %ld not suppressed, %ld undecided, %ld failed (of %ld)\n", es.suppressed,
        es.not_suppressed, es.undecided, es.failed, n);
    ADD("  pitch amplitude (max |alpha| over one pitch period, deg), over the seeds:\n");
    ADD("  %-28s %10s %10s %10s %10s %10s\n", "", "mean", "sd", "std error", "min", "max");
    stat_line(sum, cap, len, "before disturbance", es.before, 1 / DEG);
    stat_line(sum, cap, len, "first period after", es.first_after, 1 / DEG);
    stat_line(sum, cap, len, "last period", es.last, 1 / DEG);
    stat_line(sum, cap, len, "last / first period after", es.last_over_first, 1);
    stat_line(sum, cap, len, "time to halve (periods)", es.t_half, 1);
    if (g->compare)
        ADD("  open loop      before %.4f, first period after %.4f, last period %.4f deg: %s; %ld redone as two "
            "halves; %ld of %ld steps stopped at the cap unconverged\n",
            open.envelope.before / DEG, open.envelope.first_after / DEG, open.envelope.last / DEG,
            verdict_text(verdict_of(&open)), open.halved, open.unconverged, open.steps);
    if (out_write_text(dir, "summary.txt", sum) != 0) goto out;
    if (!o->quiet) {
        fputs(sum, stdout);
        printf("  results in     %s/ (ensemble_runs.csv, ensemble_envelope.csv, ensemble.png, seed_<s>/%s)\n", dir,
               g->compare ? ", open_loop/" : "");
    }
    int png = 1;
    aeroserv_case_get_bool(c, "output", "png", &png);
    const double t_dist = (double)g->ap.disturbance_sample * g->te / g->period;
    if (png && !o->no_png && write_ensemble_plot(dir, app_string(c, "case", "name"), n, g->compare, t_dist) < 0)
        goto out;
    rc = es.failed == 0 && ro.status == AEROSERV_OK ? 0 : 1;
out:
    aeroserv_closedloop_ensemble_destroy(ens);
    aeroserv_closedloop_ensemble_destroy(ens_open);
    result_free(&ro);
    return rc;
}
#undef ADD

int cmd_closedloop(const app_options *o)
{
    int rank = 0, size = 1;
    if (fmpi_start(&rank, &size) != 0) return 1;
    if (size > 1 && !o->seeds) {
        if (rank == 0) app_error("closedloop under mpirun: give --seeds N (one run needs one process)");
        fmpi_stop();
        return 1;
    }
    aeroserv_case *c = app_load_case(o);
    if (!c) {
        if (size > 1) fmpi_abort(1);
        return 1;
    }
    int rc = 1, ensemble_done = 0;
    aeroserv_mesh *m = NULL;
    cl_result rc_closed, rc_open;
    memset(&rc_closed, 0, sizeof rc_closed);
    memset(&rc_open, 0, sizeof rc_open);
    char dir[4096], restart[4096] = "", restart_open[4200], chk[4200], chk_open[4200];
    progress prog;
    progress_init(&prog, 0);
    cl_cfg g;
    memset(&g, 0, sizeof g);
    g.mach = app_real(c, "flow", "mach");
    read_structure(c, &g);
    read_control(c, &g);
    long steps_per_sample = 0;
    {
        aeroserv_closedloop_params clp; /* the library's binding of [control] */
        aeroserv_case_get_closedloop_params(c, &clp);
        steps_per_sample = clp.steps_per_sample;
        g.dual = clp.scheme == AEROSERV_COUPLED_DUAL;
        g.max_inner = clp.dual_max_inner;
        g.orders = clp.dual_orders;
        g.dual_scheme = clp.dual_scheme;
        g.dual_cfl = clp.dual_cfl;
        g.dual_passes = clp.dual_passes;
        g.dual_start = clp.dual_start;
        g.dual_halvings = clp.dual_halvings;
    }
    aeroserv_case_get_bool(c, "control", "compare_open_loop", &g.compare);
    {
        const char *file = NULL;
        long line = 0;
        if (aeroserv_case_get_source(c, "structure", "n_dof", &file, &line) == AEROSERV_OK && line > 0 &&
            app_int(c, "structure", "n_dof") != 2 && !g.sp.flap_servo) {
            char origin[1024];
            app_key_origin(c, "structure", "n_dof", origin, sizeof origin);
            app_error("warning: %s ignored: closedloop drives the flap of the 2-DOF section by the actuator", origin);
        }
    }
    /* the structure alone first: omega_alpha and the sampling time */
    aeroserv_structure *st0 = create_structure(c, &g);
    if (!st0) goto out;
    g.omega_a = aeroserv_structure_get_omega_alpha(st0);
    aeroserv_structure_destroy(st0);
    g.period = 2 * PI / g.omega_a;
    g.te = g.ap.t_e; /* the binding's: [control] t_e pi / omega_alpha, flow time */
    g.checkpoint_every = app_int(c, "control", "checkpoint_every");
    if (aeroserv_case_get_path(c, "control", "restart", restart, sizeof restart) != AEROSERV_OK) {
        app_error("%s", aeroserv_case_last_error(c));
        goto out;
    }
    if (o->seeds && restart[0]) {
        char origin[512];
        app_key_origin(c, "control", "restart", origin, sizeof origin);
        app_error("%s: --seeds runs every seed from the start (a seed's checkpoint is DIR/seed_<s>/closedloop.checkpoint: "
                  "continue one seed alone with --set control.seed=<s>)",
                  origin);
        goto out;
    }
    if (app_output_dir(c, dir, sizeof dir) != 0) goto out;
    if (!(m = app_build_mesh(c))) goto out;
    g.mesh = m;
    aeroserv_mesh_get_counts(m, &g.nc);
    g.n = g.nc.n_nodes;
    progress_init(&prog, rank == 0 && progress_wanted(c, o->quiet));
    g.quiet = o->quiet || rank > 0;
    g.nps = steps_per_sample;
    if (g.dual) /* dual time needs no stable step to choose */
        aeroserv_closedloop_choose_steps(AEROSERV_COUPLED_DUAL, g.nps, g.te, 0.0, &g.nps);
    /* the steady start now, unless a restart needs it neither for the time step nor
     * (perhaps) for the open loop */
    if ((!restart[0] || g.nps == 0) && steady_start(c, &g) != 0) goto out;
    /* the library's rule (the runs take the same) */
    if (aeroserv_closedloop_choose_steps(g.dual ? AEROSERV_COUPLED_DUAL : AEROSERV_COUPLED_EXPLICIT, g.nps, g.te,
                                         g.dt_stable, &g.nps) != AEROSERV_OK) {
        app_error("stable time step %g: %g steps per sampling time %g", g.dt_stable, ceil(g.te / g.dt_stable), g.te);
        goto out;
    }
    if (g.samples > 100000000L / g.nps) {
        app_error("%ld samples of %ld steps: too many steps (at most 100000000)", g.samples, g.nps);
        goto out;
    }
    g.dt = g.te / (double)g.nps;
    if (!g.dual && app_check_explicit_step(c, "control", "steps_per_sample", "T_e", g.nps, g.te, g.dt_stable) != 0)
        goto out;
    if (o->seeds) {
        int erc = run_ensemble(o, c, &g, dir, &prog, rank, size);
        ensemble_done = erc >= 0;
        rc = erc == 0 ? 0 : 1;
        goto out;
    }

    /* checkpoints: closedloop.checkpoint (closed loop) and closedloop_open.checkpoint (open
     * loop) in the output directory; a restart continues the closed loop from the file
     * given and the open loop from closedloop_open.checkpoint beside it, if there is one */
    app_path(chk, sizeof chk, dir, "closedloop.checkpoint");
    app_path(chk_open, sizeof chk_open, dir, "closedloop_open.checkpoint");
    {
        const char *slash = strrchr(restart, '/');
        int len = slash ? (int)(slash - restart) + 1 : 0;
        snprintf(restart_open, sizeof restart_open, "%.*s%s", len, restart, "closedloop_open.checkpoint");
    }
    if (!restart[0] && g.checkpoint_every > 0) remove(chk_open); /* a stale one of an earlier run */
    const cl_ckpt ck_closed = {g.checkpoint_every > 0 ? chk : NULL, restart[0] ? restart : NULL, 0};
    cl_ckpt ck_open = {g.checkpoint_every > 0 ? chk_open : NULL,
                       restart[0] && access(restart_open, F_OK) == 0 ? restart_open : NULL, 1};

    const char *name = app_string(c, "case", "name");
    g.fields_dir = dir;
    if (run_loop(c, &g, 0, &ck_closed, &rc_closed, &prog, "closed loop", NULL) < 0) goto out;
    if (rc_closed.status != AEROSERV_OK) {
        app_error("closed loop: %s", rc_closed.msg);
    }
    if (g.compare) {
        int orc = run_loop(c, &g, 1, &ck_open, &rc_open, &prog, "open loop", NULL);
        if (orc == -2) {
            ck_open.restart = NULL;
            result_free(&rc_open);
            orc = run_loop(c, &g, 1, &ck_open, &rc_open, &prog, "open loop", NULL);
        }
        if (orc < 0) goto out;
        if (rc_open.status != AEROSERV_OK) app_error("open loop: %s", rc_open.msg);
    }
    const cl_result *op = g.compare ? &rc_open : NULL;
    if (write_samples(dir, &g, &rc_closed, op) != 0 || write_steps(dir, &g, &rc_closed, op) != 0) goto out;

    /* summary */
    warn_capped("closed loop", &rc_closed, &g);
    if (op) warn_capped("open loop", op, &g);
    if (rc_closed.spring_unconverged > 0)
        app_error("warning: closed loop: %ld grid moves stopped the flap-spring solve at its cap (100 000 sweeps) "
                  "short of 1e-10",
                  rc_closed.spring_unconverged);
    char sum[8192];
    const cl_paths pp = {restart, restart_open, chk, chk_open};
    summary_text(sum, sizeof sum, c, &g, &rc_closed, op, &pp);
    int wrc = out_write_text(dir, "summary.txt", sum);
    if (!o->quiet) {
        fputs(sum, stdout);
        printf("  results in     %s/\n", dir);
    }
    if (wrc != 0) goto out;
    int png = 1;
    aeroserv_case_get_bool(c, "output", "png", &png);
    if (png && !o->no_png && write_plot(dir, name, op != NULL) < 0) goto out;
    rc = rc_closed.status == AEROSERV_OK && (!op || rc_open.status == AEROSERV_OK) ? 0 : 1;
out:
    progress_clear(&prog);
    result_free(&rc_closed);
    result_free(&rc_open);
    free(g.w0);
    aeroserv_mesh_destroy(m);
    aeroserv_case_destroy(c);
    if (size > 1 && rc != 0 && !ensemble_done) fmpi_abort(1); /* the other ranks may wait for this one */
    fmpi_stop();
    return rc;
}

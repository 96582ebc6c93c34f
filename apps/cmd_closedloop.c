/* aeroserv closedloop: adaptive flutter suppression of the 2-DOF section of [structure],
 * the flap driven by the actuator ([control]; docs/closed-loop.md), and the same
 * disturbance in open loop for comparison; checkpoints of both loops and restart. */
#include <limits.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/adaptive.h"
#include "app.h"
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
    int dual, max_inner, dual_scheme;
    double orders, dual_cfl;
    int compare;
    aeroserv_adaptive_params ap;   /* without the handles */
    const aeroserv_mesh *mesh;
    double *w0;                    /* steady state, 4 n (NULL until steady_start) */
    size_t n;
    long checkpoint_every;         /* flow steps; 0 = no checkpoints */
    int quiet;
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
    long ns, nw;
    aeroserv_status status;
    char msg[2048];
    long inner_total;
    long unconverged;              /* dual steps whose inner iterations stopped at the cap */
    double wall_s;
    long restart_step;             /* flow steps restored from the checkpoint; -1: a fresh start */
} cl_result;

/* The application blob of a closedloop checkpoint (after the loop's own state): a tag
 * and the inner-iteration total of the summary, little-endian. */
#define CL_BLOB_SIZE 24
static const char CL_MAGIC[8] = {'A', 'S', 'C', 'L', 'R', 'U', 'N', '2'};

static void blob_put(unsigned char *b, long inner_total, long unconverged)
{
    memcpy(b, CL_MAGIC, sizeof CL_MAGIC);
    uint64_t v = (uint64_t)inner_total, u = (uint64_t)unconverged;
    for (int k = 0; k < 8; k++) b[8 + k] = (unsigned char)(v >> (8 * k));
    for (int k = 0; k < 8; k++) b[16 + k] = (unsigned char)(u >> (8 * k));
}

static int blob_get(const unsigned char *b, size_t n, long *inner_total, long *unconverged)
{
    if (n != CL_BLOB_SIZE || memcmp(b, CL_MAGIC, sizeof CL_MAGIC) != 0) return -1;
    uint64_t v = 0, u = 0;
    for (int k = 7; k >= 0; k--) v = (v << 8) | b[8 + k];
    for (int k = 7; k >= 0; k--) u = (u << 8) | b[16 + k];
    if (v > (uint64_t)LONG_MAX || u > (uint64_t)LONG_MAX) return -1;
    *inner_total = (long)v;
    *unconverged = (long)u;
    return 0;
}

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

static const app_key_map control_keys[] = {
    {"random_amplitude = ", "control", "learning_amplitude"},
    {"beta_max = ", "control", "beta_max"},
    {"r_u = ", "control", "r_u"},
    {"n_modes = ", "control", "modes"},
    {"lambda = ", "control", "lambda"},
    {"t_e = ", "control", "t_e"},
    {"cutoff = ", "control", "cutoff_fraction"},
    {"filter_order = ", "control", "filter_order"},
    {"filter_rate = ", "control", "filter_rate"},
    {"rate_max = ", "control", "rate_deg"},
    {"tau = ", "control", "tau"},
    {"sensor_x = ", "control", "sensor_x"},
};

static const app_key_map structure_keys[] = {
    {"mu = ", "structure", "mu"},
    {"u_reduced = ", "structure", "u_reduced"},
    {"mach = ", "flow", "mach"},
    {"omega_h_ratio = ", "structure", "omega_h_ratio"},
    {"r_alpha2", "structure", "r_alpha2"},
    {"mass matrix", "structure", "r_alpha2"},
    {"eta = ", "structure", "eta"},
    {"zeta", "structure", "zeta_alpha"},
    {"a = ", "structure", "a"},
};

static const app_key_map flow_keys[] = {
    {"mach = ", "flow", "mach"},      {"alpha_deg = ", "flow", "alpha"}, {"gamma = ", "flow", "gamma"},
    {"cfl = ", "flow", "cfl"},        {"k2 = ", "flow", "k2"},           {"k4 = ", "flow", "k4"},
    {"jst_smoothing = ", "flow", "jst_smoothing"},
    {"irs_eps = ", "steady", "irs_eps"},
};


static void read_structure(const aeroserv_case *c, cl_cfg *g)
{
    aeroserv_structure_params *sp = &g->sp;
    app_structure_params(c, g->mach, sp);
    sp->n_dof = 2; /* the flap is driven by the actuator: flap inertia neglected */
    g->x_ea = 0.5 * (1.0 + sp->a);
    g->x_hinge = 0.5 * (1.0 + sp->c_beta);
}

static aeroserv_flow *create_flow(const aeroserv_case *c, const cl_cfg *g)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = g->mesh;
    fp.mach = g->mach;
    fp.alpha_deg = app_real(c, "flow", "alpha");
    fp.gamma = app_real(c, "flow", "gamma");
    fp.k2 = app_real(c, "flow", "k2");
    fp.k4 = app_real(c, "flow", "k4");
    fp.jst_smoothing = app_real(c, "flow", "jst_smoothing");
    fp.cfl = app_real(c, "flow", "cfl");
    fp.irs_eps = app_real(c, "steady", "irs_eps");
    fp.moment_x = g->x_ea; /* C_m about the elastic axis, C_h about the hinge of [structure] */
    fp.hinge_x = g->x_hinge;
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    aeroserv_flow *flow = NULL;
    aeroserv_status st = aeroserv_flow_create(&fp, &flow);
    if (st != AEROSERV_OK) {
        app_report_refusal(c, err[0] ? err : aeroserv_strerror(st), flow_keys, sizeof flow_keys / sizeof flow_keys[0]);
        return NULL;
    }
    return flow;
}

static aeroserv_deformer *create_deformer(const aeroserv_case *c, const cl_cfg *g)
{
    static const app_key_map origin[] = {{"hinge", "structure", "c_beta"}};
    return app_create_deformer(c, g->mesh, g->x_ea, 0.0, g->x_hinge, 0.0, origin, sizeof origin / sizeof origin[0]);
}

static aeroserv_structure *create_structure(const aeroserv_case *c, const cl_cfg *g)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_structure_params sp = g->sp;
    sp.error_text = err;
    sp.error_text_size = sizeof err;
    aeroserv_structure *s = NULL;
    aeroserv_status st = aeroserv_structure_create(&sp, &s);
    if (st != AEROSERV_OK) {
        app_report_refusal(c, err[0] ? err : aeroserv_strerror(st), structure_keys,
                           sizeof structure_keys / sizeof structure_keys[0]);
        return NULL;
    }
    return s;
}

/* The [control] parameters of the loop (handles and dt set per run). */
static void read_control(const aeroserv_case *c, cl_cfg *g)
{
    aeroserv_adaptive_params *p = &g->ap;
    aeroserv_adaptive_params_init(p);
    p->sensor_x = app_real(c, "control", "sensor_x");
    p->filter_order = (int)app_int(c, "control", "filter_order");
    p->filter_model = strcmp(app_string(c, "control", "filter_model"), "analog") == 0 ? AEROSERV_ADAPTIVE_FILTER_ANALOG
                                                                                      : AEROSERV_ADAPTIVE_FILTER_DIGITAL;
    p->filter_rate = (int)app_int(c, "control", "filter_rate");
    p->sensor = strcmp(app_string(c, "control", "sensor"), "displacement") == 0 ? AEROSERV_ADAPTIVE_SENSOR_DISPLACEMENT
                                                                                 : AEROSERV_ADAPTIVE_SENSOR_ACCELERATION;
    p->n_modes = (int)app_int(c, "control", "modes");
    p->lambda = app_real(c, "control", "lambda");
    p->r_u = app_real(c, "control", "r_u");
    p->beta_max = app_real(c, "control", "beta_max") * DEG;
    p->rate_max = app_real(c, "control", "rate_deg") * AEROSERV_ACTUATOR_PAPER_RATE;
    p->tau = app_real(c, "control", "tau");
    p->learning_samples = (int)app_int(c, "control", "learning");
    p->random_amplitude = app_real(c, "control", "learning_amplitude") * DEG;
    p->seed = (unsigned long)app_int(c, "control", "seed");
    p->disturbance_sample = app_int(c, "control", "learning") + app_int(c, "control", "disturb_after");
    const char *kind = app_string(c, "control", "disturbance");
    const double size = app_real(c, "control", "disturbance_size");
    p->disturbance_size = size;
    if (strcmp(kind, "hdot") == 0) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_HDOT;
    } else if (strcmp(kind, "alphadot") == 0) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_ALPHADOT;
        p->disturbance_size = size * DEG;
    } else if (strcmp(kind, "h") == 0) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_H;
    } else if (strcmp(kind, "alpha") == 0) {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_ALPHA;
        p->disturbance_size = size * DEG;
    } else {
        p->disturbance = AEROSERV_ADAPTIVE_DISTURB_NONE;
    }
    g->samples = app_int(c, "control", "samples");
    p->max_samples = g->samples;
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

/* One run of the loop from the steady state, or continued from a checkpoint; 0 completed,
 * 1 a step failed (r->msg, the records up to it kept), -1 set-up error (reported), -2 an
 * optional restart refused (reported as a warning; nothing run). */
static int run_loop(const aeroserv_case *c, cl_cfg *g, int open_loop, const cl_ckpt *ck, cl_result *r,
                    progress *prog, const char *label)
{
    memset(r, 0, sizeof *r);
    r->restart_step = -1;
    int rc = -1;
    const int restart = ck->restart != NULL;
    if (!restart && steady_start(c, g) != 0) return -1;
    aeroserv_flow *flow = NULL;
    aeroserv_structure *st = NULL;
    aeroserv_deformer *def = NULL;
    aeroserv_coupled *cpl = NULL;
    aeroserv_adaptive *ad = NULL;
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
    aeroserv_coupled_params cp;
    aeroserv_coupled_params_init(&cp);
    cp.flow = flow;
    cp.structure = st;
    cp.deformer = def;
    cp.scheme = g->dual ? AEROSERV_COUPLED_DUAL : AEROSERV_COUPLED_EXPLICIT;
    cp.dt = g->dt;
    cp.pivot_x = g->x_ea;
    cp.hinge_x = g->x_hinge;
    cp.dual_max_inner = g->max_inner;
    cp.dual_orders = g->orders;
    cp.dual_scheme = g->dual_scheme;
    cp.dual_cfl = g->dual_cfl;
    cp.error_text = err;
    cp.error_text_size = sizeof err;
    if ((s = aeroserv_coupled_create(&cp, &cpl)) != AEROSERV_OK) {
        app_error("%s", err[0] ? err : aeroserv_strerror(s));
        goto out;
    }
    aeroserv_adaptive_params ap = g->ap;
    ap.coupled = cpl;
    ap.structure = st;
    ap.dt = g->dt;
    ap.t_e = g->te;
    ap.cutoff = app_real(c, "control", "cutoff_fraction") * PI / g->te;
    ap.open_loop = open_loop;
    ap.log = log_cb;
    ap.log_user = &lc;
    ap.error_text = err;
    ap.error_text_size = sizeof err;
    if ((s = aeroserv_adaptive_create(&ap, &ad)) != AEROSERV_OK) {
        app_report_refusal(c, err[0] ? err : aeroserv_strerror(s), control_keys,
                           sizeof control_keys / sizeof control_keys[0]);
        goto out;
    }
    long step0 = 0;
    unsigned char blob[CL_BLOB_SIZE];
    if (restart) {
        size_t got = 0;
        s = aeroserv_adaptive_checkpoint_read(ad, ck->restart, blob, sizeof blob, &got);
        if (s == AEROSERV_OK && blob_get(blob, got, &r->inner_total, &r->unconverged) != 0) {
            app_error("%s: restart: %s: an adaptive-loop checkpoint, but not of aeroserv closedloop", label,
                      ck->restart);
            goto out;
        }
        if (s != AEROSERV_OK) {
            const char *why = aeroserv_adaptive_last_error(ad);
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
        step0 = aeroserv_adaptive_get_step_count(ad);
        r->restart_step = step0;
    }
    r->s = malloc((size_t)g->samples * sizeof *r->s);
    r->w = malloc((size_t)(g->samples * g->nps) * sizeof *r->w);
    if (!r->s || !r->w) {
        app_error("out of memory (%ld samples of %ld steps)", g->samples, g->nps);
        goto out;
    }
    const long total = g->samples * g->nps;
    const double t_run = progress_now();
    const long unconverged0 = r->unconverged; /* those of the run before a restart */
    rc = 0;
    for (long i = step0; i < total; i++) {
        s = aeroserv_adaptive_step(ad);
        if (s != AEROSERV_OK) {
            r->status = s;
            snprintf(r->msg, sizeof r->msg, "%s", aeroserv_adaptive_last_error(ad));
            rc = 1;
            break;
        }
        aeroserv_coupled_report rep;
        aeroserv_coupled_get_report(cpl, &rep);
        r->inner_total += rep.inner;
        r->unconverged = unconverged0 + aeroserv_coupled_get_unconverged(cpl);
        if (ck->write && g->checkpoint_every > 0 && ((i + 1) % g->checkpoint_every == 0 || i + 1 == total)) {
            blob_put(blob, r->inner_total, r->unconverged);
            s = aeroserv_adaptive_checkpoint_write(ad, ck->write, blob, sizeof blob);
            if (s != AEROSERV_OK) {
                r->status = s;
                snprintf(r->msg, sizeof r->msg, "checkpoint at step %ld: %s", i + 1, aeroserv_adaptive_last_error(ad));
                rc = 1;
                break;
            }
        }
        if (prog->enabled) {
            aeroserv_adaptive_step_record w;
            aeroserv_adaptive_get_step_record(ad, i, &w);
            const long k = aeroserv_adaptive_get_sample_count(ad);
            double el = progress_now() - t_run, rate = el > 0 ? (double)(i + 1 - step0) / el : 0;
            char eta[32];
            progress_format_time(rate > 0 ? (double)(total - i - 1) / rate : -1, eta, sizeof eta);
            progress_show(prog, i + 1 == total, "%s: sample %ld/%ld  omega t/2pi %.2f  alpha %+.3f deg  beta %+.3f deg  ETA %s",
                          label, k, g->samples, w.t / g->period, w.alpha / DEG, w.beta / DEG, eta);
        }
    }
    r->wall_s = progress_now() - t_run;
    progress_clear(prog);
    r->ns = aeroserv_adaptive_get_sample_count(ad);
    r->nw = aeroserv_adaptive_get_step_count(ad);
    for (long k = 0; k < r->ns; k++) aeroserv_adaptive_get_sample(ad, k, &r->s[k]);
    for (long i = 0; i < r->nw; i++) aeroserv_adaptive_get_step_record(ad, i, &r->w[i]);
out:
    aeroserv_adaptive_destroy(ad);
    aeroserv_coupled_destroy(cpl);
    aeroserv_deformer_destroy(def);
    aeroserv_structure_destroy(st);
    aeroserv_flow_destroy(flow);
    return rc;
}

static void result_free(cl_result *r)
{
    free(r->s);
    free(r->w);
}

static const char *phase_name(int ph)
{
    switch (ph) {
    case AEROSERV_ADAPTIVE_LEARNING: return "learning";
    case AEROSERV_ADAPTIVE_ENGAGED: return "engaged";
    case AEROSERV_ADAPTIVE_OPEN_LOOP: return "open";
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
    fputc('\n', f.f);
    fprintf(f.f, "0,0,0.00000000,0,0,0,0,%.10g,%.10g", r->ns ? r->s[0].y : 0.0, r->ns ? r->s[0].y_filtered : 0.0);
    if (o) fprintf(f.f, ",0,0,%.10g", o->ns ? o->s[0].y_filtered : 0.0);
    fputc('\n', f.f);
    for (long i = 0; i < r->nw; i++) {
        const aeroserv_adaptive_step_record *w = &r->w[i];
        fprintf(f.f, "%ld,%.10g,%.8f,%.10g,%.10g,%.10g,%.10g,%.10g,%.10g", w->step, w->t, w->t / g->period, w->h,
                w->alpha / DEG, w->beta / DEG, w->command / DEG, w->y, w->y_filtered);
        if (o && i < o->nw)
            fprintf(f.f, ",%.10g,%.10g,%.10g", o->w[i].h, o->w[i].alpha / DEG, o->w[i].y_filtered);
        else if (o)
            fprintf(f.f, ",,,");
        fputc('\n', f.f);
    }
    return out_close(&f);
}

/* Pitch envelope of a run around the disturbance instant td. */
typedef struct cl_env {
    int have_dist;       /* the disturbance was reached */
    double before;       /* max |alpha| over the pitch period before the disturbance, rad */
    double peak;         /* over the first pitch period after it */
    double end;          /* over the last pitch period of the run */
    double t_half;       /* pitch periods from the disturbance until |alpha| stays below peak/2; < 0 never */
    double beta_peak;    /* max |beta| */
    long saturated;      /* samples whose command was limited */
    long at_limit;       /* samples with the flap at +-beta_max */
} cl_env;

static void envelope(const cl_cfg *g, const cl_result *r, cl_env *e)
{
    memset(e, 0, sizeof *e);
    e->t_half = -1;
    const long kd = g->ap.disturbance_sample;
    const double P = g->period;
    double td = 0;
    e->have_dist = kd < r->ns && g->ap.disturbance != AEROSERV_ADAPTIVE_DISTURB_NONE;
    if (kd < r->ns) td = r->s[kd].t;
    else if (r->nw) td = r->w[r->nw - 1].t;
    const double tend = r->nw ? r->w[r->nw - 1].t : 0;
    for (long i = 0; i < r->nw; i++) {
        const double t = r->w[i].t, a = fabs(r->w[i].alpha);
        if (t <= td && t > td - P) e->before = fmax(e->before, a);
        if (t > td && t <= td + P) e->peak = fmax(e->peak, a);
        if (t > tend - P) e->end = fmax(e->end, a);
        e->beta_peak = fmax(e->beta_peak, fabs(r->w[i].beta));
    }
    for (long k = 0; k < r->ns; k++) {
        e->saturated += r->s[k].saturated;
        e->at_limit += fabs(r->s[k].beta) >= g->ap.beta_max * (1 - 1e-12);
    }
    if (e->have_dist && e->peak > 0) {
        /* last step above peak/2: the envelope stays below it afterwards */
        long last = -1;
        for (long i = 0; i < r->nw; i++)
            if (r->w[i].t > td && fabs(r->w[i].alpha) > 0.5 * e->peak) last = i;
        if (last >= 0 && last + 1 < r->nw && tend - r->w[last].t >= P) e->t_half = (r->w[last].t - td) / P;
    }
}

/* "suppressed", "not suppressed", or "undecided (...)". */
static const char *verdict(const cl_cfg *g, const cl_result *r, const cl_env *e)
{
    if (!e->have_dist) return "undecided (the run ends before the disturbance)";
    const double td = r->s[g->ap.disturbance_sample].t, tend = r->w[r->nw - 1].t;
    if (tend - td < 2 * g->period) return "undecided (the run ends less than 2 pitch periods after the disturbance)";
    return e->t_half >= 0 && e->end <= 0.5 * e->peak ? "suppressed" : "not suppressed";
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

int cmd_closedloop(const app_options *o)
{
    aeroserv_case *c = app_load_case(o);
    if (!c) return 1;
    int rc = 1;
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
    g.dual = strcmp(app_string(c, "control", "scheme"), "dual") == 0;
    g.max_inner = (int)app_int(c, "control", "dual_max_inner");
    g.orders = app_real(c, "control", "dual_orders");
    g.dual_scheme = app_dual_scheme(c, "control");
    g.dual_cfl = app_real(c, "control", "dual_cfl");
    aeroserv_case_get_bool(c, "control", "compare_open_loop", &g.compare);
    {
        const char *file = NULL;
        long line = 0;
        if (aeroserv_case_get_source(c, "structure", "n_dof", &file, &line) == AEROSERV_OK && line > 0 &&
            app_int(c, "structure", "n_dof") != 2) {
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
    g.te = app_real(c, "control", "t_e") * PI / g.omega_a;
    g.checkpoint_every = app_int(c, "control", "checkpoint_every");
    if (aeroserv_case_get_path(c, "control", "restart", restart, sizeof restart) != AEROSERV_OK) {
        app_error("%s", aeroserv_case_last_error(c));
        goto out;
    }
    if (app_output_dir(c, dir, sizeof dir) != 0) goto out;
    if (!(m = app_build_mesh(c))) goto out;
    g.mesh = m;
    aeroserv_mesh_counts nc;
    aeroserv_mesh_get_counts(m, &nc);
    g.n = nc.n_nodes;
    progress_init(&prog, progress_wanted(c, o->quiet));
    g.quiet = o->quiet;
    g.nps = app_int(c, "control", "steps_per_sample");
    if (g.nps == 0 && g.dual) g.nps = 8;
    /* the steady start now, unless a restart needs it neither for the time step nor
     * (perhaps) for the open loop */
    if ((!restart[0] || g.nps == 0) && steady_start(c, &g) != 0) goto out;
    if (g.nps == 0) {
        double q = ceil(g.te / g.dt_stable);
        if (!(q <= 1e8)) {
            app_error("stable time step %g: %g steps per sampling time %g", g.dt_stable, q, g.te);
            goto out;
        }
        g.nps = q < 1 ? 1 : (long)q;
    }
    if (g.samples > 100000000L / g.nps) {
        app_error("%ld samples of %ld steps: too many steps (at most 100000000)", g.samples, g.nps);
        goto out;
    }
    g.dt = g.te / (double)g.nps;
    if (!g.dual && g.dt_stable > 0 && g.dt > g.dt_stable * (1.0 + 1e-9)) {
        char origin[512];
        app_key_origin(c, "control", "steps_per_sample", origin, sizeof origin);
        app_error("%s: the time step T_e/%ld = %g exceeds the explicit stability limit %g of scheme = explicit "
                  "(CFL %g of [flow]): use steps_per_sample = 0 (automatic) or at least %.0f",
                  origin, g.nps, g.dt, g.dt_stable, app_real(c, "flow", "cfl"), ceil(g.te / g.dt_stable));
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
    if (run_loop(c, &g, 0, &ck_closed, &rc_closed, &prog, "closed loop") < 0) goto out;
    if (rc_closed.status != AEROSERV_OK) {
        app_error("closed loop: %s", rc_closed.msg);
    }
    if (g.compare) {
        int orc = run_loop(c, &g, 1, &ck_open, &rc_open, &prog, "open loop");
        if (orc == -2) {
            ck_open.restart = NULL;
            result_free(&rc_open);
            orc = run_loop(c, &g, 1, &ck_open, &rc_open, &prog, "open loop");
        }
        if (orc < 0) goto out;
        if (rc_open.status != AEROSERV_OK) app_error("open loop: %s", rc_open.msg);
    }
    const cl_result *op = g.compare ? &rc_open : NULL;
    if (write_samples(dir, &g, &rc_closed, op) != 0 || write_steps(dir, &g, &rc_closed, op) != 0) goto out;

    /* summary */
    cl_env ec, eo;
    if (g.dual && rc_closed.unconverged > 0)
        app_error("warning: closed loop: %ld of %ld dual-time steps stopped at the inner-iteration cap ([control] "
                  "dual_max_inner = %d) short of the %g orders asked (docs/theory.md §7.1)",
                  rc_closed.unconverged, rc_closed.nw, g.max_inner, g.orders);
    envelope(&g, &rc_closed, &ec);
    if (op) envelope(&g, op, &eo);
    aeroserv_actuator_params acp;
    aeroserv_actuator_params_init(&acp);
    acp.rate_max = g.ap.rate_max;
    acp.tau = g.ap.tau;
    acp.beta_max = g.ap.beta_max;
    aeroserv_actuator *act = NULL;
    double dmax = 0;
    if (aeroserv_actuator_create(&acp, &act) == AEROSERV_OK) aeroserv_actuator_get_max_change(act, g.te, &dmax);
    aeroserv_actuator_destroy(act);
    long engaged_at = -1;
    for (long k = 0; k < rc_closed.ns; k++)
        if (rc_closed.s[k].phase == AEROSERV_ADAPTIVE_ENGAGED) {
            engaged_at = k;
            break;
        }
    char sum[8192];
    size_t len = 0;
#define ADD(...) app_appendf(sum, sizeof sum, &len, __VA_ARGS__)
    ADD("aeroserv closedloop: %s\n", name);
    ADD("  mesh           %zu nodes, %zu cells, %zu wall nodes\n", nc.n_nodes, nc.n_cells, nc.n_wall_nodes);
    ADD("  flight         M %g, U %g, mu %g, omega_alpha %.6g (flow time), pitch period %.6g\n", g.mach,
        g.sp.u_reduced, g.sp.mu, g.omega_a, g.period);
    ADD("  section        2 DOF: a %g, x_alpha %g, r_alpha2 %g, omega_h/omega_alpha %g; flap hinge c_beta %g "
        "(x = %.4g c), driven by the actuator\n",
        g.sp.a, g.sp.x_alpha, g.sp.r_alpha2, g.sp.omega_h_ratio, g.sp.c_beta, g.x_hinge);
    if (g.sp.eta != 1.0)
        ADD("  eta            %g: no effect here (the 2-DOF equations have no hinge-moment equation; the flap is "
            "kinematic)\n",
            g.sp.eta);
    ADD("  sampling       T_e %.6g (%g pi/omega_alpha), %ld flow steps of %.6g, %s\n", g.te,
        app_real(c, "control", "t_e"), g.nps, g.dt,
        g.dual ? "dual time stepping" : "explicit five-stage Runge-Kutta");
    if (g.dual)
        ADD("  dual time      %s, %.1f inner iterations per step on average (at most %d, %g orders); %ld of %ld "
            "steps stopped at the cap unconverged\n",
            g.dual_scheme == AEROSERV_STEADY_NEWTON ? "Newton-Krylov" : "LU-SGS",
            rc_closed.nw ? (double)rc_closed.inner_total / (double)rc_closed.nw : 0.0, g.max_inner, g.orders,
            rc_closed.unconverged, rc_closed.nw);
    char filt[96];
    if (g.ap.filter_model == AEROSERV_ADAPTIVE_FILTER_ANALOG)
        snprintf(filt, sizeof filt, "analog Butterworth filter order %d", g.ap.filter_order);
    else
        snprintf(filt, sizeof filt, "digital sine-Butterworth filter order %d at %d samples per T_e", g.ap.filter_order,
                 g.ap.filter_rate);
    ADD("  sensor         %s at x = %g c, %s, cutoff %.6g (%g of pi/T_e)%s\n", app_string(c, "control", "sensor"),
        g.ap.sensor_x, filt, app_real(c, "control", "cutoff_fraction") * PI / g.te,
        app_real(c, "control", "cutoff_fraction"),
        g.ap.filter_model == AEROSERV_ADAPTIVE_FILTER_ANALOG ? ", stepped exactly with the flow" : "");
    ADD("  actuator       beta_max %g deg, rate %.6g deg per flow time, tau %g; at most %.4g deg per T_e\n",
        g.ap.beta_max / DEG, g.ap.rate_max / DEG, g.ap.tau, dmax / DEG);
    ADD("  controller     M %d, lambda %g, r_u %g; learning %d samples within +-%g deg (seed %lu); engaged at "
        "sample %ld\n",
        g.ap.n_modes, g.ap.lambda, g.ap.r_u, g.ap.learning_samples, g.ap.random_amplitude / DEG, g.ap.seed,
        engaged_at);
    ADD("  disturbance    %s %g at sample %ld (omega_alpha t/2pi = %.3f)\n", app_string(c, "control", "disturbance"),
        app_real(c, "control", "disturbance_size"), g.ap.disturbance_sample,
        (double)g.ap.disturbance_sample * g.te / g.period);
    ADD("  run            %ld samples (%ld steps), omega_alpha t/2pi up to %.3f, %.1f s%s\n", rc_closed.ns,
        rc_closed.nw, rc_closed.nw ? rc_closed.w[rc_closed.nw - 1].t / g.period : 0.0, rc_closed.wall_s,
        rc_closed.status == AEROSERV_OK ? "" : " (STOPPED)");
    if (rc_closed.restart_step >= 0) {
        ADD("  restart        closed loop restarted from %s at step %ld", restart, rc_closed.restart_step);
        if (op && rc_open.restart_step >= 0)
            ADD("; open loop from %s at step %ld\n", restart_open, rc_open.restart_step);
        else
            ADD("%s\n", op ? "; open loop from the start" : "");
    }
    if (g.checkpoint_every > 0)
        ADD("  checkpoint     %s%s%s every %ld steps and at the end\n", chk, op ? " and " : "", op ? chk_open : "",
            g.checkpoint_every);
    if (rc_closed.status != AEROSERV_OK) ADD("  stopped        %s\n", rc_closed.msg);
    ADD("  pitch amplitude (max |alpha| over one pitch period, deg):\n");
    ADD("                 before disturbance  first period after  last period  time to halve (periods)\n");
    char th[32];
    if (ec.t_half >= 0) snprintf(th, sizeof th, "%.2f", ec.t_half);
    else snprintf(th, sizeof th, "not halved");
    ADD("  closed loop    %18.4f  %18.4f  %11.4f  %s\n", ec.before / DEG, ec.peak / DEG, ec.end / DEG, th);
    if (op) {
        if (eo.t_half >= 0) snprintf(th, sizeof th, "%.2f", eo.t_half);
        else snprintf(th, sizeof th, "not halved");
        ADD("  open loop      %18.4f  %18.4f  %11.4f  %s%s\n", eo.before / DEG, eo.peak / DEG, eo.end / DEG, th,
            rc_open.status == AEROSERV_OK ? "" : " (STOPPED)");
    }
    ADD("  flap           peak |beta| %.4f deg; command limited at %ld of %ld samples; flap at the limit at %ld\n",
        ec.beta_peak / DEG, ec.saturated, rc_closed.ns, ec.at_limit);
    ADD("  verdict        %s\n", verdict(&g, &rc_closed, &ec));
    if (op) ADD("  open loop      %s\n", verdict(&g, op, &eo));
#undef ADD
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
    return rc;
}

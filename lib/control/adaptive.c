/* The sampled-data adaptive loop: sensor -> filter -> estimator -> controller -> actuator
 * -> flap, around a borrowed coupled system (docs/closed-loop.md). */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "../common/common_internal.h"
#include "aeroserv/actuator.h"
#include "aeroserv/adaptive.h"
#include "aeroserv/checkpoint.h"
#include "aeroserv/controller.h"
#include "aeroserv/coupled.h"
#include "aeroserv/estimator.h"
#include "aeroserv/filter.h"
#include "aeroserv/structure.h"
#include "../common/bytes_internal.h"
#include "../coupling/coupled_checkpoint.h"
#include "../coupling/stepconv.h"
#include "control_internal.h"

#define PI 3.14159265358979323846
#define DEG (PI / 180.0)
/* largest number of step records (and so of steps) one loop may keep */
#define MAX_STEP_RECORDS 100000000L

struct aeroserv_adaptive {
    aeroserv__err err;
    aeroserv_adaptive_params p;  /* with the defaults resolved */
    aeroserv_coupled *cpl;
    aeroserv_filter *filt;
    aeroserv_estimator *est;
    aeroserv_controller *ctl;
    aeroserv_actuator *act;
    double omega_alpha;
    long nps;                    /* flow steps per sample */
    long rate;                   /* digital filter: filter samples per T_e (0 for the analog filter) */
    double t_e, cutoff;
    int n_theta, n_state;
    uint64_t rng;
    /* loop state */
    long nstep, nsample;
    double t0;                   /* flow time at the first step */
    double y_raw, y_filt;        /* sensor at the current instant */
    double command, u_prev;      /* command being followed; the previous sample's */
    int started;
    aeroserv_status failed;      /* sticky failure */
    double *theta, *phi, *x, *K;
    aeroserv_adaptive_sample *samples;
    aeroserv_adaptive_step_record *steps;
    aeroserv_step_convergence *conv; /* cap_steps: how each step's inner iterations went (not checkpointed) */
    long cap_samples, cap_steps;
    double *part;                /* checkpoint: one part's state (the longest of the four) */
    int servo;                   /* the structure's flap is a servo's: the actuator drives its reference */
};

/* The servo's reference at the current instant: the actuator's output and rate (also after a
 * restart: the coupled checkpoint does not carry it). */
static aeroserv_status set_servo_now(aeroserv_adaptive *a)
{
    double now[2] = {0, 0};
    aeroserv_actuator_get_state(a->act, &now[0], &now[1], NULL);
    return aeroserv_coupled_set_servo(a->cpl, now, now);
}

/* The flap angle at the current instant: the structure's with the servo, else the actuator's. */
static double flap_now(const aeroserv_adaptive *a)
{
    double b = 0;
    if (a->servo) aeroserv_coupled_get_flap(a->cpl, &b);
    else aeroserv_actuator_get_state(a->act, &b, NULL, NULL);
    return b;
}

aeroserv_status aeroserv_adaptive_get_loads(const aeroserv_adaptive *a, aeroserv_adaptive_loads *out)
{
    if (!a || !out || out->struct_size < offsetof(aeroserv_adaptive_loads, power_mean) + sizeof(double))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_adaptive_loads l;
    memset(&l, 0, sizeof l);
    l.struct_size = out->struct_size;
    l.steps = a->nstep;
    l.eta = aeroserv_structure_get_eta(a->p.structure);
    double s_ch = 0, s_t = 0, s_p = 0, s_p2 = 0;
    for (long i = 0; i < a->nstep; i++) {
        const aeroserv_adaptive_step_record *r = &a->steps[i];
        const double torque = r->torque, power = torque * r->actuator_rate;
        l.ch_peak = fmax(l.ch_peak, fabs(r->ch));
        l.torque_peak = fmax(l.torque_peak, fabs(torque));
        l.rate_peak = fmax(l.rate_peak, fabs(r->beta_rate));
        l.power_peak = fmax(l.power_peak, fabs(power));
        s_ch += r->ch * r->ch;
        s_t += torque * torque;
        s_p += power;
        s_p2 += power * power;
    }
    if (a->nstep > 0) {
        const double n = (double)a->nstep;
        l.ch_rms = sqrt(s_ch / n);
        l.torque_rms = sqrt(s_t / n);
        l.power_rms = sqrt(s_p2 / n);
        l.power_mean = s_p / n;
    }
    memcpy(out, &l, out->struct_size < sizeof l ? out->struct_size : sizeof l);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_adaptive_get_envelope(const aeroserv_adaptive *a, aeroserv_adaptive_envelope *out)
{
    if (!a || !out || out->struct_size < offsetof(aeroserv_adaptive_envelope, at_limit) + sizeof(long))
        return AEROSERV_ERR_INVALID_ARG;
    aeroserv_adaptive_envelope e;
    memset(&e, 0, sizeof e);
    e.struct_size = out->struct_size;
    e.t_half = -1;
    const double P = 2 * PI / a->omega_alpha;
    e.period = P;
    const long kd = a->p.disturbance_sample, ns = a->nsample, nw = a->nstep;
    const aeroserv_adaptive_step_record *w = a->steps;
    const int have_dist = kd < ns && a->p.disturbance != AEROSERV_ADAPTIVE_DISTURB_NONE;
    double td = 0;
    if (kd < ns) td = a->samples[kd].t;
    else if (nw) td = w[nw - 1].t;
    const double tend = nw ? w[nw - 1].t : 0;
    for (long i = 0; i < nw; i++) {
        const double t = w[i].t, al = fabs(w[i].alpha);
        if (t <= td && t > td - P) e.before = fmax(e.before, al);
        if (t > td && t <= td + P) e.first_after = fmax(e.first_after, al);
        if (t > tend - P) e.last = fmax(e.last, al);
        e.beta_peak = fmax(e.beta_peak, fabs(w[i].beta));
    }
    for (long k = 0; k < ns; k++) {
        e.saturated += a->samples[k].saturated;
        e.at_limit += fabs(a->samples[k].beta_actuator) >= a->p.beta_max * (1 - 1e-12);
    }
    if (have_dist && e.first_after > 0) {
        /* the last step above first_after / 2: the envelope stays below it afterwards */
        long last = -1;
        for (long i = 0; i < nw; i++)
            if (w[i].t > td && fabs(w[i].alpha) > 0.5 * e.first_after) last = i;
        if (last >= 0 && last + 1 < nw && tend - w[last].t >= P) e.t_half = (w[last].t - td) / P;
    }
    if (!have_dist) e.verdict = AEROSERV_ADAPTIVE_UNDECIDED_EARLY;
    else if (tend - td < 2 * P) e.verdict = AEROSERV_ADAPTIVE_UNDECIDED_SHORT;
    else
        e.verdict = e.t_half >= 0 && e.last <= 0.5 * e.first_after ? AEROSERV_ADAPTIVE_SUPPRESSED
                                                                   : AEROSERV_ADAPTIVE_NOT_SUPPRESSED;
    memcpy(out, &e, out->struct_size < sizeof e ? out->struct_size : sizeof e);
    return AEROSERV_OK;
}

aeroserv_status aeroserv_adaptive_get_period_envelope(const aeroserv_adaptive *a, double *env, long cap, long *n)
{
    if (!a || !n || cap < 0 || (!env && cap > 0)) return AEROSERV_ERR_INVALID_ARG;
    const double P = 2 * PI / a->omega_alpha;
    const long nw = a->nstep;
    const aeroserv_adaptive_step_record *w = a->steps;
    /* period p holds t in (pP, (p+1)P]; 1e-9 of a period absorbs the rounding of t = k dt */
    long np = nw ? (long)ceil(w[nw - 1].t / P - 1e-9) : 0;
    if (np < 0) np = 0;
    *n = np;
    const long m = np < cap ? np : cap;
    for (long p = 0; p < m; p++) env[p] = 0;
    for (long i = 0; i < nw; i++) {
        long p = (long)ceil(w[i].t / P - 1e-9) - 1;
        if (p < 0) p = 0;
        if (p < m) env[p] = fmax(env[p], fabs(w[i].alpha));
    }
    return AEROSERV_OK;
}

void aeroserv_adaptive_params_init(aeroserv_adaptive_params *p)
{
    if (!p) return;
    memset(p, 0, sizeof *p);
    p->struct_size = sizeof *p;
    p->t_e = 0.0;
    p->sensor_x = 1.0;
    p->filter_order = 10;
    p->cutoff = 0.0;
    p->n_modes = 2;
    p->lambda = 1.0;
    p->p0 = 1e4;
    p->r_u = 0.01;
    p->beta_max = 4.0 * DEG;
    p->rate_max = AEROSERV_ACTUATOR_PAPER_RATE;
    p->tau = 0.0;
    p->learning_samples = 24;
    p->random_amplitude = 0.8 * DEG;
    p->seed = 1;
    p->disturbance_sample = 72;
    p->disturbance = AEROSERV_ADAPTIVE_DISTURB_HDOT;
    p->disturbance_size = -0.02;
    p->open_loop = 0;
    p->max_samples = 1000;
    p->filter_model = AEROSERV_ADAPTIVE_FILTER_ANALOG;
    p->filter_rate = 8;
    p->sensor = AEROSERV_ADAPTIVE_SENSOR_ACCELERATION;
}

void aeroserv_adaptive_destroy(aeroserv_adaptive *a)
{
    if (!a) return;
    aeroserv_filter_destroy(a->filt);
    aeroserv_estimator_destroy(a->est);
    aeroserv_controller_destroy(a->ctl);
    aeroserv_actuator_destroy(a->act);
    free(a->theta);
    free(a->samples);
    free(a->steps);
    free(a->conv);
    free(a->part);
    free(a);
}

const char *aeroserv_adaptive_last_error(const aeroserv_adaptive *a) { return a ? a->err.text : ""; }

/* 64-bit linear congruential generator (Knuth's MMIX constants); uniform in [-1, 1]
 * from the top 53 bits. Reproducible on every platform. */
static double rng_uniform(uint64_t *s)
{
    *s = *s * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(*s >> 11) * (1.0 / 9007199254740992.0); /* [0, 1) */
    return 2.0 * u - 1.0;
}

/* A refusal of the parameter `fld` (a member of aeroserv_adaptive_params). */
#define RANGE(fld, cond, fmt, ...)                                                                         \
    do {                                                                                                   \
        if (!(cond)) {                                                                                     \
            st = aeroserv__fail_field(&err, AEROSERV_ERR_OUT_OF_RANGE, fld, "adaptive: " fmt, __VA_ARGS__); \
            goto fail;                                                                                     \
        }                                                                                                  \
    } while (0)

aeroserv_status aeroserv_adaptive_create(const aeroserv_adaptive_params *pp, aeroserv_adaptive **out)
{
    aeroserv__err err;
    aeroserv__err_init(&err, NULL, NULL);
    if (!out) return AEROSERV_ERR_INVALID_ARG;
    *out = NULL;
    if (!pp || pp->struct_size < offsetof(aeroserv_adaptive_params, log)) return AEROSERV_ERR_INVALID_ARG;
    aeroserv_adaptive_params p;
    aeroserv_adaptive_params_init(&p);
    memcpy(&p, pp, pp->struct_size < sizeof p ? pp->struct_size : sizeof p);
    p.struct_size = sizeof p;
    aeroserv__err_init(&err, p.log, p.log_user);
    aeroserv_status st = AEROSERV_OK;
    aeroserv_adaptive *a = NULL;
    char sub[AEROSERV_ERROR_TEXT_MAX];

    if (!p.coupled || !p.structure) {
        st = aeroserv__fail(&err, AEROSERV_ERR_INVALID_ARG, "adaptive: coupled and structure are both required");
        goto fail;
    }
    const int ndof = aeroserv_structure_get_ndof(p.structure);
    if (ndof != 2 && !aeroserv_structure_has_servo(p.structure)) {
        st = aeroserv__fail(&err, AEROSERV_ERR_STATE,
                            "adaptive: the structure has %d degrees of freedom and no servo: the actuator drives "
                            "the flap of a 2-DOF structure, or the servo of a 3-DOF one (flap_servo)",
                            ndof);
        goto fail;
    }
    const double wa = aeroserv_structure_get_omega_alpha(p.structure);
    RANGE("structure", isfinite(wa) && wa > 0, "omega_alpha = %g: must be > 0", wa);
    RANGE("dt", isfinite(p.dt) && p.dt > 0, "dt = %g: must be > 0", p.dt);
    RANGE("n_modes", p.n_modes >= 1, "n_modes = %d: must be >= 1", p.n_modes);
    RANGE("n_modes", 4 * p.n_modes <= AEROSERV_ADAPTIVE_MAX_THETA, "n_modes = %d: at most %d", p.n_modes,
          AEROSERV_ADAPTIVE_MAX_THETA / 4);
    RANGE("r_u", isfinite(p.r_u) && p.r_u > 0, "r_u = %g: must be > 0 and finite", p.r_u);
    RANGE("beta_max", p.beta_max > 0 && isfinite(p.beta_max), "beta_max = %g: must be > 0", p.beta_max);
    RANGE("lambda", p.lambda > 0 && p.lambda <= 1, "lambda = %g: out of range (0, 1]", p.lambda);
    RANGE("p0", isfinite(p.p0) && p.p0 > 0, "p0 = %g: must be > 0 and finite", p.p0);
    RANGE("rate_max", p.rate_max > 0, "rate_max = %g: must be > 0", p.rate_max);
    RANGE("tau", isfinite(p.tau) && p.tau >= 0, "tau = %g: must be >= 0 and finite", p.tau);
    RANGE("sensor_x", isfinite(p.sensor_x), "sensor_x = %g: must be finite", p.sensor_x);
    RANGE("filter_order", p.filter_order >= 1 && p.filter_order <= AEROSERV_FILTER_MAX_ORDER, "filter_order = %d: out of range [1, %d]",
          p.filter_order, AEROSERV_FILTER_MAX_ORDER);
    RANGE("filter_model", p.filter_model == AEROSERV_ADAPTIVE_FILTER_DIGITAL || p.filter_model == AEROSERV_ADAPTIVE_FILTER_ANALOG,
          "filter_model = %d: unknown (0 = digital at its own rate, 1 = analog)", (int)p.filter_model);
    RANGE("sensor", p.sensor == AEROSERV_ADAPTIVE_SENSOR_ACCELERATION || p.sensor == AEROSERV_ADAPTIVE_SENSOR_DISPLACEMENT,
          "sensor = %d: unknown (0 = acceleration, 1 = displacement)", (int)p.sensor);
    RANGE("filter_rate", p.filter_model != AEROSERV_ADAPTIVE_FILTER_DIGITAL || (p.filter_rate >= 1 && p.filter_rate <= 4096),
          "filter_rate = %d: out of range [1, 4096] filter samples per T_e", p.filter_rate);
    RANGE("learning_samples", p.learning_samples >= 1, "learning_samples = %d: must be >= 1", p.learning_samples);
    RANGE("random_amplitude", p.random_amplitude >= 0 && p.random_amplitude <= p.beta_max,
          "random_amplitude = %g: out of range [0, beta_max = %g]", p.random_amplitude, p.beta_max);
    RANGE("disturbance_sample", p.disturbance_sample >= 0, "disturbance_sample = %ld: must be >= 0", p.disturbance_sample);
    RANGE("disturbance", p.disturbance >= AEROSERV_ADAPTIVE_DISTURB_NONE && p.disturbance <= AEROSERV_ADAPTIVE_DISTURB_ALPHA,
          "disturbance = %d: unknown kind", (int)p.disturbance);
    RANGE("disturbance_size", isfinite(p.disturbance_size), "disturbance_size = %g: must be finite", p.disturbance_size);
    RANGE("max_samples", p.max_samples >= 1, "max_samples = %ld: must be >= 1", p.max_samples);

    /* sampling time: a whole number of flow steps */
    double te = p.t_e == 0.0 ? 0.4 * PI / wa : p.t_e;
    RANGE("t_e", isfinite(te) && te > 0, "t_e = %g: must be > 0 (0: 0.4 pi / omega_alpha)", p.t_e);
    double ratio = te / p.dt;
    RANGE("t_e", ratio < 1e9, "t_e = %g: more than 1e9 flow steps of dt = %g", te, p.dt);
    long nps = lround(ratio);
    if (nps < 1) nps = 1;
    const double te_used = (double)nps * p.dt;
    const double rel = fabs(te_used - te) / te;
    RANGE("t_e", rel <= 0.01, "t_e = %g: not within 1 %% of a multiple of dt = %g (nearest %ld)", te, p.dt, nps);
    if (rel > 1e-9)
        aeroserv__log(&err, AEROSERV_LOG_WARNING,
                      "adaptive: t_e = %.9g rounded to %ld flow steps of dt = %.9g: t_e = %.9g (%.3g %% off)", te, nps,
                      p.dt, te_used, 100.0 * rel);
    RANGE("max_samples", p.max_samples <= MAX_STEP_RECORDS / nps, "max_samples = %ld: more than %ld flow steps to record",
          p.max_samples, MAX_STEP_RECORDS);
    const double cutoff = p.cutoff == 0.0 ? 0.9 * PI / te_used : p.cutoff;
    const int digital = p.filter_model == AEROSERV_ADAPTIVE_FILTER_DIGITAL;
    /* the digital filter's own interval T_e / rate; the analog one is stepped with the flow */
    const double filter_dt = digital ? te_used / (double)p.filter_rate : p.dt;
    if (digital)
        RANGE("cutoff", isfinite(cutoff) && cutoff > 0 && cutoff < PI / filter_dt,
              "cutoff = %g: out of range (0, pi/T_f = %g), T_f = T_e / filter_rate (0: 0.9 pi / T_e)", cutoff,
              PI / filter_dt);
    else
        RANGE("cutoff", isfinite(cutoff) && cutoff > 0 && cutoff <= 1e6 / p.dt,
              "cutoff = %g: out of range (0, 1e6/dt = %g] (0: 0.9 pi / T_e)", cutoff, 1e6 / p.dt);
    if (cutoff >= PI / te_used)
        aeroserv__log(&err, AEROSERV_LOG_WARNING,
                      "adaptive: cutoff = %g is not below the Nyquist frequency pi/T_e = %g of the sampling", cutoff,
                      PI / te_used);

    a = calloc(1, sizeof *a);
    if (!a) {
        st = aeroserv__fail(&err, AEROSERV_ERR_NO_MEMORY, "adaptive: out of memory");
        goto fail;
    }
    a->err = err;
    a->p = p;
    a->p.t_e = te_used;
    a->p.cutoff = cutoff;
    a->cpl = p.coupled;
    a->omega_alpha = wa;
    a->nps = nps;
    a->rate = digital ? p.filter_rate : 0;
    a->t_e = te_used;
    a->cutoff = cutoff;
    a->n_theta = 4 * p.n_modes;
    a->n_state = 2 * p.n_modes;
    a->rng = (uint64_t)p.seed;
    a->cap_samples = p.max_samples;
    a->cap_steps = p.max_samples * nps;
    a->theta = aeroserv__calloc_array((size_t)(2 * a->n_theta + 2 * a->n_state), sizeof(double));
    a->samples = aeroserv__calloc_array((size_t)a->cap_samples, sizeof *a->samples);
    a->steps = aeroserv__calloc_array((size_t)a->cap_steps, sizeof *a->steps);
    a->conv = aeroserv__calloc_array((size_t)a->cap_steps, sizeof *a->conv);
    if (!a->theta || !a->samples || !a->steps || !a->conv) {
        st = aeroserv__fail(&err, AEROSERV_ERR_NO_MEMORY, "adaptive: out of memory (%ld samples, %ld steps)",
                            a->cap_samples, a->cap_steps);
        goto fail;
    }
    a->phi = a->theta + a->n_theta;
    a->x = a->phi + a->n_theta;
    a->K = a->x + a->n_state;

    sub[0] = '\0';
    aeroserv_filter_params fp;
    aeroserv_filter_params_init(&fp);
    fp.kind = digital ? AEROSERV_FILTER_SINE_BUTTERWORTH : AEROSERV_FILTER_ANALOG_BUTTERWORTH;
    fp.order = p.filter_order;
    fp.dt = filter_dt;
    fp.omega_c = cutoff;
    fp.error_text = sub;
    fp.error_text_size = sizeof sub;
    if ((st = aeroserv_filter_create(&fp, &a->filt)) != AEROSERV_OK) {
        st = aeroserv__fail(&err, st, "adaptive: %s", sub);
        goto fail;
    }
    aeroserv_estimator_params ep;
    aeroserv_estimator_params_init(&ep);
    ep.n_modes = p.n_modes;
    ep.lambda = p.lambda;
    ep.p0 = p.p0;
    ep.error_text = sub;
    ep.error_text_size = sizeof sub;
    if ((st = aeroserv_estimator_create(&ep, &a->est)) != AEROSERV_OK) {
        st = aeroserv__fail(&err, st, "adaptive: %s", sub);
        goto fail;
    }
    aeroserv_controller_params cp;
    aeroserv_controller_params_init(&cp);
    cp.n_modes = p.n_modes;
    cp.r_u = p.r_u;
    cp.beta_max = p.beta_max;
    cp.error_text = sub;
    cp.error_text_size = sizeof sub;
    if ((st = aeroserv_controller_create(&cp, &a->ctl)) != AEROSERV_OK) {
        st = aeroserv__fail(&err, st, "adaptive: %s", sub);
        goto fail;
    }
    aeroserv_actuator_params ap;
    aeroserv_actuator_params_init(&ap);
    ap.rate_max = p.rate_max;
    ap.tau = p.tau;
    ap.beta_max = p.beta_max;
    ap.beta0 = 0.0;
    ap.error_text = sub;
    ap.error_text_size = sizeof sub;
    if ((st = aeroserv_actuator_create(&ap, &a->act)) != AEROSERV_OK) {
        st = aeroserv__fail(&err, st, "adaptive: %s", sub);
        goto fail;
    }
    {
        size_t len[4] = {aeroserv__filter_state_len(a->filt), aeroserv__estimator_state_len(a->est),
                         aeroserv__controller_state_len(a->ctl), aeroserv__actuator_state_len(a->act)};
        size_t mx = 1;
        for (int k = 0; k < 4; k++)
            if (len[k] > mx) mx = len[k];
        a->part = aeroserv__calloc_array(mx, sizeof *a->part);
        if (!a->part) {
            st = aeroserv__fail(&err, AEROSERV_ERR_NO_MEMORY, "adaptive: out of memory");
            goto fail;
        }
    }
    a->servo = aeroserv_structure_has_servo(p.structure);
    if (a->servo && (st = set_servo_now(a)) != AEROSERV_OK) {
        st = aeroserv__fail(&err, st, "adaptive: %s", aeroserv_coupled_last_error(a->cpl));
        goto fail;
    }
    a->failed = AEROSERV_OK;
    *out = a;
    return AEROSERV_OK;
fail:
    aeroserv_adaptive_destroy(a);
    {
        int has_buf = pp->struct_size >= offsetof(aeroserv_adaptive_params, error_text_size) + sizeof(size_t);
        aeroserv__export_error(&err, has_buf ? pp->error_text : NULL, has_buf ? pp->error_text_size : 0);
        if (AEROSERV__PARAMS_HAVE(pp, aeroserv_adaptive_params, error_field)) aeroserv__export_field(&err, pp->error_field);
    }
    return st;
}

#undef RANGE

/* Record a failure and make it sticky. */
static aeroserv_status fail_step(aeroserv_adaptive *a, aeroserv_status st, const char *what, const char *msg)
{
    aeroserv__fail(&a->err, st, "adaptive: step %ld: %s%s", a->nstep + 1, what, msg);
    a->failed = st;
    return st;
}

/* The sensor at the current instant through the antialiasing filter, fed the flow step
 * just done (aeroserv_filter_feed(): the digital filter at its own instants, the sensor
 * linear across the step; the analog one stepped exactly). */
static aeroserv_status measure(aeroserv_adaptive *a)
{
    double acc = 0, y = 0, yf = 0;
    const int disp = a->p.sensor == AEROSERV_ADAPTIVE_SENSOR_DISPLACEMENT;
    aeroserv_status st = disp ? aeroserv_coupled_get_displacement(a->cpl, a->p.sensor_x, &acc)
                              : aeroserv_coupled_get_acceleration(a->cpl, a->p.sensor_x, &acc);
    if (st != AEROSERV_OK) return fail_step(a, st, "sensor: ", aeroserv_coupled_last_error(a->cpl));
    if (aeroserv_sensor_scale_acceleration(acc, &y) != AEROSERV_OK) /* the same factor 100 for both */
        return fail_step(a, AEROSERV_ERR_NONPHYSICAL, "sensor: ", disp ? "displacement not finite"
                                                                        : "acceleration not finite");
    st = aeroserv_filter_feed(a->filt, y, a->p.dt, &yf);
    if (st != AEROSERV_OK) return fail_step(a, st, "filter: ", aeroserv_filter_last_error(a->filt));
    a->y_raw = y;
    a->y_filt = yf;
    return AEROSERV_OK;
}

static double norm2(const double *v, int n)
{
    double s = 0;
    for (int i = 0; i < n; i++) s += v[i] * v[i];
    return sqrt(s);
}

static aeroserv_status apply_disturbance(aeroserv_adaptive *a)
{
    double q[3] = {0, 0, 0}, qd[3] = {0, 0, 0}, d[3] = {0, 0, 0};
    const double size = a->p.disturbance_size, wa = a->omega_alpha;
    aeroserv_status st = AEROSERV_OK;
    switch (a->p.disturbance) {
    case AEROSERV_ADAPTIVE_DISTURB_HDOT:
        d[0] = size * wa / 0.5; /* h' = size c omega_a, so (h/b)' = 2 size omega_a */
        st = aeroserv_coupled_add_velocity(a->cpl, d);
        break;
    case AEROSERV_ADAPTIVE_DISTURB_ALPHADOT:
        d[1] = size * wa;
        st = aeroserv_coupled_add_velocity(a->cpl, d);
        break;
    case AEROSERV_ADAPTIVE_DISTURB_H:
    case AEROSERV_ADAPTIVE_DISTURB_ALPHA:
        st = aeroserv_coupled_get_state(a->cpl, q, qd);
        if (st != AEROSERV_OK) break;
        q[a->p.disturbance == AEROSERV_ADAPTIVE_DISTURB_H ? 0 : 1] += size;
        st = aeroserv_coupled_set_state(a->cpl, q, qd);
        break;
    default:
        break;
    }
    if (st != AEROSERV_OK) return fail_step(a, st, "disturbance: ", aeroserv_coupled_last_error(a->cpl));
    return AEROSERV_OK;
}

/* The work of sampling instant k = a->nsample. */
static aeroserv_status sample(aeroserv_adaptive *a)
{
    const long k = a->nsample;
    if (k >= a->cap_samples)
        return fail_step(a, AEROSERV_ERR_STATE, "sampling: ", "the record capacity of samples is used up");
    aeroserv_adaptive_sample *r = &a->samples[k];
    memset(r, 0, sizeof *r);
    r->k = k;
    r->step = a->nstep;
    r->y = a->y_raw;
    r->y_filtered = a->y_filt;
    r->n_theta = a->n_theta;
    {
        aeroserv_flow_loads L;
        memset(&L, 0, sizeof L);
        aeroserv_coupled_get_loads(a->cpl, &L);
        r->ch = L.ch;
    }
    double e = 0;
    aeroserv_status st = aeroserv_estimator_step(a->est, a->u_prev, a->y_filt, &e);
    if (st != AEROSERV_OK) return fail_step(a, st, "estimator: ", aeroserv_estimator_last_error(a->est));
    r->prediction_error = e;
    aeroserv_estimator_get_theta(a->est, a->theta, (size_t)a->n_theta);
    memcpy(r->theta, a->theta, (size_t)a->n_theta * sizeof(double));

    double u = 0;
    int phase, sat = 0;
    if (a->p.open_loop) {
        phase = AEROSERV_ADAPTIVE_OPEN_LOOP;
    } else if (k < a->p.learning_samples) {
        phase = AEROSERV_ADAPTIVE_LEARNING;
        u = a->p.random_amplitude * rng_uniform(&a->rng);
    } else if (a->p.control_law) {
        phase = AEROSERV_ADAPTIVE_LAW;
        aeroserv_control_input in;
        memset(&in, 0, sizeof in);
        in.struct_size = sizeof in;
        in.k = k;
        aeroserv_coupled_report rep;
        aeroserv_coupled_get_report(a->cpl, &rep);
        in.t = rep.time - a->t0;
        in.t_e = a->t_e;
        in.y = a->y_raw;
        in.y_filtered = a->y_filt;
        in.u_prev = a->u_prev;
        in.beta_max = a->p.beta_max;
        aeroserv_coupled_get_state(a->cpl, in.q, in.qdot);
        if (!a->servo) aeroserv_actuator_get_state(a->act, &in.q[2], &in.qdot[2], NULL);
        in.theta = a->theta;
        in.n_theta = a->n_theta;
        double v = 0;
        st = a->p.control_law(a->p.control_law_user, &in, &v);
        if (st != AEROSERV_OK) {
            char why[96];
            snprintf(why, sizeof why, "sample %ld: returned %s", k, aeroserv_strerror(st));
            return fail_step(a, st, "control law: ", why);
        }
        if (!isfinite(v)) {
            char why[96];
            snprintf(why, sizeof why, "sample %ld: command %g not finite", k, v);
            return fail_step(a, AEROSERV_ERR_NONPHYSICAL, "control law: ", why);
        }
        sat = fabs(v) > a->p.beta_max;
        u = sat ? copysign(a->p.beta_max, v) : v;
    } else {
        if (!aeroserv_controller_is_engaged(a->ctl)) {
            st = aeroserv_controller_engage(a->ctl, a->theta);
            if (st != AEROSERV_OK) {
                if (st != AEROSERV_ERR_NOT_CONVERGED && st != AEROSERV_ERR_LAPACK)
                    return fail_step(a, st, "controller: ", aeroserv_controller_last_error(a->ctl));
                aeroserv__log(&a->err, AEROSERV_LOG_WARNING,
                              "adaptive: sample %ld: engagement failed (%s): random excitation goes on", k,
                              aeroserv_controller_last_error(a->ctl));
            } else {
                aeroserv__log(&a->err, AEROSERV_LOG_INFO,
                              "adaptive: sample %ld: controller engaged (DARE relative residual %.3g)", k,
                              aeroserv_controller_get_dare_residual(a->ctl));
            }
            phase = st == AEROSERV_OK ? AEROSERV_ADAPTIVE_ENGAGED : AEROSERV_ADAPTIVE_LEARNING;
            if (phase == AEROSERV_ADAPTIVE_LEARNING) u = a->p.random_amplitude * rng_uniform(&a->rng);
        } else {
            st = aeroserv_controller_update(a->ctl, a->theta);
            if (st == AEROSERV_ERR_NONPHYSICAL) {
                aeroserv__log(&a->err, AEROSERV_LOG_WARNING,
                              "adaptive: sample %ld: Riccati step failed (%s): command 0, engaging afresh next", k,
                              aeroserv_controller_last_error(a->ctl));
                aeroserv_controller_reset(a->ctl);
                phase = AEROSERV_ADAPTIVE_HOLD;
            } else if (st != AEROSERV_OK) {
                return fail_step(a, st, "controller: ", aeroserv_controller_last_error(a->ctl));
            } else {
                phase = AEROSERV_ADAPTIVE_ENGAGED;
            }
        }
        if (phase == AEROSERV_ADAPTIVE_ENGAGED) {
            aeroserv_estimator_get_regressor(a->est, a->phi, (size_t)a->n_theta);
            st = aeroserv_controller_get_state(a->ctl, a->y_filt, a->phi, a->x);
            if (st == AEROSERV_OK) st = aeroserv_controller_command(a->ctl, a->x, &u, &sat);
            if (st != AEROSERV_OK) return fail_step(a, st, "controller: ", aeroserv_controller_last_error(a->ctl));
            aeroserv_controller_get_gain(a->ctl, a->K, (size_t)a->n_state);
            r->gain_norm = norm2(a->K, a->n_state);
        }
    }
    r->command = u;
    r->saturated = sat;
    r->phase = phase;
    a->command = u;
    a->u_prev = u;

    double q[3] = {0, 0, 0};
    aeroserv_coupled_get_state(a->cpl, q, NULL);
    aeroserv_actuator_get_state(a->act, &r->beta_actuator, NULL, NULL);
    r->beta = flap_now(a);
    r->h = q[0];
    r->alpha = q[1];
    aeroserv_coupled_report rep;
    aeroserv_coupled_get_report(a->cpl, &rep);
    r->t = rep.time - a->t0;

    if (k == a->p.disturbance_sample && a->p.disturbance != AEROSERV_ADAPTIVE_DISTURB_NONE) {
        st = apply_disturbance(a);
        if (st != AEROSERV_OK) return st;
        r->disturbed = 1;
        aeroserv__log(&a->err, AEROSERV_LOG_INFO, "adaptive: sample %ld: disturbance applied", k);
    }
    a->nsample++;
    return AEROSERV_OK;
}

aeroserv_status aeroserv_adaptive_step(aeroserv_adaptive *a)
{
    if (!a) return AEROSERV_ERR_INVALID_ARG;
    if (a->failed != AEROSERV_OK) return a->failed;
    aeroserv_status st;
    aeroserv_coupled_report rep;
    if (a->nstep >= a->cap_steps)
        return aeroserv__fail(&a->err, AEROSERV_ERR_STATE, "adaptive: record capacity of %ld samples (%ld steps) used up",
                              a->cap_samples, a->cap_steps);
    if (!a->started) {
        aeroserv_coupled_get_report(a->cpl, &rep);
        a->t0 = rep.time;
        if ((st = measure(a)) != AEROSERV_OK) return st;
        a->started = 1;
    }
    if (a->nstep % a->nps == 0 && (st = sample(a)) != AEROSERV_OK) return st;

    aeroserv_coupled_get_report(a->cpl, &rep);
    const double t_before = rep.time;
    double beta_a = 0, act_before[2] = {0, 0}, act_after[2] = {0, 0};
    const double beta_before = flap_now(a);
    aeroserv_actuator_get_state(a->act, &act_before[0], &act_before[1], NULL);
    st = aeroserv_actuator_step(a->act, a->command, a->p.dt, &beta_a, NULL);
    if (st != AEROSERV_OK) return fail_step(a, st, "actuator: ", aeroserv_actuator_last_error(a->act));
    aeroserv_actuator_get_state(a->act, &act_after[0], &act_after[1], NULL);
    /* kinematic: the flap is the actuator's output; servo: the output is the servo's reference */
    st = a->servo ? aeroserv_coupled_set_servo(a->cpl, act_before, act_after) : aeroserv_coupled_set_flap(a->cpl, beta_a);
    if (st != AEROSERV_OK || (st = aeroserv_coupled_step(a->cpl)) != AEROSERV_OK)
        return fail_step(a, st, "", aeroserv_coupled_last_error(a->cpl));
    aeroserv_coupled_get_report(a->cpl, &rep);
    const double dt_done = rep.time - t_before;
    if (a->nstep == 0 && !(fabs(dt_done - a->p.dt) <= 1e-9 * a->p.dt + 1e-12)) {
        aeroserv__fail(&a->err, AEROSERV_ERR_STATE,
                       "adaptive: the coupled system stepped %.12g, not dt = %.12g: give the loop the coupled "
                       "system's time step",
                       dt_done, a->p.dt);
        a->failed = AEROSERV_ERR_STATE;
        return AEROSERV_ERR_STATE;
    }
    if ((st = measure(a)) != AEROSERV_OK) return st;
    aeroserv_adaptive_step_record *s = &a->steps[a->nstep];
    a->conv[a->nstep].struct_size = sizeof a->conv[a->nstep];
    aeroserv_coupled_get_step_convergence(a->cpl, &a->conv[a->nstep]);
    double q[3] = {0, 0, 0};
    aeroserv_coupled_get_state(a->cpl, q, NULL);
    a->nstep++;
    s->step = a->nstep;
    s->t = rep.time - a->t0;
    s->h = q[0];
    s->alpha = q[1];
    s->beta = flap_now(a);
    s->command = a->command;
    s->y = a->y_raw;
    s->y_filtered = a->y_filt;
    s->beta_rate = (s->beta - beta_before) / a->p.dt;
    s->beta_actuator = beta_a;
    s->actuator_rate = (beta_a - act_before[0]) / a->p.dt;
    aeroserv_flow_loads L;
    memset(&L, 0, sizeof L);
    aeroserv_coupled_get_loads(a->cpl, &L);
    s->ch = L.ch;
    if (a->servo) {
        double xs[6] = {0, 0, 0, 0, 0, 0};
        aeroserv_coupled_get_state(a->cpl, xs, xs + 3);
        aeroserv_structure_get_servo_torque(a->p.structure, xs, act_after, &s->torque);
    } else {
        s->torque = -aeroserv_structure_get_eta(a->p.structure) * L.ch;
    }
    return AEROSERV_OK;
}

double aeroserv_adaptive_get_sampling_time(const aeroserv_adaptive *a) { return a ? a->t_e : 0.0; }

long aeroserv_adaptive_get_steps_per_sample(const aeroserv_adaptive *a) { return a ? a->nps : 0; }

double aeroserv_adaptive_get_cutoff(const aeroserv_adaptive *a) { return a ? a->cutoff : 0.0; }

unsigned long aeroserv_adaptive_get_seed(const aeroserv_adaptive *a) { return a ? a->p.seed : 0; }

double aeroserv_adaptive_get_filter_interval(const aeroserv_adaptive *a)
{
    if (!a) return 0.0;
    return a->rate > 0 ? a->t_e / (double)a->rate : a->p.dt;
}

long aeroserv_adaptive_get_sample_count(const aeroserv_adaptive *a) { return a ? a->nsample : 0; }

long aeroserv_adaptive_get_step_count(const aeroserv_adaptive *a) { return a ? a->nstep : 0; }

aeroserv_status aeroserv_adaptive_get_sample(const aeroserv_adaptive *a, long k, aeroserv_adaptive_sample *rec)
{
    if (!a || !rec) return AEROSERV_ERR_INVALID_ARG;
    if (k < 0 || k >= a->nsample) return AEROSERV_ERR_OUT_OF_RANGE;
    *rec = a->samples[k];
    return AEROSERV_OK;
}

aeroserv_status aeroserv_adaptive_get_step_record(const aeroserv_adaptive *a, long i,
                                                  aeroserv_adaptive_step_record *rec)
{
    if (!a || !rec) return AEROSERV_ERR_INVALID_ARG;
    if (i < 0 || i >= a->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    *rec = a->steps[i];
    return AEROSERV_OK;
}

aeroserv_status aeroserv_adaptive_get_step_convergence(const aeroserv_adaptive *a, long i, aeroserv_step_convergence *sc)
{
    if (!a || !sc) return AEROSERV_ERR_INVALID_ARG;
    if (i < 0 || i >= a->nstep) return AEROSERV_ERR_OUT_OF_RANGE;
    return aeroserv__stepconv_copy(&a->conv[i], sc);
}

/* ---- checkpoint: the loop's state as the user blob of a coupled checkpoint ------------
 * Layout (docs/checkpoint.md, "Adaptive-loop state"), all little-endian, doubles as their
 * IEEE-754 bit patterns: a 64-byte header, the configuration, the loop's scalars and
 * vectors, the state of filter, estimator, controller and actuator, the records, then
 * the application's own blob. */

#define ADP_MAGIC "AEROSERV-ADAPT" /* followed by two NUL bytes */
#define ADP_MAGIC_SIZE 16
#define ADP_HEADER 64
#define ADP_SCALARS 9  /* started, failed, rng, t0, y_raw, y_filt, command, u_prev, reserved */
#define ADP_SAMPLE_FIXED 17
#define ADP_STEP_VALUES 13
#define ADP_PARTS 4

/* Header offsets. */
enum {
    AH_VERSION = 16,
    AH_NCFG = 20,
    AH_STATE_BYTES = 24,
    AH_USER_BYTES = 32,
    AH_SAMPLES = 40,
    AH_STEPS = 48,
    AH_NTHETA = 56,
    AH_NSTATE = 60
};

/* The configuration a checkpoint must have been written with (max_samples, the record
 * capacity, may differ). */
enum { ADP_NCFG = 26 };
static const char CFG_NAME[ADP_NCFG][20] = {
    "omega_alpha", "dt", "t_e", "steps_per_sample", "cutoff", "sensor_x", "filter_order",
    "n_modes", "lambda", "p0", "r_u", "beta_max", "rate_max", "tau",
    "learning_samples", "random_amplitude", "seed", "disturbance_sample", "disturbance", "disturbance_size",
    "open_loop", "filter_model", "filter_rate", "sensor", "servo", "control_law"};
/* 1: an integer, 2: unsigned, 0: a double */
static const unsigned char CFG_KIND[ADP_NCFG] = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 0, 0, 0, 0, 1, 0, 2, 1, 1, 0, 1, 1, 1, 1, 1, 1};
static const char PART_NAME[ADP_PARTS][12] = {"filter", "estimator", "controller", "actuator"};


static uint64_t of_int(long long v) { return (uint64_t)v; }

/* Signed value of a stored 64-bit pattern, without implementation-defined conversion. */
static long long int_of(uint64_t u)
{
    return u <= (uint64_t)INT64_MAX ? (long long)u : -(long long)(~u) - 1;
}

static void config_values(const aeroserv_adaptive *a, uint64_t v[ADP_NCFG])
{
    const aeroserv_adaptive_params *p = &a->p;
    v[0] = bits_of(a->omega_alpha);
    v[1] = bits_of(p->dt);
    v[2] = bits_of(a->t_e);
    v[3] = of_int(a->nps);
    v[4] = bits_of(a->cutoff);
    v[5] = bits_of(p->sensor_x);
    v[6] = of_int(p->filter_order);
    v[7] = of_int(p->n_modes);
    v[8] = bits_of(p->lambda);
    v[9] = bits_of(p->p0);
    v[10] = bits_of(p->r_u);
    v[11] = bits_of(p->beta_max);
    v[12] = bits_of(p->rate_max);
    v[13] = bits_of(p->tau);
    v[14] = of_int(p->learning_samples);
    v[15] = bits_of(p->random_amplitude);
    v[16] = (uint64_t)p->seed;
    v[17] = of_int(p->disturbance_sample);
    v[18] = of_int((long long)p->disturbance);
    v[19] = bits_of(p->disturbance_size);
    v[20] = of_int(p->open_loop);
    v[21] = of_int((long long)p->filter_model);
    v[22] = of_int(a->rate);
    v[23] = of_int((long long)p->sensor);
    v[24] = of_int(a->servo);
    v[25] = of_int(p->control_law != NULL); /* a law of the caller's, or the LQ controller */
}

static void part_lengths(const aeroserv_adaptive *a, size_t len[ADP_PARTS])
{
    len[0] = aeroserv__filter_state_len(a->filt);
    len[1] = aeroserv__estimator_state_len(a->est);
    len[2] = aeroserv__controller_state_len(a->ctl);
    len[3] = aeroserv__actuator_state_len(a->act);
}

/* Bytes of the loop's state (without the application blob) for ns samples and nw steps
 * recorded; both at most the capacities, so the sum cannot overflow. */
static size_t state_bytes(const aeroserv_adaptive *a, size_t ns, size_t nw)
{
    size_t len[ADP_PARTS];
    part_lengths(a, len);
    size_t n = ADP_HEADER + 8 * (size_t)ADP_NCFG + 8 * (size_t)ADP_SCALARS;
    n += 8 + 8 * (size_t)(2 * a->n_theta + 2 * a->n_state);
    for (int k = 0; k < ADP_PARTS; k++) n += 8 + 8 * len[k];
    n += ns * 8 * (size_t)(ADP_SAMPLE_FIXED + a->n_theta);
    n += nw * 8 * (size_t)ADP_STEP_VALUES;
    return n;
}

typedef struct wcur {
    unsigned char *p;
} wcur;

static void w64(wcur *w, uint64_t v)
{
    put_u64(w->p, v);
    w->p += 8;
}

static void wf(wcur *w, double d) { w64(w, bits_of(d)); }

static void wi(wcur *w, long long v) { w64(w, of_int(v)); }

static void wvec(wcur *w, const double *v, size_t n)
{
    w64(w, (uint64_t)n);
    for (size_t i = 0; i < n; i++) wf(w, v[i]);
}

typedef struct rcur {
    const unsigned char *p;
} rcur;

static uint64_t r64(rcur *r)
{
    uint64_t v = get_u64(r->p);
    r->p += 8;
    return v;
}

static double rf(rcur *r) { return double_of(r64(r)); }

static long long ri(rcur *r) { return int_of(r64(r)); }

/* Serialise the state into buf (state_bytes(a, nsample, nstep) + user_size bytes). */
static void serialise(aeroserv_adaptive *a, unsigned char *buf, const void *user_blob, size_t user_size)
{
    const size_t sb = state_bytes(a, (size_t)a->nsample, (size_t)a->nstep);
    memset(buf, 0, ADP_HEADER);
    memcpy(buf, ADP_MAGIC, sizeof ADP_MAGIC - 1);
    put_u32(buf + AH_VERSION, AEROSERV_ADAPTIVE_CHECKPOINT_VERSION);
    put_u32(buf + AH_NCFG, ADP_NCFG);
    put_u64(buf + AH_STATE_BYTES, (uint64_t)sb);
    put_u64(buf + AH_USER_BYTES, (uint64_t)user_size);
    put_u64(buf + AH_SAMPLES, (uint64_t)a->nsample);
    put_u64(buf + AH_STEPS, (uint64_t)a->nstep);
    put_u32(buf + AH_NTHETA, (uint32_t)a->n_theta);
    put_u32(buf + AH_NSTATE, (uint32_t)a->n_state);
    wcur w = {buf + ADP_HEADER};
    uint64_t cfg[ADP_NCFG];
    config_values(a, cfg);
    for (int k = 0; k < ADP_NCFG; k++) w64(&w, cfg[k]);
    wi(&w, a->started);
    wi(&w, (long long)a->failed);
    w64(&w, a->rng);
    wf(&w, a->t0);
    wf(&w, a->y_raw);
    wf(&w, a->y_filt);
    wf(&w, a->command);
    wf(&w, a->u_prev);
    w64(&w, 0);
    wvec(&w, a->theta, (size_t)(2 * a->n_theta + 2 * a->n_state));
    size_t len[ADP_PARTS];
    part_lengths(a, len);
    aeroserv__filter_state_save(a->filt, a->part);
    wvec(&w, a->part, len[0]);
    aeroserv__estimator_state_save(a->est, a->part);
    wvec(&w, a->part, len[1]);
    aeroserv__controller_state_save(a->ctl, a->part);
    wvec(&w, a->part, len[2]);
    aeroserv__actuator_state_save(a->act, a->part);
    wvec(&w, a->part, len[3]);
    for (long k = 0; k < a->nsample; k++) {
        const aeroserv_adaptive_sample *r = &a->samples[k];
        wi(&w, r->k);
        wi(&w, r->step);
        wf(&w, r->t);
        wf(&w, r->y);
        wf(&w, r->y_filtered);
        wf(&w, r->command);
        wf(&w, r->beta);
        wf(&w, r->h);
        wf(&w, r->alpha);
        wf(&w, r->prediction_error);
        wf(&w, r->gain_norm);
        wi(&w, r->saturated);
        wi(&w, r->phase);
        wi(&w, r->disturbed);
        wi(&w, r->n_theta);
        wf(&w, r->ch);
        wf(&w, r->beta_actuator);
        for (int j = 0; j < a->n_theta; j++) wf(&w, r->theta[j]);
    }
    for (long i = 0; i < a->nstep; i++) {
        const aeroserv_adaptive_step_record *s = &a->steps[i];
        wi(&w, s->step);
        wf(&w, s->t);
        wf(&w, s->h);
        wf(&w, s->alpha);
        wf(&w, s->beta);
        wf(&w, s->command);
        wf(&w, s->y);
        wf(&w, s->y_filtered);
        wf(&w, s->ch);
        wf(&w, s->beta_rate);
        wf(&w, s->beta_actuator);
        wf(&w, s->actuator_rate);
        wf(&w, s->torque);
    }
    if (user_size) memcpy(w.p, user_blob, user_size);
}

aeroserv_status aeroserv_adaptive_checkpoint_write(aeroserv_adaptive *a, const char *path, const void *user_blob,
                                                   size_t user_size)
{
    if (!a) return AEROSERV_ERR_INVALID_ARG;
    if (!path) return aeroserv__fail(&a->err, AEROSERV_ERR_INVALID_ARG, "adaptive: checkpoint: path is NULL");
    if (!user_blob && user_size > 0)
        return aeroserv__fail(&a->err, AEROSERV_ERR_INVALID_ARG, "adaptive: %s: user blob NULL with %zu bytes", path,
                              user_size);
    const size_t sb = state_bytes(a, (size_t)a->nsample, (size_t)a->nstep);
    if (user_size > SIZE_MAX - sb)
        return aeroserv__fail(&a->err, AEROSERV_ERR_NO_MEMORY, "adaptive: %s: checkpoint too large", path);
    unsigned char *buf = malloc(sb + user_size);
    if (!buf)
        return aeroserv__fail(&a->err, AEROSERV_ERR_NO_MEMORY, "adaptive: %s: out of memory (%zu bytes)", path,
                              sb + user_size);
    serialise(a, buf, user_blob, user_size);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_status st = aeroserv_checkpoint_write(a->cpl, path, buf, sb + user_size, err, sizeof err);
    free(buf);
    if (st != AEROSERV_OK) return aeroserv__fail(&a->err, st, "adaptive: %s", err[0] ? err : aeroserv_strerror(st));
    return AEROSERV_OK;
}

/* What aeroserv_adaptive_checkpoint_read() hands to the checkpoint reader. */
typedef struct read_ctx {
    aeroserv_adaptive *a;
    const char *path;
    void *user_blob;
    size_t user_capacity;
    size_t *user_size;
} read_ctx;

static void cfg_text(char *out, size_t n, int kind, uint64_t v)
{
    if (kind == 0)
        snprintf(out, n, "%.17g", double_of(v));
    else if (kind == 2)
        snprintf(out, n, "%llu", (unsigned long long)v);
    else
        snprintf(out, n, "%lld", int_of(v));
}

#define BAD(st_, ...)                                   \
    do {                                                \
        return aeroserv__fail(e, (st_), __VA_ARGS__);   \
    } while (0)

/* Validate the blob against this loop before anything is changed. */
static aeroserv_status check_blob(void *user, const unsigned char *b, size_t n, aeroserv__err *e)
{
    read_ctx *x = user;
    const aeroserv_adaptive *a = x->a;
    const char *path = x->path;
    if (n < ADP_MAGIC_SIZE || memcmp(b, ADP_MAGIC "\0\0", ADP_MAGIC_SIZE) != 0)
        BAD(AEROSERV_ERR_PARSE, "%s: no adaptive-loop state in this checkpoint (user blob of %zu bytes without the "
                                "'" ADP_MAGIC "' tag)",
            path, n);
    if (n < ADP_HEADER + 8 * (size_t)ADP_NCFG)
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state truncated (%zu bytes)", path, n);
    const unsigned version = (unsigned)get_u32(b + AH_VERSION);
    if (version > AEROSERV_ADAPTIVE_CHECKPOINT_VERSION)
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state version %u is newer than this library's (%d)", path, version,
            AEROSERV_ADAPTIVE_CHECKPOINT_VERSION);
    if (version < 1) BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state version %u is invalid", path, version);
    /* earlier versions, each with what it lacks */
    static const char *const OLD[AEROSERV_ADAPTIVE_CHECKPOINT_VERSION] = {
        NULL,
        "written by a loop whose filter ran at the flow step (before libaeroserv 0.2)",
        "its records carry no hinge moment and flap rate (before libaeroserv 0.3)",
        "its records carry no actuator output and torque (before the servo actuator of libaeroserv 0.3)"};
    if (version < AEROSERV_ADAPTIVE_CHECKPOINT_VERSION && OLD[version])
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state version %u: %s; it cannot be continued: start the run afresh",
            path, version, OLD[version]);
    if (get_u32(b + AH_NCFG) != ADP_NCFG)
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state holds %u configuration values, %d expected", path,
            (unsigned)get_u32(b + AH_NCFG), ADP_NCFG);
    /* the configuration, named at its first difference */
    uint64_t mine[ADP_NCFG];
    config_values(a, mine);
    for (int k = 0; k < ADP_NCFG; k++) {
        uint64_t v = get_u64(b + ADP_HEADER + 8 * (size_t)k);
        if (v != mine[k]) {
            char tf[40], tm[40];
            cfg_text(tf, sizeof tf, CFG_KIND[k], v);
            cfg_text(tm, sizeof tm, CFG_KIND[k], mine[k]);
            BAD(AEROSERV_ERR_PARSE, "%s: written by a loop of another configuration: %s = %s there, %s in this loop",
                path, CFG_NAME[k], tf, tm);
        }
    }
    if (get_u32(b + AH_NTHETA) != (uint32_t)a->n_theta || get_u32(b + AH_NSTATE) != (uint32_t)a->n_state)
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state of %u coefficients and %u states, this loop %d and %d", path,
            (unsigned)get_u32(b + AH_NTHETA), (unsigned)get_u32(b + AH_NSTATE), a->n_theta, a->n_state);
    const uint64_t ns = get_u64(b + AH_SAMPLES), nw = get_u64(b + AH_STEPS);
    if (ns > (uint64_t)a->cap_samples || nw > (uint64_t)a->cap_steps)
        BAD(AEROSERV_ERR_SIZE_MISMATCH,
            "%s: the checkpoint holds %llu samples (%llu flow steps), this loop records at most %ld (%ld): "
            "max_samples too small",
            path, (unsigned long long)ns, (unsigned long long)nw, a->cap_samples, a->cap_steps);
    if (ns > nw / (uint64_t)a->nps + 1 || (nw > 0 && ns < (nw - 1) / (uint64_t)a->nps + 1))
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state with %llu samples after %llu flow steps of %ld per sample",
            path, (unsigned long long)ns, (unsigned long long)nw, a->nps);
    const size_t sb = state_bytes(a, (size_t)ns, (size_t)nw);
    const uint64_t sb_file = get_u64(b + AH_STATE_BYTES), ub = get_u64(b + AH_USER_BYTES);
    if (sb_file != (uint64_t)sb || ub > (uint64_t)n || sb_file + ub != (uint64_t)n)
        BAD(AEROSERV_ERR_PARSE,
            "%s: adaptive-loop state of %llu bytes and an application blob of %llu in %zu bytes, %zu + %llu expected",
            path, (unsigned long long)sb_file, (unsigned long long)ub, n, sb, (unsigned long long)ub);
    rcur r = {b + ADP_HEADER + 8 * (size_t)ADP_NCFG};
    const long long started = ri(&r), failed = ri(&r);
    if ((started != 0 && started != 1) || failed > 0 || failed < (long long)AEROSERV_ERR_UNSUPPORTED ||
        (started == 0 && (ns > 0 || nw > 0)))
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state: started %lld, status %lld: out of range", path, started,
            failed);
    /* one sample more than the steps imply only after a failed step (further steps refused) */
    if (failed == 0 && nw % (uint64_t)a->nps == 0 && ns == nw / (uint64_t)a->nps + 1)
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state with %llu samples after %llu flow steps of %ld per sample",
            path, (unsigned long long)ns, (unsigned long long)nw, a->nps);
    r.p += 8 * (ADP_SCALARS - 2);
    size_t len[ADP_PARTS];
    part_lengths(a, len);
    const uint64_t nvec = r64(&r);
    if (nvec != (uint64_t)(2 * a->n_theta + 2 * a->n_state))
        BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state: %llu loop values, %d expected", path,
            (unsigned long long)nvec, 2 * a->n_theta + 2 * a->n_state);
    r.p += 8 * nvec;
    for (int k = 0; k < ADP_PARTS; k++) {
        const uint64_t m = r64(&r);
        if (m != (uint64_t)len[k])
            BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state: the %s has %llu values, this loop's %zu", path,
                PART_NAME[k], (unsigned long long)m, len[k]);
        r.p += 8 * m;
    }
    for (uint64_t k = 0; k < ns; k++) {
        rcur q = {r.p};
        const long long kk = ri(&q);
        q.p += 8 * 11; /* step, 9 doubles, saturated */
        const long long phase = ri(&q);
        q.p += 8;
        const long long nt = ri(&q);
        if (kk != (long long)k || phase < AEROSERV_ADAPTIVE_LEARNING || phase > AEROSERV_ADAPTIVE_LAW ||
            nt != a->n_theta)
            BAD(AEROSERV_ERR_PARSE, "%s: adaptive-loop state: sample record %llu malformed", path,
                (unsigned long long)k);
        r.p += 8 * (size_t)(ADP_SAMPLE_FIXED + a->n_theta);
    }
    if (x->user_size) *x->user_size = (size_t)ub;
    if (ub > (uint64_t)x->user_capacity)
        BAD(AEROSERV_ERR_SIZE_MISMATCH, "%s: the application blob has %llu bytes, the buffer %zu", path,
            (unsigned long long)ub, x->user_capacity);
    return AEROSERV_OK;
}

#undef BAD

/* Copy the validated state into the loop; cannot fail. */
static void apply_blob(void *user, const unsigned char *b, size_t n)
{
    (void)n;
    read_ctx *x = user;
    aeroserv_adaptive *a = x->a;
    const long ns = (long)get_u64(b + AH_SAMPLES), nw = (long)get_u64(b + AH_STEPS);
    const uint64_t ub = get_u64(b + AH_USER_BYTES);
    rcur r = {b + ADP_HEADER + 8 * (size_t)ADP_NCFG};
    a->nsample = ns;
    a->nstep = nw;
    a->started = (int)ri(&r);
    a->failed = (aeroserv_status)ri(&r);
    a->rng = r64(&r);
    a->t0 = rf(&r);
    a->y_raw = rf(&r);
    a->y_filt = rf(&r);
    a->command = rf(&r);
    a->u_prev = rf(&r);
    (void)r64(&r); /* reserved */
    const size_t nvec = (size_t)r64(&r);
    for (size_t i = 0; i < nvec; i++) a->theta[i] = rf(&r);
    for (int k = 0; k < ADP_PARTS; k++) {
        const size_t m = (size_t)r64(&r);
        for (size_t i = 0; i < m; i++) a->part[i] = rf(&r);
        switch (k) {
        case 0: aeroserv__filter_state_load(a->filt, a->part); break;
        case 1: aeroserv__estimator_state_load(a->est, a->part); break;
        case 2: aeroserv__controller_state_load(a->ctl, a->part); break;
        default: aeroserv__actuator_state_load(a->act, a->part); break;
        }
    }
    for (long k = 0; k < ns; k++) {
        aeroserv_adaptive_sample *s = &a->samples[k];
        memset(s, 0, sizeof *s);
        s->k = (long)ri(&r);
        s->step = (long)ri(&r);
        s->t = rf(&r);
        s->y = rf(&r);
        s->y_filtered = rf(&r);
        s->command = rf(&r);
        s->beta = rf(&r);
        s->h = rf(&r);
        s->alpha = rf(&r);
        s->prediction_error = rf(&r);
        s->gain_norm = rf(&r);
        s->saturated = (int)ri(&r);
        s->phase = (int)ri(&r);
        s->disturbed = (int)ri(&r);
        s->n_theta = (int)ri(&r);
        s->ch = rf(&r);
        s->beta_actuator = rf(&r);
        for (int j = 0; j < a->n_theta; j++) s->theta[j] = rf(&r);
    }
    memset(a->conv, 0, (size_t)a->cap_steps * sizeof *a->conv); /* not kept by the checkpoint */
    for (long i = 0; i < nw; i++) {
        aeroserv_adaptive_step_record *s = &a->steps[i];
        s->step = (long)ri(&r);
        s->t = rf(&r);
        s->h = rf(&r);
        s->alpha = rf(&r);
        s->beta = rf(&r);
        s->command = rf(&r);
        s->y = rf(&r);
        s->y_filtered = rf(&r);
        s->ch = rf(&r);
        s->beta_rate = rf(&r);
        s->beta_actuator = rf(&r);
        s->actuator_rate = rf(&r);
        s->torque = rf(&r);
    }
    if (ub) memcpy(x->user_blob, r.p, (size_t)ub);
    aeroserv__err_clear(&a->err);
}

aeroserv_status aeroserv_adaptive_checkpoint_read(aeroserv_adaptive *a, const char *path, void *user_blob,
                                                  size_t user_capacity, size_t *user_size)
{
    if (!a) return AEROSERV_ERR_INVALID_ARG;
    if (!path) return aeroserv__fail(&a->err, AEROSERV_ERR_INVALID_ARG, "adaptive: checkpoint: path is NULL");
    if (!user_blob && user_capacity > 0)
        return aeroserv__fail(&a->err, AEROSERV_ERR_INVALID_ARG,
                              "adaptive: %s: user blob NULL with a capacity of %zu bytes", path, user_capacity);
    read_ctx x = {a, path, user_blob, user_capacity, user_size};
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv_status st = aeroserv__checkpoint_read_checked(a->cpl, path, check_blob, apply_blob, &x, &e);
    if (st != AEROSERV_OK) return aeroserv__fail(&a->err, st, "adaptive: %s", e.text);
    if (a->servo && (st = set_servo_now(a)) != AEROSERV_OK)
        return aeroserv__fail(&a->err, st, "adaptive: %s", aeroserv_coupled_last_error(a->cpl));
    return AEROSERV_OK;
}

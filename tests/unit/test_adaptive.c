/* Unit tests of lib/control/adaptive.c: the schedule of the sampled-data loop (learning,
 * engagement, disturbance), reproducibility, the sampling-time rounding, bad input, a
 * short closed-loop run on a coarse mesh that keeps the pitch bounded, and the loop's
 * checkpoint: a run restarted mid-way continues bit for bit; damaged, foreign, newer and
 * other-configuration checkpoints are refused and leave the state alone. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/adaptive.h"
#include "aeroserv/aeroserv.h"
#include "aeroserv/checkpoint.h"

#define PI 3.14159265358979323846
#include "coupled_rig.h"
#define DEG (PI / 180.0)


/* The Fig. 12 section (2 DOF, flap driven) at M 0.85, U 3, on a coarse mesh; dual time
 * with steps_per_sample steps per default sampling time 0.4 pi / omega_alpha. */
static void rig_make_full(rig *r, int steady, int n_dof, int steps_per_sample, double servo_ratio, double r_beta2)
{
    rig_spec p;
    rig_spec_fig12(&p, steps_per_sample);
    p.steady_orders = steady ? 6 : 0;
    p.sp.n_dof = n_dof;
    if (servo_ratio > 0) { /* the flap on a servo of omega_s = servo_ratio omega_alpha, zeta_s 0.7 */
        p.sp.n_dof = 3;
        p.sp.flap_servo = 1;
        p.sp.omega_beta_ratio = servo_ratio;
        p.sp.zeta_beta = 0.7;
        if (r_beta2 > 0) {
            p.sp.r_beta2 = r_beta2;
            p.sp.x_beta = 0;
        }
    }
    p.dual_max_inner = 40;
    p.dual_orders = 2.5;
    rig_make_spec(r, &p);
}

static void rig_make(rig *r, int steady, int n_dof, int steps_per_sample)
{
    rig_make_full(r, steady, n_dof, steps_per_sample, 0, 0);
}


typedef struct logbuf {
    char text[2048];
    int warnings;
} logbuf;

static void log_cb(void *user, aeroserv_log_level level, const char *msg)
{
    logbuf *b = user;
    if (level == AEROSERV_LOG_WARNING) b->warnings++;
    size_t n = strlen(b->text);
    snprintf(b->text + n, sizeof b->text - n, "%s\n", msg);
}

static void base_params(aeroserv_adaptive_params *p, const rig *r, char *err, size_t size)
{
    aeroserv_adaptive_params_init(p);
    p->coupled = r->c;
    p->structure = r->s;
    p->dt = r->dt;
    p->error_text = err;
    p->error_text_size = size;
}

static void test_defaults(void **state)
{
    (void)state;
    aeroserv_adaptive_params p;
    aeroserv_adaptive_params_init(&p);
    assert_int_equal(p.struct_size, sizeof p);
    assert_int_equal(p.filter_order, 10);
    assert_int_equal(p.filter_model, AEROSERV_ADAPTIVE_FILTER_ANALOG);
    assert_int_equal(p.filter_rate, 8);
    assert_int_equal(p.n_modes, 2);
    assert_int_equal(p.learning_samples, 24);
    assert_int_equal(p.disturbance_sample, 72);
    assert_int_equal(p.disturbance, AEROSERV_ADAPTIVE_DISTURB_HDOT);
    assert_true(fabs(p.beta_max - 4 * DEG) < 1e-15);
    assert_true(fabs(p.random_amplitude - 0.8 * DEG) < 1e-15);
    assert_true(fabs(p.r_u - 0.01) < 1e-15 && p.lambda == 1.0 && p.disturbance_size == -0.02);
    assert_true(fabs(p.rate_max - AEROSERV_ACTUATOR_PAPER_RATE) < 1e-15 && p.tau == 0 && p.sensor_x == 1.0);
}

static void test_bad_input(void **state)
{
    (void)state;
    char err[AEROSERV_ERROR_TEXT_MAX];
    aeroserv_adaptive *a = NULL;
    aeroserv_adaptive_params p;
    aeroserv_adaptive_params_init(&p);
    p.error_text = err;
    p.error_text_size = sizeof err;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_INVALID_ARG);
    assert_null(a);
    assert_string_equal(err, "adaptive: coupled and structure are both required");
    assert_int_equal(aeroserv_adaptive_create(NULL, &a), AEROSERV_ERR_INVALID_ARG);

    rig r;
    rig_make(&r, 0, 2, 4);
    base_params(&p, &r, err, sizeof err);
    p.n_modes = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: n_modes = 0: must be >= 1");
    base_params(&p, &r, err, sizeof err);
    p.r_u = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: r_u = 0: must be > 0 and finite");
    p.r_u = -1;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: r_u = -1: must be > 0 and finite");
    base_params(&p, &r, err, sizeof err);
    p.beta_max = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: beta_max = 0: must be > 0");
    base_params(&p, &r, err, sizeof err);
    p.random_amplitude = 5 * DEG;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(err, "adaptive: random_amplitude = "));
    base_params(&p, &r, err, sizeof err);
    p.lambda = 1.5;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: lambda = 1.5: out of range (0, 1]");
    base_params(&p, &r, err, sizeof err);
    p.filter_model = (aeroserv_adaptive_filter_model)5;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: filter_model = 5: unknown (0 = digital at its own rate, 1 = analog)");
    base_params(&p, &r, err, sizeof err);
    p.filter_model = AEROSERV_ADAPTIVE_FILTER_DIGITAL;
    p.filter_rate = 0;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: filter_rate = 0: out of range [1, 4096] filter samples per T_e");
    /* the digital filter's cutoff must lie below the Nyquist frequency of its own rate */
    p.filter_rate = 1;
    p.cutoff = 1e3;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(err, "adaptive: cutoff = 1000: out of range (0, pi/T_f = "));
    /* T_e 1.5 flow steps: 33 % away from a multiple */
    base_params(&p, &r, err, sizeof err);
    p.dt = 1.0;
    p.t_e = 1.5;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "adaptive: t_e = 1.5: not within 1 % of a multiple of dt = 1 (nearest 2)");
    assert_null(a);

    /* a 3-DOF structure has its own flap */
    rig r3;
    rig_make(&r3, 0, 3, 4);
    base_params(&p, &r3, err, sizeof err);
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_ERR_STATE);
    assert_string_equal(err, "adaptive: the structure has 3 degrees of freedom and no servo: the actuator drives "
                             "the flap of a 2-DOF structure, or the servo of a 3-DOF one (flap_servo)");
    rig_free(&r3);

    /* rounding within 1 %: a warning through the log callback */
    logbuf lb;
    memset(&lb, 0, sizeof lb);
    base_params(&p, &r, err, sizeof err);
    p.t_e = 4.02 * r.dt;
    p.log = log_cb;
    p.log_user = &lb;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(lb.warnings, 1);
    assert_non_null(strstr(lb.text, "rounded to 4 flow steps"));
    assert_int_equal(aeroserv_adaptive_get_steps_per_sample(a), 4);
    assert_true(fabs(aeroserv_adaptive_get_sampling_time(a) - 4 * r.dt) < 1e-12);
    assert_true(fabs(aeroserv_adaptive_get_cutoff(a) - 0.9 * PI / (4 * r.dt)) < 1e-12);
    aeroserv_adaptive_sample s;
    assert_int_equal(aeroserv_adaptive_get_sample(a, 0, &s), AEROSERV_ERR_OUT_OF_RANGE);
    aeroserv_adaptive_destroy(a);

    /* a wrong dt is found at the first step */
    base_params(&p, &r, err, sizeof err);
    p.dt = 2 * r.dt;
    p.t_e = 8 * r.dt;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_ERR_STATE);
    assert_non_null(strstr(aeroserv_adaptive_last_error(a), "give the loop the coupled system's time step"));
    assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_ERR_STATE);
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
    aeroserv_adaptive_destroy(NULL);
    assert_string_equal(aeroserv_adaptive_last_error(NULL), "");
}

/* Run `samples` samples of the default schedule; the records go to s (samples) and w (steps). */
static void run_loop(int open_loop, long samples, aeroserv_adaptive_sample *s, aeroserv_adaptive_step_record *w,
                     long *n_steps)
{
    enum { SPS = 4 };
    rig r;
    rig_make(&r, 1, 2, SPS);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_adaptive_params p;
    base_params(&p, &r, err, sizeof err);
    p.open_loop = open_loop;
    p.max_samples = samples;
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_get_steps_per_sample(a), SPS);
    for (long i = 0; i < samples * SPS; i++) {
        aeroserv_status st = aeroserv_adaptive_step(a);
        if (st != AEROSERV_OK) print_message("step %ld: %s\n", i, aeroserv_adaptive_last_error(a));
        assert_int_equal(st, AEROSERV_OK);
    }
    assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_ERR_STATE); /* capacity used up */
    assert_int_equal(aeroserv_adaptive_get_sample_count(a), samples);
    *n_steps = aeroserv_adaptive_get_step_count(a);
    assert_int_equal(*n_steps, samples * SPS);
    for (long k = 0; k < samples; k++) assert_int_equal(aeroserv_adaptive_get_sample(a, k, &s[k]), AEROSERV_OK);
    for (long i = 0; i < *n_steps; i++) assert_int_equal(aeroserv_adaptive_get_step_record(a, i, &w[i]), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_get_sample(a, samples, &s[0]), AEROSERV_ERR_OUT_OF_RANGE);
    /* the actuator loads: the records' hinge moment is the coupled system's, the rate the
     * flap's difference quotient; the summary is their peaks, RMS and mean */
    {
        aeroserv_flow_loads L;
        assert_int_equal(aeroserv_coupled_get_loads(r.c, &L), AEROSERV_OK);
        assert_true(w[*n_steps - 1].ch == L.ch);
        const double eta = aeroserv_structure_get_eta(r.s);
        double pk_t = 0, pk_p = 0, s_t = 0, s_p = 0, pk_r = 0;
        for (long i = 0; i < *n_steps; i++) {
            const double b0 = i ? w[i - 1].beta : 0, dt = p.dt;
            assert_true(fabs(w[i].beta_rate - (w[i].beta - b0) / dt) <= 1e-12 * (fabs(w[i].beta_rate) + 1e-12));
            assert_true(isfinite(w[i].ch));
            const double tq = -eta * w[i].ch, pw = tq * w[i].beta_rate;
            pk_t = fmax(pk_t, fabs(tq));
            pk_p = fmax(pk_p, fabs(pw));
            pk_r = fmax(pk_r, fabs(w[i].beta_rate));
            s_t += tq * tq;
            s_p += pw;
        }
        aeroserv_adaptive_loads lo;
        lo.struct_size = sizeof lo;
        assert_int_equal(aeroserv_adaptive_get_loads(a, &lo), AEROSERV_OK);
        assert_int_equal(lo.steps, *n_steps);
        assert_true(lo.eta == eta);
        assert_true(lo.torque_peak == pk_t && lo.power_peak == pk_p && lo.rate_peak == pk_r);
        assert_true(fabs(lo.torque_rms - sqrt(s_t / (double)*n_steps)) <= 1e-14 * lo.torque_rms);
        assert_true(fabs(lo.power_mean - s_p / (double)*n_steps) <= 1e-14 * fabs(s_p) + 1e-300);
        assert_true(lo.rate_peak <= AEROSERV_ACTUATOR_PAPER_RATE * (1 + 1e-12)); /* the rate limit */
        assert_true(lo.ch_peak > 0);
        print_message("loads: |C_h| peak %.4g rms %.4g, |C_T| peak %.4g, rate peak %.4g rad per flow time, "
                      "|C_P| peak %.3g, mean %.3g\n",
                      lo.ch_peak, lo.ch_rms, lo.torque_peak, lo.rate_peak, lo.power_peak, lo.power_mean);
        lo.struct_size = 8;
        assert_int_equal(aeroserv_adaptive_get_loads(a, &lo), AEROSERV_ERR_INVALID_ARG);
    }
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
}

#define NS 84
static aeroserv_adaptive_sample s1[NS], s2[NS];
static aeroserv_adaptive_step_record w1[NS * 4], w2[NS * 4];

static void test_schedule_reproducible_bounded(void **state)
{
    (void)state;
    long n1, n2;
    run_loop(0, NS, s1, w1, &n1);
    /* schedule: 24 learning samples within +-0.8 deg, engagement at 24, disturbance at 72 */
    for (long k = 0; k < NS; k++) {
        assert_int_equal(s1[k].k, k);
        assert_int_equal(s1[k].step, 4 * k);
        assert_true(fabs(s1[k].command) <= 4 * DEG + 1e-15);
        assert_true(fabs(s1[k].beta) <= 4 * DEG + 1e-15);
        assert_int_equal(s1[k].disturbed, k == 72);
        if (k < 24) {
            assert_int_equal(s1[k].phase, AEROSERV_ADAPTIVE_LEARNING);
            assert_true(fabs(s1[k].command) <= 0.8 * DEG);
            assert_true(s1[k].gain_norm == 0);
        }
    }
    int distinct = 0;
    for (long k = 1; k < 24; k++) distinct += s1[k].command != s1[k - 1].command;
    assert_true(distinct >= 20);
    assert_int_equal(s1[24].phase, AEROSERV_ADAPTIVE_ENGAGED);
    assert_true(s1[24].gain_norm > 0);
    long engaged = 0;
    for (long k = 24; k < NS; k++) engaged += s1[k].phase == AEROSERV_ADAPTIVE_ENGAGED;
    print_message("engaged at %ld of %d samples after learning; |K| at 24: %.4g; theta_1 %.4f\n", engaged, NS - 24,
                  s1[24].gain_norm, s1[24].theta[0]);
    assert_true(engaged >= (NS - 24) * 9 / 10);
    /* the disturbance: a plunge-velocity impulse, h grows negative right after sample 72 */
    assert_true(w1[72 * 4].h < s1[72].h);
    /* time and flap: the actuator's rate limit holds between steps */
    const double dt = w1[0].t, rate = AEROSERV_ACTUATOR_PAPER_RATE;
    double amax = 0;
    for (long i = 0; i < n1; i++) {
        assert_true(fabs(w1[i].t - (double)(i + 1) * dt) < 1e-9 * (double)(i + 1));
        double b0 = i ? w1[i - 1].beta : 0;
        assert_true(fabs(w1[i].beta - b0) <= rate * dt * (1 + 1e-12));
        amax = fmax(amax, fabs(w1[i].alpha));
    }
    /* bounded pitch on the coarse mesh (no claim about suppression here) */
    print_message("max |alpha| over %ld steps: %.4f deg\n", n1, amax / DEG);
    assert_true(amax < 10 * DEG);

    /* the same case and seed: the same records, bit for bit */
    run_loop(0, NS, s2, w2, &n2);
    assert_int_equal(n1, n2);
    assert_memory_equal(s1, s2, sizeof s1);
    assert_memory_equal(w1, w2, sizeof w1);
}

static void test_open_loop(void **state)
{
    (void)state;
    enum { NO = 76 };
    long n;
    run_loop(1, NO, s2, w2, &n);
    for (long k = 0; k < NO; k++) {
        assert_int_equal(s2[k].phase, AEROSERV_ADAPTIVE_OPEN_LOOP);
        assert_true(s2[k].command == 0 && s2[k].beta == 0);
        assert_int_equal(s2[k].disturbed, k == 72);
    }
    for (long i = 0; i < n; i++) assert_true(w2[i].beta == 0);
    /* before the disturbance the section stays at rest (steady symmetric flow) */
    assert_true(fabs(s2[72].alpha) < 1e-6 && fabs(s2[72].h) < 1e-6);
    assert_true(w2[72 * 4 + 3].h < -1e-4);
}


/* ---- checkpoint and restart ------------------------------------------------------- */

typedef struct tmpdir {
    char path[64];
} tmpdir;

static void dir_make(tmpdir *d)
{
    snprintf(d->path, sizeof d->path, "/tmp/test_adaptive.XXXXXX");
    assert_non_null(mkdtemp(d->path));
}

static void dir_file(const tmpdir *d, const char *name, char *out, size_t n)
{
    snprintf(out, n, "%s/%s", d->path, name);
}

static unsigned char *slurp(const char *path, size_t *n)
{
    FILE *f = fopen(path, "rb");
    assert_non_null(f);
    assert_int_equal(fseek(f, 0, SEEK_END), 0);
    long len = ftell(f);
    assert_true(len > 0);
    rewind(f);
    unsigned char *b = malloc((size_t)len);
    assert_non_null(b);
    assert_int_equal(fread(b, 1, (size_t)len, f), (size_t)len);
    fclose(f);
    *n = (size_t)len;
    return b;
}

static void spit(const char *path, const unsigned char *b, size_t n)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(b, 1, n, f), n);
    assert_int_equal(fclose(f), 0);
}

/* FNV-1a 64 trailer of a checkpoint file (docs/checkpoint.md), recomputed after a patch. */
static void reseal(unsigned char *b, size_t n)
{
    uint64_t h = 0xcbf29ce484222325ULL;
    for (size_t k = 0; k < n - 8; k++) {
        h ^= b[k];
        h *= 0x100000001b3ULL;
    }
    for (int k = 0; k < 8; k++) b[n - 8 + (size_t)k] = (unsigned char)(h >> (8 * k));
}

static size_t find_tag(const unsigned char *b, size_t n, const char *tag)
{
    size_t m = strlen(tag);
    for (size_t k = 0; k + m <= n; k++)
        if (memcmp(b + k, tag, m) == 0) return k;
    fail_msg("tag %s not found", tag);
    return 0;
}

/* Schedule of the restart test: learning 16 samples, disturbance at 22, 30 samples of 4
 * steps; the checkpoint after 78 steps, i.e. in the middle of sample 19's interval, with
 * the controller engaged and the disturbance still to come. */
enum { RS_SPS = 4, RS_SAMPLES = 30, RS_CUT = 78 };

static void restart_params(aeroserv_adaptive_params *p, const rig *r, char *err, size_t size)
{
    base_params(p, r, err, size);
    p->learning_samples = 16;
    p->disturbance_sample = 22;
    p->max_samples = RS_SAMPLES;
}

static aeroserv_adaptive_sample rs_a[RS_SAMPLES], rs_b[RS_SAMPLES];
static aeroserv_adaptive_step_record rw_a[RS_SAMPLES * RS_SPS], rw_b[RS_SAMPLES * RS_SPS];

static void records_of(const aeroserv_adaptive *a, aeroserv_adaptive_sample *s, aeroserv_adaptive_step_record *w)
{
    const long ns = aeroserv_adaptive_get_sample_count(a), nw = aeroserv_adaptive_get_step_count(a);
    for (long k = 0; k < ns; k++) assert_int_equal(aeroserv_adaptive_get_sample(a, k, &s[k]), AEROSERV_OK);
    for (long i = 0; i < nw; i++) assert_int_equal(aeroserv_adaptive_get_step_record(a, i, &w[i]), AEROSERV_OK);
}

/* The coupled system's observable state: structure, flap, report, loads and the flow. */
typedef struct sys_state {
    double q[3], qd[3], beta;
    aeroserv_coupled_report rep;
    aeroserv_flow_loads loads;
    double *w;
} sys_state;

static void sys_state_of(const rig *r, sys_state *s)
{
    memset(s, 0, sizeof *s);
    assert_int_equal(aeroserv_coupled_get_state(r->c, s->q, s->qd), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_flap(r->c, &s->beta), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_report(r->c, &s->rep), AEROSERV_OK);
    assert_int_equal(aeroserv_coupled_get_loads(r->c, &s->loads), AEROSERV_OK);
    s->w = malloc(4 * r->nn * sizeof *s->w);
    assert_non_null(s->w);
    assert_int_equal(aeroserv_flow_get_state(r->f, s->w, s->w + r->nn, s->w + 2 * r->nn, s->w + 3 * r->nn, r->nn),
                     AEROSERV_OK);
}

static void sys_state_equal(const sys_state *a, const sys_state *b, size_t nn)
{
    assert_memory_equal(a->q, b->q, sizeof a->q);
    assert_memory_equal(a->qd, b->qd, sizeof a->qd);
    assert_memory_equal(&a->beta, &b->beta, sizeof a->beta);
    assert_memory_equal(&a->rep, &b->rep, sizeof a->rep);
    assert_memory_equal(&a->loads, &b->loads, sizeof a->loads);
    assert_memory_equal(a->w, b->w, 4 * nn * sizeof *a->w);
}

static void restart_check(int servo)
{
    tmpdir dir;
    dir_make(&dir);
    char mid[128], end_a[128], end_b[128];
    dir_file(&dir, "mid.ckpt", mid, sizeof mid);
    dir_file(&dir, "end_a.ckpt", end_a, sizeof end_a);
    dir_file(&dir, "end_b.ckpt", end_b, sizeof end_b);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    static const char app[] = "application counters";

    /* the uninterrupted run, with a checkpoint written (and the run continued) mid-way */
    rig ra;
    rig_make_full(&ra, 1, 2, RS_SPS, servo ? 5.0 : 0.0, 0);
    aeroserv_adaptive_params p;
    restart_params(&p, &ra, err, sizeof err);
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    for (long i = 0; i < RS_SAMPLES * RS_SPS; i++) {
        if (i == RS_CUT) assert_int_equal(aeroserv_adaptive_checkpoint_write(a, mid, app, sizeof app), AEROSERV_OK);
        aeroserv_status st = aeroserv_adaptive_step(a);
        if (st != AEROSERV_OK) print_message("step %ld: %s\n", i, aeroserv_adaptive_last_error(a));
        assert_int_equal(st, AEROSERV_OK);
    }
    records_of(a, rs_a, rw_a);
    assert_int_equal(aeroserv_adaptive_checkpoint_write(a, end_a, NULL, 0), AEROSERV_OK);
    sys_state sa;
    sys_state_of(&ra, &sa);
    /* the checkpoint falls after the engagement and before the disturbance */
    assert_int_equal(rs_a[16].phase, AEROSERV_ADAPTIVE_ENGAGED);
    assert_int_equal(rs_a[19].phase, AEROSERV_ADAPTIVE_ENGAGED);
    assert_int_equal(rs_a[22].disturbed, 1);
    assert_true(rs_a[RS_SAMPLES - 1].gain_norm > 0);

    aeroserv_checkpoint_info info = {.struct_size = sizeof info};
    assert_int_equal(aeroserv_checkpoint_get_info(mid, &info, err, sizeof err), AEROSERV_OK);
    assert_int_equal(info.step, RS_CUT);

    /* the restart: a fresh system without the steady solve, the same parameters */
    rig rb;
    rig_make_full(&rb, 0, 2, RS_SPS, servo ? 5.0 : 0.0, 0);
    restart_params(&p, &rb, err, sizeof err);
    aeroserv_adaptive *b = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &b), AEROSERV_OK);
    char got[64];
    size_t got_size = 0;
    memset(got, 0, sizeof got);
    /* an application buffer too small: refused, the size reported, nothing changed */
    assert_int_equal(aeroserv_adaptive_checkpoint_read(b, mid, got, 4, &got_size), AEROSERV_ERR_SIZE_MISMATCH);
    assert_int_equal(got_size, sizeof app);
    assert_non_null(strstr(aeroserv_adaptive_last_error(b), "the application blob has 21 bytes, the buffer 4"));
    assert_int_equal(aeroserv_adaptive_get_step_count(b), 0);
    assert_int_equal(got[0], 0);
    assert_int_equal(aeroserv_adaptive_checkpoint_read(b, mid, got, sizeof got, &got_size), AEROSERV_OK);
    assert_int_equal(got_size, sizeof app);
    assert_string_equal(got, app);
    assert_string_equal(aeroserv_adaptive_last_error(b), "");
    assert_int_equal(aeroserv_adaptive_get_step_count(b), RS_CUT);
    assert_int_equal(aeroserv_adaptive_get_sample_count(b), RS_CUT / RS_SPS + 1);
    for (long i = RS_CUT; i < RS_SAMPLES * RS_SPS; i++) assert_int_equal(aeroserv_adaptive_step(b), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_step(b), AEROSERV_ERR_STATE); /* capacity used up, as in a */
    assert_int_equal(aeroserv_adaptive_get_sample_count(b), RS_SAMPLES);
    assert_int_equal(aeroserv_adaptive_get_step_count(b), RS_SAMPLES * RS_SPS);
    records_of(b, rs_b, rw_b);
    /* every record, bit for bit, the coupled system's state, and the whole loop state:
     * the checkpoints written at the end are the same file */
    assert_memory_equal(rs_a, rs_b, sizeof rs_a);
    assert_memory_equal(rw_a, rw_b, sizeof rw_a);
    sys_state sb;
    sys_state_of(&rb, &sb);
    sys_state_equal(&sa, &sb, ra.nn);
    assert_int_equal(aeroserv_adaptive_checkpoint_write(b, end_b, NULL, 0), AEROSERV_OK);
    size_t na = 0, nb = 0;
    unsigned char *fa = slurp(end_a, &na), *fb = slurp(end_b, &nb);
    assert_int_equal(na, nb);
    assert_memory_equal(fa, fb, na);
    free(fa);
    free(fb);
    free(sa.w);
    free(sb.w);
    aeroserv_adaptive_destroy(b);
    rig_free(&rb);
    aeroserv_adaptive_destroy(a);
    rig_free(&ra);
    remove(mid);
    remove(end_a);
    remove(end_b);
    rmdir(dir.path);
}

static void test_checkpoint_restart(void **state)
{
    (void)state;
    restart_check(0);
}

/* The servo actuator's state (the actuator output driving the servo, the flap a degree of
 * freedom) restarts bit for bit too. */
static void test_checkpoint_restart_servo(void **state)
{
    (void)state;
    restart_check(1);
}

/* Learning only, 12 samples of 4 steps from the freestream: the records of a loop. */
static void learning_run(double servo_ratio, double r_beta2, aeroserv_adaptive_step_record *w, long nw)
{
    rig r;
    rig_make_full(&r, 0, 2, 4, servo_ratio, r_beta2);
    aeroserv_adaptive_params p;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    base_params(&p, &r, err, sizeof err);
    p.max_samples = nw / 4 + 1;
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    for (long i = 0; i < nw; i++) {
        aeroserv_status st = aeroserv_adaptive_step(a);
        if (st != AEROSERV_OK) print_message("omega_s/omega_alpha %g: %s\n", servo_ratio, aeroserv_adaptive_last_error(a));
        assert_int_equal(st, AEROSERV_OK);
    }
    for (long i = 0; i < nw; i++) assert_int_equal(aeroserv_adaptive_get_step_record(a, i, &w[i]), AEROSERV_OK);
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
}

/* The stiff-servo limit: as omega_s grows the flap follows the actuator's output, and the
 * servo loop's motion converges to the kinematic loop's up to the flap's inertia (the
 * kinematic model neglects it): the remaining difference is proportional to it. */
static void test_servo_stiff_limit(void **state)
{
    (void)state;
    enum { NW = 48 };
    static aeroserv_adaptive_step_record wk[NW], ws[NW];
    learning_run(0, 0, wk, NW);
    double amax = 0, bmax = 0;
    for (long i = 0; i < NW; i++) {
        amax = fmax(amax, fabs(wk[i].alpha));
        bmax = fmax(bmax, fabs(wk[i].beta));
        assert_true(wk[i].beta_actuator == wk[i].beta && wk[i].actuator_rate == wk[i].beta_rate);
    }
    assert_true(amax > 1e-4 && bmax > 1e-3); /* the learning excitation moves the section */
    /* omega_s/omega_alpha 10, 100, 1000 with r_beta2 = 1e-3 (x_beta = 0); 1000 with 2e-3 */
    const double ratios[4] = {10, 100, 1000, 1000}, inertia[4] = {1e-3, 1e-3, 1e-3, 2e-3};
    double da[4], db[4];
    for (int k = 0; k < 4; k++) {
        learning_run(ratios[k], inertia[k], ws, NW);
        da[k] = db[k] = 0;
        for (long i = 0; i < NW; i++) {
            da[k] = fmax(da[k], fabs(ws[i].alpha - wk[i].alpha));
            db[k] = fmax(db[k], fabs(ws[i].beta - ws[i].beta_actuator));
        }
        print_message("omega_s/omega_alpha %g, r_beta2 %g: max |alpha - alpha_kinematic| %.3g of %.3g, max |beta - "
                      "beta_a| %.3g of %.3g\n",
                      ratios[k], inertia[k], da[k], amax, db[k], bmax);
    }
    /* the flap follows its actuator: |beta - beta_a| falls about tenfold a decade */
    assert_true(db[1] < 0.2 * db[0] && db[2] < 0.2 * db[1] && db[2] < 1e-2 * bmax);
    /* the motion approaches the kinematic one ... */
    assert_true(da[1] < 0.5 * da[0] && da[2] <= da[1]);
    /* ... up to the flap's inertia: twice the inertia, twice the difference */
    const double ratio = da[3] / da[2];
    assert_true(ratio > 1.7 && ratio < 2.3);
}

/* A control law of the caller's: u = -gain y_filtered; counts its calls, fails on request. */
typedef struct p_law {
    double gain;
    long calls, fail_at;
    int nan_at;
    double last_y[64];
    int n_theta;
} p_law;

static aeroserv_status p_law_fn(void *user, const aeroserv_control_input *in, double *command)
{
    p_law *l = user;
    assert_true(in->struct_size == sizeof *in && in->theta != NULL && in->t_e > 0 && in->beta_max > 0);
    l->n_theta = in->n_theta;
    if (in->k == l->fail_at) return AEROSERV_ERR_NOT_CONVERGED;
    if (in->k < 64) l->last_y[in->k] = in->y_filtered;
    l->calls++;
    *command = in->k == l->nan_at ? NAN : -l->gain * in->y_filtered;
    return AEROSERV_OK;
}

/* The pluggable control law: from the end of the learning period its command (clamped to
 * beta_max) is the loop's, the estimator still runs; its failure and a non-finite command
 * stop the loop; a checkpoint of an LQ loop is refused by a loop with a law. */
static void test_control_law(void **state)
{
    (void)state;
    enum { LAW_SPS = 4, LAW_NS = 20, LAW_LEARN = 4 };
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    rig r;
    rig_make(&r, 0, 2, LAW_SPS);
    p_law law = {.gain = 0.5, .fail_at = -1, .nan_at = -1};
    aeroserv_adaptive_params p;
    base_params(&p, &r, err, sizeof err);
    p.learning_samples = LAW_LEARN;
    p.disturbance_sample = 8;
    p.max_samples = LAW_NS;
    p.control_law = p_law_fn;
    p.control_law_user = &law;
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    for (int i = 0; i < LAW_NS * LAW_SPS; i++) assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_OK);
    assert_int_equal(law.calls, LAW_NS - LAW_LEARN);
    assert_int_equal(law.n_theta, 4 * p.n_modes);
    int saturated = 0;
    for (long k = 0; k < LAW_NS; k++) {
        aeroserv_adaptive_sample s;
        assert_int_equal(aeroserv_adaptive_get_sample(a, k, &s), AEROSERV_OK);
        if (k < LAW_LEARN) {
            assert_int_equal(s.phase, AEROSERV_ADAPTIVE_LEARNING);
            continue;
        }
        assert_int_equal(s.phase, AEROSERV_ADAPTIVE_LAW);
        assert_true(s.y_filtered == law.last_y[k]);
        const double want = -law.gain * s.y_filtered, bm = p.beta_max;
        const double clamped = fabs(want) > bm ? copysign(bm, want) : want;
        assert_true(s.command == clamped);
        assert_int_equal(s.saturated, fabs(want) > bm);
        saturated += s.saturated;
        assert_true(s.gain_norm == 0); /* no LQ gain */
    }
    print_message("control law u = -0.5 y: %ld calls, %d of %d commands clamped\n", law.calls, saturated, LAW_NS - LAW_LEARN);
    assert_true(law.calls > 0);
    /* a checkpoint of a loop with a law is refused by an LQ loop and the other way round */
    tmpdir dir;
    dir_make(&dir);
    char ck[128];
    dir_file(&dir, "law.ckpt", ck, sizeof ck);
    assert_int_equal(aeroserv_adaptive_checkpoint_write(a, ck, NULL, 0), AEROSERV_OK);
    aeroserv_adaptive_destroy(a);
    rig_free(&r);
    rig t;
    rig_make(&t, 0, 2, LAW_SPS);
    base_params(&p, &t, err, sizeof err);
    p.learning_samples = LAW_LEARN;
    p.disturbance_sample = 8;
    p.max_samples = LAW_NS;
    a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_checkpoint_read(a, ck, NULL, 0, NULL), AEROSERV_ERR_PARSE);
    assert_non_null(strstr(aeroserv_adaptive_last_error(a), "control_law = 1 there, 0 in this loop"));
    aeroserv_adaptive_destroy(a);
    rig_free(&t);
    remove(ck);
    rmdir(dir.path);
    /* the law fails at sample 6: the loop stops there with its status; then a NaN command */
    for (int variant = 0; variant < 2; variant++) {
        rig v;
        rig_make(&v, 0, 2, LAW_SPS);
        p_law l2 = {.gain = 0.5, .fail_at = variant == 0 ? 6 : -1, .nan_at = variant == 1 ? 6 : -1};
        base_params(&p, &v, err, sizeof err);
        p.learning_samples = LAW_LEARN;
        p.max_samples = LAW_NS;
        p.control_law = p_law_fn;
        p.control_law_user = &l2;
        a = NULL;
        assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
        aeroserv_status st = AEROSERV_OK;
        int i = 0;
        for (; i < LAW_NS * LAW_SPS && st == AEROSERV_OK; i++) st = aeroserv_adaptive_step(a);
        assert_int_equal(st, variant == 0 ? AEROSERV_ERR_NOT_CONVERGED : AEROSERV_ERR_NONPHYSICAL);
        assert_int_equal(i, 6 * LAW_SPS + 1); /* the step that took sample 6 */
        assert_non_null(strstr(aeroserv_adaptive_last_error(a), variant == 0 ? "control law: sample 6: returned"
                                                                                : "control law: sample 6: command nan"));
        assert_int_equal(aeroserv_adaptive_step(a), st); /* sticky */
        aeroserv_adaptive_destroy(a);
        rig_free(&v);
    }
}

/* Read `path` into a fresh loop of parameters p on rig r and expect `want` with `text` in the
 * message; the loop and its coupled system must be left as they were. */
static void expect_refusal(rig *r, const aeroserv_adaptive_params *p, const char *path, aeroserv_status want,
                           const char *text)
{
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(p, &a), AEROSERV_OK);
    double q0[2], qd0[2];
    assert_int_equal(aeroserv_coupled_get_state(r->c, q0, qd0), AEROSERV_OK);
    aeroserv_coupled_report rep0;
    assert_int_equal(aeroserv_coupled_get_report(r->c, &rep0), AEROSERV_OK);
    aeroserv_status st = aeroserv_adaptive_checkpoint_read(a, path, NULL, 0, NULL);
    if (st != want || !strstr(aeroserv_adaptive_last_error(a), text))
        print_message("status %d, message: %s\n(wanted %d, '%s')\n", (int)st, aeroserv_adaptive_last_error(a),
                      (int)want, text);
    assert_int_equal(st, want);
    assert_non_null(strstr(aeroserv_adaptive_last_error(a), text));
    assert_non_null(strstr(aeroserv_adaptive_last_error(a), path)); /* names the file */
    assert_int_equal(aeroserv_adaptive_get_step_count(a), 0);
    assert_int_equal(aeroserv_adaptive_get_sample_count(a), 0);
    double q1[2], qd1[2];
    assert_int_equal(aeroserv_coupled_get_state(r->c, q1, qd1), AEROSERV_OK);
    aeroserv_coupled_report rep1;
    assert_int_equal(aeroserv_coupled_get_report(r->c, &rep1), AEROSERV_OK);
    assert_memory_equal(q0, q1, sizeof q0);
    assert_memory_equal(qd0, qd1, sizeof qd0);
    assert_memory_equal(&rep0, &rep1, sizeof rep0);
    aeroserv_adaptive_destroy(a);
}

static void test_checkpoint_refused(void **state)
{
    (void)state;
    tmpdir dir;
    dir_make(&dir);
    char good[128], bad[128], plain[128];
    dir_file(&dir, "good.ckpt", good, sizeof good);
    dir_file(&dir, "bad.ckpt", bad, sizeof bad);
    dir_file(&dir, "plain.ckpt", plain, sizeof plain);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";

    /* a checkpoint after 9 steps (3 samples) of a loop on the freestream */
    rig r;
    rig_make(&r, 0, 2, 4);
    aeroserv_adaptive_params p;
    base_params(&p, &r, err, sizeof err);
    p.max_samples = 10;
    aeroserv_adaptive *a = NULL;
    assert_int_equal(aeroserv_adaptive_create(&p, &a), AEROSERV_OK);
    for (int i = 0; i < 9; i++) assert_int_equal(aeroserv_adaptive_step(a), AEROSERV_OK);
    assert_int_equal(aeroserv_adaptive_checkpoint_write(a, good, NULL, 0), AEROSERV_OK);
    assert_int_equal(aeroserv_checkpoint_write(r.c, plain, "xyz", 3, err, sizeof err), AEROSERV_OK);
    /* arguments */
    assert_int_equal(aeroserv_adaptive_checkpoint_write(NULL, good, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_adaptive_checkpoint_write(a, NULL, NULL, 0), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_adaptive_checkpoint_write(a, good, NULL, 3), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_adaptive_checkpoint_read(NULL, good, NULL, 0, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_adaptive_checkpoint_read(a, NULL, NULL, 0, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_adaptive_checkpoint_read(a, good, NULL, 8, NULL), AEROSERV_ERR_INVALID_ARG);
    /* an unwritable path */
    assert_int_equal(aeroserv_adaptive_checkpoint_write(a, "/nonexistent-dir/x.ckpt", NULL, 0), AEROSERV_ERR_IO);
    assert_non_null(strstr(aeroserv_adaptive_last_error(a), "adaptive: /nonexistent-dir/x.ckpt: cannot write"));
    aeroserv_adaptive_destroy(a);

    /* the target of the refusals: a fresh system of the same configuration */
    rig t;
    rig_make(&t, 0, 2, 4);
    base_params(&p, &t, err, sizeof err);
    p.max_samples = 10;
    size_t n = 0;
    unsigned char *b = slurp(good, &n);

    /* damaged: one byte changed */
    b[n / 2] ^= 0x40;
    spit(bad, b, n);
    b[n / 2] ^= 0x40;
    expect_refusal(&t, &p, bad, AEROSERV_ERR_PARSE, "checksum mismatch");
    /* truncated */
    spit(bad, b, n - 100);
    expect_refusal(&t, &p, bad, AEROSERV_ERR_PARSE, "truncated");
    /* missing */
    expect_refusal(&t, &p, "/nonexistent-dir/x.ckpt", AEROSERV_ERR_IO, "cannot open");
    /* a coupled checkpoint without the loop's state */
    expect_refusal(&t, &p, plain, AEROSERV_ERR_PARSE, "no adaptive-loop state in this checkpoint");
    /* a newer state version (the file resealed with a valid checksum) */
    size_t at = find_tag(b, n, "AEROSERV-ADAPT");
    b[at + 16] = 5;
    reseal(b, n);
    spit(bad, b, n);
    expect_refusal(&t, &p, bad, AEROSERV_ERR_PARSE, "adaptive-loop state version 5 is newer than this library's (4)");
    /* versions 1 (the filter ran at the flow step), 2 (no hinge moment and flap rate in the
     * records) and 3 (no actuator output and torque): such runs cannot be continued */
    static const char *const old[3] = {"version 1: written by a loop whose filter ran at the flow step",
                                       "version 2: its records carry no hinge moment and flap rate",
                                       "version 3: its records carry no actuator output and torque"};
    for (int v = 1; v <= 3; v++) {
        b[at + 16] = (unsigned char)v;
        reseal(b, n);
        spit(bad, b, n);
        expect_refusal(&t, &p, bad, AEROSERV_ERR_PARSE, old[v - 1]);
    }
    b[at + 16] = 4;
    /* a malformed state: a record count that does not fit the steps */
    b[at + 40] = 7;
    reseal(b, n);
    spit(bad, b, n);
    expect_refusal(&t, &p, bad, AEROSERV_ERR_PARSE, "7 samples after 9 flow steps");
    b[at + 40] = 3;
    reseal(b, n);
    spit(bad, b, n);
    {
        aeroserv_adaptive *c = NULL; /* the resealed original is accepted again */
        assert_int_equal(aeroserv_adaptive_create(&p, &c), AEROSERV_OK);
        aeroserv_status st = aeroserv_adaptive_checkpoint_read(c, bad, NULL, 0, NULL);
        if (st != AEROSERV_OK) print_message("%s\n", aeroserv_adaptive_last_error(c));
        assert_int_equal(st, AEROSERV_OK);
        assert_int_equal(aeroserv_adaptive_get_step_count(c), 9);
        aeroserv_adaptive_destroy(c);
        /* and t is now at step 9: rebuild it for the remaining refusals */
        rig_free(&t);
        rig_make(&t, 0, 2, 4);
        base_params(&p, &t, err, sizeof err);
        p.max_samples = 10;
    }
    free(b);

    /* another configuration, named with both values */
    aeroserv_adaptive_params q = p;
    q.r_u = 0.02;
    expect_refusal(&t, &q, good, AEROSERV_ERR_PARSE,
                   "written by a loop of another configuration: r_u = 0.01 there, 0.02 in this loop");
    q = p;
    q.seed = 7;
    expect_refusal(&t, &q, good, AEROSERV_ERR_PARSE, "seed = 1 there, 7 in this loop");
    q = p;
    q.open_loop = 1;
    expect_refusal(&t, &q, good, AEROSERV_ERR_PARSE, "open_loop = 0 there, 1 in this loop");
    q = p;
    q.n_modes = 3;
    expect_refusal(&t, &q, good, AEROSERV_ERR_PARSE, "n_modes = 2 there, 3 in this loop");
    /* too few records to hold the checkpoint's */
    q = p;
    q.max_samples = 2;
    expect_refusal(&t, &q, good, AEROSERV_ERR_SIZE_MISMATCH, "holds 3 samples (9 flow steps), this loop records at most 2 (8)");
    /* a coupled system of another time step */
    rig u;
    rig_make(&u, 0, 2, 5);
    base_params(&q, &u, err, sizeof err);
    q.max_samples = 10;
    expect_refusal(&u, &q, good, AEROSERV_ERR_PARSE, "written with the dual scheme and time step");
    rig_free(&u);

    rig_free(&t);
    rig_free(&r);
    remove(good);
    remove(bad);
    remove(plain);
    rmdir(dir.path);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_bad_input),
        cmocka_unit_test(test_schedule_reproducible_bounded),
        cmocka_unit_test(test_open_loop),
        cmocka_unit_test(test_checkpoint_restart),
        cmocka_unit_test(test_checkpoint_restart_servo),
        cmocka_unit_test(test_servo_stiff_limit),
        cmocka_unit_test(test_control_law),
        cmocka_unit_test(test_checkpoint_refused),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

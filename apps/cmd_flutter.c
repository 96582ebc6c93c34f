/* aeroserv flutter: the flutter boundary U_f(M) in the time domain, as the paper found its
 * Fig. 10: for each Mach number, open-loop runs bracket the reduced velocity and shrink the bracket (false position on the damping ratio, else bisection);
 * every finished run is appended to flutter_runs.csv, so an interrupted search resumes.
 * Under mpirun the runs are spread over the ranks one at a time (a work queue held by
 * rank 0, which runs too); --shard i/n does every n-th Mach number, --merge joins the shards. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "flutter_mpi.h"
#include "flutter_sweep.h"
#include "outputs.h"

void fl_say(fl_ctx *x, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    if (x->worker) {
        char line[2048];
        vsnprintf(line, sizeof line, fmt, ap);
        fmpi_send(0, FL_TAG_TEXT, line, strlen(line) + 1);
    } else {
        vprintf(fmt, ap);
    }
    va_end(ap);
}


/* ---- signature of the inputs ---------------------------------------------------------- */

/* Whether [section] key of the written case changes a run of the search at given M and U. */
static int key_counts(const char *section, const char *key, void *user)
{
    (void)user;
    static const char *const sections[] = {"airfoil", "mesh", "flow", "steady", "deform", "structure", "openloop",
                                           "flutter"};
    int in = 0;
    for (size_t k = 0; k < sizeof sections / sizeof sections[0]; k++)
        if (strcmp(section, sections[k]) == 0) in = 1;
    if (!in) return 0;
    if (strcmp(section, "flow") == 0 && strcmp(key, "mach") == 0) return 0;
    if (strcmp(section, "structure") == 0 && strcmp(key, "u_reduced") == 0) return 0;
    if (strcmp(section, "openloop") == 0 &&
        (strcmp(key, "periods") == 0 || strcmp(key, "snapshots") == 0 || strcmp(key, "checkpoint_every") == 0 ||
         strcmp(key, "restart") == 0))
        return 0;
    if (strcmp(section, "flutter") == 0) return strcmp(key, "periods") == 0;
    return 1;
}

/* The library's signature of every key that matters (keys added to the schema later
 * count without a change here). */
static int make_signature(fl_ctx *x)
{
    uint64_t h = 0;
    if (aeroserv_case_get_signature(x->c, key_counts, NULL, &h) != AEROSERV_OK) {
        app_error("flutter: cannot sign the case");
        return -1;
    }
    /* and the verdict rule, so that runs judged by another one are not reused on resume:
     * 2 = every mode decides (docs/identify.md, "The verdict"; 1, the pitch history, before) */
    h = (h ^ 2u) * 0x100000001b3ULL;
    snprintf(x->sig, sizeof x->sig, "%016llx", (unsigned long long)h);
    return 0;
}


/* ---- one run ------------------------------------------------------------------------------ */

static const char *outcome_word(aeroserv_response_kind k)
{
    switch (k) {
    case AEROSERV_RESPONSE_DECAYING: return "decaying";
    case AEROSERV_RESPONSE_GROWING: return "flutter";
    case AEROSERV_RESPONSE_LIMIT_CYCLE: return "lco";
    case AEROSERV_RESPONSE_DIVERGENCE: return "divergence";
    case AEROSERV_RESPONSE_NEUTRAL: return "neutral";
    default: return "unknown";
    }
}


static int flutter_step(void *user, const ol_run *r, long step)
{
    fl_ctx *x = user;
    if (x->master) fl_master_poll(x, 0); /* rank 0 serves the other ranks between its steps */
    if (!x->prog.enabled || step == 0) return 0;
    double el = progress_now() - x->t_run, rate = el > 0 ? (double)step / el : 0;
    char eta[32];
    progress_format_time(rate > 0 ? (double)(r->total - step) / rate : -1, eta, sizeof eta);
    progress_show(&x->prog, 0, "M %g  run %d  U %.5g  step %ld/%ld  period %.2f/%g  inner %d  run ETA %s", x->mach,
                  x->run_no, x->u, step, r->total, (double)step * r->dt / r->period, r->periods,
                  r->inner_last, eta);
    return 0;
}

/* A value as printed to flutter_runs.csv ("%.8g") and read back. */
static double as_stored(double v)
{
    char buf[64];
    snprintf(buf, sizeof buf, "%.8g", v);
    return strtod(buf, NULL);
}


/* Bytes of one steady state (rho, rho u, rho v, rho E at every node). */
size_t fl_state_bytes(const fl_ctx *x)
{
    return 4 * x->n * sizeof(double);
}

/* Keep a copy of the steady state of Mach index k received from another rank (unless one
 * is kept already). Returns -1 when out of memory. */
int fl_keep_state(fl_ctx *x, int k, const void *src)
{
    if (x->cache[k]) return 0;
    x->cache[k] = malloc(fl_state_bytes(x));
    if (!x->cache[k]) return -1;
    memcpy(x->cache[k], src, fl_state_bytes(x));
    return 0;
}

/* The flow of Mach index k, and its state at rest: the steady state (*state, 4 n values,
 * computed on first use on a fresh flow and kept in x->cache[k]), or NULL for the
 * freestream. A worker sends the steady state it computes to rank 0 at once. */
static int prepare_mach(fl_ctx *x, int k, const double **state, char *msg, size_t msg_size)
{
    const double mach = x->machs[k];
    *state = NULL;
    if (x->flow && x->flow_k == k && (!x->cfg.start_steady || x->cache[k])) {
        *state = x->cache[k];
        return 0;
    }
    aeroserv_flow_destroy(x->flow);
    x->flow = ol_create_flow(x->c, x->mesh, mach);
    x->flow_k = -1;
    if (!x->flow) {
        snprintf(msg, msg_size, "flow at M = %g refused (see above)", mach);
        return -1;
    }
    x->flow_k = k;
    if (!x->cfg.start_steady) return 0;
    if (x->cache[k]) {
        *state = x->cache[k];
        return 0;
    }
    char prefix[64];
    snprintf(prefix, sizeof prefix, "M %g steady start: ", mach);
    aeroserv_flow_steady_report rep;
    double wall = 0;
    int st = app_run_steady_tick(x->c, x->flow, x->o->quiet || x->worker, prefix, &rep, &wall, NULL,
                                 x->master ? fl_master_tick : NULL, x);
    if (st != AEROSERV_OK && st != AEROSERV_ERR_NOT_CONVERGED) {
        snprintf(msg, msg_size, "steady start at M = %g: %s", mach, aeroserv_flow_last_error(x->flow));
        aeroserv_flow_destroy(x->flow);
        x->flow = NULL;
        x->flow_k = -1;
        return -1;
    }
    if (st == AEROSERV_ERR_NOT_CONVERGED && !x->o->quiet)
        fl_say(x, "  M %-6g steady start not converged (%.2f orders in %d iterations): going on\n", mach, rep.orders,
               rep.iterations);
    const size_t bytes = fl_state_bytes(x);
    double *w = malloc(bytes);
    if (!w) {
        snprintf(msg, msg_size, "out of memory");
        return -1;
    }
    aeroserv_status s2 = aeroserv_flow_get_state(x->flow, w, w + x->n, w + 2 * x->n, w + 3 * x->n, x->n);
    if (s2 != AEROSERV_OK) {
        snprintf(msg, msg_size, "%s", aeroserv_flow_last_error(x->flow));
        free(w);
        return -1;
    }
    x->cache[k] = w;
    if (x->worker) {
        /* one message: k in the first double's room, then the state */
        unsigned char *buf = calloc(1, sizeof(double) + bytes);
        if (!buf) {
            app_error("MPI rank %d: out of memory", x->rank);
            fmpi_abort(1);
        }
        memcpy(buf, &k, sizeof k);
        memcpy(buf + sizeof(double), w, bytes);
        fmpi_send(0, FL_TAG_STEADY, buf, sizeof(double) + bytes);
        free(buf);
    }
    if (x->master) fl_master_have_steady(x, k);
    *state = w;
    return 0;
}

/* The run at (M, U) in the done list (read from the runs files or finished since). */

int fl_run_at(fl_ctx *x, int k, double u, fl_run *out)
{
    const double mach = x->machs[k];
    if (fl_done_find(x, mach, u, out)) return 0;
    fl_run r;
    memset(&r, 0, sizeof r);
    snprintf(r.mach, sizeof r.mach, "%.17g", mach);
    snprintf(r.u, sizeof r.u, "%.17g", u);
    if (x->merge_only) {
        /* --merge runs nothing: the shards must have done every run of the search */
        r.unstable = -1;
        snprintf(r.outcome, sizeof r.outcome, "failed");
        snprintf(r.msg, sizeof r.msg, "this run is in none of the run files (is every shard finished?)");
        *out = r;
        return 0;
    }
    x->mach = mach;
    x->u = u;
    x->run_no++;
    double t0 = progress_now();
    aeroserv_structure *st = NULL;
    ol_run run;
    memset(&run, 0, sizeof run);
    const double *rest = NULL;
    if (prepare_mach(x, k, &rest, r.msg, sizeof r.msg) != 0) goto failed;
    st = ol_create_structure(x->c, &x->cfg, mach, u, r.msg, sizeof r.msg);
    if (!st) goto failed;
    aeroserv_status s;
    if ((s = aeroserv_flow_reset(x->flow)) != AEROSERV_OK ||
        (rest && (s = aeroserv_flow_set_state(x->flow, rest, rest + x->n, rest + 2 * x->n, rest + 3 * x->n, x->n)) !=
                     AEROSERV_OK)) {
        snprintf(r.msg, sizeof r.msg, "%s", aeroserv_flow_last_error(x->flow));
        goto failed;
    }
    aeroserv_deformer_reset(x->def);
    run.cfg = &x->cfg;
    run.flow = x->flow;
    run.def = x->def;
    run.st = st;
    run.periods = x->periods;
    run.on_step = flutter_step;
    run.user = x;
    x->t_run = progress_now();
    int er = ol_run_exec(&run);
    progress_clear(&x->prog);
    r.steps = run.rows > 0 ? (long)run.rows - 1 : 0;
    /* as flutter_runs.csv will give them back, so that a resumed search takes the same
     * false-position steps */
    /* the verdict of every mode (a flap mode small in pitch decides too), else the pitch's */
    r.zeta = as_stored(run.verdict_zeta);
    r.omega = as_stored(run.verdict_omega);
    r.lco = as_stored(run.lco_amp);
    snprintf(r.outcome, sizeof r.outcome, "%s", outcome_word(run.verdict));
    if (er < 0) {
        snprintf(r.msg, sizeof r.msg, "%.450s", run.msg);
        goto failed;
    }
    if (er > 0) {
        /* a breakdown of a response seen growing counts as unstable (the library's verdict) */
        const int word = run.verdict == AEROSERV_RESPONSE_GROWING || run.verdict == AEROSERV_RESPONSE_LIMIT_CYCLE ||
                         run.verdict == AEROSERV_RESPONSE_DIVERGENCE;
        if (run.breakdown_growing) {
            r.unstable = 1;
            if (word) {
                snprintf(r.msg, sizeof r.msg, "breakdown after a growing response (counted unstable): %.400s", run.msg);
            } else {
                snprintf(r.outcome, sizeof r.outcome, "growing");
                snprintf(r.msg, sizeof r.msg, "breakdown after a fivefold growth of the response (counted unstable): %.380s",
                         run.msg);
            }
        } else {
            snprintf(r.msg, sizeof r.msg, "%.450s", run.msg);
            goto failed;
        }
    } else {
        r.unstable = ol_unstable(&run);
        if (run.unconverged > 0)
            snprintf(r.msg, sizeof r.msg, "%ld of %ld dual-time steps stopped at the inner-iteration cap", run.unconverged,
                     r.steps);
    }
    goto done;
failed:
    progress_clear(&x->prog);
    r.unstable = -1;
    snprintf(r.outcome, sizeof r.outcome, "failed");
done:
    ol_run_free(&run);
    aeroserv_structure_destroy(st);
    if (!x->o->quiet)
        fl_say(x, "  M %-6g U %-8.5g %-10s zeta %+9.5f  omega/omega_alpha %7.4f  %-8s %6.1f s%s%s\n", mach, u,
               r.outcome, r.zeta, r.omega, r.unstable < 0 ? "FAILED" : r.unstable ? "unstable" : "stable",
               progress_now() - t0, r.msg[0] ? "  " : "", r.msg);
    *out = r;
    if (x->worker) return 0; /* the worker loop sends it: rank 0 writes flutter_runs.csv */
    if (fl_runs_append(x, &r) != 0) return -1;
    if (fl_done_add(x, &r) != 0) {
        app_error("out of memory");
        return -1;
    }
    return 0;
}


/* ---- the search ---------------------------------------------------------------------------- */

int fl_search_phase(const fl_search *s)
{
    double u = 0;
    if (!aeroserv_flutter_search_next(s->h, &u)) return FS_DONE;
    if (aeroserv_flutter_search_is_refining(s->h)) return FS_REFINE;
    return u == s->u_low ? FS_LOW : FS_HIGH;
}

double fl_search_next_u(const fl_search *s)
{
    double u = NAN;
    aeroserv_flutter_search_next(s->h, &u);
    return u;
}

/* refinements left: log2 of the bracket's width over the tolerance */
double fl_search_remaining(const fl_search *s)
{
    aeroserv_flutter_result res;
    res.struct_size = sizeof res;
    aeroserv_flutter_search_get_result(s->h, &res);
    return log2(fmax((res.u_unstable - res.u_stable) / res.u_stable / s->tol, 1.0));
}

void fl_search_begin(fl_search *s, fl_case *fc, double u_low, double u_high, double tol)
{
    memset(s, 0, sizeof *s);
    s->fc = fc;
    s->u_low = u_low;
    s->u_high = u_high;
    s->tol = tol;
    fc->u_stable = fc->u_unstable = fc->u_flutter = fc->omega = NAN;
    fc->runs = fc->resumed = 0;
    aeroserv_flutter_search_params p;
    aeroserv_flutter_search_params_init(&p);
    p.u_low = u_low;
    p.u_high = u_high;
    p.tolerance = tol;
    p.max_refine = MAX_BISECT;
    if (aeroserv_flutter_search_create(&p, &s->h) != AEROSERV_OK) { /* the case was checked: out of memory */
        app_error("flutter search: out of memory");
        exit(1);
    }
}

void fl_search_end(fl_search *s)
{
    aeroserv_flutter_search_destroy(s->h);
    s->h = NULL;
}

static aeroserv_response_kind kind_of(const char *outcome)
{
    if (strcmp(outcome, "decaying") == 0) return AEROSERV_RESPONSE_DECAYING;
    if (strcmp(outcome, "flutter") == 0) return AEROSERV_RESPONSE_GROWING;
    if (strcmp(outcome, "lco") == 0) return AEROSERV_RESPONSE_LIMIT_CYCLE;
    if (strcmp(outcome, "divergence") == 0) return AEROSERV_RESPONSE_DIVERGENCE;
    if (strcmp(outcome, "neutral") == 0) return AEROSERV_RESPONSE_NEUTRAL;
    return AEROSERV_RESPONSE_UNKNOWN; /* unknown, failed, "growing" (a breakdown after growth) */
}

/* The run at the search's next U is r: take it and move on. */
void fl_search_feed(fl_ctx *x, fl_search *s, const fl_run *r)
{
    fl_case *fc = s->fc;
    const double u = fl_search_next_u(s);
    const int was_low = fl_search_phase(s) == FS_LOW;
    fc->runs++;
    fc->resumed += r->earlier;
    if (!x->o->quiet && r->earlier)
        fl_say(x, "  M %-6g U %-8.5g %-10s zeta %+9.5f  omega/omega_alpha %7.4f  %-8s (resumed)\n", fc->mach, u,
               r->outcome, r->zeta, r->omega, r->unstable < 0 ? "FAILED" : r->unstable ? "unstable" : "stable");
    if (was_low) s->r_low = *r;
    const aeroserv_flutter_run fr = {u, r->unstable, kind_of(r->outcome), r->zeta, r->omega};
    aeroserv_flutter_search_feed(s->h, &fr);
    aeroserv_flutter_result res;
    res.struct_size = sizeof res;
    aeroserv_flutter_search_get_result(s->h, &res);
    switch (res.status) {
    case AEROSERV_FLUTTER_FAILED:
        fc->status = -1;
        snprintf(fc->outcome, sizeof fc->outcome, "failed at U = %g: %s", u, r->msg);
        break;
    case AEROSERV_FLUTTER_NONE_IN_RANGE:
        fc->status = 1;
        if (isfinite(res.u_unstable)) {
            fc->u_unstable = res.u_unstable;
            fc->omega = res.omega;
            snprintf(fc->outcome, sizeof fc->outcome, "no flutter in range (unstable at u_low = %g: %s)", res.u_unstable,
                     s->r_low.outcome);
        } else {
            fc->u_stable = res.u_stable;
            snprintf(fc->outcome, sizeof fc->outcome, "no flutter in range (stable at u_high = %g)", res.u_stable);
        }
        break;
    case AEROSERV_FLUTTER_BRACKETED:
        fc->status = 0;
        fc->u_stable = res.u_stable;
        fc->u_unstable = res.u_unstable;
        fc->u_flutter = res.u_flutter;
        fc->omega = res.omega;
        /* divergence is static (a real pole); the classifier also says divergence for a
         * short record that ends in a growing swing, whose end-dominant mode is
         * oscillatory: flutter */
        snprintf(fc->outcome, sizeof fc->outcome, "%s",
                 res.kind == AEROSERV_RESPONSE_DIVERGENCE
                     ? (res.static_divergence ? "divergence" : "flutter (growing; classified divergence)")
                 : res.kind == AEROSERV_RESPONSE_LIMIT_CYCLE ? "flutter (limit cycle)"
                                                             : "flutter");
        break;
    default: break;
    }
}

/* The whole search of Mach index k in this process. Returns -1 on an error that stops the
 * sweep (see fl_run_at). */
static int search(fl_ctx *x, int k, fl_case *fc, double u_low, double u_high, double tol)
{
    fl_search s;
    fl_search_begin(&s, fc, u_low, u_high, tol);
    while (fl_search_phase(&s) != FS_DONE) {
        fl_run r;
        if (fl_run_at(x, k, fl_search_next_u(&s), &r) != 0) {
            fl_search_end(&s);
            return -1;
        }
        fl_search_feed(x, &s, &r);
    }
    fl_search_end(&s);
    return 0;
}

int fl_parse_machs(const aeroserv_case *c, double *m, int *n)
{
    const char *s = app_string(c, "flutter", "machs");
    *n = 0;
    while (*s) {
        while (*s == ' ' || *s == ',') s++;
        if (!*s) break;
        char *end;
        double v = strtod(s, &end);
        const char *q = end;
        while (*q == ' ') q++;
        if (end == s || !(v > 0 && v < 5) || (*q && *q != ',') || *n == MAX_MACHS) {
            char origin[1024];
            app_key_origin(c, "flutter", "machs", origin, sizeof origin);
            app_error("%s: expected at most %d comma-separated Mach numbers, each in (0, 5)", origin, MAX_MACHS);
            return -1;
        }
        m[(*n)++] = v;
        s = q;
    }
    if (*n == 0) {
        char origin[1024];
        app_key_origin(c, "flutter", "machs", origin, sizeof origin);
        app_error("%s: no Mach number", origin);
        return -1;
    }
    return 0;
}

static void fmt_num(char *buf, size_t size, double v, const char *fmt)
{
    if (isfinite(v))
        snprintf(buf, size, fmt, v);
    else
        snprintf(buf, size, "nan");
}

int fl_write_results(const char *dir, const char *name, const fl_case *fc, int n, double mu)
{
    out_file o;
    if (!out_open(&o, dir, name)) return -1;
    fprintf(o.f, "mach,u_flutter,u_stable,u_unstable,flutter_speed_index,omega_ratio,runs,outcome\n");
    for (int k = 0; k < n; k++) {
        char a[4][32], w[32];
        fmt_num(a[0], sizeof a[0], fc[k].u_flutter, "%.6g");
        fmt_num(a[1], sizeof a[1], fc[k].u_stable, "%.6g");
        fmt_num(a[2], sizeof a[2], fc[k].u_unstable, "%.6g");
        fmt_num(a[3], sizeof a[3], fc[k].u_flutter / sqrt(mu), "%.6g");
        fmt_num(w, sizeof w, fc[k].omega, "%.5g");
        char out[600];
        snprintf(out, sizeof out, "%s", fc[k].outcome);
        for (char *p = out; *p; p++)
            if (*p == ',' || *p == '"') *p = ';';
        fprintf(o.f, "%.6g,%s,%s,%s,%s,%s,%d,%s\n", fc[k].mach, a[0], a[1], a[2], a[3], w, fc[k].runs, out);
    }
    return out_close(&o);
}

static int write_plot(const char *dir, const char *results, const char *name, const fl_case *fc, int n)
{
    int any = 0;
    for (int k = 0; k < n; k++) any |= fc[k].status == 0;
    if (!any) return 0;
    char png[4096], tmp[4200], csv[4200], script[16000];
    app_path(csv, sizeof csv, dir, results);
    out_png_paths(dir, "flutter_boundary.png", png, sizeof png, tmp, sizeof tmp);
    snprintf(script, sizeof script,
             "set terminal pngcairo size 1000,750 font 'sans,14'\n"
             "set output '%s'\n"
             "set datafile separator ','\n"
             "set datafile missing 'nan'\n"
             "set grid\nset key top right\n"
             "set title \"%s: flutter boundary (time-domain Euler runs)\" noenhanced\n"
             "set xlabel 'Mach number'\n"
             "set ylabel 'U_f = U_{/Symbol \\245}/(b {/Symbol w}_{/Symbol a})'\n"
             "set offsets graph 0.05, graph 0.05, graph 0.1, graph 0.1\n"
             "plot '%s' skip 1 using 1:2 with linespoints lw 2 pt 7 lc rgb '#c03020' title 'U_f (midpoint)', \\\n"
             "     '%s' skip 1 using 1:2:3:4 with yerrorbars lc rgb '#3060a0' title 'stable / unstable runs'\n",
             tmp, name, csv, csv);
    return app_gnuplot(script, tmp, png);
}


int cmd_flutter(const app_options *o)
{
    int rank = 0, size = 1;
    if (fmpi_start(&rank, &size) != 0) return 1;
    if (o->merge && size > 1) {
        /* a merge runs nothing: rank 0 alone */
        if (rank > 0) {
            fmpi_stop();
            return 0;
        }
        size = 1;
    }
    if (rank > 0) return fl_worker(o, rank);
    int rc = 1, released = size <= 1;
    fl_ctx x;
    memset(&x, 0, sizeof x);
    x.o = o;
    x.flow_k = -1;
    progress_init(&x.prog, 0);
    fl_case fc[MAX_MACHS];
    memset(fc, 0, sizeof fc);
    double machs[MAX_MACHS];
    int n_mach = 0, n_all = 0;
    char dir[4096], results[4096], results_name[4200];
    aeroserv_case *c = app_load_case(o);
    if (!c) goto out;
    x.c = c;
    if (ol_config_read(c, &x.cfg) != 0) goto out;
    if (fl_parse_machs(c, machs, &n_mach) != 0) goto out;
    n_all = n_mach;
    fl_shard_machs(o, machs, &n_mach);
    x.machs = machs;
    x.n_mach = n_mach;
    const double u_low = app_real(c, "flutter", "u_low"), u_high = app_real(c, "flutter", "u_high");
    const double tol = app_real(c, "flutter", "tolerance");
    x.periods = app_real(c, "flutter", "periods");
    if (!(u_high > u_low)) {
        char origin[1024], why[1200];
        app_key_origin(c, "flutter", "u_low", origin, sizeof origin);
        snprintf(why, sizeof why, "must be below [flutter] u_high = %g", u_high);
        app_error("%s: %s", origin, why);
        goto out;
    }
    snprintf(results, sizeof results, "%s", app_string(c, "flutter", "results"));
    if (!results[0] || strchr(results, '/')) {
        char origin[1024];
        app_key_origin(c, "flutter", "results", origin, sizeof origin);
        app_error("%s: expected a file name (written in the output directory)", origin);
        goto out;
    }
    if (n_mach == 0) {
        if (!o->quiet)
            printf("aeroserv flutter: shard %d/%d: none of the %d Mach number(s) is this shard's; nothing to do\n",
                   o->shard_i, o->shard_n, n_all);
        rc = 0;
        goto out;
    }
    /* the section's own checks, once, before any run */
    {
        aeroserv_structure *chk = ol_create_structure(c, &x.cfg, machs[0], u_low, NULL, 0);
        if (!chk) goto out;
        aeroserv_structure_destroy(chk);
    }
    if (app_output_dir(c, dir, sizeof dir) != 0) goto out;
    if (make_signature(&x) != 0) goto out;
    char runs_name[256];
    snprintf(results_name, sizeof results_name, "%s", results);
    snprintf(runs_name, sizeof runs_name, "%s", RUNS_FILE);
    if (o->shard_n > 0) {
        /* a shard appends to its own files only; it reuses flutter_runs.csv, read-only */
        char main_runs[4200];
        int nh = 0, nn = 0;
        app_path(main_runs, sizeof main_runs, dir, RUNS_FILE);
        if (fl_runs_read(&x, main_runs, &nh, &nn) != 0) goto out;
        fl_shard_name(results_name, sizeof results_name, results, o->shard_i, o->shard_n);
        fl_shard_name(runs_name, sizeof runs_name, RUNS_FILE, o->shard_i, o->shard_n);
    }
    if (o->merge) {
        if (fl_merge_shards(dir, o->quiet) != 0) goto out;
        x.merge_only = 1;
    }
    if (fl_runs_open(&x, dir, runs_name) != 0) goto out;
    x.mesh = app_build_mesh(c);
    if (!x.mesh) goto out;
    x.def = ol_create_deformer(c, x.mesh);
    if (!x.def) goto out;
    aeroserv_mesh_counts nc;
    aeroserv_mesh_get_counts(x.mesh, &nc);
    x.n = nc.n_nodes;
    const char *name = app_string(c, "case", "name");
    const double mu = x.cfg.sp.mu;
    if (!o->quiet) {
        printf("aeroserv flutter: %s: %d Mach number(s), %g <= U <= %g, tolerance %g, %g periods per run "
               "(inputs %s; %zu earlier run(s) in %s)\n",
               name, n_mach, u_low, u_high, tol, x.periods, x.sig, x.n_done, RUNS_FILE);
        if (o->shard_n > 0)
            printf("  shard %d/%d: Mach indices k %% %d = %d of %d; writing %s, %s\n", o->shard_i, o->shard_n,
                   o->shard_n, o->shard_i - 1, n_all, results_name, runs_name);
        if (size > 1) printf("  spread over %d MPI ranks (rank 0 writes the files)\n", size);
    }
    progress_init(&x.prog, progress_wanted(c, o->quiet));
    int failed = 0;
    if (size > 1) {
        failed = fl_master_run(&x, fc, machs, n_mach, u_low, u_high, tol, dir, results_name, mu, size);
        if (failed < 0) goto out;
        released = 1;
    } else {
        for (int k = 0; k < n_mach; k++) {
            fc[k].mach = machs[k];
            if (search(&x, k, &fc[k], u_low, u_high, tol) != 0) goto out;
            free(x.cache[k]);
            x.cache[k] = NULL;
            if (fc[k].status < 0) {
                failed++;
                app_error("M = %g: %s", machs[k], fc[k].outcome);
            }
            if (fl_write_results(dir, results_name, fc, k + 1, mu) != 0) goto out;
        }
    }
    progress_clear(&x.prog);
    if (!o->quiet) {
        printf("  flutter boundary (U_f = midpoint of the last stable and unstable runs):\n");
        printf("  %6s %10s %10s %10s %12s %10s %5s  %s\n", "Mach", "U_f", "U_stable", "U_unstab.", "U_f/sqrt(mu)",
               "omega/w_a", "runs", "outcome");
        for (int k = 0; k < n_mach; k++)
            printf("  %6g %10.5g %10.5g %10.5g %12.5g %10.4g %5d  %s%s\n", fc[k].mach, fc[k].u_flutter,
                   fc[k].u_stable, fc[k].u_unstable, fc[k].u_flutter / sqrt(mu), fc[k].omega, fc[k].runs,
                   fc[k].outcome, fc[k].resumed ? " (resumed runs included)" : "");
        printf("  results in     %s/%s, %s\n", dir, results_name, runs_name);
    }
    int png = 1;
    aeroserv_case_get_bool(c, "output", "png", &png);
    /* a shard's table is a part: the plot comes with --merge */
    if (png && !o->no_png && o->shard_n <= 0 && write_plot(dir, results, name, fc, n_mach) < 0) goto out;
    rc = failed ? 1 : 0;
out:
    if (!released) {
        /* the workers wait for rank 0's verdict on the case */
        int go = rc == 0 ? 2 : 0;
        fmpi_bcast_int(&go);
    }
    progress_clear(&x.prog);
    if (x.runs) fclose(x.runs);
    free(x.done);
    for (int k = 0; k < MAX_MACHS; k++) free(x.cache[k]);
    aeroserv_flow_destroy(x.flow);
    aeroserv_deformer_destroy(x.def);
    aeroserv_mesh_destroy(x.mesh);
    aeroserv_case_destroy(c);
    fflush(stdout);
    fmpi_stop();
    return rc;
}


/* aeroserv flutter: the flutter boundary U_f(M) in the time domain, as the paper found its
 * Fig. 10: for each Mach number, open-loop runs bracket the reduced velocity and shrink the bracket (false position on the damping ratio, else bisection);
 * every finished run is appended to flutter_runs.csv, so an interrupted search resumes.
 * Under mpirun the runs are spread over the ranks one at a time (a work queue held by
 * rank 0, which runs too); --shard i/n does every n-th Mach number, --merge joins the shards. */
#include <dirent.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app.h"
#include "flutter_mpi.h"
#include "openloop.h"
#include "outputs.h"
#include "progress.h"

#define MAX_MACHS 64
#define MAX_BISECT 60
#define RUNS_FILE "flutter_runs.csv"

/* One finished run, as stored in flutter_runs.csv. */
typedef struct fl_run {
    char mach[32], u[32];          /* "%.17g" of the inputs: the resume key with the signature */
    int unstable;                  /* 0 stable, 1 unstable, -1 failed */
    int earlier;                   /* read from a runs file at the start (a resumed run) */
    char outcome[16];              /* decaying, flutter, lco, divergence, neutral, unknown, failed */
    double zeta, omega, lco;       /* identification of the pitch response */
    long steps;
    char msg[512];
} fl_run;

typedef struct fl_ctx {
    aeroserv_case *c;
    const app_options *o;
    ol_config cfg;
    aeroserv_mesh *mesh;
    aeroserv_deformer *def;
    aeroserv_flow *flow;           /* of Mach index flow_k, created afresh on each change */
    int flow_k;
    const double *machs;           /* the sweep's Mach numbers (this shard's) */
    int n_mach;
    double *cache[MAX_MACHS];      /* 4 n each: the steady state of Mach index k, once computed */
    size_t n;
    double periods;
    char sig[20];                  /* signature of the inputs other than Mach and U */
    fl_run *done;                  /* runs read from flutter_runs.csv or finished since */
    size_t n_done, cap_done;
    FILE *runs;                    /* flutter_runs.csv (or the shard's), appended */
    char runs_path[4200];
    progress prog;
    double mach;                   /* of the run in progress (progress line) */
    double u;
    int run_no;
    double t_run;
    int worker;                    /* an MPI rank > 0: lines, runs and steady states go to rank 0 */
    int rank;
    struct fl_master *master;      /* rank 0 of several: the work queue */
    int merge_only;                /* --merge: every run must be in the files */
} fl_ctx;

/* Messages between the MPI ranks (flutter_mpi.h). The work is one run, (Mach index, U):
 * a worker sends FL_TAG_READY once set up (or FL_TAG_SETUP_FAILED), then rank 0 answers
 * with FL_TAG_WORK (a run, with the steady state of its Mach number when rank 0 has it and
 * the worker has not) or FL_TAG_STOP. A worker sends the steady state it computes
 * (FL_TAG_STEADY, before the run), the finished run (FL_TAG_RUN) and each line for
 * standard output (FL_TAG_TEXT). */
enum { FL_TAG_TEXT = 1, FL_TAG_READY, FL_TAG_SETUP_FAILED, FL_TAG_WORK, FL_TAG_STOP, FL_TAG_STEADY, FL_TAG_RUN };

typedef struct fl_work_msg {
    int k;                         /* Mach index */
    int has_state;                 /* 4 n doubles follow: the steady state at that Mach number */
    uint64_t finished;             /* Mach indices finished: their steady states can go */
    double u;
} fl_work_msg;

typedef struct fl_run_msg {
    int k;
    fl_run r;
} fl_run_msg;

/* A line for standard output: printed, or on an MPI worker sent to rank 0, which prints. */
static void fl_say(fl_ctx *x, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;
static void fl_say(fl_ctx *x, const char *fmt, ...)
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

/* ---- flutter_runs.csv ------------------------------------------------------------------- */

static const char RUNS_HEADER[] = "signature,mach,u,outcome,unstable,zeta,omega_ratio,lco_amplitude_deg,steps,message";

static int add_done(fl_ctx *x, const fl_run *r)
{
    if (x->n_done == x->cap_done) {
        size_t cap = x->cap_done ? 2 * x->cap_done : 64;
        fl_run *p = realloc(x->done, cap * sizeof *p);
        if (!p) return -1;
        x->done = p;
        x->cap_done = cap;
    }
    x->done[x->n_done++] = *r;
    return 0;
}

/* Read the runs of this signature from a runs file (if it exists). */
static int read_runs(fl_ctx *x, const char *path, int *need_header, int *need_newline)
{
    FILE *f = fopen(path, "r");
    if (f) {
        char line[4096];
        while (fgets(line, sizeof line, f)) {
            size_t len = strlen(line);
            *need_header = 0;
            if (len == 0 || line[len - 1] != '\n') {
                *need_newline = 1; /* a line cut by a crash: ignored */
                continue;
            }
            line[len - 1] = '\0';
            if (strncmp(line, "signature,", 10) == 0) continue;
            char *field[10];
            int nf = 0;
            char *p = line;
            field[nf++] = p;
            while (nf < 10 && (p = strchr(p, ',')) != NULL) {
                *p++ = '\0';
                field[nf++] = p;
            }
            if (nf < 10 || strcmp(field[0], x->sig) != 0) continue;
            fl_run r;
            memset(&r, 0, sizeof r);
            snprintf(r.mach, sizeof r.mach, "%s", field[1]);
            snprintf(r.u, sizeof r.u, "%s", field[2]);
            snprintf(r.outcome, sizeof r.outcome, "%s", field[3]);
            r.unstable = atoi(field[4]);
            r.zeta = strtod(field[5], NULL);
            r.omega = strtod(field[6], NULL);
            r.lco = strtod(field[7], NULL);
            r.steps = strtol(field[8], NULL, 10);
            snprintf(r.msg, sizeof r.msg, "%s", field[9]);
            r.earlier = 1;
            if (r.unstable < -1 || r.unstable > 1) continue;
            if (add_done(x, &r) != 0) {
                fclose(f);
                app_error("out of memory");
                return -1;
            }
        }
        fclose(f);
    }
    return 0;
}

/* Read the runs of this signature from dir/name; open it for appending. */
static int open_runs(fl_ctx *x, const char *dir, const char *name)
{
    app_path(x->runs_path, sizeof x->runs_path, dir, name);
    int need_header = 1, need_newline = 0;
    if (read_runs(x, x->runs_path, &need_header, &need_newline) != 0) return -1;
    x->runs = fopen(x->runs_path, "a");
    if (!x->runs) {
        app_error("%s: cannot write: %s", x->runs_path, strerror(errno));
        return -1;
    }
    if (need_newline) fputc('\n', x->runs);
    if (need_header) fprintf(x->runs, "%s\n", RUNS_HEADER);
    if (fflush(x->runs) != 0 || fsync(fileno(x->runs)) != 0) {
        app_error("%s: cannot write: %s", x->runs_path, strerror(errno));
        return -1;
    }
    return 0;
}

static int append_run(fl_ctx *x, const fl_run *r)
{
    char msg[512];
    snprintf(msg, sizeof msg, "%s", r->msg);
    for (char *p = msg; *p; p++)
        if (*p == ',' || *p == '\n' || *p == '\r' || *p == '"') *p = ';';
    fprintf(x->runs, "%s,%s,%s,%s,%d,%.8g,%.8g,%.8g,%ld,%s\n", x->sig, r->mach, r->u, r->outcome, r->unstable, r->zeta,
            r->omega, r->lco, r->steps, msg);
    if (fflush(x->runs) != 0 || fsync(fileno(x->runs)) != 0) {
        app_error("%s: cannot write: %s", x->runs_path, strerror(errno));
        return -1;
    }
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

static void master_poll(fl_ctx *x, int blocking);

static int flutter_step(void *user, const ol_run *r, long step)
{
    fl_ctx *x = user;
    if (x->master) master_poll(x, 0); /* rank 0 serves the other ranks between its steps */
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

static void master_have_steady(fl_ctx *x, int k);
static void master_tick(void *user);

/* Bytes of one steady state (rho, rho u, rho v, rho E at every node). */
static size_t state_bytes(const fl_ctx *x)
{
    return 4 * x->n * sizeof(double);
}

/* Keep a copy of the steady state of Mach index k received from another rank (unless one
 * is kept already). Returns -1 when out of memory. */
static int keep_state(fl_ctx *x, int k, const void *src)
{
    if (x->cache[k]) return 0;
    x->cache[k] = malloc(state_bytes(x));
    if (!x->cache[k]) return -1;
    memcpy(x->cache[k], src, state_bytes(x));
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
                                 x->master ? master_tick : NULL, x);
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
    const size_t bytes = state_bytes(x);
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
    if (x->master) master_have_steady(x, k);
    *state = w;
    return 0;
}

/* The run at (M, U) in the done list (read from the runs files or finished since). */
static int find_done(const fl_ctx *x, double mach, double u, fl_run *out)
{
    char ms[32], us[32];
    snprintf(ms, sizeof ms, "%.17g", mach);
    snprintf(us, sizeof us, "%.17g", u);
    for (size_t i = 0; i < x->n_done; i++) {
        if (strcmp(x->done[i].mach, ms) == 0 && strcmp(x->done[i].u, us) == 0) {
            if (out) *out = x->done[i];
            return 1;
        }
    }
    return 0;
}

/* One run at (machs[k], U), or its record from the done list. On rank 0 the run is
 * appended to flutter_runs.csv and the done list; a worker sends it to rank 0 instead.
 * Returns 0 (out filled) or -1 on an error that stops the whole sweep (writing
 * flutter_runs.csv, out of memory). */
static int run_at(fl_ctx *x, int k, double u, fl_run *out)
{
    const double mach = x->machs[k];
    if (find_done(x, mach, u, out)) return 0;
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
    if (append_run(x, &r) != 0) return -1;
    if (add_done(x, &r) != 0) {
        app_error("out of memory");
        return -1;
    }
    return 0;
}

/* ---- the search ---------------------------------------------------------------------------- */

typedef struct fl_case {
    double mach;
    double u_stable, u_unstable, u_flutter, omega;
    int runs, resumed;
    int status;                 /* 0 bracketed, 1 no flutter in range, -1 failed */
    char outcome[600];
} fl_case;

/* The search of one Mach number is the library's (aeroserv_flutter_search, flutter.h), fed
 * one run at a time, so that one process runs it straight through and rank 0 of several
 * interleaves the runs of all the Mach numbers (each search's sequence of runs is the same
 * either way). This keeps the program's texts and its Mach-number record beside it. */
enum { FS_LOW, FS_HIGH, FS_REFINE, FS_DONE };

typedef struct fl_search {
    fl_case *fc;
    aeroserv_flutter_search *h;
    double u_low, u_high, tol;
    fl_run r_low;                  /* the u_low run (its outcome, for the "no flutter" text) */
} fl_search;

static int fs_phase(const fl_search *s)
{
    double u = 0;
    if (!aeroserv_flutter_search_next(s->h, &u)) return FS_DONE;
    if (aeroserv_flutter_search_is_refining(s->h)) return FS_REFINE;
    return u == s->u_low ? FS_LOW : FS_HIGH;
}

static double fs_next_u(const fl_search *s)
{
    double u = NAN;
    aeroserv_flutter_search_next(s->h, &u);
    return u;
}

/* refinements left: log2 of the bracket's width over the tolerance */
static double fs_remaining(const fl_search *s)
{
    aeroserv_flutter_result res;
    res.struct_size = sizeof res;
    aeroserv_flutter_search_get_result(s->h, &res);
    return log2(fmax((res.u_unstable - res.u_stable) / res.u_stable / s->tol, 1.0));
}

static void search_begin(fl_search *s, fl_case *fc, double u_low, double u_high, double tol)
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

static void search_end(fl_search *s)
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
static void search_feed(fl_ctx *x, fl_search *s, const fl_run *r)
{
    fl_case *fc = s->fc;
    const double u = fs_next_u(s);
    const int was_low = fs_phase(s) == FS_LOW;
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
 * sweep (see run_at). */
static int search(fl_ctx *x, int k, fl_case *fc, double u_low, double u_high, double tol)
{
    fl_search s;
    search_begin(&s, fc, u_low, u_high, tol);
    while (fs_phase(&s) != FS_DONE) {
        fl_run r;
        if (run_at(x, k, fs_next_u(&s), &r) != 0) {
            search_end(&s);
            return -1;
        }
        search_feed(x, &s, &r);
    }
    search_end(&s);
    return 0;
}

static int parse_machs(const aeroserv_case *c, double *m, int *n)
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

static int write_results(const char *dir, const char *name, const fl_case *fc, int n, double mu)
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

/* ---- shards: every n-th Mach number, and their merge ------------------------------------- */

/* Keep the Mach numbers of shard i/n (indices k with k % n == i - 1). */
static void shard_machs(const app_options *o, double *machs, int *n)
{
    if (o->shard_n <= 0) return;
    int m = 0;
    for (int k = 0; k < *n; k++)
        if (k % o->shard_n == o->shard_i - 1) machs[m++] = machs[k];
    *n = m;
}

/* name.csv -> name.shard<i>of<n>.csv (name -> name.shard<i>of<n> without .csv). */
static void shard_name(char *buf, size_t size, const char *name, int i, int n)
{
    size_t len = strlen(name);
    int csv = len > 4 && strcmp(name + len - 4, ".csv") == 0;
    snprintf(buf, size, "%.*s.shard%dof%d%s", (int)(csv ? len - 4 : len), name, i, n, csv ? ".csv" : "");
}

typedef struct fl_keys {
    char **k;
    size_t n, cap;
} fl_keys;

static int keys_has(const fl_keys *ks, const char *key)
{
    for (size_t i = 0; i < ks->n; i++)
        if (strcmp(ks->k[i], key) == 0) return 1;
    return 0;
}

static int keys_add(fl_keys *ks, const char *key)
{
    if (ks->n == ks->cap) {
        size_t cap = ks->cap ? 2 * ks->cap : 256;
        char **p = realloc(ks->k, cap * sizeof *p);
        if (!p) return -1;
        ks->k = p;
        ks->cap = cap;
    }
    size_t len = strlen(key);
    char *s = malloc(len + 1);
    if (!s) return -1;
    memcpy(s, key, len + 1);
    ks->k[ks->n++] = s;
    return 0;
}

/* The resume key of a complete runs-file line: "signature,mach,u"; 0 when the line is none. */
static int line_key(const char *line, char *key, size_t size)
{
    size_t len = strlen(line);
    if (len == 0 || line[len - 1] != '\n' || strncmp(line, "signature,", 10) == 0) return 0;
    const char *p = line;
    for (int c = 0; c < 3; c++) {
        p = strchr(p, ',');
        if (!p) return 0;
        p++;
    }
    if ((size_t)(p - line) >= size) return 0;
    snprintf(key, size, "%.*s", (int)(p - line - 1), line);
    return 1;
}

typedef struct fl_shard_file {
    int i, n;
    char name[256];
} fl_shard_file;

static int shard_cmp(const void *a, const void *b)
{
    const fl_shard_file *p = a, *q = b;
    if (p->n != q->n) return p->n < q->n ? -1 : 1;
    return p->i < q->i ? -1 : p->i > q->i;
}

/* --merge: append to dir/flutter_runs.csv every line of the shard run files
 * (flutter_runs.shard<i>of<n>.csv) whose signature, Mach number and U it lacks. 0 on success. */
static int merge_shards(const char *dir, int quiet)
{
    enum { MAX_SHARD_FILES = 4096 };
    fl_shard_file *sf = malloc(MAX_SHARD_FILES * sizeof *sf);
    fl_keys ks = {NULL, 0, 0};
    FILE *out = NULL;
    int rc = -1, n_files = 0;
    long added = 0;
    char path[4200], line[4096], key[512];
    DIR *d = opendir(dir);
    if (!sf || !d) {
        app_error("%s: %s", dir, sf ? strerror(errno) : "out of memory");
        goto done;
    }
    struct dirent *e;
    while ((e = readdir(d)) != NULL) {
        int i = 0, n = 0, len = 0;
        if (sscanf(e->d_name, "flutter_runs.shard%dof%d.csv%n", &i, &n, &len) != 2 || len == 0 ||
            (size_t)len != strlen(e->d_name) || i < 1 || i > n || strlen(e->d_name) >= sizeof sf[0].name)
            continue;
        if (n_files == MAX_SHARD_FILES) {
            app_error("%s: more than %d shard run files", dir, MAX_SHARD_FILES);
            goto done;
        }
        sf[n_files].i = i;
        sf[n_files].n = n;
        snprintf(sf[n_files].name, sizeof sf[0].name, "%s", e->d_name);
        n_files++;
    }
    if (n_files == 0) {
        app_error("%s: no shard run files (flutter_runs.shard<i>of<n>.csv) to merge", dir);
        goto done;
    }
    qsort(sf, (size_t)n_files, sizeof *sf, shard_cmp);
    app_path(path, sizeof path, dir, RUNS_FILE);
    int need_header = 1, need_newline = 0;
    FILE *f = fopen(path, "r");
    if (f) {
        while (fgets(line, sizeof line, f)) {
            size_t len = strlen(line);
            need_header = 0;
            need_newline = len == 0 || line[len - 1] != '\n';
            if (line_key(line, key, sizeof key) && !keys_has(&ks, key) && keys_add(&ks, key) != 0) {
                fclose(f);
                app_error("out of memory");
                goto done;
            }
        }
        fclose(f);
    }
    out = fopen(path, "a");
    if (!out) {
        app_error("%s: cannot write: %s", path, strerror(errno));
        goto done;
    }
    if (need_newline) fputc('\n', out);
    if (need_header) fprintf(out, "%s\n", RUNS_HEADER);
    for (int s = 0; s < n_files; s++) {
        char sp[4200];
        app_path(sp, sizeof sp, dir, sf[s].name);
        f = fopen(sp, "r");
        if (!f) {
            app_error("%s: cannot read: %s", sp, strerror(errno));
            goto done;
        }
        while (fgets(line, sizeof line, f)) {
            if (!line_key(line, key, sizeof key) || keys_has(&ks, key)) continue;
            if (keys_add(&ks, key) != 0) {
                fclose(f);
                app_error("out of memory");
                goto done;
            }
            fputs(line, out);
            added++;
        }
        fclose(f);
    }
    if (fflush(out) != 0 || fsync(fileno(out)) != 0) {
        app_error("%s: cannot write: %s", path, strerror(errno));
        goto done;
    }
    if (!quiet)
        printf("aeroserv flutter: merged %ld new run(s) from %d shard run file(s) into %s\n", added, n_files, path);
    rc = 0;
done:
    if (out && fclose(out) != 0 && rc == 0) {
        app_error("%s: cannot write: %s", path, strerror(errno));
        rc = -1;
    }
    if (d) closedir(d);
    for (size_t i = 0; i < ks.n; i++) free(ks.k[i]);
    free(ks.k);
    free(sf);
    return rc;
}

/* ---- MPI sweep: rank 0 hands out single runs as ranks become free, and runs some too ----- */

enum { RS_WAIT, RS_IDLE, RS_BUSY, RS_GONE };

typedef struct fl_rank {
    int state;                     /* RS_WAIT, RS_IDLE, RS_BUSY, RS_GONE */
    int k;                         /* the run in flight (RS_BUSY): Mach index and U */
    double u;
    uint64_t holds;                /* a worker's: the Mach indices whose steady state it keeps */
} fl_rank;

typedef struct fl_master {
    int size;                      /* ranks */
    int n_mach;
    fl_case *fc;
    fl_search *s;                  /* n_mach searches */
    int finished[MAX_MACHS];
    int begun[MAX_MACHS];          /* a run of the search was handed out (or resumed) */
    int open;                      /* searches begun and not finished */
    int max_open;                  /* searches begun at a time (bounds the steady states kept) */
    int reported;                  /* workers that said ready or could not set up */
    int failed;                    /* failed Mach numbers */
    fl_rank *rk;                   /* per rank */
    int computing[MAX_MACHS];      /* 1 + the rank computing that steady state; 0: none */
    int dirty;                     /* a steady state came: hand out work again */
    const char *dir, *results;
    double mu;
} fl_master;

/* A fatal error of rank 0 during a sweep (writing flutter_runs.csv): stop every rank. */
static void master_fatal(fl_ctx *x)
{
    progress_clear(&x->prog);
    fflush(stdout);
    app_error("stopping all MPI ranks");
    fmpi_abort(1);
}

/* Rank 0 serves the other ranks during its own steady starts. */
static void master_tick(void *user)
{
    master_poll(user, 0);
}

/* Rank 0 has computed the steady state of Mach index k itself. */
static void master_have_steady(fl_ctx *x, int k)
{
    fl_master *m = x->master;
    if (m->computing[k] == 1) m->computing[k] = 0;
    m->dirty = 1;
}

static int master_in_flight(const fl_master *m, int k, double u)
{
    for (int r = 0; r < m->size; r++)
        if (m->rk[r].state == RS_BUSY && m->rk[r].k == k && m->rk[r].u == u) return 1;
    return 0;
}

/* The next run for rank r: among the runs that no rank is doing, that of the search with
 * the most runs still to do (the longest chain first: a search not begun yet counts most,
 * then one still bracketing; a refinement ~log2(bracket / tolerance)); u_high of a search
 * waiting for its u_low is taken speculatively (needed unless u_low is unstable) after the
 * needed runs of equal rank. A run whose Mach number's steady state another rank is
 * computing waits for it (waiting is never longer than computing it again). Returns 1
 * with (k, u), 0 when there is nothing for r now. */
static int master_pick(const fl_ctx *x, int r, int *k_out, double *u_out)
{
    const fl_master *m = x->master;
    int first_new = 0; /* searches begin in the order of [flutter] machs */
    while (first_new < m->n_mach && (m->begun[first_new] || m->finished[first_new])) first_new++;
    int found = 0, best_spec = 0, best_k = 0;
    double best_rem = 0, best_u = 0;
    for (int k = 0; k < m->n_mach; k++) {
        const fl_search *s = &m->s[k];
        if (m->finished[k]) continue;
        const int begun = m->begun[k];
        if (!begun && (m->open >= m->max_open || k != first_new)) continue;
        if (x->cfg.start_steady && !x->cache[k] && m->computing[k] && m->computing[k] != r + 1) continue;
        const int phase = fs_phase(s);
        for (int spec = 0; spec <= 1; spec++) {
            double u;
            if (!spec) {
                u = fs_next_u(s);
            } else if (begun && phase == FS_LOW) {
                u = s->u_high;
            } else {
                break;
            }
            if (master_in_flight(m, k, u) || (spec && find_done(x, m->fc[k].mach, u, NULL))) continue;
            double rem;
            if (!begun)
                rem = 1e9;
            else if (phase == FS_LOW || phase == FS_HIGH)
                rem = 1e8;
            else
                rem = fs_remaining(s);
            const int better = !found || rem > best_rem || (rem == best_rem && spec < best_spec);
            if (better) {
                found = 1;
                best_rem = rem;
                best_spec = spec;
                best_k = k;
                best_u = u;
            }
        }
    }
    if (!found) return 0;
    *k_out = best_k;
    *u_out = best_u;
    return 1;
}

static void master_begin(fl_master *m, int k)
{
    if (m->begun[k]) return;
    m->begun[k] = 1;
    m->open++;
}

/* Rank r takes the run (k, u): book it (begin the search if it was not). */
static void master_book(fl_ctx *x, int r, int k, double u)
{
    fl_master *m = x->master;
    master_begin(m, k);
    m->rk[r].state = RS_BUSY;
    m->rk[r].k = k;
    m->rk[r].u = u;
    if (x->cfg.start_steady && !x->cache[k] && !m->computing[k]) m->computing[k] = r + 1;
}

/* Send the run (k, u) to worker r, with the steady state when r does not have it. */
static void master_send_work(fl_ctx *x, int r, int k, double u)
{
    fl_master *m = x->master;
    const uint64_t bit = (uint64_t)1 << k;
    fl_work_msg w;
    memset(&w, 0, sizeof w);
    w.k = k;
    w.u = u;
    for (int j = 0; j < m->n_mach; j++)
        if (m->finished[j]) w.finished |= (uint64_t)1 << j;
    m->rk[r].holds &= ~w.finished;
    w.has_state = x->cfg.start_steady && x->cache[k] && !(m->rk[r].holds & bit);
    size_t len = sizeof w + (w.has_state ? state_bytes(x) : 0);
    unsigned char *buf = malloc(len);
    if (!buf) {
        app_error("out of memory");
        master_fatal(x);
        return;
    }
    memcpy(buf, &w, sizeof w);
    if (w.has_state) {
        memcpy(buf + sizeof w, x->cache[k], state_bytes(x));
        m->rk[r].holds |= bit;
    }
    master_book(x, r, k, u);
    fmpi_send(r, FL_TAG_WORK, buf, len);
    free(buf);
}

/* Give every idle worker a run, while there are runs to give. */
static void master_dispatch(fl_ctx *x)
{
    fl_master *m = x->master;
    m->dirty = 0;
    for (int r = 1; r < m->size; r++) {
        int k;
        double u;
        if (m->rk[r].state == RS_IDLE && master_pick(x, r, &k, &u)) master_send_work(x, r, k, u);
    }
}

/* Mach index k is finished: report a failure; rewrite the table of the finished Mach
 * numbers, in the order of [flutter] machs; drop its steady state. */
static void master_finished(fl_ctx *x, int k)
{
    fl_master *m = x->master;
    m->finished[k] = 1;
    m->open--;
    free(x->cache[k]);
    x->cache[k] = NULL;
    if (m->fc[k].status < 0) {
        m->failed++;
        progress_clear(&x->prog);
        fflush(stdout);
        app_error("M = %g: %s", m->fc[k].mach, m->fc[k].outcome);
    }
    fl_case done[MAX_MACHS];
    int n = 0;
    for (int i = 0; i < m->n_mach; i++)
        if (m->finished[i]) done[n++] = m->fc[i];
    if (write_results(m->dir, m->results, done, n, m->mu) != 0) master_fatal(x);
}

/* Feed every begun search the runs it needs that are done; close the finished ones; hand
 * out the work that this makes. */
static void master_advance(fl_ctx *x)
{
    fl_master *m = x->master;
    for (int k = 0; k < m->n_mach; k++) {
        if (m->finished[k]) continue;
        fl_search *s = &m->s[k];
        fl_run r;
        if (!m->begun[k]) {
            if (!find_done(x, m->fc[k].mach, fs_next_u(s), NULL)) continue;
            master_begin(m, k); /* resumed */
        }
        while (fs_phase(s) != FS_DONE && find_done(x, m->fc[k].mach, fs_next_u(s), &r)) search_feed(x, s, &r);
        if (fs_phase(s) == FS_DONE) master_finished(x, k);
    }
    master_dispatch(x);
}

/* Handle the messages of the workers: wait for one when blocking, then take whatever else
 * is pending. Called between the steps of rank 0's own runs. */
static void master_poll(fl_ctx *x, int blocking)
{
    fl_master *m = x->master;
    for (;;) {
        int src = 0, tag = 0;
        void *buf = NULL;
        size_t len = 0;
        int got = fmpi_recv(blocking, &src, &tag, &buf, &len);
        if (got == 0) break;
        if (got < 0) {
            app_error("out of memory");
            master_fatal(x);
        }
        blocking = 0;
        if (src <= 0 || src >= m->size) {
            app_error("MPI rank %d: unexpected message", src);
            master_fatal(x);
        }
        if (tag == FL_TAG_TEXT && len > 0) {
            ((char *)buf)[len - 1] = '\0';
            progress_clear(&x->prog);
            fputs(buf, stdout);
        } else if ((tag == FL_TAG_READY || tag == FL_TAG_SETUP_FAILED) && m->rk[src].state == RS_WAIT) {
            m->reported++;
            m->rk[src].state = tag == FL_TAG_READY ? RS_IDLE : RS_GONE;
            m->dirty = 1;
        } else if (tag == FL_TAG_STEADY && len == sizeof(double) + state_bytes(x)) {
            int k = -1;
            memcpy(&k, buf, sizeof k);
            if (k < 0 || k >= m->n_mach) {
                app_error("MPI rank %d: steady state of an unknown Mach index %d", src, k);
                master_fatal(x);
            }
            if (!m->finished[k] && keep_state(x, k, (unsigned char *)buf + sizeof(double)) != 0) {
                app_error("out of memory");
                master_fatal(x);
            }
            m->rk[src].holds |= (uint64_t)1 << k;
            if (m->computing[k] == src + 1) m->computing[k] = 0;
            m->dirty = 1;
        } else if (tag == FL_TAG_RUN && len == sizeof(fl_run_msg) && m->rk[src].state == RS_BUSY) {
            fl_run_msg rm;
            memcpy(&rm, buf, sizeof rm);
            if (rm.k != m->rk[src].k) {
                app_error("MPI rank %d: a run of Mach index %d, not of the one it was given", src, rm.k);
                master_fatal(x);
            }
            rm.r.earlier = 0;
            if (append_run(x, &rm.r) != 0) master_fatal(x);
            if (add_done(x, &rm.r) != 0) {
                app_error("out of memory");
                master_fatal(x);
            }
            m->rk[src].state = RS_IDLE;
            if (m->computing[rm.k] == src + 1) m->computing[rm.k] = 0; /* its steady start failed */
            free(buf);
            master_advance(x);
            continue;
        } else {
            app_error("MPI rank %d: unexpected message (tag %d, %zu bytes)", src, tag, len);
            master_fatal(x);
        }
        free(buf);
    }
    if (m->dirty) master_dispatch(x);
}

/* Rank 0 of several: hand runs to the workers as they become free and take one itself
 * whenever one is left, serving the workers between its steps; finally wait for the
 * workers' last runs. Returns the failed Mach numbers. */
static int master_sweep(fl_ctx *x)
{
    fl_master *m = x->master;
    master_advance(x); /* searches resumed from flutter_runs.csv */
    for (;;) {
        int k;
        double u;
        if (master_pick(x, 0, &k, &u)) {
            master_book(x, 0, k, u);
            fl_run r;
            if (run_at(x, k, u, &r) != 0) master_fatal(x);
            m->rk[0].state = RS_IDLE;
            if (m->computing[k] == 1) m->computing[k] = 0;
            master_advance(x);
            continue;
        }
        int busy = 0;
        for (int r = 1; r < m->size; r++) busy += m->rk[r].state == RS_BUSY;
        int left = 0;
        for (int j = 0; j < m->n_mach; j++) left += !m->finished[j];
        if (left == 0 && busy == 0 && m->reported == m->size - 1) break;
        master_poll(x, 1);
    }
    for (int r = 1; r < m->size; r++)
        if (m->rk[r].state == RS_IDLE) fmpi_send(r, FL_TAG_STOP, NULL, 0);
    return m->failed;
}

/* A worker: say ready, then do each run rank 0 gives until it says stop. */
static int worker_loop(fl_ctx *x)
{
    fmpi_send(0, FL_TAG_READY, NULL, 0);
    for (;;) {
        int src = 0, tag = 0;
        void *buf = NULL;
        size_t len = 0;
        if (fmpi_recv(1, &src, &tag, &buf, &len) < 0) {
            app_error("MPI rank %d: out of memory", x->rank);
            fmpi_abort(1);
        }
        if (tag == FL_TAG_STOP) {
            free(buf);
            return 0;
        }
        fl_work_msg w;
        memset(&w, 0, sizeof w);
        w.k = -1;
        if (tag == FL_TAG_WORK && len >= sizeof w) memcpy(&w, buf, sizeof w);
        const size_t want = sizeof w + (w.has_state ? state_bytes(x) : 0);
        if (w.k < 0 || w.k >= x->n_mach || len != want) {
            app_error("MPI rank %d: unexpected message (tag %d, %zu bytes)", x->rank, tag, len);
            fmpi_abort(1);
        }
        for (int j = 0; j < x->n_mach; j++)
            if (w.finished & ((uint64_t)1 << j)) {
                free(x->cache[j]);
                x->cache[j] = NULL;
            }
        if (w.has_state && keep_state(x, w.k, (unsigned char *)buf + sizeof w) != 0) {
            app_error("MPI rank %d: out of memory", x->rank);
            fmpi_abort(1);
        }
        free(buf);
        fl_run_msg rm;
        memset(&rm, 0, sizeof rm);
        rm.k = w.k;
        if (run_at(x, w.k, w.u, &rm.r) != 0) {
            app_error("MPI rank %d: out of memory", x->rank);
            fmpi_abort(1);
        }
        fmpi_send(0, FL_TAG_RUN, &rm, sizeof rm);
    }
}

/* An MPI rank > 0: once rank 0 has checked the case, the same set-up (mesh, deformer),
 * then worker_loop. Prints nothing on standard output. */
static int flutter_worker(const app_options *o, int rank)
{
    int go = 0;
    fmpi_bcast_int(&go); /* 1: sweep; 2: nothing to do; 0: rank 0 refused the case */
    if (go != 1) {
        fmpi_stop();
        return go == 2 ? 0 : 1;
    }
    int rc = 1;
    fl_ctx x;
    memset(&x, 0, sizeof x);
    x.o = o;
    x.worker = 1;
    x.rank = rank;
    x.flow_k = -1;
    progress_init(&x.prog, 0);
    double machs[MAX_MACHS];
    int n_mach = 0;
    x.c = app_load_case(o);
    if (!x.c || ol_config_read(x.c, &x.cfg) != 0 || parse_machs(x.c, machs, &n_mach) != 0) goto out;
    shard_machs(o, machs, &n_mach);
    x.machs = machs;
    x.n_mach = n_mach;
    x.periods = app_real(x.c, "flutter", "periods");
    x.mesh = app_build_mesh(x.c);
    if (!x.mesh) goto out;
    x.def = ol_create_deformer(x.c, x.mesh);
    if (!x.def) goto out;
    aeroserv_mesh_counts nc;
    aeroserv_mesh_get_counts(x.mesh, &nc);
    x.n = nc.n_nodes;
    rc = worker_loop(&x);
out:
    if (rc != 0) {
        /* rank 0 goes on without this rank */
        app_error("MPI rank %d: set-up failed; rank 0 goes on without it", rank);
        fmpi_send(0, FL_TAG_SETUP_FAILED, NULL, 0);
    }
    for (int k = 0; k < MAX_MACHS; k++) free(x.cache[k]);
    free(x.done);
    aeroserv_flow_destroy(x.flow);
    aeroserv_deformer_destroy(x.def);
    aeroserv_mesh_destroy(x.mesh);
    aeroserv_case_destroy(x.c);
    fmpi_stop();
    return rc;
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
    if (rank > 0) return flutter_worker(o, rank);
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
    if (parse_machs(c, machs, &n_mach) != 0) goto out;
    n_all = n_mach;
    shard_machs(o, machs, &n_mach);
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
        if (read_runs(&x, main_runs, &nh, &nn) != 0) goto out;
        shard_name(results_name, sizeof results_name, results, o->shard_i, o->shard_n);
        shard_name(runs_name, sizeof runs_name, RUNS_FILE, o->shard_i, o->shard_n);
    }
    if (o->merge) {
        if (merge_shards(dir, o->quiet) != 0) goto out;
        x.merge_only = 1;
    }
    if (open_runs(&x, dir, runs_name) != 0) goto out;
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
        fl_master m;
        memset(&m, 0, sizeof m);
        m.size = size;
        m.n_mach = n_mach;
        m.max_open = size > 2 ? 2 * size : 4;
        m.fc = fc;
        m.dir = dir;
        m.results = results_name;
        m.mu = mu;
        m.s = calloc((size_t)n_mach, sizeof *m.s);
        m.rk = calloc((size_t)size, sizeof *m.rk); /* every rank RS_WAIT */
        if (!m.s || !m.rk) {
            app_error("out of memory");
            free(m.s);
            free(m.rk);
            goto out;
        }
        m.rk[0].state = RS_IDLE;
        for (int k = 0; k < n_mach; k++) {
            fc[k].mach = machs[k];
            search_begin(&m.s[k], &fc[k], u_low, u_high, tol);
        }
        int go = 1;
        fmpi_bcast_int(&go);
        released = 1;
        x.master = &m;
        failed = master_sweep(&x);
        x.master = NULL;
        for (int k = 0; k < n_mach; k++) search_end(&m.s[k]);
        free(m.s);
        free(m.rk);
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
            if (write_results(dir, results_name, fc, k + 1, mu) != 0) goto out;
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

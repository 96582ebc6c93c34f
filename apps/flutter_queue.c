/* The MPI work queue of aeroserv flutter (apps/flutter_sweep.h): rank 0 hands out single
 * runs as ranks become free, runs some itself and writes the files; the workers run what
 * they are given and send it back. */
#include <stdlib.h>
#include <string.h>

#include "flutter_mpi.h"
#include "flutter_sweep.h"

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
void fl_master_tick(void *user)
{
    fl_master_poll(user, 0);
}

/* Rank 0 has computed the steady state of Mach index k itself. */
void fl_master_have_steady(fl_ctx *x, int k)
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
        const int phase = fl_search_phase(s);
        for (int spec = 0; spec <= 1; spec++) {
            double u;
            if (!spec) {
                u = fl_search_next_u(s);
            } else if (begun && phase == FS_LOW) {
                u = s->u_high;
            } else {
                break;
            }
            if (master_in_flight(m, k, u) || (spec && fl_done_find(x, m->fc[k].mach, u, NULL))) continue;
            double rem;
            if (!begun)
                rem = 1e9;
            else if (phase == FS_LOW || phase == FS_HIGH)
                rem = 1e8;
            else
                rem = fl_search_remaining(s);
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
    size_t len = sizeof w + (w.has_state ? fl_state_bytes(x) : 0);
    unsigned char *buf = malloc(len);
    if (!buf) {
        app_error("out of memory");
        master_fatal(x);
        return;
    }
    memcpy(buf, &w, sizeof w);
    if (w.has_state) {
        memcpy(buf + sizeof w, x->cache[k], fl_state_bytes(x));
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
    if (fl_write_results(m->dir, m->results, done, n, m->mu) != 0) master_fatal(x);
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
            if (!fl_done_find(x, m->fc[k].mach, fl_search_next_u(s), NULL)) continue;
            master_begin(m, k); /* resumed */
        }
        while (fl_search_phase(s) != FS_DONE && fl_done_find(x, m->fc[k].mach, fl_search_next_u(s), &r)) fl_search_feed(x, s, &r);
        if (fl_search_phase(s) == FS_DONE) master_finished(x, k);
    }
    master_dispatch(x);
}

/* Handle the messages of the workers: wait for one when blocking, then take whatever else
 * is pending. Called between the steps of rank 0's own runs. */
void fl_master_poll(fl_ctx *x, int blocking)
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
        } else if (tag == FL_TAG_STEADY && len == sizeof(double) + fl_state_bytes(x)) {
            int k = -1;
            memcpy(&k, buf, sizeof k);
            if (k < 0 || k >= m->n_mach) {
                app_error("MPI rank %d: steady state of an unknown Mach index %d", src, k);
                master_fatal(x);
            }
            if (!m->finished[k] && fl_keep_state(x, k, (unsigned char *)buf + sizeof(double)) != 0) {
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
            if (fl_runs_append(x, &rm.r) != 0) master_fatal(x);
            if (fl_done_add(x, &rm.r) != 0) {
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
            if (fl_run_at(x, k, u, &r) != 0) master_fatal(x);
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
        fl_master_poll(x, 1);
    }
    for (int r = 1; r < m->size; r++)
        if (m->rk[r].state == RS_IDLE) fmpi_send(r, FL_TAG_STOP, NULL, 0);
    return m->failed;
}

int fl_master_run(fl_ctx *x, fl_case *fc, const double *machs, int n_mach, double u_low, double u_high, double tol,
                  const char *dir, const char *results, double mu, int size)
{
    fl_master m;
    memset(&m, 0, sizeof m);
    m.size = size;
    m.n_mach = n_mach;
    m.max_open = size > 2 ? 2 * size : 4;
    m.fc = fc;
    m.dir = dir;
    m.results = results;
    m.mu = mu;
    m.s = calloc((size_t)n_mach, sizeof *m.s);
    m.rk = calloc((size_t)size, sizeof *m.rk); /* every rank RS_WAIT */
    if (!m.s || !m.rk) {
        app_error("out of memory");
        free(m.s);
        free(m.rk);
        return -1;
    }
    m.rk[0].state = RS_IDLE;
    for (int k = 0; k < n_mach; k++) {
        fc[k].mach = machs[k];
        fl_search_begin(&m.s[k], &fc[k], u_low, u_high, tol);
    }
    int go = 1;
    fmpi_bcast_int(&go);
    x->master = &m;
    const int failed = master_sweep(x);
    x->master = NULL;
    for (int k = 0; k < n_mach; k++) fl_search_end(&m.s[k]);
    free(m.s);
    free(m.rk);
    return failed;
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
        const size_t want = sizeof w + (w.has_state ? fl_state_bytes(x) : 0);
        if (w.k < 0 || w.k >= x->n_mach || len != want) {
            app_error("MPI rank %d: unexpected message (tag %d, %zu bytes)", x->rank, tag, len);
            fmpi_abort(1);
        }
        for (int j = 0; j < x->n_mach; j++)
            if (w.finished & ((uint64_t)1 << j)) {
                free(x->cache[j]);
                x->cache[j] = NULL;
            }
        if (w.has_state && fl_keep_state(x, w.k, (unsigned char *)buf + sizeof w) != 0) {
            app_error("MPI rank %d: out of memory", x->rank);
            fmpi_abort(1);
        }
        free(buf);
        fl_run_msg rm;
        memset(&rm, 0, sizeof rm);
        rm.k = w.k;
        if (fl_run_at(x, w.k, w.u, &rm.r) != 0) {
            app_error("MPI rank %d: out of memory", x->rank);
            fmpi_abort(1);
        }
        fmpi_send(0, FL_TAG_RUN, &rm, sizeof rm);
    }
}

/* An MPI rank > 0: once rank 0 has checked the case, the same set-up (mesh, deformer),
 * then worker_loop. Prints nothing on standard output. */
int fl_worker(const app_options *o, int rank)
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
    if (!x.c || ol_config_read(x.c, &x.cfg) != 0 || fl_parse_machs(x.c, machs, &n_mach) != 0) goto out;
    fl_shard_machs(o, machs, &n_mach);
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


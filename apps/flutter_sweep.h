/* aeroserv flutter, in three files: apps/cmd_flutter.c (the command, one run at (M, U), the
 * searches and the tables), apps/flutter_runs.c (flutter_runs.csv, which makes a sweep
 * resumable, and the shards of --shard/--merge) and apps/flutter_queue.c (the MPI work queue
 * of rank 0 and the workers). The physics is the library's (aeroserv_openloop,
 * aeroserv_flutter_search); these are the program's records, texts and processes. */
#ifndef AEROSERV_APP_FLUTTER_SWEEP_H
#define AEROSERV_APP_FLUTTER_SWEEP_H

#include <stddef.h>
#include <stdint.h>
#include <stdio.h>

#include "aeroserv/flutter.h"
#include "app.h"
#include "openloop.h"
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
    double zeta, omega, lco;       /* the verdict's damping ratio and omega/omega_alpha; LCO amplitude, deg */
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

/* A line for standard output: printed, or on an MPI worker sent to rank 0, which prints. */
void fl_say(fl_ctx *x, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 2, 3)))
#endif
    ;

/* ---- cmd_flutter.c: one run and the searches ---- */

/* Bytes of one steady state; keep a copy of it as that of Mach index k (0, -1 out of memory). */
size_t fl_state_bytes(const fl_ctx *x);
int fl_keep_state(fl_ctx *x, int k, const void *src);
/* One run at (machs[k], U), or its record from the done list (-1: an error that stops the sweep). */
int fl_run_at(fl_ctx *x, int k, double u, fl_run *out);
/* The search of one Mach number: its phase, next U, refinements left; begin, end, feed a run. */
int fl_search_phase(const fl_search *s);
double fl_search_next_u(const fl_search *s);
double fl_search_remaining(const fl_search *s);
void fl_search_begin(fl_search *s, fl_case *fc, double u_low, double u_high, double tol);
void fl_search_end(fl_search *s);
void fl_search_feed(fl_ctx *x, fl_search *s, const fl_run *r);
/* [flutter] machs; the results table of n Mach numbers. */
int fl_parse_machs(const aeroserv_case *c, double *m, int *n);
int fl_write_results(const char *dir, const char *name, const fl_case *fc, int n, double mu);

/* ---- flutter_runs.c: flutter_runs.csv and the shards ---- */

/* Read the runs of the signature x->sig from a runs file (absent: none). */
int fl_runs_read(fl_ctx *x, const char *path, int *need_header, int *need_newline);
/* Read dir/name's runs and open it for appending; append one run (flushed and synced). */
int fl_runs_open(fl_ctx *x, const char *dir, const char *name);
int fl_runs_append(fl_ctx *x, const fl_run *r);
/* The done list: add a run; find the run at (M, U) (1 found, out filled when not NULL). */
int fl_done_add(fl_ctx *x, const fl_run *r);
int fl_done_find(const fl_ctx *x, double mach, double u, fl_run *out);
/* --shard i/n: keep its Mach numbers; name.csv -> name.shard<i>of<n>.csv; --merge. */
void fl_shard_machs(const app_options *o, double *machs, int *n);
void fl_shard_name(char *buf, size_t size, const char *name, int i, int n);
int fl_merge_shards(const char *dir, int quiet);

/* ---- flutter_queue.c: the MPI work queue ---- */

/* Rank 0 of size ranks: set up the queue of the n_mach searches (fc[k].mach set here),
 * release the workers and run the sweep; the failed Mach numbers, or -1 (out of memory,
 * reported) before the workers were released. */
int fl_master_run(fl_ctx *x, fl_case *fc, const double *machs, int n_mach, double u_low, double u_high, double tol,
                  const char *dir, const char *results, double mu, int size);
/* Rank 0 serves the workers' messages (between its own steps; blocking: wait for one). */
void fl_master_poll(fl_ctx *x, int blocking);
/* The same as a steady-start tick callback; rank 0 has the steady state of Mach index k. */
void fl_master_tick(void *user);
void fl_master_have_steady(fl_ctx *x, int k);
/* An MPI rank > 0. */
int fl_worker(const app_options *o, int rank);

#endif

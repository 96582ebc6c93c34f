/* Shared helpers of aeroserv openloop, flutter and linflutter: the typical section of a
 * case, the coupled system assembled from it, and one open-loop run (public API only). */
#ifndef AEROSERV_APP_OPENLOOP_H
#define AEROSERV_APP_OPENLOOP_H

#include <stddef.h>

#include "aeroserv/aeroserv.h"

/* What [structure] and [openloop] say, read and checked once. */
typedef struct ol_config {
    const aeroserv_case *c;       /* the case (outlives the runs): the library binds each run's [openloop] */
    aeroserv_structure_params sp; /* [structure]; mach and u_reduced set per run */
    double x_ea, x_hinge;         /* elastic axis (1 + a)/2 and hinge (1 + c_beta)/2, chords */
    int dual;                     /* [openloop] scheme = dual */
    long steps_per_period;        /* as in the case: 0 = automatic */
    double periods;               /* run length in pitch periods */
    int max_inner, dual_scheme;   /* dual_scheme: AEROSERV_STEADY_LUSGS or _NEWTON */
    double orders, dual_cfl;
    double q0[3];                 /* initial h/b, alpha, beta (rad) */
    double qd0_scaled[3];         /* initial velocities per unit omega_alpha t: h'/b, alpha', beta' */
    int start_steady;             /* [openloop] start = steady */
} ol_config;

/* Read [structure] and [openloop]; 0 on success, -1 on error (reported). */
int ol_config_read(const aeroserv_case *c, ol_config *cfg);

/* The typical section at a Mach number and reduced velocity. NULL on error: reported with
 * the origin of the refused key unless quiet. */
aeroserv_structure *ol_create_structure(const aeroserv_case *c, const ol_config *cfg, double mach, double u,
                                        char *err, size_t err_size);

/* The flow of [flow] at a given Mach number with the moment point at the elastic axis and
 * the hinge of [structure]. NULL on error (reported). */
aeroserv_flow *ol_create_flow(const aeroserv_case *c, const aeroserv_mesh *mesh, double mach);

/* The deformer of [deform] about the elastic axis and the hinge. NULL on error (reported). */
aeroserv_deformer *ol_create_deformer(const aeroserv_case *c, const aeroserv_mesh *mesh);

/* Columns of an open-loop history row in the program's units (ol_row). */
enum { OL_T, OL_WT, OL_H, OL_ALPHA, OL_BETA, OL_CL, OL_CM, OL_CH, OL_NCOL };

struct ol_run;
/* Called after every step (and once for step 0 before the first); non-zero stops the run. */
typedef int (*ol_step_fn)(void *user, const struct ol_run *r, long step);

/* One open-loop run: inputs first, then what the run produced. */
typedef struct ol_run {
    const ol_config *cfg;
    aeroserv_flow *flow;          /* borrowed; its state is the initial flow (start already applied) */
    aeroserv_deformer *def;       /* borrowed */
    aeroserv_structure *st;       /* borrowed */
    double periods;               /* run length (cfg->periods or the flutter's) */
    ol_step_fn on_step;           /* optional */
    void *user;
    const char *checkpoint_path;  /* openloop: write a checkpoint there every checkpoint_every steps */
    long checkpoint_every;
    const char *restart_path;     /* openloop: continue from this checkpoint */
    /* results */
    aeroserv_openloop *ol;        /* the library's run: its history, until ol_run_free */
    aeroserv_coupled *cpl;        /* its coupled system, during the run (for the callback) */
    double omega_a, period, dt, dt_stable;
    long spp, total, step0;       /* steps per period, total steps, first step (restart) */
    size_t rows;                  /* history rows: step 0 .. the last step done */
    long inner_total;
    long unconverged;             /* dual steps whose inner iterations stopped at the cap */
    long halved;                  /* dual steps (or halves) at the cap redone as two halves */
    long spring_unconverged;      /* grid moves whose flap-spring solve stopped at its cap */
    int inner_last;
    aeroserv_status status;       /* AEROSERV_OK, or the failure that stopped the run */
    char msg[2048];               /* its message */
    long fail_step;               /* step that failed (0 = none) */
    int stopped;                  /* the callback stopped the run */
    double wall_s;
    /* identification of the pitch response (from ol_classify) */
    int classified;               /* 1 if the classifier ran */
    aeroserv_response_kind kind;
    aeroserv_damping_estimate dom; /* omega in units of omega_alpha */
    double lco_amp;               /* degrees */
    int unstable;                 /* the library's reading of the classification */
    int modal_classified;         /* every structural mode (the library's aeroserv_identify_classify_modes) */
    aeroserv_modal_response modal;
    int verdict_modal;            /* the verdict (unstable) is the modes' (1) or the pitch history's (0) */
    aeroserv_response_kind verdict; /* the deciding response, its damping and omega/omega_alpha */
    double verdict_zeta, verdict_omega;
    int breakdown, breakdown_growing; /* a step failed; the record was growing before it (unstable 1) */
} ol_run;

/* Run (the library's aeroserv_openloop): coupled system created, initial state set (or
 * restored), time stepped, the pitch response classified. Returns 0 when the run completed, 1 when a step failed (r->status,
 * r->msg; the history up to it is kept and classified), -1 on a set-up error (r->msg). */
int ol_run_exec(ol_run *r);
void ol_run_free(ol_run *r);

/* History row `step` (0 .. r->rows - 1) in the program's units: t, omega_alpha t/2pi, h/b,
 * alpha and beta in degrees, C_l, C_m, C_h (indexed by OL_*). */
void ol_row(const ol_run *r, long step, double v[OL_NCOL]);

/* "decaying", "flutter (growing)", "limit cycle", "divergence", "neutral", "unknown". */
const char *ol_kind_name(aeroserv_response_kind k);

/* Stable (0), unstable (1) by the identification; neutral and unknown follow the sign of
 * the dominant damping (zeta < 0: unstable). */
int ol_unstable(const ol_run *r);


#endif

/* Shared helpers of the aeroserv program's sub-commands (public API only). */
#ifndef AEROSERV_APP_H
#define AEROSERV_APP_H

#include <stdio.h>

#include "aeroserv/aeroserv.h"

#define APP_MAX_SETS 64

typedef struct app_options {
    const char *command;
    const char *case_path;        /* NULL = built-in defaults */
    const char *sets[APP_MAX_SETS];
    int n_sets;
    const char *output;           /* --output DIR overrides [output] dir */
    int quiet;                    /* --quiet: no report on stdout */
    int no_png;                   /* --no-png */
    int shard_i, shard_n;         /* flutter --shard i/n (1 <= i <= n); 0/0 = none */
    int merge;                    /* flutter --merge */
    long seeds;                   /* closedloop --seeds N: an ensemble of N seeds; 0 = one run */
    int argc;                     /* remaining sub-command arguments */
    char **argv;
} app_options;

/* Print "aeroserv: <message>" to stderr. */
void app_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Append printf-style text at buf + *len (buffer of cap bytes, cap > 0): the text is cut
 * at the end of the buffer and *len never passes cap - 1, so that repeated appends cannot
 * wrap around (a summary longer than its buffer is truncated, not overrun). */
void app_appendf(char *buf, size_t cap, size_t *len, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Load the case file (or defaults) and apply --set and --output. NULL on error (reported). */
aeroserv_case *app_load_case(const app_options *o);

/* Create the output directory (and parents) from [output] dir; fills dir. 0 on success. */
int app_output_dir(const aeroserv_case *c, char *dir, size_t size);

/* Create the directory dir/name (and parents) into buf. 0 on success, -1 (reported). */
int app_subdir(char *buf, size_t size, const char *dir, const char *name);

/* Join dir and name into buf. */
void app_path(char *buf, size_t size, const char *dir, const char *name);

/* Build the mesh described by the case ([airfoil], [mesh]). NULL on error (reported). */
aeroserv_mesh *app_build_mesh(const aeroserv_case *c);

/* Run gnuplot on a script text; the PNG named in the script is written atomically by
 * the caller's script (set output to a temporary, renamed here). Return 0 on success,
 * 1 if gnuplot is missing (warned), -1 on failure (reported). */
int app_gnuplot(const char *script, const char *png_tmp, const char *png);

/* With scheme = explicit: refuse a time step span/n above the flow's stable step dt_stable,
 * naming the case key [section] key that set n (span is called `what` in the message).
 * 0 when it is stable, -1 refused (reported). */
/* [output] fields_every (steps; 0 or [output] vtu = false: none), fields_from, fields_to: a
 * VTU series of the flow fields DIR/NAME.pvd with DIR/NAME_NNNNNN.vtu. */
typedef struct app_fields {
    aeroserv_vtu_series *s; /* NULL: none asked for */
    long every, from, to;
} app_fields;
/* 0 (f->s NULL when none is asked for), -1 on an error (reported). */
int app_fields_open(const aeroserv_case *c, const char *dir, const char *name, app_fields *f);
/* The snapshot of step `step` at flow time t when step is a multiple of every within
 * from .. to (to 0: no end); 0, or -1 on an error (reported). */
int app_fields_add(app_fields *f, aeroserv_flow *flow, long step, double t);
void app_fields_close(app_fields *f);

int app_check_explicit_step(const aeroserv_case *c, const char *section, const char *key, const char *what, long n,
                            double span, double dt_stable);

/* "file:line: [section] key = value" naming where a key's value came from ("command
 * line: ..." or "default: ..." when it was not set in a file). */
void app_key_origin(const aeroserv_case *c, const char *section, const char *key, char *buf, size_t size);

/* Report a library refusal: the message with the origin of the case key the refused
 * parameter `field` (a create's error_field, NULL for none) came from through `binding`. */
void app_refusal(const aeroserv_case *c, aeroserv_case_binding binding, const char *field, const char *msg);

/* The flow of the case ([flow] on the mesh). NULL on error (reported with the origin of a
 * refused value). */
aeroserv_flow *app_create_flow(const aeroserv_case *c, const aeroserv_mesh *mesh);

/* The flow of bound parameters *fp (mesh set, fields changed by the caller), refusals
 * named through `binding`. NULL on error (reported). */
aeroserv_flow *app_create_flow_with(const aeroserv_case *c, aeroserv_case_binding binding, aeroserv_flow_params *fp);

/* Report a failed flow call (steady solve, step), naming a refused case value's origin. */
void app_report_flow_error(const aeroserv_case *c, const aeroserv_flow *flow, aeroserv_status st);

/* Case getters that return the value (0 / "" for a key of another type). */
double app_real(const aeroserv_case *c, const char *section, const char *key);
long app_int(const aeroserv_case *c, const char *section, const char *key);
const char *app_string(const aeroserv_case *c, const char *section, const char *key);
/* The dual-time inner scheme of a section's dual_scheme key: AEROSERV_STEADY_NEWTON or
 * AEROSERV_STEADY_LUSGS. */
int app_dual_scheme(const aeroserv_case *c, const char *section);

/* Converge the flow with the [steady] options, with a progress line (prefix before it);
 * steady_history.csv goes to history_dir unless NULL. Returns the solver's status,
 * reported unless AEROSERV_OK or AEROSERV_ERR_NOT_CONVERGED. */
int app_run_steady(const aeroserv_case *c, aeroserv_flow *flow, int quiet, const char *prefix,
                   aeroserv_flow_steady_report *rep, double *wall_s, const char *history_dir);

/* The same, calling tick(tick_user) at every progress report of the solver (every
 * [steady] progress interval of iterations; aeroserv flutter's rank 0 serves the other
 * MPI ranks from there). */
int app_run_steady_tick(const aeroserv_case *c, aeroserv_flow *flow, int quiet, const char *prefix,
                        aeroserv_flow_steady_report *rep, double *wall_s, const char *history_dir,
                        void (*tick)(void *), void *tick_user);

/* The deformer of a mesh from the case through `binding` (AEROSERV_CASE_BIND_DEFORMER:
 * pivot of [motion], hinge of [flow]; _AEROELASTIC: the elastic axis and c_beta of
 * [structure]). NULL on error (reported). */
aeroserv_deformer *app_create_deformer(const aeroserv_case *c, const aeroserv_mesh *mesh, aeroserv_case_binding binding);

/* The structure of bound parameters *sp; a refusal goes to err (when not NULL) or is
 * reported with the case key of the refused parameter. NULL on error. */
aeroserv_structure *app_create_structure(const aeroserv_case *c, const aeroserv_structure_params *sp, char *err,
                                         size_t err_size);

int cmd_mesh(const app_options *o);
int cmd_case(const app_options *o);
int cmd_closedloop(const app_options *o);
int cmd_steady(const app_options *o);
int cmd_forced(const app_options *o);
int cmd_openloop(const app_options *o);
int cmd_flutter(const app_options *o);
int cmd_linflutter(const app_options *o);

#endif

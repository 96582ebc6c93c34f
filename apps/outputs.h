/* Result files of aeroserv steady and forced: atomic writes, wall Cp, shocks, plots. */
#ifndef AEROSERV_APP_OUTPUTS_H
#define AEROSERV_APP_OUTPUTS_H

#include <stdio.h>

#include "aeroserv/aeroserv.h"

/* A file written to a temporary name and renamed over the final one on success. */
typedef struct out_file {
    FILE *f;
    char path[4096];
    char tmp[4200];
} out_file;

/* Open dir/name for writing (as a temporary). NULL on error (reported). */
FILE *out_open(out_file *o, const char *dir, const char *name);
/* Close and rename into place; 0 on success, -1 (reported, temporary removed) on error. */
int out_close(out_file *o);
/* Write text to dir/name atomically; 0 on success. */
int out_write_text(const char *dir, const char *name, const char *text);


/* Wall pressure in wall order (from the trailing edge counter-clockwise: upper surface
 * to the leading edge, then the lower surface). */
typedef struct out_wall {
    size_t n;
    size_t ile;            /* index of the leading edge (smallest x) */
    double *x, *y, *cp;
} out_wall;

/* Fill from the flow's current state and grid; 0 on success (reported otherwise). */
int out_wall_get(const aeroserv_flow *flow, const aeroserv_mesh *mesh, out_wall *w);
void out_wall_free(out_wall *w);

/* The columns of a step's convergence in a history CSV (docs/cases.md): the header's
 * ",inner<sfx>,inner_orders<sfx>,at_cap<sfx>,halved<sfx>,entropy_redone<sfx>", and a row's values, empty where
 * the step's record is not known (step 0, the steps before a restart). */
void out_conv_header(FILE *f, const char *suffix);
void out_conv_row(FILE *f, const aeroserv_step_convergence *c);

/* The summary line of the steps (or halves) redone after a loss of entropy (docs/theory.md
 * §7.3), `who` before the count ("" or "open loop: "); empty when count is 0. */
void out_entropy_line(char *buf, size_t size, const char *who, long count);

/* "0.5123" or "none". */
void out_format_x(double x, char *buf, size_t size);

/* wall Cp CSV: index,x,y,cp. 0 on success. */
int out_write_wall_cp(const out_wall *w, const char *dir, const char *name);

/* -Cp against x/c, upper and lower surfaces, and the Cp* line. 0 written, 1 gnuplot
 * missing (warned), -1 failure (reported). */
int out_plot_cp(const out_wall *w, double cp_star, const char *dir, const char *png, const char *title);

/* Run a gnuplot script whose "set output" must be the temporary that out_png_paths gave. */
void out_png_paths(const char *dir, const char *name, char *png, size_t png_size, char *tmp, size_t tmp_size);

#endif

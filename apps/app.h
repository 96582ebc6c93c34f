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
    int argc;                     /* remaining sub-command arguments */
    char **argv;
} app_options;

/* Print "aeroserv: <message>" to stderr. */
void app_error(const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 1, 2)))
#endif
    ;

/* Load the case file (or defaults) and apply --set and --output. NULL on error (reported). */
aeroserv_case *app_load_case(const app_options *o);

/* Create the output directory (and parents) from [output] dir; fills dir. 0 on success. */
int app_output_dir(const aeroserv_case *c, char *dir, size_t size);

/* Join dir and name into buf. */
void app_path(char *buf, size_t size, const char *dir, const char *name);

/* Build the mesh described by the case ([airfoil], [mesh]). NULL on error (reported). */
aeroserv_mesh *app_build_mesh(const aeroserv_case *c);

/* Run gnuplot on a script text; the PNG named in the script is written atomically by
 * the caller's script (set output to a temporary, renamed here). Return 0 on success,
 * 1 if gnuplot is missing (warned), -1 on failure (reported). */
int app_gnuplot(const char *script, const char *png_tmp, const char *png);

int cmd_mesh(const app_options *o);
int cmd_case(const app_options *o);

#endif

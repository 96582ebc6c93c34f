/* One updating progress line on standard error (aeroserv steady, forced). */
#ifndef AEROSERV_APP_PROGRESS_H
#define AEROSERV_APP_PROGRESS_H

#include <stddef.h>

#include "aeroserv/case.h"

typedef struct progress {
    int enabled;        /* 1 = draw the line */
    int drawn;          /* a line is on the screen */
    double t_start;     /* wall clock at progress_init, s */
    double t_last;      /* wall clock of the last drawing, s */
} progress;

/* Wall-clock seconds from a monotonic clock. */
double progress_now(void);

/* Whether to show progress: [output] progress = always, never, or auto (standard error
 * is a terminal and --quiet was not given). */
int progress_wanted(const aeroserv_case *c, int quiet);

void progress_init(progress *p, int enabled);

/* Redraw the line ("\r" + text + clear to end of line), at most 10 times a second
 * unless force is set. */
void progress_show(progress *p, int force, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

/* Erase the line (before other output, and at the end). */
void progress_clear(progress *p);

/* "1h02m", "3m05s", "12s", "?" (negative or not finite). */
void progress_format_time(double seconds, char *buf, size_t size);

#endif

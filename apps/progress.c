#include "progress.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

double progress_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

int progress_wanted(const aeroserv_case *c, int quiet)
{
    const char *mode = "auto";
    aeroserv_case_get_string(c, "output", "progress", &mode);
    if (strcmp(mode, "always") == 0) return 1;
    if (strcmp(mode, "never") == 0 || quiet) return 0;
    return isatty(fileno(stderr)) ? 1 : 0;
}

void progress_init(progress *p, int enabled)
{
    p->enabled = enabled;
    p->drawn = 0;
    p->t_start = progress_now();
    p->t_last = -1e300;
}

void progress_show(progress *p, int force, const char *fmt, ...)
{
    if (!p->enabled) return;
    double now = progress_now();
    if (!force && now - p->t_last < 0.1) return;
    p->t_last = now;
    char line[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(line, sizeof line, fmt, ap);
    va_end(ap);
    fprintf(stderr, "\r%s\033[K", line);
    fflush(stderr);
    p->drawn = 1;
}

void progress_clear(progress *p)
{
    if (!p->enabled || !p->drawn) return;
    fputs("\r\033[K", stderr);
    fflush(stderr);
    p->drawn = 0;
}

void progress_format_time(double s, char *buf, size_t size)
{
    if (!(s >= 0) || !isfinite(s) || s > 1e8) {
        snprintf(buf, size, "?");
        return;
    }
    long t = (long)(s + 0.5);
    if (t >= 3600)
        snprintf(buf, size, "%ldh%02ldm", t / 3600, (t / 60) % 60);
    else if (t >= 60)
        snprintf(buf, size, "%ldm%02lds", t / 60, t % 60);
    else if (s >= 9.95)
        snprintf(buf, size, "%lds", t);
    else
        snprintf(buf, size, "%.1fs", s);
}

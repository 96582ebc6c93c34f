#include "outputs.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "app.h"

FILE *out_open(out_file *o, const char *dir, const char *name)
{
    app_path(o->path, sizeof o->path, dir, name);
    snprintf(o->tmp, sizeof o->tmp, "%s.tmp.%ld", o->path, (long)getpid());
    o->f = fopen(o->tmp, "w");
    if (!o->f) app_error("%s: cannot write: %s", o->tmp, strerror(errno));
    return o->f;
}

int out_close(out_file *o)
{
    if (!o->f) return -1;
    int bad = ferror(o->f);
    if (fclose(o->f) != 0) bad = 1;
    o->f = NULL;
    if (bad || rename(o->tmp, o->path) != 0) {
        app_error("%s: cannot write: %s", o->path, strerror(errno));
        remove(o->tmp);
        return -1;
    }
    return 0;
}

int out_write_text(const char *dir, const char *name, const char *text)
{
    out_file o;
    if (!out_open(&o, dir, name)) return -1;
    fputs(text, o.f);
    return out_close(&o);
}

int out_wall_get(const aeroserv_flow *flow, const aeroserv_mesh *mesh, out_wall *w)
{
    memset(w, 0, sizeof *w);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(mesh, &n);
    w->n = n.n_wall_nodes;
    if (w->n < 3) {
        app_error("the mesh has %zu wall nodes", w->n);
        return -1;
    }
    w->x = malloc(w->n * sizeof *w->x);
    w->y = malloc(w->n * sizeof *w->y);
    w->cp = malloc(w->n * sizeof *w->cp);
    if (!w->x || !w->y || !w->cp) {
        app_error("out of memory");
        out_wall_free(w);
        return -1;
    }
    aeroserv_status st = aeroserv_flow_get_wall_cp(flow, w->x, w->y, w->cp, w->n);
    if (st != AEROSERV_OK) {
        const char *msg = aeroserv_flow_last_error(flow);
        app_error("wall Cp: %s", msg[0] ? msg : aeroserv_strerror(st));
        out_wall_free(w);
        return -1;
    }
    w->ile = 0;
    for (size_t k = 1; k < w->n; k++)
        if (w->x[k] < w->x[w->ile]) w->ile = k;
    return 0;
}

void out_wall_free(out_wall *w)
{
    free(w->x);
    free(w->y);
    free(w->cp);
    memset(w, 0, sizeof *w);
}

/* Along the sequence a -> b (step +1 or -1, indices taken modulo n), the last place
 * where cp rises through cs. */
void out_format_x(double x, char *buf, size_t size)
{
    if (isnan(x))
        snprintf(buf, size, "none");
    else
        snprintf(buf, size, "%.4f", x);
}

int out_write_wall_cp(const out_wall *w, const char *dir, const char *name)
{
    out_file o;
    if (!out_open(&o, dir, name)) return -1;
    fprintf(o.f, "index,x,y,cp\n");
    for (size_t k = 0; k < w->n; k++) fprintf(o.f, "%zu,%.10g,%.10g,%.10g\n", k, w->x[k], w->y[k], w->cp[k]);
    return out_close(&o);
}

void out_png_paths(const char *dir, const char *name, char *png, size_t png_size, char *tmp, size_t tmp_size)
{
    app_path(png, png_size, dir, name);
    snprintf(tmp, tmp_size, "%s.tmp.%ld.png", png, (long)getpid());
}

int out_plot_cp(const out_wall *w, double cp_star, const char *dir, const char *name, const char *title)
{
    char png[4096], tmp[4200];
    out_png_paths(dir, name, png, sizeof png, tmp, sizeof tmp);
    size_t cap = 2048 + 64 * (w->n + 2);
    char *s = malloc(cap);
    if (!s) {
        app_error("out of memory");
        return -1;
    }
    size_t len = 0;
    len += (size_t)snprintf(s + len, cap - len,
                            "set terminal pngcairo size 1200,800 font 'sans,14'\n"
                            "set output '%s'\n"
                            "set title \"%s\" noenhanced\n"
                            "set xlabel 'x/c'; set ylabel '-C_p'\n"
                            "set grid; set key top right\n"
                            "$upper << EOD\n",
                            tmp, title);
    for (size_t k = 0; k <= w->ile; k++) len += (size_t)snprintf(s + len, cap - len, "%.8g %.8g\n", w->x[k], -w->cp[k]);
    len += (size_t)snprintf(s + len, cap - len, "EOD\n$lower << EOD\n");
    for (size_t k = w->ile; k <= w->n; k++)
        len += (size_t)snprintf(s + len, cap - len, "%.8g %.8g\n", w->x[k % w->n], -w->cp[k % w->n]);
    len += (size_t)snprintf(s + len, cap - len,
                            "EOD\n"
                            "plot $upper using 1:2 with linespoints pt 7 ps 0.6 lc rgb '#c03020' title 'upper', "
                            "$lower using 1:2 with linespoints pt 6 ps 0.6 lc rgb '#3060a0' title 'lower', "
                            "%.8g with lines dt 2 lc rgb 'black' title '-C_p^*'\n",
                            -cp_star);
    int rc = app_gnuplot(s, tmp, png);
    free(s);
    return rc;
}

void out_conv_header(FILE *f, const char *suffix)
{
    fprintf(f, ",inner%s,inner_orders%s,at_cap%s,halved%s,entropy_redone%s", suffix, suffix, suffix, suffix, suffix);
}

void out_conv_row(FILE *f, const aeroserv_step_convergence *c)
{
    if (c && c->known)
        fprintf(f, ",%d,%.4f,%d,%d,%d", c->inner, c->orders, c->at_cap, c->halved, c->entropy_redone);
    else
        fprintf(f, ",,,,,");
}

void out_entropy_line(char *buf, size_t size, const char *who, long count)
{
    if (count > 0)
        snprintf(buf, size,
                 "  entropy        %s%ld steps (or halves) whose converged state had lost entropy (an expansion shock) "
                 "redone with the JST switch raised to that state's (docs/theory.md 7.3)\n",
                 who, count);
    else if (size > 0)
        buf[0] = '\0';
}

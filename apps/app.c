#include "app.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

void app_error(const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("aeroserv: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
}

/* Whether a path names a mesh file (.su2, .msh), not a case file. */
static int is_mesh_file(const char *path)
{
    const char *dot = path ? strrchr(path, '.') : NULL;
    if (!dot || strchr(dot, '/')) return 0;
    return strcasecmp(dot, ".su2") == 0 || strcasecmp(dot, ".msh") == 0;
}

aeroserv_case *app_load_case(const app_options *o)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_case_params cp;
    aeroserv_case_params_init(&cp);
    /* a mesh file where the case file goes: the built-in case on that mesh */
    const int mesh_file = is_mesh_file(o->case_path);
    cp.path = mesh_file ? NULL : o->case_path;
    cp.error_text = err;
    cp.error_text_size = sizeof err;
    aeroserv_case *c = NULL;
    aeroserv_status st = aeroserv_case_create(&cp, &c);
    if (st != AEROSERV_OK) {
        app_error("%s", err[0] ? err : aeroserv_strerror(st));
        return NULL;
    }
    if (mesh_file && (aeroserv_case_set_string(c, "mesh", "source", "file") != AEROSERV_OK ||
                      aeroserv_case_set_string(c, "mesh", "file", o->case_path) != AEROSERV_OK)) {
        app_error("%s: %s", o->case_path, aeroserv_case_last_error(c));
        aeroserv_case_destroy(c);
        return NULL;
    }
    for (int i = 0; i < o->n_sets; i++) {
        if (aeroserv_case_set_override(c, o->sets[i]) != AEROSERV_OK) {
            app_error("%s", aeroserv_case_last_error(c));
            aeroserv_case_destroy(c);
            return NULL;
        }
    }
    if (o->output && aeroserv_case_set_string(c, "output", "dir", o->output) != AEROSERV_OK) {
        app_error("%s", aeroserv_case_last_error(c));
        aeroserv_case_destroy(c);
        return NULL;
    }
    return c;
}

static int mkdir_p(const char *path)
{
    char tmp[4096];
    size_t n = strlen(path);
    if (n == 0 || n >= sizeof tmp) return -1;
    memcpy(tmp, path, n + 1);
    for (char *p = tmp + 1; *p; p++) {
        if (*p == '/') {
            *p = '\0';
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -1;
            *p = '/';
        }
    }
    if (mkdir(tmp, 0777) != 0 && errno != EEXIST) return -1;
    struct stat sb;
    if (stat(tmp, &sb) != 0 || !S_ISDIR(sb.st_mode)) return -1;
    return 0;
}

int app_output_dir(const aeroserv_case *c, char *dir, size_t size)
{
    if (aeroserv_case_get_path(c, "output", "dir", dir, size) != AEROSERV_OK) {
        app_error("%s", aeroserv_case_last_error(c));
        return -1;
    }
    if (dir[0] == '\0') snprintf(dir, size, ".");
    if (mkdir_p(dir) != 0) {
        const char *file = NULL;
        long line = 0;
        aeroserv_case_get_source(c, "output", "dir", &file, &line);
        app_error("%s:%ld: [output] dir = %s: cannot create the directory: %s", file ? file : "?", line, dir,
                  strerror(errno));
        return -1;
    }
    return 0;
}

int app_subdir(char *buf, size_t size, const char *dir, const char *name)
{
    int n = snprintf(buf, size, "%s/%s", dir, name);
    if (n < 0 || (size_t)n >= size) {
        app_error("%s/%s: path too long", dir, name);
        return -1;
    }
    if (mkdir_p(buf) != 0) {
        app_error("%s: cannot create the directory: %s", buf, strerror(errno));
        return -1;
    }
    return 0;
}

int app_check_explicit_step(const aeroserv_case *c, const char *section, const char *key, const char *what, long n,
                            double span, double dt_stable)
{
    const double dt = span / (double)n;
    if (!(dt_stable > 0) || dt <= dt_stable * (1.0 + 1e-9)) return 0;
    char origin[512];
    app_key_origin(c, section, key, origin, sizeof origin);
    app_error("%s: the time step %s/%ld = %g exceeds the explicit stability limit %g of scheme = explicit (CFL %g of "
              "[flow]): use %s = 0 (automatic) or at least %.0f",
              origin, what, n, dt, dt_stable, app_real(c, "flow", "cfl"), key, ceil(span / dt_stable));
    return -1;
}

void app_path(char *buf, size_t size, const char *dir, const char *name)
{
    snprintf(buf, size, "%s/%s", dir, name);
}

static const char *get_str(const aeroserv_case *c, const char *s, const char *k)
{
    const char *v = "";
    aeroserv_case_get_string(c, s, k, &v);
    return v;
}

static double get_real(const aeroserv_case *c, const char *s, const char *k)
{
    double v = 0;
    aeroserv_case_get_real(c, s, k, &v);
    return v;
}

static long get_int(const aeroserv_case *c, const char *s, const char *k)
{
    long v = 0;
    aeroserv_case_get_int(c, s, k, &v);
    return v;
}

aeroserv_mesh *app_build_mesh(const aeroserv_case *c)
{
    char err[2 * AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_mesh *mesh = NULL;
    aeroserv_status st = aeroserv_case_create_mesh(c, &mesh, err, sizeof err);
    if (st != AEROSERV_OK) {
        app_error("%s", err[0] ? err : aeroserv_strerror(st));
        return NULL;
    }
    return mesh;
}

static int have_program(const char *name)
{
    const char *path = getenv("PATH");
    if (!path) return 0;
    char buf[4096];
    const char *p = path;
    while (*p) {
        const char *q = strchr(p, ':');
        size_t n = q ? (size_t)(q - p) : strlen(p);
        snprintf(buf, sizeof buf, "%.*s/%s", (int)n, p, name);
        if (access(buf, X_OK) == 0) return 1;
        if (!q) break;
        p = q + 1;
    }
    return 0;
}

int app_gnuplot(const char *script, const char *png_tmp, const char *png)
{
    if (!have_program("gnuplot")) {
        app_error("warning: gnuplot not found, %s not written (scripts/install-deps installs it)", png);
        return 1;
    }
    FILE *g = popen("gnuplot", "w");
    if (!g) {
        app_error("cannot run gnuplot: %s", strerror(errno));
        return -1;
    }
    fputs(script, g);
    int rc = pclose(g);
    if (rc != 0 || rename(png_tmp, png) != 0) {
        remove(png_tmp);
        app_error("gnuplot failed to write %s", png);
        return -1;
    }
    return 0;
}

double app_real(const aeroserv_case *c, const char *section, const char *key)
{
    return get_real(c, section, key);
}

long app_int(const aeroserv_case *c, const char *section, const char *key)
{
    return get_int(c, section, key);
}

const char *app_string(const aeroserv_case *c, const char *section, const char *key)
{
    return get_str(c, section, key);
}

int app_dual_scheme(const aeroserv_case *c, const char *section)
{
    return strcmp(get_str(c, section, "dual_scheme"), "newton") == 0 ? AEROSERV_STEADY_NEWTON : AEROSERV_STEADY_LUSGS;
}

void app_key_origin(const aeroserv_case *c, const char *section, const char *key, char *buf, size_t size)
{
    if (aeroserv_case_describe_key(c, section, key, buf, size) != AEROSERV_OK)
        snprintf(buf, size, "[%s] %s", section, key);
}

void app_refusal(const aeroserv_case *c, aeroserv_case_binding binding, const char *field, const char *msg)
{
    char text[2 * AEROSERV_ERROR_TEXT_MAX + 1024];
    aeroserv_case_describe_refusal(c, binding, field, msg, text, sizeof text);
    app_error("%s", text);
}

aeroserv_flow *app_create_flow_with(const aeroserv_case *c, aeroserv_case_binding binding, aeroserv_flow_params *fp)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    const char *field = NULL;
    fp->error_text = err;
    fp->error_text_size = sizeof err;
    fp->error_field = &field;
    aeroserv_flow *flow = NULL;
    aeroserv_status st = aeroserv_flow_create(fp, &flow);
    fp->error_text = NULL;
    fp->error_text_size = 0;
    fp->error_field = NULL;
    if (st != AEROSERV_OK) {
        app_refusal(c, binding, field, err[0] ? err : aeroserv_strerror(st));
        return NULL;
    }
    return flow;
}

aeroserv_flow *app_create_flow(const aeroserv_case *c, const aeroserv_mesh *mesh)
{
    aeroserv_flow_params fp;
    aeroserv_case_get_flow_params(c, AEROSERV_CASE_BIND_FLOW, &fp);
    fp.mesh = mesh;
    return app_create_flow_with(c, AEROSERV_CASE_BIND_FLOW, &fp);
}

void app_report_flow_error(const aeroserv_case *c, const aeroserv_flow *flow, aeroserv_status st)
{
    const char *msg = aeroserv_flow_last_error(flow);
    app_refusal(c, AEROSERV_CASE_BIND_STEADY, aeroserv_flow_last_error_field(flow), msg[0] ? msg : aeroserv_strerror(st));
}

aeroserv_deformer *app_create_deformer(const aeroserv_case *c, const aeroserv_mesh *mesh, aeroserv_case_binding binding)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    const char *field = NULL;
    aeroserv_deformer_params dp;
    aeroserv_case_get_deformer_params(c, binding, &dp);
    dp.mesh = mesh;
    dp.error_text = err;
    dp.error_text_size = sizeof err;
    dp.error_field = &field;
    aeroserv_deformer *d = NULL;
    aeroserv_status st = aeroserv_deformer_create(&dp, &d);
    if (st != AEROSERV_OK) {
        app_refusal(c, binding, field, err[0] ? err : aeroserv_strerror(st));
        return NULL;
    }
    return d;
}

aeroserv_structure *app_create_structure(const aeroserv_case *c, const aeroserv_structure_params *sp, char *err,
                                         size_t err_size)
{
    char buf[AEROSERV_ERROR_TEXT_MAX] = "";
    const char *field = NULL;
    aeroserv_structure_params p = *sp;
    p.error_text = buf;
    p.error_text_size = sizeof buf;
    p.error_field = &field;
    aeroserv_structure *s = NULL;
    aeroserv_status st = aeroserv_structure_create(&p, &s);
    if (st != AEROSERV_OK) {
        const char *msg = buf[0] ? buf : aeroserv_strerror(st);
        if (err)
            snprintf(err, err_size, "%s", msg);
        else
            app_refusal(c, sp->flap_servo ? AEROSERV_CASE_BIND_STRUCTURE_SERVO : AEROSERV_CASE_BIND_STRUCTURE, field, msg);
        return NULL;
    }
    return s;
}

void app_appendf(char *buf, size_t cap, size_t *len, const char *fmt, ...)
{
    if (*len + 1 >= cap) return;
    va_list ap;
    va_start(ap, fmt);
    int n = vsnprintf(buf + *len, cap - *len, fmt, ap);
    va_end(ap);
    if (n < 0) return;
    *len = *len + (size_t)n < cap ? *len + (size_t)n : cap - 1;
}

int app_fields_open(const aeroserv_case *c, const char *dir, const char *name, app_fields *f)
{
    memset(f, 0, sizeof *f);
    int vtu = 1;
    aeroserv_case_get_bool(c, "output", "vtu", &vtu);
    f->every = vtu ? app_int(c, "output", "fields_every") : 0;
    f->from = app_int(c, "output", "fields_from");
    f->to = app_int(c, "output", "fields_to");
    if (f->every <= 0) return 0;
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    if (aeroserv_vtu_series_create(dir, name, &f->s, err, sizeof err) != AEROSERV_OK) {
        app_error("%s", err);
        return -1;
    }
    return 0;
}

int app_fields_add(app_fields *f, aeroserv_flow *flow, long step, double t)
{
    if (!f->s || step % f->every != 0 || step < f->from || (f->to > 0 && step > f->to)) return 0;
    if (aeroserv_vtu_series_add(f->s, flow, t) == AEROSERV_OK) return 0;
    app_error("%s", aeroserv_vtu_series_last_error(f->s));
    return -1;
}

void app_fields_close(app_fields *f)
{
    aeroserv_vtu_series_destroy(f->s);
    f->s = NULL;
}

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

static int get_bool(const aeroserv_case *c, const char *s, const char *k)
{
    int v = 0;
    aeroserv_case_get_bool(c, s, k, &v);
    return v;
}

aeroserv_mesh *app_build_mesh(const aeroserv_case *c)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_mesh *mesh = NULL;
    aeroserv_status st;
    if (strcmp(get_str(c, "mesh", "source"), "file") == 0) {
        char path[4096];
        if (aeroserv_case_get_path(c, "mesh", "file", path, sizeof path) != AEROSERV_OK || !path[0]) {
            const char *file = NULL;
            long line = 0;
            aeroserv_case_get_source(c, "mesh", "source", &file, &line);
            app_error("%s:%ld: [mesh] source = file but [mesh] file is empty", file ? file : "?", line);
            return NULL;
        }
        aeroserv_mesh_read_params rp;
        aeroserv_mesh_read_params_init(&rp);
        rp.path = path;
        const char *fmt = get_str(c, "mesh", "format");
        rp.format = strcmp(fmt, "su2") == 0    ? AEROSERV_MESH_FORMAT_SU2
                    : strcmp(fmt, "gmsh") == 0 ? AEROSERV_MESH_FORMAT_GMSH
                                               : AEROSERV_MESH_FORMAT_AUTO;
        rp.wall_markers = get_str(c, "mesh", "wall_markers");
        rp.farfield_markers = get_str(c, "mesh", "farfield_markers");
        rp.renumber = get_bool(c, "mesh", "renumber");
        rp.error_text = err;
        rp.error_text_size = sizeof err;
        st = aeroserv_mesh_create_from_file(&rp, &mesh);
    } else {
        aeroserv_airfoil_params ap;
        aeroserv_airfoil_params_init(&ap);
        char file[4096] = "";
        aeroserv_case_get_path(c, "airfoil", "file", file, sizeof file);
        ap.name = file[0] ? NULL : get_str(c, "airfoil", "name");
        ap.file = file[0] ? file : NULL;
        ap.open_te = get_bool(c, "airfoil", "open_te");
        ap.thickness = get_real(c, "airfoil", "thickness");
        ap.error_text = err;
        ap.error_text_size = sizeof err;
        aeroserv_airfoil *af = NULL;
        st = aeroserv_airfoil_create(&ap, &af);
        if (st != AEROSERV_OK) {
            const char *src = NULL;
            long line = 0;
            aeroserv_case_get_source(c, "airfoil", file[0] ? "file" : "name", &src, &line);
            app_error("%s:%ld: [airfoil]: %s", src ? src : "?", line, err[0] ? err : aeroserv_strerror(st));
            return NULL;
        }
        aeroserv_mesh_gen_params gp;
        aeroserv_mesh_gen_params_init(&gp);
        gp.airfoil = af;
        gp.n_surface = (int)get_int(c, "mesh", "n_surface");
        gp.n_layers = (int)get_int(c, "mesh", "n_layers");
        gp.farfield_radius = get_real(c, "mesh", "farfield_radius");
        gp.first_height = get_real(c, "mesh", "first_height");
        gp.le_density = get_real(c, "mesh", "le_density");
        gp.te_density = get_real(c, "mesh", "te_density");
        gp.hinge_density = get_real(c, "mesh", "hinge_density");
        gp.hinge_x = get_real(c, "mesh", "hinge_x");
        gp.cluster_width = get_real(c, "mesh", "cluster_width");
        gp.cells = strcmp(get_str(c, "mesh", "cells"), "quad") == 0 ? AEROSERV_CELL_QUAD : AEROSERV_CELL_TRIANGLE;
        gp.renumber = get_bool(c, "mesh", "renumber");
        gp.error_text = err;
        gp.error_text_size = sizeof err;
        st = aeroserv_mesh_create_generated(&gp, &mesh);
        aeroserv_airfoil_destroy(af);
    }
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

/* Shortest text that reads back as v. */
static void format_real(double v, char *buf, size_t size)
{
    snprintf(buf, size, "%.15g", v);
    if (strtod(buf, NULL) != v) snprintf(buf, size, "%.17g", v);
}

void app_key_origin(const aeroserv_case *c, const char *section, const char *key, char *buf, size_t size)
{
    char val[512] = "";
    double r;
    long i;
    int b;
    const char *s;
    if (aeroserv_case_get_real(c, section, key, &r) == AEROSERV_OK)
        format_real(r, val, sizeof val);
    else if (aeroserv_case_get_int(c, section, key, &i) == AEROSERV_OK)
        snprintf(val, sizeof val, "%ld", i);
    else if (aeroserv_case_get_bool(c, section, key, &b) == AEROSERV_OK)
        snprintf(val, sizeof val, "%s", b ? "true" : "false");
    else if (aeroserv_case_get_string(c, section, key, &s) == AEROSERV_OK)
        snprintf(val, sizeof val, "%s", s);
    const char *file = NULL;
    long line = 0;
    aeroserv_case_get_source(c, section, key, &file, &line);
    if (!file) file = "?";
    if (line > 0)
        snprintf(buf, size, "%s:%ld: [%s] %s = %s", file, line, section, key, val);
    else
        snprintf(buf, size, "%s: [%s] %s = %s", file, section, key, val);
}

void app_report_refusal(const aeroserv_case *c, const char *msg, const app_key_map *map, size_t n)
{
    for (size_t k = 0; k < n; k++) {
        if (strstr(msg, map[k].pattern)) {
            char origin[1024];
            app_key_origin(c, map[k].section, map[k].key, origin, sizeof origin);
            app_error("%s: refused: %s", origin, msg);
            return;
        }
    }
    app_error("%s", msg);
}

/* Library names of the flow solver's parameters and the case keys they come from. */
static const app_key_map flow_keys[] = {
    {"mach = ", "flow", "mach"},
    {"alpha_deg = ", "flow", "alpha"},
    {"gamma = ", "flow", "gamma"},
    {"cfl = ", "flow", "cfl"},
    {"k2 = ", "flow", "k2"},
    {"k4 = ", "flow", "k4"},
    {"jst_smoothing = ", "flow", "jst_smoothing"},
    {"irs_eps = ", "steady", "irs_eps"},
    {"moment or hinge point", "flow", "moment_x"},
    {"max_iter = ", "steady", "max_iter"},
    {"orders = ", "steady", "orders"},
    {"LU-SGS needs", "steady", "cfl_max"},
    {"unknown scheme", "steady", "scheme"},
};

aeroserv_flow *app_create_flow(const aeroserv_case *c, const aeroserv_mesh *mesh)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = mesh;
    fp.mach = get_real(c, "flow", "mach");
    fp.alpha_deg = get_real(c, "flow", "alpha");
    fp.gamma = get_real(c, "flow", "gamma");
    fp.k2 = get_real(c, "flow", "k2");
    fp.k4 = get_real(c, "flow", "k4");
    fp.jst_smoothing = get_real(c, "flow", "jst_smoothing");
    fp.cfl = get_real(c, "flow", "cfl");
    fp.irs_eps = get_real(c, "steady", "irs_eps");
    fp.moment_x = get_real(c, "flow", "moment_x");
    fp.moment_y = get_real(c, "flow", "moment_y");
    fp.hinge_x = get_real(c, "flow", "hinge_x");
    fp.hinge_y = get_real(c, "flow", "hinge_y");
    fp.error_text = err;
    fp.error_text_size = sizeof err;
    aeroserv_flow *flow = NULL;
    aeroserv_status st = aeroserv_flow_create(&fp, &flow);
    if (st != AEROSERV_OK) {
        app_report_refusal(c, err[0] ? err : aeroserv_strerror(st), flow_keys, sizeof flow_keys / sizeof flow_keys[0]);
        return NULL;
    }
    return flow;
}

void app_steady_opts(const aeroserv_case *c, aeroserv_flow_steady_opts *o)
{
    aeroserv_flow_steady_opts_init(o);
    o->max_iter = (int)get_int(c, "steady", "max_iter");
    o->orders = get_real(c, "steady", "orders");
    o->load_tol = get_real(c, "steady", "load_tol");
    o->progress_every = (int)get_int(c, "steady", "progress_every");
    {
        const char *sch = get_str(c, "steady", "scheme");
        o->scheme = strcmp(sch, "rk5") == 0      ? AEROSERV_STEADY_RK5
                     : strcmp(sch, "newton") == 0 ? AEROSERV_STEADY_NEWTON
                                                  : AEROSERV_STEADY_LUSGS;
    }
    o->cfl_start = get_real(c, "steady", "cfl_start");
    o->cfl_max = get_real(c, "steady", "cfl_max");
    o->cfl_growth = get_real(c, "steady", "cfl_growth");
    o->omega = get_real(c, "steady", "omega");
}

void app_report_flow_error(const aeroserv_case *c, const aeroserv_flow *flow, aeroserv_status st)
{
    const char *msg = aeroserv_flow_last_error(flow);
    if (st == AEROSERV_ERR_OUT_OF_RANGE || st == AEROSERV_ERR_INVALID_ARG)
        app_report_refusal(c, msg[0] ? msg : aeroserv_strerror(st), flow_keys, sizeof flow_keys / sizeof flow_keys[0]);
    else
        app_error("%s", msg[0] ? msg : aeroserv_strerror(st));
}

aeroserv_deformer *app_create_deformer(const aeroserv_case *c, const aeroserv_mesh *mesh, double pivot_x,
                                       double pivot_y, double hinge_x, double hinge_y, const app_key_map *origin,
                                       size_t n_origin)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_deformer_params dp;
    aeroserv_deformer_params_init(&dp);
    dp.mesh = mesh;
    dp.pivot_x = pivot_x;
    dp.pivot_y = pivot_y;
    dp.hinge_x = hinge_x;
    dp.hinge_y = hinge_y;
    dp.submesh_radius = app_real(c, "deform", "submesh_radius");
    dp.sor_sweeps = (int)app_int(c, "deform", "sor_sweeps");
    dp.sor_omega = app_real(c, "deform", "sor_omega");
    dp.error_text = err;
    dp.error_text_size = sizeof err;
    aeroserv_deformer *d = NULL;
    aeroserv_status st = aeroserv_deformer_create(&dp, &d);
    if (st != AEROSERV_OK) {
        app_key_map map[16];
        static const app_key_map deform_keys[] = {
            {"submesh_radius = ", "deform", "submesh_radius"},
            {"sor_sweeps = ", "deform", "sor_sweeps"},
            {"sor_omega = ", "deform", "sor_omega"},
        };
        size_t n = 0;
        for (size_t k = 0; k < n_origin && n < 12; k++) map[n++] = origin[k];
        for (size_t k = 0; k < sizeof deform_keys / sizeof deform_keys[0]; k++) map[n++] = deform_keys[k];
        app_report_refusal(c, err[0] ? err : aeroserv_strerror(st), map, n);
        return NULL;
    }
    return d;
}

void app_structure_params(const aeroserv_case *c, double mach, aeroserv_structure_params *sp)
{
    aeroserv_structure_params_init(sp);
    sp->a = app_real(c, "structure", "a");
    sp->x_alpha = app_real(c, "structure", "x_alpha");
    sp->r_alpha2 = app_real(c, "structure", "r_alpha2");
    sp->omega_h_ratio = app_real(c, "structure", "omega_h_ratio");
    sp->mu = app_real(c, "structure", "mu");
    sp->c_beta = app_real(c, "structure", "c_beta");
    sp->x_beta = app_real(c, "structure", "x_beta");
    sp->r_beta2 = app_real(c, "structure", "r_beta2");
    sp->omega_beta_ratio = app_real(c, "structure", "omega_beta_ratio");
    sp->eta = app_real(c, "structure", "eta");
    sp->zeta_h = app_real(c, "structure", "zeta_h");
    sp->zeta_alpha = app_real(c, "structure", "zeta_alpha");
    sp->zeta_beta = app_real(c, "structure", "zeta_beta");
    sp->u_reduced = app_real(c, "structure", "u_reduced");
    sp->mach = mach;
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

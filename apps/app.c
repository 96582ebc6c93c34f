#include "app.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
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

aeroserv_case *app_load_case(const app_options *o)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_case_params cp;
    aeroserv_case_params_init(&cp);
    cp.path = o->case_path;
    cp.error_text = err;
    cp.error_text_size = sizeof err;
    aeroserv_case *c = NULL;
    aeroserv_status st = aeroserv_case_create(&cp, &c);
    if (st != AEROSERV_OK) {
        app_error("%s", err[0] ? err : aeroserv_strerror(st));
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

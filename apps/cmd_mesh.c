/* aeroserv mesh: generate or read a mesh, print its quality, write VTU and PNG pictures. */
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "app.h"

static void report(const aeroserv_mesh *m, const char *what)
{
    aeroserv_mesh_counts n;
    aeroserv_mesh_quality q;
    aeroserv_mesh_get_counts(m, &n);
    aeroserv_mesh_get_quality(m, &q);
    printf("mesh: %s\n", what);
    printf("  nodes              %zu\n", n.n_nodes);
    printf("  cells              %zu (%zu triangles, %zu quadrilaterals)\n", n.n_cells, n.n_triangles, n.n_quads);
    printf("  edges              %zu\n", n.n_edges);
    printf("  boundary faces     %zu\n", n.n_boundary_faces);
    for (size_t k = 0; k < n.n_markers; k++) {
        const char *name;
        aeroserv_bc bc;
        size_t nf;
        aeroserv_mesh_get_marker(m, k, &name, &bc, &nf);
        printf("    marker %-12s %zu faces, %s\n", name, nf,
               bc == AEROSERV_BC_WALL ? "wall" : bc == AEROSERV_BC_FARFIELD ? "far field" : "unmapped");
    }
    printf("  wall nodes         %zu\n", n.n_wall_nodes);
    printf("  far-field nodes    %zu\n", n.n_farfield_nodes);
    printf("  cell area          min %.4g  max %.4g  (sum %.10g)\n", q.min_area, q.max_area, q.domain_area);
    printf("  edge length        min %.4g  max %.4g\n", q.min_edge, q.max_edge);
    printf("  first wall spacing %.4g\n", q.wall_min_height);
    printf("  max aspect ratio   %.4g\n", q.max_aspect);
    printf("  min angle          %.3g deg\n", q.min_angle_deg);
    printf("  inverted cells     %zu\n", q.n_inverted);
}

static int write_png(const aeroserv_mesh *m, const char *dir, const char *title)
{
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    double *x = malloc(n.n_nodes * sizeof *x), *y = malloc(n.n_nodes * sizeof *y);
    int *e = malloc(2 * n.n_edges * sizeof *e);
    int *w = malloc((n.n_wall_nodes + 1) * sizeof *w);
    int rc = -1;
    char dat[4096], dat_tmp[4200];
    app_path(dat, sizeof dat, dir, "mesh_edges.dat");
    snprintf(dat_tmp, sizeof dat_tmp, "%s.tmp", dat);
    FILE *f = NULL;
    if (!x || !y || !e || !w) goto out;
    aeroserv_mesh_get_coords(m, x, y, n.n_nodes);
    aeroserv_mesh_get_edges(m, e, NULL, NULL, n.n_edges);
    size_t nw = n.n_wall_nodes;
    if (aeroserv_mesh_get_wall_nodes(m, w, nw) != AEROSERV_OK) nw = 0;
    f = fopen(dat_tmp, "w");
    if (!f) {
        app_error("%s: cannot write", dat_tmp);
        goto out;
    }
    for (size_t k = 0; k < n.n_edges; k++)
        fprintf(f, "%.9g %.9g\n%.9g %.9g\n\n", x[e[2 * k]], y[e[2 * k]], x[e[2 * k + 1]], y[e[2 * k + 1]]);
    fprintf(f, "\n");
    for (size_t k = 0; k <= nw && nw; k++) fprintf(f, "%.9g %.9g\n", x[w[k % nw]], y[w[k % nw]]);
    if (fclose(f) != 0 || rename(dat_tmp, dat) != 0) {
        app_error("%s: cannot write", dat);
        f = NULL;
        goto out;
    }
    f = NULL;
    rc = 0;
    const char *views[2][2] = {{"mesh_near.png", "set xrange [-0.35:1.35]; set yrange [-0.6:0.6]"},
                               {"mesh_far.png", "set xrange [-26:27]; set yrange [-26:26]"}};
    for (int v = 0; v < 2; v++) {
        char png[4096], tmp[4200], script[12000];
        app_path(png, sizeof png, dir, views[v][0]);
        snprintf(tmp, sizeof tmp, "%s.tmp.png", png);
        snprintf(script, sizeof script,
                 "set terminal pngcairo size 1400,1000 font 'sans,14'\n"
                 "set output '%s'\n"
                 "set size ratio -1\n%s\n"
                 "set title \"%s\" noenhanced\n"
                 "set xlabel 'x/c'; set ylabel 'y/c'\n"
                 "plot '%s' index 0 with lines lw 0.6 lc rgb '#3060a0' notitle%s\n",
                 tmp, views[v][1], title, dat,
                 nw ? ", '' index 1 with lines lw 2 lc rgb '#c03020' title 'wall'" : "");
        int g = app_gnuplot(script, tmp, png);
        if (g != 0) {
            rc = g;
            break;
        }
    }
out:
    if (f) fclose(f);
    free(x);
    free(y);
    free(e);
    free(w);
    return rc;
}

int cmd_mesh(const app_options *o)
{
    aeroserv_case *c = app_load_case(o);
    if (!c) return 1;
    int rc = 1;
    aeroserv_mesh *m = NULL;
    double *area = NULL, *ids = NULL;
    char dir[4096];
    if (app_output_dir(c, dir, sizeof dir) != 0) goto out;
    m = app_build_mesh(c);
    if (!m) goto out;
    const char *src = "", *name = "";
    aeroserv_case_get_string(c, "mesh", "source", &src);
    char what[512];
    if (strcmp(src, "file") == 0) {
        aeroserv_case_get_string(c, "mesh", "file", &name);
        snprintf(what, sizeof what, "read from %s", name);
    } else {
        aeroserv_case_get_string(c, "airfoil", "name", &name);
        const char *file = "";
        aeroserv_case_get_string(c, "airfoil", "file", &file);
        snprintf(what, sizeof what, "O-mesh generated around %s", file[0] ? file : name);
    }
    if (!o->quiet) report(m, what);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    int vtu = 1, su2 = 0, png = 1;
    aeroserv_case_get_bool(c, "output", "vtu", &vtu);
    aeroserv_case_get_bool(c, "output", "su2", &su2);
    aeroserv_case_get_bool(c, "output", "png", &png);
    char path[4200];
    if (vtu) {
        area = malloc(n.n_nodes * sizeof *area);
        ids = malloc(n.n_nodes * sizeof *ids);
        int *oid = malloc(n.n_nodes * sizeof *oid);
        if (!area || !ids || !oid) {
            free(oid);
            app_error("out of memory");
            goto out;
        }
        aeroserv_mesh_get_dual_areas(m, area, n.n_nodes);
        aeroserv_mesh_get_original_ids(m, oid, n.n_nodes);
        for (size_t i = 0; i < n.n_nodes; i++) ids[i] = oid[i];
        free(oid);
        aeroserv_mesh_field fields[2] = {{"dual_area", area, 1}, {"original_id", ids, 1}};
        app_path(path, sizeof path, dir, "mesh.vtu");
        if (aeroserv_mesh_write_vtu(m, path, fields, 2) != AEROSERV_OK) {
            app_error("%s", aeroserv_mesh_last_error(m));
            goto out;
        }
        if (!o->quiet) printf("wrote %s\n", path);
    }
    if (su2) {
        app_path(path, sizeof path, dir, "mesh.su2");
        if (aeroserv_mesh_write_su2(m, path) != AEROSERV_OK) {
            app_error("%s", aeroserv_mesh_last_error(m));
            goto out;
        }
        if (!o->quiet) printf("wrote %s\n", path);
    }
    if (png && !o->no_png) {
        char title[700];
        snprintf(title, sizeof title, "%s: %zu nodes, %zu cells", what, n.n_nodes, n.n_cells);
        int g = write_png(m, dir, title);
        if (g < 0) goto out;
        if (g == 0 && !o->quiet) printf("wrote %s/mesh_near.png and %s/mesh_far.png\n", dir, dir);
    }
    rc = 0;
out:
    free(area);
    free(ids);
    aeroserv_mesh_destroy(m);
    aeroserv_case_destroy(c);
    return rc;
}

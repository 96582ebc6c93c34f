/* Validation: steady NACA 0012 at M 0.8, alpha 1.25 deg (and M 0.5) on SU2's mesh and on
 * three nested generated O-meshes (each twice as fine in each direction), with far-field
 * and trailing-edge studies. Prints a table; writes steady_naca0012.csv.
 *   steady_naca0012 SHARED_DATA_DIR OUT_DIR [levels=3] */
#include <aeroserv/aeroserv.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef struct result {
    char label[96];
    size_t nodes;
    double mach, cl, cd, cm, xu, xl, orders, seconds;
    int iters;
} result;

static aeroserv_mesh *gen(int ns, int nl, double h0, double R, int open_te)
{
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA0012";
    ap.open_te = open_te;
    aeroserv_airfoil *af = NULL;
    if (aeroserv_airfoil_create(&ap, &af) != AEROSERV_OK) exit(1);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = af;
    gp.n_surface = ns;
    gp.n_layers = nl;
    gp.first_height = h0;
    gp.farfield_radius = R;
    char err[512];
    gp.error_text = err;
    gp.error_text_size = sizeof err;
    aeroserv_mesh *m = NULL;
    if (aeroserv_mesh_create_generated(&gp, &m) != AEROSERV_OK) {
        fprintf(stderr, "%s\n", err);
        exit(1);
    }
    aeroserv_airfoil_destroy(af);
    return m;
}

static result solve(aeroserv_mesh *m, double mach, const char *label)
{
    result r;
    memset(&r, 0, sizeof r);
    snprintf(r.label, sizeof r.label, "%s", label);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    r.nodes = n.n_nodes;
    r.mach = mach;
    aeroserv_flow_params fp;
    aeroserv_flow_params_init(&fp);
    fp.mesh = m;
    fp.mach = mach;
    fp.alpha_deg = 1.25;
    aeroserv_flow *f = NULL;
    if (aeroserv_flow_create(&fp, &f) != AEROSERV_OK) exit(1);
    aeroserv_flow_steady_opts o;
    aeroserv_flow_steady_opts_init(&o);
    o.max_iter = 100000;
    aeroserv_flow_steady_report rep;
    double t0 = now();
    aeroserv_status st = aeroserv_flow_solve_steady(f, &o, &rep);
    r.seconds = now() - t0;
    if (st != AEROSERV_OK) fprintf(stderr, "%s: %s\n", label, aeroserv_flow_last_error(f));
    aeroserv_flow_loads L;
    aeroserv_flow_get_loads(f, &L);
    r.cl = L.cl;
    r.cd = L.cd;
    r.cm = L.cm;
    r.iters = rep.iterations;
    r.orders = rep.orders;
    aeroserv_flow_get_shocks(f, &r.xu, &r.xl, NULL);
    aeroserv_flow_destroy(f);
    printf("%-34s %8zu  M %.2f  Cl %.5f  Cd %.5f  Cm %+.5f  shocks %.4f %.4f  %6d it %5.2f orders %7.1f s\n", r.label,
           r.nodes, mach, r.cl, r.cd, r.cm, r.xu, r.xl, r.iters, r.orders, r.seconds);
    fflush(stdout);
    return r;
}

int main(int argc, char **argv)
{
    if (argc < 3) {
        fprintf(stderr, "usage: steady_naca0012 SHARED_DATA_DIR OUT_DIR [levels]\n");
        return 2;
    }
    int levels = argc > 3 ? atoi(argv[3]) : 3;
    char path[1024], csv[1024];
    snprintf(path, sizeof path, "%s/mesh_NACA0012_inv.su2", argv[1]);
    snprintf(csv, sizeof csv, "%s/steady_naca0012.csv", argv[2]);
    result res[32];
    int nr = 0;
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    rp.path = path;
    aeroserv_mesh *m = NULL;
    if (aeroserv_mesh_create_from_file(&rp, &m) != AEROSERV_OK) return 1;
    res[nr++] = solve(m, 0.8, "SU2 mesh (R = 20 c)");
    res[nr++] = solve(m, 0.5, "SU2 mesh (R = 20 c)");
    aeroserv_mesh_destroy(m);
    /* nested O-meshes, far field 25 c */
    for (int l = 0; l < levels; l++) {
        int ns = 128 << l, nl = 32 << l;
        double h0 = 0.004 / (1 << l);
        char label[96];
        snprintf(label, sizeof label, "O-mesh %dx%d (R = 25 c)", ns, nl);
        m = gen(ns, nl, h0, 25, 0);
        res[nr++] = solve(m, 0.8, label);
        res[nr++] = solve(m, 0.5, label);
        aeroserv_mesh_destroy(m);
    }
    /* far-field distance on the medium mesh */
    double radii[4] = {50, 100, 200, 400};
    for (int k = 0; k < 4; k++) {
        char label[96];
        snprintf(label, sizeof label, "O-mesh 256x%d (R = %g c)", 64 + 8 * (k + 1), radii[k]);
        m = gen(256, 64 + 8 * (k + 1), 0.002, radii[k], 0);
        res[nr++] = solve(m, 0.8, label);
        res[nr++] = solve(m, 0.5, label);
        aeroserv_mesh_destroy(m);
    }
    /* blunt trailing edge (the original NACA formula) on the medium mesh */
    m = gen(256, 64, 0.002, 25, 1);
    res[nr++] = solve(m, 0.8, "O-mesh 256x64 blunt TE (R = 25 c)");
    res[nr++] = solve(m, 0.5, "O-mesh 256x64 blunt TE (R = 25 c)");
    aeroserv_mesh_destroy(m);
    FILE *f = fopen(csv, "w");
    if (!f) return 1;
    fprintf(f, "label,nodes,mach,cl,cd,cm,x_shock_upper,x_shock_lower,iterations,orders,seconds\n");
    for (int k = 0; k < nr; k++)
        fprintf(f, "\"%s\",%zu,%.2f,%.6f,%.6f,%.6f,%.5f,%.5f,%d,%.2f,%.2f\n", res[k].label, res[k].nodes,
                res[k].mach, res[k].cl, res[k].cd, res[k].cm, res[k].xu, res[k].xl, res[k].iters, res[k].orders,
                res[k].seconds);
    fclose(f);
    /* Richardson extrapolation of the nested meshes (entries 2, 4, 6 at M 0.8) */
    if (levels >= 3) {
        for (int s = 0; s < 2; s++) {
            double c1 = res[2 + s].cl, c2 = res[4 + s].cl, c3 = res[6 + s].cl;
            double p = log(fabs((c1 - c2) / (c2 - c3))) / log(2.0);
            double ext = c3 + (c3 - c2) / (pow(2.0, p) - 1.0);
            printf("M %.1f: observed order %.2f, Richardson-extrapolated Cl %.5f (R = 25 c)\n", s ? 0.5 : 0.8, p, ext);
        }
    }
    return 0;
}

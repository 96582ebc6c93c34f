/* Small helpers shared by the benchmark programs (public API only). */
#ifndef AEROSERV_BENCH_COMMON_H
#define AEROSERV_BENCH_COMMON_H

#include <aeroserv/aeroserv.h>
#include <stdio.h>
#include <stdlib.h>
#include <sys/resource.h>
#include <time.h>

static inline double bench_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double bench_peak_mib(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0;
}

/* A mesh from a file (.su2/.msh) or a generated O-mesh "NACA0012:ns:nl". */
static inline aeroserv_mesh *bench_mesh(const char *spec)
{
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_mesh *m = NULL;
    aeroserv_status st;
    int ns = 128, nl = 32;
    char name[64] = "NACA0012";
    if (sscanf(spec, "%63[^:]:%d:%d", name, &ns, &nl) >= 1 && (spec[0] == 'N' || spec[0] == 'n')) {
        aeroserv_airfoil_params ap;
        aeroserv_airfoil_params_init(&ap);
        ap.name = name;
        aeroserv_airfoil *af = NULL;
        st = aeroserv_airfoil_create(&ap, &af);
        if (st == AEROSERV_OK) {
            aeroserv_mesh_gen_params gp;
            aeroserv_mesh_gen_params_init(&gp);
            gp.airfoil = af;
            gp.n_surface = ns;
            gp.n_layers = nl;
            gp.first_height = 0.004 * 128.0 / ns;
            gp.error_text = err;
            gp.error_text_size = sizeof err;
            st = aeroserv_mesh_create_generated(&gp, &m);
        }
        aeroserv_airfoil_destroy(af);
    } else {
        aeroserv_mesh_read_params rp;
        aeroserv_mesh_read_params_init(&rp);
        rp.path = spec;
        rp.error_text = err;
        rp.error_text_size = sizeof err;
        st = aeroserv_mesh_create_from_file(&rp, &m);
    }
    if (st != AEROSERV_OK) {
        fprintf(stderr, "bench: %s: %s\n", spec, err);
        exit(1);
    }
    return m;
}

#endif

/* A small external program built against the installed libaeroserv. */
#include <aeroserv/aeroserv.h>
#include <stdio.h>

int main(void)
{
    if (aeroserv_version() != AEROSERV_VERSION_NUMBER) {
        fprintf(stderr, "header %s, library %s\n", AEROSERV_VERSION_STRING, aeroserv_version_string());
        return 1;
    }
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = "NACA0012";
    aeroserv_airfoil *af = NULL;
    if (aeroserv_airfoil_create(&ap, &af) != AEROSERV_OK) return 1;
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = af;
    gp.n_surface = 32;
    gp.n_layers = 8;
    aeroserv_mesh *m = NULL;
    aeroserv_status st = aeroserv_mesh_create_generated(&gp, &m);
    aeroserv_airfoil_destroy(af);
    if (st != AEROSERV_OK) {
        fprintf(stderr, "%s\n", aeroserv_strerror(st));
        return 1;
    }
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    printf("consumer: libaeroserv %s, mesh of %zu nodes\n", aeroserv_version_string(), n.n_nodes);
    aeroserv_mesh_destroy(m);
    return n.n_nodes == 256 ? 0 : 1;
}

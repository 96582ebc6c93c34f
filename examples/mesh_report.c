/* mesh_report: read a mesh file (SU2 or Gmsh) or generate an O-mesh around a NACA
 * section, then print its size and quality and write it for ParaView.
 *
 *   mesh_report [mesh.su2|mesh.msh|NACAxxxx] [out.vtu]
 *
 * Uses the public API only. */
#include <aeroserv/aeroserv.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int is_mesh_file(const char *s)
{
    size_t n = strlen(s);
    return (n > 4 && strcmp(s + n - 4, ".su2") == 0) || (n > 4 && strcmp(s + n - 4, ".msh") == 0);
}

int main(int argc, char **argv)
{
    const char *what = argc > 1 ? argv[1] : "NACA0012";
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    aeroserv_mesh *mesh = NULL;
    aeroserv_status st;

    if (is_mesh_file(what)) {
        aeroserv_mesh_read_params rp;
        aeroserv_mesh_read_params_init(&rp);
        rp.path = what;
        rp.error_text = err;
        rp.error_text_size = sizeof err;
        st = aeroserv_mesh_create_from_file(&rp, &mesh);
    } else {
        aeroserv_airfoil_params ap;
        aeroserv_airfoil_params_init(&ap);
        ap.name = what;
        ap.error_text = err;
        ap.error_text_size = sizeof err;
        aeroserv_airfoil *af = NULL;
        st = aeroserv_airfoil_create(&ap, &af);
        if (st == AEROSERV_OK) {
            aeroserv_mesh_gen_params gp;
            aeroserv_mesh_gen_params_init(&gp);
            gp.airfoil = af; /* borrowed during create only */
            gp.error_text = err;
            gp.error_text_size = sizeof err;
            st = aeroserv_mesh_create_generated(&gp, &mesh);
        }
        aeroserv_airfoil_destroy(af);
    }
    if (st != AEROSERV_OK) {
        fprintf(stderr, "mesh_report: %s (%s)\n", err, aeroserv_status_name(st));
        return 1;
    }

    aeroserv_mesh_counts n;
    aeroserv_mesh_quality q;
    aeroserv_mesh_get_counts(mesh, &n);
    aeroserv_mesh_get_quality(mesh, &q);
    printf("%s: %zu nodes, %zu cells, %zu edges, %zu wall nodes, %zu far-field nodes\n", what, n.n_nodes,
           n.n_cells, n.n_edges, n.n_wall_nodes, n.n_farfield_nodes);
    printf("cell area %.3g .. %.3g, max aspect ratio %.3g, first wall spacing %.3g\n", q.min_area, q.max_area,
           q.max_aspect, q.wall_min_height);

    /* a node field: the median-dual areas the flow solver uses */
    double *area = malloc(n.n_nodes * sizeof *area);
    if (!area) return 1;
    aeroserv_mesh_get_dual_areas(mesh, area, n.n_nodes);
    double sum = 0;
    for (size_t i = 0; i < n.n_nodes; i++) sum += area[i];
    printf("sum of dual areas %.12g (domain area %.12g)\n", sum, q.domain_area);
    if (argc > 2) {
        aeroserv_mesh_field f = {"dual_area", area, 1};
        st = aeroserv_mesh_write_vtu(mesh, argv[2], &f, 1);
        if (st != AEROSERV_OK) fprintf(stderr, "mesh_report: %s\n", aeroserv_mesh_last_error(mesh));
    }
    free(area);
    aeroserv_mesh_destroy(mesh);
    return st == AEROSERV_OK ? 0 : 1;
}

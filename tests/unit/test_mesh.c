/* Unit tests of lib/mesh: generator, median-dual metrics, quality, renumbering, wall
 * ordering, markers, VTU output; the metric checks also on SU2's NACA 0012 mesh. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/aeroserv.h"
#include "mesh/mesh_internal.h"

static aeroserv_airfoil *make_airfoil(const char *name, int open_te)
{
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = name;
    ap.open_te = open_te;
    aeroserv_airfoil *af = NULL;
    assert_int_equal(aeroserv_airfoil_create(&ap, &af), AEROSERV_OK);
    return af;
}

static aeroserv_mesh *make_mesh(const char *name, int open_te, int ns, int nl, aeroserv_cell_type cells)
{
    aeroserv_airfoil *af = make_airfoil(name, open_te);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = af;
    if (ns) gp.n_surface = ns;
    if (nl) gp.n_layers = nl;
    gp.cells = cells;
    char err[512] = "";
    gp.error_text = err;
    gp.error_text_size = sizeof err;
    aeroserv_mesh *m = NULL;
    aeroserv_status st = aeroserv_mesh_create_generated(&gp, &m);
    if (st != AEROSERV_OK) print_error("%s: %s\n", name, err);
    assert_int_equal(st, AEROSERV_OK);
    aeroserv_airfoil_destroy(af);
    return m;
}

/* Dual areas sum to the domain area (far-field polygon minus airfoil polygon) and every
 * control volume closes (interior: sum of dual normals zero; boundary: with the boundary
 * normals). Returns the worst closure relative to the node's largest normal. */
static double check_metrics(const aeroserv_mesh *m)
{
    const size_t nn = m->nn;
    double far_area = 0, wall_area = 0;
    for (size_t f = 0; f < m->nbf; f++) {
        int a = m->bf_nodes[2 * f], b = m->bf_nodes[2 * f + 1];
        double s = 0.5 * (m->x[a] * m->y[b] - m->x[b] * m->y[a]);
        if (m->markers[m->bf_marker[f]].bc == AEROSERV_BC_FARFIELD) far_area += s;
        else wall_area -= s;
    }
    assert_true(far_area > 0);
    assert_true(wall_area > 0);
    double sum = 0;
    for (size_t i = 0; i < nn; i++) {
        assert_true(m->vol[i] > 0);
        sum += m->vol[i];
    }
    double domain = far_area - wall_area;
    double rel = fabs(sum - domain) / domain;
    if (rel > 1e-12) print_error("dual area sum %.17g vs domain %.17g (rel %.3g)\n", sum, domain, rel);
    assert_true(rel <= 1e-12);
    double *sx = calloc(nn, sizeof *sx), *sy = calloc(nn, sizeof *sy), *mx = calloc(nn, sizeof *mx);
    for (size_t k = 0; k < m->ne; k++) {
        int i = m->edge[2 * k], j = m->edge[2 * k + 1];
        assert_true(i < j);
        sx[i] += m->enx[k];
        sy[i] += m->eny[k];
        sx[j] -= m->enx[k];
        sy[j] -= m->eny[k];
        double l = hypot(m->enx[k], m->eny[k]);
        if (l > mx[i]) mx[i] = l;
        if (l > mx[j]) mx[j] = l;
    }
    double worst = 0;
    for (size_t i = 0; i < nn; i++) {
        double l = hypot(m->bnx[i], m->bny[i]);
        if (l > mx[i]) mx[i] = l;
        double r = hypot(sx[i] + m->bnx[i], sy[i] + m->bny[i]) / mx[i];
        if (r > worst) worst = r;
    }
    free(sx);
    free(sy);
    free(mx);
    if (worst > 1e-13) print_error("worst closure %.3g\n", worst);
    assert_true(worst <= 1e-13);
    return worst;
}

static void test_default_mesh(void **state)
{
    (void)state;
    aeroserv_mesh *m = make_mesh("NACA0012", 0, 0, 0, AEROSERV_CELL_TRIANGLE);
    aeroserv_mesh_counts n;
    assert_int_equal(aeroserv_mesh_get_counts(m, &n), AEROSERV_OK);
    assert_int_equal(n.n_nodes, 4096);
    assert_int_equal(n.n_wall_nodes, 128);
    assert_int_equal(n.n_farfield_nodes, 128);
    assert_int_equal(n.n_cells, 2 * 128 * 31);
    assert_int_equal(n.n_triangles, n.n_cells);
    assert_int_equal(n.n_edges, n.n_nodes + n.n_cells); /* Euler: V - E + F = 0 (annulus) */
    aeroserv_mesh_quality q;
    assert_int_equal(aeroserv_mesh_get_quality(m, &q), AEROSERV_OK);
    assert_int_equal(q.n_inverted, 0);
    assert_true(q.min_area > 0);
    assert_true(fabs(q.wall_min_height - 0.004) < 1e-3);
    check_metrics(m);
    /* far field is the circle of radius 25 about mid-chord */
    for (size_t k = 0; k < m->nfar; k++) {
        int i = m->far[k];
        assert_true(fabs(hypot(m->x[i] - 0.5, m->y[i]) - 25.0) < 1e-12);
    }
    aeroserv_mesh_destroy(m);
}

static void test_symmetric_mesh_is_mirror_exact(void **state)
{
    (void)state;
    aeroserv_mesh *m = make_mesh("NACA0012", 0, 64, 12, AEROSERV_CELL_TRIANGLE);
    /* every node has its mirror image bit for bit; dual areas agree to round-off */
    size_t found = 0;
    for (size_t i = 0; i < m->nn; i++) {
        for (size_t j = 0; j < m->nn; j++) {
            if (m->x[j] == m->x[i] && m->y[j] == -m->y[i]) {
                found++;
                assert_true(fabs(m->vol[j] - m->vol[i]) <= 1e-14 * m->vol[i]);
                break;
            }
        }
    }
    assert_int_equal(found, m->nn);
    aeroserv_mesh_destroy(m);
}

static void test_wall_ordering(void **state)
{
    (void)state;
    aeroserv_mesh *m = make_mesh("NACA2412", 0, 96, 16, AEROSERV_CELL_TRIANGLE);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    int *w = malloc(n.n_wall_nodes * sizeof *w);
    assert_int_equal(aeroserv_mesh_get_wall_nodes(m, w, n.n_wall_nodes), AEROSERV_OK);
    /* starts at the trailing edge, goes over the upper surface first */
    assert_true(fabs(m->x[w[0]] - 1.0) < 1e-12);
    assert_true(m->y[w[1]] > m->y[w[n.n_wall_nodes - 1]]);
    /* counter-clockwise: positive polygon area */
    double a = 0;
    for (size_t k = 0; k < n.n_wall_nodes; k++) {
        int i = w[k], j = w[(k + 1) % n.n_wall_nodes];
        a += m->x[i] * m->y[j] - m->x[j] * m->y[i];
    }
    assert_true(a > 0);
    /* wrong size */
    assert_int_equal(aeroserv_mesh_get_wall_nodes(m, w, 3), AEROSERV_ERR_SIZE_MISMATCH);
    assert_non_null(strstr(aeroserv_mesh_last_error(m), "array of 3 entries given, 96 needed"));
    free(w);
    check_metrics(m);
    aeroserv_mesh_destroy(m);
}

static void test_variants_valid(void **state)
{
    (void)state;
    const char *names[] = {"NACA0012", "NACA0006", "NACA2412", "NACA4412", "NACA64A006", "NACA64A010"};
    for (size_t k = 0; k < sizeof names / sizeof *names; k++) {
        for (int open = 0; open < 2; open++) {
            if (open && strstr(names[k], "64A")) continue;
            for (int cells = 0; cells < 2; cells++) {
                aeroserv_mesh *m = make_mesh(names[k], open, 96, 20, (aeroserv_cell_type)cells);
                aeroserv_mesh_quality q;
                aeroserv_mesh_get_quality(m, &q);
                assert_int_equal(q.n_inverted, 0);
                check_metrics(m);
                aeroserv_mesh_destroy(m);
            }
        }
    }
    /* fine and coarse */
    aeroserv_mesh *m = make_mesh("NACA0012", 0, 512, 128, AEROSERV_CELL_TRIANGLE);
    check_metrics(m);
    aeroserv_mesh_destroy(m);
    m = make_mesh("NACA0012", 0, 16, 4, AEROSERV_CELL_QUAD);
    check_metrics(m);
    aeroserv_mesh_destroy(m);
}

static void test_open_te_has_base(void **state)
{
    (void)state;
    aeroserv_mesh *m = make_mesh("NACA0012", 1, 128, 16, AEROSERV_CELL_TRIANGLE);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    int *w = malloc(n.n_wall_nodes * sizeof *w);
    assert_int_equal(aeroserv_mesh_get_wall_nodes(m, w, n.n_wall_nodes), AEROSERV_OK);
    /* node 0 is the middle of the blunt base */
    assert_true(fabs(m->x[w[0]] - 1.0) < 1e-12);
    assert_true(fabs(m->y[w[0]]) < 1e-15);
    assert_true(fabs(m->x[w[1]] - 1.0) < 1e-12);
    assert_true(m->y[w[1]] > 0.001);
    free(w);
    aeroserv_mesh_destroy(m);
}

static size_t bandwidth(const aeroserv_mesh *m)
{
    size_t b = 0;
    for (size_t k = 0; k < m->ne; k++) {
        size_t d = (size_t)(m->edge[2 * k + 1] - m->edge[2 * k]);
        if (d > b) b = d;
    }
    return b;
}

static void test_renumbering(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/mesh_NACA0012_inv.su2", AEROSERV_SHARED_DATA);
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    rp.path = path;
    rp.renumber = 0;
    aeroserv_mesh *m0 = NULL, *m1 = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m0), AEROSERV_OK);
    rp.renumber = 1;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m1), AEROSERV_OK);
    size_t b0 = bandwidth(m0), b1 = bandwidth(m1);
    print_message("SU2 NACA0012 bandwidth: file order %zu, RCM %zu\n", b0, b1);
    assert_true(b1 < b0);
    /* the renumbered mesh is the same mesh: coordinates through original ids */
    int *oid = malloc(m1->nn * sizeof *oid);
    assert_int_equal(aeroserv_mesh_get_original_ids(m1, oid, m1->nn), AEROSERV_OK);
    for (size_t i = 0; i < m1->nn; i++) {
        assert_true(m1->x[i] == m0->x[oid[i]]);
        assert_true(m1->y[i] == m0->y[oid[i]]);
        assert_true(fabs(m1->vol[i] - m0->vol[oid[i]]) <= 1e-14 * m0->vol[oid[i]]);
    }
    free(oid);
    aeroserv_mesh_destroy(m0);
    aeroserv_mesh_destroy(m1);
}

static void test_su2_mesh_metrics(void **state)
{
    (void)state;
    char path[512];
    snprintf(path, sizeof path, "%s/mesh_NACA0012_inv.su2", AEROSERV_SHARED_DATA);
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    rp.path = path;
    aeroserv_mesh *m = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_OK);
    aeroserv_mesh_counts n;
    aeroserv_mesh_get_counts(m, &n);
    assert_int_equal(n.n_nodes, 5233);
    assert_int_equal(n.n_cells, 10216);
    assert_int_equal(n.n_triangles, 10216);
    assert_int_equal(n.n_markers, 2);
    const char *name;
    aeroserv_bc bc;
    size_t nf;
    assert_int_equal(aeroserv_mesh_get_marker(m, 0, &name, &bc, &nf), AEROSERV_OK);
    assert_string_equal(name, "airfoil");
    assert_int_equal(bc, AEROSERV_BC_WALL);
    assert_int_equal(nf, 200);
    assert_int_equal(aeroserv_mesh_get_marker(m, 1, &name, &bc, &nf), AEROSERV_OK);
    assert_string_equal(name, "farfield");
    assert_int_equal(bc, AEROSERV_BC_FARFIELD);
    assert_int_equal(nf, 50);
    assert_int_equal(n.n_wall_nodes, 200);
    aeroserv_mesh_quality q;
    aeroserv_mesh_get_quality(m, &q);
    assert_int_equal(q.n_inverted, 0);
    double worst = check_metrics(m);
    print_message("SU2 NACA0012 mesh: worst closure %.3g, domain area %.12g\n", worst, q.domain_area);
    int *w = malloc(n.n_wall_nodes * sizeof *w);
    assert_int_equal(aeroserv_mesh_get_wall_nodes(m, w, n.n_wall_nodes), AEROSERV_OK);
    assert_true(fabs(m->x[w[0]] - 1.0) < 1e-6);
    assert_true(m->y[w[1]] > 0);
    free(w);
    assert_int_equal(aeroserv_mesh_get_marker(m, 2, &name, &bc, &nf), AEROSERV_ERR_OUT_OF_RANGE);
    aeroserv_mesh_destroy(m);
}

static void test_marker_mapping_errors(void **state)
{
    (void)state;
    char path[512], err[512];
    snprintf(path, sizeof path, "%s/mesh_NACA0012_inv.su2", AEROSERV_SHARED_DATA);
    aeroserv_mesh_read_params rp;
    aeroserv_mesh_read_params_init(&rp);
    rp.path = path;
    rp.wall_markers = "airfoil, flap";
    rp.error_text = err;
    rp.error_text_size = sizeof err;
    aeroserv_mesh *m = NULL;
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_ERR_BAD_MESH);
    assert_null(m);
    char want[700];
    snprintf(want, sizeof want, "%s: unknown marker 'flap' in wall_markers (the mesh has: airfoil, farfield)", path);
    assert_string_equal(err, want);
    rp.wall_markers = "airfoil";
    rp.farfield_markers = "airfoil";
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_ERR_BAD_MESH);
    snprintf(want, sizeof want, "%s: marker 'airfoil' is mapped both to the wall and to the far field", path);
    assert_string_equal(err, want);
    rp.farfield_markers = NULL;
    rp.path = "/nonexistent/x.su2";
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_ERR_IO);
    assert_string_equal(err, "/nonexistent/x.su2: cannot open: No such file or directory");
    rp.path = "mesh.cgns";
    assert_int_equal(aeroserv_mesh_create_from_file(&rp, &m), AEROSERV_ERR_UNSUPPORTED);
    assert_string_equal(err, "mesh.cgns: unknown mesh format (extension not .su2 or .msh; set the format)");
}

/* Raw meshes built by hand: the builder refuses inverted cells with their ids. */
static void raw_square(aeroserv__rawmesh *r, double x3)
{
    memset(r, 0, sizeof *r);
    r->nn = 4;
    r->x = malloc(4 * sizeof(double));
    r->y = malloc(4 * sizeof(double));
    double xs[4] = {0, 1, 1, x3}, ys[4] = {0, 0, 1, 1};
    memcpy(r->x, xs, sizeof xs);
    memcpy(r->y, ys, sizeof ys);
    r->nc = 2;
    r->cell_type = malloc(2 * sizeof(int));
    r->cell_nodes = malloc(8 * sizeof(int));
    int cn[8] = {0, 1, 2, -1, 0, 2, 3, -1};
    memcpy(r->cell_nodes, cn, sizeof cn);
    r->cell_type[0] = r->cell_type[1] = AEROSERV_CELL_TRIANGLE;
    r->nbf = 4;
    r->bf_nodes = malloc(8 * sizeof(int));
    r->bf_marker = malloc(4 * sizeof(int));
    int bf[8] = {0, 1, 1, 2, 2, 3, 3, 0};
    memcpy(r->bf_nodes, bf, sizeof bf);
    for (int k = 0; k < 4; k++) r->bf_marker[k] = 0;
    r->nmark = 1;
    r->marker_names = calloc(1, sizeof *r->marker_names);
    strcpy(r->marker_names[0], "farfield");
    r->fname = "square";
}

static void test_builder_refuses_inverted(void **state)
{
    (void)state;
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__rawmesh r;
    aeroserv_mesh *m = NULL;
    raw_square(&r, 0.0);
    assert_int_equal(aeroserv__mesh_build(&e, &r, NULL, &m), AEROSERV_OK);

    {
        double s = 0;
        for (size_t i = 0; i < m->nn; i++) s += m->vol[i];
        assert_true(fabs(s - 1.0) < 1e-15);
    }
    aeroserv_mesh_destroy(m);
    /* node 3 moved across the diagonal: cell 1 inverted */
    raw_square(&r, 2.0);
    assert_int_equal(aeroserv__mesh_build(&e, &r, NULL, &m), AEROSERV_ERR_BAD_MESH);
    assert_null(m);
    assert_string_equal(e.text, "square: 1 inverted or degenerate cell: 1 (area -0.5)");
    /* degenerate (collinear) cell */
    raw_square(&r, 0.0);
    r.y[3] = 0.0;
    r.x[3] = 0.5;
    assert_int_equal(aeroserv__mesh_build(&e, &r, NULL, &m), AEROSERV_ERR_BAD_MESH);
    assert_non_null(strstr(e.text, "inverted or degenerate cell"));
    /* boundary face that is not an edge */
    raw_square(&r, 0.0);
    r.bf_nodes[2] = 1;
    r.bf_nodes[3] = 3;
    assert_int_equal(aeroserv__mesh_build(&e, &r, NULL, &m), AEROSERV_ERR_BAD_MESH);
    assert_string_equal(e.text, "square: boundary face (1, 3) of marker 'farfield' is not an edge of any cell");
    /* boundary edge without a marker */
    raw_square(&r, 0.0);
    r.nbf = 3;
    assert_int_equal(aeroserv__mesh_build(&e, &r, NULL, &m), AEROSERV_ERR_BAD_MESH);
    assert_string_equal(e.text, "square: boundary edge (0, 3) belongs to no marker");


}

static void test_generator_bad_params(void **state)
{
    (void)state;
    aeroserv_airfoil *af = make_airfoil("NACA0012", 0);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    char err[512];
    gp.error_text = err;
    gp.error_text_size = sizeof err;
    aeroserv_mesh *m = NULL;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &m), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(err, "mesh generator: no airfoil given");
    gp.airfoil = af;
    gp.n_surface = 63;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &m), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "mesh generator: n_surface = 63 (even, >= 16): out of range");
    gp.n_surface = 64;
    gp.farfield_radius = NAN;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &m), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(err, "mesh generator: farfield_radius = nan (> 1 chord): out of range");
    gp.farfield_radius = 25;
    gp.first_height = 2.0;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &m), AEROSERV_ERR_OUT_OF_RANGE);
    assert_non_null(strstr(err, "first_height = 2"));
    assert_null(m);
    assert_int_equal(aeroserv_mesh_create_generated(NULL, &m), AEROSERV_ERR_INVALID_ARG);
    aeroserv_airfoil_destroy(af);
}

static void test_vtu_output(void **state)
{
    (void)state;
    aeroserv_mesh *m = make_mesh("NACA0012", 0, 16, 4, AEROSERV_CELL_TRIANGLE);
    char dir[] = "/tmp/aeroserv_vtu_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/m.vtu", dir);
    aeroserv_mesh_field f = {"dual_area", m->vol, 1};
    assert_int_equal(aeroserv_mesh_write_vtu(m, path, &f, 1), AEROSERV_OK);
    FILE *fp = fopen(path, "r");
    assert_non_null(fp);
    char buf[4096];
    size_t n = fread(buf, 1, sizeof buf - 1, fp);
    buf[n] = 0;
    fclose(fp);
    assert_non_null(strstr(buf, "<Piece NumberOfPoints=\"64\" NumberOfCells=\"96\">"));
    aeroserv_mesh_field bad = {"a\"b", m->vol, 1};
    assert_int_equal(aeroserv_mesh_write_vtu(m, path, &bad, 1), AEROSERV_ERR_INVALID_ARG);
    char bad_path[300];
    snprintf(bad_path, sizeof bad_path, "%s/missing/m.vtu", dir);
    assert_int_equal(aeroserv_mesh_write_vtu(m, bad_path, &f, 1), AEROSERV_ERR_IO);
    remove(path);
    rmdir(dir);
    aeroserv_mesh_destroy(m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_default_mesh),
        cmocka_unit_test(test_symmetric_mesh_is_mirror_exact),
        cmocka_unit_test(test_wall_ordering),
        cmocka_unit_test(test_variants_valid),
        cmocka_unit_test(test_open_te_has_base),
        cmocka_unit_test(test_renumbering),
        cmocka_unit_test(test_su2_mesh_metrics),
        cmocka_unit_test(test_marker_mapping_errors),
        cmocka_unit_test(test_builder_refuses_inverted),
        cmocka_unit_test(test_generator_bad_params),
        cmocka_unit_test(test_vtu_output),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* Mesh readers and writer: SU2 native and Gmsh MSH 2.2 / 4.1. */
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

#include "mesh/mesh_internal.h"

#define NACA0012_SU2 AEROSERV_SHARED_DATA "/mesh_NACA0012_inv.su2"
#define HYBRID_SU2 AEROSERV_SHARED_DATA "/mesh_NACA64A010_hybrid_inv.su2"
#define GMSH_V22 AEROSERV_TEST_DATA "/naca0012_small_v22.msh"
#define GMSH_V41 AEROSERV_TEST_DATA "/naca0012_small_v41.msh"
#define GMSH_QUAD_V22 AEROSERV_TEST_DATA "/naca0012_small_quad_v22.msh"
#define GMSH_QUAD_V41 AEROSERV_TEST_DATA "/naca0012_small_quad_v41.msh"

typedef aeroserv_status (*parse_fn)(aeroserv__err *, const char *, size_t, const char *,
                                    aeroserv__rawmesh *);

static aeroserv_status parse_file(parse_fn fn, const char *path, aeroserv__rawmesh *r,
                                  aeroserv__err *e)
{
    char *buf = NULL;
    size_t len = 0;
    aeroserv__err_init(e, NULL, NULL);
    aeroserv_status st = aeroserv__read_file(e, path, &buf, &len);
    if (st) return st;
    st = fn(e, buf, len, path, r);
    free(buf);
    return st;
}

static size_t marker_faces(const aeroserv__rawmesh *r, const char *name)
{
    for (size_t m = 0; m < r->nmark; m++)
        if (strcmp(r->marker_names[m], name) == 0) {
            size_t n = 0;
            for (size_t f = 0; f < r->nbf; f++)
                if (r->bf_marker[f] == (int)m) n++;
            return n;
        }
    return (size_t)-1;
}

static void count_types(const aeroserv__rawmesh *r, size_t *ntri, size_t *nquad)
{
    *ntri = *nquad = 0;
    for (size_t c = 0; c < r->nc; c++) {
        if (r->cell_type[c] == AEROSERV_CELL_TRIANGLE) (*ntri)++;
        else (*nquad)++;
    }
}

/* Sum of the absolute signed areas of the cells. */
static double total_area(const aeroserv__rawmesh *r)
{
    double a = 0;
    for (size_t c = 0; c < r->nc; c++) {
        const int *n = r->cell_nodes + 4 * c;
        int k = r->cell_type[c] == AEROSERV_CELL_QUAD ? 4 : 3;
        double s = 0;
        for (int i = 0; i < k; i++) {
            int p = n[i], q = n[(i + 1) % k];
            s += r->x[p] * r->y[q] - r->x[q] * r->y[p];
        }
        a += fabs(0.5 * s);
    }
    return a;
}

/* ---- SU2 ------------------------------------------------------------------------ */

static void test_su2_naca0012(void **state)
{
    (void)state;
    aeroserv__rawmesh r;
    aeroserv__err e;
    assert_int_equal(parse_file(aeroserv__su2_parse, NACA0012_SU2, &r, &e), AEROSERV_OK);
    assert_int_equal(r.nn, 5233);
    assert_int_equal(r.nc, 10216);
    size_t nt, nq;
    count_types(&r, &nt, &nq);
    assert_int_equal(nt, 10216);
    assert_int_equal(nq, 0);
    assert_int_equal(r.nmark, 2);
    assert_string_equal(r.marker_names[0], "airfoil");
    assert_string_equal(r.marker_names[1], "farfield");
    assert_int_equal(marker_faces(&r, "airfoil"), 200);
    assert_int_equal(marker_faces(&r, "farfield"), 50);
    assert_int_equal(r.nbf, 250);
    /* first point of the file: "9.997500181200000e-01 -3.632896519016437e-05 0" */
    assert_true(r.x[0] == 9.997500181200000e-01);
    assert_true(r.y[0] == -3.632896519016437e-05);
    assert_int_equal(r.cell_nodes[0], 417);
    assert_int_equal(r.cell_nodes[3], -1);
    assert_int_equal(r.cell_line[0], 3);
    aeroserv__rawmesh_free(&r);
    assert_null(r.x);
    assert_int_equal(r.nn, 0);
}

static void test_su2_hybrid(void **state)
{
    (void)state;
    aeroserv__rawmesh r;
    aeroserv__err e;
    assert_int_equal(parse_file(aeroserv__su2_parse, HYBRID_SU2, &r, &e), AEROSERV_OK);
    assert_int_equal(r.nn, 6532);
    assert_int_equal(r.nc, 5729 + 3584);
    size_t nt, nq;
    count_types(&r, &nt, &nq);
    assert_int_equal(nt, 5729);
    assert_int_equal(nq, 3584);
    assert_int_equal(marker_faces(&r, "airfoil"), 128);
    assert_int_equal(marker_faces(&r, "farfield"), 39);
    aeroserv__rawmesh_free(&r);
}

/* Blank-less keywords, tabs, CRLF, comments, NPOIN before NELEM, optional indices. */
static void test_su2_tolerant(void **state)
{
    (void)state;
    static const char txt[] =
        "% a comment\r\n"
        "NDIME=2\r\n"
        "\r\n"
        "NPOIN=\t4  4\r\n"
        "0 0\r\n"
        "1\t0  1 % trailing comment\r\n"
        "1 1 2\r\n"
        "  0   1\r\n"
        "NELEM= 1\r\n"
        "9 0 1 2 3\r\n"
        "NMARK= 1\r\n"
        "MARKER_TAG=  box \r\n"
        "MARKER_ELEMS= 4\r\n"
        "3 0 1\r\n3 1 2\r\n3 2 3\r\n3 3 0";
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__rawmesh r;
    assert_int_equal(aeroserv__su2_parse(&e, txt, strlen(txt), "t.su2", &r), AEROSERV_OK);
    assert_int_equal(r.nn, 4);
    assert_int_equal(r.nc, 1);
    assert_int_equal(r.cell_type[0], AEROSERV_CELL_QUAD);
    assert_int_equal(r.cell_nodes[3], 3);
    assert_true(r.x[1] == 1.0 && r.y[1] == 0.0);
    assert_string_equal(r.marker_names[0], "box");
    assert_int_equal(r.nbf, 4);
    aeroserv__rawmesh_free(&r);
    /* freeing a zeroed (or already freed) struct is harmless */
    aeroserv__rawmesh_free(&r);
}

typedef struct bad_case {
    const char *text;
    aeroserv_status status;
    const char *message;
} bad_case;

static void check_bad(parse_fn fn, const char *fname, const bad_case *cases, size_t n)
{
    for (size_t i = 0; i < n; i++) {
        aeroserv__err e;
        aeroserv__err_init(&e, NULL, NULL);
        aeroserv__rawmesh r;
        aeroserv_status st = fn(&e, cases[i].text, strlen(cases[i].text), fname, &r);
        if (st != cases[i].status || strcmp(e.text, cases[i].message) != 0)
            print_error("case %zu: got %s \"%s\"\n", i, aeroserv_status_name(st), e.text);
        assert_int_equal(st, cases[i].status);
        assert_string_equal(e.text, cases[i].message);
        assert_null(r.x);
        assert_null(r.cell_nodes);
        assert_null(r.marker_names);
        assert_int_equal(r.nn, 0);
    }
}

#define SU2_ELEMS "NDIME= 2\nNELEM= 2\n5 0 1 2 0\n5 0 2 3 1\n"
#define SU2_POINTS "NPOIN= 4\n0 0 0\n1 0 1\n1 1 2\n0 1 3\n"
#define SU2_MARK1 "NMARK= 1\nMARKER_TAG= wall\nMARKER_ELEMS= 4\n3 0 1\n3 1 2\n3 2 3\n3 3 0\n"

static void test_su2_good_base(void **state)
{
    (void)state;
    static const char txt[] = SU2_ELEMS SU2_POINTS SU2_MARK1;
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__rawmesh r;
    assert_int_equal(aeroserv__su2_parse(&e, txt, strlen(txt), "t.su2", &r), AEROSERV_OK);
    assert_int_equal(r.nn, 4);
    assert_int_equal(r.nc, 2);
    assert_int_equal(r.nbf, 4);
    assert_string_equal(r.marker_names[0], "wall");
    aeroserv__rawmesh_free(&r);
}

static void test_su2_bad(void **state)
{
    (void)state;
    static const bad_case cases[] = {
        /* truncated file */
        {"NDIME= 2\nNELEM= 2\n5 0 1 2 0\n", AEROSERV_ERR_PARSE,
         "t.su2:3: unexpected end of file: expected 2 elements, found 1"},
        {SU2_ELEMS "NPOIN= 4\n0 0 0\n1 0 1\n", AEROSERV_ERR_PARSE,
         "t.su2:7: unexpected end of file: expected 4 points, found 2"},
        {SU2_ELEMS SU2_POINTS "NMARK= 1\nMARKER_TAG= wall\nMARKER_ELEMS= 4\n3 0 1\n",
         AEROSERV_ERR_PARSE,
         "t.su2:13: unexpected end of file: expected 4 faces of marker 'wall', found 1"},
        /* absurd count: refused without allocating for it */
        {"NDIME= 2\nNELEM= 2000000000\n5 0 1 2 0\n", AEROSERV_ERR_PARSE,
         "t.su2:3: unexpected end of file: expected 2000000000 elements, found 1"},
        /* wrong element counts */
        {"NDIME= 2\nNELEM= 3\n5 0 1 2 0\n5 0 2 3 1\n" SU2_POINTS SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:5: expected 3 elements after NELEM= at line 2, found 2 before 'NPOIN='"},
        {"NDIME= 2\nNELEM= 1\n5 0 1 2 0\n5 0 2 3 1\n" SU2_POINTS SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:4: unexpected data line '5 0 2 3 1' outside any section (more entries than the "
         "preceding count?)"},
        /* node index out of range: checked at the end when NPOIN follows NELEM ... */
        {"NDIME= 2\nNELEM= 2\n5 0 1 2 0\n5 0 2 4 1\n" SU2_POINTS SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:4: element 1: node index 4 out of range [0, 4)"},
        /* ... and at once when NPOIN came first */
        {"NDIME= 2\n" SU2_POINTS "NELEM= 1\n5 0 1 -1\n", AEROSERV_ERR_PARSE,
         "t.su2:8: element 0: node index -1 out of range [0, 4)"},
        {SU2_ELEMS SU2_POINTS "NMARK= 1\nMARKER_TAG= wall\nMARKER_ELEMS= 1\n3 0 9\n",
         AEROSERV_ERR_PARSE, "t.su2:13: marker 'wall' face 0: node index 9 out of range [0, 4)"},
        /* NaN, infinite and malformed coordinates */
        {SU2_ELEMS "NPOIN= 4\n0 0 0\nnan 0 1\n1 1 2\n0 1 3\n" SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:7: point 1: invalid x coordinate 'nan'"},
        {SU2_ELEMS "NPOIN= 4\n0 0 0\n1 0 1\n1 inf 2\n0 1 3\n" SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:8: point 2: invalid y coordinate 'inf'"},
        {SU2_ELEMS "NPOIN= 4\n0 0 0\n1 0 1\n1 1.0.0 2\n0 1 3\n" SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:8: point 2: invalid y coordinate '1.0.0'"},
        /* degenerate element and face */
        {"NDIME= 2\nNELEM= 2\n5 0 1 2 0\n5 0 2 2 1\n" SU2_POINTS SU2_MARK1, AEROSERV_ERR_PARSE,
         "t.su2:4: element 1: degenerate element: node 2 appears twice"},
        {SU2_ELEMS SU2_POINTS "NMARK= 1\nMARKER_TAG= wall\nMARKER_ELEMS= 1\n3 1 1\n",
         AEROSERV_ERR_PARSE,
         "t.su2:13: marker 'wall' face 0: degenerate face: node 1 appears twice"},
        /* unknown / unsupported element types */
        {"NDIME= 2\nNELEM= 2\n5 0 1 2 0\n7 0 2 3 1\n" SU2_POINTS SU2_MARK1,
         AEROSERV_ERR_UNSUPPORTED,
         "t.su2:4: element 1: unsupported element type 7 (unknown); only 5 (triangle) and 9 "
         "(quadrilateral) are read"},
        {"NDIME= 2\nNELEM= 1\n10 0 1 2 3 0\n" SU2_POINTS, AEROSERV_ERR_UNSUPPORTED,
         "t.su2:3: element 0: unsupported element type 10 (tetrahedron); only 5 (triangle) and "
         "9 (quadrilateral) are read"},
        {"NDIME= 2\nNELEM= 1\n5 0 1 2 3 4 5\n" SU2_POINTS, AEROSERV_ERR_PARSE,
         "t.su2:3: element 0: triangle needs 3 node indices and an optional index, found 6 "
         "values"},
        /* 3-D */
        {"NDIME= 3\nNELEM= 1\n10 0 1 2 3 0\n", AEROSERV_ERR_UNSUPPORTED,
         "t.su2:1: 3-D mesh (NDIME= 3): only 2-D meshes are read"},
        {"NDIME= two\n", AEROSERV_ERR_PARSE, "t.su2:1: invalid NDIME= 'two'"},
        /* missing sections */
        {SU2_ELEMS SU2_MARK1, AEROSERV_ERR_PARSE, "t.su2:11: missing NPOIN= section"},
        {"NDIME= 2\n" SU2_POINTS SU2_MARK1, AEROSERV_ERR_PARSE, "t.su2:13: missing NELEM= section"},
        {"NELEM= 2\n5 0 1 2 0\n5 0 2 3 1\n" SU2_POINTS, AEROSERV_ERR_PARSE,
         "t.su2:8: missing NDIME= 2"},
        /* markers */
        {SU2_ELEMS SU2_POINTS "NMARK= 1\nMARKER_TAG= wall\nMARKER_ELEMS= 1\n3 0 1 2\n",
         AEROSERV_ERR_PARSE, "t.su2:13: marker 'wall' face 0 has 3 nodes, expected 2"},
        {SU2_ELEMS SU2_POINTS "NMARK= 1\nMARKER_TAG= wall\nMARKER_ELEMS= 1\n5 0 1 2\n",
         AEROSERV_ERR_PARSE,
         "t.su2:13: marker 'wall' face 0: element type 5 (triangle) is not a 2-node line (3)"},
        {SU2_ELEMS SU2_POINTS
         "NMARK= 2\nMARKER_TAG= wall\nMARKER_ELEMS= 1\n3 0 1\nMARKER_TAG= Wall\nMARKER_ELEMS= 1\n"
         "3 1 2\n",
         AEROSERV_ERR_PARSE, "t.su2:14: duplicate marker name 'Wall'"},
        {SU2_ELEMS SU2_POINTS "NMARK= 2\nMARKER_TAG= wall\nMARKER_ELEMS= 1\n3 0 1\n",
         AEROSERV_ERR_PARSE, "t.su2:10: NMARK= 2 but 1 markers (MARKER_TAG=) found"},
        {SU2_ELEMS SU2_POINTS "NMARK= 1\nMARKER_TAG= wall\n3 0 1\n", AEROSERV_ERR_PARSE,
         "t.su2:12: MARKER_TAG= wall at line 11 is not followed by MARKER_ELEMS="},
        {SU2_ELEMS SU2_POINTS
         "NMARK= 1\nMARKER_TAG= "
         "a_very_long_marker_name_that_goes_on_and_on_beyond_sixty_three_chars\n"
         "MARKER_ELEMS= 0\n",
         AEROSERV_ERR_PARSE,
         "t.su2:11: marker name 'a_very_long_marker_name_that_goes_on_and...' longer than 63 "
         "characters"},
        /* counts */
        {"NDIME= 2\nNELEM= -3\n", AEROSERV_ERR_PARSE, "t.su2:2: invalid NELEM= count '-3'"},
        {"NDIME= 2\nNELEM= 1 2\n", AEROSERV_ERR_PARSE, "t.su2:2: invalid NELEM= count '1 2'"},
        {"", AEROSERV_ERR_PARSE, "t.su2:0: missing NDIME= 2"},
    };
    check_bad(aeroserv__su2_parse, "t.su2", cases, sizeof cases / sizeof cases[0]);
}

/* ---- Gmsh ----------------------------------------------------------------------- */

static void check_same_raw(const aeroserv__rawmesh *a, const aeroserv__rawmesh *b)
{
    assert_int_equal(a->nn, b->nn);
    assert_int_equal(a->nc, b->nc);
    assert_int_equal(a->nbf, b->nbf);
    assert_int_equal(a->nmark, b->nmark);
    assert_memory_equal(a->x, b->x, a->nn * sizeof *a->x);
    assert_memory_equal(a->y, b->y, a->nn * sizeof *a->y);
    assert_memory_equal(a->cell_type, b->cell_type, a->nc * sizeof *a->cell_type);
    assert_memory_equal(a->cell_nodes, b->cell_nodes, 4 * a->nc * sizeof *a->cell_nodes);
    assert_memory_equal(a->bf_nodes, b->bf_nodes, 2 * a->nbf * sizeof *a->bf_nodes);
    assert_memory_equal(a->bf_marker, b->bf_marker, a->nbf * sizeof *a->bf_marker);
    for (size_t m = 0; m < a->nmark; m++) assert_string_equal(a->marker_names[m], b->marker_names[m]);
}

static void gmsh_pair(const char *p22, const char *p41, size_t nn, size_t ntri, size_t nquad,
                      size_t nwall, size_t nfar)
{
    aeroserv__rawmesh a, b;
    aeroserv__err e;
    assert_int_equal(parse_file(aeroserv__gmsh_parse, p22, &a, &e), AEROSERV_OK);
    assert_int_equal(parse_file(aeroserv__gmsh_parse, p41, &b, &e), AEROSERV_OK);
    assert_int_equal(a.nn, nn);
    size_t nt, nq;
    count_types(&a, &nt, &nq);
    assert_int_equal(nt, ntri);
    assert_int_equal(nq, nquad);
    assert_int_equal(a.nmark, 2);
    assert_string_equal(a.marker_names[0], "airfoil");
    assert_string_equal(a.marker_names[1], "farfield");
    assert_int_equal(marker_faces(&a, "airfoil"), nwall);
    assert_int_equal(marker_faces(&a, "farfield"), nfar);
    /* the same .geo gives the same mesh in both versions, to the last bit */
    check_same_raw(&a, &b);
    /* disc of radius 10 without the airfoil (area 0.0822 c^2), inscribed polygon */
    double area = total_area(&a);
    assert_true(area > 300.0 && area < 314.16);
    assert_true(total_area(&b) == area);
    aeroserv__rawmesh_free(&a);
    aeroserv__rawmesh_free(&b);
}

static void test_gmsh_triangles(void **state)
{
    (void)state;
    gmsh_pair(GMSH_V22, GMSH_V41, 487, 894, 0, 52, 28);
}

static void test_gmsh_quads(void **state)
{
    (void)state;
    gmsh_pair(GMSH_QUAD_V22, GMSH_QUAD_V41, 594, 0, 552, 52, 32);
}

#define GM22_HEAD "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n1 1 \"wall\"\n$EndPhysicalNames\n"
#define GM22_NODES "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n"
#define GM22_LINES "1 1 2 1 1 1 2\n2 1 2 1 1 2 3\n3 1 2 1 1 3 4\n4 1 2 1 1 4 1\n"
#define GM22_ELEMS "$Elements\n6\n" GM22_LINES "5 2 2 2 1 1 2 3\n6 2 2 2 1 1 3 4\n$EndElements\n"

#define GM41_HEAD "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n1 1 \"wall\"\n$EndPhysicalNames\n" \
    "$Entities\n0 1 1 0\n1 0 0 0 1 1 0 1 1 0\n1 0 0 0 1 1 0 1 2 0\n$EndEntities\n"
#define GM41_NODES "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n$EndNodes\n"
#define GM41_LINES "1 1 1 4\n1 1 2\n2 2 3\n3 3 4\n4 4 1\n"
#define GM41_ELEMS "$Elements\n2 6 1 6\n" GM41_LINES "2 1 2 2\n5 1 2 3\n6 1 3 4\n$EndElements\n"

static void test_gmsh_small(void **state)
{
    (void)state;
    static const char *txt[2] = {GM22_HEAD GM22_NODES GM22_ELEMS, GM41_HEAD GM41_NODES GM41_ELEMS};
    for (int v = 0; v < 2; v++) {
        aeroserv__err e;
        aeroserv__err_init(&e, NULL, NULL);
        aeroserv__rawmesh r;
        assert_int_equal(aeroserv__gmsh_parse(&e, txt[v], strlen(txt[v]), "t.msh", &r), AEROSERV_OK);
        assert_int_equal(r.nn, 4);
        assert_int_equal(r.nc, 2);
        assert_int_equal(r.nbf, 4);
        assert_int_equal(r.nmark, 1);
        assert_string_equal(r.marker_names[0], "wall");
        assert_int_equal(r.cell_nodes[4], 0);
        assert_int_equal(r.cell_nodes[5], 2);
        assert_int_equal(r.cell_nodes[6], 3);
        aeroserv__rawmesh_free(&r);
    }
    /* unnamed physical tag, arbitrary node tags, a point element, a line without a
     * physical tag (dropped) */
    static const char t2[] = "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n"
                             "$Nodes\n3\n10 0 0 0\n20 1 0 0\n30 0 1 0\n$EndNodes\n"
                             "$Elements\n4\n1 15 2 0 1 10\n2 1 2 7 1 10 20\n3 1 2 0 2 20 30\n"
                             "4 2 2 1 1 10 20 30\n$EndElements\n";
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__rawmesh r;
    assert_int_equal(aeroserv__gmsh_parse(&e, t2, strlen(t2), "t.msh", &r), AEROSERV_OK);
    assert_int_equal(r.nn, 3);
    assert_int_equal(r.nc, 1);
    assert_int_equal(r.nbf, 1);
    assert_string_equal(r.marker_names[0], "physical_7");
    assert_int_equal(r.bf_nodes[0], 0);
    assert_int_equal(r.bf_nodes[1], 1);
    aeroserv__rawmesh_free(&r);
}

static void test_gmsh_bad(void **state)
{
    (void)state;
    static const bad_case cases[] = {
        /* truncated */
        {GM22_HEAD "$Nodes\n4\n1 0 0 0\n2 1 0 0\n", AEROSERV_ERR_PARSE,
         "t.msh:11: unexpected end of file: expected 4 nodes, found 2"},
        {GM41_HEAD "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n", AEROSERV_ERR_PARSE,
         "t.msh:21: unexpected end of file: expected 4 nodes, found 2"},
        {GM22_HEAD GM22_NODES "$Elements\n6\n" GM22_LINES, AEROSERV_ERR_PARSE,
         "t.msh:20: unexpected end of file: expected 6 elements, found 4"},
        /* wrong element count */
        {GM22_HEAD GM22_NODES "$Elements\n7\n" GM22_LINES "5 2 2 2 1 1 2 3\n6 2 2 2 1 1 3 4\n$EndElements\n",
         AEROSERV_ERR_PARSE, "t.msh:23: expected 7 elements, found 6 before '$EndElements'"},
        {GM22_HEAD GM22_NODES "$Elements\n5\n" GM22_LINES "5 2 2 2 1 1 2 3\n6 2 2 2 1 1 3 4\n$EndElements\n",
         AEROSERV_ERR_PARSE,
         "t.msh:22: expected $EndElements after the declared elements, found '6'"},
        {GM41_HEAD GM41_NODES "$Elements\n2 7 1 6\n" GM41_LINES "2 1 2 2\n5 1 2 3\n6 1 3 4\n$EndElements\n",
         AEROSERV_ERR_PARSE, "t.msh:26: element blocks hold 6 elements, the header declares 7"},
        {GM41_HEAD GM41_NODES "$Elements\n2 5 1 6\n" GM41_LINES "2 1 2 2\n5 1 2 3\n6 1 3 4\n$EndElements\n",
         AEROSERV_ERR_PARSE,
         "t.msh:32: element block of 2 elements exceeds the 5 elements declared (4 already read)"},
        /* node tag not defined (out of range) */
        {GM22_HEAD GM22_NODES "$Elements\n1\n5 2 2 2 1 1 2 9\n$EndElements\n", AEROSERV_ERR_PARSE,
         "t.msh:17: element 5: node tag 9 is not defined in $Nodes"},
        {GM41_HEAD GM41_NODES "$Elements\n1 1 5 5\n2 1 2 1\n5 1 2 0\n$EndElements\n",
         AEROSERV_ERR_PARSE, "t.msh:28: element 5: node tag 0 is not defined in $Nodes"},
        /* NaN coordinate */
        {GM22_HEAD "$Nodes\n4\n1 0 0 0\n2 nan 0 0\n3 1 1 0\n4 0 1 0\n$EndNodes\n" GM22_ELEMS,
         AEROSERV_ERR_PARSE, "t.msh:11: node 2: invalid x coordinate 'nan'"},
        {GM41_HEAD "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 NaN 0\n0 1 0\n$EndNodes\n"
         GM41_ELEMS, AEROSERV_ERR_PARSE, "t.msh:22: node 3: invalid y coordinate 'NaN'"},
        /* degenerate element */
        {GM22_HEAD GM22_NODES "$Elements\n1\n5 2 2 2 1 1 3 3\n$EndElements\n", AEROSERV_ERR_PARSE,
         "t.msh:17: element 5: degenerate element: node 3 appears twice"},
        {GM41_HEAD GM41_NODES "$Elements\n1 1 5 5\n2 1 2 1\n5 1 1 4\n$EndElements\n",
         AEROSERV_ERR_PARSE, "t.msh:28: element 5: degenerate element: node 1 appears twice"},
        /* unknown, second-order and 3-D element types */
        {GM22_HEAD GM22_NODES "$Elements\n1\n5 99 2 2 1 1 2 3\n$EndElements\n",
         AEROSERV_ERR_UNSUPPORTED, "t.msh:17: element 5: unsupported element type 99 (3-D or "
                                   "high-order element): only first-order 2-D elements are read"},
        {GM22_HEAD GM22_NODES "$Elements\n1\n5 9 2 2 1 1 2 3 4 1 2\n$EndElements\n",
         AEROSERV_ERR_UNSUPPORTED, "t.msh:17: element 5: unsupported element type 9 (6-node "
                                   "triangle): only first-order elements are read"},
        {GM41_HEAD GM41_NODES "$Elements\n1 1 5 5\n2 1 9 1\n5 1 2 3 4 1 2\n$EndElements\n",
         AEROSERV_ERR_UNSUPPORTED, "t.msh:28: element 5: unsupported element type 9 (6-node "
                                   "triangle): only first-order elements are read"},
        {GM22_HEAD GM22_NODES "$Elements\n1\n5 4 2 2 1 1 2 3 4\n$EndElements\n",
         AEROSERV_ERR_UNSUPPORTED, "t.msh:17: element 5: unsupported element type 4 (4-node "
                                   "tetrahedron): only 2-D meshes are read"},
        /* 3-D: node off the plane z = 0 */
        {GM22_HEAD "$Nodes\n4\n1 0 0 0\n2 1 0 0\n3 1 1 0.5\n4 0 1 0\n$EndNodes\n" GM22_ELEMS,
         AEROSERV_ERR_UNSUPPORTED, "t.msh:12: node 3 has z = 0.5: only planar meshes in z = 0 are read"},
        {GM41_HEAD "$Nodes\n1 4 1 4\n2 1 0 4\n1\n2\n3\n4\n0 0 0\n1 0 0\n1 1 0\n0 1 -1\n$EndNodes\n"
         GM41_ELEMS, AEROSERV_ERR_UNSUPPORTED,
         "t.msh:23: node 4 has z = -1: only planar meshes in z = 0 are read"},
        /* versions and binary */
        {"$MeshFormat\n2.2 1 8\n", AEROSERV_ERR_UNSUPPORTED,
         "t.msh:2: binary MSH file (file type 1): only ASCII files are read"},
        {"$MeshFormat\n4 0 8\n$EndMeshFormat\n", AEROSERV_ERR_UNSUPPORTED,
         "t.msh:2: MSH version 4: only versions 2.2 and 4.1 are read"},
        {"$MeshFormat\n3.0 0 8\n$EndMeshFormat\n", AEROSERV_ERR_UNSUPPORTED,
         "t.msh:2: MSH version 3.0: only versions 2.2 and 4.1 are read"},
        {"NDIME= 2\n", AEROSERV_ERR_PARSE, "t.msh:1: unexpected line 'NDIME=' outside any section"},
        {"$Nodes\n", AEROSERV_ERR_PARSE, "t.msh:1: '$Nodes' before $MeshFormat: not a Gmsh MSH file?"},
        /* missing sections, duplicate tags and names */
        {GM22_HEAD GM22_NODES, AEROSERV_ERR_PARSE, "t.msh:14: missing $Elements section"},
        {GM22_HEAD "$Nodes\n2\n1 0 0 0\n1 1 0 0\n$EndNodes\n", AEROSERV_ERR_PARSE,
         "t.msh:8: node tag 1 defined twice"},
        {"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n2\n1 1 \"wall\"\n1 2 \"wall\"\n"
         "$EndPhysicalNames\n" GM22_NODES
         "$Elements\n3\n1 1 2 1 1 1 2\n2 1 2 2 1 2 3\n5 2 2 2 1 1 2 3\n$EndElements\n",
         AEROSERV_ERR_PARSE, "t.msh:4: duplicate marker name 'wall' (physical curve tags 1 and 2)"},
        {GM41_HEAD GM41_NODES "$Elements\n1 1 5 5\n1 3 1 1\n5 1 2\n$EndElements\n",
         AEROSERV_ERR_PARSE,
         "t.msh:27: element block on curve 3, which $Entities does not define"},
        {"$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n1 1 "
         "\"a_very_long_marker_name_that_goes_on_and_on_beyond_sixty_three_chars\"\n"
         "$EndPhysicalNames\n",
         AEROSERV_ERR_PARSE,
         "t.msh:6: marker name 'a_very_long_marker_name_that_goes_on_and...' longer than 63 "
         "characters"},
        {GM22_HEAD "$Nodes\n3000000000\n1 0 0 0\n", AEROSERV_ERR_PARSE,
         "t.msh:10: unexpected end of file: expected 3000000000 nodes, found 1"},
    };
    check_bad(aeroserv__gmsh_parse, "t.msh", cases, sizeof cases / sizeof cases[0]);
}

/* ---- public API: read, write, read again ------------------------------------------ */

static aeroserv_mesh *read_mesh(const char *path, int renumber)
{
    aeroserv_mesh_read_params p;
    aeroserv_mesh_read_params_init(&p);
    char err[AEROSERV_ERROR_TEXT_MAX] = "";
    p.path = path;
    p.renumber = renumber;
    p.error_text = err;
    p.error_text_size = sizeof err;
    aeroserv_mesh *m = NULL;
    aeroserv_status st = aeroserv_mesh_create_from_file(&p, &m);
    if (st != AEROSERV_OK) print_error("%s: %s\n", path, err);
    assert_int_equal(st, AEROSERV_OK);
    assert_non_null(m);
    return m;
}

static void check_same_mesh(const aeroserv_mesh *a, const aeroserv_mesh *b)
{
    aeroserv_mesh_counts ca, cb;
    assert_int_equal(aeroserv_mesh_get_counts(a, &ca), AEROSERV_OK);
    assert_int_equal(aeroserv_mesh_get_counts(b, &cb), AEROSERV_OK);
    assert_int_equal(ca.n_nodes, cb.n_nodes);
    assert_int_equal(ca.n_cells, cb.n_cells);
    assert_int_equal(ca.n_triangles, cb.n_triangles);
    assert_int_equal(ca.n_quads, cb.n_quads);
    assert_int_equal(ca.n_boundary_faces, cb.n_boundary_faces);
    assert_int_equal(ca.n_markers, cb.n_markers);
    size_t nn = ca.n_nodes, nc = ca.n_cells, nb = ca.n_boundary_faces;
    double *xa = malloc(nn * sizeof *xa), *ya = malloc(nn * sizeof *ya);
    double *xb = malloc(nn * sizeof *xb), *yb = malloc(nn * sizeof *yb);
    int *ta = malloc(nc * sizeof *ta), *tb = malloc(nc * sizeof *tb);
    int *na = malloc(4 * nc * sizeof *na), *nb_ = malloc(4 * nc * sizeof *nb_);
    int *fa = malloc(2 * nb * sizeof *fa), *fb = malloc(2 * nb * sizeof *fb);
    int *ma = malloc(nb * sizeof *ma), *mb = malloc(nb * sizeof *mb);
    assert_int_equal(aeroserv_mesh_get_coords(a, xa, ya, nn), AEROSERV_OK);
    assert_int_equal(aeroserv_mesh_get_coords(b, xb, yb, nn), AEROSERV_OK);
    assert_memory_equal(xa, xb, nn * sizeof *xa); /* bit for bit */
    assert_memory_equal(ya, yb, nn * sizeof *ya);
    assert_int_equal(aeroserv_mesh_get_cells(a, ta, na, nc), AEROSERV_OK);
    assert_int_equal(aeroserv_mesh_get_cells(b, tb, nb_, nc), AEROSERV_OK);
    assert_memory_equal(ta, tb, nc * sizeof *ta);
    assert_memory_equal(na, nb_, 4 * nc * sizeof *na);
    assert_int_equal(aeroserv_mesh_get_boundary_faces(a, fa, ma, NULL, NULL, nb), AEROSERV_OK);
    assert_int_equal(aeroserv_mesh_get_boundary_faces(b, fb, mb, NULL, NULL, nb), AEROSERV_OK);
    assert_memory_equal(fa, fb, 2 * nb * sizeof *fa);
    assert_memory_equal(ma, mb, nb * sizeof *ma);
    for (size_t k = 0; k < ca.n_markers; k++) {
        const char *sa, *sb;
        aeroserv_bc bca, bcb;
        size_t nfa, nfb;
        assert_int_equal(aeroserv_mesh_get_marker(a, k, &sa, &bca, &nfa), AEROSERV_OK);
        assert_int_equal(aeroserv_mesh_get_marker(b, k, &sb, &bcb, &nfb), AEROSERV_OK);
        assert_string_equal(sa, sb);
        assert_int_equal(bca, bcb);
        assert_int_equal(nfa, nfb);
    }
    free(xa); free(ya); free(xb); free(yb); free(ta); free(tb); free(na); free(nb_);
    free(fa); free(fb); free(ma); free(mb);
}

static void write_read_roundtrip(const char *src)
{
    char dir[] = "/tmp/aeroserv_mesh_io_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[sizeof dir + 16];
    snprintf(path, sizeof path, "%s/out.su2", dir);
    aeroserv_mesh *a = read_mesh(src, 1); /* renumbered once ... */
    assert_int_equal(aeroserv_mesh_write_su2(a, path), AEROSERV_OK);
    aeroserv_mesh *b = read_mesh(path, 0); /* ... and read back as written */
    check_same_mesh(a, b);
    /* writing the re-read mesh gives the same file */
    char path2[sizeof dir + 16];
    snprintf(path2, sizeof path2, "%s/out2.su2", dir);
    assert_int_equal(aeroserv_mesh_write_su2(b, path2), AEROSERV_OK);
    aeroserv__err e;
    char *b1, *b2;
    size_t l1, l2;
    assert_int_equal(aeroserv__read_file(&e, path, &b1, &l1), AEROSERV_OK);
    assert_int_equal(aeroserv__read_file(&e, path2, &b2, &l2), AEROSERV_OK);
    assert_int_equal(l1, l2);
    assert_memory_equal(b1, b2, l1);
    free(b1);
    free(b2);
    aeroserv_mesh_destroy(a);
    aeroserv_mesh_destroy(b);
    assert_int_equal(remove(path), 0);
    assert_int_equal(remove(path2), 0);
    assert_int_equal(rmdir(dir), 0);
}

static void test_su2_write_read_naca0012(void **state)
{
    (void)state;
    write_read_roundtrip(NACA0012_SU2);
}

static void test_su2_write_read_hybrid(void **state)
{
    (void)state;
    write_read_roundtrip(HYBRID_SU2);
}

static void test_gmsh_public_api(void **state)
{
    (void)state;
    const char *files[4] = {GMSH_V22, GMSH_V41, GMSH_QUAD_V22, GMSH_QUAD_V41};
    for (int i = 0; i < 4; i += 2) {
        aeroserv_mesh *a = read_mesh(files[i], 1);
        aeroserv_mesh *b = read_mesh(files[i + 1], 1);
        check_same_mesh(a, b);
        aeroserv_mesh_counts c;
        assert_int_equal(aeroserv_mesh_get_counts(a, &c), AEROSERV_OK);
        assert_int_equal(c.n_wall_nodes, 52);
        aeroserv_bc bc;
        const char *name;
        assert_int_equal(aeroserv_mesh_get_marker(a, 0, &name, &bc, NULL), AEROSERV_OK);
        assert_string_equal(name, "airfoil");
        assert_int_equal(bc, AEROSERV_BC_WALL);
        assert_int_equal(aeroserv_mesh_get_marker(a, 1, &name, &bc, NULL), AEROSERV_OK);
        assert_string_equal(name, "farfield");
        assert_int_equal(bc, AEROSERV_BC_FARFIELD);
        aeroserv_mesh_destroy(a);
        aeroserv_mesh_destroy(b);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_su2_naca0012),
        cmocka_unit_test(test_su2_hybrid),
        cmocka_unit_test(test_su2_tolerant),
        cmocka_unit_test(test_su2_good_base),
        cmocka_unit_test(test_su2_bad),
        cmocka_unit_test(test_gmsh_triangles),
        cmocka_unit_test(test_gmsh_quads),
        cmocka_unit_test(test_gmsh_small),
        cmocka_unit_test(test_gmsh_bad),
        cmocka_unit_test(test_su2_write_read_naca0012),
        cmocka_unit_test(test_su2_write_read_hybrid),
        cmocka_unit_test(test_gmsh_public_api),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* Unit tests of lib/io: case files. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "aeroserv/case.h"
#include "aeroserv/case_bind.h"
#include "io/io_internal.h"

#define DOCS_CASES AEROSERV_TEST_DATA "/../../docs/cases.md"
#define CASES_DIR AEROSERV_TEST_DATA "/../../cases"

/* ---- helpers ------------------------------------------------------------------ */

static char *slurp(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 4096, n = 0;
    char *b = malloc(cap);
    for (;;) {
        if (n + 1 >= cap) {
            cap *= 2;
            b = realloc(b, cap);
        }
        size_t got = fread(b + n, 1, cap - 1 - n, f);
        if (got == 0) break;
        n += got;
    }
    fclose(f);
    b[n] = '\0';
    return b;
}

static void spit(const char *path, const char *text)
{
    FILE *f = fopen(path, "wb");
    assert_non_null(f);
    assert_int_equal(fwrite(text, 1, strlen(text), f), strlen(text));
    assert_int_equal(fclose(f), 0);
}

/* A fresh temporary directory per test. */
static int make_tmpdir(void **state)
{
    char *d = malloc(64);
    snprintf(d, 64, "/tmp/aeroserv_test_io_XXXXXX");
    if (!mkdtemp(d)) {
        free(d);
        return -1;
    }
    *state = d;
    return 0;
}

static int remove_tmpdir(void **state)
{
    char cmd[128];
    snprintf(cmd, sizeof cmd, "rm -rf '%s'", (char *)*state);
    int rc = system(cmd);
    free(*state);
    return rc == 0 ? 0 : -1;
}

static aeroserv_case *from_string(const char *text)
{
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create_from_string(&p, text, "case.ini", &c), AEROSERV_OK);
    assert_non_null(c);
    return c;
}

/* create_from_string must fail with `st` and exactly `msg` (in error_text). */
static void expect_fail(const char *text, aeroserv_status st, const char *msg)
{
    char buf[AEROSERV_ERROR_TEXT_MAX];
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.error_text = buf;
    p.error_text_size = sizeof buf;
    aeroserv_case *c = (aeroserv_case *)&p; /* must be reset to NULL */
    aeroserv_status got = aeroserv_case_create_from_string(&p, text, "case.ini", &c);
    assert_null(c);
    if (got != st || strcmp(buf, msg) != 0)
        print_error("text:\n%s\nstatus %s, message \"%s\"\n", text, aeroserv_status_name(got), buf);
    assert_int_equal(got, st);
    assert_string_equal(buf, msg);
}

/* An override on a default case must fail with `st` and `msg`, keeping the value. */
static void expect_override_fail(const char *assignment, aeroserv_status st, const char *msg)
{
    aeroserv_case *c = from_string("");
    long n = 0;
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(aeroserv_case_set_override(c, assignment), st);
    assert_string_equal(aeroserv_case_last_error(c), msg);
    long m = 0;
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &m), AEROSERV_OK);
    assert_int_equal(m, n);
    const char *file = NULL;
    long line = -1;
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "n_surface", &file, &line), AEROSERV_OK);
    assert_string_equal(file, "default");
    aeroserv_case_destroy(c);
}

/* ---- schema ------------------------------------------------------------------- */

static void test_schema_well_formed(void **state)
{
    (void)state;
    assert_true(aeroserv__case_schema_count > 0);
    const char *current = NULL;
    for (size_t i = 0; i < aeroserv__case_schema_count; i++) {
        const aeroserv__case_key *k = &aeroserv__case_schema[i];
        /* every text field is NUL-terminated inside its array */
        assert_non_null(memchr(k->section, '\0', sizeof k->section));
        assert_non_null(memchr(k->key, '\0', sizeof k->key));
        assert_non_null(memchr(k->def, '\0', sizeof k->def));
        assert_non_null(memchr(k->choices, '\0', sizeof k->choices));
        assert_non_null(memchr(k->unit, '\0', sizeof k->unit));
        assert_non_null(memchr(k->doc, '\0', sizeof k->doc));
        assert_true(k->section[0] != '\0');
        assert_true(k->doc[0] != '\0');
        if (!k->key[0]) {
            /* a section appears once */
            for (size_t j = 0; j < i; j++)
                assert_string_not_equal(aeroserv__case_schema[j].section, k->section);
            current = k->section;
            continue;
        }
        /* keys follow their section entry, contiguously, and are unique */
        assert_non_null(current);
        assert_string_equal(k->section, current);
        for (size_t j = 0; j < i; j++)
            if (strcmp(aeroserv__case_schema[j].section, k->section) == 0)
                assert_string_not_equal(aeroserv__case_schema[j].key, k->key);
        assert_true((k->type == AEROSERV_CASE_CHOICE) == (k->choices[0] != '\0'));
        assert_null(strchr(k->key, '.'));
    }
}

/* ---- defaults, values, overrides ---------------------------------------------- */

static void test_params_init(void **state)
{
    (void)state;
    aeroserv_case_params p;
    memset(&p, 0xab, sizeof p);
    aeroserv_case_params_init(&p);
    assert_int_equal(p.struct_size, sizeof p);
    assert_null(p.path);
    assert_null(p.log);
    assert_null(p.log_user);
    assert_null(p.error_text);
    assert_int_equal(p.error_text_size, 0);
}

static void test_defaults(void **state)
{
    (void)state;
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create(&p, &c), AEROSERV_OK);
    assert_non_null(c);
    assert_string_equal(aeroserv_case_last_error(c), "");
    const char *s = NULL;
    long n = 0;
    double d = 0;
    int b = -1;
    assert_int_equal(aeroserv_case_get_string(c, "case", "name", &s), AEROSERV_OK);
    assert_string_equal(s, "default");
    assert_int_equal(aeroserv_case_get_string(c, "case", "description", &s), AEROSERV_OK);
    assert_string_equal(s, "");
    assert_int_equal(aeroserv_case_get_string(c, "airfoil", "name", &s), AEROSERV_OK);
    assert_string_equal(s, "NACA0012");
    assert_int_equal(aeroserv_case_get_bool(c, "airfoil", "open_te", &b), AEROSERV_OK);
    assert_int_equal(b, 0);
    assert_int_equal(aeroserv_case_get_real(c, "airfoil", "thickness", &d), AEROSERV_OK);
    assert_true(d == 0.0);
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "source", &s), AEROSERV_OK);
    assert_string_equal(s, "generate");
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "format", &s), AEROSERV_OK);
    assert_string_equal(s, "auto");
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(n, 128);
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_layers", &n), AEROSERV_OK);
    assert_int_equal(n, 32);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "farfield_radius", &d), AEROSERV_OK);
    assert_true(d == 25.0);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "first_height", &d), AEROSERV_OK);
    assert_true(d == 0.004);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "le_density", &d), AEROSERV_OK);
    assert_true(d == 6.0);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "te_density", &d), AEROSERV_OK);
    assert_true(d == 3.0);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "hinge_density", &d), AEROSERV_OK);
    assert_true(d == 2.0);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "hinge_x", &d), AEROSERV_OK);
    assert_true(d == 0.75);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "cluster_width", &d), AEROSERV_OK);
    assert_true(d == 0.06);
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "cells", &s), AEROSERV_OK);
    assert_string_equal(s, "tri");
    assert_int_equal(aeroserv_case_get_bool(c, "mesh", "renumber", &b), AEROSERV_OK);
    assert_int_equal(b, 1);
    assert_int_equal(aeroserv_case_get_string(c, "output", "dir", &s), AEROSERV_OK);
    assert_string_equal(s, "out");
    assert_int_equal(aeroserv_case_get_bool(c, "output", "vtu", &b), AEROSERV_OK);
    assert_int_equal(b, 1);
    assert_int_equal(aeroserv_case_get_bool(c, "output", "png", &b), AEROSERV_OK);
    assert_int_equal(b, 1);
    assert_int_equal(aeroserv_case_get_bool(c, "output", "su2", &b), AEROSERV_OK);
    assert_int_equal(b, 0);
    assert_int_equal(aeroserv_case_get_string(c, "output", "progress", &s), AEROSERV_OK);
    assert_string_equal(s, "auto");
    const char *file = NULL;
    long line = -1;
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "n_surface", &file, &line), AEROSERV_OK);
    assert_string_equal(file, "default");
    assert_int_equal(line, 0);
    aeroserv_case_destroy(c);
    aeroserv_case_destroy(NULL);
}

static void test_getter_errors(void **state)
{
    (void)state;
    aeroserv_case *c = from_string("");
    double d;
    long n;
    int b;
    const char *s;
    char buf[8];
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "n_surface", &d), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "first_height", &n), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_bool(c, "mesh", "cells", &b), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "renumber", &s), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "cells", buf, sizeof buf), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "nope", &d), AEROSERV_ERR_UNKNOWN_KEY);
    assert_int_equal(aeroserv_case_get_real(c, "nope", "first_height", &d), AEROSERV_ERR_UNKNOWN_KEY);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "", &d), AEROSERV_ERR_UNKNOWN_KEY);
    assert_int_equal(aeroserv_case_get_real(NULL, "mesh", "first_height", &d), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_real(c, NULL, "first_height", &d), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", NULL, &d), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "first_height", NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "nope", NULL, NULL), AEROSERV_ERR_UNKNOWN_KEY);
    aeroserv_case *out = c;
    assert_int_equal(aeroserv_case_create(NULL, &out), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_create_from_string(NULL, "", "x", &out), AEROSERV_ERR_INVALID_ARG);
    assert_null(out);
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    assert_int_equal(aeroserv_case_create(&p, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_create_from_string(&p, NULL, "x", &out), AEROSERV_ERR_INVALID_ARG);
    p.struct_size = 0;
    assert_int_equal(aeroserv_case_create(&p, &out), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(aeroserv_case_last_error(NULL), "");
    aeroserv_case_destroy(c);
}

static void test_file_values(void **state)
{
    char path[256];
    snprintf(path, sizeof path, "%s/good.ini", (char *)*state);
    spit(path,
         "; a comment\n"
         "# another comment\n"
         "[case]\n"
         "name = wing one  ; inline comment\n"
         "description = a; b # c\n"
         "\n"
         "[mesh]\n"
         "  n_surface = 64\n" /* indented: not a continuation line */
         "\tn_layers: 16\n"   /* ':' works as '=' */
         "farfield_radius = 1e3\r\n"
         "first_height=0.001\n"
         "cells = quad\n"
         "renumber = OFF\n"
         "[ airfoil ]\n"
         "open_te = yes\n"
         "thickness = 0.5\n"
         "[mesh]\n" /* a section may come back; its keys must still be new */
         "hinge_x = -1\n"
         "[output]\n"
         "png = 0\n"
         "vtu = On\n");
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.path = path;
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create(&p, &c), AEROSERV_OK);
    const char *s;
    long n;
    double d;
    int b;
    assert_int_equal(aeroserv_case_get_string(c, "case", "name", &s), AEROSERV_OK);
    assert_string_equal(s, "wing one");
    assert_int_equal(aeroserv_case_get_string(c, "case", "description", &s), AEROSERV_OK);
    assert_string_equal(s, "a; b # c");
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(n, 64);
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_layers", &n), AEROSERV_OK);
    assert_int_equal(n, 16);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "farfield_radius", &d), AEROSERV_OK);
    assert_true(d == 1000.0);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "first_height", &d), AEROSERV_OK);
    assert_true(d == 0.001);
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "cells", &s), AEROSERV_OK);
    assert_string_equal(s, "quad");
    assert_int_equal(aeroserv_case_get_bool(c, "mesh", "renumber", &b), AEROSERV_OK);
    assert_int_equal(b, 0);
    assert_int_equal(aeroserv_case_get_bool(c, "airfoil", "open_te", &b), AEROSERV_OK);
    assert_int_equal(b, 1);
    assert_int_equal(aeroserv_case_get_real(c, "airfoil", "thickness", &d), AEROSERV_OK);
    assert_true(d == 0.5);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "hinge_x", &d), AEROSERV_OK);
    assert_true(d == -1.0);
    assert_int_equal(aeroserv_case_get_bool(c, "output", "png", &b), AEROSERV_OK);
    assert_int_equal(b, 0);
    assert_int_equal(aeroserv_case_get_bool(c, "output", "vtu", &b), AEROSERV_OK);
    assert_int_equal(b, 1);
    /* untouched keys keep their defaults */
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "source", &s), AEROSERV_OK);
    assert_string_equal(s, "generate");
    aeroserv_case_destroy(c);
}

static void test_bom_and_crlf(void **state)
{
    (void)state;
    aeroserv_case *c = from_string("\xEF\xBB\xBF[mesh]\r\nn_surface = 20\r\n\r\n[output]\r\ndir = x y\r\n");
    long n;
    const char *s;
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(n, 20);
    assert_int_equal(aeroserv_case_get_string(c, "output", "dir", &s), AEROSERV_OK);
    assert_string_equal(s, "x y");
    aeroserv_case_destroy(c);
}

static void test_overrides(void **state)
{
    (void)state;
    aeroserv_case *c = from_string("[mesh]\nn_surface = 64\n");
    long n;
    const char *s;
    double d;
    int b;
    assert_int_equal(aeroserv_case_set_override(c, "mesh.n_surface=200"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(n, 200);
    assert_int_equal(aeroserv_case_set_override(c, " mesh . cells = quad "), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "cells", &s), AEROSERV_OK);
    assert_string_equal(s, "quad");
    assert_int_equal(aeroserv_case_set_override(c, "case.description=x=y"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_string(c, "case", "description", &s), AEROSERV_OK);
    assert_string_equal(s, "x=y");
    assert_int_equal(aeroserv_case_set_override(c, "case.description="), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_string(c, "case", "description", &s), AEROSERV_OK);
    assert_string_equal(s, "");
    assert_int_equal(aeroserv_case_set_override(c, "mesh.hinge_x=-0.5"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "hinge_x", &d), AEROSERV_OK);
    assert_true(d == -0.5);
    assert_int_equal(aeroserv_case_set_string(c, "output", "su2", "yes"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_bool(c, "output", "su2", &b), AEROSERV_OK);
    assert_int_equal(b, 1);
    /* later overrides win */
    assert_int_equal(aeroserv_case_set_override(c, "mesh.n_surface=300"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(n, 300);
    /* a failed set keeps the old value */
    assert_int_equal(aeroserv_case_set_string(c, "mesh", "n_surface", "12"), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(aeroserv_case_last_error(c),
                        "command line: [mesh] n_surface = 12: out of range [16, 1000000]");
    assert_int_equal(aeroserv_case_get_int(c, "mesh", "n_surface", &n), AEROSERV_OK);
    assert_int_equal(n, 300);
    assert_int_equal(aeroserv_case_set_string(c, "mesh", "cells", "hex"), AEROSERV_ERR_PARSE);
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "cells", &s), AEROSERV_OK);
    assert_string_equal(s, "quad");
    assert_int_equal(aeroserv_case_set_string(c, NULL, "cells", "x"), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_set_string(NULL, "mesh", "cells", "x"), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_set_override(NULL, "mesh.cells=tri"), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_set_override(c, NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_case_destroy(c);
}

static void test_override_errors(void **state)
{
    (void)state;
    expect_override_fail("mesh.n_surface=abc", AEROSERV_ERR_PARSE,
                         "command line: [mesh] n_surface = abc: not an integer");
    expect_override_fail("mesh.n_surface=1.5", AEROSERV_ERR_PARSE,
                         "command line: [mesh] n_surface = 1.5: not an integer");
    expect_override_fail("mesh.n_surface=99999999999999999999999", AEROSERV_ERR_OUT_OF_RANGE,
                         "command line: [mesh] n_surface = 99999999999999999999999: out of range [16, 1000000]");
    expect_override_fail("mesh.n_surface=1000001", AEROSERV_ERR_OUT_OF_RANGE,
                         "command line: [mesh] n_surface = 1000001: out of range [16, 1000000]");
    expect_override_fail("mesh.n_surfce=64", AEROSERV_ERR_UNKNOWN_KEY,
                         "command line: [mesh] n_surfce = 64: unknown key (did you mean n_surface?)");
    expect_override_fail("meshh.n_surface=64", AEROSERV_ERR_UNKNOWN_KEY,
                         "command line: [meshh]: unknown section (did you mean [mesh]?)");
    expect_override_fail("mesh.n_surface", AEROSERV_ERR_INVALID_ARG,
                         "command line: \"mesh.n_surface\": malformed override (expected section.key=value)");
    expect_override_fail("n_surface=64", AEROSERV_ERR_INVALID_ARG,
                         "command line: \"n_surface=64\": malformed override (expected section.key=value)");
    expect_override_fail(".n_surface=64", AEROSERV_ERR_INVALID_ARG,
                         "command line: \".n_surface=64\": malformed override (expected section.key=value)");
    expect_override_fail("mesh.=64", AEROSERV_ERR_INVALID_ARG,
                         "command line: \"mesh.=64\": malformed override (expected section.key=value)");
    expect_override_fail("", AEROSERV_ERR_INVALID_ARG,
                         "command line: \"\": malformed override (expected section.key=value)");
    expect_override_fail("case.name=a ;b", AEROSERV_ERR_PARSE,
                         "command line: [case] name = a ;b: ';' at the start or after a blank would start a comment");
    expect_override_fail("case.name=a\nb", AEROSERV_ERR_PARSE,
                         "command line: [case] name = a\nb: control character in value");
}

static void test_get_source(void **state)
{
    (void)state;
    aeroserv_case *c = from_string("[case]\nname = x\n\n[mesh]\n; c\nn_layers = 8\n");
    const char *file = NULL;
    long line = -1;
    assert_int_equal(aeroserv_case_get_source(c, "case", "name", &file, &line), AEROSERV_OK);
    assert_string_equal(file, "case.ini");
    assert_int_equal(line, 2);
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "n_layers", &file, &line), AEROSERV_OK);
    assert_string_equal(file, "case.ini");
    assert_int_equal(line, 6);
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "cells", &file, &line), AEROSERV_OK);
    assert_string_equal(file, "default");
    assert_int_equal(line, 0);
    assert_int_equal(aeroserv_case_set_override(c, "mesh.n_layers=9"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "n_layers", &file, &line), AEROSERV_OK);
    assert_string_equal(file, "command line");
    assert_int_equal(line, 0);
    assert_int_equal(aeroserv_case_get_source(c, "mesh", "n_layers", NULL, NULL), AEROSERV_OK);
    aeroserv_case_destroy(c);
}

static void test_get_path(void **state)
{
    char dir[256], path[300];
    snprintf(dir, sizeof dir, "%s/sub", (char *)*state);
    assert_int_equal(mkdir(dir, 0700), 0);
    snprintf(path, sizeof path, "%s/case.ini", dir);
    spit(path, "[mesh]\nfile = ../m.su2\n[airfoil]\nfile = /abs/x.dat\n");
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.path = path;
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create(&p, &c), AEROSERV_OK);
    char buf[512], want[512];
    snprintf(want, sizeof want, "%s/../m.su2", dir);
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, want);
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", buf, strlen(want) + 1), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", buf, strlen(want)), AEROSERV_ERR_SIZE_MISMATCH);
    assert_string_equal(buf, "");
    assert_int_equal(aeroserv_case_get_path(c, "airfoil", "file", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, "/abs/x.dat");
    /* default and empty */
    assert_int_equal(aeroserv_case_get_path(c, "case", "description", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, "");
    assert_int_equal(aeroserv_case_get_path(c, "output", "dir", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, "out");
    /* command line: relative to the working directory */
    assert_int_equal(aeroserv_case_set_override(c, "mesh.file=rel/m.su2"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, "rel/m.su2");
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", NULL, 4), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "nope", buf, sizeof buf), AEROSERV_ERR_UNKNOWN_KEY);
    aeroserv_case_destroy(c);

    /* a file name without directory: relative to the working directory */
    c = from_string("[mesh]\nfile = m.su2\n");
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, "m.su2");
    aeroserv_case_destroy(c);
}

/* ---- bad input: exact status and message -------------------------------------- */

static void test_unknown_key_and_section(void **state)
{
    (void)state;
    expect_fail("[mesh]\nsource = file\nn_surfce = 64\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:3: [mesh] n_surfce = 64: unknown key (did you mean n_surface?)");
    expect_fail("[mesh]\nresolution = 64\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:2: [mesh] resolution = 64: unknown key (section [mesh] has: source, file, "
                "format, wall_markers, farfield_markers, n_surface, n_layers, farfield_radius, "
                "first_height, le_density, te_density, hinge_density, hinge_x, cluster_width, cells, "
                "renumber)");
    expect_fail("; x\n[meshh]\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:2: [meshh]: unknown section (did you mean [mesh]?)");
    expect_fail("[solver]\ncfl = 2\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:1: [solver]: unknown section (sections: case, airfoil, mesh, output, flow, steady, motion, deform, structure, openloop, flutter, control)");
    expect_fail("[]\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:1: []: unknown section (sections: case, airfoil, mesh, output, flow, steady, motion, deform, structure, openloop, flutter, control)");
    expect_fail("n_surface = 64\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:1: n_surface = 64: key before any [section]");
    expect_fail("[Mesh]\n", AEROSERV_ERR_UNKNOWN_KEY,
                "case.ini:1: [Mesh]: unknown section (did you mean [mesh]?)");
}

static void test_bad_numbers(void **state)
{
    (void)state;
    expect_fail("[mesh]\n\n\n\nfarfield_radius = 2O\n", AEROSERV_ERR_PARSE,
                "case.ini:5: [mesh] farfield_radius = 2O: not a number");
    expect_fail("[mesh]\nfirst_height = nan\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] first_height = nan: not a finite number");
    expect_fail("[mesh]\nfarfield_radius = inf\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] farfield_radius = inf: not a finite number");
    expect_fail("[mesh]\nfarfield_radius = -Infinity\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] farfield_radius = -Infinity: not a finite number");
    expect_fail("[mesh]\nfarfield_radius = 1e999\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] farfield_radius = 1e999: not a finite number");
    expect_fail("[mesh]\nfarfield_radius =\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] farfield_radius = : not a number");
    expect_fail("[mesh]\nn_layers = 3e1\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] n_layers = 3e1: not an integer");
    expect_fail("[mesh]\nn_layers = 32.0\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] n_layers = 32.0: not an integer");
    expect_fail("[mesh]\nn_layers = 32 64\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] n_layers = 32 64: not an integer");
}

static void test_out_of_range(void **state)
{
    (void)state;
    expect_fail("[case]\nname = x\n[mesh]\n\n\n\nn_surface = 12\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:7: [mesh] n_surface = 12: out of range [16, 1000000]");
    expect_fail("[mesh]\nn_surface = 1000001\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] n_surface = 1000001: out of range [16, 1000000]");
    expect_fail("[mesh]\nn_layers = -4\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] n_layers = -4: out of range [4, 1000000]");
    /* exclusive lower bound: 1 itself refused, inclusive upper bound accepted */
    expect_fail("[mesh]\nfarfield_radius = 1\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] farfield_radius = 1: out of range (1, 10000]");
    expect_fail("[mesh]\nfarfield_radius = 10000.5\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] farfield_radius = 10000.5: out of range (1, 10000]");
    expect_fail("[mesh]\nfirst_height = 0\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] first_height = 0: out of range (0, 1)");
    expect_fail("[mesh]\nfirst_height = 1\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] first_height = 1: out of range (0, 1)");
    expect_fail("[airfoil]\nthickness = 0.51\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [airfoil] thickness = 0.51: out of range [0, 0.5]");
    expect_fail("[airfoil]\nthickness = -1e-9\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [airfoil] thickness = -1e-9: out of range [0, 0.5]");
    expect_fail("[mesh]\ncluster_width = 0\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] cluster_width = 0: out of range (0, 1]");
    aeroserv_case *c = from_string("[mesh]\nfarfield_radius = 10000\ncluster_width = 1\n"
                                   "n_surface = 16\nn_layers = 1000000\nhinge_x = 1\n");
    double d;
    assert_int_equal(aeroserv_case_get_real(c, "mesh", "farfield_radius", &d), AEROSERV_OK);
    assert_true(d == 10000.0);
    aeroserv_case_destroy(c);
}

static void test_bad_words(void **state)
{
    (void)state;
    expect_fail("[output]\npng = maybe\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [output] png = maybe: not a boolean (use true/false, yes/no, on/off or 1/0)");
    expect_fail("[output]\npng = 2\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [output] png = 2: not a boolean (use true/false, yes/no, on/off or 1/0)");
    expect_fail("[mesh]\nsource = generated\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [mesh] source = generated: not one of: generate, file");
    expect_fail("[output]\nprogress = AUTO\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [output] progress = AUTO: not one of: auto, always, never");
    expect_fail("[case]\nname = a\x01z\n", AEROSERV_ERR_PARSE,
                "case.ini:2: [case] name = a\x01z: control character in value");
}

static void test_syntax_errors(void **state)
{
    (void)state;
    expect_fail("[mesh]\nn_surface = 64\n\nthis is not a pair\n", AEROSERV_ERR_PARSE,
                "case.ini:4: syntax error: expected key = value");
    expect_fail("[mesh\nn_surface = 64\n", AEROSERV_ERR_PARSE,
                "case.ini:1: syntax error: missing ']'");
    expect_fail("[mesh] n_surface = 64\n", AEROSERV_ERR_PARSE,
                "case.ini:1: syntax error: text after ']'");
    /* the first error in the file wins, whoever finds it */
    expect_fail("[mesh]\nbroken\nn_surface = 1\n", AEROSERV_ERR_PARSE,
                "case.ini:2: syntax error: expected key = value");
    expect_fail("[mesh]\nn_surface = 1\nbroken\n", AEROSERV_ERR_OUT_OF_RANGE,
                "case.ini:2: [mesh] n_surface = 1: out of range [16, 1000000]");
    char line[400];
    snprintf(line, sizeof line, "[case]\ndescription = %0250d\n", 0);
    expect_fail(line, AEROSERV_ERR_PARSE, "case.ini:2: line too long (at most 199 characters)");
    /* comments after a section header are fine */
    aeroserv_case *c = from_string("[mesh] ; the mesh\n[output] # out\n");
    aeroserv_case_destroy(c);
}

static void test_duplicate_key(void **state)
{
    (void)state;
    expect_fail("[mesh]\nn_surface = 64\n[output]\npng = no\n[mesh]\nn_surface = 96\n", AEROSERV_ERR_PARSE,
                "case.ini:6: [mesh] n_surface: set twice (first on line 2)");
    expect_fail("[case]\nname = a\n   name = b\n", AEROSERV_ERR_PARSE,
                "case.ini:3: [case] name: set twice (first on line 2)");
}

static void test_missing_file(void **state)
{
    char path[300], buf[AEROSERV_ERROR_TEXT_MAX], want[400];
    snprintf(path, sizeof path, "%s/nope.ini", (char *)*state);
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.path = path;
    p.error_text = buf;
    p.error_text_size = sizeof buf;
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create(&p, &c), AEROSERV_ERR_IO);
    assert_null(c);
    snprintf(want, sizeof want, "%s: cannot open: No such file or directory", path);
    assert_string_equal(buf, want);
    /* error_text outside struct_size is not written */
    buf[0] = 'x';
    buf[1] = '\0';
    p.struct_size = offsetof(aeroserv_case_params, error_text);
    assert_int_equal(aeroserv_case_create(&p, &c), AEROSERV_ERR_IO);
    assert_string_equal(buf, "x");
}

typedef struct log_seen {
    int calls;
    aeroserv_log_level level;
    char text[AEROSERV_ERROR_TEXT_MAX];
} log_seen;

static void log_cb(void *user, aeroserv_log_level level, const char *message)
{
    log_seen *s = user;
    s->calls++;
    s->level = level;
    snprintf(s->text, sizeof s->text, "%s", message);
}

static void test_log_and_error_text(void **state)
{
    (void)state;
    log_seen seen;
    memset(&seen, 0, sizeof seen);
    char small[16];
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.log = log_cb;
    p.log_user = &seen;
    p.error_text = small;
    p.error_text_size = sizeof small;
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create_from_string(&p, "[mesh]\ncells = hex\n", "a.ini", &c),
                     AEROSERV_ERR_PARSE);
    assert_int_equal(seen.calls, 1);
    assert_int_equal(seen.level, AEROSERV_LOG_ERROR);
    assert_string_equal(seen.text, "a.ini:2: [mesh] cells = hex: not one of: tri, quad");
    assert_string_equal(small, "a.ini:2: [mesh]"); /* truncated to the buffer */
    /* a NULL name reads "<string>" */
    assert_int_equal(aeroserv_case_create_from_string(&p, "[x]\n", NULL, &c), AEROSERV_ERR_UNKNOWN_KEY);
    assert_string_equal(seen.text, "<string>:1: [x]: unknown section (sections: case, airfoil, mesh, output, flow, steady, motion, deform, structure, openloop, flutter, control)");
}

/* ---- output ------------------------------------------------------------------- */

static void assert_same_values(const aeroserv_case *a, const aeroserv_case *b)
{
    for (size_t i = 0; i < aeroserv__case_schema_count; i++) {
        const aeroserv__case_key *k = &aeroserv__case_schema[i];
        if (!k->key[0]) continue;
        switch (k->type) {
        case AEROSERV_CASE_REAL: {
            double x, y;
            assert_int_equal(aeroserv_case_get_real(a, k->section, k->key, &x), AEROSERV_OK);
            assert_int_equal(aeroserv_case_get_real(b, k->section, k->key, &y), AEROSERV_OK);
            assert_true(x == y);
            break;
        }
        case AEROSERV_CASE_INT: {
            long x, y;
            assert_int_equal(aeroserv_case_get_int(a, k->section, k->key, &x), AEROSERV_OK);
            assert_int_equal(aeroserv_case_get_int(b, k->section, k->key, &y), AEROSERV_OK);
            assert_int_equal(x, y);
            break;
        }
        case AEROSERV_CASE_BOOL: {
            int x, y;
            assert_int_equal(aeroserv_case_get_bool(a, k->section, k->key, &x), AEROSERV_OK);
            assert_int_equal(aeroserv_case_get_bool(b, k->section, k->key, &y), AEROSERV_OK);
            assert_int_equal(x, y);
            break;
        }
        case AEROSERV_CASE_STRING:
        case AEROSERV_CASE_CHOICE: {
            const char *x, *y;
            assert_int_equal(aeroserv_case_get_string(a, k->section, k->key, &x), AEROSERV_OK);
            assert_int_equal(aeroserv_case_get_string(b, k->section, k->key, &y), AEROSERV_OK);
            assert_string_equal(x, y);
            break;
        }
        }
    }
}

static void test_write_round_trip(void **state)
{
    char path[300];
    snprintf(path, sizeof path, "%s/written.ini", (char *)*state);
    aeroserv_case *a = from_string("[case]\nname = round trip\ndescription = a;b #c = d: e\n"
                                   "[mesh]\nsource = file\nfile = ../x y.su2\nfirst_height = 0.00123456789012345\n"
                                   "n_surface = 1000\nrenumber = no\nwall_markers = airfoil, flap\n");
    assert_int_equal(aeroserv_case_set_override(a, "mesh.farfield_radius=1e-0+2.5"), AEROSERV_ERR_PARSE);
    assert_int_equal(aeroserv_case_set_override(a, "mesh.farfield_radius=30.000000000000004"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_set_override(a, "output.progress=never"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_write(a, path), AEROSERV_OK);
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.path = path;
    aeroserv_case *b = NULL;
    assert_int_equal(aeroserv_case_create(&p, &b), AEROSERV_OK);
    assert_same_values(a, b);
    /* no temporary left behind */
    char tmp[400];
    snprintf(tmp, sizeof tmp, "%s.tmp.%ld", path, (long)getpid());
    assert_int_not_equal(access(tmp, F_OK), 0);
    /* unwritable path */
    char bad[400];
    snprintf(bad, sizeof bad, "%s/no/such/dir/x.ini", (char *)*state);
    assert_int_equal(aeroserv_case_write(a, bad), AEROSERV_ERR_IO);
    assert_non_null(strstr(aeroserv_case_last_error(a), "cannot write"));
    assert_int_equal(aeroserv_case_write(a, NULL), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_write(NULL, path), AEROSERV_ERR_INVALID_ARG);
    aeroserv_case_destroy(a);
    aeroserv_case_destroy(b);
}

/* cases/default.ini is exactly what aeroserv_case_write() gives for the defaults. */
static void test_default_ini_current(void **state)
{
    char path[300];
    snprintf(path, sizeof path, "%s/default.ini", (char *)*state);
    aeroserv_case *c = from_string("");
    assert_int_equal(aeroserv_case_write(c, path), AEROSERV_OK);
    aeroserv_case_destroy(c);
    char *got = slurp(path);
    char *want = slurp(CASES_DIR "/default.ini");
    assert_non_null(got);
    if (!want) fail_msg("cannot read %s", CASES_DIR "/default.ini");
    if (strcmp(got, want) != 0)
        fail_msg("cases/default.ini differs from aeroserv_case_write() of the defaults; regenerate it");
    free(got);
    free(want);
}

static void test_shipped_cases_load(void **state)
{
    (void)state;
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.path = CASES_DIR "/naca0012_su2_mesh.ini";
    aeroserv_case *c = NULL;
    assert_int_equal(aeroserv_case_create(&p, &c), AEROSERV_OK);
    const char *s;
    assert_int_equal(aeroserv_case_get_string(c, "mesh", "source", &s), AEROSERV_OK);
    assert_string_equal(s, "file");
    char buf[1024];
    assert_int_equal(aeroserv_case_get_path(c, "mesh", "file", buf, sizeof buf), AEROSERV_OK);
    assert_string_equal(buf, CASES_DIR "/../data/meshes/mesh_NACA0012_inv.su2");
    assert_int_equal(access(buf, R_OK), 0);
    aeroserv_case_destroy(c);
}

/* docs/cases.md holds the tables of aeroserv_case_write_doc() verbatim. */
static void test_write_doc_matches_docs(void **state)
{
    char path[300];
    snprintf(path, sizeof path, "%s/cases_tables.md", (char *)*state);
    assert_int_equal(aeroserv_case_write_doc(path), AEROSERV_OK);
    char *got = slurp(path);
    char *docs = slurp(DOCS_CASES);
    assert_non_null(got);
    if (!docs) fail_msg("cannot read %s", DOCS_CASES);
    assert_non_null(strstr(got, "| `n_surface` | int | `128` | [16, 1000000] |  | nodes on the airfoil surface |\n"));
    assert_non_null(strstr(got, "| `farfield_radius` | real | `25` | (1, 10000] | c |"));
    if (!strstr(docs, got))
        fail_msg("docs/cases.md does not contain the output of aeroserv_case_write_doc(); regenerate it");
    assert_int_equal(aeroserv_case_write_doc(NULL), AEROSERV_ERR_INVALID_ARG);
    snprintf(path, sizeof path, "%s/no/such/dir/x.md", (char *)*state);
    assert_int_equal(aeroserv_case_write_doc(path), AEROSERV_ERR_IO);
    free(got);
    free(docs);
}

static int only_flow(const char *section, const char *key, void *user)
{
    (void)key;
    return strcmp(section, (const char *)user) == 0;
}

/* The signature: FNV-1a 64 of "<section>.<key> = <value>\n" over the kept keys; the same
 * values give the same signature whatever their origin, a kept key's change changes it,
 * a filtered key's does not. */
static void test_signature(void **state)
{
    (void)state;
    aeroserv_case *a = from_string("[flow]\nmach = 0.8\n");
    aeroserv_case *b = from_string("[flow]\nmach = 0.85\n");
    uint64_t sa = 0, sb = 0, s0 = 0;
    assert_int_equal(aeroserv_case_get_signature(a, only_flow, "flow", &sa), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_signature(b, only_flow, "flow", &sb), AEROSERV_OK);
    assert_true(sa != sb);
    assert_int_equal(aeroserv_case_set_override(b, "flow.mach=0.8"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_signature(b, only_flow, "flow", &sb), AEROSERV_OK);
    assert_true(sa == sb);
    /* a key outside the filter */
    assert_int_equal(aeroserv_case_set_override(b, "structure.mu=12"), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_signature(b, only_flow, "flow", &sb), AEROSERV_OK);
    assert_true(sa == sb);
    assert_int_equal(aeroserv_case_get_signature(a, NULL, NULL, &sa), AEROSERV_OK);
    assert_int_equal(aeroserv_case_get_signature(b, NULL, NULL, &sb), AEROSERV_OK);
    assert_true(sa != sb);
    /* the definition, by hand on a filter that keeps one key */
    assert_int_equal(aeroserv_case_get_signature(a, only_flow, "case", &s0), AEROSERV_OK);
    {
        const char *name = NULL;
        assert_int_equal(aeroserv_case_get_string(a, "case", "name", &name), AEROSERV_OK);
        const char *desc = NULL;
        assert_int_equal(aeroserv_case_get_string(a, "case", "description", &desc), AEROSERV_OK);
        char text[1024];
        snprintf(text, sizeof text, "case.name =%s%s\ncase.description =%s%s\n", name[0] ? " " : "", name,
                 desc[0] ? " " : "", desc);
        uint64_t h = UINT64_C(0xcbf29ce484222325);
        for (const char *q = text; *q; q++) {
            h ^= (unsigned char)*q;
            h *= UINT64_C(0x100000001b3);
        }
        assert_true(h == s0);
    }
    assert_int_equal(aeroserv_case_get_signature(NULL, NULL, NULL, &sa), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_signature(a, NULL, NULL, NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_case_destroy(a);
    aeroserv_case_destroy(b);
}

/* The case binding: values and conversions, the key table against the schema, and a
 * refusal named through the table end to end. */
static void test_binding(void **state)
{
    (void)state;
    aeroserv_case *c = from_string("[flow]\nmach = 0.7\nmoment_x = 0.3\nhinge_x = 0.8\n"
                                   "[structure]\na = -0.2\nc_beta = 0.6\nu_reduced = 2\nx_alpha = 0.6\n"
                                   "r_alpha2 = 0.25\n[control]\nbeta_max = 2\nt_e = 0.4\ncutoff_fraction = 0.9\n"
                                   "disturbance = alpha\ndisturbance_size = 1\nlearning = 10\ndisturb_after = 5\n");
    aeroserv_flow_params fp;
    assert_int_equal(aeroserv_case_get_flow_params(c, AEROSERV_CASE_BIND_FLOW, &fp), AEROSERV_OK);
    assert_true(fp.mach == 0.7 && fp.moment_x == 0.3 && fp.hinge_x == 0.8 && fp.mesh == NULL);
    assert_int_equal(aeroserv_case_get_flow_params(c, AEROSERV_CASE_BIND_FLOW_AEROELASTIC, &fp), AEROSERV_OK);
    assert_true(fp.moment_x == 0.4 && fp.hinge_x == 0.8 && fp.moment_y == 0.0);
    assert_int_equal(aeroserv_case_get_flow_params(c, AEROSERV_CASE_BIND_STEADY, &fp), AEROSERV_ERR_INVALID_ARG);
    aeroserv_deformer_params dp;
    assert_int_equal(aeroserv_case_get_deformer_params(c, AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC, &dp), AEROSERV_OK);
    assert_true(dp.pivot_x == 0.4 && dp.hinge_x == 0.8);
    aeroserv_structure_params sp;
    assert_int_equal(aeroserv_case_get_structure_params(c, &sp), AEROSERV_OK);
    assert_true(sp.mach == 0.7 && sp.a == -0.2 && sp.u_reduced == 2);
    aeroserv_adaptive_params ap;
    assert_int_equal(aeroserv_case_get_adaptive_params(c, &ap), AEROSERV_OK);
    const double pi = 3.14159265358979323846, wa = 2.0 * 0.7 / 2.0;
    assert_true(fabs(ap.beta_max - 2 * pi / 180) < 1e-15);
    assert_true(fabs(ap.t_e - 0.4 * pi / wa) < 1e-14 && fabs(ap.cutoff - 0.9 * pi / ap.t_e) < 1e-14);
    assert_true(ap.disturbance == AEROSERV_ADAPTIVE_DISTURB_ALPHA && fabs(ap.disturbance_size - pi / 180) < 1e-15);
    assert_int_equal(ap.disturbance_sample, 15);
    aeroserv_linflutter_section ls;
    assert_int_equal(aeroserv_case_get_linflutter_section(c, &ls), AEROSERV_OK);
    assert_true(ls.a == -0.2 && ls.x_alpha == 0.6 && ls.r_alpha2 == 0.25);
    /* the runs: [openloop] with the velocities in flow time, [control]'s scheme and steps */
    aeroserv_case *c2 = from_string("[flow]\nmach = 0.7\n[structure]\nu_reduced = 2\n[openloop]\nscheme = explicit\n"
                                    "periods = 3\nhdot0 = 0.1\nalphadot0 = 2\nalpha0 = 1\n[control]\nscheme = dual\n"
                                    "steps_per_sample = 16\ndual_passes = 2\ndual_scheme = newton\n");
    aeroserv_openloop_params op;
    assert_int_equal(aeroserv_case_get_openloop_params(c2, NULL, &op), AEROSERV_OK);
    assert_true(op.scheme == AEROSERV_COUPLED_EXPLICIT && op.periods == 3 && op.flow == NULL);
    assert_true(fabs(op.q0[1] - pi / 180) < 1e-15 && op.q0[0] == 0 && op.q0[2] == 0);
    assert_true(fabs(op.qdot0[0] - 2 * 0.1 * wa) < 1e-15 && fabs(op.qdot0[1] - 2 * pi / 180 * wa) < 1e-15);
    aeroserv_closedloop_params clp;
    assert_int_equal(aeroserv_case_get_closedloop_params(c2, &clp), AEROSERV_OK);
    assert_true(clp.scheme == AEROSERV_COUPLED_DUAL && clp.steps_per_sample == 16 && clp.dual_passes == 2);
    assert_true(clp.dual_scheme == AEROSERV_STEADY_NEWTON && clp.adaptive == NULL && clp.checkpoint_path == NULL);
    assert_int_equal(aeroserv_case_get_closedloop_params(NULL, &clp), AEROSERV_ERR_INVALID_ARG);
    assert_int_equal(aeroserv_case_get_openloop_params(c2, NULL, NULL), AEROSERV_ERR_INVALID_ARG);
    aeroserv_case_destroy(c2);

    /* every bound member names a key of the schema */
    static const struct {
        aeroserv_case_binding b;
        const char *field;
    } members[] = {
        {AEROSERV_CASE_BIND_FLOW, "mach"}, {AEROSERV_CASE_BIND_FLOW, "alpha_deg"}, {AEROSERV_CASE_BIND_FLOW, "irs_eps"},
        {AEROSERV_CASE_BIND_FLOW, "hinge_y"}, {AEROSERV_CASE_BIND_FLOW_AEROELASTIC, "moment_x"},
        {AEROSERV_CASE_BIND_STEADY, "max_iter"}, {AEROSERV_CASE_BIND_STEADY, "cfl_max"},
        {AEROSERV_CASE_BIND_STEADY, "scheme"}, {AEROSERV_CASE_BIND_DEFORMER, "pivot_x"},
        {AEROSERV_CASE_BIND_DEFORMER, "sor_omega"}, {AEROSERV_CASE_BIND_DEFORMER_AEROELASTIC, "hinge_x"},
        {AEROSERV_CASE_BIND_STRUCTURE, "zeta_beta"}, {AEROSERV_CASE_BIND_STRUCTURE, "mach"},
        {AEROSERV_CASE_BIND_STRUCTURE, "omega_h_ratio"}, {AEROSERV_CASE_BIND_LINFLUTTER, "omega_h_over_alpha"},
        {AEROSERV_CASE_BIND_LINFLUTTER, "damping_alpha"}, {AEROSERV_CASE_BIND_ADAPTIVE, "n_modes"},
        {AEROSERV_CASE_BIND_ADAPTIVE, "random_amplitude"}, {AEROSERV_CASE_BIND_ADAPTIVE, "rate_max"},
        {AEROSERV_CASE_BIND_ADAPTIVE, "cutoff"}, {AEROSERV_CASE_BIND_ADAPTIVE, "max_samples"},
        {AEROSERV_CASE_BIND_OPENLOOP, "steps_per_period"}, {AEROSERV_CASE_BIND_OPENLOOP, "dual_cfl"},
        {AEROSERV_CASE_BIND_CLOSEDLOOP, "steps_per_sample"}, {AEROSERV_CASE_BIND_CLOSEDLOOP, "dual_passes"},
    };
    for (size_t k = 0; k < sizeof members / sizeof members[0]; k++) {
        const char *sec = NULL, *key = NULL;
        char buf[512];
        assert_int_equal(aeroserv_case_key_of(members[k].b, members[k].field, &sec, &key), AEROSERV_OK);
        if (aeroserv_case_describe_key(c, sec, key, buf, sizeof buf) != AEROSERV_OK)
            fail_msg("binding %d, %s: [%s] %s is not a key of the schema", (int)members[k].b, members[k].field, sec,
                     key);
    }
    assert_int_equal(aeroserv_case_key_of(AEROSERV_CASE_BIND_FLOW, "mesh", NULL, NULL), AEROSERV_ERR_UNKNOWN_KEY);
    assert_int_equal(aeroserv_case_key_of(AEROSERV_CASE_BIND_FLOW, NULL, NULL, NULL), AEROSERV_ERR_INVALID_ARG);

    /* a refusal end to end: the mass matrix (r_alpha2 0.25 <= x_alpha^2 0.36) */
    char err[AEROSERV_ERROR_TEXT_MAX], text[2048];
    const char *field = "unset";
    sp.error_text = err;
    sp.error_text_size = sizeof err;
    sp.error_field = &field;
    aeroserv_structure *st = NULL;
    assert_int_equal(aeroserv_structure_create(&sp, &st), AEROSERV_ERR_NONPHYSICAL);
    assert_non_null(field);
    assert_string_equal(field, "r_alpha2");
    assert_int_equal(aeroserv_case_describe_refusal(c, AEROSERV_CASE_BIND_STRUCTURE, field, err, text, sizeof text),
                     AEROSERV_OK);
    assert_non_null(strstr(text, "case.ini:10: [structure] r_alpha2 = 0.25: refused: structure: mass matrix"));
    /* the same member in the linear solution */
    aeroserv_linflutter_result lr;
    field = "unset";
    ls.error_field = &field;
    assert_int_not_equal(aeroserv_linflutter_solve(&ls, AEROSERV_LINFLUTTER_PK, 1, &lr, err, sizeof err), AEROSERV_OK);
    assert_string_equal(field, "r_alpha2");
    /* no field: the message alone */
    assert_int_equal(aeroserv_case_describe_refusal(c, AEROSERV_CASE_BIND_STRUCTURE, NULL, "msg", text, sizeof text),
                     AEROSERV_ERR_UNKNOWN_KEY);
    assert_string_equal(text, "msg");
    /* a range refusal names its member; a success leaves no field behind in the record */
    aeroserv_case_get_structure_params(c, &sp);
    sp.x_alpha = 0;
    sp.mu = -1;
    field = NULL;
    sp.error_field = &field;
    assert_int_equal(aeroserv_structure_create(&sp, &st), AEROSERV_ERR_OUT_OF_RANGE);
    assert_string_equal(field, "mu");
    aeroserv_case_destroy(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_schema_well_formed),
        cmocka_unit_test(test_signature),
        cmocka_unit_test(test_binding),
        cmocka_unit_test(test_params_init),
        cmocka_unit_test(test_defaults),
        cmocka_unit_test(test_getter_errors),
        cmocka_unit_test_setup_teardown(test_file_values, make_tmpdir, remove_tmpdir),
        cmocka_unit_test(test_bom_and_crlf),
        cmocka_unit_test(test_overrides),
        cmocka_unit_test(test_override_errors),
        cmocka_unit_test(test_get_source),
        cmocka_unit_test_setup_teardown(test_get_path, make_tmpdir, remove_tmpdir),
        cmocka_unit_test(test_unknown_key_and_section),
        cmocka_unit_test(test_bad_numbers),
        cmocka_unit_test(test_out_of_range),
        cmocka_unit_test(test_bad_words),
        cmocka_unit_test(test_syntax_errors),
        cmocka_unit_test(test_duplicate_key),
        cmocka_unit_test_setup_teardown(test_missing_file, make_tmpdir, remove_tmpdir),
        cmocka_unit_test(test_log_and_error_text),
        cmocka_unit_test_setup_teardown(test_write_round_trip, make_tmpdir, remove_tmpdir),
        cmocka_unit_test_setup_teardown(test_default_ini_current, make_tmpdir, remove_tmpdir),
        cmocka_unit_test(test_shipped_cases_load),
        cmocka_unit_test_setup_teardown(test_write_doc_matches_docs, make_tmpdir, remove_tmpdir),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

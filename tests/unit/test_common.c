/* Unit tests of lib/common: status text, error recording, parsing helpers, atomic files. */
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
#include "common/common_internal.h"

static void test_strerror_and_names(void **state)
{
    (void)state;
    assert_string_equal(aeroserv_strerror(AEROSERV_OK), "success");
    assert_string_equal(aeroserv_strerror(AEROSERV_ERR_PARSE), "malformed input file");
    assert_string_equal(aeroserv_status_name(AEROSERV_ERR_BAD_MESH), "AEROSERV_ERR_BAD_MESH");
    assert_string_equal(aeroserv_strerror((aeroserv_status)-999), "unknown status");
    assert_string_equal(aeroserv_status_name((aeroserv_status)42), "AEROSERV_UNKNOWN_STATUS");
    /* frozen values */
    assert_int_equal(AEROSERV_ERR_INVALID_ARG, -1);
    assert_int_equal(AEROSERV_ERR_OUT_OF_RANGE, -2);
    assert_int_equal(AEROSERV_ERR_BAD_MESH, -4);
    assert_int_equal(AEROSERV_ERR_LAPACK, -10);
}

static void test_version(void **state)
{
    (void)state;
    assert_int_equal(aeroserv_version(), AEROSERV_VERSION_NUMBER);
    assert_string_equal(aeroserv_version_string(), AEROSERV_VERSION_STRING);
    char buf[32];
    snprintf(buf, sizeof buf, "%d.%d.%d", AEROSERV_VERSION_MAJOR, AEROSERV_VERSION_MINOR, AEROSERV_VERSION_PATCH);
    assert_string_equal(buf, aeroserv_version_string());
}

typedef struct log_capture {
    int calls;
    aeroserv_log_level level;
    char text[AEROSERV_ERROR_TEXT_MAX];
} log_capture;

static void capture(void *user, aeroserv_log_level level, const char *msg)
{
    log_capture *c = user;
    c->calls++;
    c->level = level;
    snprintf(c->text, sizeof c->text, "%s", msg);
}

static void test_fail_records_and_logs(void **state)
{
    (void)state;
    log_capture cap = {0, AEROSERV_LOG_DEBUG, ""};
    aeroserv__err e;
    aeroserv__err_init(&e, capture, &cap);
    aeroserv_status st = aeroserv__fail(&e, AEROSERV_ERR_PARSE, "%s:%d: bad value '%s'", "a.su2", 12, "x1");
    assert_int_equal(st, AEROSERV_ERR_PARSE);
    assert_int_equal(e.status, AEROSERV_ERR_PARSE);
    assert_string_equal(e.text, "a.su2:12: bad value 'x1'");
    assert_int_equal(cap.calls, 1);
    assert_int_equal(cap.level, AEROSERV_LOG_ERROR);
    assert_string_equal(cap.text, e.text);
    char small[8];
    aeroserv__export_error(&e, small, sizeof small);
    assert_string_equal(small, "a.su2:1");
    aeroserv__export_error(&e, NULL, 0); /* accepted */
    aeroserv__log(&e, AEROSERV_LOG_INFO, "n = %d", 3);
    assert_int_equal(cap.calls, 2);
    assert_string_equal(cap.text, "n = 3");
}

static void test_parse_numbers(void **state)
{
    (void)state;
    double d;
    long l;
    assert_int_equal(aeroserv__parse_double(" 1.5e-3 ", &d), 0);
    assert_true(d == 1.5e-3);
    assert_int_equal(aeroserv__parse_double("nan", &d), -1);
    assert_int_equal(aeroserv__parse_double("inf", &d), -1);
    assert_int_equal(aeroserv__parse_double("1e400", &d), -1);
    assert_int_equal(aeroserv__parse_double("2O", &d), -1);
    assert_int_equal(aeroserv__parse_double("", &d), -1);
    assert_int_equal(aeroserv__parse_long("42", &l), 0);
    assert_int_equal(l, 42);
    assert_int_equal(aeroserv__parse_long("4.2", &l), -1);
    assert_int_equal(aeroserv__parse_long("99999999999999999999999", &l), -1);
}

static void test_lexer(void **state)
{
    (void)state;
    const char text[] = "a b\r\n\n  c\td  \nlast";
    aeroserv__lexer lx;
    aeroserv__lexer_init(&lx, text, sizeof text - 1, "t");
    char line[16], *tok[4];
    assert_int_equal(aeroserv__lexer_next_line(&lx, line, sizeof line), 1);
    assert_string_equal(line, "a b");
    assert_int_equal(lx.line, 1);
    assert_int_equal(aeroserv__lexer_next_line(&lx, line, sizeof line), 1);
    assert_string_equal(line, "");
    assert_int_equal(aeroserv__lexer_next_line(&lx, line, sizeof line), 1);
    assert_int_equal(aeroserv__split_tokens(line, tok, 4), 2);
    assert_string_equal(tok[0], "c");
    assert_string_equal(tok[1], "d");
    assert_int_equal(aeroserv__lexer_next_line(&lx, line, sizeof line), 1);
    assert_string_equal(line, "last");
    assert_int_equal(lx.line, 4);
    assert_int_equal(aeroserv__lexer_next_line(&lx, line, sizeof line), 0);
    char tiny[3];
    aeroserv__lexer_init(&lx, text, sizeof text - 1, "t");
    assert_int_equal(aeroserv__lexer_next_line(&lx, tiny, sizeof tiny), -1);
}

static void test_atomic_output(void **state)
{
    (void)state;
    char dir[] = "/tmp/aeroserv_test_XXXXXX";
    assert_non_null(mkdtemp(dir));
    char path[256];
    snprintf(path, sizeof path, "%s/out.txt", dir);
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__outfile o;
    assert_int_equal(aeroserv__outfile_open(&e, &o, path), AEROSERV_OK);
    fputs("first\n", o.f);
    assert_int_equal(aeroserv__outfile_commit(&e, &o), AEROSERV_OK);
    /* a second, aborted write leaves the first file intact */
    assert_int_equal(aeroserv__outfile_open(&e, &o, path), AEROSERV_OK);
    fputs("partial", o.f);
    aeroserv__outfile_abort(&o);
    char *buf;
    size_t len;
    assert_int_equal(aeroserv__read_file(&e, path, &buf, &len), AEROSERV_OK);
    assert_string_equal(buf, "first\n");
    free(buf);
    /* unwritable place */
    char bad[300];
    snprintf(bad, sizeof bad, "%s/no/such/dir/x.txt", dir);
    assert_int_equal(aeroserv__outfile_open(&e, &o, bad), AEROSERV_ERR_IO);
    assert_non_null(strstr(e.text, "cannot write"));
    assert_int_equal(aeroserv__read_file(&e, bad, &buf, &len), AEROSERV_ERR_IO);
    remove(path);
    rmdir(dir);
}

static void test_alloc_overflow(void **state)
{
    (void)state;
    assert_null(aeroserv__malloc_array(SIZE_MAX / 2, 4));
    void *p = aeroserv__malloc_array(0, 8);
    assert_non_null(p);
    free(p);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_strerror_and_names), cmocka_unit_test(test_version),
        cmocka_unit_test(test_fail_records_and_logs), cmocka_unit_test(test_parse_numbers),
        cmocka_unit_test(test_lexer), cmocka_unit_test(test_atomic_output),
        cmocka_unit_test(test_alloc_overflow),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

/* The flutter-boundary search of the library (include/aeroserv/flutter.h) on model
 * responses: false position finds a linear damping's zero in a few runs, bisection takes
 * over where an end is not an oscillation, a finer tolerance continues the same sequence,
 * and the refusals. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>

#include <cmocka.h>

#include "aeroserv/flutter.h"

/* a model section: zeta = 0.05 (uf - U)(1 + 0.3 U), a growing oscillation above uf; above
 * u_div (if > 0) a static divergence */
typedef struct model {
    double uf, u_div;
} model;

static aeroserv_flutter_run respond(const model *m, double u)
{
    aeroserv_flutter_run r = {u, 0, AEROSERV_RESPONSE_DECAYING, 0.05 * (m->uf - u) * (1 + 0.3 * u), 0.6};
    r.unstable = r.zeta < 0;
    if (r.unstable) r.kind = AEROSERV_RESPONSE_GROWING;
    if (m->u_div > 0 && u > m->u_div) {
        r.unstable = 1;
        r.kind = AEROSERV_RESPONSE_DIVERGENCE;
        r.zeta = -1;
        r.omega = 0;
    }
    return r;
}

static aeroserv_flutter_search *start(double lo, double hi, double tol)
{
    aeroserv_flutter_search_params p;
    aeroserv_flutter_search_params_init(&p);
    p.u_low = lo;
    p.u_high = hi;
    p.tolerance = tol;
    aeroserv_flutter_search *s = NULL;
    assert_int_equal(aeroserv_flutter_search_create(&p, &s), AEROSERV_OK);
    return s;
}

/* run the search on the model, recording the U of every run */
static aeroserv_flutter_result drive(aeroserv_flutter_search *s, const model *m, double *us, int *n)
{
    double u;
    *n = 0;
    while (aeroserv_flutter_search_next(s, &u)) {
        us[(*n)++] = u;
        aeroserv_flutter_run r = respond(m, u);
        assert_int_equal(aeroserv_flutter_search_feed(s, &r), AEROSERV_OK);
        assert_true(*n < 100);
    }
    aeroserv_flutter_result res;
    res.struct_size = sizeof res;
    assert_int_equal(aeroserv_flutter_search_get_result(s, &res), AEROSERV_OK);
    return res;
}

static void test_false_position(void **state)
{
    (void)state;
    const model m = {2.345, 0};
    double us[100], us2[100];
    int n, n2;
    aeroserv_flutter_search *s = start(1, 4, 1e-3);
    aeroserv_flutter_result res = drive(s, &m, us, &n);
    assert_int_equal(res.status, AEROSERV_FLUTTER_BRACKETED);
    assert_true(us[0] == 1 && us[1] == 4);
    assert_true(res.u_stable <= m.uf && m.uf <= res.u_unstable);
    assert_true((res.u_unstable - res.u_stable) / res.u_stable <= 1e-3);
    assert_int_equal(res.runs, n);
    assert_int_equal(res.kind, AEROSERV_RESPONSE_GROWING);
    assert_int_equal(res.static_divergence, 0);
    print_message("false position: U_f %.6f in [%.6f, %.6f] after %d runs (bisection from [1, 4] to 0.1 %%: 13)\n",
                  res.u_flutter, res.u_stable, res.u_unstable, n);
    assert_true(n <= 10);
    aeroserv_flutter_search_destroy(s);
    /* a finer tolerance: the same runs first, then more */
    s = start(1, 4, 1e-6);
    res = drive(s, &m, us2, &n2);
    assert_true(n2 > n);
    for (int i = 0; i < n; i++) assert_true(us2[i] == us[i]);
    assert_true(fabs(res.u_flutter - m.uf) < 1e-5 * m.uf);
    aeroserv_flutter_search_destroy(s);
}

static void test_divergence_bisects(void **state)
{
    (void)state;
    /* divergence above 2.2, flutter would be at 3: the boundary is the divergence, bisected */
    const model m = {3.0, 2.2};
    double us[100];
    int n;
    aeroserv_flutter_search *s = start(1, 4, 1e-2);
    aeroserv_flutter_result res = drive(s, &m, us, &n);
    assert_int_equal(res.status, AEROSERV_FLUTTER_BRACKETED);
    assert_true(res.u_stable <= 2.2 && 2.2 <= res.u_unstable);
    assert_int_equal(res.kind, AEROSERV_RESPONSE_DIVERGENCE);
    assert_int_equal(res.static_divergence, 1);
    assert_true(us[2] == 2.5); /* the first refinement bisects */
    aeroserv_flutter_search_destroy(s);
}

static void test_none_and_failure(void **state)
{
    (void)state;
    double us[100];
    int n;
    const model above = {10, 0}, below = {0.5, 0};
    aeroserv_flutter_search *s = start(1, 4, 1e-2);
    aeroserv_flutter_result res = drive(s, &above, us, &n);
    assert_int_equal(res.status, AEROSERV_FLUTTER_NONE_IN_RANGE);
    assert_true(res.u_stable == 4 && isnan(res.u_unstable) && n == 2);
    aeroserv_flutter_search_destroy(s);
    s = start(1, 4, 1e-2);
    res = drive(s, &below, us, &n);
    assert_int_equal(res.status, AEROSERV_FLUTTER_NONE_IN_RANGE);
    assert_true(res.u_unstable == 1 && n == 1);
    aeroserv_flutter_search_destroy(s);
    /* a failed run ends the search; a run at another U and a run after the end are refused */
    s = start(1, 4, 1e-2);
    aeroserv_flutter_run r = {2.0, 0, AEROSERV_RESPONSE_DECAYING, 0.1, 0.5};
    assert_int_equal(aeroserv_flutter_search_feed(s, &r), AEROSERV_ERR_INVALID_ARG);
    assert_string_equal(aeroserv_flutter_search_last_error(s),
                        "flutter search: fed a run at U = 2, but the search asked for U = 1");
    r.u = 1;
    r.unstable = -1;
    assert_int_equal(aeroserv_flutter_search_feed(s, &r), AEROSERV_OK);
    res.struct_size = sizeof res;
    assert_int_equal(aeroserv_flutter_search_get_result(s, &res), AEROSERV_OK);
    assert_int_equal(res.status, AEROSERV_FLUTTER_FAILED);
    assert_true(res.u_failed == 1);
    double u;
    assert_int_equal(aeroserv_flutter_search_next(s, &u), 0);
    assert_int_equal(aeroserv_flutter_search_feed(s, &r), AEROSERV_ERR_STATE);
    aeroserv_flutter_search_destroy(s);
    /* bad parameters */
    aeroserv_flutter_search_params p;
    aeroserv_flutter_search_params_init(&p);
    p.u_low = 3;
    p.u_high = 2;
    char err[256] = "";
    p.error_text = err;
    p.error_text_size = sizeof err;
    assert_int_equal(aeroserv_flutter_search_create(&p, &s), AEROSERV_ERR_OUT_OF_RANGE);
    assert_null(s);
    assert_string_equal(err, "flutter search: u_low = 3, u_high = 2, tolerance = 0.01, max_refine = 60: out of range "
                             "(0 < u_low < u_high, tolerance > 0, max_refine >= 0)");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_false_position),
        cmocka_unit_test(test_divergence_bisects),
        cmocka_unit_test(test_none_and_failure),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

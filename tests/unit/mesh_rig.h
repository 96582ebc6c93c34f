/* Test helper: a generated O-mesh around a named airfoil (ns, nl: 0 = the generator's
 * defaults), asserting each call. Header-only, after cmocka.h, for the unit tests of the flow. */
#ifndef AEROSERV_TEST_MESH_RIG_H
#define AEROSERV_TEST_MESH_RIG_H

#include "aeroserv/aeroserv.h"

static aeroserv_mesh *gen_mesh(const char *name, int ns, int nl)
{
    aeroserv_airfoil_params ap;
    aeroserv_airfoil_params_init(&ap);
    ap.name = name;
    aeroserv_airfoil *af = NULL;
    assert_int_equal(aeroserv_airfoil_create(&ap, &af), AEROSERV_OK);
    aeroserv_mesh_gen_params gp;
    aeroserv_mesh_gen_params_init(&gp);
    gp.airfoil = af;
    if (ns) gp.n_surface = ns;
    if (nl) gp.n_layers = nl;
    aeroserv_mesh *m = NULL;
    assert_int_equal(aeroserv_mesh_create_generated(&gp, &m), AEROSERV_OK);
    aeroserv_airfoil_destroy(af);
    return m;
}

#endif

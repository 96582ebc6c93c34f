/* libFuzzer target for the Selig/Lednicer coordinate-file parser (lib/geometry/selig.c):
 * parse the bytes; when they parse, build the section and evaluate it. */
#include <stddef.h>
#include <stdint.h>

#include "aeroserv/geometry.h"
#include "geometry/geometry_internal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__selig sg;
    if (aeroserv__selig_parse(&e, (const char *)data, size, "fuzz.dat", &sg) != AEROSERV_OK)
        return 0;
    aeroserv_airfoil *af = NULL;
    if (aeroserv_airfoil_create_from_points(sg.x, sg.y, sg.n, NULL, &af) == AEROSERV_OK) {
        aeroserv_airfoil_info info;
        aeroserv_airfoil_get_info(af, &info);
        static const double ts[] = {0.0, 0.01, 0.25, 0.5, 0.999, 1.0};
        for (size_t i = 0; i < sizeof ts / sizeof ts[0]; i++) {
            double x, y, yu, yl;
            aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_UPPER, ts[i], &x, &y);
            aeroserv_airfoil_get_surface_point(af, AEROSERV_SURFACE_LOWER, ts[i], &x, &y);
            aeroserv_airfoil_get_y(af, ts[i], &yu, &yl);
        }
        aeroserv_airfoil_destroy(af);
    }
    aeroserv__selig_free(&sg);
    return 0;
}

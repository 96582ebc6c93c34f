/* libFuzzer target: the Gmsh mesh parser on arbitrary bytes. */
#include <stddef.h>
#include <stdint.h>

#include "mesh/mesh_internal.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__rawmesh r;
    aeroserv_status st = aeroserv__gmsh_parse(&e, (const char *)data, size, "fuzz.gmsh", &r);
    if (st == AEROSERV_OK) {
        /* a successful parse must be self-consistent */
        for (size_t c = 0; c < r.nc; c++)
            for (int i = 0; i < 4; i++) {
                int v = r.cell_nodes[4 * c + (size_t)i];
                if (v < -1 || (v >= 0 && (size_t)v >= r.nn)) __builtin_trap();
            }
        for (size_t f = 0; f < 2 * r.nbf; f++)
            if (r.bf_nodes[f] < 0 || (size_t)r.bf_nodes[f] >= r.nn) __builtin_trap();
        for (size_t f = 0; f < r.nbf; f++)
            if (r.bf_marker[f] < 0 || (size_t)r.bf_marker[f] >= r.nmark) __builtin_trap();
    } else if (e.text[0] == '\0') {
        __builtin_trap(); /* every failure carries a message */
    }
    aeroserv__rawmesh_free(&r);
    return 0;
}

/* Shared by the mesh-parser fuzz targets: a successful parse must be self-consistent and
 * every failure must carry a message; traps otherwise. Frees the raw mesh. */
#ifndef AEROSERV_FUZZ_MESH_CHECK_H
#define AEROSERV_FUZZ_MESH_CHECK_H

#include "mesh/mesh_internal.h"

static inline void fuzz_mesh_check(aeroserv_status st, const aeroserv__err *e, aeroserv__rawmesh *r)
{
    if (st == AEROSERV_OK) {
        for (size_t c = 0; c < r->nc; c++)
            for (int i = 0; i < 4; i++) {
                int v = r->cell_nodes[4 * c + (size_t)i];
                if (v < -1 || (v >= 0 && (size_t)v >= r->nn)) __builtin_trap();
            }
        for (size_t f = 0; f < 2 * r->nbf; f++)
            if (r->bf_nodes[f] < 0 || (size_t)r->bf_nodes[f] >= r->nn) __builtin_trap();
        for (size_t f = 0; f < r->nbf; f++)
            if (r->bf_marker[f] < 0 || (size_t)r->bf_marker[f] >= r->nmark) __builtin_trap();
    } else if (e->text[0] == '\0') {
        __builtin_trap();
    }
    aeroserv__rawmesh_free(r);
}

#endif

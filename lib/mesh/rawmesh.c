/* Raw (parser-level) mesh arrays. */
#include "mesh_internal.h"

#include <stdlib.h>
#include <string.h>

void aeroserv__rawmesh_free(aeroserv__rawmesh *r)
{
    if (!r) return;
    free(r->x);
    free(r->y);
    free(r->cell_type);
    free(r->cell_nodes);
    free(r->cell_line);
    free(r->bf_nodes);
    free(r->bf_marker);
    free(r->marker_names);
    memset(r, 0, sizeof *r);
}

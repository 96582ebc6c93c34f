/* A step's convergence record (aeroserv_step_convergence, include/aeroserv/coupled.h) copied
 * out to a caller's struct within its struct_size: shared by the runs that keep one per step.
 * Never installed. */
#ifndef AEROSERV_STEPCONV_H
#define AEROSERV_STEPCONV_H

#include <stddef.h>
#include <string.h>

#include "aeroserv/coupled.h"

static inline aeroserv_status aeroserv__stepconv_copy(const aeroserv_step_convergence *src,
                                                      aeroserv_step_convergence *dst)
{
    if (!src || !dst || dst->struct_size < offsetof(aeroserv_step_convergence, known) + sizeof dst->known)
        return AEROSERV_ERR_INVALID_ARG;
    const size_t keep = dst->struct_size, n = keep < sizeof *src ? keep : sizeof *src;
    memcpy(dst, src, n);
    dst->struct_size = keep;
    return AEROSERV_OK;
}

#endif

/* The flow solver's part of a coupled checkpoint (lib/coupling/checkpoint.c, format in
 * docs/checkpoint.md): functions on the opaque handle, so that the checkpoint needs no
 * knowledge of the flow's layout. Never installed. */
#ifndef AEROSERV_FLOW_CHECKPOINT_H
#define AEROSERV_FLOW_CHECKPOINT_H

#include <stdint.h>

#include "aeroserv/flow.h"

/* The flow's sections, in file order: FLOS (scalars), FLOW (state), FLM1 (state and cell
 * volumes of the previous step), GRID, EDGE (edge normals and swept areas), WALL and FARF
 * (boundary-node normals and swept areas), FLM2 (the state two steps back and the step
 * before the last: the start of the inner iterations; format version 2). */
enum { AEROSERV__FLOW_SECTIONS = 8, AEROSERV__FLOW_SECTION_FLM2 = 7 };

/* The sizes a flow checkpoint is laid out by. */
typedef struct aeroserv__flow_sizes {
    uint64_t nn, ne, nwall, nfar;
} aeroserv__flow_sizes;

void aeroserv__flow_ckpt_sizes(const aeroserv_flow *f, aeroserv__flow_sizes *s);

/* Four-character tag and byte length of section k (0 <= k < AEROSERV__FLOW_SECTIONS). */
const char *aeroserv__flow_ckpt_tag(int k);
uint64_t aeroserv__flow_ckpt_len(int k, const aeroserv__flow_sizes *s);

/* Write section k (aeroserv__flow_ckpt_len bytes at p); restore it from p (validated by
 * the caller: tag, length and sizes). FLM2 may be restored from NULL (a version-1 file):
 * no history two steps back, so the next step's inner iterations start from the linear
 * extrapolation. */
void aeroserv__flow_ckpt_save(const aeroserv_flow *f, int k, unsigned char *p);
void aeroserv__flow_ckpt_load(aeroserv_flow *f, int k, const unsigned char *p);

/* FNV-1a 64 of the initial grid and edge list: nn, ne (64 bit), x[0..nn), y[0..nn) (IEEE
 * bits, 64 bit), then the 2 ne edge node indices (32 bit), all little-endian. */
uint64_t aeroserv__flow_ckpt_fingerprint(const aeroserv_flow *f);

#endif

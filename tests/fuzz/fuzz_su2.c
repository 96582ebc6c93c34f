/* libFuzzer target: the SU2 mesh parser on arbitrary bytes. */
#include <stddef.h>
#include <stdint.h>

#include "fuzz_mesh_check.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    aeroserv__err e;
    aeroserv__err_init(&e, NULL, NULL);
    aeroserv__rawmesh r;
    aeroserv_status st = aeroserv__su2_parse(&e, (const char *)data, size, "fuzz.su2", &r);
    fuzz_mesh_check(st, &e, &r);
    return 0;
}

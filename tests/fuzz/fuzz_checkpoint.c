/* libFuzzer target: the checkpoint reader (header, sections, checksum) on arbitrary bytes.
 * The reader takes a path, so each input is written to a file in the working directory
 * (tests/scripts/run_fuzz.sh runs the target in its own scratch directory). */
#include <stdint.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

#include "aeroserv/checkpoint.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[64];
    snprintf(path, sizeof path, "fuzz_checkpoint_%ld.bin", (long)getpid());
    FILE *f = fopen(path, "wb");
    if (!f) return 0;
    if (size) fwrite(data, 1, size, f);
    fclose(f);
    aeroserv_checkpoint_info info;
    memset(&info, 0, sizeof info);
    info.struct_size = sizeof info;
    char err[512];
    aeroserv_status st = aeroserv_checkpoint_get_info(path, &info, err, sizeof err);
    if (st != AEROSERV_OK && err[0] == '\0') __builtin_trap(); /* every refusal has a message */
    remove(path);
    return 0;
}

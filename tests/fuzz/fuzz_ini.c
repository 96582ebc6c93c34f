/* libFuzzer target: case-file text through aeroserv_case_create_from_string(), and the
 * same bytes as a command-line override on a default case. */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "aeroserv/case.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char *text = malloc(size + 1);
    if (!text) return 0;
    if (size) memcpy(text, data, size);
    text[size] = '\0';

    char err[AEROSERV_ERROR_TEXT_MAX];
    aeroserv_case_params p;
    aeroserv_case_params_init(&p);
    p.error_text = err;
    p.error_text_size = sizeof err;
    aeroserv_case *c = NULL;
    if (aeroserv_case_create_from_string(&p, text, "fuzz.ini", &c) == AEROSERV_OK) {
        char buf[256];
        (void)aeroserv_case_get_path(c, "mesh", "file", buf, sizeof buf);
        aeroserv_case_destroy(c);
    }
    c = NULL;
    if (aeroserv_case_create_from_string(&p, "", "empty.ini", &c) == AEROSERV_OK) {
        (void)aeroserv_case_set_override(c, text);
        aeroserv_case_destroy(c);
    }
    free(text);
    return 0;
}

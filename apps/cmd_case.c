/* aeroserv case: case-file reference and round trip. */
#include <string.h>

#include "app.h"

int cmd_case(const app_options *o)
{
    for (int i = 0; i < o->argc; i++) {
        if (strcmp(o->argv[i], "--doc") == 0) {
            const char *path = (i + 1 < o->argc && o->argv[i + 1][0] != '-') ? o->argv[i + 1] : "-";
            aeroserv_status st = aeroserv_case_write_doc(path);
            if (st != AEROSERV_OK) {
                app_error("%s: %s", path, aeroserv_strerror(st));
                return 1;
            }
            return 0;
        }
        if (strcmp(o->argv[i], "--write") == 0 && i + 1 < o->argc) {
            app_options oo = *o;
            oo.case_path = NULL;
            for (int j = 0; j < o->argc; j++)
                if (strcmp(o->argv[j], "--case") == 0 && j + 1 < o->argc) oo.case_path = o->argv[j + 1];
            aeroserv_case *c = app_load_case(&oo);
            if (!c) return 1;
            aeroserv_status st = aeroserv_case_write(c, o->argv[i + 1]);
            if (st != AEROSERV_OK) app_error("%s", aeroserv_case_last_error(c));
            aeroserv_case_destroy(c);
            return st == AEROSERV_OK ? 0 : 1;
        }
    }
    app_error("usage: aeroserv case --doc [FILE] | aeroserv case --write FILE [--case IN.ini] [--set ...]");
    return 2;
}

/* aeroserv: the single command-line program of libaeroserv. */
#include <stdio.h>
#include <string.h>

#include "app.h"

static void usage(FILE *f)
{
    fprintf(f,
            "usage: aeroserv <command> [case.ini] [options]\n"
            "       (a mesh file, FILE.su2 or FILE.msh, in place of case.ini: the built-in case\n"
            "       on that mesh, e.g. aeroserv mesh FILE.su2)\n"
            "\n"
            "commands:\n"
            "  mesh       generate or read the mesh of a case; print its quality report;\n"
            "             write mesh.vtu (ParaView) and mesh_near.png, mesh_far.png (gnuplot)\n"
            "  steady     converge a steady flow ([flow], [steady]); write steady_history.csv,\n"
            "             wall_cp.csv, flow.vtu, cp.png, summary.txt; exit 0 converged,\n"
            "             3 not converged, 1 error\n"
            "  forced     prescribed pitch/plunge/flap motion ([motion], [deform]); write\n"
            "             forced_history.csv, snapshots, cl_alpha.png, cm_alpha.png, history.png\n"
            "  openloop   free response of the typical section ([structure], [openloop]); write\n"
            "             openloop_history.csv, history.png, summary.txt (response class)\n"
            "  flutter    flutter boundary in U per Mach number (false position) ([flutter]); write\n"
            "             flutter_results.csv, flutter_runs.csv (resumable), flutter_boundary.png;\n"
            "             under mpirun the runs are spread over the ranks one at a time;\n"
            "             --shard i/n: only Mach numbers k (from 0) with k %% n = i - 1, into\n"
            "             *.shard<i>of<n>.csv; --merge: join the shards' runs, write the results\n"
            "  linflutter Theodorsen flutter speed of [structure] (k and p-k); write linflutter.txt,\n"
            "             linflutter_vg.csv, linflutter_vg.png\n"
            "  closedloop adaptive flutter suppression ([structure], [control]), and the open loop\n"
            "             with the same disturbance; write closedloop_samples.csv,\n"
            "             closedloop_steps.csv, comparison.png, summary.txt;\n"
            "             --seeds N: an ensemble of N learning-excitation seeds ([control] seed\n"
            "             and the next N - 1), one directory each, and ensemble_runs.csv,\n"
            "             ensemble_envelope.csv, ensemble.png, summary.txt (mean, spread,\n"
            "             verdicts); under mpirun the seeds are spread over the ranks\n"
            "  case       --doc [FILE]: write the case-file reference (Markdown);\n"
            "             --write FILE: write the case (defaults + file + --set) as INI\n"
            "  version    print the library version\n"
            "  help       this text\n"
            "\n"
            "options:\n"
            "  --set section.key=value   override a case-file key (repeatable)\n"
            "  --output DIR              output directory (overrides [output] dir)\n"
            "  --quiet                   print nothing but errors\n"
            "  --no-png                  do not call gnuplot\n"
            "  --shard i/n, --merge      flutter: one shard of a job array; merge the shards\n"
            "  --seeds N                 closedloop: an ensemble of N seeds\n"
            "\n"
            "Without a case file the built-in defaults are used (docs/cases.md).\n");
}

int main(int argc, char **argv)
{
    if (aeroserv_version() != AEROSERV_VERSION_NUMBER)
        fprintf(stderr, "aeroserv: warning: built with headers %s, running library %s\n", AEROSERV_VERSION_STRING,
                aeroserv_version_string());
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    app_options o;
    memset(&o, 0, sizeof o);
    o.command = argv[1];
    char *rest[256];
    int nrest = 0;
    for (int i = 2; i < argc; i++) {
        const char *a = argv[i];
        if (strcmp(a, "--set") == 0 || strncmp(a, "--set=", 6) == 0) {
            const char *v = a[5] == '=' ? a + 6 : (i + 1 < argc ? argv[++i] : NULL);
            if (!v) {
                app_error("--set needs section.key=value");
                return 2;
            }
            if (o.n_sets == APP_MAX_SETS) {
                app_error("too many --set options (at most %d)", APP_MAX_SETS);
                return 2;
            }
            o.sets[o.n_sets++] = v;
        } else if (strcmp(a, "--output") == 0 || strcmp(a, "-o") == 0) {
            if (i + 1 >= argc) {
                app_error("%s needs a directory", a);
                return 2;
            }
            o.output = argv[++i];
        } else if (strcmp(a, "--quiet") == 0 || strcmp(a, "-q") == 0) {
            o.quiet = 1;
        } else if (strcmp(a, "--no-png") == 0) {
            o.no_png = 1;
        } else if (strcmp(a, "--shard") == 0 || strncmp(a, "--shard=", 8) == 0) {
            const char *v = a[7] == '=' ? a + 8 : (i + 1 < argc ? argv[++i] : NULL);
            int si = 0, sn = 0, len = 0;
            if (!v || sscanf(v, "%d/%d%n", &si, &sn, &len) != 2 || v[len] != '\0' || si < 1 || si > sn) {
                app_error("--shard needs i/n with 1 <= i <= n (got '%s')", v ? v : "");
                return 2;
            }
            o.shard_i = si;
            o.shard_n = sn;
        } else if (strcmp(a, "--seeds") == 0 || strncmp(a, "--seeds=", 8) == 0) {
            const char *v = a[7] == '=' ? a + 8 : (i + 1 < argc ? argv[++i] : NULL);
            long ns = 0;
            int len = 0;
            if (!v || sscanf(v, "%ld%n", &ns, &len) != 1 || v[len] != '\0' || ns < 1 || ns > 100000) {
                app_error("--seeds needs a count from 1 to 100000 (got '%s')", v ? v : "");
                return 2;
            }
            o.seeds = ns;
        } else if (strcmp(a, "--merge") == 0) {
            o.merge = 1;
        } else if (strcmp(a, "--help") == 0 || strcmp(a, "-h") == 0) {
            usage(stdout);
            return 0;
        } else if (a[0] != '-' && !o.case_path && strcmp(o.command, "case") != 0) {
            o.case_path = a;
        } else if (nrest < 256) {
            rest[nrest++] = argv[i];
        }
    }
    o.argc = nrest;
    o.argv = rest;
    if ((o.shard_n || o.merge) && strcmp(o.command, "flutter") != 0) {
        app_error("--shard and --merge are options of aeroserv flutter");
        return 2;
    }
    if (o.seeds && strcmp(o.command, "closedloop") != 0) {
        app_error("--seeds is an option of aeroserv closedloop");
        return 2;
    }
    if (o.shard_n && o.merge) {
        app_error("--merge joins the shards: run it without --shard");
        return 2;
    }
    if (strcmp(o.command, "mesh") == 0) return cmd_mesh(&o);
    if (strcmp(o.command, "case") == 0) return cmd_case(&o);
    if (strcmp(o.command, "closedloop") == 0) return cmd_closedloop(&o);
    if (strcmp(o.command, "steady") == 0) return cmd_steady(&o);
    if (strcmp(o.command, "forced") == 0) return cmd_forced(&o);
    if (strcmp(o.command, "openloop") == 0) return cmd_openloop(&o);
    if (strcmp(o.command, "flutter") == 0) return cmd_flutter(&o);
    if (strcmp(o.command, "linflutter") == 0) return cmd_linflutter(&o);
    if (strcmp(o.command, "version") == 0 || strcmp(o.command, "--version") == 0) {
        printf("aeroserv %s\n", aeroserv_version_string());
        return 0;
    }
    if (strcmp(o.command, "help") == 0 || strcmp(o.command, "--help") == 0 || strcmp(o.command, "-h") == 0) {
        usage(stdout);
        return 0;
    }
    app_error("unknown command '%s' (try 'aeroserv help')", o.command);
    return 2;
}

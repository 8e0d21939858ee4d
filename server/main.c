/* main.c: the strikelab program: dispatch to one subcommand. */
#include <stdio.h>
#include <string.h>

#include "commands.h"
#include "strikelab/model.h"

static const struct {
    const char *name;
    int (*run)(int argc, char **argv);
    const char *help;
} commands[] = {
    {"eval", sl_cmd_eval, "eval [FILE]        indicators of one state (evaluate body, stdin if no FILE)"},
    {"sweep", sl_cmd_sweep, "sweep [FILE]       indicators along the sole (sweep body)"},
    {"bench", sl_cmd_bench, "bench [--json]     speed of the indicator core"},
};

static void usage(FILE *f) {
    fprintf(f, "strikelab %s: impact indicators of running foot strikes\n\nusage:\n",
            sl_core_version());
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        fprintf(f, "  strikelab %s\n", commands[i].help);
}

int main(int argc, char **argv) {
    if (argc < 2) {
        usage(stderr);
        return 2;
    }
    if (!strcmp(argv[1], "-h") || !strcmp(argv[1], "--help") || !strcmp(argv[1], "help")) {
        usage(stdout);
        return 0;
    }
    if (!strcmp(argv[1], "--version")) {
        printf("strikelab %s\n", sl_core_version());
        return 0;
    }
    for (size_t i = 0; i < sizeof commands / sizeof commands[0]; i++)
        if (!strcmp(argv[1], commands[i].name))
            return commands[i].run(argc - 2, argv + 2);
    fprintf(stderr, "strikelab: unknown command \"%s\"\n\n", argv[1]);
    usage(stderr);
    return 2;
}

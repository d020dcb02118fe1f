/* usage.h: the --help of the analysis programs. */
#ifndef ANALYSIS_USAGE_H
#define ANALYSIS_USAGE_H

#include <stdio.h>
#include <string.h>

/* When argv holds -h or --help: prints text (the usage and what the program
 * does) to stdout and returns 1; else 0. */
static inline int analysis_help(int argc, char *const *argv, const char *text)
{
    for (int i = 1; i < argc; i++)
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            fputs(text, stdout);
            return 1;
        }
    return 0;
}

#endif

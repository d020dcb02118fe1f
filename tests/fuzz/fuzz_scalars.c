/* libFuzzer harness: elsa render's --scalar file reader, one value per line
 * and a named column of a CSV (--column). */
#include "fuzz_common.h"

#include "cmd_render.c"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[4200];
    if (fuzz_file(data, size, ".txt", path, sizeof path))
        return 0;
    FILE *keep = stderr;
    stderr = fopen("/dev/null", "w");
    double *v = NULL;
    int code = 0;
    if (read_scalars(path, NULL, &v, &code) >= 0)
        free(v);
    v = NULL;
    if (read_scalars(path, "outside", &v, &code) >= 0)
        free(v);
    fclose(stderr);
    stderr = keep;
    unlink(path);
    return 0;
}

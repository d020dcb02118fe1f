/* libFuzzer harness: elsa import's --list reader (paths one per line; the
 * listed files are looked up, so inputs mostly stop at their first path). */
#include "fuzz_common.h"

#include "cmd_import.c"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[4200];
    if (fuzz_file(data, size, ".txt", path, sizeof path))
        return 0;
    FILE *keep = stderr;
    stderr = fopen("/dev/null", "w");
    input_list in = {NULL, 0, 0};
    add_list(&in, path);
    free_inputs(&in);
    fclose(stderr);
    stderr = keep;
    unlink(path);
    return 0;
}

/* libFuzzer harness: elsa walk's --coeffs parser ("I:C,I:C,...") and its
 * --sigmas range ("FROM:TO:COUNT"); the first byte picks. */
#include "fuzz_common.h"

#include "cmd_stats_model.c"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    char *text = malloc(size);
    if (!text)
        return 0;
    memcpy(text, data + 1, size - 1);
    text[size - 1] = '\0';
    FILE *keep = stderr;
    stderr = fopen("/dev/null", "w");
    if (data[0] & 1) {
        int n = 0;
        int32_t *modes = NULL;
        double *coef = NULL;
        parse_coeffs(text, &n, &modes, &coef);
        free(modes);
        free(coef);
    } else {
        double *v = NULL;
        if (cli_parse_range("walk", text, &v) >= 0)
            free(v);
    }
    fclose(stderr);
    stderr = keep;
    free(text);
    return 0;
}

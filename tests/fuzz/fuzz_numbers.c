/* libFuzzer harness: the number files and number arguments of the command
 * line.  The first byte picks: lengths/angles files (cli_read_vector), the
 * interp weights CSV (for K = 1..8 inputs), a --sigmas range
 * (cli_parse_range), a --weights list (cli_parse_doubles). */
#include "fuzz_common.h"

#include "cli.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    int kind = data[0] & 3, K = 1 + ((data[0] >> 2) & 7);
    elsa_context *ctx = elsa_context_alloc();
    if (kind <= 1) {
        char path[4200];
        if (fuzz_file(data + 1, size - 1, kind ? ".csv" : ".txt", path, sizeof path) == 0) {
            if (kind == 0) {
                double *v = NULL;
                int64_t n = 0;
                if (cli_read_vector(ctx, path, &v, &n) == ELSA_OK)
                    free(v);
            } else {
                elsa_interp_path *p = NULL;
                if (elsa_interp_path_csv(ctx, path, K, &p) == ELSA_OK)
                    elsa_interp_path_free(&p);
            }
            unlink(path);
        }
    } else {
        char *text = malloc(size);
        if (text) {
            memcpy(text, data + 1, size - 1);
            text[size - 1] = '\0';
            double *v = NULL;
            FILE *keep = stderr; /* the parsers print their usage errors */
            stderr = fopen("/dev/null", "w");
            int n = kind == 2 ? cli_parse_range("fuzz", text, &v)
                              : cli_parse_doubles("fuzz", text, &v);
            fclose(stderr);
            stderr = keep;
            if (n >= 0)
                free(v);
            free(text);
        }
    }
    elsa_context_free(&ctx);
    return 0;
}

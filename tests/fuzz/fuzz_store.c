/* libFuzzer harness: the store opener and the row readers on any bytes
 * (seeded with small valid stores): open, then read every row of every
 * matrix, every name, source and label, and every result. */
#include "fuzz_common.h"

#include <hdf5.h>

#include "elsa.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static int quiet = 0;
    if (!quiet) {
        H5dont_atexit();
        quiet = 1;
    }
    char path[4200];
    if (fuzz_file(data, size, ".h5", path, sizeof path))
        return 0;
    elsa_context *ctx = elsa_context_alloc();
    elsa_store *s = NULL;
    if (elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s) == ELSA_OK) {
        int64_t N = elsa_store_N(s);
        size_t w = (size_t)elsa_store_row_width(s, ELSA_STORE_POSITIONS) +
                   (size_t)elsa_store_E(s);
        double *buf = malloc(sizeof(double) * w);
        char text[ELSA_STORE_SOURCE_MAX];
        for (int64_t r = 0; buf && r < N && r < 64; r++) {
            elsa_store_row(ctx, s, ELSA_STORE_LENGTHS, r, buf);
            elsa_store_row(ctx, s, ELSA_STORE_BENDING, r, buf);
            elsa_store_row(ctx, s, ELSA_STORE_POSITIONS, r, buf);
            elsa_store_row_name(ctx, s, r, text, sizeof text);
            elsa_store_row_source(ctx, s, r, text, sizeof text);
        }
        if (buf && N > 0)
            elsa_store_column(ctx, s, ELSA_STORE_LENGTHS, 0, buf) == ELSA_OK ? (void)0 : (void)0;
        int64_t nk = 0;
        elsa_store_child_count(ctx, s, "/shapes/labels", &nk);
        for (int64_t k = 0; k < nk && k < 16; k++) {
            char key[ELSA_STORE_STRING_MAX];
            elsa_store_label_values *v = NULL;
            if (elsa_store_child_name(ctx, s, "/shapes/labels", k, key, sizeof key) == ELSA_OK &&
                elsa_store_label_values_alloc(ctx, s, key, &v) == ELSA_OK)
                elsa_store_label_values_free(&v);
        }
        int64_t nr = 0;
        elsa_store_child_count(ctx, s, "/results", &nr);
        for (int64_t i = 0; i < nr && i < 16; i++) {
            char name[ELSA_STORE_STRING_MAX], group[ELSA_STORE_STRING_MAX + 16];
            int64_t nd = 0;
            if (elsa_store_child_name(ctx, s, "/results", i, name, sizeof name))
                continue;
            snprintf(group, sizeof group, "/results/%s", name);
            elsa_store_child_count(ctx, s, group, &nd);
            for (int64_t d = 0; d < nd && d < 16; d++) {
                char ds[ELSA_STORE_STRING_MAX], value[256];
                int rank = 0;
                int64_t dims[ELSA_STORE_MAX_RANK];
                if (elsa_store_child_name(ctx, s, group, d, ds, sizeof ds) ||
                    elsa_store_result_dims(ctx, s, name, ds, &rank, dims))
                    continue;
                int64_t width = 1;
                for (int j = 1; j < rank; j++)
                    width *= dims[j];
                if (width > 0 && width < 1000000 && dims[0] > 0) {
                    double *row = malloc(sizeof(double) * (size_t)width);
                    if (row)
                        elsa_store_result_read_rows(ctx, s, name, ds, 0, 1, row);
                    free(row);
                }
                int64_t na = 0;
                elsa_store_attr_count(ctx, s, group, &na);
                for (int64_t a = 0; a < na && a < 16; a++) {
                    char key[ELSA_STORE_STRING_MAX];
                    if (elsa_store_attr_name(ctx, s, group, a, key, sizeof key) == ELSA_OK)
                        elsa_store_attr_get(ctx, s, group, key, value, sizeof value);
                }
            }
        }
        free(buf);
        elsa_store_close(&s);
    }
    elsa_context_free(&ctx);
    unlink(path);
    return 0;
}

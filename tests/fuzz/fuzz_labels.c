/* libFuzzer harness: the labels CSV reader (elsa import --labels). */
#include "fuzz_common.h"

#include "elsa.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    char path[4200];
    if (fuzz_file(data, size, ".csv", path, sizeof path))
        return 0;
    elsa_context *ctx = elsa_context_alloc();
    elsa_store_label_table *t = NULL;
    if (elsa_store_label_table_read(ctx, path, &t) == ELSA_OK)
        elsa_store_label_table_free(&t);
    elsa_context_free(&ctx);
    unlink(path);
    return 0;
}

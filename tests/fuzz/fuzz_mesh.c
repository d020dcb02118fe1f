/* libFuzzer harness: elsa's mesh readers (its own OBJ/OFF/PLY/STL scan and
 * the OpenMesh cross-check) on any bytes.  The first byte picks the format
 * (and --triangulate); the rest is the file. */
#include "fuzz_common.h"

#include "elsa.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size < 1)
        return 0;
    static const char *ext[4] = {".obj", ".off", ".ply", ".stl"};
    char path[4200];
    if (fuzz_file(data + 1, size - 1, ext[data[0] & 3], path, sizeof path))
        return 0;
    elsa_context *ctx = elsa_context_alloc();
    elsa_mesh_file_read_options ro = elsa_mesh_file_read_options_default();
    ro.triangulate = (data[0] >> 2) & 1;
    elsa_mesh *m = NULL;
    elsa_mesh_file_read_info info;
    if (elsa_mesh_read(ctx, path, &ro, &m, &info) == ELSA_OK) {
        elsa_topology *t = NULL; /* what import does next */
        if (elsa_topology_alloc(ctx, m->V, m->F, m->faces, &t) == ELSA_OK)
            elsa_topology_free(&t);
    }
    elsa_mesh_free(&m);
    elsa_context_free(&ctx);
    unlink(path);
    return 0;
}

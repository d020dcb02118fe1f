/* Shared helpers for the elsa tests: known meshes, the shared data folder,
 * temporary folders.  Include after <setjmp.h> etc. via this header. */
#ifndef ELSA_TESTUTIL_H
#define ELSA_TESTUTIL_H

#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>
#include <cmocka.h>

#include "elsa.h"

/* |a - b| <= eps, reporting both values on failure (cmocka 1.1.5 has no
 * assert_double_equal). */
void tu_assert_close(double a, double b, double eps, const char *ea, const char *eb,
                     const char *file, int line);
#ifndef assert_double_equal
#define assert_double_equal(a, b, eps) \
    tu_assert_close((a), (b), (eps), #a, #b, __FILE__, __LINE__)
#endif

/* The shared real-mesh folder ($ELSA_DATA) joined with sub, in a static
 * buffer per call site's copy; NULL when the folder or sub is absent. */
const char *tu_data_path(const char *sub, char *buf, size_t size);

/* Skips the current cmocka test with a message when the shared data path
 * sub does not exist; otherwise fills buf with its path. */
#define TU_REQUIRE_DATA(sub, buf)                                                  \
    do {                                                                           \
        if (!tu_data_path((sub), (buf), sizeof(buf))) {                             \
            print_message("skipped: shared data '%s' is absent (set ELSA_DATA)\n", \
                          (sub));                                                  \
            skip();                                                                \
        }                                                                          \
    } while (0)

/* A fresh empty temporary folder (mkdtemp under $TMPDIR or /tmp); path in
 * buf.  Removed with tu_rmdir_all. */
void tu_tmpdir(char *buf, size_t size);
void tu_rmdir_all(const char *path);

/* Runs the program args[0] with args (NULL-terminated) as a user would, its
 * stdout and stderr written to files in dir and read back into out and err
 * (NUL-terminated, truncated to their sizes); prints the command line and
 * the exit code.  Returns the exit code (asserts the program exited). */
int tu_run(const char *dir, const char *const *args, char *out, size_t out_size, char *err,
           size_t err_size);

/* Writes text to path (asserts on failure). */
void tu_write_file(const char *path, const char *text);

/* Damages the file at path: flips the lowest bit of the first 8 bytes equal
 * to value (a double the file stores; asserts it is there). */
void tu_flip_double_bit(const char *path, double value);

/* Known meshes, consistently oriented outward, as elsa_mesh (assert on OOM). */
elsa_mesh *tu_tetrahedron(void);
elsa_mesh *tu_octahedron(void);
elsa_mesh *tu_icosahedron(void);                 /* unit circumradius */
elsa_mesh *tu_icosphere(int subdivisions);       /* on the unit sphere */
elsa_mesh *tu_ellipsoid(int subdivisions, double a, double b, double c); /* tu_icosphere
                                                      with semi-axes a, b, c along x, y, z */
elsa_mesh *tu_torus(int nu, int nv, double R, double r); /* genus 1 */
elsa_mesh *tu_grid(int nx, int ny);              /* open disk in z = bump */
elsa_mesh *tu_grid_holes(int nx, int ny, int holes); /* tu_grid minus 2 x 2-cell holes
                                                      along the middle row (nx >= 4 holes + 2) */
elsa_mesh *tu_two_tetrahedra(void);              /* two components */

/* Moves every vertex by up to amp in each coordinate (deterministic:
 * elsa_splitmix64_uniform from seed). */
void tu_jitter(elsa_mesh *m, double amp, uint64_t seed);

#endif

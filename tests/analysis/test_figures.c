/* test_figures: runs the quickest analysis programs (analysis/, the paper's
 * experiments) into a temporary folder and checks that their figures are
 * non-trivial PNGs: the file exists, has the expected dimensions, and is not
 * blank (enough pixels differ from the white background), and that each
 * program wrote its summary and CSV.
 *
 * usage: test_figures FIG01 FIG03 FIG09   (paths of the built programs)
 * Exit 0 pass, 1 fail, 77 skip (elsa built without rendering). */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "elsa.h"

static int failures = 0;

#define CHECK(cond, ...)                                                                        \
    do {                                                                                        \
        if (!(cond)) {                                                                          \
            printf("FAIL: " __VA_ARGS__);                                                       \
            printf("\n");                                                                       \
            failures++;                                                                         \
        }                                                                                       \
    } while (0)

/* Pixels that are not (near) white. */
static long ink(const elsa_render_image *img)
{
    long n = 0;
    for (long i = 0; i < (long)img->width * img->height; i++) {
        const uint8_t *p = img->rgb + 3 * i;
        if (p[0] < 240 || p[1] < 240 || p[2] < 240)
            n++;
    }
    return n;
}

/* Checks dir/name: a PNG of w x h (0: any) with at least min_fraction of its
 * pixels inked. */
static void check_png(elsa_context *ctx, const char *dir, const char *name, int32_t w,
                      int32_t h, double min_fraction)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    elsa_render_image *img = NULL;
    if (elsa_render_png_read(ctx, path, &img)) {
        CHECK(0, "%s: %s", name, elsa_context_message(ctx));
        elsa_context_clear(ctx);
        return;
    }
    long n = ink(img), total = (long)img->width * img->height;
    printf("%s: %d x %d, %ld of %ld pixels inked (%.1f%%)\n", name, img->width, img->height, n,
           total, 100.0 * n / total);
    CHECK(!w || img->width == w, "%s: width %d, expected %d", name, img->width, w);
    CHECK(!h || img->height == h, "%s: height %d, expected %d", name, img->height, h);
    CHECK(n >= min_fraction * total, "%s: only %ld inked pixels: blank?", name, n);
    /* not one flat colour either: some pixels are dark (shading, text) */
    long dark = 0;
    for (long i = 0; i < total; i++)
        dark += img->rgb[3 * i] < 100 && img->rgb[3 * i + 1] < 100 && img->rgb[3 * i + 2] < 100;
    CHECK(dark > 50, "%s: no dark pixels (no shading or captions?)", name);
    elsa_render_image_free(&img);
}

static void check_file(const char *dir, const char *name, long min_bytes)
{
    char path[4200];
    struct stat st;
    snprintf(path, sizeof path, "%s/%s", dir, name);
    CHECK(stat(path, &st) == 0 && st.st_size >= min_bytes, "%s missing or shorter than %ld bytes",
          name, min_bytes);
}

static int run(const char *prog, const char *dir)
{
    char cmd[8600];
    snprintf(cmd, sizeof cmd, "'%s' '%s' > '%s/run.log' 2>&1", prog, dir, dir);
    int rc = system(cmd);
    if (rc != 0) {
        snprintf(cmd, sizeof cmd, "cat '%s/run.log'", dir);
        if (system(cmd)) {
        }
    }
    CHECK(rc == 0, "%s exited with status %d", prog, rc);
    return rc;
}

int main(int argc, char **argv)
{
    if (argc != 4) {
        fprintf(stderr, "usage: test_figures FIG01 FIG03 FIG09\n");
        return 1;
    }
    if (!elsa_render_available()) {
        printf("SKIP: elsa was built without rendering\n");
        return 77;
    }
    char dir[] = "/tmp/elsa-test-figures-XXXXXX";
    if (!mkdtemp(dir)) {
        perror("mkdtemp");
        return 1;
    }
    elsa_context *ctx = elsa_context_alloc();
    if (!run(argv[1], dir)) {
        check_png(ctx, dir, "fig01_icosahedra.png", 720, 784, 0.25);
        check_file(dir, "fig01_summary.md", 500);
        check_file(dir, "fig01_icosahedra.csv", 200);
    }
    if (!run(argv[2], dir)) {
        check_png(ctx, dir, "fig03_poses.png", 1310, 332, 0.03);
        check_png(ctx, dir, "fig03_elbow.png", 720, 392, 0.15);
        check_png(ctx, dir, "fig03_inbetweens.png", 1573, 372, 0.03);
        check_file(dir, "fig03_summary.md", 500);
        check_file(dir, "fig03_path.csv", 500);
        if (elsa_plot_available())
            check_png(ctx, dir, "fig03_volume.png", 700, 450, 0.01);
    }
    if (!run(argv[3], dir)) {
        check_file(dir, "fig09_scores.csv", 1000);
        check_file(dir, "fig09_summary.md", 300);
        if (elsa_plot_available()) {
            check_png(ctx, dir, "fig09_pc1_pc2.png", 640, 520, 0.01);
            check_png(ctx, dir, "fig09_explained.png", 640, 420, 0.01);
        }
    }
    elsa_context_free(&ctx);
    if (!failures) {
        char cmd[200];
        snprintf(cmd, sizeof cmd, "rm -rf '%s'", dir);
        if (system(cmd)) {
        }
    } else
        printf("outputs kept in %s\n", dir);
    printf("%s: %d failure(s)\n", failures ? "FAIL" : "PASS", failures);
    return failures ? 1 : 0;
}

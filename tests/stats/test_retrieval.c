/* lib/stats retrieval: hand-computed small cases (ordered, interleaved,
 * ties shared out, a label with one member, every label distinct,
 * unlabelled rows), its errors, and a store of synthetic faces read by
 * label (elsa_stats_selection_groups). */
#include "testutil.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "synth.h"

static char dir[512];

/* D from points on a line: |x_i - x_j|. */
static void line_matrix(int n, const double *x, double *D)
{
    for (int i = 0; i < n; i++)
        for (int j = 0; j < n; j++)
            D[i * n + j] = fabs(x[i] - x[j]);
}

/* Labels A A B B at 0, 1, 5, 7: every query finds its own label first. */
static void test_separated(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    double x[4] = {0, 1, 5, 7}, D[16];
    int32_t lab[4] = {0, 0, 1, 1};
    line_matrix(4, x, D);
    elsa_stats_retrieval_scores r;
    assert_int_equal(elsa_stats_retrieval(ctx, 4, D, lab, &r), ELSA_OK);
    assert_int_equal(r.rows, 4);
    assert_int_equal(r.groups, 2);
    assert_int_equal(r.queries, 4);
    assert_int_equal(r.singletons, 0);
    assert_double_equal(r.nn_rate, 1, 0);
    assert_double_equal(r.map, 1, 0);
    assert_double_equal(r.chance, 1.0 / 3, 1e-15);
    assert_int_equal(r.within_pairs, 2);
    assert_int_equal(r.between_pairs, 4);
    assert_double_equal(r.within, 1.5, 1e-15);   /* (1 + 2) / 2 */
    assert_double_equal(r.between, 5.5, 1e-15);  /* (5 + 7 + 4 + 6) / 4 */
    assert_double_equal(r.ratio, 5.5 / 1.5, 1e-15);
    elsa_context_free(&ctx);
}

/* Labels A B A B at 0, 1, 2, 3: no nearest row is of the same label;
 * queries 1 and 2 meet a tie of two irrelevant rows first. */
static void test_interleaved(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    double x[4] = {0, 1, 2, 3}, D[16];
    int32_t lab[4] = {0, 1, 0, 1};
    line_matrix(4, x, D);
    elsa_stats_retrieval_scores r;
    assert_int_equal(elsa_stats_retrieval(ctx, 4, D, lab, &r), ELSA_OK);
    assert_double_equal(r.nn_rate, 0, 0);
    /* AP: row 0 B A B -> 1/2; row 1 {A A} B -> 1/3; row 2 {B B} A -> 1/3; row 3 -> 1/2 */
    assert_double_equal(r.map, (0.5 + 1.0 / 3 + 1.0 / 3 + 0.5) / 4, 1e-15);
    assert_double_equal(r.within, 2, 1e-15);
    assert_double_equal(r.between, 1.5, 1e-15);
    assert_double_equal(r.ratio, 0.75, 1e-15);
    elsa_context_free(&ctx);
}

/* Labels A A A B; row 0 is 1 from every other row (a tie of two relevant
 * rows and one not), row 3 (B) is alone in its label. */
static void test_ties_and_singleton(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    const double D[16] = {0, 1, 1, 1,
                          1, 0, 2, 3,
                          1, 2, 0, 3,
                          1, 3, 3, 0};
    int32_t lab[4] = {7, 7, 7, -3 + 12}; /* any integers: 7 7 7 9 */
    elsa_stats_retrieval_scores r;
    assert_int_equal(elsa_stats_retrieval(ctx, 4, D, lab, &r), ELSA_OK);
    assert_int_equal(r.queries, 3);
    assert_int_equal(r.singletons, 1);
    assert_int_equal(r.groups, 2);
    /* row 0: the B row first, second or last, equally likely:
     * AP (1/2 + 2/3) / 2, (1 + 2/3) / 2, (1 + 1) / 2; nearest relevant 2/3 */
    const double ap0 = ((0.5 + 2.0 / 3) / 2 + (1 + 2.0 / 3) / 2 + 1) / 3;
    assert_double_equal(r.nn_same, 2.0 / 3 + 2, 1e-15);
    assert_double_equal(r.nn_rate, (2.0 / 3 + 2) / 3, 1e-15);
    assert_double_equal(r.map, (ap0 + 1 + 1) / 3, 1e-15);
    assert_double_equal(r.chance, 2.0 / 3, 1e-15);
    assert_double_equal(r.within, 4.0 / 3, 1e-15);
    assert_double_equal(r.between, 7.0 / 3, 1e-15);
    assert_double_equal(r.ratio, 1.75, 1e-15);
    elsa_context_free(&ctx);
}

/* Everything tied: the expected values equal the chance level exactly for
 * the nearest row, and the mean AP of random orders. */
static void test_all_tied(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    double D[25];
    for (int i = 0; i < 25; i++)
        D[i] = i % 6 ? 2.385 : 0;
    int32_t lab[5] = {0, 0, 1, 1, 1};
    elsa_stats_retrieval_scores r;
    assert_int_equal(elsa_stats_retrieval(ctx, 5, D, lab, &r), ELSA_OK);
    assert_double_equal(r.nn_rate, r.chance, 1e-15);
    /* an A row: 1 relevant among 4 tied: E[1 / position] = (1 + 1/2 + 1/3 + 1/4) / 4;
     * a B row: 2 relevant among 4: by enumeration of the 6 placements */
    const double apA = (1 + 0.5 + 1.0 / 3 + 0.25) / 4;
    const int pos[6][2] = {{1, 2}, {1, 3}, {1, 4}, {2, 3}, {2, 4}, {3, 4}};
    double apB = 0;
    for (int k = 0; k < 6; k++)
        apB += (1.0 / pos[k][0] + 2.0 / pos[k][1]) / 2 / 6;
    assert_double_equal(r.map, (2 * apA + 3 * apB) / 5, 1e-15);
    assert_double_equal(r.ratio, 1, 1e-15);
    elsa_context_free(&ctx);
}

/* Every label distinct: no query, NaN measures, no same-label pair; an
 * unlabelled row takes no part. */
static void test_distinct_and_unlabelled(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    double x[3] = {0, 1, 3}, D[9];
    line_matrix(3, x, D);
    int32_t lab[3] = {0, 1, 2};
    elsa_stats_retrieval_scores r;
    assert_int_equal(elsa_stats_retrieval(ctx, 3, D, lab, &r), ELSA_OK);
    assert_int_equal(r.queries, 0);
    assert_int_equal(r.singletons, 3);
    assert_true(isnan(r.nn_rate) && isnan(r.map) && isnan(r.chance));
    assert_int_equal(r.within_pairs, 0);
    assert_true(isnan(r.within) && isnan(r.ratio));
    assert_double_equal(r.between, 2, 1e-15);
    /* row 1 unlabelled: row 0's only other row is row 2, of its label */
    int32_t lab2[3] = {4, -1, 4};
    D[1] = D[3] = NAN; /* never read: row 1 takes no part */
    assert_int_equal(elsa_stats_retrieval(ctx, 3, D, lab2, &r), ELSA_OK);
    assert_int_equal(r.rows, 2);
    assert_double_equal(r.nn_rate, 1, 0);
    assert_double_equal(r.map, 1, 0);
    assert_int_equal(r.between_pairs, 0);
    assert_true(isnan(r.ratio));
    /* identical rows within a label: ratio +inf */
    double Z[9] = {0, 0, 1, 0, 0, 1, 1, 1, 0};
    int32_t lab3[3] = {0, 0, 1};
    assert_int_equal(elsa_stats_retrieval(ctx, 3, Z, lab3, &r), ELSA_OK);
    assert_true(isinf(r.ratio) && r.ratio > 0);
    elsa_context_free(&ctx);
}

static void test_errors(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    double x[3] = {0, 1, 3}, D[9];
    line_matrix(3, x, D);
    int32_t lab[3] = {0, 0, 1};
    elsa_stats_retrieval_scores r;
    assert_int_equal(elsa_stats_retrieval(ctx, 1, D, lab, &r), ELSA_EUSAGE);
    assert_int_equal(elsa_stats_retrieval(ctx, 3, NULL, lab, &r), ELSA_EUSAGE);
    D[5] = -0.5;
    assert_int_equal(elsa_stats_retrieval(ctx, 3, D, lab, &r), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "entry (1, 2) is -0.5"));
    D[5] = INFINITY;
    assert_int_equal(elsa_stats_retrieval(ctx, 3, D, lab, &r), ELSA_EINPUT);
    D[5] = 2;
    D[6] = NAN;
    assert_int_equal(elsa_stats_retrieval(ctx, 3, D, lab, &r), ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "entry (2, 0)"));
    elsa_context_free(&ctx);
}

/* A store of synthetic faces (6 subjects x neutral/happy/angry): the
 * labels read as groups, and the scores of its edge-length distances. */
static void test_faces_store(void **state)
{
    (void)state;
    elsa_context *ctx = elsa_context_alloc();
    elsa_synth_faces_options fo = elsa_synth_faces_options_default();
    fo.subjects = 6;
    fo.vertices = 400;
    fo.seed = 5;
    elsa_synth_set *set = NULL;
    assert_int_equal(elsa_synth_faces(ctx, &fo, &set), ELSA_OK);
    elsa_topology *t = NULL;
    assert_int_equal(elsa_topology_alloc(ctx, set->V, set->F, set->faces, &t), ELSA_OK);
    char path[600];
    snprintf(path, sizeof path, "%s/faces.h5", dir);
    elsa_store *s = NULL;
    assert_int_equal(elsa_store_create(ctx, path, t, NULL, &s), ELSA_OK);
    double *X = malloc(sizeof(double) * 3 * (size_t)set->V);
    for (int32_t i = 0; i < set->n; i++) {
        assert_int_equal(elsa_synth_set_positions(ctx, set, i, X), ELSA_OK);
        assert_int_equal(elsa_store_append(ctx, s, set->names[i], X, NULL), ELSA_OK);
        for (int32_t k = 0; k < set->n_keys; k++)
            assert_int_equal(elsa_store_label_set(ctx, s, set->keys[k], i,
                                                  set->values[i * set->n_keys + k]), ELSA_OK);
    }
    /* one row without a subject */
    assert_int_equal(elsa_store_label_set(ctx, s, "subject", 4, ""), ELSA_OK);
    assert_int_equal(elsa_store_commit(ctx, &s), ELSA_OK);
    assert_int_equal(elsa_store_open(ctx, path, ELSA_STORE_READ, NULL, &s), ELSA_OK);
    elsa_stats_selection *sel = NULL;
    assert_int_equal(elsa_stats_selection_all(ctx, s, &sel), ELSA_OK);
    const int64_t n = sel->n;
    assert_int_equal(n, 18);
    int32_t subj[18], expr[18], nv = 0;
    assert_int_equal(elsa_stats_selection_groups(ctx, s, sel, "subject", subj, &nv), ELSA_OK);
    assert_int_equal(nv, 7); /* s0000 .. s0005 and "" */
    assert_int_equal(subj[4], -1);
    assert_int_equal(subj[3], subj[5]);
    assert_true(subj[0] != subj[3] && subj[0] >= 0);
    assert_int_equal(elsa_stats_selection_groups(ctx, s, sel, "expression", expr, NULL),
                     ELSA_OK);
    assert_int_equal(expr[0], expr[3]);
    assert_true(expr[0] != expr[1]);
    assert_int_equal(elsa_stats_selection_groups(ctx, s, sel, "person", expr, NULL),
                     ELSA_EINPUT);
    assert_non_null(strstr(elsa_context_message(ctx), "no label 'person' (labels: "));
    elsa_stats_data_options dopt = elsa_stats_data_options_default();
    dopt.scale_normalise = 1;
    elsa_stats_data *d = NULL;
    double *D = malloc(sizeof(double) * (size_t)(n * n));
    assert_int_equal(elsa_stats_data_load(ctx, s, sel, &dopt, &d), ELSA_OK);
    assert_int_equal(elsa_stats_distance_matrix(ctx, d, NULL, D, NULL), ELSA_OK);
    elsa_stats_retrieval_scores rs, re;
    assert_int_equal(elsa_stats_retrieval(ctx, n, D, subj, &rs), ELSA_OK);
    assert_int_equal(elsa_stats_retrieval(ctx, n, D, expr, &re), ELSA_OK);
    print_message("faces: by subject nn %.3f map %.3f ratio %.3f (chance %.3f); by expression "
                  "nn %.3f map %.3f ratio %.3f (chance %.3f)\n", rs.nn_rate, rs.map, rs.ratio,
                  rs.chance, re.nn_rate, re.map, re.ratio, re.chance);
    assert_int_equal(rs.rows, 17);
    assert_int_equal(rs.queries, 17); /* s0001 keeps two labelled rows: still a pair */
    assert_int_equal(rs.singletons, 0);
    assert_double_equal(rs.chance, (15 * 2.0 / 16 + 2 * 1.0 / 16) / 17, 1e-15);
    assert_int_equal(re.queries, 18);
    assert_double_equal(re.chance, 5.0 / 17, 1e-15);
    assert_true(rs.map >= 0 && rs.map <= 1 && re.map >= 0 && re.map <= 1);
    assert_true(rs.nn_rate >= 0 && rs.nn_rate <= 1);
    free(D);
    free(X);
    elsa_stats_data_free(&d);
    elsa_stats_selection_free(&sel);
    elsa_store_close(&s);
    elsa_topology_free(&t);
    elsa_synth_set_free(&set);
    elsa_context_free(&ctx);
}

static int setup(void **state)
{
    (void)state;
    tu_tmpdir(dir, sizeof dir);
    return 0;
}

static int teardown(void **state)
{
    (void)state;
    tu_rmdir_all(dir);
    return 0;
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_separated),
        cmocka_unit_test(test_interleaved),
        cmocka_unit_test(test_ties_and_singleton),
        cmocka_unit_test(test_all_tied),
        cmocka_unit_test(test_distinct_and_unlabelled),
        cmocka_unit_test(test_errors),
        cmocka_unit_test(test_faces_store),
    };
    return cmocka_run_group_tests(tests, setup, teardown);
}

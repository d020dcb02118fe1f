/* Tests of core/file.h: whether two paths name one file. */
#include "testutil.h"

#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void test_same_file(void **state)
{
    (void)state;
    char dir[512], a[600], b[600], link[600], dot[700], none[600], none2[700], sub[600];
    tu_tmpdir(dir, sizeof dir);
    snprintf(a, sizeof a, "%s/a.csv", dir);
    snprintf(b, sizeof b, "%s/b.csv", dir);
    snprintf(link, sizeof link, "%s/l.csv", dir);
    snprintf(dot, sizeof dot, "%s/./a.csv", dir);
    snprintf(none, sizeof none, "%s/n.csv", dir);
    snprintf(none2, sizeof none2, "%s/../%s/n.csv", dir, strrchr(dir, '/') + 1);
    snprintf(sub, sizeof sub, "%s/sub", dir);
    tu_write_file(a, "1\n");
    tu_write_file(b, "1\n");
    assert_int_equal(symlink(a, link), 0);
    assert_true(elsa_file_same(a, a));
    assert_true(elsa_file_same(a, dot));   /* ./ */
    assert_true(elsa_file_same(a, link));  /* a link to it */
    assert_false(elsa_file_same(a, b));    /* same contents, another file */
    assert_false(elsa_file_same(a, none)); /* one exists, the other not */
    assert_true(elsa_file_same(none, none2)); /* neither exists: same real folder and name */
    assert_false(elsa_file_same(none, b));
    assert_int_equal(mkdir(sub, 0777), 0);
    char slash[700];
    snprintf(slash, sizeof slash, "%s/", sub);
    assert_true(elsa_file_same(sub, slash)); /* "sub/" is sub */
    tu_rmdir_all(dir);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_same_file)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}

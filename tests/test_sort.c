/* The sort wrapper (internal/sort.h): an empty or one-item array, NULL
 * included, is left alone without qsort seeing it; longer ones are sorted. */
#include "testutil.h"

#include <stdint.h>

#include "internal/sort.h"

static int compare_never(const void *a, const void *b)
{
    (void)a;
    (void)b;
    fail_msg("compared items of an array with fewer than two");
    return 0;
}

static int compare_u32(const void *a, const void *b)
{
    uint32_t x = *(const uint32_t *)a, y = *(const uint32_t *)b;
    return x < y ? -1 : x > y;
}

static void test_short_arrays_untouched(void **state)
{
    (void)state;
    geo_sort(NULL, 0, sizeof(uint32_t), compare_never);
    geo_sort(NULL, 1, sizeof(uint32_t), compare_never);
    uint32_t one = 7;
    geo_sort(&one, 1, sizeof one, compare_never);
    assert_int_equal(one, 7);
}

static void test_sorts(void **state)
{
    (void)state;
    uint32_t v[] = {5, 3, 9, 1, 3, 0};
    const uint32_t sorted[] = {0, 1, 3, 3, 5, 9};
    geo_sort(v, 6, sizeof *v, compare_u32);
    assert_memory_equal(v, sorted, sizeof v);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_short_arrays_untouched),
        cmocka_unit_test(test_sorts),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

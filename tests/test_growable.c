/* The growable-array step (internal/growable.h): capacities start where the
 * caller says and double, the allocator is always told the size it handed
 * out, and a failure (out of memory, or a size past SIZE_MAX) leaves the
 * array and its capacity as they were. */
#include "testutil.h"

#include <stdint.h>
#include <stdlib.h>

#include "internal/growable.h"

/* An allocator that checks every old size against the one it allocated,
 * and refuses to grow once `fail` is set. */
typedef struct tracker {
    void *block;
    size_t size;
    int reallocs;
    bool fail;
} tracker;

static void *t_allocate(void *user, size_t size)
{
    tracker *t = user;
    assert_null(t->block);
    t->block = malloc(size);
    t->size = size;
    return t->block;
}

static void *t_reallocate(void *user, void *ptr, size_t old_size, size_t new_size)
{
    tracker *t = user;
    assert_ptr_equal(ptr, t->block);
    assert_int_equal(old_size, t->size);
    if (t->fail)
        return NULL;
    void *p = realloc(ptr, new_size);
    if (p) {
        t->block = p;
        t->size = new_size;
        t->reallocs++;
    }
    return p;
}

static void t_deallocate(void *user, void *ptr, size_t size)
{
    tracker *t = user;
    assert_ptr_equal(ptr, t->block);
    assert_int_equal(size, t->size);
    free(ptr);
    t->block = NULL;
    t->size = 0;
}

/* Each test's allocator and the one array it grows; teardown frees what
 * is left. */
typedef struct fixture {
    tracker t;
    geo_allocator a;
    void *items;
    size_t capacity;
} fixture;

static int setup(void **state)
{
    fixture *f = calloc(1, sizeof *f);
    if (!f)
        return -1;
    f->a = (geo_allocator){t_allocate, t_reallocate, t_deallocate, &f->t};
    *state = f;
    return 0;
}

static int teardown(void **state)
{
    fixture *f = *state;
    free(f->t.block);
    free(f);
    return 0;
}

static bool grow(fixture *f, size_t need, size_t item_size, size_t first)
{
    return geo_grow(&f->a, &f->items, &f->capacity, need, item_size, first);
}

static void test_pushes_double_from_first(void **state)
{
    fixture *f = *state;
    for (uint32_t i = 0; i < 1000; i++) {
        size_t before = f->capacity;
        assert_true(grow(f, (size_t)i + 1, sizeof(uint32_t), 16));
        if (i < before)
            assert_int_equal(f->capacity, before);
        else
            assert_int_equal(f->capacity, before ? 2 * before : 16);
        ((uint32_t *)f->items)[i] = i * 7;
    }
    assert_int_equal(f->capacity, 1024);
    assert_int_equal(f->t.reallocs, 7); /* 16 32 ... 1024 */
    for (uint32_t i = 0; i < 1000; i++)
        assert_int_equal(((uint32_t *)f->items)[i], i * 7);
}

static void test_reserve_doubles_past_need(void **state)
{
    fixture *f = *state;
    /* room for nothing needs no array */
    assert_true(grow(f, 0, sizeof(double), 64));
    assert_null(f->items);
    assert_int_equal(f->capacity, 0);
    assert_true(grow(f, 1000, 2 * sizeof(double), 64));
    assert_int_equal(f->capacity, 1024);
    assert_int_equal(f->t.size, 1024 * 2 * sizeof(double));
    /* a need within the capacity allocates nothing */
    assert_true(grow(f, 1024, 2 * sizeof(double), 64));
    assert_int_equal(f->t.reallocs, 1);
}

static void test_failure_keeps_array(void **state)
{
    fixture *f = *state;
    assert_true(grow(f, 8, sizeof(uint32_t), 8));
    void *kept = f->items;
    f->t.fail = true;
    assert_false(grow(f, 9, sizeof(uint32_t), 8));
    assert_ptr_equal(f->items, kept);
    assert_int_equal(f->capacity, 8);
    /* sizes past SIZE_MAX fail before the allocator is asked */
    f->t.fail = false;
    assert_false(grow(f, SIZE_MAX / 4 + 1, sizeof(uint32_t), 8));
    assert_false(grow(f, SIZE_MAX, 1, 8));
    assert_ptr_equal(f->items, kept);
    assert_int_equal(f->capacity, 8);
    assert_int_equal(f->t.reallocs, 1);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test_setup_teardown(test_pushes_double_from_first, setup, teardown),
        cmocka_unit_test_setup_teardown(test_reserve_doubles_past_need, setup, teardown),
        cmocka_unit_test_setup_teardown(test_failure_keeps_array, setup, teardown),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}

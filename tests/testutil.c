#define _POSIX_C_SOURCE 200809L
#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#include "testutil.h"

const char *test_shared_data(const char *relative, char *buf, size_t size)
{
    const char *root = getenv("GEO_SHARED_DATA");
    if (!root) {
        print_message("skip: GEO_SHARED_DATA is not set\n");
        return NULL;
    }
    snprintf(buf, size, "%s/%s", root, relative);
    if (access(buf, R_OK) != 0) {
        print_message("skip: %s not found\n", buf);
        return NULL;
    }
    return buf;
}

const char *test_tmp_path(const char *name, char *buf, size_t size)
{
    const char *root = getenv("GEO_TEST_TMP");
    snprintf(buf, size, "%s/%s", root ? root : "/tmp", name);
    return buf;
}

/* check.h — the one assertion of the C tests: CHECK(cond, fmt, ...) counts
 * a failure and names the file, line and condition without stopping, so one
 * run reports every broken property. A test's main returns `failures != 0`.
 * Include it once per test program (it defines a file-static counter). */
#ifndef VDI_TESTS_CHECK_H
#define VDI_TESTS_CHECK_H

#include <stdio.h>

static int failures;

#define CHECK(cond, ...)                                                     \
    do {                                                                     \
        if (!(cond)) {                                                       \
            failures++;                                                      \
            fprintf(stderr, "%s:%d: FAIL %s: ", __FILE__, __LINE__, #cond);  \
            fprintf(stderr, __VA_ARGS__);                                    \
            fputc('\n', stderr);                                             \
        }                                                                    \
    } while (0)

#endif

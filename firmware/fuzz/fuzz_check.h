// SPDX-License-Identifier: Apache-2.0
// The invariant check every fuzz target uses: a broken invariant aborts with where and
// what, so libFuzzer keeps the input that broke it.
#ifndef FUZZ_CHECK_H
#define FUZZ_CHECK_H

#include <stdio.h>
#include <stdlib.h>

/// Abort naming file, line and the condition unless cond holds.
#define FUZZ_CHECK(cond)                                                                           \
    do {                                                                                           \
        if (!(cond)) {                                                                             \
            fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond);           \
            abort();                                                                               \
        }                                                                                          \
    } while (0)

#endif

// Loops written without branches so that the compiler vectorises them (their files are built
// with -ftree-vectorize, nav_core/CMakeLists.txt): under g++ on x86-64 such a function is built
// twice, for AVX2 and for any x86-64, and the loader picks one for the CPU it runs on.
#pragma once

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define IDOG_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define IDOG_VECTOR_CLONES
#endif

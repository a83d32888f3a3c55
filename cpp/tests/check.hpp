// A minimal check macro shared by the core's test executables: counts checks
// and failures, prints each failure with its place, and never stops the run.
#pragma once

#include <cstdio>
#include <string>

namespace gtda_test {
inline int failures = 0;
inline int checks = 0;

// Whether fn() throws an Exception (anything else propagates).
template <class Exception, class Fn>
bool throws(Fn fn) {
    try {
        fn();
    } catch (const Exception&) {
        return true;
    }
    return false;
}

// Prints the closing line and returns the process exit code.
inline int summary() {
    std::printf("%d passed, %d failed\n", checks - failures, failures);
    return failures == 0 ? 0 : 1;
}
}  // namespace gtda_test

#define CHECK(cond, msg)                                                              \
    do {                                                                              \
        ++gtda_test::checks;                                                          \
        if (!(cond)) {                                                                \
            ++gtda_test::failures;                                                    \
            std::fprintf(stderr, "FAIL %s:%d: %s (%s)\n", __FILE__, __LINE__, #cond, \
                         std::string(msg).c_str());                                   \
        }                                                                             \
    } while (0)

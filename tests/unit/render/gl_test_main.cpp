// The main of every render test executable: gtest's, with the leak check run before main
// returns.
//
// Why: LeakSanitizer checks at exit, from an atexit handler that runs after Mesa's own (which
// stops and joins the driver's queue threads). Its stop-the-world tracer then now and then meets
// a thread in the middle of exiting and dies ("Tracer caught signal 11", "LeakSanitizer has
// encountered a fatal error"): a CI failure with no leak behind it (seen once in ~100 render tests
// under ASan). Checked here, every thread is alive and idle, the result is the same leak report,
// and the check at exit is skipped (__lsan_do_leak_check runs at most once).
#include <gtest/gtest.h>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int result = RUN_ALL_TESTS();
#if defined(__SANITIZE_ADDRESS__)
  __lsan_do_leak_check();  // reports and exits non-zero on a leak
#endif
  return result;
}

/* Loaded (LD_PRELOAD) only under `make valgrind`: libhwy, which OpenCV pulls
 * in through libjxl, times itself with rdtscp while it loads.  On a CPU
 * that does not advertise rdtscp (some virtual machines) valgrind stops
 * the program there with SIGILL, although the CPU runs it natively.  This
 * stands in for that one function (the call goes through libhwy's PLT);
 * none of our code uses it. */
#include <stdint.h>

uint64_t _ZN3hwy8platform15TimerResolutionEv(void);
uint64_t _ZN3hwy8platform15TimerResolutionEv(void) {
  return 1;
}

/* optimize/direct/direct_par (the mesh intervals shared among threads):
 * the cores a start of a multi-start search borrows (direct_par_lend),
 * and that a loop's result does not depend on how many threads share
 * it, borrowed ones included. */
#include "../optimize/direct/direct_par.c"

#include "kip_test.h"

#include <math.h>
#include <string.h>

/* ---- the count of cores lent ------------------------------------------ */

static void test_lent_counts_idle_cores(void) {
  CHECK(direct_par_lent(1) == 1, "before any lend: own threads only, %d",
        direct_par_lent(1));
  volatile int running = 1;
  direct_par_lend(&running, 2);
  CHECK(direct_par_lent(1) == 2, "alone on 2 cores: 2 threads, got %d",
        direct_par_lent(1));
  running = 2;
  CHECK(direct_par_lent(1) == 1, "2 running on 2 cores: 1 thread, got %d",
        direct_par_lent(1));
  /* a parent counting a start it could not fork: never fewer than asked */
  running = 3;
  CHECK(direct_par_lent(1) == 1, "3 counted on 2 cores: 1 thread, got %d",
        direct_par_lent(1));
  running = 1;
  direct_par_lend(&running, 4);
  CHECK(direct_par_lent(1) == 4, "alone on 4 cores: 4 threads, got %d",
        direct_par_lent(1));
  direct_par_lend(NULL, 0);
  CHECK(direct_par_lent(3) == 3, "lend withdrawn: own threads, %d",
        direct_par_lent(3));
}

/* ---- a loop's result whatever the split ------------------------------- */

/* Each interval's own row, from its index alone (as an integration's
 * defects are). */
static int interval_rows(void *arg, int part, size_t k0, size_t k1) {
  (void)part;
  double *row = arg;
  for (size_t k = k0; k < k1; k++)
    row[k] = sin(0.37 * (double)k) * exp(-1e-3 * (double)k);
  return KIP_OK;
}

static void test_split_same_bits(void) {
  enum { N = 1000 };
  static double alone[N], shared[N];
  CHECK(direct_par_run(1, N, interval_rows, alone) == KIP_OK, "one thread");
  volatile int running = 1;
  for (int cores = 2; cores <= DIRECT_PAR_MAX_THREADS + 2; cores++) {
    direct_par_lend(&running, cores);
    int threads = direct_par_lent(1);
    memset(shared, 0, sizeof shared);
    CHECK(direct_par_threads(threads, N) ==
              (cores < DIRECT_PAR_MAX_THREADS ? cores : DIRECT_PAR_MAX_THREADS),
          "%d cores lent: %d threads", cores, direct_par_threads(threads, N));
    CHECK(direct_par_run(threads, N, interval_rows, shared) == KIP_OK,
          "%d threads", threads);
    CHECK(!memcmp(alone, shared, sizeof alone),
          "%d threads: rows differ from one thread's", threads);
  }
  direct_par_lend(NULL, 0);
}

int main(void) {
  KIP_RUN(test_lent_counts_idle_cores);
  KIP_RUN(test_split_same_bits);
  KIP_TEST_EXIT();
}

#include "direct_par.h"

#include "kip_error.h"

#include <pthread.h>

typedef struct par_share {
  direct_par_fn fn;
  void *arg;
  int part;
  size_t k0, k1;
  int st;
} par_share;

static void *share_run(void *a) {
  par_share *s = a;
  s->st = s->fn(s->arg, s->part, s->k0, s->k1);
  return NULL;
}

static const volatile int *lend_running;
static int lend_cores;

void direct_par_lend(const volatile int *running, int cores) {
  lend_running = running;
  lend_cores = cores;
}

int direct_par_lent(int threads) {
  if (!lend_running)
    return threads;
  int idle = lend_cores - __atomic_load_n(lend_running, __ATOMIC_RELAXED);
  return idle > 0 ? threads + idle : threads;
}

int direct_par_threads(int threads, size_t n) {
  size_t T = threads < 1 ? 1 : (size_t)threads;
  if (T > DIRECT_PAR_MAX_THREADS)
    T = DIRECT_PAR_MAX_THREADS;
  /* at least 8 intervals per thread, so that starting a thread costs
   * little beside its share of the work */
  if (T > n / 8)
    T = n / 8 ? n / 8 : 1;
  return (int)T;
}

int direct_par_run(int threads, size_t n, direct_par_fn fn, void *arg) {
  int T = direct_par_threads(threads, n);
  par_share share[DIRECT_PAR_MAX_THREADS];
  pthread_t tid[DIRECT_PAR_MAX_THREADS];
  int started[DIRECT_PAR_MAX_THREADS] = {0};
  for (int i = 0; i < T; i++)
    share[i] = (par_share){fn, arg, i, n * i / T, n * (i + 1) / T, 0};
  for (int i = 1; i < T; i++)
    started[i] = !pthread_create(&tid[i], NULL, share_run, &share[i]);
  share_run(&share[0]);
  int st = share[0].st;
  for (int i = 1; i < T; i++) {
    if (started[i])
      pthread_join(tid[i], NULL);
    else
      share_run(&share[i]);
    if (st == KIP_OK)
      st = share[i].st;
  }
  return st;
}

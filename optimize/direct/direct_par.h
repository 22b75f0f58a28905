/* direct_par: a loop over mesh intervals shared among threads.
 *
 * The NLP's per-interval work (a shooting interval's integration with its
 * sensitivities, a collocation interval's Hessian by differences) is
 * independent from interval to interval and writes only its own rows, so
 * contiguous shares of the intervals can run on separate cores; the result
 * does not depend on the split.  Everything else (IPOPT, MUMPS) stays on
 * the caller's thread. */
#ifndef DIRECT_PAR_H
#define DIRECT_PAR_H

#include <stddef.h>

#define DIRECT_PAR_MAX_THREADS 8

/* Work on intervals k0 <= k < k1 as share `part`; KIP_OK or a status. */
typedef int (*direct_par_fn)(void *arg, int part, size_t k0, size_t k1);

/* The threads direct_par_run uses for n intervals when asked for `threads`:
 * at most DIRECT_PAR_MAX_THREADS, and none with fewer than 8 intervals. */
int direct_par_threads(int threads, size_t n);

/* fn over 0 <= k < n in direct_par_threads(threads, n) shares, share 0 on
 * the caller's thread (and any share whose thread could not be started);
 * KIP_OK when every share succeeded, else the status of the first share
 * (in k) that failed. */
int direct_par_run(int threads, size_t n, direct_par_fn fn, void *arg);

/* Cores a process may borrow beyond its own threads.  The starts of a
 * multi-start search (direct_starts.c) each run on one thread, as many at
 * once as there are cores; the last ones still running would leave the
 * cores of those that have finished idle.  A child given the count of
 * running starts (in memory shared with its parent) and the cores they
 * share takes the idle ones: direct_par_lent(threads) is threads plus the
 * cores not in use at the moment it is called (threads alone before any
 * lend).  Call it once per loop and pass its value to both
 * direct_par_threads and direct_par_run.  The results do not depend on it
 * (above). */
void direct_par_lend(const volatile int *running, int cores);
int direct_par_lent(int threads);

#endif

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

#endif

#include "propagate.h"

#include "kip_error.h"
#include "verification.h"

#include <gsl/gsl_rng.h>

#include <math.h>
#include <pthread.h>
#include <stdlib.h>
#include <string.h>

int propagate_output_alloc(propagate_output *o, int nseg, size_t n) {
  memset(o, 0, sizeof *o);
  o->comp_sd = calloc((size_t)nseg, sizeof *o->comp_sd);
  o->err_sd = calloc((size_t)nseg, sizeof *o->err_sd);
  o->err_draws = calloc((size_t)nseg, sizeof *o->err_draws);
  if (!o->comp_sd || !o->err_sd || !o->err_draws)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int k = 0; k < nseg; k++) {
    o->comp_sd[k] = malloc(n * sizeof(double));
    o->err_sd[k] = malloc(n * sizeof(double));
    if (!o->comp_sd[k] || !o->err_sd[k])
      return kip_error(KIP_ESYSTEM, "out of memory");
    for (size_t i = 0; i < n; i++)
      o->comp_sd[k][i] = o->err_sd[k][i] = NAN;
  }
  return KIP_OK;
}

void propagate_output_free(propagate_output *o, int nseg) {
  for (int k = 0; o->comp_sd && k < nseg; k++) {
    free(o->comp_sd[k]);
    free(o->err_sd[k]);
    if (o->err_draws)
      free(o->err_draws[k]);
  }
  free(o->comp_sd);
  free(o->err_sd);
  free(o->err_draws);
  memset(o, 0, sizeof *o);
}

/* ---- Monte Carlo --------------------------------------------------------- */

typedef struct {
  const propagate_input *in;
  unsigned long seed;
  int d0, d1; /* draws [d0, d1) */
  /* draws x nseg x n: the computed phi and computed minus measured */
  double *comp, *err;
  int status;
  char msg[512];
} mc_share;

/* Draw d's generator: its own seed, so that no draw depends on another or
 * on which thread ran it. */
static unsigned long mc_draw_seed(unsigned long seed, int d) {
  unsigned long long x = (unsigned long long)seed * 0x9E3779B97F4A7C15ULL +
                         (unsigned long long)d * 0xBF58476D1CE4E5B9ULL + 1;
  x ^= x >> 31;
  return (unsigned long)(x & 0xffffffffUL) | 1UL;
}

/* One draw: the perturbed series, every segment integrated from it. */
static int mc_one(const propagate_input *in, gsl_rng *rng, double *buf,
                  double *comp, double *err) {
  const size_t n = in->n;
  double *v[3], *r[3], *g = buf + 6 * n, *gd = buf + 7 * n;
  for (int a = 0; a < 3; a++) {
    v[a] = buf + (size_t)(2 * a) * n;
    r[a] = buf + (size_t)(2 * a + 1) * n;
    unc_process_draw(&in->proc[a], rng, g, gd);
    for (size_t i = 0; i < n; i++) {
      v[a][i] = in->val[a][i] + in->sd_val[a][i] * g[i];
      r[a][i] = in->rate[a][i] + in->sd_rate[a][i] * gd[i];
    }
  }
  verification ver = {.c = in->c,
                      .coulomb = in->coulomb,
                      .friction_rate_eps = in->friction_rate_eps};
  kip_hermite_init(&ver.theta, in->t, v[PROP_THETA], r[PROP_THETA], n);
  kip_hermite_init(&ver.psi, in->t, v[PROP_PSI], r[PROP_PSI], n);
  for (int k = 0; k < in->nseg; k++) {
    size_t i0 = in->start[k], i1 = in->end[k];
    double *ck = comp + (size_t)k * n, *ek = err + (size_t)k * n;
    double p0 = verification_momentum(&ver, in->t[i0], v[PROP_PHI][i0],
                                      r[PROP_PHI][i0]);
    int st = verification_segment(&ver, in->ode, in->t, i0, i1, v[PROP_PHI][i0],
                                  p0, ck, NULL);
    if (st)
      return st;
    for (size_t i = i0; i <= i1; i++)
      ek[i] = ck[i] - v[PROP_PHI][i];
  }
  return KIP_OK;
}

static void *mc_run(void *vp) {
  mc_share *sh = vp;
  const size_t n = sh->in->n, per = (size_t)sh->in->nseg * n;
  gsl_rng *rng = gsl_rng_alloc(gsl_rng_mt19937);
  double *buf = malloc(8 * n * sizeof *buf);
  if (!rng || !buf) {
    sh->status = KIP_ESYSTEM;
    snprintf(sh->msg, sizeof sh->msg, "out of memory");
  }
  for (int d = sh->d0; d < sh->d1 && !sh->status; d++) {
    gsl_rng_set(rng, mc_draw_seed(sh->seed, d));
    int st = mc_one(sh->in, rng, buf, sh->comp + (size_t)d * per,
                    sh->err + (size_t)d * per);
    if (st) {
      sh->status = st;
      snprintf(sh->msg, sizeof sh->msg, "draw %d: %s", d + 1,
               kip_error_message());
    }
  }
  gsl_rng_free(rng);
  free(buf);
  return NULL;
}

/* sd over the draws of x[d * stride + i], in draw order (Welford). */
static double mc_sd(const double *x, int draws, size_t stride, size_t i) {
  double mean = 0.0, m2 = 0.0;
  for (int d = 0; d < draws; d++) {
    double v = x[(size_t)d * stride + i], delta = v - mean;
    mean += delta / (d + 1);
    m2 += delta * (v - mean);
  }
  return sqrt(m2 / (draws - 1));
}

int propagate_mc(const propagate_input *in, int draws, unsigned long seed,
                 int threads, double *const *nominal, propagate_output *out) {
  const size_t n = in->n, per = (size_t)in->nseg * n;
  if (draws < 2)
    return kip_error(KIP_EUSAGE, "Monte Carlo needs at least 2 draws");
  if (threads < 1)
    threads = 1;
  if (threads > draws)
    threads = draws;
  double *comp = malloc((size_t)draws * per * sizeof *comp);
  double *err = malloc((size_t)draws * per * sizeof *err);
  mc_share *sh = calloc((size_t)threads, sizeof *sh);
  pthread_t *tid = calloc((size_t)threads, sizeof *tid);
  int *started = calloc((size_t)threads, sizeof *started);
  int st = KIP_OK;
  if (!comp || !err || !sh || !tid || !started) {
    st = kip_error(KIP_ESYSTEM, "out of memory");
    goto done;
  }
  for (int k = 0; k < threads; k++) {
    sh[k] = (mc_share){.in = in,
                       .seed = seed,
                       .d0 = (int)((long)draws * k / threads),
                       .d1 = (int)((long)draws * (k + 1) / threads),
                       .comp = comp,
                       .err = err};
    /* the last share runs here; the others in threads */
    if (k + 1 < threads)
      started[k] = !pthread_create(&tid[k], NULL, mc_run, &sh[k]);
  }
  mc_run(&sh[threads - 1]);
  for (int k = 0; k + 1 < threads; k++) {
    if (started[k])
      pthread_join(tid[k], NULL);
    else
      mc_run(&sh[k]); /* no thread to be had: run it here */
  }
  for (int k = 0; k < threads && !st; k++)
    if (sh[k].status)
      st = kip_error(sh[k].status, "%s", sh[k].msg);
  if (st)
    goto done;
  out->draws = draws;
  for (int k = 0; k < in->nseg && !st; k++) {
    size_t i0 = in->start[k], i1 = in->end[k], len = i1 - i0 + 1;
    for (size_t i = i0; i <= i1; i++) {
      out->comp_sd[k][i] = mc_sd(comp, draws, per, (size_t)k * n + i);
      out->err_sd[k][i] = mc_sd(err, draws, per, (size_t)k * n + i);
    }
    if (!(out->err_draws[k] = malloc((size_t)draws * len * sizeof(double)))) {
      st = kip_error(KIP_ESYSTEM, "out of memory");
      break;
    }
    for (int d = 0; d < draws; d++)
      for (size_t i = i0; i <= i1; i++)
        out->err_draws[k][(size_t)d * len + (i - i0)] =
            err[(size_t)d * per + (size_t)k * n + i] -
            (nominal ? nominal[k][i] - in->val[PROP_PHI][i] : 0.0);
  }
done:
  free(comp);
  free(err);
  free(sh);
  free(tid);
  free(started);
  return st;
}

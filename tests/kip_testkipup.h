/* The simulated kip-up as a truth for the smoothing tests: data/kipup.sto
 * (the sample motion integrated by CVODES) resampled to 62.1 frames/s with
 * its values, rates and accelerations, or an analytic stand-in of similar
 * shape and pace when the file cannot be read (or when KIP_TEST_ANALYTIC
 * is set, to see a figure on a smooth truth).  Included by the test files
 * that need it (each is one translation unit). */
#ifndef KIP_TESTKIPUP_H
#define KIP_TESTKIPUP_H

#include "kip_hermite.h"
#include "kip_sto.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#define FS 62.1 /* frames/s of the thesis film */
#define MAXN 512
#define NANG 3
#define EDGE 10 /* samples left out at each end for "interior" */

static const char *const angle_name[NANG] = {"phi", "theta", "psi"};

typedef struct {
  size_t n;
  int real; /* 1: from data/kipup.sto */
  double t[MAXN];
  double y[NANG][MAXN], yd[NANG][MAXN], ydd[NANG][MAXN];
} truth_series;

static truth_series kipup;

/* ---- the truth ----------------------------------------------------------- */

/* Resampling by cubic Hermite interpolation: value from (value, rate),
 * rate and acceleration from (rate, acceleration), so all three are as
 * exact as the 500 Hz simulation allows. */
static int kipup_from_file_at(const char *path, double fs, truth_series *tr) {
  kip_sto s;
  if (kip_sto_read(path, &s))
    return -1;
  size_t N = s.nrows;
  double *T = malloc(N * sizeof *T), *v[3];
  for (int q = 0; q < 3; q++)
    v[q] = malloc(N * sizeof *v[q]);
  for (size_t i = 0; i < N; i++)
    T[i] = kip_sto_at(&s, i, 0);
  tr->n = 0;
  while (tr->n < MAXN && tr->n / fs <= T[N - 1] + 1e-12) {
    tr->t[tr->n] = tr->n / fs;
    tr->n++;
  }
  int ok = 1;
  for (int a = 0; a < NANG && ok; a++) {
    char nm[3][32];
    snprintf(nm[0], 32, "%s", angle_name[a]);
    snprintf(nm[1], 32, "%s_dot", angle_name[a]);
    snprintf(nm[2], 32, "%s_ddot", angle_name[a]);
    for (int q = 0; q < 3; q++) {
      int c = kip_sto_col(&s, nm[q]);
      if (c < 0) {
        ok = 0;
        break;
      }
      for (size_t i = 0; i < N; i++)
        v[q][i] = kip_sto_at(&s, i, (size_t)c);
    }
    if (!ok)
      break;
    kip_hermite h0, h1;
    kip_hermite_init(&h0, T, v[0], v[1], N);
    kip_hermite_init(&h1, T, v[1], v[2], N);
    for (size_t i = 0; i < tr->n; i++) {
      double r;
      tr->y[a][i] = kip_hermite_eval(&h0, tr->t[i], &r);
      tr->yd[a][i] = kip_hermite_eval(&h1, tr->t[i], &tr->ydd[a][i]);
    }
  }
  free(T);
  for (int q = 0; q < 3; q++)
    free(v[q]);
  kip_sto_free(&s);
  tr->real = ok;
  return ok ? 0 : -1;
}

static int kipup_from_file(const char *path, truth_series *tr) {
  return kipup_from_file_at(path, FS, tr);
}

/* Stand-in of similar shape and pace if the file is missing: phi falls by
 * about 3 rad, theta rises 0.3 -> 2.9, psi swings within -0.6..0.6. */
static void kipup_analytic(truth_series *tr) {
  const double T = 2.2, w1 = 2 * M_PI * 1.6, w2 = 2 * M_PI * 1.9,
               w3 = 2 * M_PI * 2.3, k = M_PI / T;
  tr->n = (size_t)(T * FS) + 1;
  tr->real = 0;
  for (size_t i = 0; i < tr->n; i++) {
    double t = i / FS;
    tr->t[i] = t;
    tr->y[0][i] = -1.5 * (1 - cos(k * t)) + 0.3 * sin(w1 * t);
    tr->yd[0][i] = -1.5 * k * sin(k * t) + 0.3 * w1 * cos(w1 * t);
    tr->ydd[0][i] = -1.5 * k * k * cos(k * t) - 0.3 * w1 * w1 * sin(w1 * t);
    tr->y[1][i] = 0.3 + 1.3 * (1 - cos(k * t)) + 0.3 * sin(w2 * t + 0.5);
    tr->yd[1][i] = 1.3 * k * sin(k * t) + 0.3 * w2 * cos(w2 * t + 0.5);
    tr->ydd[1][i] =
        1.3 * k * k * cos(k * t) - 0.3 * w2 * w2 * sin(w2 * t + 0.5);
    tr->y[2][i] = 0.55 * sin(w3 * t + 0.3);
    tr->yd[2][i] = 0.55 * w3 * cos(w3 * t + 0.3);
    tr->ydd[2][i] = -0.55 * w3 * w3 * sin(w3 * t + 0.3);
  }
}

static void load_kipup(void) {
  if (!getenv("KIP_TEST_ANALYTIC") &&
      kipup_from_file("data/kipup.sto", &kipup) == 0) {
    printf("  truth: data/kipup.sto resampled to %.1f Hz, %zu samples\n", FS,
           kipup.n);
    return;
  }
  kipup_analytic(&kipup);
  printf("  truth: data/kipup.sto not readable; analytic stand-in, %zu "
         "samples\n",
         kipup.n);
}

#endif

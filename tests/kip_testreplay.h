/* The independent replay every minimum-time method must pass (docs/model.md
 * §7): a mintime.sto's control history fed to the model of lib/ (the
 * forward simulator's equations, CVODES BDF at rtol 1e-10, controls linear
 * between rows) from Table 1's initial state; returns
 * max_i |x_i(t_f) - xf_i|.  Uses nothing of kip-optimize's own
 * code, so a method that only satisfies its own discretization fails. */
#ifndef KIP_TESTREPLAY_H
#define KIP_TESTREPLAY_H

#include "kip_cli.h"
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_ode.h"
#include "kip_sto.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

typedef struct {
  const kip_model *m;
  double ta, tb, ua[2], ub[2];
} kip_replay_piece;

static int kip_replay_rhs(double t, const double *x, double *xdot,
                          void *user) {
  const kip_replay_piece *p = user;
  double a = (t - p->ta) / (p->tb - p->ta), u[2];
  for (int j = 0; j < 2; j++)
    u[j] = (1 - a) * p->ua[j] + a * p->ub[j];
  kip_f(p->m, x, u, xdot);
  return 0;
}

static inline double kip_test_replay(const char *path) {
  static const char *xn[6] = {"phi", "phi_dot", "theta", "theta_dot", "psi",
                              "psi_dot"};
  kip_sto s;
  if (kip_sto_read(path, &s))
    return INFINITY;
  const char *model = kip_sto_meta(&s, "model_file");
  const char *limits = kip_sto_meta(&s, "limits_file");
  const char *bc = kip_sto_meta(&s, "bc_file");
  kip_model m;
  kip_limits lim;
  kip_links L;
  kip_ini ini;
  double x0[6], xf[6], err = INFINITY;
  if (!model || !limits || !bc ||
      kip_cli_load_model(model, limits, NULL, 1, &m, &lim, &L) ||
      kip_ini_read(bc, &ini)) {
    kip_sto_free(&s);
    return INFINITY;
  }
  for (int i = 0; i < 6; i++) {
    char key[64];
    snprintf(key, sizeof key, "initial.%s", xn[i]);
    kip_ini_double(&ini, key, &x0[i]);
    snprintf(key, sizeof key, "final.%s", xn[i]);
    kip_ini_double(&ini, key, &xf[i]);
  }
  kip_ini_free(&ini);
  int j1 = kip_sto_col(&s, "u1"), j2 = kip_sto_col(&s, "u2");
  kip_replay_piece piece = {&m, 0, 1, {0, 0}, {0, 0}};
  kip_ode_opts o = {KIP_ODE_BDF, 1e-10, 1e-10, 0, 1000000};
  kip_ode *ode = NULL;
  int st = kip_ode_create(&ode, 6, kip_replay_rhs, NULL, &piece, &o);
  double x[6];
  memcpy(x, x0, sizeof x);
  for (size_t i = 0; !st && i + 1 < s.nrows; i++) {
    piece.ta = kip_sto_at(&s, i, 0);
    piece.tb = kip_sto_at(&s, i + 1, 0);
    piece.ua[0] = kip_sto_at(&s, i, j1);
    piece.ua[1] = kip_sto_at(&s, i, j2);
    piece.ub[0] = kip_sto_at(&s, i + 1, j1);
    piece.ub[1] = kip_sto_at(&s, i + 1, j2);
    if (!(st = kip_ode_start(ode, piece.ta, x)) &&
        !(st = kip_ode_set_stop(ode, piece.tb)))
      st = kip_ode_advance(ode, piece.tb, x);
  }
  if (!st) {
    err = 0;
    for (int i = 0; i < 6; i++)
      err = fmax(err, fabs(x[i] - xf[i]));
  }
  kip_ode_free(ode);
  kip_sto_free(&s);
  return err;
}

#endif

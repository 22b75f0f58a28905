/* kip-validate torques: inverse dynamics (docs/model.md §4.6).
 *
 *   kip-validate torques SMOOTHED.sto -o torques.sto [options]
 *
 * The equations of motion (eqs. 2.2.6-2.2.9) read backwards: with the
 * series' angles, rates and accelerations, M(theta, psi) q'' - d(q, q')
 * is the generalized torque the motion needs, and its rows are
 *
 *   row 2:  u1 + stop1(theta)   the shoulder's torque
 *   row 3:  u2 + stop2(psi)     the hip's
 *   row 1:  u_bar               the torque at the bar, which the model
 *                               holds at zero (a frictionless hinge; with
 *                               --friction, the Coulomb torque -F_h(phi')
 *                               of the verification model, u_bar_model)
 *
 * u1 and u2 are the voluntary torques, the joint stops' springs (data/
 * limits.ini) taken off, as kip-optimize simulate writes them; u1_frac and
 * u2_frac the share of the torque limit in force at that state, signed (u /
 * upper limit for u >= 0, u / |lower limit| below).  Their sd is propagated
 * from the series' sd columns (X_sd, X_dot_sd, X_ddot_sd, as kip-smooth
 * writes them) to first order, the nine inputs of an instant taken as
 * independent (each smoothed column's value, rate and acceleration errors
 * are nearly uncorrelated at one instant, and the angles are smoothed
 * apart); the derivatives by central differences. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_limits.h"
#include "kip_model.h"
#include "kip_sto.h"
#include "kip_units.h"
#include "validate_cmds.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define TQ_PROG "kip-validate torques"
#define TQ_FD_STEP 1e-6  /* relative: central differences in the inputs */
#define TQ_FRAC_TOL 1e-6 /* beyond the limit: |frac| > 1 + this */

typedef struct {
  const char *in, *out, *model, *limits;
  int no_stops;
  double coulomb; /* N m; 0: none */
  double friction_rate_eps;
  int argc;
  char **argv;
} tq_options;

static void tq_usage(FILE *fp) {
  fputs(
      "Usage: kip-validate torques SERIES.sto -o TORQUES.sto [options]\n"
      "\n"
      "Inverse dynamics: the shoulder and hip torques u1(t), u2(t) that the\n"
      "series' motion needs under the model (rows 2 and 3 of M q'' - d),\n"
      "without the joint stops' springs, and the torque at the bar (row 1),\n"
      "which the model holds at zero; with their sd from the series' sd\n"
      "columns (kip-smooth's X_sd, X_dot_sd, X_ddot_sd), and the share of\n"
      "the torque limit in force.  The series needs phi, theta, psi with\n"
      "_dot and _ddot (a kip-smooth output, or a kip-optimize simulate\n"
      "motion).\n"
      "\n"
      "  --model FILE        model or subject file (default data/subject.ini)\n"
      "  --limits FILE       torque limits and stops (default "
      "data/limits.ini)\n"
      "  --no-stops          no joint-stop torques taken off\n"
      "  --friction none|coulomb  bar friction of the model (default none)\n"
      "  --coulomb C         Coulomb friction torque, N m (implies coulomb)\n"
      "  -o, --out FILE      output: time u1 u1_sd u2 u2_sd u1_frac u2_frac\n"
      "                      u_bar u_bar_sd u_bar_model (N m; fractions)\n"
      "  -v, --verbose       progress on stderr\n"
      "  -h, --help          this text;  --version  the version\n",
      fp);
}

enum { TQ_OUT, TQ_MODEL, TQ_LIMITS, TQ_NO_STOPS, TQ_FRICTION, TQ_COULOMB };
static const kip_cli_opt tq_cli[] = {{"--out", 'o', 1, TQ_OUT},
                                     {"--model", 0, 1, TQ_MODEL},
                                     {"--limits", 0, 1, TQ_LIMITS},
                                     {"--no-stops", 0, 0, TQ_NO_STOPS},
                                     {"--friction", 0, 1, TQ_FRICTION},
                                     {"--coulomb", 0, 1, TQ_COULOMB},
                                     {NULL, 0, 0, 0}};

static int tq_parse(int argc, char **argv, tq_options *o) {
  *o = (tq_options){.model = kip_cli_data("subject.ini"),
                    .limits = kip_cli_data("limits.ini"),
                    .friction_rate_eps = 0.01,
                    .argc = argc,
                    .argv = argv};
  kip_cli c;
  kip_cli_init(&c, TQ_PROG, tq_cli, tq_usage, argc, argv, 2);
  int st = KIP_OK, friction = 0;
  static const char *const kinds[] = {"none", "coulomb", NULL};
  for (int id; !st && (id = kip_cli_next(&c)) != KIP_CLI_END;) {
    switch (id) {
    case TQ_OUT: o->out = c.value; break;
    case TQ_MODEL: o->model = c.value; break;
    case TQ_LIMITS: o->limits = c.value; break;
    case TQ_NO_STOPS: o->no_stops = 1; break;
    case TQ_FRICTION:
      st = kip_cli_choice(c.opt, c.value, kinds, &friction);
      break;
    case TQ_COULOMB:
      friction = 2;
      st = kip_cli_double(c.opt, c.value, &o->coulomb);
      break;
    case KIP_CLI_OPERAND:
      st = o->in ? kip_cli_extra_operand(&c, c.value) : KIP_OK;
      o->in = c.value;
      break;
    default: st = KIP_EUSAGE;
    }
  }
  if (st)
    return st;
  if (friction == 1)
    o->coulomb = 1.0 * KIP_FTLB;
  if (!o->in || !o->out)
    return kip_error(KIP_EUSAGE, "one input series and -o are required "
                                 "(try '" TQ_PROG " --help')");
  if (o->coulomb < 0)
    return kip_error(KIP_EUSAGE, "--coulomb must not be negative");
  return KIP_OK;
}

/* The nine inputs of an instant: q, q', q'' of phi, theta, psi. */
enum { TQ_NIN = 9 };
static const char *const tq_col[TQ_NIN] = {"phi",   "phi_dot",   "phi_ddot",
                                           "theta", "theta_dot", "theta_ddot",
                                           "psi",   "psi_dot",   "psi_ddot"};

typedef struct {
  size_t n;
  double *t, *x[TQ_NIN], *sd[TQ_NIN];
  int have_sd;
} tq_series;

static void tq_series_free(tq_series *d) {
  free(d->t);
  for (int q = 0; q < TQ_NIN; q++) {
    free(d->x[q]);
    free(d->sd[q]);
  }
}

static int tq_column(const kip_sto *s, const char *path, const char *name,
                     double **out, int sd) {
  int j = kip_sto_col(s, name);
  if (j < 0)
    return kip_error(KIP_EINPUT,
                     "%s: no column '%s' (kip-validate torques needs phi, "
                     "theta, psi with _dot and _ddot, as kip-smooth writes "
                     "them)",
                     path, name);
  if (!(*out = malloc(s->nrows * sizeof(double))))
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t i = 0; i < s->nrows; i++) {
    double v = (*out)[i] = kip_sto_at(s, i, (size_t)j);
    /* nan is a gap (kip-smooth leaves those longer than its --max-gap):
     * the torques of an instant need only that instant, so its row is nan
     * and the others stand (the reader refuses nan times and infinities) */
    if (sd && v < 0.0)
      return kip_error(KIP_EINPUT,
                       "%s: row %zu (t = %.4f s): column '%s' is %g: an sd "
                       "must not be negative",
                       path, i + 1, kip_sto_at(s, i, 0), name, v);
  }
  return KIP_OK;
}

static int tq_read(const char *path, tq_series *d) {
  kip_sto s;
  memset(d, 0, sizeof *d);
  int st = kip_sto_read(path, &s);
  if (st)
    return st;
  d->n = s.nrows;
  if (d->n == 0)
    st = kip_error(KIP_EINPUT, "%s: no data rows", path);
  if (!st)
    st = tq_column(&s, path, "time", &d->t, 0);
  for (int q = 0; q < TQ_NIN && !st; q++)
    st = tq_column(&s, path, tq_col[q], &d->x[q], 0);
  d->have_sd = 1;
  for (int q = 0; q < TQ_NIN && d->have_sd; q++) {
    char nm[32];
    snprintf(nm, sizeof nm, "%s_sd", tq_col[q]);
    d->have_sd = kip_sto_col(&s, nm) >= 0;
  }
  for (int q = 0; q < TQ_NIN && d->have_sd && !st; q++) {
    char nm[32];
    snprintf(nm, sizeof nm, "%s_sd", tq_col[q]);
    st = tq_column(&s, path, nm, &d->sd[q], 1);
  }
  kip_sto_free(&s);
  return st;
}

/* The bar's, shoulder's and hip's generalized torques of one instant, the
 * stops' springs taken off the joints'. */
static void tq_torques(const kip_model *m, const double in[TQ_NIN],
                       double tau[3]) {
  double X[KIP_NX] = {in[0], in[1], in[3], in[4], in[6], in[7]};
  double qdd[3] = {in[2], in[5], in[8]}, M[3][3], d[3], stop[2], dstop[2];
  kip_mass_matrix(&m->c, X[KIP_THETA], X[KIP_PSI], M);
  kip_rhs_free(&m->c, X, d);
  kip_stop_torques(m, X, stop, dstop);
  for (int r = 0; r < 3; r++)
    tau[r] = M[r][0] * qdd[0] + M[r][1] * qdd[1] + M[r][2] * qdd[2] - d[r];
  tau[1] -= stop[0];
  tau[2] -= stop[1];
}

/* sd of the three torques: sum over the inputs of (d tau / d x)^2 sd^2. */
static void tq_sd(const kip_model *m, const double in[TQ_NIN],
                  const double sd[TQ_NIN], double out[3]) {
  double var[3] = {0, 0, 0};
  for (int q = 0; q < TQ_NIN; q++) {
    double xp[TQ_NIN], xm[TQ_NIN], tp[3], tm[3];
    memcpy(xp, in, sizeof xp);
    memcpy(xm, in, sizeof xm);
    double h = TQ_FD_STEP * fmax(1.0, fabs(in[q]));
    xp[q] += h;
    xm[q] -= h;
    tq_torques(m, xp, tp);
    tq_torques(m, xm, tm);
    for (int r = 0; r < 3; r++) {
      double g = (tp[r] - tm[r]) / (2 * h);
      var[r] += g * g * sd[q] * sd[q];
    }
  }
  for (int r = 0; r < 3; r++)
    out[r] = sqrt(var[r]);
}

/* u over the limit in force on its side (NaN where that limit is zero). */
static double tq_frac(double u, double lo, double hi) {
  if (u >= 0.0)
    return hi > 0.0 ? u / hi : (u == 0.0 ? 0.0 : NAN);
  return lo < 0.0 ? u / -lo : NAN;
}

static int tq_header(kip_sto *s, const tq_options *o, const kip_model *m,
                     const tq_series *d, double bar_rms, double bar_in2,
                     double over) {
  int st = kip_sto_set_meta(s, "source", "%s", o->in);
  if (!st)
    st = kip_sto_set_meta(s, "command", "%s",
                          kip_cli_command_line(o->argc, o->argv));
  if (!st)
    st = kip_sto_set_meta(s, "model_file", "%s", o->model);
  if (!st)
    st = kip_sto_set_meta(s, "limits_file", "%s", o->limits);
  if (!st)
    st = kip_sto_set_meta(
        s, "method",
        "inverse dynamics of eqs. 2.2.6-2.2.9: M(theta,psi) q'' - d(q,q'), "
        "row 2 the shoulder, row 3 the hip, the joint stops' springs taken "
        "off (stops=%s): u1, u2 as kip-optimize simulate writes them; row 1 "
        "the torque at the bar, u_bar, which the model holds at u_bar_model",
        m->use_stops ? "on" : "off");
  if (!st)
    st = kip_sto_set_meta(s, "stops", "%s", m->use_stops ? "on" : "off");
  if (!st)
    st = kip_sto_set_meta(
        s, "friction",
        o->coulomb > 0 ? "coulomb C=%g N m (sign smoothed over 0.01 rad/s): "
                         "u_bar_model = -C tanh(phi'/0.01)"
                       : "none: u_bar_model = 0",
        o->coulomb);
  if (!st)
    st = kip_sto_set_meta(s, "frac",
                          "u over the limit in force on its side at that "
                          "state (data/limits.ini), signed: u / upper for "
                          "u >= 0, u / |lower| below; nan where that limit "
                          "is zero; |frac| > 1 beyond the limit");
  if (!st)
    st = kip_sto_set_meta(
        s, "sd",
        d->have_sd
            ? "first order from the series' X_sd, X_dot_sd, X_ddot_sd of "
              "phi, theta, psi, the nine inputs of an instant independent; "
              "derivatives by central differences"
            : "none: the series has no sd columns (kip-smooth writes them)");
  if (!st)
    st = kip_sto_set_meta(s, "u_bar_rms", "%.6g N m%s", bar_rms,
                          o->coulomb > 0 ? " (u_bar - u_bar_model)" : "");
  if (!st && d->have_sd)
    st = kip_sto_set_meta(s, "u_bar_within_2sd",
                          "%.4f (u_bar - u_bar_model within 2 u_bar_sd: the "
                          "motion consistent with the model's bar)",
                          bar_in2);
  if (!st)
    st = kip_sto_set_meta(s, "beyond_limits",
                          "%.4f of the samples (|u1_frac| or |u2_frac| > 1 + "
                          "%g)",
                          over, TQ_FRAC_TOL);
  if (!st)
    st = kip_sto_set_meta(s, "units", "time s; torques N m; frac 1");
  if (!st)
    st = kip_cli_record_consts(s, &m->c);
  return st;
}

static int tq_run(const tq_options *o) {
  kip_model m;
  kip_limits lim;
  kip_links L;
  tq_series d;
  int st =
      kip_cli_load_model(o->model, o->limits, NULL, !o->no_stops, &m, &lim, &L);
  if (st)
    return st;
  if ((st = tq_read(o->in, &d))) {
    tq_series_free(&d);
    return st;
  }
  static const char *const names[] = {
      "time",    "u1",      "u1_sd", "u2",       "u2_sd",
      "u1_frac", "u2_frac", "u_bar", "u_bar_sd", "u_bar_model"};
  kip_sto s = {0};
  st = kip_sto_init(&s, "torques", sizeof names / sizeof names[0], names);
  double e2 = 0, in2 = 0, over = 0;
  size_t gaps = 0;
  for (size_t i = 0; !st && i < d.n; i++) {
    double in[TQ_NIN], sd[TQ_NIN], tau[3], tsd[3] = {NAN, NAN, NAN};
    int gap = 0;
    for (int q = 0; q < TQ_NIN; q++) {
      in[q] = d.x[q][i];
      sd[q] = d.have_sd ? d.sd[q][i] : 0.0;
      gap |= isnan(in[q]);
    }
    if (gap) {
      double row[10] = {d.t[i], NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN, NAN};
      gaps++;
      st = kip_sto_append_row(&s, row);
      continue;
    }
    tq_torques(&m, in, tau);
    if (d.have_sd)
      tq_sd(&m, in, sd, tsd);
    double X[KIP_NX] = {in[0], in[1], in[3], in[4], in[6], in[7]};
    double lo[KIP_NU], hi[KIP_NU];
    kip_limits_eval(&lim, X, lo, hi, NULL, NULL);
    double f1 = tq_frac(tau[1], lo[0], hi[0]),
           f2 = tq_frac(tau[2], lo[1], hi[1]);
    double model =
        o->coulomb > 0 ? -o->coulomb * tanh(in[1] / o->friction_rate_eps) : 0.0;
    double r = tau[0] - model;
    e2 += r * r;
    in2 += d.have_sd && fabs(r) <= 2.0 * tsd[0];
    /* a program on its limit gives |frac| = 1 to rounding */
    over += fabs(f1) > 1.0 + TQ_FRAC_TOL || fabs(f2) > 1.0 + TQ_FRAC_TOL;
    double row[10] = {d.t[i], tau[1], tsd[1], tau[2], tsd[2],
                      f1,     f2,     tau[0], tsd[0], model};
    st = kip_sto_append_row(&s, row);
  }
  double nv = (double)(d.n - gaps);
  if (!st && gaps == d.n)
    st = kip_error(KIP_EINPUT,
                   "%s: every row has a nan in phi, theta or psi "
                   "(or their rates): no instant to compute",
                   o->in);
  if (!st)
    st = tq_header(&s, o, &m, &d, sqrt(e2 / nv), in2 / nv, over / nv);
  if (!st)
    st = kip_sto_set_meta(&s, "gap_rows",
                          "%zu (a nan among the inputs: the torques nan "
                          "there; u_bar_rms, u_bar_within_2sd and "
                          "beyond_limits are over the other rows)",
                          gaps);
  if (!st)
    st = kip_sto_write(o->out, &s);
  kip_sto_free(&s);
  tq_series_free(&d);
  return st;
}

int validate_torques_main(int argc, char **argv) {
  tq_options o;
  int st = tq_parse(argc, argv, &o);
  if (!st)
    st = tq_run(&o);
  if (st)
    kip_die(TQ_PROG, st);
  return 0;
}

/* kip-validate: test the three-link model against a measured motion with
 * the verification model of the thesis (Section 2.3): theta and psi are
 * prescribed from the smoothed film, phi is computed and compared with the
 * measured phi, restarting from the measurement at chosen points. */
#include "agreement.h"
#include "judge.h"
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_units.h"
#include "propagate.h"
#include "uncertainty.h"
#include "validate_cmds.h"
#include "verification.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

static const char *prog = "kip-validate";

enum { MAX_SEGMENTS = 256 };

typedef struct options {
  const char *in, *out, *model;
  double coulomb; /* N m, 0: frictionless */
  double restarts[MAX_SEGMENTS];
  int nrestarts;
  double restart_every; /* s, 0: not used */
  int run_to_end;
  kip_ode_opts ode;
  double max_lag; /* s */
  int draws;      /* Monte Carlo draws; 0: no propagation */
  unsigned long seed;
  int threads;   /* 0: one per CPU */
  int propagate; /* PROPAGATE_* */
  int argc;
  char **argv;
} options;

enum { PROPAGATE_MC, PROPAGATE_SENSITIVITY, PROPAGATE_NONE };

/* The sd columns the propagation needs (kip-smooth writes them). */
static const char *const sd_names[6] = {
    "phi_sd", "phi_dot_sd", "theta_sd", "theta_dot_sd", "psi_sd", "psi_dot_sd"};

typedef struct series {
  size_t n;
  double *t, *phi, *phi_dot, *theta, *theta_dot, *psi, *psi_dot;
  int have_phi_dot;
  double *sd[6]; /* sd_names' columns, when all are there */
  int have_sd;
  const char *missing_sd; /* the first sd column missing, if any */
  int half_order;         /* the smoother's m (header half_order), 3 */
} series;

static void usage(FILE *fp) {
  fputs(
      "Usage: kip-validate SMOOTHED.sto -o VALIDATE.sto [options]\n"
      "       kip-validate torques SERIES.sto -o TORQUES.sto [options]\n"
      "       (inverse dynamics; see kip-validate torques --help)\n"
      "\n"
      "Integrate the verification model (Hamilton's equations for phi and its\n"
      "momentum p, with theta, psi and their rates prescribed from the\n"
      "series by cubic Hermite interpolation) and compare computed with\n"
      "measured phi.  The series needs columns phi, theta, theta_dot, psi,\n"
      "psi_dot (as kip-smooth writes them); phi_dot, if present, starts p.\n"
      "\n"
      "  --model FILE        model or subject file (default data/subject.ini)\n"
      "  --friction none|coulomb   bar friction (default none)\n"
      "  --coulomb C         Coulomb friction torque in N m (default 1 ft-lb\n"
      "                      = 1.356 N m, the thesis's value); implies\n"
      "                      --friction coulomb\n"
      "  --restart T1,T2,..  restart phi and p from the measurement at these\n"
      "                      times (s); the first sample always starts one\n"
      "  --restart-every T   restart every T seconds\n"
      "  --run-to-end        each computed curve runs to the end of the data\n"
      "                      (as the thesis's Figure 7) instead of to the "
      "next\n"
      "                      restart\n"
      "  --rtol R --atol A   CVODES Adams tolerances (default 1e-8, 1e-8 rad)\n"
      "  --max-step H        largest step, s (default none; the thesis used\n"
      "                      2/F at F frames/s)\n"
      "  --max-lag L         search the phase shift within +-L s (default "
      "0.2)\n"
      "\n"
      "The measurement's uncertainty (with the sd columns kip-smooth writes:\n"
      "phi_sd, phi_dot_sd, theta_sd, theta_dot_sd, psi_sd, psi_dot_sd):\n"
      "the smoothed series' error, a smooth random process per angle with\n"
      "the spline's posterior spectrum and the series' own sds, carried into\n"
      "the computed phi (restart values, rates and the prescribed angles);\n"
      "columns phi_computed_sdK per segment and phi_err_sd; header: the\n"
      "fraction within 2 combined sd, a chi-square per segment with its\n"
      "p-value, and the verdict\n"
      "  --propagate P       mc (default): Monte Carlo over the posterior |\n"
      "                      sensitivity: CVODES forward sensitivities,\n"
      "                      linearized (no chi-square) | none\n"
      "  --draws N           Monte Carlo draws (default 200)\n"
      "  --seed S            their seed (default 1)\n"
      "  --threads N         threads for the draws (default: one per CPU;\n"
      "                      the output does not depend on N)\n"
      "  -o, --out FILE      output: time, phi (measured), phi_sd, per\n"
      "                      segment phi_cK and phi_computed_sdK, phi_err,\n"
      "                      phi_err_sd; statistics per segment and the\n"
      "                      verdict in the header\n"
      "  -v, --verbose       progress on stderr\n"
      "  -h, --help          this text;  --version  the version\n",
      fp);
}

enum {
  OPT_MODEL,
  OPT_FRICTION,
  OPT_COULOMB,
  OPT_RESTART,
  OPT_RESTART_EVERY,
  OPT_RUN_TO_END,
  OPT_RTOL,
  OPT_ATOL,
  OPT_MAX_STEP,
  OPT_MAX_LAG,
  OPT_OUT,
  OPT_PROPAGATE,
  OPT_DRAWS,
  OPT_SEED,
  OPT_THREADS
};
static const kip_cli_opt cli_options[] = {
    {"--model", 0, 1, OPT_MODEL},
    {"--friction", 0, 1, OPT_FRICTION},
    {"--coulomb", 0, 1, OPT_COULOMB},
    {"--restart", 0, 1, OPT_RESTART},
    {"--restart-every", 0, 1, OPT_RESTART_EVERY},
    {"--run-to-end", 0, 0, OPT_RUN_TO_END},
    {"--rtol", 0, 1, OPT_RTOL},
    {"--atol", 0, 1, OPT_ATOL},
    {"--max-step", 0, 1, OPT_MAX_STEP},
    {"--max-lag", 0, 1, OPT_MAX_LAG},
    {"--out", 'o', 1, OPT_OUT},
    {"--propagate", 0, 1, OPT_PROPAGATE},
    {"--draws", 0, 1, OPT_DRAWS},
    {"--seed", 0, 1, OPT_SEED},
    {"--threads", 0, 1, OPT_THREADS},
    {NULL, 0, 0, 0}};

/* friction: 0 none, 1 the thesis's 1 ft-lb, 2 --coulomb's value. */
static int parse_one(const kip_cli *c, int id, options *o, int *friction) {
  const char *opt = c->opt, *v = c->value;
  static const char *const kinds[] = {"none", "coulomb", NULL};
  switch (id) {
  case OPT_MODEL: o->model = v; return KIP_OK;
  case OPT_FRICTION: return kip_cli_choice(opt, v, kinds, friction);
  case OPT_COULOMB: *friction = 2; return kip_cli_double(opt, v, &o->coulomb);
  case OPT_RESTART:
    return kip_cli_doubles(opt, v, o->restarts, MAX_SEGMENTS, &o->nrestarts);
  case OPT_RESTART_EVERY: return kip_cli_double(opt, v, &o->restart_every);
  case OPT_RUN_TO_END: o->run_to_end = 1; return KIP_OK;
  case OPT_RTOL: return kip_cli_double(opt, v, &o->ode.rtol);
  case OPT_ATOL: return kip_cli_double(opt, v, &o->ode.atol);
  case OPT_MAX_STEP: return kip_cli_double(opt, v, &o->ode.max_step);
  case OPT_MAX_LAG: return kip_cli_double(opt, v, &o->max_lag);
  case OPT_OUT: o->out = v; return KIP_OK;
  case OPT_PROPAGATE: {
    static const char *const ways[] = {"mc", "sensitivity", "none", NULL};
    return kip_cli_choice(opt, v, ways, &o->propagate);
  }
  case OPT_DRAWS: return kip_cli_int(opt, v, 10, 1000000, &o->draws);
  case OPT_SEED: {
    long sd = 0;
    int st = kip_cli_long(opt, v, 0, 2147483647L, &sd);
    o->seed = (unsigned long)sd;
    return st;
  }
  case OPT_THREADS: return kip_cli_int(opt, v, 1, 64, &o->threads);
  case KIP_CLI_OPERAND:
    if (o->in)
      return kip_cli_extra_operand(c, v);
    o->in = v;
    return KIP_OK;
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

static int parse_args(int argc, char **argv, options *o) {
  *o = (options){.model = kip_cli_data("subject.ini"),
                 .ode = {KIP_ODE_ADAMS, 1e-8, 1e-8, 0, 500000},
                 .max_lag = 0.2,
                 .draws = 200,
                 .seed = 1,
                 .argc = argc,
                 .argv = argv};
  int st = KIP_OK, friction = 0;
  kip_cli c;
  kip_cli_init(&c, prog, cli_options, usage, argc, argv, 1);
  for (int id; !st && (id = kip_cli_next(&c)) != KIP_CLI_END;)
    st = parse_one(&c, id, o, &friction);
  if (st)
    return st;
  if (friction == 1)
    o->coulomb = 1.0 * KIP_FTLB;
  if (!o->in || !o->out)
    return kip_error(KIP_EUSAGE,
                     "one input series and -o are required "
                     "(try '%s --help')",
                     prog);
  if (o->ode.rtol <= 0 || o->ode.atol <= 0 || o->ode.max_step < 0 ||
      o->restart_every < 0 || o->coulomb < 0 || o->max_lag < 0)
    return kip_error(KIP_EUSAGE, "tolerances, steps, lags and friction "
                                 "must be positive");
  if (o->nrestarts && o->restart_every > 0)
    return kip_error(KIP_EUSAGE, "use --restart or --restart-every, not both");
  return KIP_OK;
}

static int column(const kip_sto *s, const char *path, const char *name,
                  double **out) {
  int j = kip_sto_col(s, name);
  if (j < 0)
    return kip_error(KIP_EINPUT,
                     "%s: no column '%s' (kip-validate needs phi, theta, "
                     "theta_dot, psi, psi_dot, as kip-smooth writes them)",
                     path, name);
  if (!(*out = malloc(sizeof(double) * s->nrows)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t i = 0; i < s->nrows; i++) {
    (*out)[i] = kip_sto_at(s, i, j);
    if (isnan((*out)[i]))
      return kip_error(KIP_EINPUT,
                       "%s: row %zu (t = %.4f s): %s is nan; fill gaps by "
                       "smoothing (kip-smooth bridges those up to its "
                       "--max-gap, 0.1 s by default)",
                       path, i + 1, kip_sto_at(s, i, 0), name);
  }
  return KIP_OK;
}

static void series_free(series *d) {
  free(d->t);
  free(d->phi);
  free(d->phi_dot);
  free(d->theta);
  free(d->theta_dot);
  free(d->psi);
  free(d->psi_dot);
  for (int q = 0; q < 6; q++)
    free(d->sd[q]);
}

/* phi' by central differences (one-sided at the ends): only to start p when
 * the series has no phi_dot, as the thesis did (Section 2.3). */
static void difference_phi(series *d) {
  for (size_t i = 0; i < d->n; i++) {
    size_t a = i ? i - 1 : 0, b = i + 1 < d->n ? i + 1 : i;
    d->phi_dot[i] = (d->phi[b] - d->phi[a]) / (d->t[b] - d->t[a]);
  }
}

/* The sd columns, all six or none (which one is missing is recorded for
 * the header); each sd positive and finite.  The smoother's half order
 * from the header (kip-smooth's half_order=), 3 when absent. */
static int read_sd(const kip_sto *s, const char *path, series *d) {
  d->have_sd = 1;
  for (int q = 0; q < 6 && d->have_sd; q++)
    if (kip_sto_col(s, sd_names[q]) < 0) {
      d->have_sd = 0;
      d->missing_sd = sd_names[q];
    }
  for (int q = 0; q < 6 && d->have_sd; q++) {
    int st = column(s, path, sd_names[q], &d->sd[q]);
    if (st)
      return st;
    for (size_t i = 0; i < d->n; i++)
      if (!(d->sd[q][i] > 0.0 && isfinite(d->sd[q][i])))
        return kip_error(KIP_EINPUT,
                         "%s: row %zu (t = %.4f s): column '%s' is %g: an sd "
                         "must be positive",
                         path, i + 1, d->t[i], sd_names[q], d->sd[q][i]);
  }
  const char *m = kip_sto_meta(s, "half_order");
  d->half_order = m ? atoi(m) : 3;
  if (d->half_order < 2 || d->half_order > 3)
    return kip_error(KIP_EINPUT,
                     "%s: half_order=%s: the error model knows the cubic (2) "
                     "and quintic (3) splines",
                     path, m);
  return KIP_OK;
}

static int read_series(const char *path, series *d) {
  kip_sto s;
  memset(d, 0, sizeof *d);
  int st = kip_sto_read(path, &s);
  if (st)
    return st;
  d->n = s.nrows;
  if (d->n < 4)
    st = kip_error(KIP_EINPUT, "%s: %zu rows; at least 4 are needed", path,
                   d->n);
  if (!st && !(st = column(&s, path, "time", &d->t)) &&
      !(st = column(&s, path, "phi", &d->phi)) &&
      !(st = column(&s, path, "theta", &d->theta)) &&
      !(st = column(&s, path, "theta_dot", &d->theta_dot)) &&
      !(st = column(&s, path, "psi", &d->psi)) &&
      !(st = column(&s, path, "psi_dot", &d->psi_dot))) {
    d->have_phi_dot = kip_sto_col(&s, "phi_dot") >= 0;
    if (d->have_phi_dot)
      st = column(&s, path, "phi_dot", &d->phi_dot);
    else if (!(d->phi_dot = malloc(sizeof(double) * d->n)))
      st = kip_error(KIP_ESYSTEM, "out of memory");
    else
      difference_phi(d);
  }
  if (!st)
    st = read_sd(&s, path, d);
  kip_sto_free(&s);
  return st;
}

/* Segment starts as sample indices: the first sample, then the first
 * sample at or after each restart time. */
static int segment_starts(const options *o, const series *d, size_t *start) {
  double times[MAX_SEGMENTS];
  int nt = 0;
  if (o->restart_every > 0) {
    for (double x = d->t[0]; x < d->t[d->n - 1] && nt < MAX_SEGMENTS;
         x += o->restart_every)
      times[nt++] = x;
  } else {
    memcpy(times, o->restarts, sizeof(double) * o->nrestarts);
    nt = o->nrestarts;
  }
  int ns = 0;
  start[ns++] = 0;
  for (int k = 0; k < nt; k++) {
    size_t i = 0;
    while (i < d->n && d->t[i] < times[k] - 1e-9)
      i++;
    if (i >= d->n - 1)
      return kip_error(KIP_EUSAGE,
                       "--restart %g: at or after the last "
                       "sample (t = %g)",
                       times[k], d->t[d->n - 1]);
    if (k && times[k] <= times[k - 1])
      return kip_error(KIP_EUSAGE, "--restart: times must increase");
    if (i > start[ns - 1] && ns < MAX_SEGMENTS)
      start[ns++] = i;
  }
  return ns;
}

typedef struct result {
  int nseg;
  size_t start[MAX_SEGMENTS], end[MAX_SEGMENTS];
  double *computed[MAX_SEGMENTS]; /* nan outside the segment */
  agreement agree[MAX_SEGMENTS];
  double rms_all, max_all;
  long steps;
  /* the measurement's uncertainty, when propagated */
  int propagated;
  double omega[3]; /* the error processes' cutoffs, rad/s */
  propagate_output prop;
  judgement judge[MAX_SEGMENTS];
  double within2_all; /* over phi_err's samples, restarts left out */
  size_t n_judged;
  int threads;
} result;

static int run_segments(const options *o, series *d, const kip_consts *c,
                        result *r) {
  verification v = {.c = c, .coulomb = o->coulomb, .friction_rate_eps = 0.01};
  kip_hermite_init(&v.theta, d->t, d->theta, d->theta_dot, d->n);
  kip_hermite_init(&v.psi, d->t, d->psi, d->psi_dot, d->n);
  int ns = segment_starts(o, d, r->start);
  if (ns < 0)
    return -ns;
  r->nseg = ns;
  for (int k = 0; k < ns; k++) {
    size_t i0 = r->start[k];
    size_t i1 = (o->run_to_end || k + 1 == ns) ? d->n - 1 : r->start[k + 1];
    r->end[k] = i1;
    if (!(r->computed[k] = malloc(sizeof(double) * d->n)))
      return kip_error(KIP_ESYSTEM, "out of memory");
    for (size_t i = 0; i < d->n; i++)
      r->computed[k][i] = NAN;
    double p0 = verification_momentum(&v, d->t[i0], d->phi[i0], d->phi_dot[i0]);
    long steps = 0;
    int st = verification_segment(&v, &o->ode, d->t, i0, i1, d->phi[i0], p0,
                                  r->computed[k], &steps);
    if (st)
      return kip_error(st, "%s: segment %d (from t = %.4f s): %s", o->in, k + 1,
                       d->t[i0], kip_error_message());
    r->steps += steps;
    agreement_measure(d->t, d->phi, d->phi_dot, d->n, r->computed[k], i0, i1,
                      o->max_lag, &r->agree[k]);
    kip_progress("%s: segment %d: t = %.3f..%.3f s, RMS %.4f rad, lag %+.4f s",
                 prog, k + 1, d->t[i0], d->t[i1], r->agree[k].rms,
                 r->agree[k].lag);
  }
  return KIP_OK;
}

/* The smoothed series' error carried into the computed phi
 * (propagate.h), then judged per segment (judge.h). */
static int run_uncertainty(const options *o, const series *d,
                           const kip_consts *c, result *r) {
  unc_process proc[3];
  memset(proc, 0, sizeof proc);
  const double *val[3] = {d->phi, d->theta, d->psi};
  const double *rate[3] = {d->phi_dot, d->theta_dot, d->psi_dot};
  const double *sv[3] = {d->sd[0], d->sd[2], d->sd[4]};
  const double *sr[3] = {d->sd[1], d->sd[3], d->sd[5]};
  static const char *const angle[3] = {"phi", "theta", "psi"};
  int st = KIP_OK;
  for (int a = 0; a < 3 && !st; a++) {
    r->omega[a] = unc_omega_from_sd(d->half_order, sv[a], sr[a], d->n, 10);
    if (!(r->omega[a] > 0.0))
      st = kip_error(KIP_EINPUT,
                     "%s: the sds of %s and its rate give no time scale for "
                     "the error",
                     o->in, angle[a]);
    else
      st = unc_process_init(&proc[a], d->half_order, r->omega[a], d->t, d->n);
  }
  propagate_input in = {.n = d->n,
                        .t = d->t,
                        .c = c,
                        .coulomb = o->coulomb,
                        .friction_rate_eps = 0.01,
                        .ode = &o->ode,
                        .nseg = r->nseg,
                        .start = r->start,
                        .end = r->end,
                        .proc = proc};
  for (int a = 0; a < 3; a++) {
    in.val[a] = val[a];
    in.rate[a] = rate[a];
    in.sd_val[a] = sv[a];
    in.sd_rate[a] = sr[a];
  }
  if (!st)
    st = propagate_output_alloc(&r->prop, r->nseg, d->n);
  long cpus = sysconf(_SC_NPROCESSORS_ONLN);
  r->threads = o->threads > 0 ? o->threads : (int)(cpus > 0 ? cpus : 1);
  if (!st && o->propagate == PROPAGATE_MC)
    st =
        propagate_mc(&in, o->draws, o->seed, r->threads, r->computed, &r->prop);
  else if (!st)
    st = propagate_sensitivity(&in, &r->prop);
  for (int k = 0; k < r->nseg && !st; k++) {
    size_t i0 = r->start[k], L = r->end[k] - i0 + 1;
    double *err = malloc(L * sizeof *err);
    if (!err) {
      st = kip_error(KIP_ESYSTEM, "out of memory");
      break;
    }
    for (size_t i = 0; i < L; i++)
      err[i] = r->computed[k][i0 + i] - d->phi[i0 + i];
    st = judge_segment(err, r->prop.err_sd[k] + i0,
                       o->propagate == PROPAGATE_MC ? r->prop.err_draws[k]
                                                    : NULL,
                       r->prop.draws, L, &r->judge[k]);
    free(err);
  }
  for (int a = 0; a < 3; a++)
    unc_process_free(&proc[a]);
  if (st)
    return kip_error(st, "%s: propagating the uncertainty: %s", o->in,
                     kip_error_message());
  r->propagated = 1;
  return KIP_OK;
}

/* The computed phi that applies at sample i: the latest restart before it. */
static int current_segment(const result *r, size_t i) {
  int k = r->nseg - 1;
  while (k > 0 && r->start[k] > i)
    k--;
  return k;
}

static int write_header(kip_sto *s, const options *o, const series *d,
                        const result *r, const kip_consts *c) {
  int st = kip_sto_set_meta(s, "source", "%s", o->in);
  if (!st)
    st = kip_sto_set_meta(s, "command", "%s",
                          kip_cli_command_line(o->argc, o->argv));
  if (!st)
    st = kip_sto_set_meta(s, "model_file", "%s", o->model);
  if (!st)
    st = kip_sto_set_meta(s, "model",
                          "verification model (Hamilton's equations for phi, "
                          "p), theta and psi prescribed");
  if (!st)
    st = kip_sto_set_meta(
        s, "interpolation",
        "cubic Hermite of theta, psi from their values and rates");
  if (!st)
    st = kip_sto_set_meta(s, "p_initial", "%s",
                          d->have_phi_dot ? "from the phi_dot column"
                                          : "from a central difference of phi");
  if (!st)
    st = kip_sto_set_meta(
        s, "friction",
        o->coulomb > 0 ? "coulomb C=%g N m (sign smoothed over 0.01 rad/s)"
                       : "none",
        o->coulomb);
  if (!st)
    st = kip_sto_set_meta(s, "integrator",
                          "CVODES Adams rtol=%g atol=%g max_step=%g, %ld steps",
                          o->ode.rtol, o->ode.atol, o->ode.max_step, r->steps);
  if (!st)
    st = kip_sto_set_meta(s, "segments", "%d", r->nseg);
  if (!st)
    st = kip_sto_set_meta(s, "run_to_end", "%s", o->run_to_end ? "yes" : "no");
  for (int k = 0; k < r->nseg && !st; k++) {
    char key[32];
    const agreement *a = &r->agree[k];
    snprintf(key, sizeof key, "seg%d", k + 1);
    st = kip_sto_set_meta(s, key,
                          "start=%.6f end=%.6f rms=%.6g max=%.6g lag=%.6f "
                          "rms_at_lag=%.6g",
                          d->t[r->start[k]], d->t[r->end[k]], a->rms,
                          a->max_abs, a->lag, a->rms_at_lag);
  }
  if (!st)
    st = kip_sto_set_meta(s, "rms_all", "%.6g", r->rms_all);
  if (!st)
    st = kip_sto_set_meta(s, "max_all", "%.6g", r->max_all);
  if (!st)
    st = kip_sto_set_meta(s, "units", "time s; angles rad");
  if (!st)
    st = kip_cli_record_consts(s, c);
  return st;
}

/* The verdict line: whether the model agrees with the film within the
 * measurement's uncertainty (judge.h). */
static void verdict_text(const series *d, const result *r, char *buf,
                         size_t len) {
  if (!r->propagated) {
    snprintf(buf, len,
             "not judged: %s (kip-smooth's sd columns carry the "
             "measurement's uncertainty)",
             !d->have_sd ? "the series has no measurement sd"
                         : "--propagate none");
    return;
  }
  /* the lowest p of every segment's two tests, and which test */
  int worst = -1, worst_within = 0, chi = 0;
  double alpha = JUDGE_ALPHA / (2 * r->nseg), pmin = INFINITY;
  for (int k = 0; k < r->nseg; k++) {
    const judgement *j = &r->judge[k];
    if (isnan(j->p))
      continue;
    chi = 1;
    if (j->p < pmin)
      pmin = j->p, worst = k, worst_within = 0;
    if (j->p_within2 < pmin)
      pmin = j->p_within2, worst = k, worst_within = 1;
  }
  if (!chi) {
    snprintf(buf, len,
             "%s (%.0f %% of the samples within 2 combined sd; no "
             "chi-square without the Monte Carlo draws)",
             r->within2_all >= 0.9
                 ? "the model agrees with the digitized motion within "
                   "the measurement's uncertainty by the "
                   "2 sd test alone"
                 : "the model does not agree with the "
                   "digitized motion within the measurement's "
                   "uncertainty (2 sd test)",
             100 * r->within2_all);
    return;
  }
  const judgement *w = &r->judge[worst];
  if (pmin >= alpha)
    snprintf(
        buf, len,
        "the model agrees with the digitized motion within the measurement's "
        "uncertainty: every segment's chi-square p and within-2-sd p "
        ">= %.3g (the lowest %.3g, segment %d's %s), %.0f %% of the "
        "samples within 2 combined sd",
        alpha, pmin, worst + 1, worst_within ? "within-2-sd" : "chi-square",
        100 * r->within2_all);
  else if (worst_within)
    snprintf(buf, len,
             "the model does not agree with the digitized motion within the "
             "measurement's uncertainty: segment %d has %.0f %% of its "
             "samples within 2 combined sd, and of the Monte Carlo draws of "
             "the model's own motion a share p = %.3g < %.3g has as few "
             "(its chi-square %.4g on %d dof, p = %.3g); %.0f %% of all the "
             "samples within 2 combined sd",
             worst + 1, 100 * w->within2, w->p_within2, alpha, w->chi2, w->dof,
             w->p, 100 * r->within2_all);
  else
    snprintf(buf, len,
             "the model does not agree with the digitized motion within the "
             "measurement's uncertainty: segment %d chi-square %.4g on %d "
             "dof, p = %.3g < %.3g; %.0f %% of the samples within 2 combined "
             "sd",
             worst + 1, w->chi2, w->dof, w->p, alpha, 100 * r->within2_all);
}

static int write_uncertainty_header(kip_sto *s, const options *o,
                                    const series *d, const result *r) {
  int st;
  if (!r->propagated) {
    st = kip_sto_set_meta(
        s, "uncertainty", "none: %s",
        !d->have_sd ? "no sd columns in the series (kip-smooth writes them)"
                    : "--propagate none");
    if (!st && !d->have_sd)
      st = kip_sto_set_meta(s, "uncertainty_missing", "%s", d->missing_sd);
  } else {
    st = kip_sto_set_meta(
        s, "uncertainty",
        "the smoothed series' error carried into the computed phi: per angle "
        "a stationary Gaussian process of the spline's posterior spectrum "
        "1/(1+(f/fc)^%d) scaled sample by sample to the series' value and "
        "rate sd (angles independent), perturbing the restarts' phi and "
        "momentum and the prescribed theta, psi and rates",
        2 * d->half_order);
    if (!st)
      st = kip_sto_set_meta(s, "error_cutoff_hz",
                            "phi %.4g theta %.4g psi %.4g (from each angle's "
                            "median rate/value sd ratio)",
                            r->omega[0] / (2 * M_PI), r->omega[1] / (2 * M_PI),
                            r->omega[2] / (2 * M_PI));
    if (!st && o->propagate == PROPAGATE_MC)
      st = kip_sto_set_meta(s, "propagation",
                            "monte carlo: %d draws, seed %lu (each draw its "
                            "own generator; the output does not depend on "
                            "the threads)",
                            o->draws, o->seed);
    else if (!st)
      st = kip_sto_set_meta(s, "propagation",
                            "CVODES forward sensitivities to the "
                            "perturbations at every sample of a segment "
                            "(linearized)");
    if (!st)
      st = kip_sto_set_meta(
          s, "judged",
          "within_2sd: samples where |phi_err| <= 2 phi_err_sd (restarts "
          "left out); chi2 of the differences against their Monte Carlo "
          "covariance at up to %d samples, on its principal components above "
          "%g of the largest and at most one per %d draws (dof); p from "
          "Hotelling's T^2 for a covariance estimated from the draws (a "
          "chi-square for many); p_within_2sd: the share of the draws "
          "(the measured difference counted among them) at most as often "
          "within 2 sd as the measured one; agreement: every segment's two "
          "p >= %g / (2 segments)",
          JUDGE_POINTS, JUDGE_EIG_REL, JUDGE_DRAWS_PER_DOF, JUDGE_ALPHA);
    for (int k = 0; k < r->nseg && !st; k++) {
      char key[32];
      const judgement *j = &r->judge[k];
      snprintf(key, sizeof key, "seg%d_judged", k + 1);
      st = kip_sto_set_meta(s, key,
                            "chi2=%.6g dof=%d p=%.4g within_2sd=%.4f "
                            "p_within_2sd=%.4g n=%zu",
                            j->chi2, j->dof, j->p, j->within2, j->p_within2,
                            j->n);
    }
    if (!st)
      st = kip_sto_set_meta(s, "within_2sd", "%.4f of %zu samples",
                            r->within2_all, r->n_judged);
  }
  char v[1024];
  verdict_text(d, r, v, sizeof v);
  if (!st)
    st = kip_sto_set_meta(s, "verdict", "%s", v);
  return st;
}

static int write_output(const options *o, const series *d, result *r,
                        const kip_consts *c) {
  size_t ncols = 5 + 2 * (size_t)r->nseg;
  char **names = calloc(ncols, sizeof *names);
  double *row = malloc(sizeof(double) * ncols);
  kip_sto s = {0};
  int st = (!names || !row) ? kip_error(KIP_ESYSTEM, "out of memory") : 0;
  for (size_t j = 0; !st && j < ncols; j++) {
    char buf[48];
    if (j == 0)
      strcpy(buf, "time");
    else if (j == 1)
      strcpy(buf, "phi");
    else if (j == 2)
      strcpy(buf, "phi_sd");
    else if (j + 2 == ncols)
      strcpy(buf, "phi_err");
    else if (j + 1 == ncols)
      strcpy(buf, "phi_err_sd");
    else if ((j - 3) % 2 == 0)
      snprintf(buf, sizeof buf, "phi_c%zu", (j - 3) / 2 + 1);
    else
      snprintf(buf, sizeof buf, "phi_computed_sd%zu", (j - 3) / 2 + 1);
    if (!(names[j] = strdup(buf)))
      st = kip_error(KIP_ESYSTEM, "out of memory");
  }
  if (!st)
    st = kip_sto_init(&s, "validate", ncols, (const char *const *)names);
  double sum = 0;
  size_t in2 = 0;
  r->max_all = 0;
  r->n_judged = 0;
  for (size_t i = 0; !st && i < d->n; i++) {
    int k = current_segment(r, i);
    row[0] = d->t[i];
    row[1] = d->phi[i];
    row[2] = d->have_sd ? d->sd[0][i] : NAN;
    for (int q = 0; q < r->nseg; q++) {
      row[3 + 2 * q] = r->computed[q][i];
      row[4 + 2 * q] = r->propagated ? r->prop.comp_sd[q][i] : NAN;
    }
    double e = r->computed[k][i] - d->phi[i];
    double esd = r->propagated ? r->prop.err_sd[k][i] : NAN;
    row[ncols - 2] = e;
    row[ncols - 1] = esd;
    sum += e * e;
    r->max_all = fmax(r->max_all, fabs(e));
    if (r->propagated && i != r->start[k] && esd > 0.0) {
      r->n_judged++;
      in2 += fabs(e) <= 2.0 * esd;
    }
    st = kip_sto_append_row(&s, row);
  }
  r->rms_all = sqrt(sum / d->n);
  r->within2_all = r->n_judged ? (double)in2 / (double)r->n_judged : NAN;
  if (!st)
    st = write_header(&s, o, d, r, c);
  if (!st)
    st = write_uncertainty_header(&s, o, d, r);
  if (!st)
    st = kip_sto_write(o->out, &s);
  for (size_t j = 0; names && j < ncols; j++)
    free(names[j]);
  free(names);
  free(row);
  kip_sto_free(&s);
  return st;
}

int main(int argc, char **argv) {
  if (argc > 1 && strcmp(argv[1], "torques") == 0)
    return validate_torques_main(argc, argv);
  options o;
  int st = parse_args(argc, argv, &o);
  if (st)
    kip_die(prog, st);
  kip_model m;
  kip_links L;
  series d;
  if ((st = kip_cli_load_model(o.model, NULL, NULL, 0, &m, NULL, &L)) ||
      (st = read_series(o.in, &d)))
    kip_die(prog, st);
  clock_t t0 = clock();
  result r = {0};
  st = run_segments(&o, &d, &m.c, &r);
  if (!st && d.have_sd && o.propagate != PROPAGATE_NONE)
    st = run_uncertainty(&o, &d, &m.c, &r);
  if (!st)
    st = write_output(&o, &d, &r, &m.c);
  propagate_output_free(&r.prop, r.nseg);
  for (int k = 0; k < r.nseg; k++)
    free(r.computed[k]);
  series_free(&d);
  if (st)
    kip_die(prog, st);
  kip_progress("%s: %d segment(s), RMS %.4f rad, max %.4f rad, %.2f s", prog,
               r.nseg, r.rms_all, r.max_all,
               (double)(clock() - t0) / CLOCKS_PER_SEC);
  return 0;
}

/* kip-validate: test the three-link model against a measured motion with
 * the verification model of the thesis (Section 2.3): theta and psi are
 * prescribed from the smoothed film, phi is computed and compared with the
 * measured phi, restarting from the measurement at chosen points. */
#include "agreement.h"
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_units.h"
#include "verification.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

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
  int argc;
  char **argv;
} options;

typedef struct series {
  size_t n;
  double *t, *phi, *phi_dot, *theta, *theta_dot, *psi, *psi_dot;
  int have_phi_dot;
} series;

static void usage(FILE *fp) {
  fputs(
      "Usage: kip-validate SMOOTHED.sto -o VALIDATE.sto [options]\n"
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
      "  -o, --out FILE      output: time, phi (measured), phi_c1..phi_cK\n"
      "                      (one per segment), phi_err; statistics per\n"
      "                      segment in the header\n"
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
  OPT_OUT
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
                       "smoothing (kip-smooth) first",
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
}

/* phi' by central differences (one-sided at the ends): only to start p when
 * the series has no phi_dot, as the thesis did (Section 2.3). */
static void difference_phi(series *d) {
  for (size_t i = 0; i < d->n; i++) {
    size_t a = i ? i - 1 : 0, b = i + 1 < d->n ? i + 1 : i;
    d->phi_dot[i] = (d->phi[b] - d->phi[a]) / (d->t[b] - d->t[a]);
  }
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

/* The computed phi that applies at sample i: the latest restart before it. */
static double current_computed(const result *r, size_t i) {
  int k = r->nseg - 1;
  while (k > 0 && r->start[k] > i)
    k--;
  return r->computed[k][i];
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

static int write_output(const options *o, const series *d, result *r,
                        const kip_consts *c) {
  size_t ncols = 3 + r->nseg;
  char **names = calloc(ncols, sizeof *names);
  double *row = malloc(sizeof(double) * ncols);
  kip_sto s = {0};
  int st = (!names || !row) ? kip_error(KIP_ESYSTEM, "out of memory") : 0;
  for (size_t j = 0; !st && j < ncols; j++) {
    char buf[32];
    if (j == 0)
      strcpy(buf, "time");
    else if (j == 1)
      strcpy(buf, "phi");
    else if (j + 1 == ncols)
      strcpy(buf, "phi_err");
    else
      snprintf(buf, sizeof buf, "phi_c%zu", j - 1);
    if (!(names[j] = strdup(buf)))
      st = kip_error(KIP_ESYSTEM, "out of memory");
  }
  if (!st)
    st = kip_sto_init(&s, "validate", ncols, (const char *const *)names);
  double sum = 0;
  r->max_all = 0;
  for (size_t i = 0; !st && i < d->n; i++) {
    row[0] = d->t[i];
    row[1] = d->phi[i];
    for (int k = 0; k < r->nseg; k++)
      row[2 + k] = r->computed[k][i];
    double e = current_computed(r, i) - d->phi[i];
    row[ncols - 1] = e;
    sum += e * e;
    r->max_all = fmax(r->max_all, fabs(e));
    st = kip_sto_append_row(&s, row);
  }
  r->rms_all = sqrt(sum / d->n);
  if (!st)
    st = write_header(&s, o, d, r, c);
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
  if (!st)
    st = write_output(&o, &d, &r, &m.c);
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

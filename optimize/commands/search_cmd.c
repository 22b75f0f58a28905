/* kip-optimize search: find a bang-bang torque program whose motion ends
 * near Table 1's final state, for the sample kip-up (docs/model.md §2.3).
 *
 * The family (signs as in docs/model.md §3.1): shoulder at level a until
 * ts, then at its upper limit; hip at its upper limit until th1, at level b
 * until th2, then at its lower limit.  A coarse grid over (a, ts, th1, b,
 * th2) is followed by a Nelder-Mead polish (GSL) of the best few grid
 * points.  The distance to the final state is minimized over the end time
 * as well. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_outfile.h"
#include "kip_simulate.h"
#include "kip_units.h"
#include "optimize_cmds.h"
#include "problem/ocp.h"

#include <gsl/gsl_multimin.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

static const char *prog = "kip-optimize search";

enum { NPAR = 5 };
#define T_FIRST 1.2     /* s: earliest end time considered */
#define T_LAST 3.0      /* s: latest */
#define T_STEP 0.002    /* s: end-time resolution (the 500 Hz sample rate) */
#define RATE_WEIGHT 0.1 /* 1 rad/s of rate error counts as 0.1 rad */

typedef struct {
  double ramp;         /* s: activation time of the performer */
  double stop_penalty; /* per rad of the deepest joint-stop penetration */
  double stop_reach;   /* rad: penetration a stop's torque bound allows */
  const kip_model *m;
  const kip_limits *lim;
  double X0[KIP_NX], Xf[KIP_NX];
  int ntimes;
  double *times;
  double (*states)[KIP_NX];
  long evaluations;
} search_ctx;

static void make_program(const double *q, kip_program *p) {
  double a = q[0], ts = q[1], th1 = q[2], b = q[3], th2 = q[4];
  memset(p, 0, sizeof *p);
  p->npieces[0] = 2;
  p->start[0][1] = ts;
  p->level[0][0] = a;
  p->level[0][1] = 1;
  int k = 0;
  if (th1 > 0) {
    p->level[1][k++] = 1;
    p->start[1][k] = th1;
  }
  p->level[1][k++] = b;
  p->start[1][k] = th2;
  p->level[1][k++] = 0;
  p->npieces[1] = k;
}

static int params_valid(const double *q) {
  return q[0] >= 0 && q[0] <= 1 && q[3] >= 0 && q[3] <= 1 && q[1] > 0 &&
         q[1] < T_LAST && q[2] >= 0 && q[2] < q[4] && q[4] < T_LAST;
}

static double state_distance(const double *X, const double *Xf) {
  double s = 0;
  for (int i = 0; i < KIP_NX; i++) {
    double w = (i % 2) ? RATE_WEIGHT : 1, d = w * (X[i] - Xf[i]);
    s += d * d;
  }
  return sqrt(s);
}

/* Distance at the best end time; *t_best receives that time. */
static double program_distance(search_ctx *c, const double *q, double *t_best) {
  c->evaluations++;
  if (!params_valid(q) || (q[2] > 0 && q[2] <= c->ramp) ||
      q[4] - q[2] <= c->ramp)
    return 1e6;
  kip_program p;
  make_program(q, &p);
  p.ramp = c->ramp;
  if (kip_simulate_states(c->m, c->lim, &p, c->X0, 1e-7, 1e-7, c->ntimes,
                          c->times, c->states))
    return 1e6; /* a program the integrator cannot follow is no candidate */
  /* A gymnast does not slam his joints into their stops: the deepest
   * penetration before the end time is penalized, so the sample motion
   * stays in the joints' range. */
  double best = INFINITY, deepest = 0;
  const kip_stops *sp = &c->m->stops;
  for (int k = 0; k < c->ntimes; k++) {
    const double *X = c->states[k];
    double pen[KIP_NSTOPS];
    kip_stop_penetration(sp, X, pen);
    for (int s = 0; s < KIP_NSTOPS; s++)
      deepest = fmax(deepest, pen[s]);
    if (c->times[k] < T_FIRST)
      continue;
    /* A motion past the stop-torque bound is no candidate: its excess
     * weighs as much as ten times the distance it could buy. */
    double d = state_distance(X, c->Xf) + c->stop_penalty * deepest +
               10 * fmax(0, deepest - c->stop_reach);
    if (d < best) {
      best = d;
      if (t_best)
        *t_best = c->times[k];
    }
  }
  return best;
}

static double nm_cost(const gsl_vector *v, void *arg) {
  double q[NPAR];
  for (int i = 0; i < NPAR; i++)
    q[i] = gsl_vector_get(v, i);
  return program_distance(arg, q, NULL);
}

static double polish(search_ctx *c, double *q) {
  gsl_multimin_function fn = {nm_cost, NPAR, c};
  gsl_vector *x = gsl_vector_alloc(NPAR), *step = gsl_vector_alloc(NPAR);
  const double steps[NPAR] = {0.1, 0.05, 0.05, 0.1, 0.05};
  for (int i = 0; i < NPAR; i++) {
    gsl_vector_set(x, i, q[i]);
    gsl_vector_set(step, i, steps[i]);
  }
  gsl_multimin_fminimizer *s =
      gsl_multimin_fminimizer_alloc(gsl_multimin_fminimizer_nmsimplex2, NPAR);
  gsl_multimin_fminimizer_set(s, &fn, x, step);
  for (int it = 0; it < 300; it++) {
    if (gsl_multimin_fminimizer_iterate(s))
      break;
    if (gsl_multimin_test_size(gsl_multimin_fminimizer_size(s), 1e-4) ==
        GSL_SUCCESS)
      break;
  }
  for (int i = 0; i < NPAR; i++)
    q[i] = gsl_vector_get(s->x, i);
  double f = s->fval;
  gsl_multimin_fminimizer_free(s);
  gsl_vector_free(x);
  gsl_vector_free(step);
  return f;
}

typedef struct {
  double d, q[NPAR];
} candidate;

static int by_distance(const void *a, const void *b) {
  double x = ((const candidate *)a)->d, y = ((const candidate *)b)->d;
  return (x > y) - (x < y);
}

static int grid_search(search_ctx *c, candidate *best, int nbest) {
  static const double A[] = {0, 0.25, 0.5, 0.75, 1};
  static const double TH1[] = {0, 0.1, 0.2, 0.3};
  int total = 5 * 13 * 4 * 5 * 13, done = 0;
  for (int k = 0; k < nbest; k++)
    best[k].d = INFINITY;
  for (int ia = 0; ia < 5; ia++)
    for (int its = 0; its < 13; its++)
      for (int i1 = 0; i1 < 4; i1++)
        for (int ib = 0; ib < 5; ib++)
          for (int i2 = 0; i2 < 13; i2++) {
            double q[NPAR] = {A[ia], 0.2 + 0.1 * its, TH1[i1], A[ib],
                              0.6 + 0.1 * i2};
            double d = program_distance(c, q, NULL);
            if (d < best[nbest - 1].d) {
              best[nbest - 1].d = d;
              memcpy(best[nbest - 1].q, q, sizeof q);
              qsort(best, nbest, sizeof *best, by_distance);
            }
            if (++done % (total / 10) == 0)
              kip_progress("%s: grid %d%%, best distance %.3f", prog,
                           100 * done / total, best[0].d);
          }
  return total;
}

static void write_list(FILE *fp, const char *key, const double *v, int n) {
  fprintf(fp, "%s = ", key);
  for (int k = 0; k < n; k++)
    fprintf(fp, "%s%.4f", k ? ", " : "", v[k]);
  fputc('\n', fp);
}

static int write_program(const char *path, const search_ctx *c, const double *q,
                         double d, double t_end, const double *I_scale,
                         const double *flex, const char *cmdline) {
  /* The searched levels must outlast the activation ramp. */
  kip_program p;
  make_program(q, &p);
  kip_outfile out;
  int st = kip_outfile_open(&out, path);
  if (st)
    return st;
  FILE *fp = out.fp;
  fprintf(fp,
          "# Torque program of the sample kip-up, found by\n#   %s\n"
          "# Levels are fractions of the range between the torque limits\n"
          "# (0 = lower limit, 1 = upper).  Distance to Table 1's final state\n"
          "# at t_end plus the stop penalty: %.4f (angles in rad, rates\n"
          "# weighted by %.1f).\n",
          cmdline, d, RATE_WEIGHT);
  static const char *const names[KIP_NX] = {"phi",       "phi_dot", "theta",
                                            "theta_dot", "psi",     "psi_dot"};
  fputs("\n[initial]   # Table 1\n", fp);
  for (int i = 0; i < KIP_NX; i++)
    fprintf(fp, "%-9s = %.4f\n", names[i], c->X0[i]);
  fputs("\n[shoulder]\n", fp);
  write_list(fp, "start", p.start[0], p.npieces[0]);
  write_list(fp, "level", p.level[0], p.npieces[0]);
  fputs("\n[hip]\n", fp);
  write_list(fp, "start", p.start[1], p.npieces[1]);
  write_list(fp, "level", p.level[1], p.npieces[1]);
  fprintf(fp, "\n[simulation]\nt_end = %.3f\nrate = 500   # Hz\n", t_end);
  fprintf(fp,
          "\n# The performer differs from the default model "
          "(docs/model.md section 2.3):\n[performer]\nI1_scale = %.3f\n"
          "I2_scale = %.3f\nI3_scale = %.3f\nflex_deg = %.2f\n"
          "flex_start = %.3f\nflex_end = %.3f\nactivation_time = %.3f\n",
          I_scale[0], I_scale[1], I_scale[2], flex[0], flex[1], flex[2],
          c->ramp);
  return kip_outfile_commit(&out);
}

static void usage(FILE *fp) {
  fputs("Usage: kip-optimize search -o PROGRAM.ini [options]\n"
        "\n"
        "Coarse search over bang-bang programs (shoulder one switch, hip two)\n"
        "minimizing the distance to the final state of the boundary\n"
        "conditions over the end time, then a Nelder-Mead polish.\n"
        "\n"
        "  --bc FILE        boundary conditions (default data/table1.ini)\n"
        "  --model FILE     model or subject file (default data/subject.ini)\n"
        "  --limits FILE    limits and stops (default data/limits.ini)\n"
        "  --I-scale a,b,c  the performer's inertia factors (default 1,1,1)\n"
        "  --flex d,t0,t1   torso flex to record in the program (deg, s, s)\n"
        "  --activation T   torque levels change over T s (muscle activation)\n"
        "  --stop-penalty W add W times the deepest joint-stop penetration\n"
        "                   (rad) to the distance (default 0)\n"
        "  --stop-torque-max T  keep every joint stop's spring torque\n"
        "                   within T ft-lb (a penalty ten times the excess,\n"
        "                   in rad of penetration; default: no bound)\n"
        "  -o, --out FILE   the program file to write\n"
        "  -v, --verbose    progress on stderr\n",
        fp);
}

static int three_values(const char *opt, const char *text, double v[3]) {
  int n;
  int st = kip_cli_doubles(opt, text, v, 3, &n);
  if (!st && n != 3)
    st = kip_error(KIP_EUSAGE, "%s '%s': want 3 values", opt, text);
  return st;
}

int kip_search_cmd(int argc, char **argv) {
  enum {
    OPT_BC,
    OPT_MODEL,
    OPT_LIMITS,
    OPT_I_SCALE,
    OPT_FLEX,
    OPT_STOP_PENALTY,
    OPT_STOP_TORQUE_MAX,
    OPT_ACTIVATION,
    OPT_OUT
  };
  static const kip_cli_opt options[] = {
      {"--bc", 0, 1, OPT_BC},
      {"--model", 0, 1, OPT_MODEL},
      {"--limits", 0, 1, OPT_LIMITS},
      {"--I-scale", 0, 1, OPT_I_SCALE},
      {"--flex", 0, 1, OPT_FLEX},
      {"--stop-penalty", 0, 1, OPT_STOP_PENALTY},
      {"--stop-torque-max", 0, 1, OPT_STOP_TORQUE_MAX},
      {"--activation", 0, 1, OPT_ACTIVATION},
      {"--out", 'o', 1, OPT_OUT},
      {NULL, 0, 0, 0}};
  const char *bc = kip_cli_data("table1.ini"),
             *model = kip_cli_data("subject.ini"),
             *limits = kip_cli_data("limits.ini"), *out = NULL;
  double stop_torque_max = INFINITY; /* ft-lb */
  double I_scale[3] = {1, 1, 1}, flex[3] = {0, 0, 0}, stop_penalty = 0,
         activation = 0;
  int id, st = KIP_OK;
  kip_cli c;
  kip_cli_init(&c, prog, options, usage, argc, argv, 1);
  while (!st && (id = kip_cli_next(&c)) != KIP_CLI_END) {
    switch (id) {
    case OPT_BC: bc = c.value; break;
    case OPT_MODEL: model = c.value; break;
    case OPT_LIMITS: limits = c.value; break;
    case OPT_I_SCALE: st = three_values(c.opt, c.value, I_scale); break;
    case OPT_FLEX: st = three_values(c.opt, c.value, flex); break;
    case OPT_ACTIVATION:
      st = kip_cli_double(c.opt, c.value, &activation);
      break;
    case OPT_STOP_TORQUE_MAX:
      st = kip_cli_positive(c.opt, c.value, &stop_torque_max);
      break;
    case OPT_STOP_PENALTY:
      st = kip_cli_double(c.opt, c.value, &stop_penalty);
      break;
    case OPT_OUT: out = c.value; break;
    case KIP_CLI_OPERAND: st = kip_cli_extra_operand(&c, c.value); break;
    default: st = KIP_EUSAGE; /* the message is recorded */
    }
  }
  if (!st && !out)
    st = kip_error(KIP_EUSAGE, "-o is required (try '%s --help')", prog);
  if (st)
    kip_die(prog, st);
  kip_model m;
  kip_limits lim;
  kip_links L;
  search_ctx sc = {
      .m = &m, .lim = &lim, .stop_penalty = stop_penalty, .ramp = activation};
  if ((st = kip_cli_load_model(model, limits, I_scale, 1, &m, &lim, &L)) ||
      (st = ocp_read_bc(bc, sc.X0, sc.Xf)))
    kip_die(prog, st);
  sc.stop_reach = stop_torque_max * KIP_FTLB / m.stops.K;
  sc.ntimes = (int)lround(T_LAST / T_STEP) + 1;
  sc.times = malloc(sizeof(double) * sc.ntimes);
  sc.states = malloc(sizeof(double[KIP_NX]) * sc.ntimes);
  if (!sc.times || !sc.states)
    kip_die(prog, kip_error(KIP_ESYSTEM, "out of memory"));
  for (int k = 0; k < sc.ntimes; k++)
    sc.times[k] = (k + 1) * T_STEP;

  clock_t t0 = clock();
  candidate best[4];
  grid_search(&sc, best, 4);
  for (int k = 0; k < 4; k++) {
    best[k].d = polish(&sc, best[k].q);
    kip_progress("%s: polished candidate %d: distance %.4f", prog, k,
                 best[k].d);
  }
  qsort(best, 4, sizeof *best, by_distance);
  double t_end = 0;
  double d = program_distance(&sc, best[0].q, &t_end);
  fprintf(stderr,
          "%s: distance %.4f at t = %.3f s after %ld simulations (%.1f s)\n",
          prog, d, t_end, sc.evaluations,
          (double)(clock() - t0) / CLOCKS_PER_SEC);
  st = write_program(out, &sc, best[0].q, d, t_end, I_scale, flex,
                     kip_cli_command_line(argc, argv));
  free(sc.times);
  free(sc.states);
  if (st)
    kip_die(prog, st);
  return 0;
}

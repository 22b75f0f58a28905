/* kip-optimize --method M: solve the minimum-time problem and write
 * mintime.sto with its convergence history. */
#include "direct/direct_starts.h"
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_units.h"
#include "optimize_cmds.h"
#include "problem/methods.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *prog = "kip-optimize";

static const struct {
  const char *name;
  method_fn fn;
  const char *what;
} methods[] = {
    {"sd1", method_sd1, "steepest descent, Formulation 1 (cost t_f)"},
    {"sd2", method_sd2, "steepest descent, Formulation 2 (time scaling)"},
    {"sd3", method_sd3, "steepest descent, Formulation 3"},
    {"quasi", method_quasi, "modified quasilinearization (3.7)"},
    {"direct", method_direct, "direct transcription, certified"},
};
enum { NMETHODS = sizeof methods / sizeof methods[0] };

void kip_method_usage(FILE *fp) {
  fputs("Usage: kip-optimize --method M [-o mintime.sto] [options]\n"
        "\n"
        "Minimum-time kip-up (thesis Chapter 3): from Table 1's initial to\n"
        "its final state with the torques within their limits.\n"
        "\n"
        "methods:\n",
        fp);
  for (int k = 0; k < NMETHODS; k++)
    fprintf(fp, "  %-8s %s\n", methods[k].name, methods[k].what);
  fputs("\n"
        "  --problem P       kipup (default) or example (3.7.3: double\n"
        "                    integrator, exact t_f = 2)\n"
        "  --model FILE      model or subject file (default data/subject.ini)\n"
        "  --limits FILE     limits and stops (default data/limits.ini)\n"
        "  --bc FILE         boundary conditions (default data/table1.ini)\n"
        "  --max-iter N      iteration limit\n"
        "  --intervals N     time intervals of the discretization\n"
        "  --tf T            quasi: solve the fixed-t_f problem at T only;\n"
        "                    others: starting guess of t_f\n"
        "  --tol X           convergence tolerance\n"
        "  --guess FILE      direct: start from a solution (a mintime.sto of\n"
        "                    any method) instead of collocation's guess;\n"
        "                    FILE 'collocation' is that guess.  Up to 32\n"
        "                    --guess: each start is solved and certified,\n"
        "                    in parallel (a process per CPU, or --threads),\n"
        "                    the best kept, and the header lists them all\n"
        "                    with their distribution\n"
        "  --starts N        direct: N starts in all: the --guess ones, then\n"
        "                    collocation's guess at other final times and\n"
        "                    bang-bang programs spread over search's family;\n"
        "                    with several starts each mesh of each start\n"
        "                    stops after 600 IPOPT iterations (--max-iter)\n"
        "  --stop-torque-max T  direct: no joint-stop spring carries more\n"
        "                    than T ft-lb at any instant (a state bound at\n"
        "                    every node; the header lists its arcs and\n"
        "                    multipliers).  Default: no bound, the thesis's\n"
        "                    model as it stands\n"
        "  --uncertainty FILE  direct: the inputs' stated sd for the error\n"
        "                    bar tf_sd (default: inertias 5 %, masses 3 %,\n"
        "                    limits 10 %, ...; see data/uncertainty.ini)\n"
        "  --strength S      the body's torque limits are the limits file's\n"
        "                    times S (default 1)\n"
        "  --I-scale a,b,c   the body's inertias I1..I3 are the model's\n"
        "                    times these (a perturbed performer; default 1)\n"
        "  --threads N       direct: share the mesh intervals' work among N\n"
        "                    threads (default one per CPU; at most 8 are\n"
        "                    used); the result does not depend on N\n"
        "  --sd K=V,...      steepest descent's parameters (the header's\n"
        "                    sd_params line lists them with their values)\n"
        "  -o, --out FILE    output (default mintime.sto); the history goes\n"
        "                    to FILE with .history.sto, a failed run's best\n"
        "                    iterate to .best.sto; quasi, sd2 and sd3 also\n"
        "                    write the starting guess (.initial.sto), sd2\n"
        "                    and sd3 the first iterate meeting the boundary\n"
        "                    conditions (.feasible.sto)\n"
        "  -v, --verbose     progress on stderr\n"
        "\n"
        "other commands:\n"
        "  simulate   integrate the full model under a torque program\n"
        "             (fractions of the range between the torque limits)\n"
        "  search     coarse search over bang-bang programs for one that\n"
        "             ends near Table 1's final state\n"
        "\n"
        "Run 'kip-optimize COMMAND --help' for a command's options.\n",
        fp);
}

static method_fn find_method(const char *name) {
  for (int k = 0; k < NMETHODS; k++)
    if (!strcmp(methods[k].name, name))
      return methods[k].fn;
  return NULL;
}

/* FILE.initial.sto and FILE.feasible.sto beside the solution, where the
 * method kept them (steepest descent: the report's Figures 13 and 14;
 * quasilinearization its guess: Figure 10). */
static int write_side_solutions(const char *out, const ocp *p,
                                const ocp_solution *initial,
                                const ocp_solution *feasible,
                                const char *method, const char *cmd) {
  const struct {
    const char *tag, *role;
    const ocp_solution *s;
  } side[] = {
      {"initial", "the starting guess (iteration 0)", initial},
      {"feasible",
       "the first iterate meeting the boundary conditions within the "
       "tolerance: a non-optimal control",
       feasible},
  };
  for (int k = 0; k < 2; k++) {
    if (!side[k].s->n)
      continue;
    char path[1024];
    ocp_notes notes = {0};
    ocp_note(&notes, "role", "%s", side[k].role);
    ocp_sibling_path(out, side[k].tag, path, sizeof path);
    int st = ocp_solution_write(path, p, side[k].s, method, 0, &notes, cmd);
    if (st)
      return st;
  }
  return KIP_OK;
}

enum {
  OPT_METHOD,
  OPT_PROBLEM,
  OPT_MODEL,
  OPT_LIMITS,
  OPT_BC,
  OPT_MAX_ITER,
  OPT_INTERVALS,
  OPT_TF,
  OPT_TOL,
  OPT_SD,
  OPT_GUESS,
  OPT_THREADS,
  OPT_STOP_TORQUE_MAX,
  OPT_I_SCALE,
  OPT_STRENGTH,
  OPT_UNCERTAINTY,
  OPT_STARTS,
  OPT_OUT
};
static const kip_cli_opt options[] = {
    {"--method", 0, 1, OPT_METHOD},
    {"--problem", 0, 1, OPT_PROBLEM},
    {"--model", 0, 1, OPT_MODEL},
    {"--limits", 0, 1, OPT_LIMITS},
    {"--bc", 0, 1, OPT_BC},
    {"--max-iter", 0, 1, OPT_MAX_ITER},
    {"--intervals", 0, 1, OPT_INTERVALS},
    {"--tf", 0, 1, OPT_TF},
    {"--tol", 0, 1, OPT_TOL},
    {"--sd", 0, 1, OPT_SD},
    {"--guess", 0, 1, OPT_GUESS},
    {"--threads", 0, 1, OPT_THREADS},
    {"--stop-torque-max", 0, 1, OPT_STOP_TORQUE_MAX},
    {"--I-scale", 0, 1, OPT_I_SCALE},
    {"--strength", 0, 1, OPT_STRENGTH},
    {"--uncertainty", 0, 1, OPT_UNCERTAINTY},
    {"--starts", 0, 1, OPT_STARTS},
    {"--out", 'o', 1, OPT_OUT},
    {NULL, 0, 0, 0}};

typedef struct method_args {
  const char *method, *problem, *model, *limits, *bc, *out;
  double stop_torque_max_ftlb; /* NAN: not given */
  double I_scale[3];
  double strength;
  const char *starts[DIRECT_MAX_STARTS];
  method_opts mo;
} method_args;

static int add_start(const char *path, method_args *a) {
  if (a->mo.nstarts == DIRECT_MAX_STARTS)
    return kip_error(KIP_EUSAGE, "at most %d --guess starts",
                     DIRECT_MAX_STARTS);
  a->starts[a->mo.nstarts++] = path;
  return KIP_OK;
}

static int parse_one(const kip_cli *c, int id, method_args *a) {
  const char *o = c->opt, *v = c->value;
  method_opts *mo = &a->mo;
  switch (id) {
  case OPT_METHOD: a->method = v; return KIP_OK;
  case OPT_PROBLEM: a->problem = v; return KIP_OK;
  case OPT_MODEL: a->model = v; return KIP_OK;
  case OPT_LIMITS: a->limits = v; return KIP_OK;
  case OPT_BC: a->bc = v; return KIP_OK;
  case OPT_MAX_ITER: return kip_cli_int(o, v, 1, 100000000, &mo->max_iter);
  case OPT_INTERVALS: return kip_cli_int(o, v, 2, 1000000, &mo->intervals);
  case OPT_TF: return kip_cli_positive(o, v, &mo->tf);
  case OPT_TOL: return kip_cli_positive(o, v, &mo->tol);
  case OPT_SD: mo->sd_params = v; return KIP_OK;
  case OPT_GUESS: return add_start(v, a);
  case OPT_THREADS: return kip_cli_int(o, v, 1, 64, &mo->threads);
  case OPT_STOP_TORQUE_MAX:
    return kip_cli_positive(o, v, &a->stop_torque_max_ftlb);
  case OPT_STRENGTH: return kip_cli_positive(o, v, &a->strength);
  case OPT_UNCERTAINTY: mo->uncertainty = v; return KIP_OK;
  case OPT_STARTS: return kip_cli_int(o, v, 1, DIRECT_MAX_STARTS, &mo->nauto);
  case OPT_I_SCALE: {
    int n;
    int st = kip_cli_doubles(o, v, a->I_scale, 3, &n);
    if (!st && (n != 3 ||
                !(a->I_scale[0] > 0 && a->I_scale[1] > 0 && a->I_scale[2] > 0)))
      st = kip_error(KIP_EUSAGE, "%s '%s': want 3 positive factors", o, v);
    return st;
  }
  case OPT_OUT: a->out = v; return KIP_OK;
  case KIP_CLI_OPERAND: return kip_cli_extra_operand(c, v);
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

static int parse_args(int argc, char **argv, method_args *a) {
  *a = (method_args){.problem = "kipup",
                     .model = kip_cli_data("subject.ini"),
                     .limits = kip_cli_data("limits.ini"),
                     .bc = kip_cli_data("table1.ini"),
                     .out = "mintime.sto",
                     .stop_torque_max_ftlb = NAN,
                     .I_scale = {1, 1, 1},
                     .strength = 1};
  kip_cli c;
  kip_cli_init(&c, prog, options, kip_method_usage, argc, argv, 1);
  int st = KIP_OK;
  for (int id; !st && (id = kip_cli_next(&c)) != KIP_CLI_END;)
    st = parse_one(&c, id, a);
  if (st)
    return st;
  static const char *const problems[] = {"kipup", "example", NULL};
  int k;
  if (!a->method || !find_method(a->method))
    return kip_error(KIP_EUSAGE,
                     "--method must be one of sd1 sd2 sd3 quasi "
                     "direct (try '%s --help')",
                     prog);
  if ((a->mo.nauto || a->mo.nstarts) && strcmp(a->method, "direct"))
    return kip_error(KIP_EUSAGE, "--guess and --starts are for --method "
                                 "direct");
  if (!isnan(a->stop_torque_max_ftlb) && strcmp(a->method, "direct"))
    return kip_error(KIP_EUSAGE, "--stop-torque-max is for --method direct");
  return kip_cli_choice("--problem", a->problem, problems, &k);
}

/* Steepest descent on the kip-up ends where its start leads: from the
 * sample kip-up's torque program (its default start) sd2 stalls at a
 * local minimum of the terminal error, from a motion that reaches the
 * final state it converges.  A user whose run stalled is told so. */
static const char *sd_start_hint(const ocp *p, const char *method,
                                 const char *sd_params, const char *msg) {
  if (strncmp(method, "sd", 2) || strcmp(p->name, "kipup") ||
      (sd_params && strstr(sd_params, ".sto")) ||
      (!strstr(msg, "stalled") && !strstr(msg, "local minimum")))
    return "";
  return "; steepest descent depends on its start: try --sd "
         "guess=FILE.sto with a motion that reaches the final state (make "
         "demo starts sd2 from the direct method's --stop-torque-max 200 "
         "solution)";
}

int kip_method_cmd(int argc, char **argv) {
  method_args a;
  int st = parse_args(argc, argv, &a);
  if (st)
    kip_die(prog, st);
  const char *method = a.method, *problem = a.problem, *out = a.out;
  method_opts mo = a.mo;
  mo.verbose = kip_cli_verbose();
  mo.starts = a.starts;
  method_fn fn = find_method(method);
  ocp p;
  if (!strcmp(problem, "example"))
    ocp_example(&p);
  else if ((st = ocp_kipup_scaled(&p, a.model, a.limits, a.bc, a.I_scale)))
    kip_die(prog, st);
  p.strength = a.strength;
  if (!isnan(a.stop_torque_max_ftlb) &&
      (st = ocp_bound_stop_torque(&p, a.stop_torque_max_ftlb * KIP_FTLB)))
    kip_die(prog, st);
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "%s", kip_cli_command_line(argc, argv));
  ocp_solution sol = {0};
  ocp_history hist = {0};
  ocp_notes notes = {0};
  ocp_solution initial = {0}, feasible = {0};
  mo.initial = &initial;
  mo.feasible = &feasible;
  static ocp_sens sens; /* 6 kB: not on the stack */
  sens.n = 0;
  mo.sens = &sens;
  double t0 = ocp_wall_time();
  int mst = fn(&p, &mo, &sol, &hist, &notes);
  double wall = ocp_wall_time() - t0;
  char msg[1024];
  snprintf(msg, sizeof msg, "%s", kip_error_message());
  char hist_path[1024], best_path[1024];
  ocp_sibling_path(out, "history", hist_path, sizeof hist_path);
  ocp_sibling_path(out, "best", best_path, sizeof best_path);
  if (hist.n)
    st = ocp_history_write(hist_path, &hist, method, cmd);
  if (!st && sol.n)
    st = ocp_solution_write(mst ? best_path : out, &p, &sol, method, wall,
                            &notes, cmd);
  int have_best = sol.n > 0 && !st;
  if (!st && !mst)
    st = write_side_solutions(out, &p, &initial, &feasible, method, cmd);
  if (!st && !mst && sens.n) {
    char sens_path[1024];
    ocp_sibling_path(out, "sensitivities", sens_path, sizeof sens_path);
    /* (not .sto: a table of inputs, not a series in time) */
    size_t len = strlen(sens_path);
    if (len > 4 && !strcmp(sens_path + len - 4, ".sto"))
      strcpy(sens_path + len - 4, ".tsv");
    st = ocp_sens_write(sens_path, &sens, out, cmd);
  }
  ocp_solution_free(&initial);
  ocp_solution_free(&feasible);
  ocp_solution_free(&sol);
  ocp_history_free(&hist);
  if (mst) {
    fprintf(stderr, "%s: --method %s: %s%s%s%s\n", prog, method, msg,
            have_best ? "; best iterate in " : "", have_best ? best_path : "",
            sd_start_hint(&p, method, mo.sd_params, msg));
    return kip_exit_code(mst);
  }
  if (st)
    kip_die(prog, st);
  kip_progress("%s: --method %s: done in %.2f s", prog, method, wall);
  return 0;
}

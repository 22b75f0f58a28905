/* kip-optimize --method M: solve the minimum-time problem and write
 * mintime.sto with its convergence history. */
#include "direct_starts.h"
#include "kip_cli.h"
#include "kip_error.h"
#include "methods.h"
#include "optimize_cmds.h"

#include <getopt.h>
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
  fputs("usage: kip-optimize --method M [-o mintime.sto] [options]\n"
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
        "                    FILE 'collocation' is that guess.  Up to 8\n"
        "                    --guess: each start is solved and certified,\n"
        "                    the best kept, and the header lists them all\n"
        "  --threads N       direct: share the mesh intervals' work among N\n"
        "                    threads (default one per CPU; at most 8 are\n"
        "                    used); the result does not depend on N\n"
        "  --sd K=V,...      steepest descent's parameters (the header's\n"
        "                    sd_params line lists them with their values)\n"
        "  -o, --out FILE    output (default mintime.sto); the history goes\n"
        "                    to FILE with .history.sto, a failed run's best\n"
        "                    iterate to .best.sto; sd2/sd3 also write the\n"
        "                    starting guess (.initial.sto) and the first\n"
        "                    iterate meeting the boundary conditions\n"
        "                    (.feasible.sto)\n"
        "  -v, --verbose     progress on stderr\n",
        fp);
}

static method_fn find_method(const char *name) {
  for (int k = 0; k < NMETHODS; k++)
    if (!strcmp(methods[k].name, name))
      return methods[k].fn;
  return NULL;
}

/* FILE.initial.sto and FILE.feasible.sto beside the solution, where the
 * method kept them (steepest descent): the report's Figures 13 and 14. */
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

int kip_method_cmd(int argc, char **argv) {
  static const struct option opts[] = {{"method", required_argument, 0, 'M'},
                                       {"problem", required_argument, 0, 'P'},
                                       {"model", required_argument, 0, 'm'},
                                       {"limits", required_argument, 0, 'l'},
                                       {"bc", required_argument, 0, 'b'},
                                       {"max-iter", required_argument, 0, 'i'},
                                       {"intervals", required_argument, 0, 'n'},
                                       {"tf", required_argument, 0, 't'},
                                       {"tol", required_argument, 0, 'T'},
                                       {"sd", required_argument, 0, 'S'},
                                       {"guess", required_argument, 0, 'G'},
                                       {"threads", required_argument, 0, 'j'},
                                       {"out", required_argument, 0, 'o'},
                                       {"verbose", no_argument, 0, 'v'},
                                       {"help", no_argument, 0, 'h'},
                                       {0, 0, 0, 0}};
  const char *method = NULL, *problem = "kipup", *model = "data/subject.ini",
             *limits = "data/limits.ini", *bc = "data/table1.ini",
             *out = "mintime.sto";
  method_opts mo = {0};
  const char *starts[DIRECT_MAX_STARTS];
  int c, st = KIP_OK;
  double v;
  while (!st && (c = getopt_long(argc, argv, "o:vh", opts, NULL)) != -1) {
    switch (c) {
    case 'M': method = optarg; break;
    case 'P': problem = optarg; break;
    case 'm': model = optarg; break;
    case 'l': limits = optarg; break;
    case 'b': bc = optarg; break;
    case 'i':
      if (!(st = kip_cli_double("--max-iter", optarg, &v)))
        mo.max_iter = (int)v;
      break;
    case 'n':
      if (!(st = kip_cli_double("--intervals", optarg, &v)))
        mo.intervals = (int)v;
      break;
    case 't': st = kip_cli_double("--tf", optarg, &mo.tf); break;
    case 'T': st = kip_cli_double("--tol", optarg, &mo.tol); break;
    case 'S': mo.sd_params = optarg; break;
    case 'j':
      if (!(st = kip_cli_double("--threads", optarg, &v)) &&
          (v < 1 || v > 64 || v != (int)v))
        st = kip_error(KIP_EUSAGE, "--threads %s: give a whole number 1-64",
                       optarg);
      else if (!st)
        mo.threads = (int)v;
      break;
    case 'G':
      if (mo.nstarts == DIRECT_MAX_STARTS) {
        fprintf(stderr, "%s: at most %d --guess starts\n", prog,
                DIRECT_MAX_STARTS);
        return 2;
      }
      starts[mo.nstarts++] = optarg;
      break;
    case 'o': out = optarg; break;
    case 'v': kip_cli_set_verbose(1); break;
    case 'h': kip_method_usage(stdout); return 0;
    default: return 2;
    }
  }
  if (st)
    kip_die(prog, st);
  mo.verbose = kip_cli_verbose();
  mo.starts = starts;
  method_fn fn = method ? find_method(method) : NULL;
  if (!fn || optind != argc) {
    fprintf(stderr,
            "%s: --method must be one of sd1 sd2 sd3 quasi direct "
            "(see --help)\n",
            prog);
    return 2;
  }
  ocp p;
  if (!strcmp(problem, "example"))
    ocp_example(&p);
  else if (!strcmp(problem, "kipup")) {
    if ((st = ocp_kipup(&p, model, limits, bc)))
      kip_die(prog, st);
  } else {
    fprintf(stderr, "%s: --problem must be kipup or example\n", prog);
    return 2;
  }
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "%s", kip_cli_command_line(argc, argv));
  ocp_solution sol = {0};
  ocp_history hist = {0};
  ocp_notes notes = {0};
  ocp_solution initial = {0}, feasible = {0};
  mo.initial = &initial;
  mo.feasible = &feasible;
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
  ocp_solution_free(&initial);
  ocp_solution_free(&feasible);
  ocp_solution_free(&sol);
  ocp_history_free(&hist);
  if (mst) {
    fprintf(stderr, "%s: --method %s: %s%s%s\n", prog, method, msg,
            have_best ? "; best iterate in " : "", have_best ? best_path : "");
    return kip_exit_code(mst);
  }
  if (st)
    kip_die(prog, st);
  kip_progress("%s: --method %s: done in %.2f s", prog, method, wall);
  return 0;
}

/* kip-optimize simulate: replay a torque program through the full model
 * (limits and stops) and write the motion. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_simulate.h"
#include "kip_units.h"
#include "optimize_cmds.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

static const char *prog = "kip-optimize simulate";

static void usage(FILE *fp) {
  fputs("Usage: kip-optimize simulate --program FILE -o MOTION.sto [options]\n"
        "\n"
        "Integrate the three-link model (docs/model.md section 3) with CVODES\n"
        "BDF under a torque program: each control is a fraction of the\n"
        "range between its limits, piecewise constant in time.\n"
        "\n"
        "  --program FILE   torque program, initial state, output rate and\n"
        "                   optionally the performer's deviations from the\n"
        "                   model (see data/kipup.program.ini)\n"
        "  --model FILE     model or subject file (default data/subject.ini)\n"
        "  --limits FILE    torque limits and stops (default data/limits.ini)\n"
        "  --exact-model    ignore the program's [performer] section: the\n"
        "                   motion of the default model itself\n"
        "  --no-stops       no joint-stop torques\n"
        "  -o, --out FILE   output motion (.sto)\n"
        "  -v, --verbose    progress on stderr\n"
        "  -h, --help       this text;  --version  the version\n",
        fp);
}

/* Each stop's deepest penetration over the rows (the model's own angles,
 * theta_link and psi_link) and its spring torque, as a solution's header
 * gives them. */
static int record_stops(kip_sto *s, const kip_model *m) {
  int jt = kip_sto_col(s, "theta_link"), jp = kip_sto_col(s, "psi_link");
  double deepest[KIP_NSTOPS] = {0}, at[KIP_NSTOPS] = {0};
  for (size_t r = 0; r < s->nrows; r++) {
    double X[KIP_NX] = {0}, pen[KIP_NSTOPS];
    X[KIP_THETA] = kip_sto_at(s, r, jt);
    X[KIP_PSI] = kip_sto_at(s, r, jp);
    kip_stop_penetration(&m->stops, X, pen);
    for (int k = 0; k < KIP_NSTOPS; k++)
      if (pen[k] > deepest[k])
        deepest[k] = pen[k], at[k] = kip_sto_at(s, r, 0);
  }
  char pen[256] = "", tq[256] = "";
  size_t np = 0, nt = 0;
  int worst = 0;
  for (int k = 0; k < KIP_NSTOPS; k++) {
    if (!isfinite(kip_stop_angle(&m->stops, k)))
      continue;
    np += (size_t)snprintf(pen + np, sizeof pen - np, "%s%s %.4f",
                           np ? ", " : "", kip_stop_names[k], deepest[k]);
    nt +=
        (size_t)snprintf(tq + nt, sizeof tq - nt, "%s%s %.2f", nt ? ", " : "",
                         kip_stop_names[k], m->stops.K * deepest[k] / KIP_FTLB);
    if (deepest[k] > deepest[worst])
      worst = k;
  }
  int st = kip_sto_set_meta(s, "stop_penetration_rad",
                            "%s (the largest past each stop)", pen);
  if (!st)
    st = kip_sto_set_meta(s, "stop_torque_ftlb", "%s (K times that)", tq);
  if (!st)
    st = kip_sto_set_meta(s, "stop_torque_max_ftlb", "%.2f (%s at t = %.3f s)",
                          m->stops.K * deepest[worst] / KIP_FTLB,
                          kip_stop_names[worst], at[worst]);
  return st;
}

static int write_motion(const char *out_path, kip_sto *s, int argc, char **argv,
                        const char *program, const kip_program *p,
                        const char *model, const char *limits,
                        const kip_performer *pf, const kip_sim_opts *so,
                        const kip_model *m) {
  int st = kip_sto_set_meta(s, "source", "%s", program);
  if (!st && p->table)
    st = kip_sto_set_meta(s, "controls",
                          "the controls of %s, as fractions of its own "
                          "limits, linear between its rows",
                          p->table->source);
  if (!st)
    st = kip_sto_set_meta(s, "command", "%s", kip_cli_command_line(argc, argv));
  if (!st)
    st = kip_sto_set_meta(s, "model_file", "%s", model);
  if (!st)
    st = kip_sto_set_meta(s, "limits_file", "%s", limits);
  if (!st)
    st = kip_sto_set_meta(s, "integrator",
                          "CVODES BDF rtol=%g atol=%g, restarted at every "
                          "program switch",
                          so->rtol, so->atol);
  if (!st)
    st = kip_sto_set_meta(
        s, "performer",
        "I1*%.4g I2*%.4g I3*%.4g of the model file; torso flex %.3g deg "
        "(sin^2 bump on %.3g..%.3g s) added to theta and subtracted from psi; "
        "torque levels change over %.3g s (activation time)",
        pf->I_scale[0], pf->I_scale[1], pf->I_scale[2],
        pf->flex_amp * 180 / 3.14159265358979, pf->flex_t0, pf->flex_t1,
        pf->activation_time);
  if (!st && pf->strength != 1)
    st = kip_sto_set_meta(s, "strength",
                          "%g (the performer's torque limits are the limits "
                          "file's times this)",
                          pf->strength);
  if (!st)
    st = kip_sto_set_meta(s, "stops", "%s", m->use_stops ? "on" : "off");
  if (!st && m->use_stops)
    st = record_stops(s, m);
  if (!st)
    st = kip_sto_set_meta(s, "units",
                          "time s; angles rad; rates rad/s; accelerations "
                          "rad/s^2; u1 u2 N m");
  if (!st)
    st = kip_sto_set_meta(s, "constants",
                          "A..R below are the performer's: the model file "
                          "with the performer's inertia factors");
  if (!st)
    st = kip_cli_record_consts(s, &m->c);
  if (!st)
    st = kip_sto_write(out_path, s);
  return st;
}

int kip_simulate_cmd(int argc, char **argv) {
  enum { OPT_PROGRAM, OPT_MODEL, OPT_LIMITS, OPT_EXACT, OPT_NO_STOPS, OPT_OUT };
  static const kip_cli_opt options[] = {{"--program", 0, 1, OPT_PROGRAM},
                                        {"--model", 0, 1, OPT_MODEL},
                                        {"--limits", 0, 1, OPT_LIMITS},
                                        {"--exact-model", 0, 0, OPT_EXACT},
                                        {"--no-stops", 0, 0, OPT_NO_STOPS},
                                        {"--out", 'o', 1, OPT_OUT},
                                        {NULL, 0, 0, 0}};
  const char *program = NULL, *model = kip_cli_data("subject.ini"),
             *limits = kip_cli_data("limits.ini"), *out = NULL;
  int exact = 0, stops = 1, id;
  kip_cli c;
  kip_cli_init(&c, prog, options, usage, argc, argv, 1);
  while ((id = kip_cli_next(&c)) != KIP_CLI_END) {
    switch (id) {
    case OPT_PROGRAM: program = c.value; break;
    case OPT_MODEL: model = c.value; break;
    case OPT_LIMITS: limits = c.value; break;
    case OPT_EXACT: exact = 1; break;
    case OPT_NO_STOPS: stops = 0; break;
    case OPT_OUT: out = c.value; break;
    case KIP_CLI_OPERAND: kip_die(prog, kip_cli_extra_operand(&c, c.value));
    default: kip_die(prog, KIP_EUSAGE); /* the message is recorded */
    }
  }
  if (!program || !out)
    kip_die(prog, kip_error(KIP_EUSAGE,
                            "--program and -o are required "
                            "(try '%s --help')",
                            prog));
  kip_program p;
  kip_performer pf;
  kip_sim_opts so;
  double X0[KIP_NX];
  int st = kip_program_read(program, &p, X0, &so, &pf);
  if (st)
    kip_die(prog, st);
  if (exact) {
    pf = (kip_performer){{1, 1, 1}, 0, 0, 0, 0, 1};
    p.ramp = 0;
  }
  kip_model m;
  kip_limits lim;
  kip_links L;
  if ((st = kip_cli_load_model(model, limits, pf.I_scale, stops, &m, &lim, &L)))
    kip_die(prog, st);
  kip_limits_scale(&lim, pf.strength);
  clock_t t0 = clock();
  kip_sto s;
  st = kip_simulate(&m, &lim, &p, X0, &so, &pf, &s);
  if (!st)
    st = write_motion(out, &s, argc, argv, program, &p, model, limits, &pf, &so,
                      &m);
  kip_progress("%s: %zu rows to %s in %.2f s", prog, s.nrows, out,
               (double)(clock() - t0) / CLOCKS_PER_SEC);
  kip_sto_free(&s);
  kip_program_free(&p);
  if (st)
    kip_die(prog, st);
  return 0;
}

/* kip-optimize --method direct with the joint stops held as a body can
 * hold them (--stop-torque-max), and t_f's error bar (docs/model.md §7):
 *
 *  - with every stop torque bounded by 200 ft-lb, no stop carries more at
 *    any node or anywhere between nodes on an independent replay, the
 *    replay meets Table 1, and the header certifies the state constraint
 *    (its arcs, its multipliers' signs, complementarity);
 *  - t_f's sensitivities, from the optimum's costates and multipliers,
 *    agree with finite differences of re-solves for three inputs of
 *    different kinds: a limit coefficient, an inertia, the stop stiffness;
 *  - a bound below what the boundary states already carry is refused. */
#include "kip_error.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testreplay.h"
#include "kip_testutil.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define FTLB 1.3558179483 /* N m */

static char base[512]; /* the solution with the 200 ft-lb bound */

static double meta_double(const kip_sto *s, const char *key) {
  const char *v = kip_sto_meta(s, key);
  return v ? atof(v) : NAN;
}

static double tf_of(const char *path) {
  kip_sto s;
  if (kip_sto_read(path, &s))
    return NAN;
  double tf = meta_double(&s, "tf");
  kip_sto_free(&s);
  return tf;
}

/* The deepest stop penetration of the rows' states (rad): the nodes. */
static double deepest_at_rows(const kip_sto *s) {
  int jt = kip_sto_col(s, "theta"), jp = kip_sto_col(s, "psi");
  double d = 0;
  for (size_t r = 0; r < s->nrows; r++) {
    double th = kip_sto_at(s, r, jt), ps = kip_sto_at(s, r, jp);
    d = fmax(d, fmax(0.5 - th, fmax(-0.6 - ps, ps - 2.1)));
  }
  return d;
}

static void test_stop_torque_bound(void) {
  snprintf(base, sizeof base, "%s", kip_test_path("stops200.sto"));
  int rc = kip_test_run("kip-optimize --method direct --stop-torque-max 200 "
                        "-o %s 2>/dev/null",
                        base);
  CHECK(rc == 0, "exit %d", rc);
  kip_sto s;
  if (kip_sto_read(base, &s)) {
    CHECK(0, "cannot read %s", base);
    return;
  }
  double K = 1000 * FTLB, T = 200 * FTLB;
  double at_nodes = 1000 * deepest_at_rows(&s);
  printf("  t_f %.6f s; deepest stop at the rows %.2f ft-lb; header: %s\n",
         meta_double(&s, "tf"), at_nodes,
         kip_sto_meta(&s, "stop_torque_max_ftlb"));
  CHECK(K * deepest_at_rows(&s) <= T, "a row's stop carries %.3f ft-lb",
        at_nodes);
  /* Between the nodes, on CVODES's replay of the controls: the header's
   * figure, and the independent replay meeting Table 1. */
  double replay_max = meta_double(&s, "stop_torque_max_ftlb");
  CHECK(replay_max <= 200.0, "the replay's stop torque %.3f ft-lb", replay_max);
  double ind = kip_test_replay(base);
  printf("  independent replay: terminal error %.3g\n", ind);
  CHECK(ind < 1e-3, "independent replay %g", ind);
  const char *arcs = kip_sto_meta(&s, "state_constraint_arcs");
  const char *mult = kip_sto_meta(&s, "state_constraint_multipliers");
  CHECK(arcs && atoi(arcs) > 0, "no arc on the bound: %s", arcs ? arcs : "-");
  int right = 0, on = 0;
  double off = INFINITY;
  if (mult)
    sscanf(mult, "%d of %d", &right, &on);
  const char *o = mult ? strstr(mult, "beyond 1e-03 rad) the largest ") : NULL;
  if (o)
    off = atof(o + strlen("beyond 1e-03 rad) the largest "));
  CHECK(on > 0 && right == on, "multiplier signs: %s", mult ? mult : "-");
  CHECK(off < 1e-6, "multipliers off the bounds %g (complementarity)", off);
  kip_sto_free(&s);
}

/* A file beside the scratch directory's copy of limits.ini with one line
 * replaced (sed syntax). */
static const char *limits_with(const char *name, const char *sed) {
  static char path[8][512];
  static int k;
  k = (k + 1) % 8;
  snprintf(path[k], sizeof path[k], "%s", kip_test_path(name));
  char cmd[2048];
  snprintf(cmd, sizeof cmd, "sed '%s' data/limits.ini > %s", sed, path[k]);
  return system(cmd) == 0 ? path[k] : NULL;
}

/* dt_f/dp of input name from the solution's sensitivity table. */
static double sensitivity(const char *table, const char *name) {
  FILE *fp = fopen(table, "r");
  char line[1024];
  double v = NAN;
  while (fp && fgets(line, sizeof line, fp)) {
    char *tab = strchr(line, '\t');
    if (!tab || line[0] == '#' || (size_t)(tab - line) != strlen(name) ||
        strncmp(line, name, strlen(name)))
      continue;
    char *f = tab;
    for (int c = 0; c < 3 && f; c++) /* past unit, value, sd */
      f = strchr(f + 1, '\t');
    if (f)
      v = atof(f + 1);
  }
  if (fp)
    fclose(fp);
  return v;
}

static void check_against_resolve(const char *what, const char *name, double dp,
                                  const char *args) {
  char table[600], out[512];
  snprintf(table, sizeof table, "%.*s.sensitivities.tsv", (int)strlen(base) - 4,
           base);
  double d = sensitivity(table, name);
  snprintf(out, sizeof out, "%s", kip_test_path("stops200_fd.sto"));
  int rc = kip_test_run("kip-optimize --method direct --stop-torque-max 200 "
                        "%s --guess %s -o %s 2>/dev/null",
                        args, base, out);
  double fd = (tf_of(out) - tf_of(base)) / dp;
  printf("  %s: dt_f/dp %.6g from the multipliers, %.6g by re-solving "
         "(%.2g %% apart)\n",
         what, d, fd, 100 * fabs(d - fd) / fabs(fd));
  CHECK(rc == 0, "%s: the re-solve exits %d", what, rc);
  CHECK(fabs(d - fd) <= 0.05 * fabs(fd), "%s: %g against %g", what, d, fd);
}

static void test_sensitivities(void) {
  /* +1 % of each: the hip's upper limit c0 (130 ft-lb), I2, K. */
  const char *hip = limits_with("limits_hip.ini",
                                "s/^upper = 130, 40, -30 /upper = 131.3, 40, "
                                "-30 /");
  const char *stiff = limits_with("limits_K.ini", "s/^K = 1000/K = 1010/");
  char args[700];
  snprintf(args, sizeof args, "--limits %s", hip ? hip : "none");
  check_against_resolve("hip upper c0", "hip upper c0", 1.3 * FTLB, args);
  /* I2 of the sample subject's model: the table's value column */
  char table[600], line[1024];
  snprintf(table, sizeof table, "%.*s.sensitivities.tsv", (int)strlen(base) - 4,
           base);
  double I2 = NAN;
  FILE *fp = fopen(table, "r");
  while (fp && fgets(line, sizeof line, fp))
    if (!strncmp(line, "I2\t", 3))
      I2 = atof(strchr(line + 3, '\t') + 1);
  if (fp)
    fclose(fp);
  check_against_resolve("I2", "I2", 0.01 * I2, "--I-scale 1,1.01,1");
  snprintf(args, sizeof args, "--limits %s", stiff ? stiff : "none");
  check_against_resolve("K", "K (stops)", 10 * FTLB, args);
}

static void test_bound_below_boundary_state(void) {
  char out[512], err[512], line[512] = "";
  snprintf(out, sizeof out, "%s", kip_test_path("stops150.sto"));
  snprintf(err, sizeof err, "%s", kip_test_path("stops150.err"));
  int rc = kip_test_run("kip-optimize --method direct --stop-torque-max 150 "
                        "-o %s 2>%s",
                        out, err);
  FILE *fp = fopen(err, "r");
  if (fp) {
    if (!fgets(line, sizeof line, fp))
      line[0] = '\0';
    fclose(fp);
  }
  CHECK(rc == 1, "exit %d", rc);
  CHECK(strstr(line, "table1.ini: the initial state (theta 0.305 rad) already "
                     "carries 195.0 ft-lb in the shoulder_lo stop"),
        "'%s'", line);
}

int main(void) {
  KIP_RUN(test_bound_below_boundary_state);
  KIP_RUN(test_stop_torque_bound);
  KIP_RUN(test_sensitivities);
  KIP_TEST_EXIT();
}

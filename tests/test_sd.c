/* The steepest-descent methods (kip-optimize --method sd1|sd2|sd3, thesis
 * 3.8) through the program, on the example problem of 3.7.3 and on the
 * kip-up of Table 1.  The kip-up runs are bounded by --max-iter so the
 * suite stays short; a run that does not converge within it must say so
 * (non-zero exit, FILE.best.sto), and what it reports must hold up under
 * the independent replay either way.  Long runs: tests/bench_sd.sh. */
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testreplay.h"
#include "kip_testutil.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static double meta(const kip_sto *s, const char *key) {
  const char *v = kip_sto_meta(s, key);
  return v ? strtod(v, NULL) : NAN;
}

static int read_out(const char *path, kip_sto *s) {
  memset(s, 0, sizeof *s);
  return kip_sto_read(path, s);
}

static int col(const kip_sto *s, const char *name) {
  return kip_sto_col(s, name);
}

/* Every row's controls within that row's limit columns, up to the linear
 * interpolation of a curved limit between nodes: a control that follows
 * its limit is exact at the nodes (about 2 ms apart) and the chord of
 * S(x(t)) between them misses by about h^2/8 S''(t).  S'' is largest in a
 * joint stop, where the spring accelerates the angle by up to some
 * 1000 rad/s^2: S''(t) = S'(x) x'' + S''(x) x'^2 ~ 1e5 N m/s^2, and the
 * chord misses by up to 0.07 N m (LIMIT_SLACK). */
#define LIMIT_SLACK 0.1 /* N m */
static double worst_violation(const kip_sto *s, int nu) {
  static const char *u[2] = {"u1", "u2"}, *lo[2] = {"u1_lo", "u2_lo"},
                    *hi[2] = {"u1_hi", "u2_hi"};
  double worst = 0;
  for (int i = 0; i < nu; i++) {
    int cu = col(s, nu == 1 ? "u" : u[i]);
    int cl = col(s, nu == 1 ? "u_lo" : lo[i]);
    int ch = col(s, nu == 1 ? "u_hi" : hi[i]);
    if (cu < 0 || cl < 0 || ch < 0)
      return INFINITY;
    for (size_t r = 0; r < s->nrows; r++) {
      double x = kip_sto_at(s, r, cu);
      worst = fmax(worst, kip_sto_at(s, r, cl) - x);
      worst = fmax(worst, x - kip_sto_at(s, r, ch));
    }
  }
  return worst;
}

static void test_example_sd2(void) {
  char out[512];
  snprintf(out, sizeof out, "%s", kip_test_path("sd2_example.sto"));
  int rc = kip_test_run("kip-optimize --method sd2 --problem example -o %s "
                        "2>/dev/null",
                        out);
  CHECK(rc == 0, "exit %d", rc);
  kip_sto s;
  if (read_out(out, &s)) {
    CHECK(0, "cannot read %s", out);
    return;
  }
  double tf = meta(&s, "tf");
  CHECK(fabs(tf - 2) <= 0.005 * 2, "t_f %.6g not within 0.5 %% of 2", tf);
  CHECK(meta(&s, "terminal_error") < 1e-3, "terminal error %g",
        meta(&s, "terminal_error"));
  CHECK(meta(&s, "replay_terminal_error") < meta(&s, "terminal_error") + 1e-3,
        "replay %g", meta(&s, "replay_terminal_error"));
  /* the switch from +1 to -1 near t = 1 */
  int cu = col(&s, "u"), ct = 0;
  double tswitch = NAN;
  for (size_t r = 1; r < s.nrows && cu >= 0; r++)
    if (kip_sto_at(&s, r - 1, cu) > 0 && kip_sto_at(&s, r, cu) <= 0) {
      tswitch = kip_sto_at(&s, r, ct);
      break;
    }
  CHECK(fabs(tswitch - 1) < 0.05, "switch at t = %g", tswitch);
  CHECK(col(&s, "u_switching") >= 0, "no switching-function column");
  CHECK(worst_violation(&s, 1) <= 1e-9, "limit violated by %g",
        worst_violation(&s, 1));
  /* rows at most 2 ms apart */
  double dtmax = 0;
  for (size_t r = 1; r < s.nrows; r++)
    dtmax = fmax(dtmax, kip_sto_at(&s, r, 0) - kip_sto_at(&s, r - 1, 0));
  CHECK(dtmax <= 0.002 + 1e-12, "rows %g s apart", dtmax);
  kip_sto_free(&s);
  char hist[600];
  snprintf(hist, sizeof hist, "%.*s.history.sto", (int)strlen(out) - 4, out);
  CHECK(access(hist, R_OK) == 0, "no %s", hist);
}

/* sd3 and sd1 on the example: run and report. */
static void test_example_sd3_sd1(void) {
  char out[512];
  snprintf(out, sizeof out, "%s", kip_test_path("sd3_example.sto"));
  int rc = kip_test_run("kip-optimize --method sd3 --problem example -o %s "
                        "2>/dev/null",
                        out);
  CHECK(rc == 0, "sd3 exit %d", rc);
  kip_sto s;
  if (!read_out(out, &s)) {
    CHECK(fabs(meta(&s, "tf") - 2) <= 0.01, "sd3 t_f %g", meta(&s, "tf"));
    kip_sto_free(&s);
  } else {
    CHECK(0, "cannot read %s", out);
  }
  snprintf(out, sizeof out, "%s", kip_test_path("sd1_example.sto"));
  rc = kip_test_run("kip-optimize --method sd1 --problem example -o %s "
                    "2>/dev/null",
                    out);
  char best[600];
  snprintf(best, sizeof best, "%.*s.best.sto", (int)strlen(out) - 4, out);
  const char *got = rc == 0 ? out : best;
  CHECK(rc == 0 || rc == 1, "sd1 exit %d", rc);
  if (!read_out(got, &s)) {
    double tf = meta(&s, "tf");
    CHECK(tf > 1.9 && tf < 2.6, "sd1 t_f %g", tf);
    CHECK(kip_sto_meta(&s, "transversality") != NULL, "sd1 reports no H(t_f)");
    kip_sto_free(&s);
  } else {
    CHECK(0, "sd1 wrote neither %s nor %s", out, best);
  }
}

/* A kip-up run: the header's terminal error is per state, the replay
 * agrees with it, the controls keep to their limits. */
static void check_kipup(const char *method, const char *path, int rc,
                        int limits) {
  kip_sto s;
  const kip_sto *s_ = &s;
  if (read_out(path, &s)) {
    CHECK(0, "%s: cannot read %s", method, path);
    return;
  }
  double err = meta(&s, "terminal_error"),
         rep = meta(&s, "replay_terminal_error");
  if (rc == 0)
    CHECK(err < 1e-3, "%s: terminal error %g", method, err);
  printf("  %s: t_f %s s, terminal error %g, replay %g, iterations %s\n",
         method, kip_sto_meta(s_, "tf"), err, rep,
         kip_sto_meta(s_, "iterations"));
  CHECK(rep < err + 1e-3, "%s: replay error %g vs own %g", method, rep, err);
  double ind = kip_test_replay(path);
  printf("  %s: independent replay (lib/ model, CVODES rtol 1e-10): %g\n",
         method, ind);
  CHECK(ind < err + 1e-3, "%s: independent replay %g vs own %g", method, ind,
        err);
  double v = worst_violation(&s, 2);
  if (limits)
    CHECK(v <= LIMIT_SLACK, "%s: a control passes its limit by %g N m", method,
          v);
  else
    printf("  %s: controls pass their limits by at most %g N m between "
           "nodes\n",
           method, v);
  kip_sto_free(&s);
}

/* sd2 and sd3 on the kip-up, run side by side (each is among the longest
 * parts of the suite; tests/bench_sd.sh times them).  With the shoulder
 * stop as printed, Table 1's initial state lies inside the stop, and
 * steepest descent from the sample's torques stalls in a local minimum of
 * the terminal error; both start from a kip-up, the direct method's with
 * every stop torque within 200 ft-lb, as the demo starts them. */
static void test_kipup_sd2_sd3(void) {
  const char *methods[2] = {"sd2", "sd3"};
  char out[2][512], rcf[2][512], cmd[4096], start[512];
  const char *bin = getenv("KIP_BIN");
  snprintf(start, sizeof start, "%s", kip_test_path("sd_start.sto"));
  int rc0 = kip_test_run("kip-optimize --method direct --stop-torque-max 200 "
                         "-o %s 2>/dev/null",
                         start);
  CHECK(rc0 == 0, "the start (direct, stop torques <= 200 ft-lb): exit %d",
        rc0);
  for (int m = 0; m < 2; m++) {
    char name[64];
    snprintf(name, sizeof name, "%s_kipup.sto", methods[m]);
    snprintf(out[m], sizeof out[m], "%s", kip_test_path(name));
    snprintf(name, sizeof name, "%s_kipup.rc", methods[m]);
    snprintf(rcf[m], sizeof rcf[m], "%s", kip_test_path(name));
  }
  snprintf(cmd, sizeof cmd,
           "(%s/kip-optimize --method sd2 --sd guess=%s -o %s 2>/dev/null; "
           "echo $? > %s) & "
           "(%s/kip-optimize --method sd3 --sd guess=%s -o %s 2>/dev/null; "
           "echo $? > %s) & wait",
           bin && *bin ? bin : "build/rel/bin", start, out[0], rcf[0],
           bin && *bin ? bin : "build/rel/bin", start, out[1], rcf[1]);
  CHECK(system(cmd) == 0, "could not run %s", cmd);
  for (int m = 0; m < 2; m++) {
    int rc = -1;
    FILE *fp = fopen(rcf[m], "r");
    if (fp) {
      if (fscanf(fp, "%d", &rc) != 1)
        rc = -1;
      fclose(fp);
    }
    CHECK(rc == 0, "%s on the kip-up: exit %d", methods[m], rc);
    char best[600];
    snprintf(best, sizeof best, "%.*s.best.sto", (int)strlen(out[m]) - 4,
             out[m]);
    check_kipup(methods[m], rc == 0 ? out[m] : best, 0, 1);
  }
}

static void test_kipup_sd1_reports(void) {
  char out[512], best[600];
  snprintf(out, sizeof out, "%s", kip_test_path("sd1_kipup.sto"));
  snprintf(best, sizeof best, "%.*s.best.sto", (int)strlen(out) - 4, out);
  int rc = kip_test_run("kip-optimize --method sd1 --max-iter 60 -o %s "
                        "2>/dev/null",
                        out);
  CHECK(rc == 0 || rc == 1, "sd1 exit %d", rc);
  CHECK(access(rc == 0 ? out : best, R_OK) == 0, "no output");
  /* sd1 need not converge (the thesis abandoned it); what it reports
   * must be true */
  check_kipup("sd1", rc == 0 ? out : best, rc, 0);
}

static void test_max_iter_fails(void) {
  char out[512], best[600];
  snprintf(out, sizeof out, "%s", kip_test_path("sd2_short.sto"));
  snprintf(best, sizeof best, "%.*s.best.sto", (int)strlen(out) - 4, out);
  unlink(best);
  int rc = kip_test_run("kip-optimize --method sd2 --max-iter 2 -o %s "
                        "2>/dev/null",
                        out);
  CHECK(rc != 0, "exit %d with --max-iter 2", rc);
  CHECK(access(best, R_OK) == 0, "no %s", best);
  kip_sto s;
  if (!read_out(best, &s)) {
    CHECK(!strcmp(kip_sto_meta(&s, "converged"), "no"),
          "best iterate says converged");
    kip_sto_free(&s);
  }
}

int main(void) {
  KIP_RUN(test_example_sd2);
  KIP_RUN(test_example_sd3_sd1);
  KIP_RUN(test_max_iter_fails);
  KIP_RUN(test_kipup_sd1_reports);
  KIP_RUN(test_kipup_sd2_sd3);
  KIP_TEST_EXIT();
}

/* kip-optimize --method direct (docs/model.md §7): the example problem's exact
 * answer, the kip-up's boundary conditions and limits, an independent
 * replay of its controls (tests/kip_testreplay.h: lib/'s model only), and
 * the refusals.  The kip-up runs once, for all its cases, from two starts
 * (collocation's guess and the sample kip-up motion), which end in
 * different local minima: the output must be the better one and say so. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testreplay.h"
#include "kip_testutil.h"

#include <stdlib.h>
#include <string.h>

static double meta_double(const kip_sto *s, const char *key) {
  const char *v = kip_sto_meta(s, key);
  return v ? atof(v) : NAN;
}

/* ---- the example problem (3.7.3): exact t_f = 2, switch at t = 1 ------- */

static void test_example(void) {
  char out[512];
  snprintf(out, sizeof out, "%s", kip_test_path("direct_example.sto"));
  int rc =
      kip_test_run("kip-optimize --method direct --problem example -o %s", out);
  CHECK(rc == 0, "exit %d", rc);
  kip_sto s;
  if (kip_sto_read(out, &s)) {
    CHECK(0, "cannot read %s: %s", out, kip_error_message());
    return;
  }
  double tf = meta_double(&s, "tf");
  printf("  example: tf = %.10g, replay error %s\n", tf,
         kip_sto_meta(&s, "replay_terminal_error"));
  CHECK(fabs(tf - 2) < 1e-4, "tf %.10g", tf);
  CHECK(meta_double(&s, "replay_terminal_error") < 1e-6, "replay %s",
        kip_sto_meta(&s, "replay_terminal_error"));
  /* u = +1 before the switch, -1 after, the switch near t = 1. */
  int ju = kip_sto_col(&s, "u"), jsw = kip_sto_col(&s, "u_switching");
  CHECK(ju > 0 && jsw > 0, "columns u, u_switching");
  double t_switch = NAN;
  for (size_t i = 0; ju > 0 && i + 1 < s.nrows; i++)
    if (kip_sto_at(&s, i, ju) > 0 && kip_sto_at(&s, i + 1, ju) <= 0)
      t_switch = kip_sto_at(&s, i, 0);
  CHECK(fabs(t_switch - 1) < 1e-3, "switch at %g", t_switch);
  for (size_t i = 0; ju > 0 && i < s.nrows; i++) {
    double t = kip_sto_at(&s, i, 0), u = kip_sto_at(&s, i, ju);
    if (fabs(t - 1) > 2e-3) {
      CHECK(fabs(fabs(u) - 1) < 1e-4, "bang-bang: u(%g) = %g", t, u);
      /* lambda^T B = lambda_2 = t - 1 for this problem (H = 0). */
      CHECK(fabs(kip_sto_at(&s, i, jsw) - (t - 1)) < 1e-4, "switching(%g) = %g",
            t, kip_sto_at(&s, i, jsw));
    }
  }
  kip_sto_free(&s);
  char hist[512];
  snprintf(hist, sizeof hist, "%s",
           kip_test_path("direct_example.history.sto"));
  kip_sto h;
  CHECK(kip_sto_read(hist, &h) == 0, "history %s", hist);
  if (h.nrows)
    CHECK(h.ncols == 6 && h.nrows > 3, "history %zu rows", h.nrows);
  kip_sto_free(&h);
}

/* ---- the kip-up, Table 1 --------------------------------------------------
 */

static char kip_out[512];
static int kip_rc = -1;

static int kipup_run(void) {
  if (kip_rc < 0) {
    snprintf(kip_out, sizeof kip_out, "%s", kip_test_path("direct_kipup.sto"));
    kip_rc = kip_test_run("kip-optimize --method direct --guess collocation "
                          "--guess data/kipup.sto -o %s",
                          kip_out);
  }
  return kip_rc;
}

static void test_kipup_conditions(void) {
  int rc = kipup_run();
  CHECK(rc == 0, "exit %d", rc);
  kip_sto s;
  if (kip_sto_read(kip_out, &s)) {
    CHECK(0, "cannot read %s: %s", kip_out, kip_error_message());
    return;
  }
  double tf = meta_double(&s, "tf"), te = meta_double(&s, "terminal_error");
  double re = meta_double(&s, "replay_terminal_error");
  printf("  kip-up: tf = %.8g s, terminal error %.3g, replay %.3g, %s "
         "iterations, %s s\n",
         tf, te, re, kip_sto_meta(&s, "iterations"),
         kip_sto_meta(&s, "wall_seconds"));
  CHECK(tf > 1 && tf < 3, "tf %g", tf);
  CHECK(te <= 1e-8, "terminal error %g", te);
  CHECK(re < 1e-3, "replay error %g", re);
  CHECK(!strcmp(kip_sto_meta(&s, "converged") ? kip_sto_meta(&s, "converged")
                                              : "",
                "yes"),
        "converged");
  static const char *const cols[] = {
      "time",  "phi",     "phi_dot", "theta",        "theta_dot",
      "psi",   "psi_dot", "u1",      "u2",           "u1_lo",
      "u1_hi", "u2_lo",   "u2_hi",   "u1_switching", "u2_switching"};
  for (size_t c = 0; c < sizeof cols / sizeof cols[0]; c++)
    CHECK(kip_sto_col(&s, cols[c]) >= 0, "column %s", cols[c]);
  static const char *const consts[] = {"A", "B", "C", "D", "E", "F",
                                       "J", "M", "N", "V", "W", "R"};
  for (size_t c = 0; c < 12; c++)
    CHECK(kip_sto_meta(&s, consts[c]), "header constant %s", consts[c]);
  int j1 = kip_sto_col(&s, "u1"), j2 = kip_sto_col(&s, "u2");
  int jl1 = kip_sto_col(&s, "u1_lo"), jh1 = kip_sto_col(&s, "u1_hi");
  int jl2 = kip_sto_col(&s, "u2_lo"), jh2 = kip_sto_col(&s, "u2_hi");
  /* The nodes hold the limits (bound_violation=); between them a linear
   * control can leave a limit that curves with the state, by what the
   * header's limit_excess= says, a small part of the limits' range. */
  const char *bv = kip_sto_meta(&s, "bound_violation");
  const char *lx = kip_sto_meta(&s, "limit_excess");
  /* "3.6 N m (u2 above u2_hi at t = 0.7814 s, 2.3 % of the limits' range" */
  const char *at = lx ? strstr(lx, " s, ") : NULL;
  double excess = lx ? atof(lx) : NAN;
  double pct = at ? atof(at + 4) : excess == 0 ? 0 : NAN;
  CHECK(bv && atof(bv) <= 1e-6, "bound_violation: %s", bv ? bv : "(none)");
  CHECK(excess >= 0 && excess < 10 && pct < 5, "limit_excess: %s",
        lx ? lx : "(none)");
  double row_excess = 0, gap = 0;
  for (size_t i = 0; j1 > 0 && j2 > 0 && jl1 > 0 && jh2 > 0 && i < s.nrows;
       i++) {
    double u1 = kip_sto_at(&s, i, j1), u2 = kip_sto_at(&s, i, j2);
    double l1 = kip_sto_at(&s, i, jl1), h1 = kip_sto_at(&s, i, jh1);
    double l2 = kip_sto_at(&s, i, jl2), h2 = kip_sto_at(&s, i, jh2);
    row_excess =
        fmax(row_excess, fmax(fmax(l1 - u1, u1 - h1), fmax(l2 - u2, u2 - h2)));
    if (i + 1 < s.nrows)
      gap = fmax(gap, kip_sto_at(&s, i + 1, 0) - kip_sto_at(&s, i, 0));
  }
  /* (the rows' states are interpolated, the replay's integrated) */
  CHECK(row_excess <= excess + 0.05,
        "a row %.3g N m past its limit, the "
        "header says %.3g",
        row_excess, excess);
  CHECK(gap <= 2e-3 + 1e-9, "rows %g s apart", gap);
  /* The necessary conditions, with the costates from the multipliers:
   * H(t_f) = 0 within 0.05 (H = 1 + lambda^T f, the cost's own 1 the
   * scale), and the bang controls on the side their switching function
   * says in 99 % of the nodes, nearly all of them on a limit (a bang-bang
   * program). */
  const char *h = kip_sto_meta(&s, "H_tf");
  const char *sg = kip_sto_meta(&s, "switching_sign_agreement");
  int agree = 0, total = 0;
  CHECK(h && fabs(atof(h)) < 0.05, "H(t_f): %s", h ? h : "(none)");
  const char *nn = kip_sto_meta(&s, "nodes");
  CHECK(sg && sscanf(sg, "%d of %d", &agree, &total) == 2 && nn &&
            total > 0.9 * 2 * atof(nn) && agree >= 0.99 * total,
        "switching sign agreement: %s", sg ? sg : "(none)");
  kip_sto_free(&s);
}

/* Each start's t_f from the header's starts line ("name: 1.949403 s; ..."),
 * the output's the smallest; the history runs on across the starts. */
static void test_kipup_starts(void) {
  if (kipup_run() != 0) {
    CHECK(0, "kip-up run failed");
    return;
  }
  kip_sto s;
  if (kip_sto_read(kip_out, &s)) {
    CHECK(0, "cannot read %s", kip_out);
    return;
  }
  const char *line = kip_sto_meta(&s, "starts");
  CHECK(line != NULL, "no starts line");
  double tfs[2] = {NAN, NAN};
  int n = 0;
  for (const char *c = line; c && n < 2; c = strstr(c, "; ")) {
    const char *colon = strstr(c, ": ");
    if (!colon || sscanf(colon + 2, "%lf s", &tfs[n]) != 1)
      break;
    n++;
    c = colon;
  }
  double tf = meta_double(&s, "tf");
  printf("  starts: %s\n  spread: %s\n", line ? line : "?",
         kip_sto_meta(&s, "starts_spread") ? kip_sto_meta(&s, "starts_spread")
                                           : "?");
  CHECK(n == 2, "two starts with a t_f in '%s'", line ? line : "");
  CHECK(fabs(tf - fmin(tfs[0], tfs[1])) < 1e-6,
        "tf %.7f is not the best of %.7f, %.7f", tf, tfs[0], tfs[1]);
  /* The spread counts the starts within 1e-4 of the best as finding it
   * (the two may or may not end in the same minimum). */
  int same = fabs(tfs[0] - tfs[1]) <= 1e-4 * fmin(tfs[0], tfs[1]);
  const char *spread = kip_sto_meta(&s, "starts_spread");
  char want[64];
  snprintf(want, sizeof want, "%d of them found the best", same ? 2 : 1);
  CHECK(spread && strstr(spread, "2 of 2 starts converged") &&
            strstr(spread, want),
        "starts_spread '%s' does not say '%s'", spread ? spread : "", want);
  const char *lm = kip_sto_meta(&s, "local_minimum");
  CHECK(lm && strstr(lm, "best of 2 starts"), "local_minimum: %s",
        lm ? lm : "(none)");
  kip_sto_free(&s);
  char hist[512];
  snprintf(hist, sizeof hist, "%s", kip_test_path("direct_kipup.history.sto"));
  kip_sto h;
  if (kip_sto_read(hist, &h)) {
    CHECK(0, "cannot read %s", hist);
    return;
  }
  int rising = 1;
  for (size_t i = 0; i + 1 < h.nrows; i++)
    rising &= kip_sto_at(&h, i + 1, 0) > kip_sto_at(&h, i, 0);
  CHECK(rising, "history iterations do not run on across the starts");
  kip_sto_free(&h);
}

/* The independent replay (tests/kip_testreplay.h): lib/ only. */
static void test_kipup_independent_replay(void) {
  if (kipup_run() != 0) {
    CHECK(0, "kip-up run failed");
    return;
  }
  double e = kip_test_replay(kip_out);
  printf("  independent replay: max |x(tf) - Table 1| = %.3g\n", e);
  CHECK(e < 1e-3, "replay error %g", e);
}

/* ---- refusals
 * -------------------------------------------------------------------- */

/* One line on stderr, non-zero exit, the best iterate kept. */
static void expect_failure(const char *name, const char *args) {
  char out[512], best[512], err[512];
  snprintf(out, sizeof out, "%s", kip_test_path("direct_fail.sto"));
  snprintf(best, sizeof best, "%s", kip_test_path("direct_fail.best.sto"));
  snprintf(err, sizeof err, "%s", kip_test_path("direct_fail.err"));
  remove(best);
  int rc = kip_test_run("kip-optimize --method direct %s -o %s 2>%s", args, out,
                        err);
  CHECK(rc != 0, "%s: exit %d", name, rc);
  FILE *fp = fopen(err, "r");
  int lines = 0, c;
  char first[400] = "";
  if (fp) {
    if (!fgets(first, sizeof first, fp))
      first[0] = '\0';
    rewind(fp);
    while ((c = fgetc(fp)) != EOF)
      lines += c == '\n';
    fclose(fp);
  }
  printf("  %s: %s", name, first);
  CHECK(lines == 1, "%s: %d lines on stderr", name, lines);
  CHECK(strstr(first, "kip-optimize: --method direct:") != NULL, "%s: '%s'",
        name, first);
  kip_sto s;
  CHECK(kip_sto_read(best, &s) == 0, "%s: best iterate %s", name, best);
  kip_sto_free(&s);
}

static void test_unreachable_final_state(void) {
  const char *bc = kip_test_path("direct_bad_bc.ini");
  char path[512];
  snprintf(path, sizeof path, "%s", bc);
  kip_test_write_file(path, "[initial]\nphi = 0.340\nphi_dot = -2.30\n"
                            "theta = 0.305\ntheta_dot = -0.660\n"
                            "psi = -0.087\npsi_dot = -1.20\n"
                            "[final]\nphi = -2.84\nphi_dot = 200\n"
                            "theta = 2.88\ntheta_dot = 0.163\n"
                            "psi = 0.436\npsi_dot = 0.108\n");
  char args[600];
  snprintf(args, sizeof args, "--bc %s --max-iter 200", path);
  expect_failure("final phi_dot 200 rad/s", args);
}

static void test_iteration_limit(void) {
  expect_failure("iteration limit", "--problem example --max-iter 3");
}

int main(void) {
  KIP_RUN(test_example);
  KIP_RUN(test_unreachable_final_state);
  KIP_RUN(test_iteration_limit);
  /* The kip-up: one run from two starts, shared by the cases (the
   * longest part of this test; tests/bench_direct.sh times the method). */
  KIP_RUN(test_kipup_conditions);
  KIP_RUN(test_kipup_independent_replay);
  KIP_RUN(test_kipup_starts);
  KIP_TEST_EXIT();
}

/* kip-optimize --method direct from several starts (the kip-up's NLP has
 * many local minima within a few per cent of each other, so the
 * answer is the best of several, and the output says how far apart they
 * were).
 *
 * Each --guess is one start ("collocation" is collocation's own guess,
 * the default); each is solved and certified on its own by
 * direct_from_start, one after another, into one history whose iteration
 * numbers and wall times run on.  The output is the converged start with
 * the smallest t_f, with every start's outcome and the spread in its
 * header.  When none converges, the failed start with the smallest
 * terminal error is kept as the best iterate. */
#include "direct_starts.h"

#include "kip_cli.h"
#include "kip_error.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct start_outcome {
  const char *name;
  int status; /* KIP_OK: converged and certified */
  double tf, terminal_error, seconds;
  double H_tf; /* its H(t_f) check (NAN where the method has none) */
  char why[480];
} start_outcome;

/* The number a note begins with (NAN when there is no such note). */
static double note_number(const ocp_notes *notes, const char *key) {
  for (int k = 0; k < notes->n; k++)
    if (!strcmp(notes->key[k], key))
      return atof(notes->value[k]);
  return NAN;
}

static const char *start_file(const char *name) {
  return strcmp(name, DIRECT_START_COLLOCATION) ? name : NULL;
}

/* The rows this start added run on from the previous starts'. */
static void shift_history(ocp_history *h, size_t from, double it0,
                          double wall0) {
  for (size_t r = from; r < h->n; r++) {
    h->rows[r * 6] += it0;
    h->rows[r * 6 + 5] += wall0;
  }
}

static void note_starts(ocp_notes *notes, const start_outcome *s, int n,
                        int best) {
  char buf[512];
  size_t len = 0;
  double lo = INFINITY, hi = -INFINITY;
  int nconv = 0;
  for (int k = 0; k < n && len < sizeof buf; k++) {
    if (s[k].status == KIP_OK) {
      lo = fmin(lo, s[k].tf), hi = fmax(hi, s[k].tf), nconv++;
      len += snprintf(buf + len, sizeof buf - len,
                      "%s%s: %.6f s (H(t_f) %.2g%s)", k ? "; " : "", s[k].name,
                      s[k].tf, s[k].H_tf, k == best ? ", best" : "");
    } else
      len +=
          snprintf(buf + len, sizeof buf - len, "%s%s: not converged (%.120s)",
                   k ? "; " : "", s[k].name, s[k].why);
  }
  ocp_note(notes, "starts", "%s", buf);
  if (nconv > 1)
    ocp_note(notes, "starts_spread",
             "%d of %d starts converged; t_f from %.6f to %.6f s, %.2f %% "
             "apart",
             nconv, n, lo, hi, 100 * (hi - lo) / lo);
  else
    ocp_note(notes, "starts_spread", "%d of %d starts converged", nconv, n);
  if (best >= 0)
    ocp_note(notes, "local_minimum",
             "the best of %d starts' local minima (from %s); the problem has "
             "others, see starts",
             n, s[best].name);
}

int method_direct(const ocp *p, const method_opts *o, ocp_solution *sol,
                  ocp_history *hist, ocp_notes *notes) {
  if (o->nstarts <= 1) {
    method_opts one = *o;
    one.guess = o->nstarts ? start_file(o->starts[0]) : NULL;
    return direct_from_start(p, &one, sol, hist, notes);
  }
  if (o->nstarts > DIRECT_MAX_STARTS)
    return kip_error(KIP_EUSAGE, "at most %d --guess starts",
                     DIRECT_MAX_STARTS);
  /* Every start file is read first: a bad one is refused before minutes
   * go into the others. */
  for (int k = 0; k < o->nstarts; k++) {
    ocp_guess g;
    const char *f = start_file(o->starts[k]);
    if (!f)
      continue;
    if (strcmp(p->name, "kipup"))
      return kip_error(KIP_EUSAGE, "--guess is for the kip-up");
    int st = ocp_guess_open(p, f, &g);
    if (st)
      return st;
    ocp_guess_close(&g);
  }
  start_outcome out[DIRECT_MAX_STARTS];
  ocp_solution run = {0};
  ocp_notes run_notes, *best_notes = notes;
  int best = -1, fallback = -1, iters = 0;
  double wall0 = ocp_wall_time();
  char last_error[600] = "";
  for (int k = 0; k < o->nstarts; k++) {
    method_opts one = *o;
    one.guess = start_file(o->starts[k]);
    one.nstarts = 0;
    memset(&run_notes, 0, sizeof run_notes);
    ocp_solution_free(&run);
    kip_progress("direct: start %d of %d: %s", k + 1, o->nstarts, o->starts[k]);
    size_t h0 = hist->n;
    double t0 = ocp_wall_time();
    int st = direct_from_start(p, &one, &run, hist, &run_notes);
    start_outcome *s = &out[k];
    s->name = o->starts[k];
    s->status = st;
    s->seconds = ocp_wall_time() - t0;
    s->tf = run.n ? run.tf : NAN;
    s->H_tf = note_number(&run_notes, "H_tf");
    s->terminal_error = run.n ? run.terminal_error : INFINITY;
    s->why[0] = 0;
    shift_history(hist, h0, iters, t0 - wall0);
    iters += run.iterations;
    if (st) {
      snprintf(s->why, sizeof s->why, "%s", kip_error_message());
      snprintf(last_error, sizeof last_error, "%s: %s", s->name, s->why);
      /* a bad start file or option is the user's to fix now */
      if (st == KIP_EUSAGE || st == KIP_EINPUT || st == KIP_ESYSTEM) {
        ocp_solution_free(&run);
        return kip_error(st, "%s", last_error);
      }
    }
    kip_progress("direct: start %s: %s, tf %.6f s, %.1f s", s->name,
                 st ? "not converged" : "certified", s->tf, s->seconds);
    int better = !st ? best < 0 || run.tf < out[best].tf
                     : best < 0 && run.n &&
                           (fallback < 0 ||
                            run.terminal_error < out[fallback].terminal_error);
    if (!better)
      continue;
    ocp_solution tmp = *sol;
    *sol = run;
    run = tmp;
    *best_notes = run_notes;
    if (!st)
      best = k, fallback = -1;
    else
      fallback = k;
  }
  ocp_solution_free(&run);
  sol->iterations = iters;
  note_starts(notes, out, o->nstarts, best);
  if (best < 0)
    return kip_error(KIP_ENUMERIC, "no start converged (last: %s)", last_error);
  return KIP_OK;
}

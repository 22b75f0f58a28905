/* Steepest descent's figures: Figure 12 (Formulation 2 on the example
 * problem, beside its exact solution, with the convergence of t_f) and
 * Figures 13, 14 (on the kip-up: the starting guess, and the first iterate
 * that meets the boundary conditions, a non-optimal control), drawn with
 * the controls figure's own panels. */
#include "kip_error.h"
#include "report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)

/* ---- Figure 12: the example by steepest descent
 * ------------------------------- */

int load_fig12(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->sd_example, "Figure 12");
  if (!st)
    st = report_load_sto(d, in->sd_example_history, "Figure 12");
  if (st)
    return st;
  const kip_sto *s = &d->sto[0], *h = &d->sto[1];
  static const char *const need[] = {"x1", "x2", "u"};
  for (int k = 0; k < 3; k++)
    if (kip_sto_col(s, need[k]) < 0)
      return kip_error(KIP_EINPUT,
                       "%s: Figure 12 needs a column %s (kip-optimize "
                       "--problem example)",
                       in->sd_example, need[k]);
  if (kip_sto_col(h, "tf") < 0)
    return kip_error(KIP_EINPUT, "%s: Figure 12 needs a column tf",
                     in->sd_example_history);
  report_add_input(d, s, in->sd_example, NULL);
  report_add_input(d, h, in->sd_example_history, NULL);
  char tf[32], err[32], guess[600];
  snprintf(tf, sizeof tf, "%#.4g", atof(report_meta(s, "tf")));
  snprintf(err, sizeof err, "%.3g", atof(report_meta(s, "terminal_error")));
  report_sig4_text(guess, sizeof guess, report_meta(s, "initial_guess"));
  snprintf(d->caption, sizeof d->caption,
           "Figure 12 analog. Steepest descent, Formulation 2 (time scaling), "
           "on the example problem (x1' = x2, x2' = u, |u| <= 1, from (0,0) "
           "to (1,0)): the control u (top) and the states x1, x2 (bottom "
           "left) of the last iterate, t_f = %s s with terminal error %s "
           "after %s iterations, beside the exact minimum-time solution "
           "(thick grey: u = +1 until t = 1, then -1; t_f = 2 s); and t_f "
           "against the iteration (bottom right) from the starting guess "
           "(%s). Near the switch the discretized control ramps over a few "
           "nodes instead of jumping.",
           tf, err, report_meta(s, "iterations"), guess);
  return KIP_OK;
}

/* The exact minimum-time solution of the example (u = +1 then -1, switch
 * at t = 1, t_f = 2): column 0 u, 1 x1, 2 x2. */
static double example_exact(int which, double t) {
  double after = t >= 1;
  switch (which) {
  case 0: return after ? -1 : 1;
  case 1: return after ? -1 + 2 * t - t * t / 2 : t * t / 2;
  default: return after ? 2 - t : t;
  }
}

static kip_style exact_style(void) {
  kip_style g = kip_style_series(3);
  g.r = g.g = g.b = 0.65;
  g.width = 3.5;
  g.ndash = 0;
  return g;
}

int draw_fig12(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  const kip_sto *s = &d->sto[0], *hs = &d->sto[1];
  enum { NE = 401 };
  double te[NE], ve[3][NE];
  for (int k = 0; k < NE; k++) {
    te[k] = 2.0 * k / (NE - 1);
    for (int c = 0; c < 3; c++)
      ve[c][k] = example_exact(c, te[k]);
  }
  /* Sampled every 5 ms: the exact switch at t = 1 draws as a vertical. */
  double *t = report_column(s, "time"), *u = report_column(s, "u");
  double *x1 = report_column(s, "x1"), *x2 = report_column(s, "x2");
  double *ulo = report_column(s, "u_lo"), *uhi = report_column(s, "u_hi");
  double *it = report_column(hs, "time"), *tf = report_column(hs, "tf");
  if (!t || !u || !x1 || !x2 || !ulo || !uhi || !it || !tf) {
    free(t), free(u), free(x1), free(x2), free(ulo), free(uhi), free(it),
        free(tf);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range xr;
  kip_range_init(&xr);
  kip_range_add(&xr, te, NE);
  kip_range_add(&xr, t, s->nrows);
  double h1 = 0.42 * h, gap = 45, h2 = h - h1 - gap;
  kip_range yr;
  kip_range_init(&yr);
  kip_range_add_value(&yr, -1.2);
  kip_range_add_value(&yr, 1.2);
  kip_range_add(&yr, u, s->nrows);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h1, xr, yr, 1, "time (s)", "u", "Control");
  kip_axes_line(&ax, te, ve[0], NE, exact_style(), "exact, t_f = 2");
  kip_style lim = kip_style_reference(1); /* dark, dashed: seen */
  kip_axes_line(&ax, t, ulo, s->nrows, lim, "limits");
  kip_axes_line(&ax, t, uhi, s->nrows, lim, NULL);
  kip_axes_line(&ax, t, u, s->nrows, kip_style_series(0),
                "steepest descent (sd2)");
  kip_axes_end(&ax);

  double pw = (w - 60) / 2, y2 = y + h1 + gap;
  kip_range sr;
  kip_range_init(&sr);
  kip_range_add(&sr, ve[1], NE);
  kip_range_add(&sr, ve[2], NE);
  kip_range_add(&sr, x1, s->nrows);
  kip_range_add(&sr, x2, s->nrows);
  kip_axes_begin(&ax, cr, x, y2, pw, h2, xr, sr, 1, "time (s)", "x1, x2",
                 "States");
  kip_style g = exact_style();
  kip_axes_line(&ax, te, ve[1], NE, g, "exact");
  kip_axes_line(&ax, te, ve[2], NE, g, NULL);
  kip_axes_line(&ax, t, x1, s->nrows, kip_style_series(0), "x1");
  kip_axes_line(&ax, t, x2, s->nrows, kip_style_series(1), "x2");
  kip_axes_end(&ax);

  kip_range ir, fr;
  kip_range_init(&ir);
  kip_range_init(&fr);
  kip_range_add(&ir, it, hs->nrows);
  kip_range_add(&fr, tf, hs->nrows);
  kip_range_add_value(&fr, 2);
  kip_axes_begin(&ax, cr, x + pw + 60, y2, pw, h2, ir, fr, 1, "iteration",
                 "t_f (s)", "Convergence");
  kip_axes_hline(&ax, 2, g, "exact");
  kip_axes_line(&ax, it, tf, hs->nrows, kip_style_series(0), "t_f");
  kip_axes_end(&ax);
  free(t), free(u), free(x1), free(x2), free(ulo), free(uhi), free(it),
      free(tf);
  return KIP_OK;
}

/* ---- Figures 13, 14: the starting guess and a feasible iterate
 * --------------- */

static int load_guess(const report_inputs *in, figure_data *d, const char *path,
                      const char *fig, const char *what, const char *why) {
  /* The solution's header says how the guess was made. */
  int st = report_load_sto(d, path, fig);
  if (!st)
    st = report_load_sto(d, in->guess_solution, fig);
  if (st)
    return st;
  const kip_sto *s = &d->sto[0];
  static const char *const need[] = {"phi",   "theta", "psi",   "u1",   "u2",
                                     "u1_lo", "u1_hi", "u2_lo", "u2_hi"};
  for (size_t k = 0; k < sizeof need / sizeof need[0]; k++)
    if (kip_sto_col(s, need[k]) < 0)
      return kip_error(KIP_EINPUT, "%s: %s needs a column %s (mintime.sto)",
                       path, fig, need[k]);
  report_add_input(d, s, path, NULL);
  report_add_input(d, &d->sto[1], in->guess_solution,
                   " (the solution, whose header describes the guess)");
  char tf[32], err[32], guess[600];
  snprintf(tf, sizeof tf, "%#.4g", atof(report_meta(s, "tf")));
  snprintf(err, sizeof err, "%.3g", atof(report_meta(s, "terminal_error")));
  report_sig4_text(guess, sizeof guess,
                   report_meta(&d->sto[1], "initial_guess"));
  snprintf(d->caption, sizeof d->caption,
           "%s analog. %s of steepest descent (%s) for the minimum-time "
           "kip-up of Table 1: the shoulder and hip torques (ft-lb) with "
           "the admissible range between their limits along the trajectory "
           "(pale band), and the angle histories it produces (bottom); t_f = "
           "%s s, terminal error %s rad or rad/s (largest component), "
           "iteration %s. %s The starting guess: %s.",
           fig, what, report_guess_method, tf, err,
           report_meta(s, "iterations"), why, guess);
  return KIP_OK;
}

int load_fig13(const report_inputs *in, figure_data *d) {
  return load_guess(in, d, in->guess_initial, "Figure 13",
                    "The starting guess (iteration 0)",
                    "It misses Table 1's final state by the terminal error "
                    "above; the descent starts from there.");
}

int load_fig14(const report_inputs *in, figure_data *d) {
  return load_guess(in, d, in->guess_feasible, "Figure 14",
                    "The first iterate meeting the boundary conditions",
                    "It performs the kip-up within the tolerance but is "
                    "not optimal: the descent goes on shortening t_f "
                    "(Figures 15, 16).");
}

int draw_fig_guess(cairo_t *cr, const figure_data *d, double x, double y,
                   double w, double h) {
  const kip_sto *s = &d->sto[0];
  double hc = 0.64 * h, gap = 45, ha = h - hc - gap;
  char label[64];
  snprintf(label, sizeof label, "%s, iteration %s", report_guess_method,
           report_meta(s, "iterations"));
  const char *labels[1] = {label};
  static const int blue[1] = {1}; /* the palette's sd2, as on Figure 15 */
  int st = report_draw_controls(cr, s, 1, labels, blue, x, y, w, hc, 0);
  if (st)
    return st;
  static const char *const names[3] = {"phi", "theta", "psi"};
  double *t = report_column(s, "time"), *v[3];
  for (int k = 0; k < 3; k++)
    v[k] = report_column(s, names[k]);
  if (!t || !v[0] || !v[1] || !v[2]) {
    free(t), free(v[0]), free(v[1]), free(v[2]);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  kip_range_add(&xr, t, s->nrows);
  for (int k = 0; k < 3; k++) {
    for (size_t i = 0; i < s->nrows; i++)
      v[k][i] *= DEG;
    kip_range_add(&yr, v[k], s->nrows);
  }
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y + hc + gap, w, ha, xr, yr, 1, "time (s)",
                 "angle (deg)", "Angles");
  for (int k = 0; k < 3; k++)
    kip_axes_line(&ax, t, v[k], s->nrows, kip_style_series(k), names[k]);
  kip_axes_end(&ax);
  for (int k = 0; k < 3; k++)
    free(v[k]);
  free(t);
  return KIP_OK;
}

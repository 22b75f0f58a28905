/* The figures, in the order of the thesis. */
#include "kip_error.h"
#include "kip_limits.h"
#include "report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)

static double *scaled(const kip_sto *s, const char *col, double k) {
  double *v = report_column(s, col);
  for (size_t i = 0; v && i < s->nrows; i++)
    v[i] *= k;
  return v;
}

static kip_range range_of(const double *v, size_t n) {
  kip_range r;
  kip_range_init(&r);
  kip_range_add(&r, v, n);
  return r;
}

/* ---- Figure 6: the swing ------------------------------------------------- */

static int load_fig06(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->swing_validate, "Figure 6");
  if (st)
    return st;
  char src[700];
  report_source(src, sizeof src, &d->sto[0], in->swing_validate);
  const char *rms = kip_sto_meta(&d->sto[0], "rms_all");
  snprintf(d->caption, sizeof d->caption,
           "Figure 6 analog. Swinging motion: measured phi (curve 1) and phi "
           "computed by the verification model from the measured theta and "
           "psi in one continuous integration (curve 2). RMS difference %.2f "
           "deg. The performer's inertias differ from the model's by up to "
           "8 %%, which shows as a slow drift in amplitude and phase.\n"
           "Input: %s.",
           rms ? atof(rms) * DEG : NAN, src);
  return KIP_OK;
}

static int draw_fig06(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  const kip_sto *s = &d->sto[0];
  double *t = report_column(s, "time"), *m = scaled(s, "phi", DEG);
  double *c = scaled(s, "phi_c1", DEG);
  if (!t || !m || !c) {
    free(t), free(m), free(c);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range yr = range_of(m, s->nrows);
  kip_range_add(&yr, c, s->nrows);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, range_of(t, s->nrows), yr, 1, "time (s)",
                 "phi (deg)", "Swing: measured and computed phi");
  kip_axes_line(&ax, t, m, s->nrows, kip_style_series(0), "1  measured");
  kip_axes_line(&ax, t, c, s->nrows, kip_style_series(1),
                "2  computed, one integration");
  kip_axes_end(&ax);
  free(t), free(m), free(c);
  return KIP_OK;
}

/* ---- Figure 7: the kip-up, restarted --------------------------------------
 */

static int load_fig07(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->kipup_restarts, "Figure 7");
  if (!st)
    st = report_load_sto(d, in->kipup_validate, "Figure 7");
  if (st)
    return st;
  char src1[700], src2[700];
  report_source(src1, sizeof src1, &d->sto[0], in->kipup_restarts);
  report_source(src2, sizeof src2, &d->sto[1], in->kipup_validate);
  const char *r1 = kip_sto_meta(&d->sto[0], "rms_all");
  const char *r2 = kip_sto_meta(&d->sto[1], "rms_all");
  snprintf(d->caption, sizeof d->caption,
           "Figure 7 analog. Kip-up: measured phi (curve 1) and phi computed "
           "by the verification model, restarted from the measurement at "
           "several points (curves 2, 3, ..., one style each), with the "
           "single continuous integration in grey. RMS difference %.2f deg "
           "with restarts, %.2f deg without: each restart removes the error "
           "accumulated before it, as in the thesis.\n"
           "Inputs: %s; %s.",
           r1 ? atof(r1) * DEG : NAN, r2 ? atof(r2) * DEG : NAN, src1, src2);
  return KIP_OK;
}

/* Styles for restart segments: the palette without its grey (index 3),
 * which marks the one-integration curve. */
static kip_style segment_style(int k) {
  static const int idx[] = {1, 2, 4, 5, 0};
  return kip_style_series(idx[(k - 1) % 5]);
}

static int draw_fig07(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  const kip_sto *s = &d->sto[0], *one = &d->sto[1];
  double *t = report_column(s, "time"), *m = scaled(s, "phi", DEG);
  double *t1 = report_column(one, "time"), *c1 = scaled(one, "phi_c1", DEG);
  double *m1 = scaled(one, "phi", DEG);
  if (!t || !m || !t1 || !c1 || !m1) {
    free(t), free(m), free(t1), free(c1), free(m1);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range yr = range_of(m, s->nrows);
  kip_range_add(&yr, c1, one->nrows);
  int nseg = 0; /* the phi_cK columns: "phi_c" and digits only (not
                   phi_computed_sdK) */
  for (size_t j = 0; j < s->ncols; j++) {
    const char *nm = s->colnames[j];
    nseg += strncmp(nm, "phi_c", 5) == 0 && nm[5] &&
            strspn(nm + 5, "0123456789") == strlen(nm + 5);
  }
  double h1 = 0.6 * h, h2 = h - h1 - 45;
  kip_style grey = kip_style_series(3);
  grey.r = grey.g = grey.b = 0.65;
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h1, range_of(t, s->nrows), yr, 1, NULL,
                 "phi (deg)", "Kip-up: measured and computed phi");
  kip_axes_line(&ax, t1, c1, one->nrows, grey, "computed, no restart");
  kip_axes_line(&ax, t, m, s->nrows, kip_style_series(0), "1  measured");
  kip_range er;
  kip_range_init(&er);
  double *err[64] = {0};
  for (int k = 1; k <= nseg && k < 64; k++) {
    char col[16], label[48];
    snprintf(col, sizeof col, "phi_c%d", k);
    double *c = scaled(s, col, DEG);
    if (!c) {
      kip_axes_end(&ax);
      for (int j = 1; j < k; j++)
        free(err[j]);
      free(t), free(m), free(t1), free(c1), free(m1);
      return kip_error(KIP_ESYSTEM, "out of memory");
    }
    snprintf(label, sizeof label, "%d  computed from restart %d", k + 1, k);
    kip_axes_line(&ax, t, c, s->nrows, segment_style(k), label);
    err[k] = c;
    for (size_t i = 0; i < s->nrows; i++)
      c[i] -= m[i];
    kip_range_add(&er, c, s->nrows);
  }
  kip_axes_end(&ax);
  for (size_t i = 0; i < one->nrows; i++)
    c1[i] -= m1[i];
  kip_range_add(&er, c1, one->nrows);
  kip_axes_begin(&ax, cr, x, y + h1 + 45, w, h2, range_of(t, s->nrows), er, 1,
                 "time (s)", "computed - measured (deg)", "Difference");
  kip_axes_hline(&ax, 0, kip_style_band(3), NULL);
  kip_axes_line(&ax, t1, c1, one->nrows, grey, NULL);
  for (int k = 1; k <= nseg && k < 64; k++) {
    kip_axes_line(&ax, t, err[k], s->nrows, segment_style(k), NULL);
    free(err[k]);
  }
  kip_axes_end(&ax);
  free(t), free(m), free(t1), free(c1), free(m1);
  return KIP_OK;
}

/* ---- Figure 8: the control limits ------------------------------------------
 */

static int load_fig08(const report_inputs *in, figure_data *d) {
  kip_limits lim;
  int st = kip_limits_read(in->limits, &lim);
  if (st)
    return kip_error(st, "Figure 8 needs %s: %s", in->limits,
                     kip_error_message());
  /* Tabulate with the library's own functions: the curves are what the
   * optimizer uses, not a second implementation. */
  static const char *cols[] = {"time", "S1lo", "S1hi", "S2lo", "S2hi"};
  kip_sto *s = &d->sto[d->nsto++];
  st = kip_sto_init(s, "limits", 5, cols);
  for (int k = 0; !st && k <= 400; k++) {
    double a = -1.0 + 4.0 * k / 400, X[KIP_NX] = {0}, lo[2], hi[2];
    X[KIP_THETA] = X[KIP_PSI] = a;
    kip_limits_eval(&lim, X, lo, hi, NULL, NULL);
    double row[5] = {a, lo[0], hi[0], lo[1], hi[1]};
    st = kip_sto_append_row(s, row);
  }
  if (st)
    return kip_error(st, "Figure 8: %s", kip_error_message());
  snprintf(d->caption, sizeof d->caption,
           "Figure 8 analog. Control limit functions: shoulder torque limits "
           "against theta (left) and hip torque limits against psi (right), "
           "in ft-lb as the thesis drew them. Upper limits are clipped at "
           "zero from below and lower limits from above; flat pieces are the "
           "caps. The thesis's own figure is lost: these are the "
           "reconstructed polynomials of docs/model.md section 5.3.\n"
           "Input: %s.",
           in->limits);
  return KIP_OK;
}

static int draw_fig08(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  const kip_sto *s = &d->sto[0];
  const double ftlb = 1.3558179483;
  double *a = scaled(s, "time", DEG);
  if (!a)
    return kip_error(KIP_ESYSTEM, "out of memory");
  const char *names[2][2] = {{"S1lo", "S1hi"}, {"S2lo", "S2hi"}};
  const char *xl[2] = {"theta (deg)", "psi (deg)"};
  const char *tt[2] = {"Shoulder", "Hip"};
  double pw = (w - 60) / 2;
  for (int p = 0; p < 2; p++) {
    double *lo = scaled(s, names[p][0], 1 / ftlb);
    double *hi = scaled(s, names[p][1], 1 / ftlb);
    if (!lo || !hi) {
      free(lo), free(hi), free(a);
      return kip_error(KIP_ESYSTEM, "out of memory");
    }
    kip_range yr = range_of(lo, s->nrows);
    kip_range_add(&yr, hi, s->nrows);
    kip_axes ax;
    kip_axes_begin(&ax, cr, x + p * (pw + 60), y, pw, h, range_of(a, s->nrows),
                   yr, 1, xl[p], "torque (ft-lb)", tt[p]);
    kip_axes_hline(&ax, 0, kip_style_series(3), NULL);
    kip_axes_line(&ax, a, hi, s->nrows, kip_style_series(0), "upper");
    kip_axes_line(&ax, a, lo, s->nrows, kip_style_series(1), "lower");
    kip_axes_end(&ax);
    free(lo), free(hi);
  }
  free(a);
  return KIP_OK;
}

/* ---- Figure 10: quasilinearization on the example
 * ---------------------------- */

static int load_fig10(const report_inputs *in, figure_data *d) {
  char srcs[3][700];
  for (int k = 0; k < 3; k++) {
    int st = report_load_sto(d, in->quasi_example[k], "Figure 10");
    if (st)
      return st;
    report_source(srcs[k], sizeof srcs[k], &d->sto[k], in->quasi_example[k]);
  }
  snprintf(d->caption, sizeof d->caption,
           "Figure 10 analog. Modified quasilinearization on the example "
           "problem (x1' = x2, x2' = u, |u| <= 1, from (0,0) to (1,0)) with "
           "25 intervals, solved at fixed t_f = %s, %s and %s s from a "
           "deliberately poor guess; the exact minimum-time control (u = +1, "
           "then -1 at t = 1, t_f = 2) in grey. As t_f approaches 2 the "
           "saturation ramp steepens towards the bang-bang switch; at 2.00 "
           "the matrix C is singular.\nInputs: %s; %s; %s.",
           kip_sto_meta(&d->sto[0], "tf"), kip_sto_meta(&d->sto[1], "tf"),
           kip_sto_meta(&d->sto[2], "tf"), srcs[0], srcs[1], srcs[2]);
  return KIP_OK;
}

static int draw_fig10(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  double ph = (h - 50) / 2;
  const char *cols[2] = {"u", "x1"};
  const char *yl[2] = {"u", "x1"};
  for (int p = 0; p < 2; p++) {
    kip_range xr, yr;
    kip_range_init(&xr);
    kip_range_init(&yr);
    kip_range_add_value(&xr, 0);
    kip_range_add_value(&xr, 2.25);
    kip_range_add_value(&yr, p == 0 ? -1.1 : 0);
    kip_range_add_value(&yr, p == 0 ? 1.1 : 1);
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + p * (ph + 50), w, ph, xr, yr, 1, "time (s)",
                   yl[p], p == 0 ? "Control" : "Position x1");
    /* the exact solution */
    double te[201], ve[201];
    for (int k = 0; k <= 200; k++) {
      te[k] = 2.0 * k / 200;
      ve[k] = p == 0 ? (te[k] < 1 ? 1 : -1)
                     : (te[k] < 1 ? te[k] * te[k] / 2
                                  : -1 + 2 * te[k] - te[k] * te[k] / 2);
    }
    kip_style grey = kip_style_series(3);
    grey.r = grey.g = grey.b = 0.6;
    grey.width = 3;
    kip_axes_line(&ax, te, ve, 201, grey, "exact, t_f = 2");
    for (int k = 0; k < 3; k++) {
      const kip_sto *s = &d->sto[k];
      double *t = report_column(s, "time"), *v = report_column(s, cols[p]);
      if (!t || !v) {
        free(t), free(v);
        kip_axes_end(&ax);
        return kip_error(KIP_ESYSTEM, "out of memory");
      }
      char label[48];
      snprintf(label, sizeof label, "t_f = %s", kip_sto_meta(s, "tf"));
      kip_axes_line(&ax, t, v, s->nrows, kip_style_series(k == 2 ? 0 : k + 1),
                    label);
      free(t), free(v);
    }
    kip_axes_end(&ax);
  }
  return KIP_OK;
}

/* ---- Figure 18: measured minus model angle
 * -------------------------------------- */

static int load_fig18(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->kipup_motion, "Figure 18");
  if (st)
    return st;
  const kip_sto *s = &d->sto[0];
  if (kip_sto_col(s, "theta_link") < 0 || kip_sto_col(s, "psi_link") < 0)
    return kip_error(KIP_EINPUT,
                     "%s: Figure 18 needs columns theta_link and psi_link "
                     "(a motion from kip-optimize simulate)",
                     in->kipup_motion);
  char src[700];
  report_source(src, sizeof src, s, in->kipup_motion);
  snprintf(d->caption, sizeof d->caption,
           "Figure 18 analog. Difference between the measured angle (the "
           "torso tape's line) and the model's angle (the shoulder-hip line) "
           "over the kip-up, caused by the performer's torso flexing. "
           "%s.\nInput: %s.",
           kip_sto_meta(s, "performer") ? kip_sto_meta(s, "performer") : "",
           src);
  return KIP_OK;
}

static int draw_fig18(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  const kip_sto *s = &d->sto[0];
  double *t = report_column(s, "time");
  double *th = report_column(s, "theta"), *tl = report_column(s, "theta_link");
  double *ps = report_column(s, "psi"), *pl = report_column(s, "psi_link");
  if (!t || !th || !tl || !ps || !pl) {
    free(t), free(th), free(tl), free(ps), free(pl);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  for (size_t i = 0; i < s->nrows; i++) {
    th[i] = (th[i] - tl[i]) * DEG;
    ps[i] = (ps[i] - pl[i]) * DEG;
  }
  kip_range yr = range_of(th, s->nrows);
  kip_range_add(&yr, ps, s->nrows);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, range_of(t, s->nrows), yr, 1, "time (s)",
                 "measured - model (deg)",
                 "Torso deformation seen in the joint angles");
  kip_axes_line(&ax, t, th, s->nrows, kip_style_series(0), "theta");
  kip_axes_line(&ax, t, ps, s->nrows, kip_style_series(1), "psi");
  kip_axes_end(&ax);
  free(t), free(th), free(tl), free(ps), free(pl);
  return KIP_OK;
}

/* The report's pages after the title page, in the order of the study;
 * the table of errors closes it. */
const figure report_figures[] = {
    {"overlay", "The digitizing: a sample of kip-digitize's overlay",
     load_fig_overlay, draw_fig_overlay},
    {"fig05", "Figure 5: measured and smoothed angles of the kip-up",
     load_fig05, draw_fig05},
    {"fig06", "Figure 6: swinging motion", load_fig06, draw_fig06},
    {"fig07", "Figure 7: kip-up with restarts", load_fig07, draw_fig07},
    {"fig08", "Figure 8: control limit functions", load_fig08, draw_fig08},
    {"fig10", "Figure 10: quasilinearization, example", load_fig10, draw_fig10},
    {"fig12", "Figure 12: steepest descent, example", load_fig12, draw_fig12},
    {"fig13", "Figure 13: the starting guess of the minimum-time kip-up",
     load_fig13, draw_fig_guess},
    {"fig14",
     "Figure 14: a non-optimal control meeting the boundary "
     "conditions",
     load_fig14, draw_fig_guess},
    {"fig15", "Figures 15-16: minimum-time controls and their limits",
     load_fig_controls, draw_fig_controls},
    {"fig17", "Figure 17: angle histories of the minimum-time kip-up",
     load_fig_angles, draw_fig_angles},
    {"fig18", "Figure 18: measured vs model angle", load_fig18, draw_fig18},
    {"stops", "The minimum time against the joint stops' torque bound",
     load_fig_stops, draw_fig_stops},
    {"sticks", "Stick figures: the film's kip-up and the minimum-time one",
     load_fig_sticks, draw_fig_sticks},
    {"convergence", "Convergence of the minimum-time methods",
     load_fig_convergence, draw_fig_convergence},
    {"errors", "Table of errors per stage", load_errors_table,
     draw_errors_table},
};
const int report_nfigures = sizeof report_figures / sizeof report_figures[0];
_Static_assert(sizeof report_figures / sizeof report_figures[0] <=
                   REPORT_MAX_FIGURES,
               "raise REPORT_MAX_FIGURES");

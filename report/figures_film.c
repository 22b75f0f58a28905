/* The film's figures: a sample of kip-digitize's overlay (what the
 * digitizing saw) and Figure 5 (the digitized and the smoothed angles with
 * the smoothing's +-1 sd band). */
#include "kip_error.h"
#include "report.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)

/* ---- the digitizing overlay sample -----------------------------------------
 */

int load_fig_overlay(const report_inputs *in, figure_data *d) {
  /* The PNG carries no header: its provenance is the angles' (the same
   * kip-digitize run writes both). */
  int st = report_load_sto(d, in->angles, "the digitizing overlay page");
  if (st)
    return st;
  cairo_surface_t *img = cairo_image_surface_create_from_png(in->overlay_png);
  cairo_status_t cs = cairo_surface_status(img);
  if (cs != CAIRO_STATUS_SUCCESS) {
    cairo_surface_destroy(img);
    /* cairo reports a file that is not a PNG as "out of memory". */
    return kip_error(KIP_EINPUT, "the digitizing overlay page needs %s: %s",
                     in->overlay_png,
                     cs == CAIRO_STATUS_FILE_NOT_FOUND ? "no such file"
                                                       : "not a readable PNG");
  }
  d->image = img;
  report_add_input(d, NULL, in->overlay_png,
                   " (four frames of the overlay, written by the run below)");
  report_add_input(d, &d->sto[0], in->angles,
                   " (the angles of that run, printed under each frame)");
  snprintf(d->caption, sizeof d->caption,
           "The digitizing, as kip-digitize saw it: four frames of the %s "
           "spread over the kip-up, with the fitted tape lines (red: arm, "
           "green: torso, blue: legs), the bar (magenta circle) and the "
           "vertical of the window edge (yellow); each frame's angles are "
           "printed under it. Where a tape is hidden or ambiguous no line is "
           "drawn and the angle is NaN (%s frames with all three angles). "
           "The full overlay, every n-th frame, is the PDF beside it.",
           in->prov.synthetic ? "synthetic take (rendered, not filmed)"
                              : "film",
           report_meta(&d->sto[0], "valid_frames"));
  return KIP_OK;
}

int draw_fig_overlay(cairo_t *cr, const figure_data *d, double x, double y,
                     double w, double h) {
  /* The full text width, the aspect ratio kept. */
  x -= 44;
  w += 44;
  double iw = cairo_image_surface_get_width(d->image);
  double ih = cairo_image_surface_get_height(d->image);
  double k = fmin(w / iw, h / ih);
  cairo_save(cr);
  cairo_translate(cr, x + (w - k * iw) / 2, y);
  cairo_scale(cr, k, k);
  cairo_set_source_surface(cr, d->image, 0, 0);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.5);
  cairo_rectangle(cr, x + (w - k * iw) / 2, y, k * iw, k * ih);
  cairo_stroke(cr);
  kip_plot_note_box(cr, x + (w - k * iw) / 2, y, k * iw, k * ih);
  return KIP_OK;
}

/* ---- Figure 5: digitized and smoothed angles, rates, accelerations -------
 * The thesis (Ch. 2) found its film's rates off by more than 30 % and its
 * second derivatives by more than 100 %; the spline's derivatives are
 * drawn beside the true ones (the synthetic take's source motion at each
 * frame's mid-exposure, from the truth file), and their RMS errors as a
 * share of the RMS rate and acceleration are computed here. */

static const char *const fig05_angles[2] = {"theta", "psi"};

/* d->sto: the digitized angles, the smoothed series, and for a synthetic
 * take its truth and the motion it was rendered from. */
enum { F5_ANGLES, F5_SMOOTHED, F5_TRUTH, F5_MOTION };

/* A gap of at most this many frames has its band drawn across it in the
 * residual panel; a longer one breaks it (its sd is said in the caption). */
enum { FIG05_SHORT_GAP = 8 };

static int fig05_has_truth(const figure_data *d) {
  return d->nsto > F5_MOTION;
}

/* The true value of motion column col at every smoothed row (frame f: the
 * motion at the truth's mid-exposure time of frame f), NaN where the truth
 * has no such frame. */
static void fig05_true_at_frames(const figure_data *d, const char *col,
                                 double *out) {
  const kip_sto *s = &d->sto[F5_SMOOTHED], *tr = &d->sto[F5_TRUTH];
  const kip_sto *mo = &d->sto[F5_MOTION];
  for (size_t i = 0; i < s->nrows; i++)
    out[i] = NAN;
  int jf = kip_sto_col(tr, "frame"), jm = kip_sto_col(mo, col);
  for (size_t r = 0; r < tr->nrows; r++) {
    double f = kip_sto_at(tr, r, (size_t)jf);
    if (f >= 0 && f < (double)s->nrows && f == floor(f))
      out[(size_t)f] = report_at_time(mo, jm, kip_sto_at(tr, r, 0));
  }
}

/* The RMS of smoothed - true over the RMS of true, in %, of column col
 * (theta_dot, psi_ddot, ...), over the frames where both are finite. */
static int fig05_error_pct(const figure_data *d, const char *col, double *pct,
                           int *n) {
  const kip_sto *s = &d->sto[F5_SMOOTHED];
  double *tv = malloc(sizeof *tv * (s->nrows ? s->nrows : 1));
  if (!tv)
    return kip_error(KIP_ESYSTEM, "out of memory");
  fig05_true_at_frames(d, col, tv);
  int js = kip_sto_col(s, col);
  double e2 = 0, t2 = 0;
  *n = 0;
  for (size_t i = 0; i < s->nrows; i++) {
    double est = kip_sto_at(s, i, (size_t)js);
    if (isfinite(est) && isfinite(tv[i])) {
      e2 += (est - tv[i]) * (est - tv[i]);
      t2 += tv[i] * tv[i];
      ++*n;
    }
  }
  free(tv);
  *pct = t2 > 0 ? 100 * sqrt(e2 / t2) : NAN;
  return KIP_OK;
}

/* Columns a series must have for Figure 5: names ends with NULL. */
static int fig05_need(const kip_sto *s, const char *path, const char *what,
                      const char *const *names) {
  for (; *names; names++)
    if (kip_sto_col(s, *names) < 0)
      return kip_error(KIP_EINPUT, "%s: Figure 5 needs a column %s (%s)", path,
                       *names, what);
  return KIP_OK;
}

static const char *const f5_angle_cols[] = {"theta", "psi", NULL};
static const char *const f5_smooth_cols[] = {
    "theta",         "theta_sd",    "theta_dot", "theta_dot_sd", "theta_ddot",
    "theta_ddot_sd", "psi",         "psi_sd",    "psi_dot",      "psi_dot_sd",
    "psi_ddot",      "psi_ddot_sd", NULL};
static const char *const f5_truth_cols[] = {"frame", NULL};
static const char *const f5_motion_cols[] = {"theta_dot", "theta_ddot",
                                             "psi_dot", "psi_ddot", NULL};

/* A synthetic take's truth and source motion (F5_TRUTH, F5_MOTION); with
 * --take-only a source that is not there leaves the true rates out
 * (*why says so), otherwise it stops the report. */
static int fig05_load_truth(const report_inputs *in, figure_data *d, char *why,
                            size_t cap) {
  *why = '\0';
  if (!in->prov.synthetic)
    return snprintf(why, cap,
                    "a take without a truth file (film) has no "
                    "true rates to compare"),
           KIP_OK;
  const char *src = *in->prov.source ? in->prov.source : in->kipup_motion;
  int st = report_load_sto(d, in->truth, "Figure 5");
  if (!st)
    st = fig05_need(&d->sto[F5_TRUTH], in->truth, "the truth file",
                    f5_truth_cols);
  if (!st)
    st = report_load_sto(d, src, "Figure 5");
  if (st && in->skip_missing && report_missing_file(kip_error_message())) {
    snprintf(why, cap,
             "the take's source motion %s is not there, so its "
             "true rates are not drawn",
             src);
    while (d->nsto > F5_TRUTH)
      kip_sto_free(&d->sto[--d->nsto]);
    return KIP_OK;
  }
  if (!st)
    st = fig05_need(&d->sto[F5_MOTION], src, "the source motion",
                    f5_motion_cols);
  if (!st) {
    report_add_input(d, &d->sto[F5_TRUTH], in->truth,
                     " (the true frame times)");
    report_add_input(d, &d->sto[F5_MOTION], src,
                     " (the true rates and accelerations)");
  }
  return st;
}

/* The caption's sentence on the rates: ours beside the thesis's. */
static int fig05_rates_text(const figure_data *d, const char *why, char *buf,
                            size_t cap) {
  if (!fig05_has_truth(d))
    return snprintf(buf, cap,
                    " The thesis found its film's rates off by more than "
                    "30 %% and its second derivatives by more than 100 %% "
                    "(Ch. 2); here %s.",
                    why),
           KIP_OK;
  static const char *const cols[4] = {"theta_dot", "psi_dot", "theta_ddot",
                                      "psi_ddot"};
  double pct[4];
  int n[4], st = KIP_OK;
  for (int k = 0; k < 4 && !st; k++)
    st = fig05_error_pct(d, cols[k], &pct[k], &n[k]);
  if (st)
    return st;
  snprintf(buf, cap,
           " The thesis found its film's rates off by more than 30 %% and "
           "its second derivatives by more than 100 %% (Ch. 2). Here, over "
           "the %d frames, the smoothed rates' RMS error is %.3g %% (theta) "
           "and %.3g %% (psi) of the RMS true rate, the accelerations' "
           "%.3g %% and %.3g %% of the RMS true acceleration (true: the "
           "simulated kip-up the take was rendered from, at each frame's "
           "mid-exposure; lines in black).",
           n[0], pct[0], pct[1], pct[2], pct[3]);
  return KIP_OK;
}

/* "sigma 0.04 deg" or what the spline was weighted by instead. */
static void fig05_sigma_text(const kip_sto *s, char *buf, size_t cap) {
  const char *sig = kip_sto_meta(s, "sigma");
  if (!sig)
    sig = kip_sto_meta(s, "theta.sigma");
  char *end = NULL;
  double v = sig ? strtod(sig, &end) : NAN;
  if (sig && end != sig && !*end)
    snprintf(buf, cap, "sigma %.3g deg (%s)", v * DEG,
             report_meta(s, "sigma_from"));
  else
    snprintf(buf, cap, "weighted by the claimed sd per frame (%s; sd_scale %s)",
             report_meta(s, "theta.sd_claim"), report_meta(s, "sd_scale"));
}

/* flag[i] = 1 where smoothed row i lies in a gap of angle a's digitized
 * series longer than FIG05_SHORT_GAP frames (there the residual panel's
 * band is broken, not drawn off the panel). */
static void fig05_long_gaps(const figure_data *d, int a, unsigned char *flag) {
  const kip_sto *m = &d->sto[F5_ANGLES], *s = &d->sto[F5_SMOOTHED];
  int jm = kip_sto_col(m, fig05_angles[a]);
  size_t i = 0;
  while (i < s->nrows) {
    size_t k = i;
    while (k < s->nrows && isnan(report_at_time(m, jm, kip_sto_at(s, k, 0))))
      k++;
    for (size_t j = i; j < k; j++)
      flag[j] = k - i > FIG05_SHORT_GAP;
    if (k == i)
      flag[k++] = 0;
    i = k;
  }
}

/* The caption's note on gaps too long for the residual panel's band:
 * "" when there are none. */
static int fig05_gap_text(const figure_data *d, char *buf, size_t cap) {
  const kip_sto *s = &d->sto[F5_SMOOTHED];
  unsigned char *gap = malloc(s->nrows ? s->nrows : 1);
  if (!gap)
    return kip_error(KIP_ESYSTEM, "out of memory");
  double worst = 0;
  for (int a = 0; a < 2; a++) {
    char sdname[32];
    snprintf(sdname, sizeof sdname, "%s_sd", fig05_angles[a]);
    int js = kip_sto_col(s, sdname);
    fig05_long_gaps(d, a, gap);
    for (size_t i = 0; i < s->nrows; i++)
      if (gap[i])
        worst = fmax(worst, kip_sto_at(s, i, (size_t)js) * DEG);
  }
  free(gap);
  buf[0] = '\0';
  if (worst > 0)
    snprintf(buf, cap,
             " Over gaps longer than %d frames the residuals' band is left "
             "out (its sd there reaches %.3g deg).",
             FIG05_SHORT_GAP, worst);
  return KIP_OK;
}

int load_fig05(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->angles, "Figure 5");
  if (!st)
    st = report_load_sto(d, in->smoothed, "Figure 5");
  if (!st)
    st = fig05_need(&d->sto[F5_ANGLES], in->angles, "kip-digitize",
                    f5_angle_cols);
  if (!st)
    st = fig05_need(&d->sto[F5_SMOOTHED], in->smoothed, "kip-smooth",
                    f5_smooth_cols);
  if (st)
    return st;
  report_add_input(d, &d->sto[F5_ANGLES], in->angles,
                   " (the digitized angles, points)");
  report_add_input(d, &d->sto[F5_SMOOTHED], in->smoothed,
                   " (the smoothed angles, rates, accelerations)");
  char why[700], rates[1200], gaps[200];
  if ((st = fig05_load_truth(in, d, why, sizeof why)) ||
      (st = fig05_rates_text(d, why, rates, sizeof rates)) ||
      (st = fig05_gap_text(d, gaps, sizeof gaps)))
    return st;
  const kip_sto *m = &d->sto[F5_ANGLES], *s = &d->sto[F5_SMOOTHED];
  double band[2] = {0, 0};
  int nmeas[2] = {0, 0};
  for (int a = 0; a < 2; a++) {
    char sd[32];
    snprintf(sd, sizeof sd, "%s_sd", fig05_angles[a]);
    int jm = kip_sto_col(m, fig05_angles[a]), js = kip_sto_col(s, sd);
    for (size_t i = 0; i < m->nrows; i++)
      nmeas[a] += !isnan(kip_sto_at(m, i, (size_t)jm));
    if ((st = report_median_col(s, js, &band[a])))
      return st;
    band[a] *= DEG;
  }
  /* The kind of sd is the first word of kip-smooth's sd= note. */
  char sdkind[32], sigma[300];
  snprintf(sdkind, sizeof sdkind, "%s", report_meta(s, "sd"));
  sdkind[strcspn(sdkind, " (:")] = '\0';
  fig05_sigma_text(s, sigma, sizeof sigma);
  /* "digitized from the synthetic take" or "film": what the points are */
  snprintf(d->label[0], sizeof d->label[0], "%s", report_film_words(in));
  snprintf(d->caption, sizeof d->caption,
           "Figure 5 analog. The kip-up's theta (blue, circles) and psi "
           "(orange, triangles) %s (points; %d and %d of %zu frames, gaps "
           "where a tape is hidden) and smoothed (lines); below, digitized - "
           "smoothed with the smoothing's +-1 sd band about zero (theta's "
           "shaded, psi's as its edges; median sd %.3g deg theta, %.3g deg "
           "psi: too narrow to see beside a 200 deg motion), which widens "
           "over the gaps where the spline is unconstrained;%s then the "
           "rates and the accelerations, the spline's derivatives, each with "
           "its +-1 sd band.%s Smoothing: %s %s, parameter chosen by %s, %s, "
           "sd = %s.",
           d->label[0], nmeas[0], nmeas[1], m->nrows, band[0], band[1], gaps,
           rates, report_meta(s, "method"), report_meta(s, "order"),
           report_meta(s, "chosen_by"), sigma, sdkind);
  return KIP_OK;
}

/* The points' legend: "digitized from the synthetic take" already says
 * what they are; film's points are "digitized film". */
static const char *in_words_noun(const figure_data *d) {
  return strncmp(d->label[0], "digitized", 9) ? "digitized " : "";
}

/* theta and psi: digitized (points) and smoothed (lines). */
static void fig05_angle_panel(cairo_t *cr, const figure_data *d, report_pool *p,
                              double x, double y, double w, double h,
                              kip_range xr) {
  const kip_sto *m = &d->sto[F5_ANGLES], *s = &d->sto[F5_SMOOTHED];
  double *tm = report_pool_col(p, m, "time", 1);
  double *ts = report_pool_col(p, s, "time", 1);
  double *vm[2], *vs[2];
  kip_range yr;
  kip_range_init(&yr);
  for (int a = 0; a < 2; a++) {
    vm[a] = report_pool_col(p, m, fig05_angles[a], DEG);
    vs[a] = report_pool_col(p, s, fig05_angles[a], DEG);
    if (p->oom)
      return;
    kip_range_add(&yr, vm[a], m->nrows);
    kip_range_add(&yr, vs[a], s->nrows);
  }
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, xr, yr, 1, NULL, "angle (deg)",
                 "theta (torso from the arm line) and psi (legs from the "
                 "torso line)");
  for (int a = 0; a < 2; a++)
    kip_axes_line(&ax, ts, vs[a], s->nrows, kip_style_series(1 + a), NULL);
  for (int a = 0; a < 2; a++) {
    char l[200];
    kip_style pt = kip_style_series(1 + a);
    pt.marker = a ? 3 : 1;
    snprintf(l, sizeof l, "%s %s%s", fig05_angles[a], in_words_noun(d),
             d->label[0]);
    kip_axes_points(&ax, tm, vm[a], m->nrows, pt, l);
  }
  kip_axes_end(&ax);
}

/* digitized - smoothed with the +-1 sd band about zero: theta's shaded,
 * psi's as its two edges, so that neither hides the other; drawn across
 * short gaps, broken over long ones. */
static void fig05_residual_panel(cairo_t *cr, const figure_data *d,
                                 report_pool *p, double x, double y, double w,
                                 double h, kip_range xr) {
  const kip_sto *m = &d->sto[F5_ANGLES], *s = &d->sto[F5_SMOOTHED];
  double *tm = report_pool_col(p, m, "time", 1);
  double *ts = report_pool_col(p, s, "time", 1);
  double *res[2], *lo[2], *hi[2];
  unsigned char *gap = malloc(s->nrows ? s->nrows : 1);
  kip_range rr;
  kip_range_init(&rr);
  for (int a = 0; a < 2 && gap; a++) {
    char sdname[32];
    snprintf(sdname, sizeof sdname, "%s_sd", fig05_angles[a]);
    res[a] = report_pool_col(p, m, fig05_angles[a], DEG);
    double *sd = report_pool_col(p, s, sdname, DEG);
    lo[a] = report_pool_new(p, s->nrows), hi[a] = report_pool_new(p, s->nrows);
    if (p->oom)
      break;
    int js = kip_sto_col(s, fig05_angles[a]);
    for (size_t i = 0; i < m->nrows; i++)
      res[a][i] -= report_at_time(s, js, tm[i]) * DEG;
    fig05_long_gaps(d, a, gap);
    for (size_t i = 0; i < s->nrows; i++) {
      lo[a][i] = gap[i] ? NAN : -sd[i];
      hi[a][i] = gap[i] ? NAN : sd[i];
    }
    kip_range_add(&rr, res[a], m->nrows);
    kip_range_add(&rr, lo[a], s->nrows);
    kip_range_add(&rr, hi[a], s->nrows);
  }
  if (!gap)
    p->oom = 1;
  free(gap);
  if (p->oom)
    return;
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, xr, rr, 1, NULL, "residual (deg)",
                 "Residuals: digitized - smoothed");
  /* No legend: the styles are the angle panel's, and a legend would sit
   * in the gaps, where the points are fewest and the band is widest. */
  kip_axes_band(&ax, ts, lo[0], hi[0], s->nrows, kip_style_band(1), NULL);
  kip_style edge = kip_style_series(2);
  edge.width = 0.8;
  kip_axes_line(&ax, ts, lo[1], s->nrows, edge, NULL);
  kip_axes_line(&ax, ts, hi[1], s->nrows, edge, NULL);
  kip_axes_hline(&ax, 0, kip_style_series(3), NULL);
  kip_style pt = kip_style_series(1), ps = kip_style_series(2);
  pt.marker = 1;
  ps.marker = 3;
  kip_axes_points(&ax, tm, res[0], m->nrows, pt, NULL);
  kip_axes_points(&ax, tm, res[1], m->nrows, ps, NULL);
  kip_axes_end(&ax);
}

/* The rates (suffix "_dot") or accelerations ("_ddot") of theta and psi:
 * the spline's with their +-1 sd bands, and the true ones when the take
 * is synthetic; the legend on the rates only (last: the accelerations,
 * in the same styles, with the time axis's label). */
static void fig05_derivative_panel(cairo_t *cr, const figure_data *d,
                                   report_pool *p, double x, double y, double w,
                                   double h, kip_range xr, const char *suffix,
                                   int last) {
  const kip_sto *s = &d->sto[F5_SMOOTHED];
  double *ts = report_pool_col(p, s, "time", 1);
  double *v[2], *lo[2], *hi[2], *tv[2] = {NULL, NULL};
  kip_range yr;
  kip_range_init(&yr);
  for (int a = 0; a < 2; a++) {
    char col[32], sdc[40];
    snprintf(col, sizeof col, "%s%s", fig05_angles[a], suffix);
    snprintf(sdc, sizeof sdc, "%s_sd", col);
    v[a] = report_pool_col(p, s, col, DEG);
    double *sd = report_pool_col(p, s, sdc, DEG);
    lo[a] = report_pool_new(p, s->nrows), hi[a] = report_pool_new(p, s->nrows);
    if (fig05_has_truth(d) && (tv[a] = report_pool_new(p, s->nrows)))
      fig05_true_at_frames(d, col, tv[a]);
    if (p->oom)
      return;
    for (size_t i = 0; i < s->nrows; i++) {
      lo[a][i] = v[a][i] - sd[i];
      hi[a][i] = v[a][i] + sd[i];
      if (tv[a])
        tv[a][i] *= DEG;
    }
    kip_range_add(&yr, lo[a], s->nrows);
    kip_range_add(&yr, hi[a], s->nrows);
    if (tv[a])
      kip_range_add(&yr, tv[a], s->nrows);
  }
  int acc = !strcmp(suffix, "_ddot");
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h, xr, yr, 1, last ? "time (s)" : NULL,
                 acc ? "acceleration (deg/s^2)" : "rate (deg/s)",
                 acc ? "Accelerations" : "Rates");
  for (int a = 0; a < 2; a++)
    kip_axes_band(&ax, ts, lo[a], hi[a], s->nrows, kip_style_band(1 + a), NULL);
  for (int a = 0; a < 2; a++) {
    char l[64];
    snprintf(l, sizeof l, "%s, smoothed +-1 sd", fig05_angles[a]);
    kip_axes_line(&ax, ts, v[a], s->nrows, kip_style_series(1 + a),
                  last ? NULL : l);
  }
  kip_style truth = kip_style_series(0);
  truth.width = 0.7;
  for (int a = 0; a < 2 && tv[a]; a++)
    kip_axes_line(&ax, ts, tv[a], s->nrows, truth,
                  a || last ? NULL : "true (the take's source)");
  kip_axes_end(&ax);
}

int draw_fig05(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  const kip_sto *m = &d->sto[F5_ANGLES], *s = &d->sto[F5_SMOOTHED];
  report_pool p = {{0}, 0, 0};
  double *tm = report_pool_col(&p, m, "time", 1);
  double *ts = report_pool_col(&p, s, "time", 1);
  if (p.oom) {
    report_pool_free(&p);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range xr;
  kip_range_init(&xr);
  kip_range_add(&xr, ts, s->nrows);
  kip_range_add(&xr, tm, m->nrows);
  /* Four panels on one time axis, the angles the tallest. */
  double gap = 30, u = (h - 3 * gap) / 10;
  double ha = 3.1 * u, hr = 2.1 * u, hd = 2.4 * u;
  fig05_angle_panel(cr, d, &p, x, y, w, ha, xr);
  y += ha + gap;
  fig05_residual_panel(cr, d, &p, x, y, w, hr, xr);
  y += hr + gap;
  fig05_derivative_panel(cr, d, &p, x, y, w, hd, xr, "_dot", 0);
  y += hd + gap;
  fig05_derivative_panel(cr, d, &p, x, y, w, hd, xr, "_ddot", 1);
  int oom = p.oom;
  report_pool_free(&p);
  return oom ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

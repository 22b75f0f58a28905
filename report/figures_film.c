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
  char src[700];
  report_source(src, sizeof src, &d->sto[0], in->angles);
  snprintf(d->caption, sizeof d->caption,
           "The digitizing, as kip-digitize saw it: four frames of the %s "
           "spread over the kip-up, with the fitted tape lines (red: arm, "
           "green: torso, blue: legs), the bar (magenta circle) and the "
           "vertical of the window edge (yellow); each frame's angles are "
           "printed under it. Where a tape is hidden or ambiguous no line is "
           "drawn and the angle is NaN (%s frames with all three angles). "
           "The full overlay, every n-th frame, is the PDF beside it.\n"
           "Input: %s, written with %s by the run that made %s.",
           in->prov.synthetic ? "synthetic take (rendered, not filmed)"
                              : "film",
           report_meta(&d->sto[0], "valid_frames"), in->overlay_png, src,
           in->angles);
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

/* ---- Figure 5: digitized and smoothed angles
 * ---------------------------------- */

static const char *const fig05_angles[2] = {"theta", "psi"};

int load_fig05(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->angles, "Figure 5");
  if (!st)
    st = report_load_sto(d, in->smoothed, "Figure 5");
  if (st)
    return st;
  const kip_sto *m = &d->sto[0], *s = &d->sto[1];
  double band[2] = {0, 0};
  int nmeas[2] = {0, 0};
  for (int a = 0; a < 2; a++) {
    char sd[32];
    snprintf(sd, sizeof sd, "%s_sd", fig05_angles[a]);
    if (kip_sto_col(m, fig05_angles[a]) < 0)
      return kip_error(KIP_EINPUT, "%s: Figure 5 needs a column %s", in->angles,
                       fig05_angles[a]);
    if (kip_sto_col(s, fig05_angles[a]) < 0 || kip_sto_col(s, sd) < 0)
      return kip_error(KIP_EINPUT,
                       "%s: Figure 5 needs columns %s and %s (kip-smooth)",
                       in->smoothed, fig05_angles[a], sd);
    int jm = kip_sto_col(m, fig05_angles[a]), js = kip_sto_col(s, sd);
    for (size_t i = 0; i < m->nrows; i++)
      nmeas[a] += !isnan(kip_sto_at(m, i, (size_t)jm));
    if ((st = report_median_col(s, js, &band[a])))
      return st;
    band[a] *= 2 * DEG;
  }
  char src1[700], src2[700];
  report_source(src1, sizeof src1, m, in->angles);
  report_source(src2, sizeof src2, s, in->smoothed);
  const char *sig = kip_sto_meta(s, "sigma");
  if (!sig)
    sig = kip_sto_meta(s, "theta.sigma");
  /* The kind of sd is the first word of kip-smooth's sd= note. */
  char sdkind[32];
  snprintf(sdkind, sizeof sdkind, "%s", report_meta(s, "sd"));
  sdkind[strcspn(sdkind, " (:")] = '\0';
  /* "digitized from the synthetic take" or "film": what the points are */
  snprintf(d->label[0], sizeof d->label[0], "%s", report_film_words(in));
  snprintf(d->caption, sizeof d->caption,
           "Figure 5 analog. The kip-up, theta and psi %s (points; %d and %d "
           "of %zu frames, gaps where the torso tape is hidden) and the "
           "smoothed curves (lines) with their +-1 sd band (shaded). The "
           "band's median width is %.3f (theta) and %.3f (psi) deg, too "
           "narrow to see beside a 200 deg motion, so the bottom panel draws "
           "digitized - smoothed with the band about zero; over the gaps the "
           "spline is unconstrained and the band widens. Smoothing: %s %s, "
           "parameter chosen by %s, sigma %.4f deg (%s), sd = %s.\n"
           "Inputs: %s; %s.",
           d->label[0], nmeas[0], nmeas[1], m->nrows, band[0], band[1],
           report_meta(s, "method"),
           kip_sto_meta(s, "order") ? kip_sto_meta(s, "order") : "",
           report_meta(s, "chosen_by"), sig ? atof(sig) * DEG : NAN,
           report_meta(s, "sigma_from"), sdkind, src1, src2);
  return KIP_OK;
}

/* The arrays of Figure 5's panels, freed together. */
static void fig05_free(double *tm, double *ts, double *res[2], double *lo[2],
                       double *hi[2]) {
  free(tm), free(ts);
  for (int a = 0; a < 2; a++)
    free(res[a]), free(lo[a]), free(hi[a]);
}

/* The points' legend: "digitized from the synthetic take" already says
 * what they are; film's points are "digitized film". */
static const char *in_words_noun(const figure_data *d) {
  return strncmp(d->label[0], "digitized", 9) ? "digitized " : "";
}

int draw_fig05(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  const kip_sto *m = &d->sto[0], *s = &d->sto[1];
  double gap = 30, ph = (h - 2 * gap) / 3;
  double *tm = report_column(m, "time"), *ts = report_column(s, "time");
  double *res[2] = {0}, *lo[2] = {0}, *hi[2] = {0};
  if (!tm || !ts) {
    fig05_free(tm, ts, res, lo, hi);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_range xr;
  kip_range_init(&xr);
  kip_range_add(&xr, ts, s->nrows);
  kip_range_add(&xr, tm, m->nrows);
  kip_range rr;
  kip_range_init(&rr);
  for (int a = 0; a < 2; a++) {
    const char *name = fig05_angles[a];
    char sdname[32];
    snprintf(sdname, sizeof sdname, "%s_sd", name);
    double *vm = report_column(m, name), *vs = report_column(s, name);
    double *sd = report_column(s, sdname);
    int js = kip_sto_col(s, name);
    lo[a] = malloc(sizeof(double) * (s->nrows ? s->nrows : 1));
    hi[a] = malloc(sizeof(double) * (s->nrows ? s->nrows : 1));
    res[a] = malloc(sizeof(double) * (m->nrows ? m->nrows : 1));
    if (!vm || !vs || !sd || !lo[a] || !hi[a] || !res[a]) {
      free(vm), free(vs), free(sd);
      fig05_free(tm, ts, res, lo, hi);
      return kip_error(KIP_ESYSTEM, "out of memory");
    }
    for (size_t i = 0; i < s->nrows; i++) {
      vs[i] *= DEG;
      sd[i] *= DEG;
      lo[a][i] = vs[i] - sd[i];
      hi[a][i] = vs[i] + sd[i];
    }
    for (size_t i = 0; i < m->nrows; i++) {
      vm[i] *= DEG;
      res[a][i] = vm[i] - report_at_time(s, js, tm[i]) * DEG;
    }
    kip_range yr;
    kip_range_init(&yr);
    kip_range_add(&yr, vm, m->nrows);
    kip_range_add(&yr, lo[a], s->nrows);
    kip_range_add(&yr, hi[a], s->nrows);
    char yl[32], title[64];
    snprintf(yl, sizeof yl, "%s (deg)", name);
    snprintf(title, sizeof title, "%s (%s)", name,
             a ? "legs from the torso line" : "torso from the arm line");
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + a * (ph + gap), w, ph, xr, yr, 1, NULL, yl,
                   title);
    kip_axes_band(&ax, ts, lo[a], hi[a], s->nrows, kip_style_band(1), "+-1 sd");
    kip_axes_line(&ax, ts, vs, s->nrows, kip_style_series(1), "smoothed");
    char pl[200];
    snprintf(pl, sizeof pl, "%s%s", in_words_noun(d), d->label[0]);
    kip_axes_points(&ax, tm, vm, m->nrows, kip_style_series(0), pl);
    kip_axes_end(&ax);
    /* The residual panel's range: the residuals and the bands about 0
     * where there are measurements (over a gap the band leaves the panel:
     * it would otherwise flatten the residuals to a line). */
    kip_range_add(&rr, res[a], m->nrows);
    for (size_t i = 0; i < s->nrows; i++) {
      double tt = kip_sto_at(s, i, 0);
      int jm = kip_sto_col(m, name);
      if (!isnan(report_at_time(m, jm, tt))) {
        /* With a margin, so that the band's edges show. */
        kip_range_add_value(&rr, 1.6 * sd[i]);
        kip_range_add_value(&rr, -1.6 * sd[i]);
      }
      lo[a][i] = -sd[i];
      hi[a][i] = sd[i];
    }
    free(vm), free(vs), free(sd);
  }
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y + 2 * (ph + gap), w, ph, xr, rr, 1, "time (s)",
                 "digitized - smoothed (deg)", "Residuals");
  /* theta's band shaded, psi's drawn as its two edges, so that neither
   * hides the other. */
  kip_axes_band(&ax, ts, lo[0], hi[0], s->nrows, kip_style_band(1),
                "+-1 sd, theta");
  kip_style edge = kip_style_series(2);
  edge.width = 0.8;
  kip_axes_line(&ax, ts, lo[1], s->nrows, edge, "+-1 sd, psi");
  kip_axes_line(&ax, ts, hi[1], s->nrows, edge, NULL);
  kip_axes_hline(&ax, 0, kip_style_series(3), NULL);
  kip_style ps = kip_style_series(2);
  ps.marker = 3;
  kip_axes_points(&ax, tm, res[0], m->nrows, kip_style_series(1), "theta");
  kip_axes_points(&ax, tm, res[1], m->nrows, ps, "psi");
  kip_axes_end(&ax);
  fig05_free(tm, ts, res, lo, hi);
  return KIP_OK;
}

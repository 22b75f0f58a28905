/* The optimizer's figures: controls with their limits (Figures 15, 16 and
 * the certified solution), angle histories (Figure 17), the stick-figure
 * sequence of the sample against the minimum-time kip-up, and the
 * convergence histories. */
#include "kip_error.h"
#include "kip_links_io.h"
#include "report.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)
#define FTLB 1.3558179483

/* The thesis's methods first, then the certified direct solution, drawn
 * last so that it lies on top, and the direct method's with every stop
 * spring within 200 ft-lb (report_inputs holds up to 4 methods). */
const char *const report_mintime_methods[] = {"sd2", "sd3", "direct",
                                              "stops200"};
const int report_nmintime =
    sizeof report_mintime_methods / sizeof report_mintime_methods[0];
const char *const report_guess_method = "sd2";

static double *col_scaled(const kip_sto *s, const char *name, double k) {
  double *v = report_column(s, name);
  for (size_t i = 0; v && i < s->nrows; i++)
    v[i] *= k;
  return v;
}

static int load_mintimes(const report_inputs *in, figure_data *d,
                         const char *fig, char srcs[][700]) {
  for (int k = 0; k < report_nmintime; k++) {
    int st = report_load_sto(d, in->mintime[k], fig);
    if (st)
      return st;
    report_source(srcs[k], 700, &d->sto[k], in->mintime[k]);
  }
  return KIP_OK;
}

static const char *meta(const kip_sto *s, const char *k) {
  const char *v = kip_sto_meta(s, k);
  return v ? v : "?";
}

static double last_time(const kip_sto *s) {
  return s->nrows ? kip_sto_at(s, s->nrows - 1, 0) : NAN;
}

/* ---- controls with limits ---------------------------------------------------
 */

/* A solution's largest joint-stop spring torque (ft-lb, on its replay). */
static double stop_torque_of(const kip_sto *s) {
  const char *v = kip_sto_meta(s, "stop_torque_max_ftlb");
  return v ? atof(v) : NAN;
}

/* "sd2 (t_f = 1.919 s, stop springs up to 355 ft-lb: OVER 200), ..." for
 * captions: any solution whose stop springs carry more than 200 ft-lb,
 * about the strongest voluntary torque, is flagged -- it uses a joint stop
 * as a catapult, which no body can. */
static void method_list(char *buf, size_t cap, const figure_data *d) {
  size_t n = 0;
  buf[0] = '\0';
  for (int k = 0; k < report_nmintime && n < cap; k++) {
    double tq = stop_torque_of(&d->sto[k]);
    n += snprintf(
        buf + n, cap - n, "%s%s (t_f = %s s, stop springs up to %.0f ft-lb%s)",
        k ? ", " : "", report_mintime_methods[k], meta(&d->sto[k], "tf"), tq,
        tq > 200.05 ? ": OVER 200 ft-lb, a stop used as a catapult, "
                      "which no body can"
                    : "");
  }
}

static void source_list(char *buf, size_t cap, char srcs[][700]) {
  size_t n = 0;
  buf[0] = '\0';
  for (int k = 0; k < report_nmintime && n < cap; k++)
    n += snprintf(buf + n, cap - n, "%s%s", k ? "; " : "", srcs[k]);
}

int load_fig_controls(const report_inputs *in, figure_data *d) {
  char srcs[4][700], methods[400], sources[2900];
  int st = load_mintimes(in, d, "Figures 15-16", srcs);
  if (st)
    return st;
  method_list(methods, sizeof methods, d);
  source_list(sources, sizeof sources, srcs);
  snprintf(d->caption, sizeof d->caption,
           "Figures 15, 16 analogs. Minimum-time controls (ft-lb) with their "
           "state-dependent limits (thin lines of the same colour, upper and "
           "lower) along each solution: shoulder torque u1 (top) and hip "
           "torque u2 (bottom), by %s (sd2 = steepest descent Formulation 2, "
           "sd3 = Formulation 3, direct = the certified solution by multiple "
           "shooting, the best of the starts its header lists, stops200 = the "
           "same with every joint-stop spring held within 200 ft-lb). The "
           "subject's fastest kip-up took 2.16 s.\n"
           "Inputs: %s.",
           methods, sources);
  return KIP_OK;
}

int report_draw_controls(cairo_t *cr, const kip_sto *s, int n,
                         const char *const *label, double x, double y, double w,
                         double h, int time_label) {
  const char *u[2] = {"u1", "u2"}, *lo[2] = {"u1_lo", "u2_lo"},
             *hi[2] = {"u1_hi", "u2_hi"};
  const char *title[2] = {"Shoulder torque u1", "Hip torque u2"};
  double ph = (h - 45) / 2;
  for (int p = 0; p < 2; p++) {
    kip_range xr, yr;
    kip_range_init(&xr);
    kip_range_init(&yr);
    for (int k = 0; k < n; k++) {
      double *t = report_column(&s[k], "time");
      double *v = col_scaled(&s[k], u[p], 1 / FTLB);
      double *l = col_scaled(&s[k], lo[p], 1 / FTLB);
      double *hh = col_scaled(&s[k], hi[p], 1 / FTLB);
      if (!t || !v || !l || !hh) {
        free(t), free(v), free(l), free(hh);
        return kip_error(KIP_ESYSTEM, "out of memory");
      }
      kip_range_add(&xr, t, s[k].nrows);
      kip_range_add(&yr, v, s[k].nrows);
      kip_range_add(&yr, l, s[k].nrows);
      kip_range_add(&yr, hh, s[k].nrows);
      free(t), free(v), free(l), free(hh);
    }
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + p * (ph + 45), w, ph, xr, yr, 1,
                   p && time_label ? "time (s)" : NULL, "torque (ft-lb)",
                   title[p]);
    /* The primary (k = 0) is drawn last, on top. */
    for (int k = n - 1; k >= 0; k--) {
      double *t = report_column(&s[k], "time");
      double *v = col_scaled(&s[k], u[p], 1 / FTLB);
      double *l = col_scaled(&s[k], lo[p], 1 / FTLB);
      double *hh = col_scaled(&s[k], hi[p], 1 / FTLB);
      if (!t || !v || !l || !hh) {
        free(t), free(v), free(l), free(hh);
        kip_axes_end(&ax);
        return kip_error(KIP_ESYSTEM, "out of memory");
      }
      kip_style lim = kip_style_band(k);
      lim.width = 0.8;
      kip_axes_line(&ax, t, l, s[k].nrows, lim, NULL);
      kip_axes_line(&ax, t, hh, s[k].nrows, lim, NULL);
      char text[96];
      snprintf(text, sizeof text, "%s, t_f = %.3f s", label[k],
               atof(meta(&s[k], "tf")));
      kip_axes_line(&ax, t, v, s[k].nrows, kip_style_series(k), text);
      free(t), free(v), free(l), free(hh);
    }
    kip_axes_end(&ax);
  }
  return KIP_OK;
}

int draw_fig_controls(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  return report_draw_controls(cr, d->sto, report_nmintime,
                              report_mintime_methods, x, y, w, h, 1);
}

/* ---- angle histories
 * ---------------------------------------------------------- */

int load_fig_angles(const report_inputs *in, figure_data *d) {
  char srcs[4][700], methods[400], sources[2900];
  int st = load_mintimes(in, d, "Figure 17", srcs);
  if (!st)
    st = report_load_sto(d, in->kipup_motion, "Figure 17");
  if (st)
    return st;
  method_list(methods, sizeof methods, d);
  source_list(sources, sizeof sources, srcs);
  /* The sample kip-up is a simulation (the synthetic take's source), not
   * film: its own header says so. */
  report_series_words(in, in->kipup_motion, "kip-up", d->label[0],
                      sizeof d->label[0]);
  snprintf(d->caption, sizeof d->caption,
           "Figure 17 analog. Angle histories of the minimum-time kip-up by "
           "%s beside the sample kip-up (thick grey, %.3f s), the %s: "
           "phi falls by about 160 deg while theta rises to 165 deg.\n"
           "Inputs: %s; %s.",
           methods, last_time(&d->sto[report_nmintime]), d->label[0], sources,
           in->kipup_motion);
  return KIP_OK;
}

int draw_fig_angles(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h) {
  const char *names[3] = {"phi", "theta", "psi"};
  double ph = (h - 2 * 30) / 3;
  int n = report_nmintime + 1; /* the solutions, then the sample */
  for (int p = 0; p < 3; p++) {
    kip_range xr, yr;
    kip_range_init(&xr);
    kip_range_init(&yr);
    double *t[5], *v[5];
    for (int k = 0; k < n; k++) {
      t[k] = report_column(&d->sto[k], "time");
      v[k] = col_scaled(&d->sto[k], names[p], DEG);
      if (!t[k] || !v[k]) {
        for (int j = 0; j <= k; j++)
          free(t[j]), free(v[j]);
        return kip_error(KIP_ESYSTEM, "out of memory");
      }
      kip_range_add(&xr, t[k], d->sto[k].nrows);
      kip_range_add(&yr, v[k], d->sto[k].nrows);
    }
    char yl[32];
    snprintf(yl, sizeof yl, "%s (deg)", names[p]);
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + p * (ph + 30), w, ph, xr, yr, 1,
                   p == 2 ? "time (s)" : NULL, yl, NULL);
    kip_style grey = kip_style_series(3);
    grey.r = grey.g = grey.b = 0.6;
    grey.width = 2.5;
    grey.ndash = 0;
    kip_axes_line(&ax, t[n - 1], v[n - 1], d->sto[n - 1].nrows, grey,
                  p ? NULL : d->label[0]);
    for (int k = n - 2; k >= 0; k--)
      kip_axes_line(&ax, t[k], v[k], d->sto[k].nrows, kip_style_series(k),
                    p ? NULL : report_mintime_methods[k]);
    kip_axes_end(&ax);
    for (int k = 0; k < n; k++)
      free(t[k]), free(v[k]);
  }
  return KIP_OK;
}

/* ---- the chronophotograph
 * ---------------------------------------------------------- */

int load_fig_sticks(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->kipup_motion, "the stick-figure sequence");
  if (!st)
    st = report_load_sto(d, in->mintime[0], "the stick-figure sequence");
  if (st)
    return st;
  kip_links L;
  if ((st = kip_links_load(in->subject, &L)))
    return kip_error(st, "the stick-figure sequence needs %s: %s", in->subject,
                     kip_error_message());
  d->l1 = L.l1;
  d->l2 = L.l2;
  d->l3 = 2 * L.r3; /* legs drawn to twice their CG distance */
  report_series_words(in, in->kipup_motion, "kip-up", d->label[0],
                      sizeof d->label[0]);
  snprintf(d->caption, sizeof d->caption,
           "Stick-figure sequence (chronophotograph) every 0.2 s: the sample "
           "kip-up (grey, %.3f s), the %s, and the minimum-time kip-up "
           "by %s (black, t_f = %s s), drawn from the bar "
           "(dot) with the subject's link lengths, on the same time marks; "
           "the last figure of each motion is its final state. The "
           "performer faces right.\nInputs: %s; %s; %s.",
           last_time(&d->sto[0]), d->label[0], report_mintime_methods[0],
           meta(&d->sto[1], "tf"), in->kipup_motion, in->mintime[0],
           in->subject);
  return KIP_OK;
}

static void stick(cairo_t *cr, double cx, double cy, double scale,
                  const figure_data *d, double phi, double th, double ps,
                  kip_style s) {
  /* Image y up: the bar at (cx, cy), links hang along -y at phi = 0 and the
   * performer faces +x (docs/formats.md §7). */
  double a1 = phi, a2 = phi + th, a3 = phi + th + ps;
  double x1 = cx + scale * d->l1 * sin(a1), y1 = cy + scale * d->l1 * cos(a1);
  double x2 = x1 + scale * d->l2 * sin(a2), y2 = y1 + scale * d->l2 * cos(a2);
  double x3 = x2 + scale * d->l3 * sin(a3), y3 = y2 + scale * d->l3 * cos(a3);
  cairo_set_source_rgb(cr, s.r, s.g, s.b);
  cairo_set_line_width(cr, 1.6);
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_move_to(cr, cx, cy);
  cairo_line_to(cr, x1, y1);
  cairo_line_to(cr, x2, y2);
  cairo_line_to(cr, x3, y3);
  cairo_stroke(cr);
  cairo_arc(cr, cx, cy, 2, 0, 2 * M_PI);
  cairo_fill(cr);
  /* The links' extent, with the line's width and the bar's dot. */
  double lo_x = fmin(fmin(cx, x1), fmin(x2, x3)) - 2;
  double hi_x = fmax(fmax(cx, x1), fmax(x2, x3)) + 2;
  double lo_y = fmin(fmin(cy, y1), fmin(y2, y3)) - 2;
  double hi_y = fmax(fmax(cy, y1), fmax(y2, y3)) + 2;
  kip_plot_note_box(cr, lo_x, lo_y, hi_x - lo_x, hi_y - lo_y);
}

/* Figures at the time marks t0, t0 + 0.2, ... (up to n of them) in one
 * row; returns 1 once the motion's end was drawn. */
static int stick_row(cairo_t *cr, const kip_sto *s, const figure_data *d,
                     double x, double y, double w, double h, double t0, int n,
                     kip_style st) {
  int jp = kip_sto_col(s, "phi"), jh = kip_sto_col(s, "theta"),
      js = kip_sto_col(s, "psi");
  double T = last_time(s), cell = w / n, reach = d->l1 + d->l2 + d->l3;
  /* Neighbours may overlap a little, as on a chronophotograph. */
  double scale = 0.58 * fmin(cell, h) / reach;
  char buf[32];
  for (int k = 0; k < n; k++) {
    double t = t0 + 0.2 * k;
    if (t > T + 0.2 - 1e-9)
      return 1;
    int last = t >= T - 1e-9;
    if (last)
      t = T;
    size_t i = 0;
    while (i + 1 < s->nrows && kip_sto_at(s, i + 1, 0) <= t)
      i++;
    double cx = x + cell * (k + 0.5), cy = y + h * 0.45;
    stick(cr, cx, cy, scale, d, kip_sto_at(s, i, jp), kip_sto_at(s, i, jh),
          kip_sto_at(s, i, js), st);
    snprintf(buf, sizeof buf, "%.2f s", t);
    kip_text_block(cr, cx - 14, y + h - 8, cell, 7.5, 0, buf);
    if (last)
      return 1;
  }
  return 0;
}

int draw_fig_sticks(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h) {
  char primary[64];
  snprintf(primary, sizeof primary, "Minimum-time kip-up (%s)",
           report_mintime_methods[0]);
  char sample[200];
  snprintf(sample, sizeof sample, "Sample kip-up: the %s", d->label[0]);
  const char *label[2] = {sample, primary};
  kip_style st[2] = {kip_style_series(3), kip_style_series(0)};
  double rh = (h - 30) / 4;
  for (int m = 0; m < 2; m++) {
    double yy = y + m * (2 * rh + 30);
    kip_text_block(cr, x - 40, yy - 12, w, 9, 1, label[m]);
    for (int r = 0; r < 2; r++)
      if (stick_row(cr, &d->sto[m], d, x - 40, yy + r * rh, w + 40, rh, 1.4 * r,
                    7, st[m]))
        break;
  }
  return KIP_OK;
}

/* ---- convergence
 * ---------------------------------------------------------------------- */

int load_fig_convergence(const report_inputs *in, figure_data *d) {
  char sources[2900] = "";
  size_t n = 0;
  for (int k = 0; k < report_nmintime; k++) {
    int st = report_load_sto(d, in->history[k], "the convergence figure");
    if (st)
      return st;
    n += snprintf(sources + n, sizeof sources - n, "%s%s", k ? "; " : "",
                  in->history[k]);
  }
  snprintf(d->caption, sizeof d->caption,
           "Convergence of the minimum-time methods: the largest terminal "
           "error (top, as log10) and t_f (bottom) against the iteration.\n"
           "Inputs: %s.",
           sources);
  return KIP_OK;
}

int draw_fig_convergence(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h) {
  double ph = (h - 45) / 2;
  for (int p = 0; p < 2; p++) {
    kip_range xr, yr;
    kip_range_init(&xr);
    kip_range_init(&yr);
    double *it[4], *v[4];
    for (int q = 0; q < report_nmintime; q++) {
      const kip_sto *s = &d->sto[q];
      it[q] = report_column(s, "time");
      v[q] = report_column(s, p ? "tf" : "error_norm");
      if (!it[q] || !v[q]) {
        for (int j = 0; j <= q; j++)
          free(it[j]), free(v[j]);
        return kip_error(KIP_ESYSTEM, "out of memory");
      }
      if (!p)
        for (size_t i = 0; i < s->nrows; i++)
          v[q][i] = v[q][i] > 0 ? log10(v[q][i]) : NAN;
      kip_range_add(&xr, it[q], s->nrows);
      kip_range_add(&yr, v[q], s->nrows);
    }
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + p * (ph + 45), w, ph, xr, yr, 1,
                   p ? "iteration" : NULL,
                   p ? "t_f (s)" : "log10 terminal error", NULL);
    for (int q = 0; q < report_nmintime; q++) {
      kip_axes_line(&ax, it[q], v[q], d->sto[q].nrows, kip_style_series(q),
                    report_mintime_methods[q]);
      free(it[q]), free(v[q]);
    }
    kip_axes_end(&ax);
  }
  return KIP_OK;
}

/* ---- the minimum time against the stop-torque bound ------------------- */

/* scripts/stop-study.sh's table: the bounded runs into d->sto[0] (a
 * series whose "time" is T, ft-lb, with tf, stop_torque_max_ftlb), the
 * unbounded one ("none") into d->sto[1]; refused T are left out. */
static int read_stop_study(const char *path, figure_data *d) {
  FILE *fp = fopen(path, "r");
  if (!fp)
    return kip_error(KIP_EINPUT,
                     "the stop-torque study needs %s: cannot "
                     "open: %s (make stop-study writes it)",
                     path, strerror(errno));
  static const char *const cols[] = {"time", "tf", "tf_sd", "stop_torque"};
  int st = kip_sto_init(&d->sto[0], "stop-study", 4, cols);
  if (!st)
    st = kip_sto_init(&d->sto[1], "stop-study none", 4, cols);
  d->nsto = 2;
  char line[1024];
  int lineno = 0;
  while (!st && fgets(line, sizeof line, fp)) {
    if (++lineno == 1)
      continue; /* the column names */
    char T[32], conv[32];
    double tf, sd, tq;
    if (sscanf(line, "%31s %lf %lf %31s %lf", T, &tf, &sd, conv, &tq) != 5) {
      st = kip_error(KIP_EINPUT, "%s:%d: not a line of the stop study", path,
                     lineno);
      break;
    }
    if (strcmp(conv, "yes"))
      continue;
    int none = !strcmp(T, "none");
    double row[4] = {none ? 0 : atof(T), tf, sd, tq};
    st = kip_sto_append_row(&d->sto[none ? 1 : 0], row);
  }
  fclose(fp);
  if (!st && (d->sto[0].nrows < 2 || d->sto[1].nrows != 1))
    st = kip_error(KIP_EINPUT,
                   "%s: the study needs two bounded runs at least and the "
                   "unbounded one",
                   path);
  return st;
}

int load_fig_stops(const report_inputs *in, figure_data *d) {
  int st = read_stop_study(in->stop_study, d);
  if (st)
    return kip_error(st, "the stop-torque study: %s", kip_error_message());
  const kip_sto *b = &d->sto[0], *u = &d->sto[1];
  size_t r200 = 0; /* the run nearest 200 ft-lb */
  for (size_t r = 0; r < b->nrows; r++)
    if (fabs(kip_sto_at(b, r, 0) - 200) < fabs(kip_sto_at(b, r200, 0) - 200))
      r200 = r;
  snprintf(d->caption, sizeof d->caption,
           "The minimum time against the largest torque a joint stop's "
           "spring may carry (the direct method with --stop-torque-max T). "
           "With the stops held at %.0f ft-lb, about the strongest voluntary "
           "torque, the kip-up takes %.3f s; without a bound, the thesis's "
           "model as it stands, %.3f s, with a spring of %.0f ft-lb: the "
           "optimum then uses a stop as a catapult. Bottom: the largest "
           "spring torque each solution reaches (on its replay) against the "
           "bound, which it rides wherever the bound is below the "
           "unbounded optimum's. T starts at what Table 1's initial state "
           "already carries (195 ft-lb, theta 0.305 rad inside the "
           "shoulder's stop at 0.5 rad).\nInputs: %s (scripts/stop-study.sh).",
           kip_sto_at(b, r200, 0), kip_sto_at(b, r200, 1), kip_sto_at(u, 0, 1),
           kip_sto_at(u, 0, 3), in->stop_study);
  return KIP_OK;
}

int draw_fig_stops(cairo_t *cr, const figure_data *d, double x, double y,
                   double w, double h) {
  const kip_sto *b = &d->sto[0], *u = &d->sto[1];
  size_t n = b->nrows;
  double *T = report_column(b, "time"), *tf = report_column(b, "tf"),
         *tq = report_column(b, "stop_torque");
  if (!T || !tf || !tq) {
    free(T), free(tf), free(tq);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  double ph = (h - 45) / 2;
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  kip_range_add(&xr, T, n);
  kip_range_add(&yr, tf, n);
  kip_range_add_value(&yr, kip_sto_at(u, 0, 1));
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, ph, xr, yr, 1, NULL, "t_f (s)",
                 "Minimum time against the stop-torque bound T");
  kip_axes_line(&ax, T, tf, n, kip_style_series(0), "bounded by T");
  kip_axes_points(&ax, T, tf, n, kip_style_series(0), NULL);
  kip_style dash = kip_style_series(1);
  kip_axes_hline(&ax, kip_sto_at(u, 0, 1), dash, "no bound");
  kip_axes_end(&ax);
  kip_range_init(&yr);
  kip_range_add(&yr, tq, n);
  kip_range_add(&yr, T, n);
  kip_range_add_value(&yr, kip_sto_at(u, 0, 3));
  kip_axes_begin(&ax, cr, x, y + ph + 45, w, ph, xr, yr, 1, "T (ft-lb)",
                 "torque (ft-lb)", "The largest stop torque of each solution");
  kip_axes_line(&ax, T, T, n, kip_style_band(2), "T");
  kip_axes_points(&ax, T, tq, n, kip_style_series(0), "largest stop torque");
  kip_axes_hline(&ax, kip_sto_at(u, 0, 3), dash, "no bound");
  kip_axes_end(&ax);
  free(T), free(tf), free(tq);
  return KIP_OK;
}

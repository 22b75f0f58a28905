/* The optimizer's figures: controls with their limits (Figure 15,
 * Formulation 2; Figure 16, Formulation 3; the certified solutions beyond
 * the thesis), angle histories against the joint stops (Figure 17), the
 * stick-figure sequence of the sample against the minimum-time kip-up, and
 * the convergence histories.  Where two solutions may coincide the earlier
 * is drawn wide and pale and the later thin on top, so both show. */
#include "kip_body.h"
#include "kip_error.h"
#include "kip_limits.h"
#include "kip_links_io.h"
#include "report.h"

#include <ctype.h>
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

static double last_time(const kip_sto *s) {
  return s->nrows ? kip_sto_at(s, s->nrows - 1, 0) : NAN;
}

/* A solution's largest joint-stop spring torque (ft-lb, on its replay). */
static double stop_torque_of(const kip_sto *s) {
  const char *v = kip_sto_meta(s, "stop_torque_max_ftlb");
  return v ? atof(v) : NAN;
}

/* ---- shared: numbers, styles, the joint stops ------------------------------
 */

/* The methods' colours, the same on every page (palette indices): sd2
 * blue, sd3 black, direct orange, stops200 purple; the palette's grey is
 * the sample kip-up's. */
static int method_colour(int k) {
  static const int c[] = {1, 0, 2, 4};
  return c[k % 4];
}

/* A curve beneath another that may coincide with it: wide, pale, solid,
 * so that the thin curve drawn over it (over_style) leaves it showing on
 * both sides wherever the two are the same. */
static kip_style under_style(int colour) {
  kip_style s = kip_style_series(colour);
  s.r = 0.55 + 0.45 * s.r;
  s.g = 0.55 + 0.45 * s.g;
  s.b = 0.55 + 0.45 * s.b;
  s.width = 4.5;
  s.ndash = 0;
  return s;
}

static kip_style over_style(int colour) {
  kip_style s = kip_style_series(colour);
  s.width = 1.0;
  s.ndash = 0;
  return s;
}

/* The joint stops' colour: red, dashed lines at the stop, a pale red
 * where an angle is past it. */
static kip_style stop_line_style(void) {
  kip_style s = kip_style_series(0);
  s.r = 0.8, s.g = 0.1, s.b = 0.1;
  s.width = 1.0;
  s.dash[0] = 4, s.dash[1] = 2;
  s.ndash = 2;
  return s;
}

static kip_style stop_fill_style(void) {
  kip_style s = kip_style_series(0);
  s.r = 1.0, s.g = 0.87, s.b = 0.87;
  s.ndash = 0;
  return s;
}

/* A header number with at most 4 significant figures ("?" when absent):
 * the files keep 10 digits, a reader needs 4. */
static const char *sig4(char *buf, size_t cap, const kip_sto *s,
                        const char *key) {
  const char *v = kip_sto_meta(s, key);
  if (!v)
    snprintf(buf, cap, "?");
  else
    snprintf(buf, cap, "%#.4g", atof(v));
  return buf;
}

void report_sig4_text(char *dst, size_t cap, const char *src) {
  size_t n = 0;
  for (const char *p = src; *p && n + 1 < cap;) {
    int starts = isdigit((unsigned char)*p) &&
                 (p == src || !(isalnum((unsigned char)p[-1]) || p[-1] == '_' ||
                                p[-1] == '.'));
    char *end = NULL;
    double v = starts ? strtod(p, &end) : 0;
    int sig = 0, dot = 0;
    for (const char *q = p; starts && q < end && *q != 'e' && *q != 'E'; q++)
      if (*q == '.')
        dot = 1;
      else
        sig += sig || *q != '0';
    if (starts && dot && sig > 4 && !isalpha((unsigned char)*end)) {
      n += (size_t)snprintf(dst + n, cap - n, "%#.4g", v);
      p = end;
    } else {
      dst[n++] = *p++;
    }
  }
  dst[n < cap ? n : cap - 1] = '\0';
}

/* The joint stops of the limits file into d->stop (rad, KIP_STOP_*
 * order, infinite where there is none); the figure names the file. */
static int load_stops(const report_inputs *in, figure_data *d,
                      const char *fig) {
  kip_limits lim;
  int st = kip_limits_read(in->limits, &lim);
  if (st)
    return kip_error(st, "%s needs %s: %s", fig, in->limits,
                     kip_error_message());
  for (int k = 0; k < KIP_NSTOPS; k++)
    d->stop[k] = kip_stop_angle(&lim.stops, k);
  d->stop_k = lim.stops.K;
  report_add_input(d, NULL, in->limits, " (the joint stops)");
  return KIP_OK;
}

/* Stop k's value in a solution header's list "shoulder_lo 0.2672,
 * hip_lo 0.3551, ..." (key stop_penetration_rad or stop_torque_ftlb);
 * NaN when the header does not list it. */
static double header_stop(const kip_sto *s, const char *key, int k) {
  const char *v = kip_sto_meta(s, key);
  size_t len = strlen(kip_stop_names[k]);
  for (const char *p = v; p && (p = strstr(p, kip_stop_names[k])); p += len)
    if (p[len] == ' ')
      return atof(p + len + 1);
  return NAN;
}

/* What stop k is, for captions: "shoulder (theta below 28.6 deg)". */
static void stop_words(char *buf, size_t cap, const figure_data *d, int k) {
  static const char *const joint[] = {"shoulder", "shoulder", "hip", "hip"};
  static const char *const angle[] = {"theta", "theta", "psi", "psi"};
  snprintf(buf, cap, "%s (%s %s %.3g deg)", joint[k], angle[k],
           k % 2 ? "above" : "below", d->stop[k] * DEG);
}

/* The stops in short: "shoulder", "hip low", "hip high". */
static const char *stop_short(int k) {
  static const char *const s[] = {"shoulder", "shoulder high", "hip low",
                                  "hip high"};
  return s[k];
}

/* One solution's stops for captions: "sd2 (t_f 2.047 s): shoulder 15.3
 * deg past (267 ft-lb), hip 20.3 deg below (355 ft-lb), ...; OVER 200
 * ft-lb". Any spring over 200 ft-lb, about the strongest voluntary torque,
 * is flagged: the optimum then uses a joint stop as a catapult, not a
 * motion a body could hold. */
static size_t stop_report(char *buf, size_t cap, const kip_sto *s,
                          const char *name, const figure_data *d) {
  char tf[32];
  size_t n = (size_t)snprintf(buf, cap, "%s (t_f %s s):", name,
                              sig4(tf, sizeof tf, s, "tf"));
  int any = 0;
  for (int k = 0; k < KIP_NSTOPS && n < cap; k++) {
    double pen = header_stop(s, "stop_penetration_rad", k);
    double tq = header_stop(s, "stop_torque_ftlb", k);
    if (!isfinite(d->stop[k]) || isnan(pen))
      continue;
    n += (size_t)snprintf(buf + n, cap - n, "%s %s %.3g deg (%.0f ft-lb)",
                          any++ ? "," : "", stop_short(k), pen * DEG, tq);
  }
  double mx = stop_torque_of(s);
  if (n < cap)
    n += (size_t)snprintf(buf + n, cap - n, "%s",
                          !any          ? " no stop listed in its header"
                          : mx > 200.05 ? "; OVER 200 ft-lb: not a motion a "
                                          "body could hold"
                                        : "; within 200 ft-lb");
  return n;
}

/* ---- controls with limits (Figures 15, 16, beyond the thesis) --------------
 */

/* The solutions methods[0..n) into d, the first ndrawn of them named on
 * the appendix (the ones the figure draws). */
static int load_methods(const report_inputs *in, figure_data *d,
                        const char *fig, const int *methods, int n,
                        int ndrawn) {
  for (int k = 0; k < n; k++) {
    int st = report_load_sto(d, in->mintime[methods[k]], fig);
    if (st)
      return st;
  }
  for (int k = 0; k < ndrawn; k++)
    report_add_input(d, &d->sto[d->nsto - n + k], in->mintime[methods[k]],
                     NULL);
  return KIP_OK;
}

/* Figure 15: Formulation 2 (sd2) alone with its limits.  Every solution is
 * loaded (sto[k] is report_mintime_methods[k]'s): the title page's
 * headline quotes them all from this figure's data. */
int load_fig15(const report_inputs *in, figure_data *d) {
  static const int all[] = {0, 1, 2, 3};
  int st = load_methods(in, d, "Figure 15", all, report_nmintime, 1);
  if (st)
    return st;
  const kip_sto *s = &d->sto[0];
  char tf[32], err[32];
  snprintf(err, sizeof err, "%.3g",
           atof(report_meta(s, "replay_terminal_error")));
  snprintf(d->caption, sizeof d->caption,
           "Figure 15 analog: the approximate minimum-time solution by "
           "Formulation 2 of steepest descent (sd2), t_f = %s s after %s "
           "iterations, terminal error %s rad or rad/s (its largest state "
           "component, on an independent replay). Shoulder torque u1 (top) "
           "and hip torque u2 (bottom), ft-lb; the pale band is the "
           "admissible range between the state-dependent limits along this "
           "solution, so where the curve runs along an edge of the band the "
           "torque is at its limit and between the edges it is free. The "
           "subject's fastest kip-up took 2.16 s.",
           sig4(tf, sizeof tf, s, "tf"), report_meta(s, "iterations"), err);
  return KIP_OK;
}

/* Figure 16: Formulation 3 (sd3), over Formulation 2 (sd2), from whose
 * solution it started. */
int load_fig16(const report_inputs *in, figure_data *d) {
  static const int m[] = {0, 1};
  int st = load_methods(in, d, "Figure 16", m, 2, 2);
  if (st)
    return st;
  const kip_sto *s2 = &d->sto[0], *s3 = &d->sto[1];
  char tf2[32], tf3[32], err[32];
  snprintf(err, sizeof err, "%.3g",
           atof(report_meta(s3, "replay_terminal_error")));
  snprintf(d->caption, sizeof d->caption,
           "Figure 16 analog: the approximate minimum-time solution by "
           "Formulation 3 of steepest descent (sd3: Formulation 2's time "
           "scaling with Formulation 1's arc handling), t_f = %s s after %s "
           "iterations, terminal error %s rad or rad/s. sd3 is the thin "
           "black line, its limits the thin grey lines (sd2's light blue); "
           "beneath it, wide "
           "and pale blue, Formulation 2's solution of Figure 15 (t_f = %s "
           "s), from which it started: where the thin line runs inside the "
           "pale one the two coincide, elsewhere Formulation 3 moved the "
           "switches.",
           sig4(tf3, sizeof tf3, s3, "tf"), report_meta(s3, "iterations"), err,
           sig4(tf2, sizeof tf2, s2, "tf"));
  return KIP_OK;
}

/* Beyond the thesis: the certified solutions by multiple shooting, the
 * unbounded one and the one whose stop springs stay within 200 ft-lb. */
int load_fig_beyond(const report_inputs *in, figure_data *d) {
  static const int m[] = {2, 3};
  int st = load_methods(in, d, "the certified solutions' page", m, 2, 2);
  if (!st)
    st = load_stops(in, d, "the certified solutions' page");
  if (st)
    return st;
  const kip_sto *a = &d->sto[0], *b = &d->sto[1];
  char sa[1024], sb[1024];
  stop_report(sa, sizeof sa, a, report_mintime_methods[2], d);
  stop_report(sb, sizeof sb, b, report_mintime_methods[3], d);
  snprintf(d->caption, sizeof d->caption,
           "Beyond the thesis: the certified minimum-time controls by "
           "multiple shooting (the direct method, its necessary conditions "
           "checked), in separate panels: left, the thesis's model as it "
           "stands (direct); right, with every joint-stop spring held within "
           "200 ft-lb (stops200). Pale bands: each one's admissible range "
           "between its limits; arcs inside the limits (their headers' "
           "interior_arcs): %d and %d. The deepest joint-stop penetration "
           "and its spring torque on each replay: %s. %s.",
           atoi(report_meta(a, "interior_arcs")),
           atoi(report_meta(b, "interior_arcs")), sa, sb);
  return KIP_OK;
}

/* Column c of s in ft-lb. */
static double *ftlb(const kip_sto *s, const char *c) {
  return col_scaled(s, c, 1 / FTLB);
}

static int control_range(const kip_sto *s, int n, int p, kip_range *xr,
                         kip_range *yr) {
  static const char *const cols[2][3] = {{"u1", "u1_lo", "u1_hi"},
                                         {"u2", "u2_lo", "u2_hi"}};
  for (int k = 0; k < n; k++) {
    double *t = report_column(&s[k], "time");
    int bad = !t;
    kip_range_add(xr, t, t ? s[k].nrows : 0);
    for (int c = 0; c < 3 && !bad; c++) {
      double *v = ftlb(&s[k], cols[p][c]);
      bad = !v;
      kip_range_add(yr, v, v ? s[k].nrows : 0);
      free(v);
    }
    free(t);
    if (bad)
      return kip_error(KIP_ESYSTEM, "out of memory");
  }
  return KIP_OK;
}

/* One solution's limits: alone, a pale band (the admissible range) edged
 * by thin lines; beside others, thin lines of its colour. */
static int control_limits(kip_axes *ax, const kip_sto *s, int p, int colour,
                          int alone, int first) {
  double *t = report_column(s, "time");
  double *lo = ftlb(s, p ? "u2_lo" : "u1_lo");
  double *hi = ftlb(s, p ? "u2_hi" : "u1_hi");
  if (t && lo && hi) {
    kip_style lim = kip_style_series(colour);
    lim.width = 0.6;
    lim.ndash = 0;
    if (alone)
      kip_axes_band(ax, t, lo, hi, s->nrows, kip_style_band(colour),
                    first ? "admissible: between the limits" : NULL);
    else
      lim.r = 0.4 + 0.6 * lim.r, lim.g = 0.4 + 0.6 * lim.g,
      lim.b = 0.4 + 0.6 * lim.b;
    kip_axes_line(ax, t, lo, s->nrows, lim,
                  first && !alone ? "limits (thin, each solution's)" : NULL);
    kip_axes_line(ax, t, hi, s->nrows, lim, NULL);
  }
  int bad = !t || !lo || !hi;
  free(t), free(lo), free(hi);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

static int control_curve(kip_axes *ax, const kip_sto *s, int p, kip_style st,
                         const char *label) {
  double *t = report_column(s, "time"), *u = ftlb(s, p ? "u2" : "u1");
  if (t && u) {
    char tf[32], text[96];
    snprintf(text, sizeof text, "%s, t_f = %s s", label,
             sig4(tf, sizeof tf, s, "tf"));
    kip_axes_line(ax, t, u, s->nrows, st, text);
  }
  int bad = !t || !u;
  free(t), free(u);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

/* report_draw_controls on a time axis of at least *t_range (NULL: the
 * solutions' own), so that panels side by side compare. */
static int draw_controls_on(cairo_t *cr, const kip_sto *s, int n,
                            const char *const *label, const int *colour,
                            double x, double y, double w, double h,
                            int time_label, const kip_range *t_range) {
  const char *title[2] = {"Shoulder torque u1", "Hip torque u2"};
  double ph = (h - 45) / 2;
  int st = KIP_OK;
  for (int p = 0; !st && p < 2; p++) {
    kip_range xr, yr;
    kip_range_init(&xr);
    kip_range_init(&yr);
    if (t_range)
      xr = *t_range;
    if ((st = control_range(s, n, p, &xr, &yr)))
      break;
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + p * (ph + 45), w, ph, xr, yr, 1,
                   p && time_label ? "time (s)" : NULL, "torque (ft-lb)",
                   title[p]);
    kip_axes_hline(&ax, 0, kip_style_band(3), NULL);
    for (int k = 0; !st && k < n; k++)
      st =
          control_limits(&ax, &s[k], p, colour ? colour[k] : k, n == 1, k == 0);
    /* The last solution on top, thin; the earlier ones wide and pale
     * beneath it, so that where two coincide both show. */
    for (int k = 0; !st && k < n; k++) {
      int c = colour ? colour[k] : k;
      kip_style cs = n == 1       ? kip_style_series(c)
                     : k == n - 1 ? over_style(c)
                                  : under_style(c);
      if (n == 1)
        cs.ndash = 0, cs.width = 1.3;
      st = control_curve(&ax, &s[k], p, cs, label[k]);
    }
    kip_axes_end(&ax);
  }
  return st;
}

int report_draw_controls(cairo_t *cr, const kip_sto *s, int n,
                         const char *const *label, const int *colour, double x,
                         double y, double w, double h, int time_label) {
  return draw_controls_on(cr, s, n, label, colour, x, y, w, h, time_label,
                          NULL);
}

int draw_fig15(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  const char *label[1] = {"sd2, Formulation 2"};
  int colour[1] = {method_colour(0)};
  return report_draw_controls(cr, d->sto, 1, label, colour, x, y, w, h, 1);
}

int draw_fig16(cairo_t *cr, const figure_data *d, double x, double y, double w,
               double h) {
  const char *label[2] = {"beneath: sd2, Figure 15", "sd3, Formulation 3"};
  int colour[2] = {method_colour(0), method_colour(1)};
  return report_draw_controls(cr, d->sto, 2, label, colour, x, y, w, h, 1);
}

int draw_fig_beyond(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h) {
  static const char *const label[2] = {"direct", "stops200"};
  static const char *const heading[2] = {
      "direct: the model as it stands",
      "stops200: every stop spring within 200 ft-lb"};
  double pw = (w - 56) / 2;
  kip_range tr;
  kip_range_init(&tr);
  for (int k = 0; k < 2; k++) {
    kip_range_add_value(&tr, 0);
    kip_range_add_value(&tr, last_time(&d->sto[k]));
  }
  int st = KIP_OK;
  for (int k = 0; !st && k < 2; k++) {
    int colour = method_colour(2 + k);
    kip_text_block(cr, x + k * (pw + 56) - 30, y - 8, pw + 30, 9, 1,
                   heading[k]);
    st = draw_controls_on(cr, &d->sto[k], 1, &label[k], &colour,
                          x + k * (pw + 56), y + 22, pw, h - 22, 1, &tr);
  }
  return st;
}

/* ---- angle histories (Figure 17) ------------------------------------------
 */

int load_fig_angles(const report_inputs *in, figure_data *d) {
  static const int all[] = {0, 1, 2, 3};
  int st =
      load_methods(in, d, "Figure 17", all, report_nmintime, report_nmintime);
  if (!st)
    st = report_load_sto(d, in->kipup_motion, "Figure 17");
  if (!st)
    st = load_stops(in, d, "Figure 17");
  if (st)
    return st;
  report_add_input(d, &d->sto[report_nmintime], in->kipup_motion,
                   " (the sample kip-up)");
  /* The sample kip-up is a simulation (the synthetic take's source), not
   * film: its own header says so. */
  report_series_words(in, in->kipup_motion, "kip-up", d->label[0],
                      sizeof d->label[0]);
  char stops[4][1024], names[3][64];
  for (int k = 0; k < report_nmintime; k++)
    stop_report(stops[k], sizeof stops[k], &d->sto[k],
                report_mintime_methods[k], d);
  stop_words(names[0], sizeof names[0], d, KIP_STOP_SHOULDER_LO);
  stop_words(names[1], sizeof names[1], d, KIP_STOP_HIP_LO);
  stop_words(names[2], sizeof names[2], d, KIP_STOP_HIP_HI);
  snprintf(d->caption, sizeof d->caption,
           "Figure 17 analog: angle histories of the solution of Figure 16 "
           "(sd3, thin black, over sd2's wide pale blue), the certified ones "
           "(direct, orange; stops200, purple) and the sample kip-up (thick "
           "grey, %.3g s), the %s. Red dashed: the joint stops of the limits "
           "file, %s, %s, %s; pale red: past a stop, where its spring "
           "(%.4g ft-lb/rad) pushes back; a triangle at each solution's "
           "deepest point. Deepest penetration past each stop (spring "
           "torque) on each replay: %s. %s. %s. %s.",
           last_time(&d->sto[report_nmintime]), d->label[0], names[0], names[1],
           names[2], d->stop_k / FTLB, stops[0], stops[1], stops[2], stops[3]);
  return KIP_OK;
}

/* The stop lines of one angle panel and the pale region past each. */
static void draw_stop_region(kip_axes *ax, const figure_data *d, int p) {
  static const char *const what[] = {"theta", "theta", "psi", "psi"};
  for (int k = 0; k < KIP_NSTOPS; k++) {
    if ((k < 2 ? 1 : 2) != p || !isfinite(d->stop[k]))
      continue;
    double a = d->stop[k] * DEG, edge = k % 2 ? ax->ymax : ax->ymin;
    double x[2] = {ax->xmin, ax->xmax}, l[2] = {a, a}, e[2] = {edge, edge};
    char text[96];
    snprintf(text, sizeof text, "stop: %s %s %.3g deg", what[k],
             k % 2 ? "<=" : ">=", a);
    if ((k % 2 && a < edge) || (!(k % 2) && a > edge))
      kip_axes_band(ax, x, k % 2 ? l : e, k % 2 ? e : l, 2, stop_fill_style(),
                    NULL);
    kip_axes_hline(ax, a, stop_line_style(), text);
  }
}

/* A marker at a solution's deepest point past each stop of panel p. */
static void mark_deepest(kip_axes *ax, const figure_data *d, const double *t,
                         const double *v, size_t n, int p, int colour) {
  for (int k = p == 1 ? 0 : 2; k < (p == 1 ? 2 : 4); k++) {
    if (!isfinite(d->stop[k]))
      continue;
    double a = d->stop[k] * DEG, best = 0;
    size_t at = n;
    for (size_t i = 0; i < n; i++) {
      double past = k % 2 ? v[i] - a : a - v[i];
      if (past > best)
        best = past, at = i;
    }
    if (at < n) {
      kip_style m = kip_style_series(colour);
      m.marker = 3;
      kip_axes_points(ax, &t[at], &v[at], 1, m, NULL);
    }
  }
}

/* Draw order and style of Figure 17's curves: the sample, the certified
 * ones, sd2 wide and pale, sd3 thin over it. */
static const int angle_order[] = {4, 2, 3, 0, 1};

static kip_style angle_style(int q) {
  if (q == 4) {
    kip_style g = kip_style_series(3);
    g.r = g.g = g.b = 0.72;
    g.width = 3.5;
    g.ndash = 0;
    return g;
  }
  if (q == 0)
    return under_style(method_colour(0));
  if (q == 1)
    return over_style(method_colour(1));
  kip_style s = kip_style_series(method_colour(q));
  s.width = 1.2;
  return s;
}

static int angle_panel(cairo_t *cr, const figure_data *d, int p, double x,
                       double y, double w, double ph) {
  static const char *const names[3] = {"phi", "theta", "psi"};
  int n = report_nmintime + 1; /* the solutions, then the sample */
  double *t[5] = {0}, *v[5] = {0};
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  int bad = 0;
  for (int k = 0; k < n; k++) {
    t[k] = report_column(&d->sto[k], "time");
    v[k] = col_scaled(&d->sto[k], names[p], DEG);
    bad |= !t[k] || !v[k];
    if (!bad) {
      kip_range_add(&xr, t[k], d->sto[k].nrows);
      kip_range_add(&yr, v[k], d->sto[k].nrows);
    }
  }
  for (int k = 0; p && k < KIP_NSTOPS; k++)
    if ((k < 2) == (p == 1))
      kip_range_add_value(&yr, d->stop[k] * DEG);
  if (!bad) {
    char yl[32];
    snprintf(yl, sizeof yl, "%s (deg)", names[p]);
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y, w, ph, xr, yr, 1, p == 2 ? "time (s)" : NULL,
                   yl, NULL);
    if (p)
      draw_stop_region(&ax, d, p);
    for (int i = 0; i < n; i++) {
      int q = angle_order[i];
      const char *label = q == 4 ? d->label[0] : report_mintime_methods[q];
      kip_axes_line(&ax, t[q], v[q], d->sto[q].nrows, angle_style(q),
                    p ? NULL : label);
      if (p && q < 4)
        mark_deepest(&ax, d, t[q], v[q], d->sto[q].nrows, p, method_colour(q));
    }
    kip_axes_end(&ax);
  }
  for (int k = 0; k < n; k++)
    free(t[k]), free(v[k]);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

int draw_fig_angles(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h) {
  double ph = (h - 2 * 24) / 3;
  int st = KIP_OK;
  for (int p = 0; !st && p < 3; p++)
    st = angle_panel(cr, d, p, x, y + p * (ph + 24), w, ph);
  return st;
}

/* ---- the chronophotograph -------------------------------------------------
 */

int load_fig_sticks(const report_inputs *in, figure_data *d) {
  const char *fig = "the stick-figure sequence";
  int st = report_load_sto(d, in->kipup_motion, fig);
  if (!st)
    st = report_load_sto(d, in->mintime[0], fig);
  if (!st)
    st = load_stops(in, d, fig);
  if (st)
    return st;
  kip_links L;
  if ((st = kip_links_load(in->subject, &L)))
    return kip_error(st, "%s needs %s: %s", fig, in->subject,
                     kip_error_message());
  d->l1 = L.l1;
  d->l2 = L.l2;
  d->l3 = 2 * L.r3; /* legs drawn to twice their CG distance */
  report_add_input(d, &d->sto[0], in->kipup_motion, " (the sample kip-up)");
  report_add_input(d, &d->sto[1], in->mintime[0], NULL);
  report_add_input(d, NULL, in->subject, " (the link lengths)");
  report_series_words(in, in->kipup_motion, "kip-up", d->label[0],
                      sizeof d->label[0]);
  char tf[32];
  snprintf(d->caption, sizeof d->caption,
           "Stick-figure sequence (chronophotograph) every 0.2 s, the "
           "performer facing right, hanging from the bar (black circle): "
           "the minimum-time kip-up by %s (t_f %s s; arms blue, torso "
           "black with the head, legs orange) drawn over the sample kip-up "
           "(%.3g s, wide pale strokes of the same colours), the %s. The "
           "last cell holds each motion's final state. A red joint: the "
           "angle there is past its joint stop (shoulder: theta below %.3g "
           "deg; hip: psi below %.3g or above %.3g deg), held only by the "
           "model's stop spring. The head is drawn for orientation; the "
           "model has three links.",
           report_mintime_methods[0], sig4(tf, sizeof tf, &d->sto[1], "tf"),
           last_time(&d->sto[0]), d->label[0],
           d->stop[KIP_STOP_SHOULDER_LO] * DEG, d->stop[KIP_STOP_HIP_LO] * DEG,
           d->stop[KIP_STOP_HIP_HI] * DEG);
  return KIP_OK;
}

/* The stick of one state, in metres from the bar, image y down: the
 * shoulder, the hip, the feet and the head's centre. */
typedef struct stick_pose {
  double x[4], y[4]; /* shoulder, hip, feet, head */
  int past[2];       /* shoulder, hip past a stop */
} stick_pose;

static stick_pose stick_at(const figure_data *d, double phi, double th,
                           double ps) {
  /* The joints by the model's kinematics (kip_body: y up, the performer
   * facing +x), turned to image y down. */
  kip_links L = {0};
  L.l1 = d->l1, L.l2 = d->l2, L.r3 = 0.5 * d->l3;
  const double X[KIP_NX] = {[KIP_PHI] = phi, [KIP_THETA] = th, [KIP_PSI] = ps};
  double px[KIP_BODY_NPOINTS], py[KIP_BODY_NPOINTS];
  kip_body_points(&L, X, px, py);
  stick_pose s;
  for (int k = 0; k < 3; k++)
    s.x[k] = px[k + 1], s.y[k] = -py[k + 1];
  /* the head beyond the shoulders, on the torso line */
  s.x[3] = s.x[0] - 0.13 * (s.x[1] - s.x[0]) / d->l2;
  s.y[3] = s.y[0] - 0.13 * (s.y[1] - s.y[0]) / d->l2;
  s.past[0] =
      th < d->stop[KIP_STOP_SHOULDER_LO] || th > d->stop[KIP_STOP_SHOULDER_HI];
  s.past[1] = ps < d->stop[KIP_STOP_HIP_LO] || ps > d->stop[KIP_STOP_HIP_HI];
  return s;
}

/* The row of motion s at time t (its last row after its end). */
static stick_pose pose_of(const figure_data *d, const kip_sto *s, double t) {
  int jp = kip_sto_col(s, "phi"), jh = kip_sto_col(s, "theta"),
      js = kip_sto_col(s, "psi");
  size_t i = 0;
  while (i + 1 < s->nrows && kip_sto_at(s, i + 1, 0) <= t + 1e-9)
    i++;
  return stick_at(d, kip_sto_at(s, i, jp), kip_sto_at(s, i, jh),
                  kip_sto_at(s, i, js));
}

/* The segment colours: arms, torso (and head), legs. */
static kip_style segment_style(int seg, int pale) {
  static const int c[3] = {1, 0, 2};
  return pale ? under_style(c[seg]) : kip_style_series(c[seg]);
}

static void draw_pose(cairo_t *cr, const stick_pose *s, double cx, double cy,
                      double k, int pale) {
  double px[4] = {cx}, py[4] = {cy};
  double jx[3] = {cx, cx + k * s->x[0], cx + k * s->x[1]};
  double jy[3] = {cy, cy + k * s->y[0], cy + k * s->y[1]};
  for (int j = 0; j < 3; j++)
    px[j + 1] = cx + k * s->x[j], py[j + 1] = cy + k * s->y[j];
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int seg = 0; seg < 3; seg++) {
    kip_style st = segment_style(seg, pale);
    cairo_set_source_rgb(cr, st.r, st.g, st.b);
    cairo_set_line_width(cr, pale ? 4.5 : 1.8);
    cairo_move_to(cr, jx[seg], jy[seg]);
    cairo_line_to(cr, px[seg + 1], py[seg + 1]);
    cairo_stroke(cr);
  }
  kip_style torso = segment_style(1, pale);
  cairo_set_source_rgb(cr, torso.r, torso.g, torso.b);
  cairo_set_line_width(cr, pale ? 2.5 : 1.2);
  cairo_new_sub_path(cr);
  cairo_arc(cr, cx + k * s->x[3], cy + k * s->y[3], k * 0.1, 0, 2 * M_PI);
  cairo_stroke(cr);
  for (int j = 0; j < 2; j++) /* a joint past its stop: red */
    if (s->past[j]) {
      cairo_set_source_rgb(cr, 0.85, 0.05, 0.05);
      cairo_new_sub_path(cr);
      cairo_arc(cr, px[j + 1], py[j + 1], pale ? 3.2 : 2.4, 0, 2 * M_PI);
      cairo_fill(cr);
    }
}

/* The bar, end on: a black circle with a white core. */
static void draw_bar(cairo_t *cr, double cx, double cy) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_new_sub_path(cr);
  cairo_arc(cr, cx, cy, 2.6, 0, 2 * M_PI);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_new_sub_path(cr);
  cairo_arc(cr, cx, cy, 1.0, 0, 2 * M_PI);
  cairo_fill(cr);
}

/* The box (m, from the bar) the poses of both motions at time t fit. */
static void pose_extent(const figure_data *d, double t, double box[4]) {
  box[0] = box[1] = box[2] = box[3] = 0; /* the bar itself */
  for (int m = 0; m < 2; m++) {
    stick_pose s = pose_of(d, &d->sto[m], t);
    for (int j = 0; j < 4; j++) {
      double r = j == 3 ? 0.1 : 0;
      box[0] = fmin(box[0], s.x[j] - r), box[1] = fmax(box[1], s.x[j] + r);
      box[2] = fmin(box[2], s.y[j] - r), box[3] = fmax(box[3], s.y[j] + r);
    }
  }
}

enum { STICK_COLS = 4, STICK_MAX = 16 };

/* The cells' times: every 0.2 s while either motion lasts, then the end. */
static int stick_times(const figure_data *d, double *times) {
  double T = fmax(last_time(&d->sto[0]), last_time(&d->sto[1]));
  int n = 0;
  for (; n < STICK_MAX - 1 && 0.2 * n < T - 1e-9; n++)
    times[n] = 0.2 * n;
  times[n++] = T;
  return n;
}

static void sticks_key(cairo_t *cr, double x, double y) {
  static const char *const seg[3] = {"arms", "torso, head", "legs"};
  double xx = x;
  for (int k = 0; k < 3; k++) {
    kip_style s = segment_style(k, 0);
    cairo_set_source_rgb(cr, s.r, s.g, s.b);
    cairo_set_line_width(cr, 1.8);
    cairo_move_to(cr, xx, y + 5);
    cairo_line_to(cr, xx + 16, y + 5);
    cairo_stroke(cr);
    kip_text_block(cr, xx + 20, y, 80, 8, 0, seg[k]);
    xx += 90;
  }
  cairo_set_source_rgb(cr, 0.85, 0.05, 0.05);
  cairo_new_sub_path(cr);
  cairo_arc(cr, xx + 4, y + 5, 2.4, 0, 2 * M_PI);
  cairo_fill(cr);
  kip_text_block(cr, xx + 12, y, 160, 8, 0, "joint past its stop");
  kip_plot_note_box(cr, x, y, xx + 172 - x, 12);
}

int draw_fig_sticks(cairo_t *cr, const figure_data *d, double x, double y,
                    double w, double h) {
  double times[STICK_MAX], box[STICK_MAX][4];
  int n = stick_times(d, times);
  int rows = (n + STICK_COLS - 1) / STICK_COLS;
  double top = 34, cw = w / STICK_COLS, ch = (h - top) / rows, lab = 11;
  /* One scale for every cell, the largest at which each cell's own poses
   * fit it; each cell centred on its poses, not on the bar. */
  double k = INFINITY;
  for (int c = 0; c < n; c++) {
    pose_extent(d, times[c], box[c]);
    k = fmin(k, fmin((cw - 8) / (box[c][1] - box[c][0]),
                     (ch - lab - 4) / (box[c][3] - box[c][2])));
  }
  char text[300];
  snprintf(text, sizeof text,
           "Minimum-time kip-up (%s), thin, over the sample kip-up, pale "
           "and wide",
           report_mintime_methods[0]);
  kip_text_block(cr, x, y - 12, w, 9, 1, text);
  snprintf(text, sizeof text, "Sample kip-up: the %s", d->label[0]);
  kip_text_block(cr, x, y, w, 8, 0, text);
  sticks_key(cr, x, y + 14);
  for (int c = 0; c < n; c++) {
    double x0 = x + cw * (c % STICK_COLS), y0 = y + top + ch * (c / STICK_COLS);
    double cx = x0 + (cw - k * (box[c][1] + box[c][0])) / 2;
    double cy = y0 + (ch - lab - k * (box[c][3] + box[c][2])) / 2;
    cairo_save(cr);
    for (int m = 0; m < 2; m++) {
      stick_pose s = pose_of(d, &d->sto[m], times[c]);
      draw_pose(cr, &s, cx, cy, k, m == 0);
    }
    draw_bar(cr, cx, cy);
    cairo_restore(cr);
    /* the poses' ink, with half the widest stroke (and the bar's dot) */
    kip_plot_note_box(cr, cx + k * box[c][0] - 3.2, cy + k * box[c][2] - 3.2,
                      k * (box[c][1] - box[c][0]) + 6.4,
                      k * (box[c][3] - box[c][2]) + 6.4);
    if (c == n - 1)
      snprintf(text, sizeof text, "end: %.3g s and %.3g s (sample)",
               last_time(&d->sto[1]), last_time(&d->sto[0]));
    else
      snprintf(text, sizeof text, "%.1f s", times[c]);
    kip_text_block(cr, x0 + 4, y0 + ch - lab, cw - 8, 8, 0, text);
  }
  return KIP_OK;
}

/* ---- convergence ----------------------------------------------------------
 */

int load_fig_convergence(const report_inputs *in, figure_data *d) {
  char ends[4][200];
  for (int k = 0; k < report_nmintime; k++) {
    int st = report_load_sto(d, in->history[k], "the convergence figure");
    if (st)
      return st;
    const kip_sto *s = &d->sto[k];
    report_add_input(d, s, in->history[k], NULL);
    size_t r = s->nrows ? s->nrows - 1 : 0;
    int je = kip_sto_col(s, "error_norm"), jt = kip_sto_col(s, "tf");
    snprintf(ends[k], sizeof ends[k],
             "%s %.0f iterations, t_f %.4g s, error %.3g",
             report_mintime_methods[k], s->nrows ? kip_sto_at(s, r, 0) : NAN,
             s->nrows && jt >= 0 ? kip_sto_at(s, r, jt) : NAN,
             s->nrows && je >= 0 ? kip_sto_at(s, r, je) : NAN);
  }
  snprintf(d->caption, sizeof d->caption,
           "Convergence of the minimum-time methods: the largest terminal "
           "error (top, log10 of rad or rad/s; for direct and stops200 the "
           "largest shooting defect) and t_f (bottom) against the iteration, "
           "each method counting its own from its start; a triangle marks "
           "each one's last iterate. sd3 starts from sd2's solution: it is "
           "drawn thin black over sd2's wide pale blue, so both show where "
           "they coincide. At the end: %s; %s; %s; %s.",
           ends[0], ends[1], ends[2], ends[3]);
  return KIP_OK;
}

static int convergence_panel(cairo_t *cr, const figure_data *d, int p, double x,
                             double y, double w, double ph) {
  double *it[4] = {0}, *v[4] = {0};
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  int bad = 0;
  for (int q = 0; q < report_nmintime; q++) {
    const kip_sto *s = &d->sto[q];
    it[q] = report_column(s, "time");
    v[q] = report_column(s, p ? "tf" : "error_norm");
    if ((bad |= !it[q] || !v[q]))
      continue;
    if (!p)
      for (size_t i = 0; i < s->nrows; i++)
        v[q][i] = v[q][i] > 0 ? log10(v[q][i]) : NAN;
    kip_range_add(&xr, it[q], s->nrows);
    kip_range_add(&yr, v[q], s->nrows);
  }
  if (!bad) {
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y, w, ph, xr, yr, 1, p ? "iteration" : NULL,
                   p ? "t_f (s)" : "log10 terminal error", NULL);
    static const int order[] = {2, 3, 0, 1};
    for (int i = 0; i < report_nmintime; i++) {
      int q = order[i];
      size_t n = d->sto[q].nrows;
      kip_axes_line(&ax, it[q], v[q], n, angle_style(q),
                    p ? NULL : report_mintime_methods[q]);
      kip_style m = kip_style_series(method_colour(q));
      m.marker = 3;
      if (n)
        kip_axes_points(&ax, &it[q][n - 1], &v[q][n - 1], 1, m, NULL);
    }
    kip_axes_end(&ax);
  }
  for (int q = 0; q < report_nmintime; q++)
    free(it[q]), free(v[q]);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

int draw_fig_convergence(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h) {
  double ph = (h - 45) / 2;
  int st = convergence_panel(cr, d, 0, x, y, w, ph);
  if (!st)
    st = convergence_panel(cr, d, 1, x, y + ph + 45, w, ph);
  return st;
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
  /* The certified solution, whose local minimum the study's unbounded
   * run (continued from the largest bound's solution) need not find. */
  if ((st = report_load_sto(d, in->mintime[2], "the stop-torque study")))
    return st;
  const kip_sto *b = &d->sto[0], *u = &d->sto[1], *best = &d->sto[2];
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
           "shoulder's stop at 0.5 rad). Each run starts from the one "
           "before, so the unbounded run's is one local minimum; the "
           "certified direct solution (the best of its starts) takes %#.4g s "
           "with a spring of %.0f ft-lb.",
           kip_sto_at(b, r200, 0), kip_sto_at(b, r200, 1), kip_sto_at(u, 0, 1),
           kip_sto_at(u, 0, 3), atof(report_meta(best, "tf")),
           stop_torque_of(best));
  report_add_input(d, best, in->mintime[2], NULL);
  report_add_input(d, NULL, in->stop_study,
                   " (scripts/stop-study.sh's table; make stop-study)");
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
  kip_axes_line(&ax, T, T, n, kip_style_reference(2), "the bound T");
  kip_axes_points(&ax, T, tq, n, kip_style_series(0), "largest stop torque");
  kip_axes_hline(&ax, kip_sto_at(u, 0, 3), dash, "no bound");
  kip_axes_end(&ax);
  free(T), free(tf), free(tq);
  return KIP_OK;
}

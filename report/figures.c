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
           "reconstructed polynomials of docs/model.md section 5.3.");
  report_add_input(d, NULL, in->limits, " (the limit polynomials)");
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

/* ---- Figure 10: quasilinearization on the example -------------------------
 * The thesis's Figure 10 shows the control, both states, the adjoints and
 * the initial guess at three final times.  The solution files carry u, x1,
 * x2 and lambda^T B, which for this problem (B = (0, 1)) is the adjoint
 * lambda2 itself; lambda1 is not written, nor the guess's values (its
 * header describes it).  The iterations come from each run's history. */

/* FILE.TAG.sto beside FILE.sto, as kip-optimize writes its history and
 * its starting guess. */
static void sibling_of(const char *path, const char *tag, char *out,
                       size_t cap) {
  size_t n = strlen(path);
  if (n > 4 && !strcmp(path + n - 4, ".sto"))
    snprintf(out, cap, "%.*s.%s.sto", (int)(n - 4), path, tag);
  else
    snprintf(out, cap, "%s.%s.sto", path, tag);
}

static int load_fig10(const report_inputs *in, figure_data *d) {
  for (int k = 0; k < 3; k++) {
    char hist[600];
    sibling_of(in->quasi_example[k], "history", hist, sizeof hist);
    int st = report_load_sto(d, in->quasi_example[k], "Figure 10");
    if (!st)
      st = report_load_sto(d, hist, "Figure 10");
    if (!st && kip_sto_col(&d->sto[2 * k], "u_switching") < 0)
      st = kip_error(KIP_EINPUT, "%s: Figure 10 needs a column u_switching",
                     in->quasi_example[k]);
    if (st)
      return st;
    report_add_input(d, &d->sto[2 * k], in->quasi_example[k], NULL);
    report_add_input(d, &d->sto[2 * k + 1], hist, NULL);
  }
  /* The guess of the first run (the others differ only in t_f). */
  char init[600];
  sibling_of(in->quasi_example[0], "initial", init, sizeof init);
  int st = report_load_sto(d, init, "Figure 10");
  if (st)
    return st;
  report_add_input(d, &d->sto[6], init, " (the starting guess)");
  char run[3][160], guess[600];
  report_sig4_text(guess, sizeof guess,
                   report_meta(&d->sto[0], "initial_guess"));
  for (int k = 0; k < 3; k++) {
    const kip_sto *s = &d->sto[2 * k];
    snprintf(run[k], sizeof run[k],
             "t_f = %#.4g s: %s iterations, terminal error %.3g",
             atof(report_meta(s, "tf")), report_meta(s, "iterations"),
             atof(report_meta(s, "terminal_error")));
  }
  snprintf(d->caption, sizeof d->caption,
           "Figure 10 analog. Modified quasilinearization on the example "
           "problem (x1' = x2, x2' = u, |u| <= 1, from (0,0) to (1,0)), 25 "
           "intervals, at three fixed final times, each from the same "
           "guess (its header: %s; grey dash-dot, that of t_f = %#.4g s); "
           "thick grey: the exact minimum-time solution (u = +1, then -1 at "
           "t = 1; t_f = 2 s). Top: the control and the states x1 (rising "
           "to 1) and x2 (up and back to 0). "
           "Bottom left: the adjoint lambda2, which here is u's switching "
           "function lambda^T B (u = -1 where it is positive); lambda1 is "
           "constant in this problem and not written. Bottom right: the "
           "largest terminal error per iteration. %s; %s; %s. As t_f "
           "approaches 2 the saturation ramp steepens towards the bang-bang "
           "switch; at 2.00 the matrix C is singular.",
           guess, atof(report_meta(&d->sto[6], "tf")), run[0], run[1], run[2]);
  return KIP_OK;
}

/* The exact minimum-time solution of the example: u, x1, x2 at t. */
static double fig10_exact(int c, double t) {
  int after = t >= 1;
  return c == 0   ? (after ? -1 : 1)
         : c == 1 ? (after ? -1 + 2 * t - t * t / 2 : t * t / 2)
                  : (after ? 2 - t : t);
}

static kip_style fig10_style(int k) {
  return kip_style_series(k == 2 ? 0 : k + 1);
}

/* The starting guess's columns cols, grey dash-dot. */
static void fig10_guess(kip_axes *ax, const kip_sto *g, const char *const *cols,
                        int ncol) {
  kip_style st = kip_style_series(3);
  st.width = 1.0;
  double *t = report_column(g, "time");
  for (int c = 0; t && c < ncol; c++) {
    double *v = report_column(g, cols[c]);
    if (v)
      kip_axes_line(ax, t, v, g->nrows, st, c ? NULL : "starting guess");
    free(v);
  }
  free(t);
}

/* One panel of run columns cols (up to 2) against time, with the exact
 * solution's columns exact[] (-1: none). */
static int fig10_panel(cairo_t *cr, const figure_data *d, double x, double y,
                       double w, double h, const char *const *cols,
                       const int *exact, int ncol, int guess, const char *yl,
                       const char *title) {
  enum { NE = 401 };
  double te[NE], ve[2][NE];
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  kip_range_add_value(&xr, 0);
  for (int c = 0; c < ncol; c++)
    for (int i = 0; i < NE; i++) {
      te[i] = 2.0 * i / (NE - 1);
      ve[c][i] = exact[c] >= 0 ? fig10_exact(exact[c], te[i]) : NAN;
      kip_range_add_value(&yr, ve[c][i]);
    }
  double *t[3] = {0}, *v[3][2] = {{0}};
  int bad = 0;
  for (int k = 0; k < 3; k++) {
    const kip_sto *s = &d->sto[2 * k];
    bad |= !(t[k] = report_column(s, "time"));
    kip_range_add(&xr, t[k], t[k] ? s->nrows : 0);
    for (int c = 0; c < ncol; c++) {
      bad |= !(v[k][c] = report_column(s, cols[c]));
      kip_range_add(&yr, v[k][c], v[k][c] ? s->nrows : 0);
    }
  }
  if (!bad) {
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y, w, h, xr, yr, 1, "time (s)", yl, title);
    kip_style grey = kip_style_series(3);
    grey.r = grey.g = grey.b = 0.7;
    grey.width = 3.5;
    grey.ndash = 0;
    for (int c = 0; c < ncol; c++)
      if (exact[c] >= 0)
        kip_axes_line(&ax, te, ve[c], NE, grey, c ? NULL : "exact, t_f = 2 s");
    if (guess)
      fig10_guess(&ax, &d->sto[6], cols, ncol);
    for (int k = 0; k < 3; k++)
      for (int c = 0; c < ncol; c++) {
        char label[64];
        snprintf(label, sizeof label, "t_f = %#.4g s",
                 atof(kip_sto_meta(&d->sto[2 * k], "tf")
                          ? kip_sto_meta(&d->sto[2 * k], "tf")
                          : "nan"));
        kip_axes_line(&ax, t[k], v[k][c], d->sto[2 * k].nrows, fig10_style(k),
                      c ? NULL : label);
      }
    kip_axes_end(&ax);
  }
  for (int k = 0; k < 3; k++)
    free(t[k]), free(v[k][0]), free(v[k][1]);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

/* The largest terminal error of each iteration, log10, per run. */
static int fig10_iterations(cairo_t *cr, const figure_data *d, double x,
                            double y, double w, double h) {
  double *it[3] = {0}, *e[3] = {0};
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  int bad = 0;
  for (int k = 0; k < 3; k++) {
    const kip_sto *s = &d->sto[2 * k + 1];
    bad |= !(it[k] = report_column(s, "time"));
    bad |= !(e[k] = report_column(s, "error_norm"));
    for (size_t i = 0; !bad && i < s->nrows; i++)
      e[k][i] = e[k][i] > 0 ? log10(e[k][i]) : NAN;
    if (!bad) {
      kip_range_add(&xr, it[k], s->nrows);
      kip_range_add(&yr, e[k], s->nrows);
    }
  }
  if (!bad) {
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y, w, h, xr, yr, 1, "iteration",
                   "log10 terminal error", "Iterations");
    for (int k = 0; k < 3; k++) {
      kip_style m = fig10_style(k);
      m.marker = k + 1;
      kip_axes_line(&ax, it[k], e[k], d->sto[2 * k + 1].nrows, m, NULL);
      kip_axes_points(&ax, it[k], e[k], d->sto[2 * k + 1].nrows, m, NULL);
    }
    kip_axes_end(&ax);
  }
  for (int k = 0; k < 3; k++)
    free(it[k]), free(e[k]);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

static int draw_fig10(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  double ph = (h - 50) / 2, pw = (w - 56) / 2;
  static const char *const u[1] = {"u"}, *xs[2] = {"x1", "x2"},
                           *lam[1] = {"u_switching"};
  static const int eu[1] = {0}, ex[2] = {1, 2}, el[1] = {-1};
  int st = fig10_panel(cr, d, x, y, pw, ph, u, eu, 1, 0, "u", "Control");
  if (!st)
    st = fig10_panel(cr, d, x + pw + 56, y, pw, ph, xs, ex, 2, 1, "x1, x2",
                     "States");
  if (!st)
    st = fig10_panel(cr, d, x, y + ph + 50, pw, ph, lam, el, 1, 1, "lambda2",
                     "Adjoint lambda2 (= lambda^T B)");
  if (!st)
    st = fig10_iterations(cr, d, x + pw + 56, y + ph + 50, pw, ph);
  return st;
}

/* ---- Figure 18: the torso deformation -------------------------------------
 * The sample motion's theta and psi are the tapes' angles, the torso flex
 * added to the links' (theta_link, psi_link).  Plotting the one minus the
 * other shows only what was injected; what the film tells is the smoothed
 * digitized angle minus the link angle, at the instant each frame was
 * exposed (the truth file's time of that frame).  Only a synthetic take
 * has the link angles to subtract. */

static int fig18_columns(const kip_sto *s, const char *path, const char *a,
                         const char *b) {
  if (kip_sto_col(s, a) < 0 || kip_sto_col(s, b) < 0)
    return kip_error(KIP_EINPUT, "%s: Figure 18 needs columns %s and %s", path,
                     a, b);
  return KIP_OK;
}

/* The film's side, when the take is synthetic: the smoothed series, the
 * truth and the digitized angles (sto[1], sto[2], sto[3]). */
static int load_fig18_film(const report_inputs *in, figure_data *d) {
  int st = report_load_sto(d, in->smoothed, "Figure 18");
  if (!st)
    st = report_load_sto(d, in->truth, "Figure 18");
  if (!st)
    st = report_load_sto(d, in->angles, "Figure 18");
  if (!st)
    st = fig18_columns(&d->sto[1], in->smoothed, "theta", "theta_sd");
  if (!st)
    st = fig18_columns(&d->sto[1], in->smoothed, "psi", "psi_sd");
  if (!st)
    st = fig18_columns(&d->sto[2], in->truth, "theta", "frame");
  if (!st)
    st = fig18_columns(&d->sto[3], in->angles, "theta", "psi");
  return st;
}

static int load_fig18(const report_inputs *in, figure_data *d) {
  if (!in->prov.synthetic && in->skip_missing)
    return kip_error(REPORT_SKIP,
                     "Figure 18 needs the link angles a synthetic take's "
                     "truth carries; %s has no truth file beside it (film), "
                     "and its torso deformation cannot be told from the "
                     "link angle without one",
                     *in->prov.video ? in->prov.video : in->take);
  /* The link angles are those of the motion the take was rendered from
   * (its truth's source=), when it is there; else the sample motion's. */
  const char *motion = in->kipup_motion;
  FILE *fp = in->prov.synthetic && *in->prov.source
                 ? fopen(in->prov.source, "r")
                 : NULL;
  if (fp) {
    fclose(fp);
    motion = in->prov.source;
  }
  int st = report_load_sto(d, motion, "Figure 18");
  if (!st) {
    st = fig18_columns(&d->sto[0], motion, "theta_link", "psi_link");
    if (st && in->skip_missing)
      return kip_error(REPORT_SKIP, "%s", kip_error_message());
  }
  if (!st && in->prov.synthetic)
    st = load_fig18_film(in, d);
  if (st)
    return st;
  const kip_sto *s = &d->sto[0];
  char what[200];
  report_series_words(in, motion, "kip-up", what, sizeof what);
  const char *perf = kip_sto_meta(s, "performer");
  if (in->prov.synthetic) {
    snprintf(d->title, sizeof d->title,
             "Figure 18: the torso deformation recovered beside the one "
             "injected");
    snprintf(d->caption, sizeof d->caption,
             "Figure 18 analog. The torso tape's angle minus the model's "
             "link angle (the shoulder-hip line), for theta and psi. Points: "
             "the angles digitized from the synthetic take minus the link "
             "angle of the %s at each frame's mid-exposure (from the truth "
             "file); lines with a +-1 sd band: the same of the smoothed "
             "angles; thick grey: the flex the take carries, injected into "
             "the simulation (%s). Their difference is the digitizing and "
             "smoothing error; where the torso tape is hidden there are no "
             "points, and the smoothed curve bridges the gap with a wider "
             "band.",
             what, perf ? perf : "?");
    report_add_input(d, &d->sto[3], in->angles, NULL);
    report_add_input(d, &d->sto[1], in->smoothed, NULL);
    report_add_input(d, &d->sto[2], in->truth, " (the take's truth)");
  } else {
    snprintf(d->title, sizeof d->title,
             "Figure 18: the torso deformation the simulated kip-up carries "
             "(not recovered from this take)");
    snprintf(d->caption, sizeof d->caption,
             "Figure 18 analog. The torso tape's angle minus the model's "
             "link angle (the shoulder-hip line) in the %s, where it was "
             "injected (%s). The take of this report is film, without the "
             "link angles a synthetic take's truth carries, so its own "
             "deformation is not shown.",
             what, perf ? perf : "?");
  }
  report_add_input(d, s, motion, " (the link angles)");
  return KIP_OK;
}

/* theta or psi minus its link angle of the motion m, at times t (NaN
 * outside the motion). */
static void minus_link(const kip_sto *m, const char *name, const double *t,
                       double *v, size_t n) {
  char link[32];
  snprintf(link, sizeof link, "%s_link", name);
  int jl = kip_sto_col(m, link);
  for (size_t i = 0; i < n; i++)
    v[i] = remainder(v[i] - report_at_time(m, jl, t[i]), 2 * M_PI) * DEG;
}

/* The film's curves of one angle: per truth row r (frame f), the motion
 * clock's time, the smoothed value of frame f minus the link angle, its
 * band, the truth minus the link angle (the injected flex) and the
 * digitized value minus the link angle. */
static int fig18_film_curves(const figure_data *d, const char *name, double *t,
                             double *rec, double *lo, double *hi, double *inj,
                             double *dig) {
  const kip_sto *m = &d->sto[0], *sm = &d->sto[1], *tr = &d->sto[2];
  const kip_sto *an = &d->sto[3];
  int ja = kip_sto_col(an, name);
  char sdname[32];
  snprintf(sdname, sizeof sdname, "%s_sd", name);
  int jf = kip_sto_col(tr, "frame"), jt = kip_sto_col(tr, name);
  int js = kip_sto_col(sm, name), jsd = kip_sto_col(sm, sdname);
  for (size_t r = 0; r < tr->nrows; r++) {
    double f = kip_sto_at(tr, r, (size_t)jf);
    t[r] = kip_sto_at(tr, r, 0);
    inj[r] = kip_sto_at(tr, r, (size_t)jt);
    int ok = f >= 0 && f < (double)sm->nrows;
    rec[r] = ok ? kip_sto_at(sm, (size_t)f, (size_t)js) : NAN;
    lo[r] = ok ? kip_sto_at(sm, (size_t)f, (size_t)jsd) * DEG : NAN;
    dig[r] = f >= 0 && f < (double)an->nrows
                 ? kip_sto_at(an, (size_t)f, (size_t)ja)
                 : NAN;
  }
  minus_link(m, name, t, dig, tr->nrows);
  minus_link(m, name, t, rec, tr->nrows);
  minus_link(m, name, t, inj, tr->nrows);
  for (size_t r = 0; r < tr->nrows; r++) {
    hi[r] = rec[r] + lo[r];
    lo[r] = rec[r] - lo[r];
  }
  return KIP_OK;
}

static int draw_fig18_film(cairo_t *cr, const figure_data *d, double x,
                           double y, double w, double h) {
  const kip_sto *tr = &d->sto[2];
  size_t n = tr->nrows ? tr->nrows : 1;
  double *v[2][6] = {{0}};
  int bad = 0;
  for (int a = 0; a < 2; a++)
    for (int k = 0; k < 6; k++)
      bad |= !(v[a][k] = malloc(sizeof(double) * n));
  static const char *const names[2] = {"theta", "psi"};
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  for (int a = 0; !bad && a < 2; a++) {
    fig18_film_curves(d, names[a], v[a][0], v[a][1], v[a][2], v[a][3], v[a][4],
                      v[a][5]);
    kip_range_add(&xr, v[a][0], tr->nrows);
    for (int k = 1; k < 6; k++)
      kip_range_add(&yr, v[a][k], tr->nrows);
  }
  if (!bad) {
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y, w, h, xr, yr, 1, "time (s)",
                   "tape - link angle (deg)",
                   "Torso deformation: recovered and injected");
    kip_style grey = kip_style_series(3);
    grey.r = grey.g = grey.b = 0.6;
    grey.width = 3;
    grey.ndash = 0;
    for (int a = 0; a < 2; a++) {
      char l[96];
      snprintf(l, sizeof l, "injected (the take's truth)");
      kip_axes_line(&ax, v[a][0], v[a][4], tr->nrows, grey, a ? NULL : l);
    }
    for (int a = 0; a < 2; a++) {
      char l[96];
      snprintf(l, sizeof l, "%s recovered: smoothed +-1 sd", names[a]);
      kip_axes_band(&ax, v[a][0], v[a][2], v[a][3], tr->nrows,
                    kip_style_band(a), NULL);
      kip_axes_line(&ax, v[a][0], v[a][1], tr->nrows, kip_style_series(a), l);
      kip_style pt = kip_style_series(a);
      pt.marker = a ? 3 : 1;
      snprintf(l, sizeof l, "%s recovered: digitized", names[a]);
      kip_axes_points(&ax, v[a][0], v[a][5], tr->nrows, pt, l);
    }
    kip_axes_end(&ax);
  }
  for (int a = 0; a < 2; a++)
    for (int k = 0; k < 6; k++)
      free(v[a][k]);
  return bad ? kip_error(KIP_ESYSTEM, "out of memory") : KIP_OK;
}

static int draw_fig18(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  if (d->nsto == 4)
    return draw_fig18_film(cr, d, x, y, w, h);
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
                 "tape - link angle (deg)",
                 "Torso deformation injected into the simulation");
  kip_axes_line(&ax, t, th, s->nrows, kip_style_series(0), "theta, injected");
  kip_axes_line(&ax, t, ps, s->nrows, kip_style_series(1), "psi, injected");
  kip_axes_end(&ax);
  free(t), free(th), free(tl), free(ps), free(pl);
  return KIP_OK;
}

/* The report's pages after the title page, in the order of the study;
 * the table of errors closes it. */
const figure report_figures[] = {
    {"overlay", "The digitizing: a sample of kip-digitize's overlay",
     load_fig_overlay, draw_fig_overlay},
    {"fig05", "Figure 5: the kip-up's angles, rates and accelerations",
     load_fig05, draw_fig05},
    {"fig06", "Figure 6: the digitized swing against the model", load_fig06,
     draw_fig06},
    {"fig07", "Figure 7: the digitized kip-up against the model, restarted",
     load_fig07, draw_fig07},
    {"fig08", "Figure 8: control limit functions", load_fig08, draw_fig08},
    {"fig10", "Figure 10: quasilinearization, example", load_fig10, draw_fig10},
    {"fig12", "Figure 12: steepest descent, example", load_fig12, draw_fig12},
    {"fig13", "Figure 13: the starting guess of the minimum-time kip-up",
     load_fig13, draw_fig_guess},
    {"fig14",
     "Figure 14: a non-optimal control meeting the boundary "
     "conditions",
     load_fig14, draw_fig_guess},
    {"fig15", "Figure 15: minimum time by Formulation 2 of steepest descent",
     load_fig15, draw_fig15},
    {"fig16", "Figure 16: minimum time by Formulation 3 of steepest descent",
     load_fig16, draw_fig16},
    {"fig17", "Figure 17: angle histories for the solution of Figure 16",
     load_fig_angles, draw_fig_angles},
    {"fig18", "Figure 18: the torso deformation", load_fig18, draw_fig18},
    {"stops", "The minimum time against the joint stops' torque bound",
     load_fig_stops, draw_fig_stops},
    {"beyond", "Beyond the thesis: the certified minimum-time controls",
     load_fig_beyond, draw_fig_beyond},
    {"sticks", "Stick figures: the minimum-time kip-up over the sample one",
     load_fig_sticks, draw_fig_sticks},
    {"convergence", "Convergence of the minimum-time methods",
     load_fig_convergence, draw_fig_convergence},
    {"model", "The three-link model and its angles", load_fig_body_model,
     draw_fig_body_model},
    {"torques", "Joint torques of the take and the optimum, with their limits",
     load_fig_body_torques, draw_fig_body_torques},
    {"power", "Joint power and mechanical energy", load_fig_body_power,
     draw_fig_body_power},
    {"com", "The centre of mass's path", load_fig_body_com, draw_fig_body_com},
    {"chrono", "Chronophotograph of the take and the optimum",
     load_fig_body_chrono, draw_fig_body_chrono},
    {"table1", "Table 1 beside the final state each method reached",
     load_fig_body_table1, draw_fig_body_table1},
    {"summary", "The thesis's numbers beside ours", load_fig_body_summary,
     draw_fig_body_summary},
    {"errors", "Table of errors per stage", load_errors_table,
     draw_errors_table},
};
const int report_nfigures = sizeof report_figures / sizeof report_figures[0];
_Static_assert(sizeof report_figures / sizeof report_figures[0] <=
                   REPORT_MAX_FIGURES,
               "raise REPORT_MAX_FIGURES");

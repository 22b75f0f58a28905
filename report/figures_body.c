/* What a biomechanist looks for in a kip-up: the joint torques beside their
 * limits, the joints' power and the body's mechanical energy, the path of
 * the centre of mass, a chronophotograph, the three-link model drawn with
 * its angles, and the final state every method reached beside Table 1.
 *
 * Every number comes from the pipeline's files through lib/ (kip_body,
 * kip_limits, kip_model): the take's state from kip-smooth, its torques
 * from kip-validate torques, the optimum's from kip-optimize; nothing of
 * the model is written again here.  Each load turns its inputs into "body
 * series" (one row per instant, the columns of body_cols) in d->sto, the
 * take first, so the drawing only plots them. */
#include "kip_body.h"
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_limits.h"
#include "kip_links_io.h"
#include "report.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#define DEG (180.0 / M_PI)
#define FTLB 1.3558179483

/* The optimum's solutions shown beside the take: the certified minimum
 * time (which uses the joint stops as catapults) and the one whose stop
 * springs stay within 200 ft-lb, about the strongest voluntary torque. */
static const char *const body_methods[] = {"direct", "stops200"};
enum { NBODY_METHODS = 2 };

/* The columns of a body series (SI: s, rad, N m, W, J, m). */
enum {
  BC_TIME,
  BC_PHI,
  BC_THETA,
  BC_PSI,
  BC_U1,
  BC_U1_SD,
  BC_U2,
  BC_U2_SD,
  BC_U1_LO,
  BC_U1_HI,
  BC_U2_LO,
  BC_U2_HI,
  BC_P1,
  BC_P2,
  BC_P_BAR, /* the bar torque's power, u_bar phi' (the take's) */
  BC_E,
  BC_E_STOP,
  BC_COM_X,
  BC_COM_Y,
  BC_SHOULDER_X,
  BC_SHOULDER_Y,
  BC_HIP_X,
  BC_HIP_Y,
  BC_FEET_X,
  BC_FEET_Y,
  BC_PAST_SHOULDER, /* rad past the shoulder's stop (0: inside) */
  BC_PAST_HIP,
  BC_NCOLS
};
static const char *const body_cols[BC_NCOLS] = {"time",       "phi",
                                                "theta",      "psi",
                                                "u1",         "u1_sd",
                                                "u2",         "u2_sd",
                                                "u1_lo",      "u1_hi",
                                                "u2_lo",      "u2_hi",
                                                "P1",         "P2",
                                                "P_bar",      "E",
                                                "E_stop",     "com_x",
                                                "com_y",      "shoulder_x",
                                                "shoulder_y", "hip_x",
                                                "hip_y",      "feet_x",
                                                "feet_y",     "past_shoulder",
                                                "past_hip"};

/* The subject's links, the limits and the model with its stops. */
typedef struct body_model {
  kip_links L;
  kip_model m;
  kip_limits lim;
} body_model;

static int body_model_load(const report_inputs *in, const char *fig,
                           body_model *b, figure_data *d) {
  int st = kip_links_load(in->subject, &b->L);
  if (st)
    return kip_error(st, "%s needs %s: %s", fig, in->subject,
                     kip_error_message());
  if ((st = kip_limits_read(in->limits, &b->lim)))
    return kip_error(st, "%s needs %s: %s", fig, in->limits,
                     kip_error_message());
  memset(&b->m, 0, sizeof b->m);
  kip_consts_from_links(&b->L, &b->m.c);
  b->m.stops = b->lim.stops;
  b->m.use_stops = 1;
  d->l1 = b->L.l1;
  d->l2 = b->L.l2;
  d->l3 = 2 * b->L.r3;
  report_add_input(d, NULL, in->subject, " (the subject: the links)");
  report_add_input(d, NULL, in->limits,
                   " (the torque limits and the joint stops)");
  return KIP_OK;
}

/* One row of a body series at state X (rates may be NaN: then only the
 * positions mean something) with torques u and their sd. */
static void body_row(const body_model *b, double t, const double X[KIP_NX],
                     const double u[KIP_NU], const double usd[KIP_NU],
                     double u_bar, double row[BC_NCOLS]) {
  double lo[KIP_NU], hi[KIP_NU], P[KIP_NU], com[2], pen[KIP_NSTOPS];
  double px[KIP_BODY_NPOINTS], py[KIP_BODY_NPOINTS];
  kip_limits_eval(&b->lim, X, lo, hi, NULL, NULL);
  kip_joint_power(X, u, P);
  kip_body_com(&b->L, X, com);
  kip_body_points(&b->L, X, px, py);
  kip_stop_penetration(&b->m.stops, X, pen);
  double v[BC_NCOLS] = {t,
                        X[KIP_PHI],
                        X[KIP_THETA],
                        X[KIP_PSI],
                        u[0],
                        usd[0],
                        u[1],
                        usd[1],
                        lo[0],
                        hi[0],
                        lo[1],
                        hi[1],
                        P[0],
                        P[1],
                        u_bar * X[KIP_PHI_DOT],
                        kip_mechanical_energy(&b->m, X),
                        kip_stop_energy(&b->m, X),
                        com[0],
                        com[1],
                        px[KIP_BODY_SHOULDER],
                        py[KIP_BODY_SHOULDER],
                        px[KIP_BODY_HIP],
                        py[KIP_BODY_HIP],
                        px[KIP_BODY_FEET],
                        py[KIP_BODY_FEET],
                        pen[KIP_STOP_SHOULDER_LO] + pen[KIP_STOP_SHOULDER_HI],
                        pen[KIP_STOP_HIP_LO] + pen[KIP_STOP_HIP_HI]};
  memcpy(row, v, sizeof v);
}

/* A pipeline file, read whole; errors name the figure and the file. */
static int read_input(const char *fig, const char *path, kip_sto *s) {
  int st = kip_sto_read(path, s);
  if (st) {
    char why[1024];
    snprintf(why, sizeof why, "%s", kip_error_message());
    return kip_error(st, "%s needs %s: %s", fig, path, why);
  }
  return KIP_OK;
}

static int need_columns(const kip_sto *s, const char *path, const char *fig,
                        const char *const *cols, int n) {
  for (int k = 0; k < n; k++)
    if (kip_sto_col(s, cols[k]) < 0)
      return kip_error(KIP_EINPUT, "%s: %s needs a column '%s'", path, fig,
                       cols[k]);
  return KIP_OK;
}

static const char *const state_cols[KIP_NX] = {
    "phi", "phi_dot", "theta", "theta_dot", "psi", "psi_dot"};

static kip_sto *new_series(figure_data *d, const char *name) {
  if (d->nsto == (int)(sizeof d->sto / sizeof d->sto[0]))
    return NULL;
  kip_sto *s = &d->sto[d->nsto];
  if (kip_sto_init(s, name, BC_NCOLS, body_cols))
    return NULL;
  d->nsto++;
  return s;
}

/* The take: its smoothed state (kip-smooth) and the torques its motion
 * needs (kip-validate torques), at the smoothed series' instants. */
static int body_take(const report_inputs *in, const body_model *b,
                     figure_data *d, const char *fig) {
  kip_sto sm, tq;
  int st = read_input(fig, in->smoothed, &sm);
  if (st)
    return st;
  if ((st = read_input(fig, in->film_torques, &tq))) {
    kip_sto_free(&sm);
    return st;
  }
  static const char *const tcols[] = {"u1", "u1_sd", "u2", "u2_sd", "u_bar"};
  st = need_columns(&sm, in->smoothed, fig, state_cols, KIP_NX);
  if (!st)
    st = need_columns(&tq, in->film_torques, fig, tcols, 5);
  kip_sto *out = st ? NULL : new_series(d, "take");
  if (!st && !out)
    st = kip_error(KIP_ESYSTEM, "%s: out of memory", fig);
  int js[KIP_NX], jt[5];
  for (int k = 0; !st && k < KIP_NX; k++)
    js[k] = kip_sto_col(&sm, state_cols[k]);
  for (int k = 0; !st && k < 5; k++)
    jt[k] = kip_sto_col(&tq, tcols[k]);
  for (size_t i = 0; !st && i < sm.nrows; i++) {
    double t = kip_sto_at(&sm, i, 0), X[KIP_NX], u[2], usd[2], row[BC_NCOLS];
    for (int k = 0; k < KIP_NX; k++)
      X[k] = kip_sto_at(&sm, i, js[k]);
    u[0] = report_at_time(&tq, jt[0], t);
    usd[0] = report_at_time(&tq, jt[1], t);
    u[1] = report_at_time(&tq, jt[2], t);
    usd[1] = report_at_time(&tq, jt[3], t);
    body_row(b, t, X, u, usd, report_at_time(&tq, jt[4], t), row);
    st = kip_sto_append_row(out, row);
  }
  if (!st) {
    report_add_input(d, &sm, in->smoothed, " (the take's state)");
    report_add_input(d, &tq, in->film_torques,
                     " (the take's torques, by inverse dynamics)");
    report_series_words(in, in->smoothed, "kip-up", d->label[0],
                        sizeof d->label[0]);
  }
  kip_sto_free(&sm);
  kip_sto_free(&tq);
  return st;
}

static double series_end(const kip_sto *s) {
  return s->nrows ? kip_sto_at(s, s->nrows - 1, 0) : NAN;
}

/* The optimum must be of the subject the take is reduced with: its header
 * names the constants it was solved with. */
static int same_constants(const kip_sto *s, const char *path,
                          const body_model *b) {
  const char *keys[12] = {"A", "B", "C", "D", "E", "F",
                          "J", "M", "N", "V", "W", "R"};
  const kip_consts *c = &b->m.c;
  const double mine[12] = {c->A, c->B, c->C, c->D, c->E, c->F,
                           c->J, c->M, c->N, c->V, c->W, c->R};
  for (int k = 0; k < 12; k++) {
    const char *v = kip_sto_meta(s, keys[k]);
    if (v && fabs(atof(v) - mine[k]) > 1e-6 * fmax(1, fabs(mine[k])))
      return kip_error(KIP_EINPUT,
                       "%s: solved with %s = %s, but the subject gives %.10g: "
                       "another subject's solution",
                       path, keys[k], v, mine[k]);
  }
  return KIP_OK;
}

static const char *mintime_path(const report_inputs *in, const char *method) {
  for (int k = 0; k < report_nmintime; k++)
    if (!strcmp(report_mintime_methods[k], method))
      return in->mintime[k];
  return "";
}

static int file_exists(const char *path) {
  struct stat sb;
  return stat(path, &sb) == 0;
}

/* One of the optimum's solutions as a body series. */
static int body_optimum(const char *path, const char *method,
                        const body_model *b, figure_data *d, const char *fig) {
  kip_sto s;
  int st = read_input(fig, path, &s);
  if (st)
    return st;
  static const char *const ucols[] = {"u1", "u2"};
  st = need_columns(&s, path, fig, state_cols, KIP_NX);
  if (!st)
    st = need_columns(&s, path, fig, ucols, 2);
  if (!st)
    st = same_constants(&s, path, b);
  kip_sto *out = st ? NULL : new_series(d, method);
  if (!st && !out)
    st = kip_error(KIP_ESYSTEM, "%s: out of memory", fig);
  int j[KIP_NX], ju1 = kip_sto_col(&s, "u1"), ju2 = kip_sto_col(&s, "u2");
  for (int k = 0; !st && k < KIP_NX; k++)
    j[k] = kip_sto_col(&s, state_cols[k]);
  for (size_t i = 0; !st && i < s.nrows; i++) {
    double X[KIP_NX], row[BC_NCOLS];
    for (int k = 0; k < KIP_NX; k++)
      X[k] = kip_sto_at(&s, i, j[k]);
    double u[2] = {kip_sto_at(&s, i, ju1), kip_sto_at(&s, i, ju2)};
    double usd[2] = {NAN, NAN};
    body_row(b, kip_sto_at(&s, i, 0), X, u, usd, 0, row);
    st = kip_sto_append_row(out, row);
  }
  if (!st) {
    /* t_f is the header's; a motion without one ends at its last row */
    const char *tf = kip_sto_meta(&s, "tf");
    double tfv = tf ? atof(tf) : series_end(&s);
    kip_sto_set_meta(out, "tf", "%.10g", tfv);
    report_add_input(d, &s, path, NULL);
    snprintf(d->label[d->nsto - 1], sizeof d->label[0],
             "minimum-time kip-up (%s), t_f = %.4g s", method, tfv);
  }
  kip_sto_free(&s);
  return st;
}

/* The take, then each of the optimum's solutions; with --take-only (a
 * take reduced without the optimizer's runs) a solution that does not
 * exist is left out and *alone says the take is shown alone. */
static int load_body(const report_inputs *in, figure_data *d, const char *fig,
                     body_model *b, int *alone) {
  int st = body_model_load(in, fig, b, d);
  if (!st)
    st = body_take(in, b, d, fig);
  *alone = 1;
  for (int k = 0; !st && k < NBODY_METHODS; k++) {
    const char *path = mintime_path(in, body_methods[k]);
    if (in->skip_missing && !file_exists(path))
      continue;
    st = body_optimum(path, body_methods[k], b, d, fig);
    *alone = 0;
  }
  return st;
}

/* Styles: the take black, the certified optimum orange, the one with the
 * stops held within 200 ft-lb blue. */
static kip_style body_style(const kip_sto *s) {
  if (!strcmp(s->name, "direct"))
    return kip_style_series(2);
  if (!strcmp(s->name, "stops200"))
    return kip_style_series(1);
  return kip_style_series(0);
}

static double *column_scaled(const kip_sto *s, int j, double k) {
  double *v = malloc(sizeof *v * (s->nrows ? s->nrows : 1));
  for (size_t i = 0; v && i < s->nrows; i++)
    v[i] = kip_sto_at(s, i, (size_t)j) * k;
  return v;
}

/* Column j's extreme (largest |value|) over the series, scaled. */
static double peak_of(const kip_sto *s, int j, double k) {
  double best = 0;
  for (size_t i = 0; i < s->nrows; i++) {
    double v = kip_sto_at(s, i, (size_t)j);
    if (isfinite(v) && fabs(v) > fabs(best))
      best = v;
  }
  return best * k;
}

/* The share of instants whose torque lies beyond its limit (by more than
 * a part in a million, as kip-validate torques counts). */
static double share_beyond(const kip_sto *s) {
  size_t n = 0, out = 0;
  for (size_t i = 0; i < s->nrows; i++) {
    double u1 = kip_sto_at(s, i, BC_U1), u2 = kip_sto_at(s, i, BC_U2);
    if (!isfinite(u1) || !isfinite(u2))
      continue;
    n++;
    double tol1 = 1e-6 * fmax(1, kip_sto_at(s, i, BC_U1_HI));
    double tol2 = 1e-6 * fmax(1, kip_sto_at(s, i, BC_U2_HI));
    out += u1 > kip_sto_at(s, i, BC_U1_HI) + tol1 ||
           u1 < kip_sto_at(s, i, BC_U1_LO) - tol1 ||
           u2 > kip_sto_at(s, i, BC_U2_HI) + tol2 ||
           u2 < kip_sto_at(s, i, BC_U2_LO) - tol2;
  }
  return n ? (double)out / n : NAN;
}

/* The share of instants with both torques on a limit (within 1 % of the
 * range between the limits): how bang-bang a control is. */
static double share_on_limits(const kip_sto *s) {
  size_t n = 0, on = 0;
  for (size_t i = 0; i < s->nrows; i++) {
    int both = 1;
    for (int c = 0; c < 2; c++) {
      double u = kip_sto_at(s, i, c ? BC_U2 : BC_U1);
      double lo = kip_sto_at(s, i, c ? BC_U2_LO : BC_U1_LO);
      double hi = kip_sto_at(s, i, c ? BC_U2_HI : BC_U1_HI);
      double tol = 0.01 * (hi - lo);
      both &= fabs(u - lo) <= tol || fabs(u - hi) <= tol;
    }
    n++;
    on += both;
  }
  return n ? (double)on / n : NAN;
}

/* "; the optimizer's solutions are not part of this reduction: the take
 * alone" for captions under --take-only. */
static const char *alone_words(int alone) {
  return alone ? " The optimizer's solutions are not part of this take's "
                 "reduction: the take is shown alone."
               : "";
}

/* ---- joint torques ------------------------------------------------------ */

int load_fig_body_torques(const report_inputs *in, figure_data *d) {
  body_model b;
  int alone;
  int st = load_body(in, d, "the joint-torque page", &b, &alone);
  if (st)
    return st;
  if (alone)
    snprintf(d->title, sizeof d->title,
             "Joint torques of the take, with their limits");
  const kip_sto *take = &d->sto[0];
  char opt[600] = "";
  for (int k = 1; k < d->nsto; k++) {
    size_t n = strlen(opt);
    snprintf(opt + n, sizeof opt - n,
             "%s %s: peaks %.4g and %.4g ft-lb, each torque on one of its "
             "limits at %.3g %% of the instants",
             k > 1 ? ";" : " The optimum,", d->sto[k].name,
             peak_of(&d->sto[k], BC_U1, 1 / FTLB),
             peak_of(&d->sto[k], BC_U2, 1 / FTLB),
             100 * share_on_limits(&d->sto[k]));
  }
  snprintf(d->caption, sizeof d->caption,
           "Joint torques against time in seconds (each motion from its own "
           "start): the shoulder's u1 (top) and the hip's u2 (bottom), "
           "voluntary (the joint stops' springs taken off), in ft-lb, each "
           "with its torque limits along its own trajectory (thin lines of "
           "its colour, data/limits.ini through kip_limits). The %s needs, "
           "by inverse dynamics, peaks of %.4g ft-lb at the shoulder and "
           "%.4g ft-lb at the hip, beyond a limit at %.3g %% of its "
           "instants; its grey band is +-1 sd, wide near the ends where the "
           "smoothed accelerations are least certain (values beyond the "
           "panel are clipped).%s%s",
           d->label[0], peak_of(take, BC_U1, 1 / FTLB),
           peak_of(take, BC_U2, 1 / FTLB), 100 * share_beyond(take), opt,
           alone_words(alone));
  if (!alone)
    snprintf(d->caption + strlen(d->caption),
             sizeof d->caption - strlen(d->caption), ".");
  return KIP_OK;
}

/* The y range of a torque panel: every limit and the optimum's torques,
 * and the take's where they are within twice the largest limit (its ends
 * can be far beyond, with sd to match; the panel clips them). */
static kip_range torque_range(const figure_data *d, int ju, int jlo, int jhi) {
  kip_range r;
  kip_range_init(&r);
  double big = 0;
  for (int k = 0; k < d->nsto; k++)
    for (size_t i = 0; i < d->sto[k].nrows; i++) {
      double lo = kip_sto_at(&d->sto[k], i, jlo) / FTLB;
      double hi = kip_sto_at(&d->sto[k], i, jhi) / FTLB;
      kip_range_add_value(&r, lo);
      kip_range_add_value(&r, hi);
      big = fmax(big, fmax(fabs(lo), fabs(hi)));
    }
  for (int k = 0; k < d->nsto; k++)
    for (size_t i = 0; i < d->sto[k].nrows; i++) {
      double u = kip_sto_at(&d->sto[k], i, ju) / FTLB;
      if (k || fabs(u) <= 2 * big)
        kip_range_add_value(&r, u);
    }
  return r;
}

static kip_range time_range(const figure_data *d) {
  kip_range r;
  kip_range_init(&r);
  kip_range_add_value(&r, 0);
  for (int k = 0; k < d->nsto; k++)
    kip_range_add_value(&r, series_end(&d->sto[k]));
  return r;
}

/* Series k's torque j with its limits (and its sd band when it has one).
 * The take's band is cut at the panel's range yr and its torque broken
 * where it leaves it: near the ends of the take the inverse dynamics'
 * sd is hundreds of ft-lb, and a band drawn past the frame would be
 * clipped where the legend cannot see it. */
static int torque_series(kip_axes *ax, const figure_data *d, int k, int ju,
                         int jsd, int jlo, int jhi, kip_range yr) {
  const kip_sto *s = &d->sto[k];
  double *t = column_scaled(s, BC_TIME, 1), *u = column_scaled(s, ju, 1 / FTLB);
  double *sd = column_scaled(s, jsd, 1 / FTLB);
  double *lo = column_scaled(s, jlo, 1 / FTLB),
         *hi = column_scaled(s, jhi, 1 / FTLB);
  if (!t || !u || !sd || !lo || !hi) {
    free(t), free(u), free(sd), free(lo), free(hi);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_style st = body_style(s), lim = kip_style_band(k ? (k == 1 ? 2 : 1) : 3);
  lim.width = 0.9;
  if (k == 0) {
    double *a = malloc(sizeof *a * (s->nrows ? s->nrows : 1));
    double *z = malloc(sizeof *z * (s->nrows ? s->nrows : 1));
    for (size_t i = 0; a && z && i < s->nrows; i++) {
      a[i] = fmax(yr.lo, u[i] - sd[i]), z[i] = fmin(yr.hi, u[i] + sd[i]);
      if (!(u[i] >= yr.lo && u[i] <= yr.hi))
        u[i] = NAN;
    }
    if (a && z)
      kip_axes_band(ax, t, a, z, s->nrows, kip_style_band(3), NULL);
    free(a), free(z);
    lim = kip_style_series(3);
    lim.width = 0.8;
    lim.ndash = 0;
  }
  kip_axes_line(ax, t, lo, s->nrows, lim, NULL);
  kip_axes_line(ax, t, hi, s->nrows, lim, NULL);
  kip_axes_line(ax, t, u, s->nrows, st, d->label[k]);
  free(t), free(u), free(sd), free(lo), free(hi);
  return KIP_OK;
}

int draw_fig_body_torques(cairo_t *cr, const figure_data *d, double x, double y,
                          double w, double h) {
  const int ju[2] = {BC_U1, BC_U2}, jsd[2] = {BC_U1_SD, BC_U2_SD};
  const int jlo[2] = {BC_U1_LO, BC_U2_LO}, jhi[2] = {BC_U1_HI, BC_U2_HI};
  const char *title[2] = {"Shoulder torque u1 and its limits",
                          "Hip torque u2 and its limits"};
  double ph = (h - 45) / 2;
  for (int p = 0; p < 2; p++) {
    kip_axes ax;
    kip_range yr = torque_range(d, ju[p], jlo[p], jhi[p]);
    kip_axes_begin(&ax, cr, x, y + p * (ph + 45), w, ph, time_range(d), yr, 1,
                   p ? "time (s)" : NULL, "torque (ft-lb)", title[p]);
    kip_axes_hline(&ax, 0, kip_style_band(3), NULL);
    int st = KIP_OK;
    for (int k = d->nsto - 1; !st && k >= 0; k--)
      st = torque_series(&ax, d, k, ju[p], jsd[p], jlo[p], jhi[p], yr);
    kip_axes_end(&ax);
    if (st)
      return st;
  }
  return KIP_OK;
}

/* ---- joint power and mechanical energy -------------------------------- */

/* The trapezoid rule's integral of column j (or of j + j2 when j2 >= 0)
 * over the series: the work a power column does. */
static double work_of(const kip_sto *s, int j, int j2) {
  double w = 0;
  for (size_t i = 1; i < s->nrows; i++) {
    double a = kip_sto_at(s, i - 1, (size_t)j), b = kip_sto_at(s, i, (size_t)j);
    if (j2 >= 0) {
      a += kip_sto_at(s, i - 1, (size_t)j2);
      b += kip_sto_at(s, i, (size_t)j2);
    }
    if (isfinite(a) && isfinite(b))
      w += 0.5 * (a + b) * (kip_sto_at(s, i, 0) - kip_sto_at(s, i - 1, 0));
  }
  return w;
}

static double energy_change(const kip_sto *s) {
  return s->nrows ? kip_sto_at(s, s->nrows - 1, BC_E) - kip_sto_at(s, 0, BC_E)
                  : NAN;
}

/* The energy balance of series k for the caption: the change of E, the
 * joints' work, and for the take the bar torque's work. */
static void balance_words(const figure_data *d, int k, char *buf, size_t cap) {
  const kip_sto *s = &d->sto[k];
  double dE = energy_change(s), W = work_of(s, BC_P1, BC_P2);
  if (k == 0)
    snprintf(buf, cap,
             "the take's energy changes by %.4g J while its joints do %.4g J "
             "of work; the rest, %.4g J, compares with the work of the torque "
             "at the bar that inverse dynamics finds (u_bar phi', %.4g J), "
             "which the model holds at zero",
             dE, W, dE - W, work_of(s, BC_P_BAR, -1));
  else
    snprintf(buf, cap,
             "%s: E goes from %.4g J to %.4g J, a change of %.4g J, and the "
             "joints' work is %.4g J (the work-energy theorem, to %.2g J)",
             s->name, kip_sto_at(s, 0, BC_E), kip_sto_at(s, s->nrows - 1, BC_E),
             dE, W, fabs(dE - W));
}

int load_fig_body_power(const report_inputs *in, figure_data *d) {
  body_model b;
  int alone;
  int st = load_body(in, d, "the joint-power page", &b, &alone);
  if (st)
    return st;
  if (alone)
    snprintf(d->title, sizeof d->title,
             "Joint power and mechanical energy of the take");
  char bal[3][400];
  for (int k = 0; k < 3; k++)
    bal[k][0] = '\0';
  for (int k = 0; k < d->nsto && k < 3; k++)
    balance_words(d, k, bal[k], sizeof bal[k]);
  snprintf(d->caption, sizeof d->caption,
           "Joint power and the body's mechanical energy against time in "
           "seconds. Power (W) is each voluntary joint torque times the "
           "joint's relative angular velocity: u1 theta' at the shoulder, u2 "
           "psi' at the hip; positive where the muscles put energy in. The "
           "energy E (J) is the three links' kinetic and potential energy "
           "(zero at the bar's height) plus what the joint stops' springs "
           "hold (kip_mechanical_energy). Over the motion %s%s%s%s%s.%s",
           bal[0], *bal[1] ? "; " : "", bal[1], *bal[2] ? "; " : "", bal[2],
           alone_words(alone));
  return KIP_OK;
}

static int plot_column(kip_axes *ax, const figure_data *d, int k, int j,
                       double scale, int with_label) {
  const kip_sto *s = &d->sto[k];
  double *t = column_scaled(s, BC_TIME, 1), *v = column_scaled(s, j, scale);
  if (!t || !v) {
    free(t), free(v);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  kip_axes_line(ax, t, v, s->nrows, body_style(s),
                with_label ? d->label[k] : NULL);
  free(t), free(v);
  return KIP_OK;
}

static kip_range column_range(const figure_data *d, int j) {
  kip_range r;
  kip_range_init(&r);
  for (int k = 0; k < d->nsto; k++)
    for (size_t i = 0; i < d->sto[k].nrows; i++)
      kip_range_add_value(&r, kip_sto_at(&d->sto[k], i, (size_t)j));
  return r;
}

int draw_fig_body_power(cairo_t *cr, const figure_data *d, double x, double y,
                        double w, double h) {
  const int cols[3] = {BC_P1, BC_P2, BC_E};
  const char *yl[3] = {"power (W)", "power (W)", "energy (J)"};
  const char *title[3] = {"Shoulder power u1 theta'", "Hip power u2 psi'",
                          "Mechanical energy E (kinetic + potential + stops)"};
  double ph = (h - 2 * 40) / 3;
  for (int p = 0; p < 3; p++) {
    kip_axes ax;
    kip_axes_begin(&ax, cr, x, y + p * (ph + 40), w, ph, time_range(d),
                   column_range(d, cols[p]), 1, p == 2 ? "time (s)" : NULL,
                   yl[p], title[p]);
    if (p < 2)
      kip_axes_hline(&ax, 0, kip_style_band(3), NULL);
    int st = KIP_OK;
    for (int k = d->nsto - 1; !st && k >= 0; k--)
      st = plot_column(&ax, d, k, cols[p], 1, p == 2);
    kip_axes_end(&ax);
    if (st)
      return st;
  }
  return KIP_OK;
}

/* ---- the centre of mass's path ---------------------------------------- */

int load_fig_body_com(const report_inputs *in, figure_data *d) {
  body_model b;
  int alone;
  int st = load_body(in, d, "the centre-of-mass page", &b, &alone);
  if (st)
    return st;
  char ends[3][200];
  for (int k = 0; k < 3; k++)
    ends[k][0] = '\0';
  for (int k = 0; k < d->nsto && k < 3; k++) {
    const kip_sto *s = &d->sto[k];
    double lo = INFINITY, hi = -INFINITY;
    for (size_t i = 0; i < s->nrows; i++) {
      lo = fmin(lo, kip_sto_at(s, i, BC_COM_Y));
      hi = fmax(hi, kip_sto_at(s, i, BC_COM_Y));
    }
    double xlo = INFINITY, xhi = -INFINITY;
    for (size_t i = 0; i < s->nrows; i++) {
      xlo = fmin(xlo, kip_sto_at(s, i, BC_COM_X));
      xhi = fmax(xhi, kip_sto_at(s, i, BC_COM_X));
    }
    snprintf(ends[k], sizeof ends[k],
             "%s%s: x from %.3g to %.3g m, y from %.3g to %.3g m, ending at "
             "(%.3g, %.3g) m",
             k ? "; " : "", k ? s->name : "the take", xlo, xhi, lo, hi,
             kip_sto_at(s, s->nrows - 1, BC_COM_X),
             kip_sto_at(s, s->nrows - 1, BC_COM_Y));
  }
  snprintf(d->caption, sizeof d->caption,
           "Path of the whole body's centre of mass about the bar (x toward "
           "the performer's front, y up, m; the bar at the origin), from the "
           "three links' centres of mass weighted by their masses "
           "(kip_body_com); a circle marks the start, a square the end. From "
           "the hang in front of the bar the centre of mass swings back "
           "(x < 0), forward again and then up over the bar: %s%s%s.%s",
           ends[0], ends[1], ends[2], alone_words(alone));
  return KIP_OK;
}

/* Ranges with the same metres per point on both axes, so the path keeps
 * its shape; the bar is inside. */
static void equal_aspect(const figure_data *d, double w, double h,
                         kip_range *xr, kip_range *yr) {
  *xr = column_range(d, BC_COM_X);
  *yr = column_range(d, BC_COM_Y);
  kip_range_add_value(xr, 0);
  kip_range_add_value(yr, 0);
  double sx = (xr->hi - xr->lo) * 1.1 + 0.05,
         sy = (yr->hi - yr->lo) * 1.1 + 0.05;
  double k = fmax(sx / w, sy / h); /* m per pt */
  double cx = 0.5 * (xr->lo + xr->hi), cy = 0.5 * (yr->lo + yr->hi);
  xr->lo = cx - 0.5 * k * w, xr->hi = cx + 0.5 * k * w;
  yr->lo = cy - 0.5 * k * h, yr->hi = cy + 0.5 * k * h;
}

int draw_fig_body_com(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  kip_range xr, yr;
  equal_aspect(d, w, h - 20, &xr, &yr);
  kip_axes ax;
  kip_axes_begin(&ax, cr, x, y, w, h - 20, xr, yr, 0, "x (m)", "y (m)",
                 "Centre of mass about the bar");
  kip_axes_hline(&ax, 0, kip_style_band(3), NULL);
  kip_axes_vline(&ax, 0, kip_style_band(3), NULL);
  double zero = 0;
  kip_style bar = kip_style_series(0);
  bar.marker = 1;
  kip_axes_points(&ax, &zero, &zero, 1, bar, "the bar");
  for (int k = d->nsto - 1; k >= 0; k--) {
    const kip_sto *s = &d->sto[k];
    double *cx = column_scaled(s, BC_COM_X, 1),
           *cy = column_scaled(s, BC_COM_Y, 1);
    if (!cx || !cy) {
      free(cx), free(cy);
      kip_axes_end(&ax);
      return kip_error(KIP_ESYSTEM, "out of memory");
    }
    kip_style st = body_style(s);
    kip_axes_line(&ax, cx, cy, s->nrows, st, d->label[k]);
    if (s->nrows) {
      st.marker = 1;
      kip_axes_points(&ax, cx, cy, 1, st, NULL);
      st.marker = 2;
      kip_axes_points(&ax, cx + s->nrows - 1, cy + s->nrows - 1, 1, st, NULL);
    }
    free(cx), free(cy);
  }
  kip_axes_end(&ax);
  return KIP_OK;
}

/* ---- the chronophotograph ---------------------------------------------- */

/* The digitized take: each frame's angles as kip-digitize measured them
 * (frames without all three are left out), positions by kip_body. */
static int chrono_take(const report_inputs *in, const body_model *b,
                       figure_data *d, const char *fig) {
  kip_sto a;
  int st = read_input(fig, in->angles, &a);
  if (st)
    return st;
  static const char *const cols[] = {"phi", "theta", "psi"};
  st = need_columns(&a, in->angles, fig, cols, 3);
  kip_sto *out = st ? NULL : new_series(d, "take");
  if (!st && !out)
    st = kip_error(KIP_ESYSTEM, "%s: out of memory", fig);
  int jp = kip_sto_col(&a, "phi"), jt = kip_sto_col(&a, "theta"),
      js = kip_sto_col(&a, "psi");
  for (size_t i = 0; !st && i < a.nrows; i++) {
    double X[KIP_NX] = {kip_sto_at(&a, i, jp), NAN, kip_sto_at(&a, i, jt), NAN,
                        kip_sto_at(&a, i, js), NAN};
    if (!isfinite(X[KIP_PHI]) || !isfinite(X[KIP_THETA]) ||
        !isfinite(X[KIP_PSI]))
      continue;
    double u[2] = {NAN, NAN}, row[BC_NCOLS];
    body_row(b, kip_sto_at(&a, i, 0), X, u, u, NAN, row);
    st = kip_sto_append_row(out, row);
  }
  if (!st) {
    report_add_input(d, &a, in->angles, " (the digitized angles)");
    report_series_words(in, in->angles, "kip-up", d->label[0],
                        sizeof d->label[0]);
  }
  kip_sto_free(&a);
  return st;
}

#define CHRONO_STEP 0.1 /* s between figures */

/* Whether row i of series s is drawn: the first row at or after each
 * multiple of CHRONO_STEP (*next, from 0), and the last row. */
static int chrono_drawn(const kip_sto *s, size_t i, double *next) {
  double t = kip_sto_at(s, i, 0);
  if (t + 1e-9 < *next && i + 1 < s->nrows)
    return 0;
  while (*next <= t + 1e-9)
    *next += CHRONO_STEP;
  return 1;
}

/* How many figures of series s are drawn with a joint beyond its stop. */
static int chrono_past_stops(const kip_sto *s, int *shown) {
  int n = 0;
  double next = 0;
  *shown = 0;
  for (size_t i = 0; i < s->nrows; i++) {
    if (!chrono_drawn(s, i, &next))
      continue;
    (*shown)++;
    n += kip_sto_at(s, i, BC_PAST_SHOULDER) > 0 ||
         kip_sto_at(s, i, BC_PAST_HIP) > 0;
  }
  return n;
}

int load_fig_body_chrono(const report_inputs *in, figure_data *d) {
  const char *fig = "the chronophotograph";
  body_model b;
  int st = body_model_load(in, fig, &b, d);
  if (!st)
    st = chrono_take(in, &b, d, fig);
  /* Two panels, so the figures are large enough to read: the take and
   * the optimum whose stop springs stay within what a body can bear. */
  const char *path = mintime_path(in, "stops200");
  int alone = in->skip_missing && !file_exists(path);
  if (!st && !alone)
    st = body_optimum(path, "stops200", &b, d, fig);
  if (st)
    return st;
  if (alone)
    snprintf(d->title, sizeof d->title, "Chronophotograph of the take");
  char past[3][160];
  for (int k = 0; k < 3; k++)
    past[k][0] = '\0';
  for (int k = 0; k < d->nsto && k < 3; k++) {
    int shown, n = chrono_past_stops(&d->sto[k], &shown);
    snprintf(past[k], sizeof past[k], "%s%s: %d of %d figures", k ? "; " : "",
             k ? d->sto[k].name : "the take", n, shown);
  }
  snprintf(d->caption, sizeof d->caption,
           "Chronophotograph: stick figures every %.1f s from the start to the "
           "end of each motion, superimposed, faint early and dark late: "
           "arms (blue), torso and head (green), legs (brown), from the bar "
           "(black disk) with the subject's link lengths, the performer "
           "facing right. A joint is drawn red where its angle is beyond its "
           "joint stop (data/limits.ini), where the model's stop spring "
           "pushes back: %s%s%s. The optimum drawn is the one with every "
           "stop spring within 200 ft-lb; the certified minimum time uses "
           "the stops as catapults.%s",
           CHRONO_STEP, past[0], past[1], past[2], alone_words(alone));
  return KIP_OK;
}

typedef struct chrono_view {
  double cx, cy, scale; /* the bar on the page, pt per m */
} chrono_view;

static void to_page(const chrono_view *v, double x, double y, double *px,
                    double *py) {
  *px = v->cx + v->scale * x;
  *py = v->cy - v->scale * y; /* y up */
}

/* The box of a stroke from (a, b) to (c, e) on the page, for the PNG's
 * crop (kip_plot records what it draws itself, not these). */
static void note_line(cairo_t *cr, double a, double b, double c, double e,
                      double half_width) {
  kip_plot_note_box(cr, fmin(a, c) - half_width, fmin(b, e) - half_width,
                    fabs(c - a) + 2 * half_width, fabs(e - b) + 2 * half_width);
}

static void segment(cairo_t *cr, const chrono_view *v, double x0, double y0,
                    double x1, double y1, const double rgb[3], double alpha) {
  double a, b, c, e;
  to_page(v, x0, y0, &a, &b);
  to_page(v, x1, y1, &c, &e);
  cairo_set_source_rgba(cr, rgb[0], rgb[1], rgb[2], alpha);
  cairo_move_to(cr, a, b);
  cairo_line_to(cr, c, e);
  note_line(cr, a, b, c, e, 0.5 * cairo_get_line_width(cr));
  cairo_stroke(cr);
}

static const double chrono_arm[3] = {0.0, 0.30, 0.75};
static const double chrono_torso[3] = {0.0, 0.50, 0.20};
static const double chrono_legs[3] = {0.55, 0.30, 0.05};

/* One stick figure: the positions are kip_body's, from the series. */
static void chrono_figure(cairo_t *cr, const chrono_view *v, const kip_sto *s,
                          size_t i, double alpha) {
  double ax = kip_sto_at(s, i, BC_SHOULDER_X),
         ay = kip_sto_at(s, i, BC_SHOULDER_Y);
  double bx = kip_sto_at(s, i, BC_HIP_X), by = kip_sto_at(s, i, BC_HIP_Y);
  double fx = kip_sto_at(s, i, BC_FEET_X), fy = kip_sto_at(s, i, BC_FEET_Y);
  cairo_set_line_width(cr, 1.4);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_dash(cr, NULL, 0, 0);
  segment(cr, v, 0, 0, ax, ay, chrono_arm, alpha);
  segment(cr, v, ax, ay, bx, by, chrono_torso, alpha);
  segment(cr, v, bx, by, fx, fy, chrono_legs, alpha);
  /* The head beyond the shoulders, on the torso line. */
  double tl = hypot(ax - bx, ay - by), hx = ax + 0.2 * (ax - bx) / tl,
         hy = ay + 0.2 * (ay - by) / tl, px, py;
  to_page(v, hx, hy, &px, &py);
  cairo_set_source_rgba(cr, chrono_torso[0], chrono_torso[1], chrono_torso[2],
                        alpha);
  cairo_new_sub_path(cr);
  cairo_arc(cr, px, py, 0.1 * v->scale, 0, 2 * M_PI);
  cairo_stroke(cr);
  const int past[2] = {BC_PAST_SHOULDER, BC_PAST_HIP};
  const double jx[2] = {ax, bx}, jy[2] = {ay, by};
  for (int j = 0; j < 2; j++) {
    if (!(kip_sto_at(s, i, past[j]) > 0))
      continue;
    to_page(v, jx[j], jy[j], &px, &py);
    cairo_set_source_rgba(cr, 0.85, 0.0, 0.0, fmax(alpha, 0.5));
    cairo_new_sub_path(cr);
    cairo_arc(cr, px, py, 2.2, 0, 2 * M_PI);
    note_line(cr, px, py, px, py, 2.2);
    cairo_fill(cr);
  }
}

/* Series s's figures every CHRONO_STEP, the last at its end. */
static void chrono_panel(cairo_t *cr, const chrono_view *v, const kip_sto *s) {
  double T = series_end(s), next = 0;
  for (size_t i = 0; i < s->nrows; i++)
    if (chrono_drawn(s, i, &next))
      chrono_figure(cr, v, s, i,
                    0.2 + 0.8 * (T > 0 ? kip_sto_at(s, i, 0) / T : 1));
  double px, py;
  to_page(v, 0, 0, &px, &py);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_new_sub_path(cr);
  cairo_arc(cr, px, py, 2.5, 0, 2 * M_PI);
  cairo_fill(cr);
}

static void chrono_key(cairo_t *cr, double x, double y) {
  const double *rgb[3] = {chrono_arm, chrono_torso, chrono_legs};
  const char *name[4] = {"arms", "torso and head", "legs",
                         "joint beyond its stop"};
  for (int k = 0; k < 4; k++) {
    double kx = x + k * 110;
    if (k < 3) {
      cairo_set_source_rgb(cr, rgb[k][0], rgb[k][1], rgb[k][2]);
      cairo_set_line_width(cr, 1.5);
      cairo_new_path(cr);
      cairo_move_to(cr, kx, y + 5);
      cairo_line_to(cr, kx + 16, y + 5);
      cairo_stroke(cr);
    } else {
      cairo_set_source_rgb(cr, 0.85, 0, 0);
      cairo_new_path(cr);
      cairo_arc(cr, kx + 8, y + 5, 2.5, 0, 2 * M_PI);
      cairo_fill(cr);
    }
    kip_text_block(cr, kx + 20, y, 90, 8, 0, name[k]);
  }
}

/* The box every figure of every series fills (m), with the heads. */
static void chrono_extent(const figure_data *d, kip_range *xr, kip_range *yr) {
  kip_range_init(xr);
  kip_range_init(yr);
  kip_range_add_value(xr, 0);
  kip_range_add_value(yr, 0);
  const int jx[3] = {BC_SHOULDER_X, BC_HIP_X, BC_FEET_X};
  for (int k = 0; k < d->nsto; k++) {
    double next = 0;
    for (size_t i = 0; i < d->sto[k].nrows; i++) {
      if (!chrono_drawn(&d->sto[k], i, &next))
        continue;
      for (int p = 0; p < 3; p++) {
        kip_range_add_value(xr, kip_sto_at(&d->sto[k], i, jx[p]));
        kip_range_add_value(yr, kip_sto_at(&d->sto[k], i, jx[p] + 1));
      }
    }
  }
  /* the head reaches 0.3 m beyond the shoulders, and a little room */
  xr->lo -= 0.35, xr->hi += 0.35, yr->lo -= 0.35, yr->hi += 0.35;
}

int draw_fig_body_chrono(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h) {
  x -= 44; /* the text width: the panels need no axis labels */
  w += 44;
  int n = d->nsto;
  double gap = 10, head = 24, pw = (w - (n - 1) * gap) / n, ph = h - 30 - head;
  kip_range xr, yr;
  chrono_extent(d, &xr, &yr);
  /* one scale for every panel, so the motions compare */
  double scale = fmin(pw / (xr.hi - xr.lo), ph / (yr.hi - yr.lo));
  ph = fmin(ph, scale * (yr.hi - yr.lo) + 10); /* no empty band below */
  for (int k = 0; k < n; k++) {
    double px = x + k * (pw + gap), top = y + head;
    chrono_view v = {px + pw / 2 - scale * 0.5 * (xr.lo + xr.hi),
                     top + ph / 2 + scale * 0.5 * (yr.lo + yr.hi), scale};
    kip_text_block(cr, px, y, pw, 8.5, 1, d->label[k]);
    chrono_panel(cr, &v, &d->sto[k]);
    cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
    cairo_set_line_width(cr, 0.5);
    cairo_rectangle(cr, px, top, pw, ph);
    cairo_stroke(cr);
    kip_plot_note_box(cr, px, y, pw, head + ph);
  }
  chrono_key(cr, x, y + head + ph + 10);
  return KIP_OK;
}

/* ---- Table 1 beside the final state each method reached --------------- */

/* The methods' columns of the table, in the order they are shown. */
static const char *const table1_methods[] = {"direct", "stops200", "sd2",
                                             "sd3"};
enum { NTABLE1 = 4 };

/* data/table1.ini's final state as a one-row series named "table1". */
static int read_table1(const report_inputs *in, figure_data *d) {
  kip_ini ini;
  int st = kip_ini_read(in->table1, &ini);
  if (st)
    return kip_error(st, "the Table 1 page needs %s: %s", in->table1,
                     kip_error_message());
  static const char *const cols[] = {"time",      "phi", "phi_dot", "theta",
                                     "theta_dot", "psi", "psi_dot"};
  double row[7] = {0};
  for (int k = 0; !st && k < KIP_NX; k++) {
    char key[32];
    snprintf(key, sizeof key, "final.%s", state_cols[k]);
    st = kip_ini_double(&ini, key, &row[k + 1]);
  }
  kip_ini_free(&ini);
  if (st)
    return kip_error(st, "the Table 1 page: %s", kip_error_message());
  kip_sto *s = &d->sto[d->nsto];
  if (kip_sto_init(s, "table1", 7, cols) || kip_sto_append_row(s, row)) {
    kip_sto_free(s);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  d->nsto++;
  report_add_input(d, NULL, in->table1,
                   " (Table 1 of the thesis: the boundary values)");
  return KIP_OK;
}

/* The largest |x(t_f) - x_f| of series s's last row against Table 1. */
static double table1_gap(const kip_sto *s, const kip_sto *t1) {
  double gap = 0;
  for (int k = 0; k < KIP_NX; k++) {
    int j = kip_sto_col(s, state_cols[k]);
    double v =
        j >= 0 && s->nrows ? kip_sto_at(s, s->nrows - 1, (size_t)j) : NAN;
    gap = fmax(gap, fabs(v - kip_sto_at(t1, 0, (size_t)k + 1)));
  }
  return gap;
}

int load_fig_body_table1(const report_inputs *in, figure_data *d) {
  int st = read_table1(in, d);
  for (int k = 0; !st && k < NTABLE1; k++) {
    const char *path = mintime_path(in, table1_methods[k]);
    st = report_load_sto(d, path, "the Table 1 page");
    if (!st)
      st = need_columns(&d->sto[d->nsto - 1], path, "the Table 1 page",
                        state_cols, KIP_NX);
    if (!st)
      report_add_input(d, &d->sto[d->nsto - 1], path, NULL);
  }
  if (st)
    return st;
  char gaps[400] = "";
  for (int k = 0; k < NTABLE1; k++) {
    size_t n = strlen(gaps);
    snprintf(gaps + n, sizeof gaps - n, "%s%s %.2g", k ? ", " : "",
             table1_methods[k], table1_gap(&d->sto[k + 1], &d->sto[0]));
  }
  snprintf(d->caption, sizeof d->caption,
           "Table 1 of the thesis, the boundary values of the minimum-time "
           "kip-up (rad, rad/s), beside the final state each method reached: "
           "the last row of its solution, at its t_f. The direct method fixes "
           "x(t_f) = x_f as a variable of its problem, so its own last row "
           "meets Table 1 exactly and its replay error (the controls "
           "integrated again, independently) is what tells how well it "
           "does; steepest descent reaches the final state only to its "
           "tolerance. Largest |x(t_f) - x_f| of the last rows: %s.",
           gaps);
  return KIP_OK;
}

/* A number to 4 significant figures, or "-" where there is none. */
static void cell_number(char *buf, size_t cap, double v) {
  if (isfinite(v))
    snprintf(buf, cap, "%.4g", v);
  else
    snprintf(buf, cap, "-");
}

static void table_cell(cairo_t *cr, double x, double y, double w, int bold,
                       const char *text) {
  kip_text_block(cr, x, y, w, 9, bold, text);
}

int draw_fig_body_table1(cairo_t *cr, const figure_data *d, double x, double y,
                         double w, double h) {
  x -= 44;
  w += 44;
  static const char *const rows[] = {"phi (rad)",
                                     "phi' (rad/s)",
                                     "theta (rad)",
                                     "theta' (rad/s)",
                                     "psi (rad)",
                                     "psi' (rad/s)",
                                     "t_f (s)",
                                     "largest |x - x_f|",
                                     "own terminal error",
                                     "replay terminal error"};
  const int nrows = sizeof rows / sizeof rows[0], ncols = 1 + NTABLE1;
  double c0 = 130, cw = (w - c0) / ncols, rh = 17;
  table_cell(cr, x, y, c0, 1, "final state");
  table_cell(cr, x + c0, y, cw, 1, "Table 1");
  for (int k = 0; k < NTABLE1; k++)
    table_cell(cr, x + c0 + (k + 1) * cw, y, cw, 1, table1_methods[k]);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.6);
  cairo_new_path(cr);
  cairo_move_to(cr, x, y + rh - 2);
  cairo_line_to(cr, x + w, y + rh - 2);
  cairo_stroke(cr);
  const kip_sto *t1 = &d->sto[0];
  for (int r = 0; r < nrows; r++) {
    double yy = y + (r + 1) * rh + 2;
    table_cell(cr, x, yy, c0, 0, rows[r]);
    for (int c = 0; c < ncols; c++) {
      const kip_sto *s = &d->sto[c];
      double v = NAN;
      if (r < KIP_NX) {
        int j = kip_sto_col(s, state_cols[r]);
        v = j >= 0 && s->nrows ? kip_sto_at(s, s->nrows - 1, (size_t)j) : NAN;
      } else if (c > 0 && r == KIP_NX) {
        v = atof(report_meta(s, "tf"));
      } else if (c > 0 && r == KIP_NX + 1) {
        v = table1_gap(s, t1);
      } else if (c > 0) {
        const char *m = kip_sto_meta(
            s, r == KIP_NX + 2 ? "terminal_error" : "replay_terminal_error");
        v = m ? atof(m) : NAN;
      }
      char buf[32];
      cell_number(buf, sizeof buf, v);
      table_cell(cr, x + c0 + c * cw, yy, cw, 0, buf);
    }
  }
  note_line(cr, x, y + rh - 2, x + w, y + rh - 2, 0.3);
  return KIP_OK;
}

/* ---- the three-link model, drawn with its angles ------------------------ */

/* The pose drawn: every angle positive, so each arc shows its positive
 * sense (rad). */
static const double model_pose[KIP_NX] = {0.5, 0, 0.9, 0, 0.7, 0};

int load_fig_body_model(const report_inputs *in, figure_data *d) {
  body_model b;
  int st = body_model_load(in, "the model diagram", &b, d);
  if (st)
    return st;
  kip_sto *s = new_series(d, "pose");
  double u[2] = {0, 0}, row[BC_NCOLS];
  body_row(&b, 0, model_pose, u, u, 0, row);
  if (!s || kip_sto_append_row(s, row))
    return kip_error(KIP_ESYSTEM, "the model diagram: out of memory");
  snprintf(d->caption, sizeof d->caption,
           "The three-link model (docs/model.md section 3), drawn by the "
           "model's own kinematics (kip_body) in a pose with every angle "
           "positive: phi = %.3g, theta = %.3g, psi = %.3g rad. Link 1, both "
           "arms, from the bar O to the shoulder A (l1 = %.4g m); link 2, "
           "head, neck and torso, from A to the hip B (l2 = %.4g m); link 3, "
           "both legs, drawn to twice the distance of their centre of mass "
           "from B (r3 = %.4g m). phi is link 1's angle from the downward "
           "vertical, theta link 2's from the line of link 1, psi link 3's "
           "from the line of link 2 (dashed), each counterclockwise positive "
           "with y up and the performer facing +x; hanging straight down is "
           "(0, 0, 0). The shoulder torque u1 and the hip torque u2 are "
           "positive where they increase theta and psi. The cross in a circle "
           "is the whole body's centre of mass.",
           model_pose[KIP_PHI], model_pose[KIP_THETA], model_pose[KIP_PSI],
           b.L.l1, b.L.l2, b.L.r3);
  return KIP_OK;
}

/* A link's direction as an angle from the downward vertical, from its two
 * points (direction (sin a, -cos a) with y up). */
static double link_angle(double x0, double y0, double x1, double y1) {
  return atan2(x1 - x0, -(y1 - y0));
}

/* An arc about the joint (jx, jy) from the absolute angle a0 by sweep,
 * radius r (m), with an arrowhead at its end: the positive sense. */
static void angle_arc(cairo_t *cr, const chrono_view *v, double jx, double jy,
                      double a0, double sweep, double r, const char *name) {
  cairo_set_source_rgb(cr, 0.75, 0.1, 0.1);
  cairo_set_line_width(cr, 1.1);
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_new_path(cr);
  for (int k = 0; k <= 40; k++) {
    double a = a0 + sweep * k / 40, px, py;
    to_page(v, jx + r * sin(a), jy - r * cos(a), &px, &py);
    note_line(cr, px, py, px, py, 6);
    if (k)
      cairo_line_to(cr, px, py);
    else
      cairo_move_to(cr, px, py);
  }
  cairo_stroke(cr);
  double a1 = a0 + sweep, ex, ey;
  to_page(v, jx + r * sin(a1), jy - r * cos(a1), &ex, &ey);
  /* the tangent of increasing a, (cos a, sin a) with y up */
  double tx = cos(a1), ty = -sin(a1), nx = -ty, ny = tx;
  cairo_new_path(cr);
  cairo_move_to(cr, ex + 6 * tx, ey + 6 * ty);
  cairo_line_to(cr, ex - 2 * tx + 3 * nx, ey - 2 * ty + 3 * ny);
  cairo_line_to(cr, ex - 2 * tx - 3 * nx, ey - 2 * ty - 3 * ny);
  cairo_close_path(cr);
  cairo_fill(cr);
  double am = a0 + 0.5 * sweep, lx, ly;
  to_page(v, jx + (r + 0.09) * sin(am), jy - (r + 0.09) * cos(am), &lx, &ly);
  kip_text_block(cr, lx - 12, ly - 6, 40, 10, 1, name);
}

/* A dashed reference line from (x, y) along absolute angle a, len m. */
static void reference_line(cairo_t *cr, const chrono_view *v, double x,
                           double y, double a, double len) {
  double p0x, p0y, p1x, p1y;
  static const double dash[2] = {3, 2};
  to_page(v, x, y, &p0x, &p0y);
  to_page(v, x + len * sin(a), y - len * cos(a), &p1x, &p1y);
  cairo_set_source_rgb(cr, 0.4, 0.4, 0.4);
  cairo_set_line_width(cr, 0.8);
  cairo_set_dash(cr, dash, 2, 0);
  cairo_new_path(cr);
  cairo_move_to(cr, p0x, p0y);
  cairo_line_to(cr, p1x, p1y);
  note_line(cr, p0x, p0y, p1x, p1y, 0.5);
  cairo_stroke(cr);
  cairo_set_dash(cr, NULL, 0, 0);
}

static void point_label(cairo_t *cr, const chrono_view *v, double x, double y,
                        double dx, double dy, const char *text) {
  double px, py;
  to_page(v, x, y, &px, &py);
  kip_text_block(cr, px + dx, py + dy, 150, 8.5, 0, text);
}

/* The axes' key: x the way the performer faces, y up. */
static void model_axes_key(cairo_t *cr, double x, double y) {
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 1);
  cairo_new_path(cr);
  cairo_move_to(cr, x, y + 40);
  cairo_line_to(cr, x + 40, y + 40);
  cairo_move_to(cr, x, y + 40);
  cairo_line_to(cr, x, y);
  note_line(cr, x, y, x + 40, y + 40, 0.5);
  cairo_stroke(cr);
  kip_text_block(cr, x + 44, y + 34, 120, 8.5, 0, "x: the performer faces");
  kip_text_block(cr, x + 4, y - 4, 60, 8.5, 0, "y up");
}

int draw_fig_body_model(cairo_t *cr, const figure_data *d, double x, double y,
                        double w, double h) {
  const kip_sto *s = &d->sto[0];
  double P[4][2] = {
      {0, 0},
      {kip_sto_at(s, 0, BC_SHOULDER_X), kip_sto_at(s, 0, BC_SHOULDER_Y)},
      {kip_sto_at(s, 0, BC_HIP_X), kip_sto_at(s, 0, BC_HIP_Y)},
      {kip_sto_at(s, 0, BC_FEET_X), kip_sto_at(s, 0, BC_FEET_Y)}};
  double ang[3] = {kip_sto_at(s, 0, BC_PHI), kip_sto_at(s, 0, BC_THETA),
                   kip_sto_at(s, 0, BC_PSI)};
  /* Each arc starts on its reference line and sweeps the model's angle;
   * it must end on the link kip_body placed, or the diagram would show a
   * convention the model does not use. */
  double ref[3] = {0, link_angle(P[0][0], P[0][1], P[1][0], P[1][1]),
                   link_angle(P[1][0], P[1][1], P[2][0], P[2][1])};
  for (int k = 0; k < 3; k++) {
    double to = link_angle(P[k][0], P[k][1], P[k + 1][0], P[k + 1][1]);
    double miss = remainder(ref[k] + ang[k] - to, 2 * M_PI);
    if (fabs(miss) > 1e-9)
      return kip_error(KIP_EINPUT,
                       "the model diagram: the arc of angle %d ends %g rad "
                       "off its link",
                       k + 1, miss);
  }
  kip_range xr, yr;
  kip_range_init(&xr);
  kip_range_init(&yr);
  for (int k = 0; k < 4; k++)
    kip_range_add_value(&xr, P[k][0]), kip_range_add_value(&yr, P[k][1]);
  xr.lo -= 0.5, xr.hi += 0.6, yr.lo -= 0.7, yr.hi += 0.4;
  double scale = fmin(w / (xr.hi - xr.lo), h / (yr.hi - yr.lo));
  chrono_view v = {x + w / 2 - scale * 0.5 * (xr.lo + xr.hi),
                   y + h / 2 + scale * 0.5 * (yr.lo + yr.hi), scale};
  reference_line(cr, &v, 0, 0, 0, 0.55);
  reference_line(cr, &v, P[1][0], P[1][1], ref[1], 0.4);
  reference_line(cr, &v, P[2][0], P[2][1], ref[2], 0.4);
  const double *rgb[3] = {chrono_arm, chrono_torso, chrono_legs};
  cairo_set_line_width(cr, 3);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  for (int k = 0; k < 3; k++)
    segment(cr, &v, P[k][0], P[k][1], P[k + 1][0], P[k + 1][1], rgb[k], 1);
  double r[3] = {0.3, 0.25, 0.25};
  const char *names[3] = {"phi", "theta", "psi"};
  for (int k = 0; k < 3; k++)
    angle_arc(cr, &v, P[k][0], P[k][1], ref[k], ang[k], r[k], names[k]);
  double px, py;
  to_page(&v, 0, 0, &px, &py);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_new_path(cr);
  cairo_arc(cr, px, py, 4, 0, 2 * M_PI);
  note_line(cr, px, py, px, py, 4);
  cairo_fill(cr);
  to_page(&v, kip_sto_at(s, 0, BC_COM_X), kip_sto_at(s, 0, BC_COM_Y), &px, &py);
  cairo_set_line_width(cr, 0.9);
  cairo_new_path(cr);
  cairo_arc(cr, px, py, 4, 0, 2 * M_PI);
  cairo_move_to(cr, px - 4, py);
  cairo_line_to(cr, px + 4, py);
  cairo_move_to(cr, px, py - 4);
  cairo_line_to(cr, px, py + 4);
  note_line(cr, px, py, px, py, 4.5);
  cairo_stroke(cr);
  point_label(cr, &v, 0, 0, -40, -14, "bar O");
  point_label(cr, &v, P[1][0], P[1][1], -62, 4, "shoulder A");
  point_label(cr, &v, P[2][0], P[2][1], -4, -16, "hip B");
  point_label(cr, &v, 0.5 * P[1][0], 0.5 * P[1][1], 8, -8, "link 1: arms");
  point_label(cr, &v, 0.5 * (P[1][0] + P[2][0]), 0.5 * (P[1][1] + P[2][1]), -4,
              9, "link 2: torso and head");
  point_label(cr, &v, 0.5 * (P[2][0] + P[3][0]), 0.5 * (P[2][1] + P[3][1]), 8,
              4, "link 3: legs");
  model_axes_key(cr, x - 30, y + 10);
  return KIP_OK;
}

/* ---- one page: the thesis's numbers beside ours ------------------------ */

/* Our side of a summary row into buf; a file this reduction does not have
 * (--take-only) is said so.  KIP_OK or an error naming the file. */
typedef int (*summary_ours)(const report_inputs *in, char *buf, size_t cap);

/* Read path for the summary; *have = 0 (and buf says so) when it does not
 * exist and --take-only leaves such files out, or when it cannot be read:
 * the summary repeats numbers other pages own, and the page that owns the
 * file names it and stops the report (the table of errors, after the
 * summary, reads them all). */
static int summary_sto(const report_inputs *in, const char *path, kip_sto *s,
                       int *have, char *buf, size_t cap) {
  *have = 0;
  if (in->skip_missing && !file_exists(path)) {
    snprintf(buf, cap, "not part of this reduction (no %s)", path);
    return KIP_OK;
  }
  if (kip_sto_read(path, s)) {
    snprintf(buf, cap, "-: %s cannot be read", path);
    return KIP_OK;
  }
  *have = 1;
  return KIP_OK;
}

static int ours_frame_rate(const report_inputs *in, char *buf, size_t cap) {
  kip_sto s;
  int have, st = summary_sto(in, in->smoothed, &s, &have, buf, cap);
  if (st || !have)
    return st;
  snprintf(buf, cap, "%.4g +- %.2g frames/s, timed by the strobe (%s)",
           atof(report_meta(&s, "in.frame_rate")),
           atof(report_meta(&s, "in.frame_rate_sd")),
           in->prov.synthetic ? "the synthetic take" : "the film");
  kip_sto_free(&s);
  return KIP_OK;
}

static int ours_rods_sd(const report_inputs *in, char *buf, size_t cap) {
  if (in->skip_missing && !file_exists(in->rods_calib)) {
    snprintf(buf, cap, "no rods in this reduction (no %s)", in->rods_calib);
    return KIP_OK;
  }
  kip_ini ini;
  double sd = NAN;
  int st = kip_ini_read(in->rods_calib, &ini);
  if (!st) {
    st = kip_ini_double(&ini, "digitize.angle_sd_deg", &sd);
    kip_ini_free(&ini);
  }
  if (st) /* the table of errors names the file and stops the report */
    snprintf(buf, cap, "-: %s cannot be read", in->rods_calib);
  else
    snprintf(buf, cap, "%.3g deg RMS (kip-digitize calibrate on rendered rods)",
             sd);
  return KIP_OK;
}

/* RMS of digitized - true angle (deg) over the frames both have. */
static double truth_rms(const kip_sto *a, const kip_sto *t, const char *col) {
  int ja = kip_sto_col(a, col), jt = kip_sto_col(t, col);
  int jf = kip_sto_col(t, "frame");
  double sum = 0;
  size_t n = 0;
  for (size_t i = 0; ja >= 0 && jt >= 0 && jf >= 0 && i < t->nrows; i++) {
    double f = kip_sto_at(t, i, (size_t)jf);
    if (!(f >= 0 && f < (double)a->nrows))
      continue;
    double e = kip_sto_at(a, (size_t)f, (size_t)ja) - kip_sto_at(t, i, jt);
    if (isfinite(e))
      sum += e * e, n++;
  }
  return n ? sqrt(sum / n) * DEG : NAN;
}

static int ours_motion_error(const report_inputs *in, char *buf, size_t cap) {
  if (!in->prov.synthetic) {
    snprintf(buf, cap, "film: no truth file to measure it against");
    return KIP_OK;
  }
  kip_sto a, t;
  int have, st = summary_sto(in, in->angles, &a, &have, buf, cap);
  if (st || !have)
    return st;
  if ((st = summary_sto(in, in->truth, &t, &have, buf, cap)) || !have) {
    kip_sto_free(&a);
    return st;
  }
  snprintf(buf, cap,
           "phi %.2g, theta %.2g, psi %.2g deg RMS, digitized against the "
           "synthetic take's truth",
           truth_rms(&a, &t, "phi"), truth_rms(&a, &t, "theta"),
           truth_rms(&a, &t, "psi"));
  kip_sto_free(&a);
  kip_sto_free(&t);
  return KIP_OK;
}

/* The median of column sd over the RMS of column v, in percent. */
static double sd_share(const kip_sto *s, const char *v, const char *sd) {
  double med = NAN, sum = 0;
  size_t n = 0;
  int jv = kip_sto_col(s, v);
  if (report_median_col(s, kip_sto_col(s, sd), &med))
    return NAN;
  for (size_t i = 0; jv >= 0 && i < s->nrows; i++) {
    double x = kip_sto_at(s, i, (size_t)jv);
    if (isfinite(x))
      sum += x * x, n++;
  }
  return n && sum > 0 ? 100 * med / sqrt(sum / n) : NAN;
}

static int ours_rate_error(const report_inputs *in, char *buf, size_t cap) {
  kip_sto s;
  int have, st = summary_sto(in, in->smoothed, &s, &have, buf, cap);
  if (st || !have)
    return st;
  snprintf(buf, cap,
           "the smoothed rates' sd (median) is %.2g %% (theta') and %.2g %% "
           "(psi') of their RMS, the accelerations' %.2g %% and %.2g %%",
           sd_share(&s, "theta_dot", "theta_dot_sd"),
           sd_share(&s, "psi_dot", "psi_dot_sd"),
           sd_share(&s, "theta_ddot", "theta_ddot_sd"),
           sd_share(&s, "psi_ddot", "psi_ddot_sd"));
  kip_sto_free(&s);
  return KIP_OK;
}

static int ours_validation(const report_inputs *in, char *buf, size_t cap) {
  kip_sto s;
  int have, st = summary_sto(in, in->film_validate, &s, &have, buf, cap);
  if (st || !have)
    return st;
  char verdict[200];
  snprintf(verdict, sizeof verdict, "%s", report_meta(&s, "verdict"));
  verdict[strcspn(verdict, ":")] = '\0';
  snprintf(buf, cap, "phi's RMS %.3g deg with restarts; %s",
           atof(report_meta(&s, "rms_all")) * DEG, verdict);
  kip_sto_free(&s);
  return KIP_OK;
}

static int ours_kipup_time(const report_inputs *in, char *buf, size_t cap) {
  kip_sto s;
  int have, st = summary_sto(in, in->kipup_motion, &s, &have, buf, cap);
  if (st || !have)
    return st;
  char what[200];
  report_series_words(in, in->kipup_motion, "kip-up", what, sizeof what);
  snprintf(buf, cap, "%.4g s, the %s", series_end(&s), what);
  kip_sto_free(&s);
  return KIP_OK;
}

static int ours_quasi_example(const report_inputs *in, char *buf, size_t cap) {
  size_t n = 0;
  buf[0] = '\0';
  for (int k = 0; k < 3 && n < cap; k++) {
    kip_sto s;
    int have,
        st = summary_sto(in, in->quasi_example[k], &s, &have, buf + n, cap - n);
    if (st || !have)
      return st;
    n +=
        snprintf(buf + n, cap - n, "%st_f = %s s: %s iterations", k ? "; " : "",
                 report_meta(&s, "tf"), report_meta(&s, "iterations"));
    kip_sto_free(&s);
  }
  return KIP_OK;
}

static int ours_tf_of(const report_inputs *in, const char *method, char *buf,
                      size_t cap) {
  kip_sto s;
  int have, st = summary_sto(in, mintime_path(in, method), &s, &have, buf, cap);
  if (st || !have)
    return st;
  const char *sd = kip_sto_meta(&s, "tf_sd");
  snprintf(buf, cap, "%.4g s%s%.*s (%s)", atof(report_meta(&s, "tf")),
           sd ? " +- " : "", sd ? (int)strcspn(sd, " ") : 0, sd ? sd : "",
           method);
  kip_sto_free(&s);
  return KIP_OK;
}

static int ours_tf2(const report_inputs *in, char *buf, size_t cap) {
  return ours_tf_of(in, "sd2", buf, cap);
}

static int ours_tf3(const report_inputs *in, char *buf, size_t cap) {
  return ours_tf_of(in, "sd3", buf, cap);
}

static int ours_tf_certified(const report_inputs *in, char *buf, size_t cap) {
  char a[300], b[300];
  int st = ours_tf_of(in, "direct", a, sizeof a);
  if (!st)
    st = ours_tf_of(in, "stops200", b, sizeof b);
  if (!st)
    snprintf(buf, cap, "%s; with every stop spring within 200 ft-lb %s", a, b);
  return st;
}

static const struct {
  const char *key, *quantity;
  summary_ours ours;
} summary_rows[] = {
    {"frame_rate", "frame rate", ours_frame_rate},
    {"rods_sd", "digitizing: static rods", ours_rods_sd},
    {"motion_error", "digitizing: the motion", ours_motion_error},
    {"rate_error", "rates and accelerations", ours_rate_error},
    {"validation", "validation of the model (phi)", ours_validation},
    {"kipup_time", "duration of the kip-up", ours_kipup_time},
    {"quasi_example", "quasilinearization, example", ours_quasi_example},
    {"tf_formulation2", "minimum time, Formulation 2", ours_tf2},
    {"tf_formulation3", "minimum time, Formulation 3", ours_tf3},
    {"tf_certified", "minimum time, certified", ours_tf_certified},
};
enum { NSUMMARY = sizeof summary_rows / sizeof summary_rows[0] };

/* The thesis's side of row k from the numbers file. */
static int summary_thesis(kip_ini *ini, const char *path, int k,
                          report_table *t) {
  const char *parts[2] = {"thesis", "where"};
  for (int p = 0; p < 2; p++) {
    char key[96];
    snprintf(key, sizeof key, "%s.%s", summary_rows[k].key, parts[p]);
    const kip_ini_entry *e = kip_ini_find(ini, key);
    if (!e)
      return kip_error(KIP_EINPUT, "%s: missing key '%s'", path, key);
    snprintf(t->cell[k][1 + p], sizeof t->cell[k][1 + p], "%s", e->value);
  }
  return KIP_OK;
}

int load_fig_body_summary(const report_inputs *in, figure_data *d) {
  report_table *t = calloc(1, sizeof *t);
  if (!t)
    return kip_error(KIP_ESYSTEM, "out of memory");
  d->table = t;
  kip_ini ini;
  int st = kip_ini_read(in->thesis_ini, &ini);
  if (st)
    return kip_error(st, "the summary page needs %s: %s", in->thesis_ini,
                     kip_error_message());
  for (int k = 0; !st && k < NSUMMARY; k++)
    st = summary_thesis(&ini, in->thesis_ini, k, t);
  if (!st)
    st = kip_ini_check_unused(&ini);
  kip_ini_free(&ini);
  if (st)
    return kip_error(st, "the summary page: %s", kip_error_message());
  for (int k = 0; !st && k < NSUMMARY; k++) {
    snprintf(t->cell[k][0], sizeof t->cell[k][0], "%s",
             summary_rows[k].quantity);
    st = summary_rows[k].ours(in, t->cell[k][3], sizeof t->cell[k][3]);
  }
  if (st)
    return st;
  t->nrows = NSUMMARY;
  report_add_input(d, NULL, in->thesis_ini,
                   " (the thesis's numbers, with their pages)");
  snprintf(d->caption, sizeof d->caption,
           "The thesis's numbers (%s, each with the page that states it) "
           "beside this reduction's, taken from the pipeline's files. The "
           "take is %s, so its digitizing can be scored against the truth; "
           "the thesis's film could not. Where the surviving text of the "
           "thesis gives no number, the row says so.",
           in->thesis_ini,
           in->prov.synthetic ? "synthetic (rendered from a simulated "
                                "kip-up, with its truth file)"
                              : "film (no truth file)");
  return KIP_OK;
}

int draw_fig_body_summary(cairo_t *cr, const figure_data *d, double x, double y,
                          double w, double h) {
  x -= 44;
  w += 44;
  const report_table *t = d->table;
  /* Unhinted metrics: the lines then wrap alike on the PDF, the PNG and the
   * recording surface the PNG's crop is measured on. */
  cairo_font_options_t *fo = cairo_font_options_create();
  cairo_font_options_set_hint_metrics(fo, CAIRO_HINT_METRICS_OFF);
  cairo_save(cr);
  cairo_set_font_options(cr, fo);
  const double cx[4] = {0, 0.20, 0.47, 0.60}, cwf[4] = {0.19, 0.26, 0.12, 0.40};
  const char *head[4] = {"", "the thesis", "where", "this reduction"};
  double yy = y;
  for (int c = 0; c < 4; c++)
    kip_text_block(cr, x + cx[c] * w, yy, cwf[c] * w, 8.5, 1, head[c]);
  yy += 14;
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.6);
  cairo_new_path(cr);
  cairo_move_to(cr, x, yy);
  cairo_line_to(cr, x + w, yy);
  note_line(cr, x, yy, x + w, yy, 0.3);
  cairo_stroke(cr);
  yy += 4;
  for (int r = 0; r < t->nrows && yy < y + h + 40; r++) {
    double rh = 0;
    for (int c = 0; c < 4; c++)
      rh = fmax(rh, kip_text_block(cr, x + cx[c] * w, yy, cwf[c] * w, 8, c == 0,
                                   t->cell[r][c]));
    yy += rh + 5;
  }
  cairo_restore(cr);
  cairo_font_options_destroy(fo);
  return KIP_OK;
}

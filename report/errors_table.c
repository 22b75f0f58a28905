/* The table of errors per stage: for every stage of the reduction the
 * measure of its error and the value, read from the stage's own output
 * (header keys, the take manifest, the calibration file).  Two measures
 * are computed here, and the table says so: the digitized and the smoothed
 * angles against the synthetic take's truth file, frame by frame. */
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_take.h"
#include "report.h"

#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>

#define DEG (180.0 / M_PI)
#define FIG "the table of errors"

static const char *const angle_names[3] = {"phi", "theta", "psi"};

static void row(report_table *t, const char *stage, const char *measure,
                const char *source, const char *fmt, ...)
    __attribute__((format(printf, 5, 6)));
static void row(report_table *t, const char *stage, const char *measure,
                const char *source, const char *fmt, ...) {
  if (t->nrows == REPORT_TABLE_ROWS)
    return;
  char(*c)[160] = t->cell[t->nrows++];
  snprintf(c[0], sizeof c[0], "%s", stage);
  snprintf(c[1], sizeof c[1], "%s", measure);
  snprintf(c[3], sizeof c[3], "%s", source);
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(c[2], sizeof c[2], fmt, ap);
  va_end(ap);
}

/* The file's name without its folder, for the table's narrow column. */
static const char *base(const char *path) {
  const char *s = strrchr(path, '/');
  return s ? s + 1 : path;
}

/* A header value in degrees (the files hold radians). */
static double meta_deg(const kip_sto *s, const char *key) {
  const char *v = kip_sto_meta(s, key);
  return v ? atof(v) * DEG : NAN;
}

/* kip-smooth writes a key common to all columns once (key=), otherwise per
 * column (X.key=). */
static const char *smooth_meta(const kip_sto *s, const char *col,
                               const char *key) {
  char k[96];
  snprintf(k, sizeof k, "%s.%s", col, key);
  const char *v = kip_sto_meta(s, k);
  return v ? v : kip_sto_meta(s, key);
}

/* "%.1f" of x, or "-" for an angle with no frames to compare. */
static const char *num(char buf[32], double x) {
  if (isnan(x))
    snprintf(buf, 32, "-");
  else
    snprintf(buf, 32, "%.1f", x);
  return buf;
}

/* The kind of sd kip-smooth reports: the first word of its sd= note. */
static const char *sd_kind(const kip_sto *s) {
  static char buf[32];
  snprintf(buf, sizeof buf, "%s", report_meta(s, "sd"));
  buf[strcspn(buf, " (:")] = '\0';
  return buf;
}

/* ---- loading ------------------------------------------------------------ */

/* --take-only: an input of the table that does not exist (the rods'
 * calibration, the sample motions' validations, the optimizer's runs of a
 * take reduced alone) leaves a row saying so instead of stopping the
 * table; st is the load's status. */
static int tolerate(const report_inputs *in, int st, report_table *t,
                    const char *stage, const char *path) {
  if (!st || !in->skip_missing || !report_missing_file(kip_error_message()))
    return st;
  row(t, stage, "not in this reduction", base(path), "no such file");
  return KIP_OK;
}

static int load_take(const report_inputs *in, report_table *t, char *video,
                     size_t cap) {
  kip_take take;
  kip_take_init(&take);
  int st = kip_take_read(in->take, &take);
  if (st) {
    char why[1024];
    snprintf(why, sizeof why, "%s", kip_error_message());
    kip_take_free(&take);
    return kip_error(st, FIG " needs %s: %s", in->take, why);
  }
  report_headline *h = &t->head;
  h->fps = take.frame_rate;
  h->fps_sd = take.frame_rate_sd;
  h->frames = take.frames;
  snprintf(h->video, sizeof h->video, "%s", take.video);
  snprintf(h->timing_video, sizeof h->timing_video, "%s",
           take.timing_video ? take.timing_video : take.video);
  char *path = kip_take_video_path(in->take, take.video);
  snprintf(video, cap, "%s", path ? path : take.video);
  free(path);
  row(t, "ingest", "frame rate +- sd, from the strobe flashes", base(in->take),
      "%.4f +- %.4f frames/s", take.frame_rate, take.frame_rate_sd);
  row(t, "ingest", "flashes seen in the timing clip", base(in->take),
      "%d of %d predicted (%s)", take.n_strobe, take.flashes_expected,
      base(h->timing_video));
  kip_take_free(&take);
  return KIP_OK;
}

static int load_rods(const report_inputs *in, report_table *t) {
  kip_ini ini;
  int st = kip_ini_read(in->rods_calib, &ini);
  double sd = NAN, sd_deg = NAN, repeat = NAN, bias = NAN;
  if (!st)
    st = kip_ini_double(&ini, "digitize.angle_sd", &sd);
  if (!st)
    st = kip_ini_double(&ini, "digitize.angle_sd_deg", &sd_deg);
  if (!st)
    st = kip_ini_double(&ini, "digitize.repeat_sd_deg", &repeat);
  if (!st)
    st = kip_ini_double(&ini, "digitize.bias_deg", &bias);
  if (!st)
    st = kip_ini_check_unused(&ini);
  if (st) {
    char why[1024];
    snprintf(why, sizeof why, "%s", kip_error_message());
    if (ini.path)
      kip_ini_free(&ini);
    return kip_error(st, FIG " needs %s: %s", in->rods_calib, why);
  }
  kip_ini_free(&ini);
  t->head.rods_sd_deg = sd_deg;
  row(t, "calibrate", "static rods: rms of digitized - known angle",
      base(in->rods_calib), "%.4f deg (bias %.4f, repeat sd %.4f deg)", sd_deg,
      bias, repeat);
  return KIP_OK;
}

/* The truth row for frame i: by the truth's frame column when it has one. */
static long truth_row(const kip_sto *truth, int jframe, size_t i) {
  if (jframe < 0)
    return i < truth->nrows ? (long)i : -1;
  for (size_t r = 0; r < truth->nrows; r++)
    if (kip_sto_at(truth, r, jframe) == (double)i)
      return (long)r;
  return -1;
}

/* Which frames to compare: all where s has a value, or only those where
 * the digitized angle was measured, or only those where it was not (the
 * smoothed value there is the spline across a gap). */
enum { ALL_FRAMES, MEASURED, GAPS };

/* RMS and largest |s - truth| of the three angles, row i of s being frame
 * i; the angles compared modulo a turn. */
static void vs_truth(const kip_sto *s, const kip_sto *truth,
                     const kip_sto *digitized, int which, double rms[3],
                     double max[3], int n[3]) {
  int jframe = kip_sto_col(truth, "frame");
  for (int k = 0; k < 3; k++) {
    int js = kip_sto_col(s, angle_names[k]);
    int jt = kip_sto_col(truth, angle_names[k]);
    int jd = kip_sto_col(digitized, angle_names[k]);
    double ss = 0, mx = 0;
    n[k] = 0;
    for (size_t i = 0; js >= 0 && jt >= 0 && i < s->nrows; i++) {
      long r = truth_row(truth, jframe, i);
      double v = kip_sto_at(s, i, (size_t)js);
      int seen = i < digitized->nrows && jd >= 0 &&
                 !isnan(kip_sto_at(digitized, i, (size_t)jd));
      if (r < 0 || isnan(v) || (which == MEASURED && !seen) ||
          (which == GAPS && seen))
        continue;
      double e =
          remainder(v - kip_sto_at(truth, (size_t)r, (size_t)jt), 2 * M_PI);
      ss += e * e;
      mx = fmax(mx, fabs(e));
      n[k]++;
    }
    rms[k] = n[k] ? sqrt(ss / n[k]) * DEG : NAN;
    max[k] = n[k] ? mx * DEG : NAN;
  }
}

static int load_film(const report_inputs *in, figure_data *d, const char *video,
                     char *truth_used, size_t cap) {
  report_table *t = d->table;
  int st = report_load_sto(d, in->angles, FIG);
  if (!st)
    st = report_load_sto(d, in->smoothed, FIG);
  if (st)
    return st;
  const kip_sto *ang = &d->sto[d->nsto - 2], *sm = &d->sto[d->nsto - 1];
  int j[3], valid = 0;
  for (int k = 0; k < 3; k++)
    if ((j[k] = kip_sto_col(ang, angle_names[k])) < 0)
      return kip_error(KIP_EINPUT, "%s: " FIG " needs a column %s", in->angles,
                       angle_names[k]);
  for (size_t i = 0; i < ang->nrows; i++)
    valid += !isnan(kip_sto_at(ang, i, j[0])) &&
             !isnan(kip_sto_at(ang, i, j[1])) &&
             !isnan(kip_sto_at(ang, i, j[2]));
  t->head.valid = valid;
  row(t, "digitize", "frames with all three angles digitized", base(in->angles),
      "%d of %zu (%.1f %%)", valid, ang->nrows,
      ang->nrows ? 100.0 * valid / ang->nrows : 0.0);

  /* The truth: given, or beside the take's video when it is there
   * (report_find_provenance looked). */
  const char *truth = *in->truth ? in->truth : NULL;
  for (int k = 0; k < 3; k++)
    t->head.truth_rms_deg[k] = NAN;
  snprintf(truth_used, cap, "%s", truth ? truth : "");
  const kip_sto *tr = NULL;
  if (truth) {
    if ((st = report_load_sto(d, truth, FIG)))
      return st;
    tr = &d->sto[d->nsto - 1];
    for (int k = 0; k < 3; k++)
      if (kip_sto_col(tr, angle_names[k]) < 0)
        return kip_error(KIP_EINPUT, "%s: " FIG " needs a column %s", truth,
                         angle_names[k]);
    double rms[3], mx[3];
    int n[3];
    vs_truth(ang, tr, ang, ALL_FRAMES, rms, mx, n);
    memcpy(t->head.truth_rms_deg, rms, sizeof rms);
    row(t, "digitize",
        "RMS of digitized - truth: phi, theta, psi (computed here)",
        base(truth), "%.3f, %.3f, %.3f deg (%d, %d, %d frames)", rms[0], rms[1],
        rms[2], n[0], n[1], n[2]);
    row(t, "digitize", "largest |digitized - truth|: phi, theta, psi",
        base(truth), "%.3f, %.3f, %.3f deg", mx[0], mx[1], mx[2]);
  } else {
    row(t, "digitize", "digitized - truth", "-",
        "no truth file beside %s (a real film)", base(video));
  }

  const char *p = smooth_meta(sm, "theta", "p");
  const char *edf[3];
  for (int k = 0; k < 3; k++)
    edf[k] = smooth_meta(sm, angle_names[k], "edf");
  row(t, "smooth", "method; smoothing parameter chosen by", base(in->smoothed),
      "%s %s, %s (theta p = %.3g)", report_meta(sm, "method"),
      kip_sto_meta(sm, "order") ? kip_sto_meta(sm, "order") : "",
      report_meta(sm, "chosen_by"), p ? atof(p) : NAN);
  row(t, "smooth", "effective parameters tr(S): phi, theta, psi",
      base(in->smoothed), "%.1f, %.1f, %.1f", edf[0] ? atof(edf[0]) : NAN,
      edf[1] ? atof(edf[1]) : NAN, edf[2] ? atof(edf[2]) : NAN);
  const char *sig = smooth_meta(sm, "theta", "sigma");
  /* With a calibration file, where the value came from is that file. */
  const char *calib = kip_sto_meta(sm, "calibration");
  row(t, "smooth", "measurement sigma (where from)", base(in->smoothed),
      "%.4f deg (%s)", sig ? atof(sig) * DEG : NAN,
      calib ? base(calib) : report_meta(sm, "sigma_from"));
  double med_sd[3];
  for (int k = 0; k < 3; k++) {
    char col[32];
    snprintf(col, sizeof col, "%s_sd", angle_names[k]);
    if ((st = report_median_col(sm, kip_sto_col(sm, col), &med_sd[k])))
      return st;
    med_sd[k] *= DEG;
  }
  row(t, "smooth", "median reported sd of phi, theta, psi", base(in->smoothed),
      "%.4f, %.4f, %.4f deg (%s)", med_sd[0], med_sd[1], med_sd[2],
      sd_kind(sm));
  if (tr) {
    double rms[3], mx[3];
    int n[3];
    vs_truth(sm, tr, ang, MEASURED, rms, mx, n);
    row(t, "smooth",
        "RMS of smoothed - truth where digitized: phi, theta, psi (computed "
        "here)",
        base(truth), "%.3f, %.3f, %.3f deg", rms[0], rms[1], rms[2]);
    vs_truth(sm, tr, ang, GAPS, rms, mx, n);
    char v[3][32];
    if (n[0] + n[1] + n[2])
      row(t, "smooth",
          "RMS of smoothed - truth across the gaps (computed here)",
          base(truth), "%s, %s, %s deg (%d, %d, %d frames)", num(v[0], rms[0]),
          num(v[1], rms[1]), num(v[2], rms[2]), n[0], n[1], n[2]);
  }
  return KIP_OK;
}

static int load_validations(const report_inputs *in, figure_data *d) {
  const struct {
    const char *path, *what, *how;
  } v[] = {
      {in->swing_validate, "swing", "one integration"},
      {in->kipup_validate, "kip-up", "one integration"},
      {in->kipup_restarts, "kip-up", "restarted"},
      {in->film_validate, "kip-up", "smoothed, restarted"},
  };
  for (size_t k = 0; k < sizeof v / sizeof v[0]; k++) {
    int n0 = d->nsto;
    int st = tolerate(in, report_load_sto(d, v[k].path, FIG), d->table,
                      "validate", v[k].path);
    if (st)
      return st;
    if (d->nsto == n0)
      continue; /* not in this reduction */
    const kip_sto *s = &d->sto[d->nsto - 1];
    /* What was validated, from the series' own header: a simulation or
     * the take's smoothed angles (synthetic or film). */
    char what[200], measure[400];
    report_validated_words(in, s, v[k].what, what, sizeof what);
    snprintf(measure, sizeof measure, "phi computed - given, RMS / max: %s, %s",
             what, v[k].how);
    row(d->table, "validate", measure, base(v[k].path), "%.2f / %.2f deg",
        meta_deg(s, "rms_all"), meta_deg(s, "max_all"));
    if (v[k].path == in->film_validate) {
      d->table->head.film_rms_deg = meta_deg(s, "rms_all");
      int nseg = 0;
      for (int g = 1; g <= 8; g++) {
        char key[16];
        snprintf(key, sizeof key, "seg%d", g);
        const char *sg = kip_sto_meta(s, key), *r = sg ? strstr(sg, "rms=") : 0;
        if (!r)
          break;
        d->table->head.film_seg_rms_deg[nseg++] = atof(r + 4) * DEG;
      }
      d->table->head.film_nseg = nseg;
    }
  }
  return KIP_OK;
}

static int load_optimizers(const report_inputs *in, figure_data *d) {
  report_table *t = d->table;
  int n0 = d->nsto;
  int st = tolerate(in, report_load_sto(d, in->sd_example, FIG), t, "optimize",
                    in->sd_example);
  if (st)
    return st;
  const kip_sto *s = &d->sto[d->nsto - 1];
  if (d->nsto > n0)
    row(t, "optimize", "example, sd2: t_f (exact 2 s); terminal error",
        base(in->sd_example), "%#.4g s (%+.2g s from the exact); %.2g",
        atof(report_meta(s, "tf")), atof(report_meta(s, "tf")) - 2.0,
        atof(report_meta(s, "terminal_error")));
  for (int k = 0; k < report_nmintime; k++) {
    n0 = d->nsto;
    if ((st = tolerate(in, report_load_sto(d, in->mintime[k], FIG), t,
                       "optimize", in->mintime[k])))
      return st;
    if (d->nsto == n0)
      continue;
    s = &d->sto[d->nsto - 1];
    char measure[160];
    snprintf(measure, sizeof measure,
             "kip-up, %s: t_f; terminal error; replayed",
             report_mintime_methods[k]);
    row(t, "optimize", measure, base(in->mintime[k]), "%#.4g s; %.2g; %.2g",
        atof(report_meta(s, "tf")), atof(report_meta(s, "terminal_error")),
        atof(report_meta(s, "replay_terminal_error")));
    /* several starts: how far apart their local minima were */
    if (kip_sto_meta(s, "starts_spread")) {
      snprintf(measure, sizeof measure, "kip-up, %s: t_f by start",
               report_mintime_methods[k]);
      char sig[1200];
      report_sig4_text(sig, sizeof sig, report_meta(s, "starts"));
      row(t, "optimize", measure, base(in->mintime[k]), "%s", sig);
      snprintf(measure, sizeof measure, "kip-up, %s: spread of the starts",
               report_mintime_methods[k]);
      report_sig4_text(sig, sizeof sig, report_meta(s, "starts_spread"));
      row(t, "optimize", measure, base(in->mintime[k]), "%s", sig);
    }
  }
  return KIP_OK;
}

int load_errors_table(const report_inputs *in, figure_data *d) {
  d->table = calloc(1, sizeof *d->table);
  if (!d->table)
    return kip_error(KIP_ESYSTEM, "out of memory");
  char video[600], truth[600];
  /* Not known until read (--take-only may leave them out). */
  d->table->head.rods_sd_deg = NAN;
  d->table->head.film_rms_deg = NAN;
  int st = load_take(in, d->table, video, sizeof video);
  if (!st)
    st = tolerate(in, load_rods(in, d->table), d->table, "calibrate",
                  in->rods_calib);
  if (!st)
    st = load_film(in, d, video, truth, sizeof truth);
  if (!st)
    st = load_validations(in, d);
  if (!st)
    st = load_optimizers(in, d);
  if (st)
    return st;
  /* The caption says what the table is; every input goes to the
   * appendix. */
  snprintf(d->caption, sizeof d->caption,
           "Table of errors per stage: the measure of each stage's error and "
           "its value, read from the stage's output (header keys, the take "
           "manifest, the calibration file); the rows marked 'computed here' "
           "compare the digitized and the smoothed angles frame by frame with "
           "the synthetic take's truth%s. The appendix lists each file and "
           "the command that made it.",
           *truth ? "" : " (there is none for this take)");
  const char *files[16] = {in->take,
                           in->rods_calib,
                           in->angles,
                           in->smoothed,
                           truth,
                           in->swing_validate,
                           in->kipup_validate,
                           in->kipup_restarts,
                           in->film_validate,
                           in->sd_example};
  int nfiles = 10;
  for (int k = 0; k < report_nmintime; k++)
    files[nfiles++] = in->mintime[k];
  for (int k = 0; k < nfiles; k++)
    if (*files[k])
      report_add_input(d, NULL, files[k], NULL);
  return KIP_OK;
}

/* ---- drawing --------------------------------------------------------------
 */

static const double table_colw[4] = {0.10, 0.37, 0.30, 0.23};
static const char *const table_head[4] = {"stage", "error measure", "value",
                                          "from"};

static void row_cells(const report_table *t, int r, const char *cells[4]) {
  for (int c = 0; c < 4; c++)
    cells[c] = r < 0 ? table_head[c] : t->cell[r][c];
}

/* A row is as tall as its tallest wrapped cell, measured on a scratch
 * surface before anything is drawn, with the target's font options (a
 * recording surface hints metrics, a PDF does not, and at some sizes the
 * two wrap a cell differently).  kip_text_block's height counts the first
 * line's ascent (size) on top of the line pitch of every line; a row needs
 * the lines only. */
static double row_height(cairo_t *cr, const char *const cells[4], int bold,
                         double w, double size, double pad) {
  cairo_surface_t *probe =
      cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, NULL);
  cairo_t *pc = cairo_create(probe);
  cairo_font_options_t *fo = cairo_font_options_create();
  cairo_surface_get_font_options(cairo_get_target(cr), fo);
  cairo_set_font_options(pc, fo);
  cairo_font_options_destroy(fo);
  double hmax = 0;
  for (int c = 0; c < 4; c++)
    hmax = fmax(hmax, kip_text_block(pc, 0, 0, table_colw[c] * w - 2 * pad,
                                     size, bold, cells[c]));
  cairo_destroy(pc);
  cairo_surface_destroy(probe);
  return hmax - size + 3;
}

static double table_height(cairo_t *cr, const report_table *t, double w,
                           double size, double pad) {
  double sum = 0;
  for (int r = -1; r < t->nrows; r++) {
    const char *cells[4];
    row_cells(t, r, cells);
    sum += row_height(cr, cells, r < 0, w, size, pad);
  }
  return sum;
}

int draw_errors_table(cairo_t *cr, const figure_data *d, double x, double y,
                      double w, double h) {
  const report_table *t = d->table;
  /* The table uses the page's full text width (the plot area leaves room
   * for a y label on its left). */
  x -= 44;
  w += 44;
  const double pad = 3;
  /* 7.6 pt, smaller when the rows would run into the caption below */
  double size = 7.6;
  while (size > 5.5 && table_height(cr, t, w, size, pad) > h)
    size -= 0.3;
  double yy = y;
  for (int r = -1; r < t->nrows; r++) {
    const char *cells[4];
    row_cells(t, r, cells);
    double cx = x, rh = row_height(cr, cells, r < 0, w, size, pad);
    /* Shade every other row: the eye follows a row across without rules. */
    if (r >= 0 && r % 2 == 0) {
      cairo_set_source_rgb(cr, 0.92, 0.92, 0.92);
      cairo_rectangle(cr, x, yy, w, rh);
      cairo_fill(cr);
    }
    for (int c = 0; c < 4; c++) {
      kip_text_block(cr, cx + pad, yy + 1, table_colw[c] * w - 2 * pad, size,
                     r < 0, cells[c]);
      cx += table_colw[c] * w;
    }
    /* The row's shading and rules span the table's width: the figure's
     * PNG is cropped to them. */
    kip_plot_note_box(cr, x, yy, w, rh);
    yy += rh;
    if (r < 0 || r == t->nrows - 1) {
      cairo_set_source_rgb(cr, 0, 0, 0);
      cairo_set_line_width(cr, 0.8);
      cairo_move_to(cr, x, yy);
      cairo_line_to(cr, x + w, yy);
      cairo_stroke(cr);
    }
  }
  return KIP_OK;
}

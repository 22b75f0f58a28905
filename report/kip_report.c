/* kip-report: the PDF report of the reduction and one PNG per figure.
 *
 * Every figure loads its inputs first; if any input is missing or
 * malformed the report names the file and the figure that needed it and
 * writes nothing.  With --take-only (a take reduced without the
 * optimizer's runs) a figure whose input file does not exist is left out
 * instead, and a notes page names it and why; a malformed input still
 * stops the report. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_links_io.h"
#include "kip_outfile.h"
#include "report.h"

#include <cairo-pdf.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

static const char *prog = "kip-report";

#define MARGIN 54.0

int report_load_sto(figure_data *d, const char *path, const char *figure_id) {
  if (d->nsto == (int)(sizeof d->sto / sizeof d->sto[0]))
    return kip_error(KIP_ESYSTEM, "%s: too many inputs", figure_id);
  int st = kip_sto_read(path, &d->sto[d->nsto]);
  if (st) {
    char why[1024];
    snprintf(why, sizeof why, "%s", kip_error_message());
    /* The reader's message starts with the path already. */
    return kip_error(st, "%s needs %s: %s", figure_id, path, why);
  }
  d->nsto++;
  return KIP_OK;
}

double *report_column(const kip_sto *s, const char *name) {
  double *v = malloc(sizeof(double) * (s->nrows ? s->nrows : 1));
  int j = kip_sto_col(s, name);
  for (size_t i = 0; v && i < s->nrows; i++)
    v[i] = j >= 0 ? kip_sto_at(s, i, j) : NAN;
  return v;
}

void report_source(char *buf, size_t cap, const kip_sto *s, const char *path) {
  const char *cmd = kip_sto_meta(s, "command");
  if (cmd)
    snprintf(buf, cap, "%s (made by: %s)", path, cmd);
  else
    snprintf(buf, cap, "%s", path);
}

void report_add_input(figure_data *d, const kip_sto *s, const char *path,
                      const char *note) {
  size_t k = strlen(d->inputs);
  const char *cmd = s ? kip_sto_meta(s, "command") : NULL;
  snprintf(d->inputs + k, sizeof d->inputs - k, "%s%s%s%s%s%s", k ? "\n" : "",
           path, cmd ? " (made by: " : "", cmd ? cmd : "", cmd ? ")" : "",
           note ? note : "");
}

const figure_data *report_data_of(const figure_data *all, const char *id) {
  for (int k = 0; k < report_nfigures; k++)
    if (!strcmp(report_figures[k].id, id))
      return &all[k];
  return NULL;
}

const char *report_meta(const kip_sto *s, const char *key) {
  const char *v = kip_sto_meta(s, key);
  return v ? v : "?";
}

double report_at_time(const kip_sto *s, int j, double t) {
  if (j < 0 || s->nrows == 0 || !(t >= kip_sto_at(s, 0, 0)) ||
      t > kip_sto_at(s, s->nrows - 1, 0))
    return NAN;
  size_t lo = 0, hi = s->nrows - 1;
  while (hi - lo > 1) {
    size_t mid = (lo + hi) / 2;
    if (kip_sto_at(s, mid, 0) <= t)
      lo = mid;
    else
      hi = mid;
  }
  double t0 = kip_sto_at(s, lo, 0), t1 = kip_sto_at(s, hi, 0);
  double v0 = kip_sto_at(s, lo, (size_t)j), v1 = kip_sto_at(s, hi, (size_t)j);
  if (t1 <= t0)
    return v0;
  double a = (t - t0) / (t1 - t0);
  return a == 0 ? v0 : a == 1 ? v1 : v0 + a * (v1 - v0);
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

int report_median_col(const kip_sto *s, int j, double *median) {
  double *v = malloc(sizeof *v * (s->nrows ? s->nrows : 1));
  if (!v)
    return kip_error(KIP_ESYSTEM, "out of memory");
  size_t n = 0;
  for (size_t i = 0; j >= 0 && i < s->nrows; i++)
    if (isfinite(kip_sto_at(s, i, (size_t)j)))
      v[n++] = kip_sto_at(s, i, (size_t)j);
  *median = NAN;
  if (n) {
    qsort(v, n, sizeof *v, cmp_double);
    *median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  }
  free(v);
  return KIP_OK;
}

typedef struct options {
  const char *out, *png_dir, *labels;
  double png_scale; /* PNG pixels per pt: dpi / 72 */
  int check_layout; /* --check-layout: fail on legends over data, texts
                       over texts, data on the frame */
  report_inputs in;
  int argc;
  char **argv;
} options;

static void usage(FILE *fp) {
  fputs(
      "Usage: kip-report [-o report.pdf] [--png-dir DIR] [--dir OUT]\n"
      "\n"
      "Draw the report of the reduction: a title page with the headline\n"
      "figures, then one page per figure, each with a caption naming the\n"
      "file it was drawn from.  Inputs are the pipeline's outputs in the\n"
      "directory OUT (default out/), as `make demo` writes them:\n"
      "  the film: kipup.take.json  kipup.angles.sto  kipup.overlay.png\n"
      "    kipup.smoothed.sto  kipup.film.validate.sto  rods.calib.ini\n"
      "    kipup.film.torques.sto\n"
      "  the swing's take: swing.angles.sto  swing.film.validate.sto\n"
      "  swing.validate.sto  kipup.validate.sto  kipup.restarts.validate.sto\n"
      "  quasi.example.2.25.sto  quasi.example.2.05.sto\n"
      "  quasi.example.2.005.sto  sd2.example.sto (+ .history.sto)\n"
      "  mintime.M.sto (+ .history.sto) for M = sd2, sd3, direct, stops200\n"
      "  mintime.sd2.initial.sto  mintime.sd2.feasible.sto\n"
      "and the data files data/kipup.sto, data/limits.ini, data/subject.ini,\n"
      "data/table1.ini and data/thesis.numbers.ini (the thesis's numbers).\n"
      "A missing or malformed input is named with the figure that needed\n"
      "it, and no report is written.  The report says whether the take is\n"
      "synthetic (it came with a truth file, as kip-synth writes one) or\n"
      "film, from the files themselves.\n"
      "\n"
      "  --dir OUT        where the pipeline's outputs are (default out)\n"
      "  --take-only      leave out the figures whose input files do not\n"
      "                   exist (a take reduced without the optimizer's\n"
      "                   runs), naming each on a notes page\n"
      "  --take FILE, --angles FILE, --overlay-png FILE, --smoothed FILE,\n"
      "  --film-validate FILE, --rods-calib FILE, --torques FILE\n"
      "                   the film's files, when not OUT/kipup.take.json,\n"
      "                   OUT/kipup.angles.sto, ... (make reduce's names)\n"
      "  --truth FILE     the take's true angles (default: beside the take's\n"
      "                   video, VIDEO.truth.sto, when there is one)\n"
      "  --motion FILE    the kip-up motion (default data/kipup.sto)\n"
      "  --limits FILE    limits file (default data/limits.ini)\n"
      "  --subject FILE   subject or model file (default data/subject.ini)\n"
      "  -o, --out FILE   the PDF (default OUT/report.pdf)\n"
      "  --png-dir DIR    also write one PNG per figure into DIR, cropped\n"
      "                   to the figure (title, panels, legends; no caption)\n"
      "  --png-dpi N      their resolution (default 144)\n"
      "  --labels FILE    also write every text drawn (titles, axis labels,\n"
      "                   legends, captions), one per line: PAGE ROLE TEXT\n"
      "  --check-layout   check every page's layout: exit 1, naming the page\n"
      "                   and the two boxes, when a legend covers data or\n"
      "                   two texts overlap (the report is still written);\n"
      "                   data reaching a panel's frame are noted\n"
      "  -v, --verbose    progress on stderr\n"
      "  -h, --help       this text;  --version  the version\n",
      fp);
}

void report_set_inputs(report_inputs *in, const char *dir) {
  in->dir = dir;
  snprintf(in->swing_validate, sizeof in->swing_validate,
           "%s/swing.validate.sto", dir);
  snprintf(in->kipup_validate, sizeof in->kipup_validate,
           "%s/kipup.validate.sto", dir);
  snprintf(in->kipup_restarts, sizeof in->kipup_restarts,
           "%s/kipup.restarts.validate.sto", dir);
  for (int k = 0; k < report_nmintime; k++) {
    snprintf(in->mintime[k], sizeof in->mintime[k], "%s/mintime.%s.sto", dir,
             report_mintime_methods[k]);
    snprintf(in->history[k], sizeof in->history[k], "%s/mintime.%s.history.sto",
             dir, report_mintime_methods[k]);
  }
#define PATH(field, ...) snprintf(in->field, sizeof in->field, __VA_ARGS__)
  PATH(sd_example, "%s/sd2.example.sto", dir);
  PATH(sd_example_history, "%s/sd2.example.history.sto", dir);
  PATH(guess_solution, "%s/mintime.%s.sto", dir, report_guess_method);
  PATH(guess_initial, "%s/mintime.%s.initial.sto", dir, report_guess_method);
  PATH(guess_feasible, "%s/mintime.%s.feasible.sto", dir, report_guess_method);
  PATH(take, "%s/kipup.take.json", dir);
  PATH(angles, "%s/kipup.angles.sto", dir);
  PATH(overlay_png, "%s/kipup.overlay.png", dir);
  PATH(smoothed, "%s/kipup.smoothed.sto", dir);
  PATH(film_validate, "%s/kipup.film.validate.sto", dir);
  PATH(swing_film_validate, "%s/swing.film.validate.sto", dir);
  PATH(swing_angles, "%s/swing.angles.sto", dir);
  PATH(rods_calib, "%s/rods.calib.ini", dir);
  PATH(stop_study, "%s/stop-study.tsv", dir);
  PATH(film_torques, "%s/kipup.film.torques.sto", dir);
#undef PATH
  static const char *tf[3] = {"2.25", "2.05", "2.005"};
  for (int k = 0; k < 3; k++)
    snprintf(in->quasi_example[k], sizeof in->quasi_example[k],
             "%s/quasi.example.%s.sto", dir, tf[k]);
}

enum {
  OPT_DIR,
  OPT_MOTION,
  OPT_LIMITS,
  OPT_SUBJECT,
  OPT_TRUTH,
  OPT_OUT,
  OPT_PNG_DIR,
  OPT_PNG_DPI,
  OPT_LABELS,
  OPT_TAKE_ONLY,
  OPT_TAKE,
  OPT_ANGLES,
  OPT_OVERLAY_PNG,
  OPT_SMOOTHED,
  OPT_FILM_VALIDATE,
  OPT_RODS_CALIB,
  OPT_CHECK_LAYOUT,
  OPT_TORQUES
};
static const kip_cli_opt cli_options[] = {
    {"--dir", 0, 1, OPT_DIR},
    {"--motion", 0, 1, OPT_MOTION},
    {"--limits", 0, 1, OPT_LIMITS},
    {"--subject", 0, 1, OPT_SUBJECT},
    {"--truth", 0, 1, OPT_TRUTH},
    {"--out", 'o', 1, OPT_OUT},
    {"--png-dir", 0, 1, OPT_PNG_DIR},
    {"--png-dpi", 0, 1, OPT_PNG_DPI},
    {"--labels", 0, 1, OPT_LABELS},
    {"--take-only", 0, 0, OPT_TAKE_ONLY},
    {"--take", 0, 1, OPT_TAKE},
    {"--angles", 0, 1, OPT_ANGLES},
    {"--overlay-png", 0, 1, OPT_OVERLAY_PNG},
    {"--smoothed", 0, 1, OPT_SMOOTHED},
    {"--film-validate", 0, 1, OPT_FILM_VALIDATE},
    {"--rods-calib", 0, 1, OPT_RODS_CALIB},
    {"--check-layout", 0, 0, OPT_CHECK_LAYOUT},
    {"--torques", 0, 1, OPT_TORQUES},
    {NULL, 0, 0, 0}};

/* The film's files, given one by one (make reduce's names), else the
 * demo's names in --dir. */
enum {
  FILM_TAKE,
  FILM_ANGLES,
  FILM_OVERLAY,
  FILM_SMOOTHED,
  FILM_VALIDATE,
  FILM_RODS,
  FILM_TORQUES,
  NFILM
};

typedef struct input_paths {
  const char *dir, *motion, *limits, *subject, *truth;
  const char *film[NFILM];
} input_paths;

static int parse_dpi(const char *opt, const char *v, options *o) {
  double dpi;
  int st = kip_cli_double(opt, v, &dpi);
  if (!st && !(dpi >= 36 && dpi <= 600))
    st = kip_error(KIP_EUSAGE, "%s '%s': want 36-600", opt, v);
  if (!st)
    o->png_scale = dpi / 72;
  return st;
}

static int parse_one(const kip_cli *c, int id, options *o, input_paths *p) {
  const char *v = c->value;
  switch (id) {
  case OPT_DIR: p->dir = v; return KIP_OK;
  case OPT_MOTION: p->motion = v; return KIP_OK;
  case OPT_LIMITS: p->limits = v; return KIP_OK;
  case OPT_SUBJECT: p->subject = v; return KIP_OK;
  case OPT_TRUTH: p->truth = v; return KIP_OK;
  case OPT_OUT: o->out = v; return KIP_OK;
  case OPT_PNG_DIR: o->png_dir = v; return KIP_OK;
  case OPT_PNG_DPI: return parse_dpi(c->opt, v, o);
  case OPT_LABELS: o->labels = v; return KIP_OK;
  case OPT_TAKE_ONLY: o->in.skip_missing = 1; return KIP_OK;
  case OPT_TAKE: p->film[FILM_TAKE] = v; return KIP_OK;
  case OPT_ANGLES: p->film[FILM_ANGLES] = v; return KIP_OK;
  case OPT_OVERLAY_PNG: p->film[FILM_OVERLAY] = v; return KIP_OK;
  case OPT_SMOOTHED: p->film[FILM_SMOOTHED] = v; return KIP_OK;
  case OPT_FILM_VALIDATE: p->film[FILM_VALIDATE] = v; return KIP_OK;
  case OPT_RODS_CALIB: p->film[FILM_RODS] = v; return KIP_OK;
  case OPT_CHECK_LAYOUT: o->check_layout = 1; return KIP_OK;
  case OPT_TORQUES: p->film[FILM_TORQUES] = v; return KIP_OK;
  case KIP_CLI_OPERAND: return kip_cli_extra_operand(c, v);
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

static int parse_args(int argc, char **argv, options *o) {
  memset(o, 0, sizeof *o);
  o->png_scale = 2; /* 144 dpi */
  o->argc = argc;
  o->argv = argv;
  input_paths p = {"out",
                   kip_cli_data("kipup.sto"),
                   kip_cli_data("limits.ini"),
                   kip_cli_data("subject.ini"),
                   "",
                   {NULL}};
  kip_cli c;
  kip_cli_init(&c, "kip-report", cli_options, usage, argc, argv, 1);
  int st = KIP_OK;
  for (int id; !st && (id = kip_cli_next(&c)) != KIP_CLI_END;)
    st = parse_one(&c, id, o, &p);
  if (st)
    return st;
  const char *dir = p.dir, *motion = p.motion, *limits = p.limits,
             *subject = p.subject, *truth = p.truth;
  report_set_inputs(&o->in, dir);
  char *film[NFILM] = {
      o->in.take,          o->in.angles,     o->in.overlay_png, o->in.smoothed,
      o->in.film_validate, o->in.rods_calib, o->in.film_torques};
  for (int k = 0; k < NFILM; k++)
    if (p.film[k])
      snprintf(film[k], sizeof o->in.take, "%s", p.film[k]);
  snprintf(o->in.kipup_motion, sizeof o->in.kipup_motion, "%s", motion);
  snprintf(o->in.limits, sizeof o->in.limits, "%s", limits);
  snprintf(o->in.table1, sizeof o->in.table1, "%s", kip_cli_data("table1.ini"));
  snprintf(o->in.thesis_ini, sizeof o->in.thesis_ini, "%s",
           kip_cli_data("thesis.numbers.ini"));
  snprintf(o->in.subject, sizeof o->in.subject, "%s", subject);
  snprintf(o->in.truth, sizeof o->in.truth, "%s", truth);
  static char def_out[600];
  if (!o->out) {
    snprintf(def_out, sizeof def_out, "%s/report.pdf", dir);
    o->out = def_out;
  }
  return KIP_OK;
}

/* ---- pages ----------------------------------------------------------------
 */

/* A figure's title: its own, or the one its data chose (what they are). */
static const char *figure_title(const figure *f, const figure_data *d) {
  return *d->title ? d->title : f->title;
}

/* The labels sidecar (--labels): every text drawn on the PDF, one line
 * each, "PAGE-ID<tab>ROLE<tab>TEXT", for a reader to search and for the
 * tests to check what the labels call the data. */
typedef struct label_log {
  FILE *fp;
  const char *page;
} label_log;

static void log_label(void *ctx, const char *role, const char *text) {
  label_log *l = ctx;
  fprintf(l->fp, "%s\t%s\t", l->page, role);
  for (const char *c = text; *c; c++)
    fputc(*c == '\n' || *c == '\t' ? ' ' : *c, l->fp);
  fputc('\n', l->fp);
}

/* A figure's page; with box, the boxes its title and figure draw (not
 * the caption, which is the page's text about it, nor the footer) are
 * united in box, in the device units of cr's surface. */
static int draw_figure_page(cairo_t *cr, const figure *f, const figure_data *d,
                            int page, kip_plot_box *box) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  if (box)
    kip_plot_record_boxes(cairo_get_target(cr), box);
  kip_text_block(cr, MARGIN, MARGIN - 14, PAGE_W - 2 * MARGIN, 13, 1,
                 figure_title(f, d));
  double px = MARGIN + 44, py = MARGIN + 30, pw = PAGE_W - 2 * MARGIN - 50;
  double ph = 380;
  int st = f->draw(cr, d, px, py, pw, ph);
  if (box)
    kip_plot_record_boxes(NULL, NULL);
  if (st)
    return kip_error(st, "%s: %s", f->id, kip_error_message());
  kip_text_block(cr, MARGIN, py + ph + 62, PAGE_W - 2 * MARGIN, 9.5, 0,
                 d->caption);
  char foot[64];
  snprintf(foot, sizeof foot, "kipup report, page %d", page);
  kip_text_block(cr, MARGIN, PAGE_H - MARGIN + 10, 300, 8, 0, foot);
  return KIP_OK;
}

static double meta_deg(const kip_sto *s, const char *key) {
  const char *v = kip_sto_meta(s, key);
  return v ? atof(v) * 180 / M_PI : NAN;
}

/* "a, b, c" of n values in degrees. */
static void deg_list(char *buf, size_t cap, const double *v, int n) {
  size_t k = 0;
  buf[0] = '\0';
  for (int i = 0; i < n && k < cap; i++)
    k += snprintf(buf + k, cap - k, "%s%.2f", i ? ", " : "", v[i]);
}

/* The loaded data of figure id when it was made (not left out). */
static const figure_data *made(const figure_data *all, const char *id) {
  const figure_data *d = report_data_of(all, id);
  return d && !d->skipped ? d : NULL;
}

/* The headline items of the film (the table of errors holds them). */
static int headline_film(char it[][1200], const options *o,
                         const figure_data *all) {
  const figure_data *e = made(all, "errors");
  if (!e)
    return 0;
  const report_headline *hd = &e->table->head;
  char truth[200] = "", rods[600];
  if (!isnan(hd->truth_rms_deg[0]))
    snprintf(truth, sizeof truth,
             "; the digitized angles are %.2f°, %.2f°, %.2f° RMS from the "
             "synthetic take's truth (φ, θ, ψ)",
             hd->truth_rms_deg[0], hd->truth_rms_deg[1], hd->truth_rms_deg[2]);
  if (isnan(hd->rods_sd_deg))
    snprintf(rods, sizeof rods, "no rods calibration (%s)", o->in.rods_calib);
  else
    snprintf(rods, sizeof rods, "%.3f° (static rods at known angles, %s)",
             hd->rods_sd_deg, o->in.rods_calib);
  snprintf(it[0], 1200, "Frame rate: %.2f ± %.2g frames/s (strobe).", hd->fps,
           hd->fps_sd);
  snprintf(it[1], 1200,
           "Digitizing sigma: %s%s; %d of %d frames have all three angles.",
           rods, truth, hd->valid, hd->frames);
  return 2;
}

static int headline_validation(char *it, const options *o,
                               const figure_data *all) {
  const figure_data *e = made(all, "errors");
  const figure_data *f6 = made(all, "fig06"), *f7 = made(all, "fig07");
  size_t n = 0;
  it[0] = '\0';
  if (e && !isnan(e->table->head.film_rms_deg)) {
    const report_headline *hd = &e->table->head;
    char segs[200];
    deg_list(segs, sizeof segs, hd->film_seg_rms_deg, hd->film_nseg);
    n += snprintf(it + n, 1200 - n,
                  "Validation RMS: the take's kip-up (%s), smoothed, %.2f° "
                  "over %d restarted segments (%s° each)",
                  report_film_words(&o->in), hd->film_rms_deg, hd->film_nseg,
                  segs);
  }
  char v7[200] = "", v6[200] = "";
  if (f7)
    report_short_verdict(&f7->sto[0], v7, sizeof v7);
  if (f6)
    report_short_verdict(&f6->sto[0], v6, sizeof v6);
  if (*v7 && n < 1200)
    n += snprintf(it + n, 1200 - n, " (verdict: %s)", v7);
  if (f6 && n < 1200)
    n += snprintf(it + n, 1200 - n,
                  "%s the swing's take, smoothed, %.2f° in one integration "
                  "(verdict: %s)",
                  n ? ";" : "Validation RMS:", meta_deg(&f6->sto[0], "rms_all"),
                  v6);
  /* The simulations' validations, when --take-only did not leave them
   * out (report_phi_sim). */
  const kip_sto *sw = f6 ? report_phi_sim(f6, 0) : NULL;
  const kip_sto *kr = f7 ? report_phi_sim(f7, 0) : NULL;
  const kip_sto *k1 = f7 ? report_phi_sim(f7, 1) : NULL;
  if (sw && kr && k1 && n < 1200)
    n += snprintf(it + n, 1200 - n,
                  "%s the simulated sample motions: swing %.2f° in one "
                  "integration, kip-up %.2f° in one, %.2f° restarted",
                  n ? ";" : "Validation RMS:", meta_deg(sw, "rms_all"),
                  meta_deg(k1, "rms_all"), meta_deg(kr, "rms_all"));
  if (n && n < 1199)
    snprintf(it + n, 1200 - n, ".");
  return n > 0;
}

static int headline_optimum(char *it, const figure_data *all) {
  const figure_data *f15 = made(all, "fig15");
  if (!f15)
    return 0;
  const kip_sto *m0 = &f15->sto[0];
  double tf0 = atof(report_meta(m0, "tf"));
  char others[400] = "";
  for (int k = 1, n = 0; k < report_nmintime; k++)
    n += snprintf(others + n, sizeof others - n, "; %.3f s by %s",
                  atof(report_meta(&f15->sto[k], "tf")),
                  report_mintime_methods[k]);
  /* 2.16 s is the thesis's own number, from its 1974 film of a real
   * gymnast, not from this report's data. */
  snprintf(it, 1200,
           "Minimum time (Table 1): %.3f s by %s (terminal error %.2g, "
           "replayed %.2g: the largest over the six final states, rad and "
           "rad/s)%s, against 2.16 s, the thesis subject's fastest kip-up on "
           "its 1974 film (%+.1f %%).",
           tf0, report_mintime_methods[0],
           atof(report_meta(m0, "terminal_error")),
           atof(report_meta(m0, "replay_terminal_error")), others,
           100 * (tf0 / 2.16 - 1));
  return 1;
}

static int headline_example(char *it, const figure_data *all) {
  const figure_data *f10 = made(all, "fig10"), *f12 = made(all, "fig12");
  if (!f10 || !f12)
    return 0;
  snprintf(it, 1200,
           "Example problem (exact t<sub>f</sub> = 2 s): quasilinearization "
           "solved at t<sub>f</sub> = %#.4g, %#.4g and %#.4g s; steepest "
           "descent (sd2) reached t<sub>f</sub> = %#.4g s.",
           /* Figure 10 loads each run with its history: runs at 0, 2, 4 */
           atof(report_meta(&f10->sto[0], "tf")),
           atof(report_meta(&f10->sto[2], "tf")),
           atof(report_meta(&f10->sto[4], "tf")),
           atof(report_meta(&f12->sto[0], "tf")));
  return 1;
}

/* The take and the headline figures, from the figures' loaded data (the
 * table of errors holds the film's), each item only when its figures
 * were made; returns the height used. */
static double headline(cairo_t *cr, double y0, const options *o,
                       const figure_data *all) {
  char it[5][1200];
  int n = headline_film(it, o, all);
  n += headline_validation(it[n], o, all);
  n += headline_optimum(it[n], all);
  n += headline_example(it[n], all);
  double y = y0, w = PAGE_W - 2 * MARGIN - 10;
  for (int k = 0; k < n; k++) {
    kip_text_block(cr, MARGIN, y, 10, 10, 0, "-");
    y += kip_text_block(cr, MARGIN + 10, y, w, 10, 0, it[k]) + 2;
  }
  return y - y0;
}

/* What the data are, first on the title page: a reader must not take a
 * rendered take for film of a gymnast. */
static double what_is_real(cairo_t *cr, double y, const options *o) {
  const report_provenance *p = &o->in.prov;
  char buf[4096];
  if (p->synthetic)
    snprintf(buf, sizeof buf,
             "The data are synthetic: kip-synth rendered the take %s from a "
             "simulated kip-up (%s), and the truth file beside it (%s) holds "
             "the angles it was drawn with. Labels say 'simulated' for the "
             "simulations and 'digitized from the synthetic take' for what "
             "was recovered from its frames.",
             *p->video ? p->video : o->in.take, *p->source ? p->source : "?",
             o->in.truth);
  else if (*p->video)
    snprintf(buf, sizeof buf,
             "The take %s is film: no truth file came with it (kip-synth "
             "writes one beside every take it renders), so its digitizing is "
             "judged by the rods' calibration and the smoothing's residuals "
             "only. Motions drawn beside it that a simulation made are "
             "labelled 'simulated'.",
             p->video);
  else
    snprintf(buf, sizeof buf,
             "No take: %s could not be read, so no figure of the film was "
             "made. Motions that a simulation made are labelled 'simulated'.",
             o->in.take);
  return kip_text_block(cr, MARGIN, y, PAGE_W - 2 * MARGIN, 10, 1, buf);
}

/* The page figure k is on: after the title page and the notes page (when
 * a figure was left out), counting the figures made. */
static int any_skipped(const figure_data *all);

static int page_of(const figure_data *all, int k) {
  int page = 2 + any_skipped(all);
  for (int j = 0; j < k; j++)
    page += !all[j].skipped;
  return page;
}

/* The list of figures in two columns at size pt; returns its height. */
static double figure_list_at(cairo_t *cr, const figure_data *all, double y0,
                             double size) {
  int nmade = 0;
  for (int k = 0; k < report_nfigures; k++)
    nmade += !all[k].skipped;
  int half = (nmade + 1) / 2;
  double colw = (PAGE_W - 2 * MARGIN) / 2, yc[2] = {y0, y0};
  for (int k = 0, i = 0; k < report_nfigures; k++) {
    if (all[k].skipped)
      continue;
    int c = i++ >= half;
    char page[16];
    snprintf(page, sizeof page, "p. %d", page_of(all, k));
    kip_text_block(cr, MARGIN + c * colw, yc[c], 30, size, 0, page);
    yc[c] += kip_text_block(cr, MARGIN + c * colw + 30, yc[c], colw - 38, size,
                            0, figure_title(&report_figures[k], &all[k])) +
             1;
  }
  return fmax(yc[0], yc[1]) - y0;
}

/* Two columns, so that the list stays on the page as figures join; in a
 * smaller type when the title page's text leaves it too little room
 * (measured on a scratch surface first). */
static void figure_list(cairo_t *cr, const figure_data *all, double y0) {
  cairo_surface_t *probe =
      cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, NULL);
  cairo_t *pc = cairo_create(probe);
  double size = 8.5;
  while (size > 6 && y0 + figure_list_at(pc, all, y0, size) > PAGE_H - 30)
    size -= 0.5;
  cairo_destroy(pc);
  cairo_surface_destroy(probe);
  figure_list_at(cr, all, y0, size);
}

static void draw_title_page(cairo_t *cr, const options *o,
                            const figure_data *all) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  double y = MARGIN;
  y += kip_text_block(cr, MARGIN, y, PAGE_W - 2 * MARGIN, 20, 1,
                      "The kip-up on the horizontal bar");
  y += kip_text_block(cr, MARGIN, y, PAGE_W - 2 * MARGIN, 11, 0,
                      "A reduction by kipup, reproducing and extending T. K. "
                      "Ghosh, Dynamics and Optimization of a Human Motion "
                      "Problem (University of Florida, 1974).");
  y += 6;
  y += what_is_real(cr, y, o) + 2;
  kip_links L;
  char buf[2048];
  if (!kip_links_load(o->in.subject, &L)) {
    kip_consts c;
    kip_consts_from_links(&L, &c);
    snprintf(buf, sizeof buf,
             "Subject (%s): arms %.2f kg, head-neck-torso %.2f kg, legs "
             "%.2f kg; l<sub>1</sub> = %.3f m, l<sub>2</sub> = %.3f m; "
             "r<sub>1</sub>, r<sub>2</sub>, r<sub>3</sub> = %.3f, %.3f, %.3f "
             "m; I<sub>1</sub>, I<sub>2</sub>, I<sub>3</sub> = %.3f, %.3f, "
             "%.3f kg·m².\n"
             "Model constants (SI): A %.3f  B %.3f  C %.3f  D %.3f  E %.3f  "
             "F %.3f  J %.3f kg·m²;  M %.2f  N %.2f  V %.2f  W %.2f  R %.2f "
             "N·m.",
             o->in.subject, L.m1, L.m2, L.m3, L.l1, L.l2, L.r1, L.r2, L.r3,
             L.I1, L.I2, L.I3, c.A, c.B, c.C, c.D, c.E, c.F, c.J, c.M, c.N, c.V,
             c.W, c.R);
    y += kip_text_block(cr, MARGIN, y, PAGE_W - 2 * MARGIN, 10, 0, buf);
  }
  const figure_data *e = made(all, "errors");
  if (e) {
    const report_headline *hd = &e->table->head;
    snprintf(buf, sizeof buf,
             "Take: %s (%s), %d frames, timed by the strobe lamp in %s: "
             "%.2f ± %.2g frames/s (%s).",
             hd->video, o->in.prov.synthetic ? "synthetic" : "film", hd->frames,
             hd->timing_video, hd->fps, hd->fps_sd, o->in.take);
    y += 4 + kip_text_block(cr, MARGIN, y + 4, PAGE_W - 2 * MARGIN, 10, 0, buf);
  }
  y += 10;
  y += kip_text_block(cr, MARGIN, y, PAGE_W - 2 * MARGIN, 12, 1,
                      "Headline figures");
  y += headline(cr, y, o, all);
  y += 10;
  y += kip_text_block(cr, MARGIN, y, PAGE_W - 2 * MARGIN, 12, 1, "Figures");
  figure_list(cr, all, y + 4);
}

/* --take-only: the page that names every figure left out and why. */
static void draw_notes_page(cairo_t *cr, const figure_data *all) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  double y = MARGIN, w = PAGE_W - 2 * MARGIN;
  y += kip_text_block(cr, MARGIN, y, w, 14, 1, "Notes: what was not made");
  y += 4 + kip_text_block(cr, MARGIN, y + 4, w, 9.5, 0,
                          "This report was made with --take-only: each "
                          "figure below was left out because an input it "
                          "needs does not exist (the optimizer's and the "
                          "sample motions' runs are not part of a take's "
                          "reduction).");
  y += 8;
  for (int k = 0; k < report_nfigures; k++) {
    if (!all[k].skipped)
      continue;
    char line[1400];
    snprintf(line, sizeof line, "%s (%s): not made: %s",
             report_figures[k].title, report_figures[k].id, all[k].why);
    y += 3 + kip_text_block(cr, MARGIN, y, w, 8.5, 0, line);
  }
  kip_text_block(cr, MARGIN, PAGE_H - MARGIN + 10, 300, 8, 0,
                 "kipup report, page 2");
}

/* The appendix: each figure's inputs and the commands that made them,
 * so that the captions can say what to see.  Pages as the text needs. */
static void draw_appendix(cairo_t *cr, const figure_data *all, int page,
                          label_log *log) {
  double w = PAGE_W - 2 * MARGIN, y = MARGIN;
  int first = 1;
  for (int k = 0; k < report_nfigures; k++) {
    const figure_data *d = &all[k];
    if (d->skipped || !*d->inputs)
      continue;
    char head[256];
    snprintf(head, sizeof head, "%s (p. %d)",
             figure_title(&report_figures[k], d), page_of(all, k));
    /* measure on a scratch surface: a block never splits across pages */
    cairo_surface_t *sc =
        cairo_recording_surface_create(CAIRO_CONTENT_COLOR, NULL);
    cairo_t *m = cairo_create(sc);
    double need = kip_text_block(m, 0, 0, w, 9.5, 1, head) +
                  kip_text_verbatim(m, 0, 0, w, 7.5, d->inputs) + 10;
    cairo_destroy(m);
    cairo_surface_destroy(sc);
    if (first || y + need > PAGE_H - MARGIN) {
      if (!first) {
        char foot[64];
        snprintf(foot, sizeof foot, "kipup report, page %d", page++);
        kip_text_block(cr, MARGIN, PAGE_H - MARGIN + 10, 300, 8, 0, foot);
        cairo_show_page(cr);
      }
      cairo_set_source_rgb(cr, 1, 1, 1);
      cairo_paint(cr);
      y = MARGIN - 14;
      y += kip_text_block(cr, MARGIN, y, w, 13, 1,
                          first ? "Appendix: inputs and commands of each figure"
                                : "Appendix (continued)") +
           8;
      first = 0;
    }
    if (log)
      log->page = "appendix";
    y += kip_text_block(cr, MARGIN, y, w, 9.5, 1, head);
    y += kip_text_verbatim(cr, MARGIN, y, w, 7.5, d->inputs) + 10;
  }
  if (!first) {
    char foot[64];
    snprintf(foot, sizeof foot, "kipup report, page %d", page);
    kip_text_block(cr, MARGIN, PAGE_H - MARGIN + 10, 300, 8, 0, foot);
    cairo_show_page(cr);
  }
}

static int any_skipped(const figure_data *all) {
  for (int k = 0; k < report_nfigures; k++)
    if (all[k].skipped)
      return 1;
  return 0;
}

/* ---- output ------------------------------------------------------------ */

/* The outputs of one run: the PDF and a PNG per figure, put in place
 * together (kip_outfile_publish), so a failure while writing the PNGs
 * leaves the previous report whole instead of a new PDF beside old PNGs. */
typedef struct report_outputs {
  kip_outfile file[2 + REPORT_MAX_FIGURES];
  kip_outfile_ready ready[2 + REPORT_MAX_FIGURES];
  int n;
} report_outputs;

/* The pages, with every text drawn on them passed to the labels log when
 * there is one. */
static int draw_pages(cairo_t *cr, const options *o, figure_data *data,
                      label_log *log) {
  if (log)
    log->page = "title";
  draw_title_page(cr, o, data);
  cairo_show_page(cr);
  if (any_skipped(data)) {
    if (log)
      log->page = "notes";
    draw_notes_page(cr, data);
    cairo_show_page(cr);
  }
  int st = KIP_OK;
  for (int k = 0; !st && k < report_nfigures; k++) {
    if (data[k].skipped)
      continue;
    if (log)
      log->page = report_figures[k].id;
    st = draw_figure_page(cr, &report_figures[k], &data[k], page_of(data, k),
                          NULL);
    cairo_show_page(cr);
  }
  if (!st)
    draw_appendix(cr, data, page_of(data, report_nfigures), log);
  return st;
}

static int write_pdf(const options *o, figure_data *data, report_outputs *r) {
  kip_outfile *out = &r->file[r->n];
  int st = kip_outfile_open(out, o->out);
  if (st)
    return st;
  kip_outfile *lf = o->labels ? &r->file[r->n + 1] : NULL;
  if (lf && (st = kip_outfile_open(lf, o->labels))) {
    kip_outfile_abort(out);
    return st;
  }
  label_log log = {lf ? lf->fp : NULL, ""};
  cairo_surface_t *s = cairo_pdf_surface_create_for_stream(
      kip_plot_to_file, out->fp, PAGE_W, PAGE_H);
  kip_plot_pdf_date(s);
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_TITLE,
                                 "kipup report: the kip-up");
  cairo_pdf_surface_set_metadata(s, CAIRO_PDF_METADATA_CREATOR,
                                 "kip-report (kipup) " KIP_VERSION);
  cairo_t *cr = cairo_create(s);
  if (lf)
    kip_plot_log_text(s, log_label, &log);
  st = draw_pages(cr, o, data, lf ? &log : NULL);
  kip_plot_log_text(NULL, NULL, NULL);
  cairo_destroy(cr);
  cairo_surface_finish(s);
  int bad = cairo_surface_status(s) != CAIRO_STATUS_SUCCESS;
  cairo_surface_destroy(s);
  if (!st && bad)
    st = kip_error(KIP_ESYSTEM, "%s: cairo could not write the PDF", o->out);
  if (st) {
    kip_outfile_abort(out);
    if (lf)
      kip_outfile_abort(lf);
    return st;
  }
  if ((st = kip_outfile_finish(out, &r->ready[r->n]))) {
    if (lf)
      kip_outfile_abort(lf);
    return st;
  }
  r->n++;
  if (lf) {
    if ((st = kip_outfile_finish(lf, &r->ready[r->n])))
      return st;
    r->n++;
  }
  return KIP_OK;
}

/* The rectangle of the page (pt) a figure's PNG shows: the boxes its
 * title and figure draw, found by drawing the page once on a recording
 * surface (nothing is kept of it), with a small margin, inside the page. */
#define PNG_CROP_MARGIN 8.0
static int figure_crop(int k, const figure_data *d, int page, double r[4]) {
  cairo_rectangle_t extent = {0, 0, PAGE_W, PAGE_H};
  cairo_surface_t *rec =
      cairo_recording_surface_create(CAIRO_CONTENT_COLOR, &extent);
  cairo_t *cr = cairo_create(rec);
  kip_plot_box box = {0, 0, 0, 0, 0};
  int st = draw_figure_page(cr, &report_figures[k], d, page, &box);
  cairo_destroy(cr);
  cairo_surface_destroy(rec);
  if (st)
    return st;
  if (!box.n) /* nothing recorded: the whole page */
    box = (kip_plot_box){0, 0, PAGE_W, PAGE_H, 1};
  r[0] = fmax(0, floor(box.x0 - PNG_CROP_MARGIN));
  r[1] = fmax(0, floor(box.y0 - PNG_CROP_MARGIN));
  r[2] = fmin(PAGE_W, ceil(box.x1 + PNG_CROP_MARGIN)) - r[0];
  r[3] = fmin(PAGE_H, ceil(box.y1 + PNG_CROP_MARGIN)) - r[1];
  return KIP_OK;
}

/* One PNG per figure, cropped to it: the page drawn into an image of the
 * crop's size with its origin moved to the crop's corner. */
static int write_pngs(const options *o, figure_data *data, report_outputs *r) {
  mkdir(o->png_dir, 0777);
  for (int k = 0; k < report_nfigures; k++) {
    if (data[k].skipped)
      continue;
    char path[1024];
    snprintf(path, sizeof path, "%s/%s.png", o->png_dir, report_figures[k].id);
    double crop[4];
    int st = figure_crop(k, &data[k], page_of(data, k), crop);
    if (st)
      return st;
    cairo_surface_t *s = cairo_image_surface_create(
        CAIRO_FORMAT_RGB24, (int)ceil(crop[2] * o->png_scale),
        (int)ceil(crop[3] * o->png_scale));
    cairo_t *cr = cairo_create(s);
    cairo_scale(cr, o->png_scale, o->png_scale);
    cairo_translate(cr, -crop[0], -crop[1]);
    st = draw_figure_page(cr, &report_figures[k], &data[k], page_of(data, k),
                          NULL);
    cairo_destroy(cr);
    if (!st)
      st = kip_plot_finish_png(s, path, &r->file[r->n], &r->ready[r->n]);
    cairo_surface_destroy(s);
    if (st)
      return st;
    r->n++;
  }
  return KIP_OK;
}

static int write_outputs(const options *o, figure_data *data) {
  static report_outputs r; /* a few kB of paths: not on the stack */
  r.n = 0;
  int st = write_pdf(o, data, &r);
  if (!st && o->png_dir)
    st = write_pngs(o, data, &r);
  if (!st)
    st = kip_outfile_publish(r.ready, r.n);
  for (int k = 0; k < r.n; k++) {
    if (st)
      kip_outfile_abort(&r.file[k]);
    else
      kip_outfile_release(&r.file[k]);
  }
  return st;
}

/* ---- --check-layout ---------------------------------------------------- */

typedef struct layout_faults {
  const char *page, *kind;
  int n;
} layout_faults;

static void print_fault(void *ctx, const char *what) {
  layout_faults *f = ctx;
  fprintf(stderr, "%s: layout%s: %s: %s\n", prog, f->kind, f->page, what);
  f->n++;
}

/* One page's faults: legends over data and texts over texts counted; data
 * on a frame (a figure's own range cutting its data) only noted. */
static int page_faults(const kip_plot_layout *l, const char *page) {
  layout_faults f = {page, "", 0}, note = {page, " note", 0};
  kip_plot_layout_check(l, KIP_CHECK_LEGENDS | KIP_CHECK_TEXTS, print_fault,
                        &f);
  kip_plot_layout_check(l, KIP_CHECK_INSIDE, print_fault, &note);
  return f.n;
}

/* Each figure page (and the title page) drawn once more on a recording
 * surface with kip_plot's layout record; every fault is printed, named
 * by the page.  Returns how many. */
static int check_layout(const options *o, const figure_data *data) {
  kip_plot_layout l = {0};
  int n = 0;
  for (int k = -1; k < report_nfigures; k++) {
    if (k >= 0 && data[k].skipped)
      continue;
    cairo_rectangle_t extent = {0, 0, PAGE_W, PAGE_H};
    cairo_surface_t *rec =
        cairo_recording_surface_create(CAIRO_CONTENT_COLOR, &extent);
    cairo_t *cr = cairo_create(rec);
    kip_plot_layout_reset(&l);
    kip_plot_record_layout(rec, &l);
    int st = KIP_OK;
    if (k < 0)
      draw_title_page(cr, o, data);
    else
      st = draw_figure_page(cr, &report_figures[k], &data[k], page_of(data, k),
                            NULL);
    kip_plot_record_layout(NULL, NULL);
    cairo_destroy(cr);
    cairo_surface_destroy(rec);
    if (!st)
      n += page_faults(&l, k < 0 ? "title" : report_figures[k].id);
  }
  kip_plot_layout_free(&l);
  return n;
}

/* A load failed because a file it needs does not exist: the readers say
 * "cannot open: " and strerror's words, the PNG reader "no such file". */
int report_missing_file(const char *msg) {
  char enoent[128];
  snprintf(enoent, sizeof enoent, ": cannot open: %s", strerror(ENOENT));
  return strstr(msg, enoent) || strstr(msg, ": no such file");
}

/* Figure k's inputs; with --take-only a figure a missing file (or a take
 * without what it shows) keeps from being made is marked skipped, its
 * inputs freed, and the reason kept for the notes page. */
static int load_figure(const report_inputs *in, int k, figure_data *d) {
  int st = report_figures[k].load(in, d);
  if (!st || !in->skip_missing ||
      (st != REPORT_SKIP && !report_missing_file(kip_error_message())))
    return st == REPORT_SKIP ? KIP_EINPUT : st;
  for (int j = 0; j < d->nsto; j++)
    kip_sto_free(&d->sto[j]);
  d->nsto = 0;
  if (d->image)
    cairo_surface_destroy(d->image);
  d->image = NULL;
  free(d->table);
  d->table = NULL;
  d->skipped = 1;
  snprintf(d->why, sizeof d->why, "%s", kip_error_message());
  kip_progress("%s: %s left out: %s", prog, report_figures[k].id, d->why);
  return KIP_OK;
}

int main(int argc, char **argv) {
  /* make study's two steps (study.c): the fragment, the summary page. */
  if (argc > 1 && (!strcmp(argv[1], "study") || !strcmp(argv[1], "summary")))
    return report_study_main(argc, argv);
  options o;
  int st = parse_args(argc, argv, &o);
  if (st)
    kip_die(prog, st);
  figure_data *data = calloc(report_nfigures, sizeof *data);
  if (!data)
    kip_die(prog, kip_error(KIP_ESYSTEM, "out of memory"));
  report_find_provenance(&o.in);
  for (int k = 0; !st && k < report_nfigures; k++)
    st = load_figure(&o.in, k, &data[k]);
  if (!st)
    st = write_outputs(&o, data);
  int faults = !st && o.check_layout ? check_layout(&o, data) : 0;
  int nmade = 0;
  for (int k = 0; k < report_nfigures; k++)
    nmade += !data[k].skipped;
  for (int k = 0; k < report_nfigures; k++) {
    for (int j = 0; j < data[k].nsto; j++)
      kip_sto_free(&data[k].sto[j]);
    if (data[k].image)
      cairo_surface_destroy(data[k].image);
    free(data[k].table);
  }
  free(data);
  /* Pango's, cairo's and fontconfig's caches (fonts, patterns) would
   * otherwise outlive us in valgrind's and LeakSanitizer's eyes. */
  kip_plot_release();
  if (st)
    kip_die(prog, st);
  if (faults)
    kip_die(prog, kip_error(KIP_EINPUT,
                            "--check-layout: %d layout faults (above); the "
                            "report was written to %s",
                            faults, o.out));
  kip_progress("%s: %d figures to %s", prog, nmade, o.out);
  return 0;
}

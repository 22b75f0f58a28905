/* kip-report study, kip-report summary: make study STUDY=study.ini.
 *
 * A study file lists takes, each a section [take NAME] with the keys make
 * reduce takes.  `kip-report study` turns it into a makefile fragment that
 * the Makefile includes, so make itself reduces the takes (in parallel
 * under -j, incrementally, by the demo's own rules: reduce_take);
 * `kip-report summary` draws the page comparing the reduced takes.  The
 * study file is checked whole before anything is written: an unknown key,
 * a take without its video, a take named twice is one line naming
 * FILE:LINE. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_outfile.h"
#include "report.h"

#include <cairo-pdf.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

enum { STUDY_MAX_TAKES = 64 };

/* The keys of a take, as make reduce names them (TAKE is "video"). */
enum {
  K_VIDEO,
  K_STROBE,
  K_SUBJECT,
  K_CALIB,
  K_RODS,
  K_RODS_DEG,
  K_RESTARTS,
  K_FACING,
  K_TAPES,
  NKEYS
};
static const char *const key_names[NKEYS] = {
    "video",    "strobe_hz", "subject", "calib", "rods",
    "rods_deg", "restarts",  "facing",  "tapes"};
/* The fragment's variable per key: STUDY_NAME_VAR. */
static const char *const key_vars[NKEYS] = {"VIDEO",    "STROBE_HZ", "SUBJECT",
                                            "CALIB",    "RODS",      "RODS_DEG",
                                            "RESTARTS", "FACING",    "TAPES"};

typedef struct study_take {
  char name[64];
  int line;                 /* of its [take NAME] */
  const char *value[NKEYS]; /* into the INI's entries; NULL: not given */
} study_take;

typedef struct study {
  kip_ini ini;
  int ntakes;
  study_take take[STUDY_MAX_TAKES];
} study;

/* A name make and the shell take as they are: a take's name becomes a
 * directory and part of variable names. */
static int name_ok(const char *s) {
  if (!*s || *s == '.' || *s == '-')
    return 0;
  for (; *s; s++)
    if (!strchr("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                "0123456789_.-",
                *s))
      return 0;
  return 1;
}

/* A value goes into the fragment as make text: no blanks (make splits on
 * them), no $ (an expansion), # (a comment), ; or : (rule syntax). */
static int value_ok(const char *s) {
  for (; *s; s++)
    if (strchr(" \t$#;:\\'\"", *s))
      return 0;
  return 1;
}

/* The [take NAME] headers, read line by line before the INI reader merges
 * sections of the same name: a take named twice is an error, not one take
 * with the keys of both. */
static int scan_sections(const char *path, study *s) {
  FILE *fp = fopen(path, "r");
  if (!fp)
    return kip_error(KIP_EINPUT, "%s: cannot open: %s", path, strerror(errno));
  char buf[512];
  int line = 0, st = KIP_OK;
  while (!st && fgets(buf, sizeof buf, fp)) {
    line++;
    char *p = buf + strspn(buf, " \t");
    if (*p != '[')
      continue;
    char name[128];
    if (sscanf(p, "[take %127[^]]]", name) != 1) {
      st = kip_error(KIP_EINPUT, "%s:%d: want a section [take NAME], not %.40s",
                     path, line, strtok(p, "\r\n"));
      break;
    }
    if (!name_ok(name) || strlen(name) >= sizeof s->take[0].name) {
      st = kip_error(KIP_EINPUT,
                     "%s:%d: take '%s': a name of letters, digits, _ . - "
                     "(it names the take's directory)",
                     path, line, name);
      break;
    }
    for (int k = 0; !st && k < s->ntakes; k++)
      if (!strcmp(s->take[k].name, name))
        st = kip_error(KIP_EINPUT, "%s:%d: take '%s' twice (first on line %d)",
                       path, line, name, s->take[k].line);
    if (!st && s->ntakes == STUDY_MAX_TAKES)
      st = kip_error(KIP_EINPUT, "%s:%d: more than %d takes", path, line,
                     STUDY_MAX_TAKES);
    if (!st) {
      snprintf(s->take[s->ntakes].name, sizeof s->take[0].name, "%s", name);
      s->take[s->ntakes++].line = line;
    }
  }
  fclose(fp);
  return st;
}

static study_take *take_named(study *s, const char *name, size_t len) {
  for (int k = 0; k < s->ntakes; k++)
    if (strlen(s->take[k].name) == len && !strncmp(s->take[k].name, name, len))
      return &s->take[k];
  return NULL;
}

/* One key=value of the file: "take NAME.KEY". */
static int assign(study *s, kip_ini_entry *e) {
  const char *path = s->ini.path, *dot = strrchr(e->key, '.');
  study_take *t = dot && !strncmp(e->key, "take ", 5)
                      ? take_named(s, e->key + 5, (size_t)(dot - e->key - 5))
                      : NULL;
  if (!t)
    return kip_error(KIP_EINPUT, "%s:%d: key '%s' outside a [take NAME]", path,
                     e->line, e->key);
  for (int k = 0; k < NKEYS; k++)
    if (!strcmp(dot + 1, key_names[k])) {
      if (!value_ok(e->value))
        return kip_error(KIP_EINPUT,
                         "%s:%d: %s '%s': no blanks, quotes or $#;:\\ (make "
                         "reads it as a path or a list)",
                         path, e->line, key_names[k], e->value);
      t->value[k] = e->value;
      e->used = 1;
      return KIP_OK;
    }
  return kip_error(KIP_EINPUT,
                   "%s:%d: unknown key '%s' in [take %s] (want video, "
                   "strobe_hz, subject, calib, rods, rods_deg, restarts, "
                   "facing, tapes)",
                   path, e->line, dot + 1, t->name);
}

/* Key k of take t, if given, is one of two words. */
static int either(const study *s, const study_take *t, int k, const char *a,
                  const char *b, const char *meaning) {
  const char *v = t->value[k];
  if (!v || !strcmp(v, a) || !strcmp(v, b))
    return KIP_OK;
  return kip_error(KIP_EINPUT, "%s:%d: take '%s': %s '%s': %s or %s (%s)",
                   s->ini.path, t->line, t->name, key_names[k], v, a, b,
                   meaning);
}

/* A take needs its video and its strobe's frequency; the strobe's is a
 * positive number, the performer's facing (kip-digitize --facing) right or
 * left, the tapes (--tapes) white or dark. */
static int check_take(const study *s, const study_take *t) {
  const char *path = s->ini.path;
  for (int k = 0; k < 2; k++)
    if (!t->value[k])
      return kip_error(KIP_EINPUT, "%s:%d: take '%s' has no %s", path, t->line,
                       t->name, key_names[k]);
  char *end;
  double hz = strtod(t->value[K_STROBE], &end);
  if (*end || !(hz > 0) || !isfinite(hz))
    return kip_error(KIP_EINPUT,
                     "%s:%d: take '%s': strobe_hz '%s': want a "
                     "frequency in Hz",
                     path, t->line, t->name, t->value[K_STROBE]);
  int st = either(s, t, K_FACING, "right", "left",
                  "the way the performer faces in the film");
  if (!st)
    st = either(s, t, K_TAPES, "white", "dark",
                "the tapes brighter or darker than the body");
  return st;
}

static int study_read(const char *path, study *s) {
  memset(s, 0, sizeof *s);
  int st = scan_sections(path, s);
  if (!st)
    st = kip_ini_read(path, &s->ini);
  for (size_t i = 0; !st && i < s->ini.n; i++)
    st = assign(s, &s->ini.e[i]);
  for (int k = 0; !st && k < s->ntakes; k++)
    st = check_take(s, &s->take[k]);
  if (!st && s->ntakes == 0)
    st = kip_error(KIP_EINPUT, "%s: no [take NAME] sections", path);
  return st;
}

/* ---- the makefile fragment ------------------------------------------------
 */

/* A take's settings, one key=value a line: the file its reduction
 * depends on, so that a changed setting (restarts, the subject, ...)
 * reruns that take and no other. */
static void settings_text(const study_take *t, char *buf, size_t cap) {
  size_t n = 0;
  for (int j = 0; j < NKEYS && n < cap; j++)
    n += (size_t)snprintf(buf + n, cap - n, "%s=%s\n", key_names[j],
                          t->value[j] ? t->value[j] : "");
}

/* Written only when its text changed: its time is when the settings last
 * changed, not when the study file was last edited. */
static int write_settings(const study_take *t, const char *dir) {
  char path[1200], text[8192], old[8192];
  snprintf(path, sizeof path, "%s/%s.settings", dir, t->name);
  settings_text(t, text, sizeof text);
  FILE *fp = fopen(path, "r");
  if (fp) {
    size_t got = fread(old, 1, sizeof old - 1, fp);
    fclose(fp);
    old[got] = 0;
    if (!strcmp(old, text))
      return KIP_OK;
  }
  kip_outfile f;
  int st = kip_outfile_open(&f, path);
  if (st)
    return st;
  fputs(text, f.fp);
  return kip_outfile_commit(&f);
}

static int write_fragment(const study *s, const char *out) {
  char dir[1024];
  snprintf(dir, sizeof dir, "%s", out);
  char *slash = strrchr(dir, '/');
  if (slash)
    *slash = 0;
  else
    snprintf(dir, sizeof dir, ".");
  for (int k = 0; k < s->ntakes; k++) {
    int st = write_settings(&s->take[k], dir);
    if (st)
      return st;
  }
  kip_outfile f;
  int st = kip_outfile_open(&f, out);
  if (st)
    return st;
  fprintf(f.fp,
          "# Made by kip-report study from %s: the takes of the study, for\n"
          "# the Makefile's study rules (reduce_take once per take).  Do not\n"
          "# edit: make writes it again when the study file changes, and\n"
          "# each take's NAME.settings beside it when the take's changed.\n",
          s->ini.path);
  fprintf(f.fp, "STUDY_TAKES :=");
  for (int k = 0; k < s->ntakes; k++)
    fprintf(f.fp, " %s", s->take[k].name);
  fprintf(f.fp, "\n");
  for (int k = 0; k < s->ntakes; k++)
    for (int j = 0; j < NKEYS; j++)
      fprintf(f.fp, "STUDY_%s_%s := %s\n", s->take[k].name, key_vars[j],
              s->take[k].value[j] ? s->take[k].value[j] : "");
  return kip_outfile_commit(&f);
}

/* ---- the summary page -----------------------------------------------------
 */

enum { NCOLS = 7 };
static const char *const col_head[NCOLS] = {
    "take",
    "subject",
    "frame rate (frames/s)",
    "frames valid",
    "digitizing RMS vs truth (phi, theta, psi; deg)",
    "smoothing",
    "validation verdict"};
static const double col_w[NCOLS] = {0.09, 0.13, 0.13, 0.10, 0.17, 0.16, 0.22};

typedef struct summary_row {
  char cell[NCOLS][520];
} summary_row;

/* The first sentence of a verdict (the rest is the evidence, in the
 * take's report). */
static void shorten(char *dst, size_t cap, const char *verdict) {
  snprintf(dst, cap, "%s", verdict);
  char *stop = strpbrk(dst, ":;(");
  if (stop && stop > dst + 10)
    *stop = 0;
}

static const char *base_name(const char *p) {
  const char *b = strrchr(p, '/');
  return b ? b + 1 : p;
}

/* A take's row, from its reduction's files (the errors table's reading of
 * them: frame rate, valid frames, RMS against the truth when there is
 * one), the smoothing's and the validation's headers. */
static int take_row(const char *dir, const study_take *t, summary_row *r) {
  report_inputs in;
  memset(&in, 0, sizeof in);
  char tdir[480];
  snprintf(tdir, sizeof tdir, "%s/%s", dir, t->name);
  report_set_inputs(&in, tdir);
#define PATH(field, file) snprintf(in.field, sizeof in.field, "%s/" file, tdir)
  PATH(take, "take.json");
  PATH(angles, "angles.sto");
  PATH(smoothed, "smoothed.sto");
  PATH(film_validate, "validate.sto");
#undef PATH
  snprintf(in.subject, sizeof in.subject, "%s",
           t->value[K_SUBJECT] ? t->value[K_SUBJECT] : "data/subject.ini");
  in.skip_missing = 1;
  report_find_provenance(&in);
  figure_data d;
  memset(&d, 0, sizeof d);
  int st = load_errors_table(&in, &d);
  kip_sto sm, va;
  int have_sm = 0, have_va = 0;
  if (!st && !(st = kip_sto_read(in.smoothed, &sm)))
    have_sm = 1;
  if (!st && !(st = kip_sto_read(in.film_validate, &va)))
    have_va = 1;
  if (!st) {
    const report_headline *h = &d.table->head;
    snprintf(r->cell[0], sizeof r->cell[0], "%s", t->name);
    snprintf(r->cell[1], sizeof r->cell[1], "%s", base_name(in.subject));
    snprintf(r->cell[2], sizeof r->cell[2], "%.3f +- %.3f", h->fps, h->fps_sd);
    snprintf(r->cell[3], sizeof r->cell[3], "%d of %d", h->valid, h->frames);
    if (isfinite(h->truth_rms_deg[0]) || isfinite(h->truth_rms_deg[1]))
      snprintf(r->cell[4], sizeof r->cell[4], "%.3f, %.3f, %.3f",
               h->truth_rms_deg[0], h->truth_rms_deg[1], h->truth_rms_deg[2]);
    else
      snprintf(r->cell[4], sizeof r->cell[4], "film: no truth");
    snprintf(r->cell[5], sizeof r->cell[5], "%s %s, p by %s; edf %s, %s, %s",
             report_meta(&sm, "order"), report_meta(&sm, "method"),
             report_meta(&sm, "chosen_by"), report_meta(&sm, "phi.edf"),
             report_meta(&sm, "theta.edf"), report_meta(&sm, "psi.edf"));
    shorten(r->cell[6], sizeof r->cell[6], report_meta(&va, "verdict"));
  }
  if (have_sm)
    kip_sto_free(&sm);
  if (have_va)
    kip_sto_free(&va);
  for (int j = 0; j < d.nsto; j++)
    kip_sto_free(&d.sto[j]);
  free(d.table);
  return st;
}

static double draw_row(cairo_t *cr, const char *const cells[NCOLS], int bold,
                       double y, double size) {
  const double x0 = 36, w = PAGE_W - 72, pad = 3;
  double cx = x0, hmax = 0;
  for (int c = 0; c < NCOLS; c++) {
    hmax = fmax(hmax, kip_text_block(cr, cx + pad, y, col_w[c] * w - 2 * pad,
                                     size, bold, cells[c]));
    cx += col_w[c] * w;
  }
  return hmax + 4;
}

static void draw_summary(cairo_t *cr, const study *s, const summary_row *rows) {
  cairo_set_source_rgb(cr, 1, 1, 1);
  cairo_paint(cr);
  double y = 54;
  char title[700];
  snprintf(title, sizeof title, "Study %s: %d takes", base_name(s->ini.path),
           s->ntakes);
  y += kip_text_block(cr, 36, y, PAGE_W - 72, 14, 1, title);
  y += 6 + kip_text_block(
               cr, 36, y + 6, PAGE_W - 72, 9, 0,
               "Each take reduced by make reduce's rules (make study); the "
               "columns are read from its files: the frame rate and its sd "
               "from take.json, the frames with all three angles from "
               "angles.sto, the digitizing RMS against the truth file a "
               "synthetic take carries, the smoothing's method and "
               "parameters from smoothed.sto (p chosen by, degrees of freedom "
               "per angle), the verdict's first clause from validate.sto. "
               "The minimum time per subject is not computed here (a solve "
               "takes about 20 s).");
  y += 10;
  y += draw_row(cr, col_head, 1, y, 7.5);
  for (int k = 0; k < s->ntakes; k++) {
    const char *cells[NCOLS];
    for (int c = 0; c < NCOLS; c++)
      cells[c] = rows[k].cell[c];
    y += draw_row(cr, cells, 0, y, 7.5);
  }
}

static int write_summary(const study *s, const char *dir, const char *out) {
  summary_row *rows = calloc((size_t)s->ntakes, sizeof *rows);
  if (!rows)
    return kip_error(KIP_ESYSTEM, "out of memory");
  int st = KIP_OK;
  for (int k = 0; !st && k < s->ntakes; k++)
    st = take_row(dir, &s->take[k], &rows[k]);
  kip_outfile f;
  if (!st)
    st = kip_outfile_open(&f, out);
  if (!st) {
    cairo_surface_t *pdf = cairo_pdf_surface_create_for_stream(
        kip_plot_to_file, f.fp, PAGE_W, PAGE_H);
    kip_plot_pdf_date(pdf);
    cairo_t *cr = cairo_create(pdf);
    draw_summary(cr, s, rows);
    cairo_show_page(cr);
    cairo_destroy(cr);
    cairo_surface_finish(pdf);
    int bad = cairo_surface_status(pdf) != CAIRO_STATUS_SUCCESS;
    cairo_surface_destroy(pdf);
    if (bad) {
      kip_outfile_abort(&f);
      st = kip_error(KIP_ESYSTEM, "%s: cairo could not write the PDF", out);
    } else {
      st = kip_outfile_commit(&f);
    }
  }
  free(rows);
  return st;
}

/* ---- the command line -----------------------------------------------------
 */

static const char *sub_name;

static void study_usage(FILE *fp) {
  fputs("Usage: kip-report study STUDY.ini [--dir OUT] -o FRAGMENT.mk\n"
        "       kip-report summary STUDY.ini [--dir OUT] -o SUMMARY.pdf\n"
        "\n"
        "A study file lists takes, one section each:\n"
        "  [take kip03]\n"
        "  video = film/kip03.avi     (required)\n"
        "  strobe_hz = 13.44          (required)\n"
        "  subject = subjects/a.ini   calib = ...  rods = ...\n"
        "  rods_deg = 10,-35,60,-80   restarts = 0.6,1.2,1.8\n"
        "  facing = left              (kip-digitize --facing; default right)\n"
        "  tapes = dark               (kip-digitize --tapes; default white)\n"
        "(make reduce's TAKE, STROBE_HZ, SUBJECT, CALIB, RODS, RODS_DEG,\n"
        "RESTARTS, FACING, TAPES).  study writes the makefile fragment make "
        "study\n"
        "includes; summary draws the page comparing the takes reduced into\n"
        "OUT/NAME/.  An unknown key, a take without its video or named\n"
        "twice: one line naming FILE:LINE, exit 1, nothing written.\n"
        "\n"
        "  --dir OUT        where the takes are reduced (default out)\n"
        "  -o, --out FILE   the fragment or the PDF (required)\n"
        "  -v, --verbose    progress on stderr\n"
        "  -h, --help       this text;  --version  the version\n",
        fp);
}

int report_study_main(int argc, char **argv) {
  sub_name =
      !strcmp(argv[1], "study") ? "kip-report study" : "kip-report summary";
  static const kip_cli_opt opts[] = {
      {"--dir", 0, 1, 0}, {"--out", 'o', 1, 1}, {NULL, 0, 0, 0}};
  kip_cli c;
  kip_cli_init(&c, sub_name, opts, study_usage, argc, argv, 2);
  const char *file = NULL, *dir = "out", *out = NULL;
  int st = KIP_OK;
  for (int id; !st && (id = kip_cli_next(&c)) != KIP_CLI_END;) {
    if (id == 0)
      dir = c.value;
    else if (id == 1)
      out = c.value;
    else if (id == KIP_CLI_OPERAND && !file)
      file = c.value;
    else if (id == KIP_CLI_OPERAND)
      st = kip_cli_extra_operand(&c, c.value);
    else
      st = KIP_EUSAGE;
  }
  if (!st && (!file || !out))
    st = kip_error(KIP_EUSAGE, "%s (try '%s --help')",
                   !file ? "missing STUDY.ini" : "-o FILE is required",
                   sub_name);
  static study s;
  if (!st)
    st = study_read(file, &s);
  if (!st) {
    /* The output's directory only once the study file is known good. */
    char d[1024];
    snprintf(d, sizeof d, "%s", out);
    char *slash = strrchr(d, '/');
    if (slash) {
      *slash = 0;
      mkdir(dir, 0777);
      mkdir(d, 0777);
    }
    st = argv[1][1] == 't' ? write_fragment(&s, out)
                           : write_summary(&s, dir, out);
  }
  kip_ini_free(&s.ini);
  kip_plot_release();
  if (st)
    kip_die(sub_name, st);
  return 0;
}

/* kip-report: every page is drawn, every caption names its inputs, the
 * figures follow their input files, and bad inputs stop the report. */
#include "kip_error.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <dirent.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[512], pdf[600], pngs[600];

/* The inputs `make demo` gives the report, made here from the sample data
 * so this test does not depend on a previous demo run. */
static int make_inputs(void) {
  snprintf(dir, sizeof dir, "%s", kip_test_path("report"));
  snprintf(pdf, sizeof pdf, "%s/report.pdf", dir);
  snprintf(pngs, sizeof pngs, "%s/png", dir);
  char cmd[8192];
  snprintf(cmd, sizeof cmd, "rm -rf %s && mkdir -p %s", dir, dir);
  if (system(cmd))
    return -1;
  int rc =
      kip_test_run("kip-validate data/swing.sto -o %s/swing.validate.sto", dir);
  rc |=
      kip_test_run("kip-validate data/kipup.sto -o %s/kipup.validate.sto", dir);
  rc |= kip_test_run("kip-validate data/kipup.sto --restart 0.6,1.2,1.8 -o "
                     "%s/kipup.restarts.validate.sto",
                     dir);
  const char *tf[3] = {"2.25", "2.05", "2.005"};
  for (int k = 0; k < 3; k++)
    rc |= kip_test_run("kip-optimize --method quasi --problem example "
                       "--intervals 25 --tf %s -o %s/quasi.example.%s.sto",
                       tf[k], dir, tf[k]);
  rc |= kip_test_run("kip-optimize --method sd2 --problem example -o "
                     "%s/sd2.example.sto",
                     dir);
  /* Stand-ins for the minimum-time solutions, their starting guess and
   * first feasible iterate: any file of mintime.sto's format exercises the
   * figures (quasi's kip-up iterate is quick). */
  kip_test_run("kip-optimize --method quasi -o %s/q.sto 2>/dev/null", dir);
  const char *methods[4] = {"sd2", "sd3", "direct", "stops200"};
  for (int k = 0; k < 4; k++) {
    snprintf(cmd, sizeof cmd,
             "cp %s/q.best.sto %s/mintime.%s.sto && cp %s/q.history.sto "
             "%s/mintime.%s.history.sto && cp %s/q.best.sto "
             "%s/mintime.%s.initial.sto && cp %s/q.best.sto "
             "%s/mintime.%s.feasible.sto",
             dir, dir, methods[k], dir, dir, methods[k], dir, dir, methods[k],
             dir, dir, methods[k]);
    rc |= system(cmd);
  }
  /* A stand-in for the stop-torque study (scripts/stop-study.sh's table):
   * three bounded runs and the unbounded one. */
  snprintf(cmd, sizeof cmd,
           "printf 'T_ftlb\ttf_s\ttf_sd_s\tconverged\tstop_torque_max_ftlb\t"
           "shoulder_lo_rad\thip_lo_rad\thip_hi_rad\treplay_terminal_error\n"
           "196\t2.05\t0.03\tyes\t196\t0.196\t0.196\t0.196\t1e-4\n"
           "300\t1.98\t0.03\tyes\t300\t0.3\t0.3\t0.3\t1e-4\n"
           "800\t1.88\t0.03\tyes\t800\t0.8\t0.8\t0.8\t1e-4\n"
           "none\t1.85\t0.03\tyes\t1245\t0.2\t0.6\t1.245\t1e-4\n' > "
           "%s/stop-study.tsv",
           dir);
  rc |= system(cmd);
  /* The film, as the demo reduces it: the sample take timed by the strobe
   * clip, digitized (with the overlay sample), the rods' calibration (a
   * 1 s clip), smoothed with the rods' sigma, validated. */
  rc |= kip_test_run("kip-ingest data/kipup.take.avi --strobe-hz 13.44 "
                     "--calibration data/strobe.calib.avi -o "
                     "%s/kipup.take.json",
                     dir);
  rc |= kip_test_run("kip-digitize %s/kipup.take.json --overlay-png "
                     "%s/kipup.overlay.png -o %s/kipup.angles.sto",
                     dir, dir, dir);
  rc |= kip_test_run("kip-synth --rods 10,-35,60,-80 --duration 1 --scene "
                     "data/scene.ini -o %s/rods.avi 2>/dev/null",
                     dir);
  rc |= kip_test_run("kip-ingest %s/rods.avi --strobe-hz 13.44 -o "
                     "%s/rods.json",
                     dir, dir);
  rc |= kip_test_run("kip-digitize calibrate %s/rods.json --rods "
                     "10,-35,60,-80 -o %s/rods.calib.ini >/dev/null",
                     dir, dir);
  rc |= kip_test_run("kip-smooth %s/kipup.angles.sto --columns phi,theta,psi "
                     "--calibration %s/rods.calib.ini -o %s/kipup.smoothed.sto",
                     dir, dir, dir);
  rc |= kip_test_run("kip-validate %s/kipup.smoothed.sto --restart "
                     "0.6,1.2,1.8 -o %s/kipup.film.validate.sto",
                     dir, dir);
  /* The swing's take (Figure 6), timed by its own flashes, by the same
   * rules. */
  rc |= kip_test_run("kip-ingest data/swing.take.avi --strobe-hz 13.44 -o "
                     "%s/swing.take.json",
                     dir);
  rc |= kip_test_run("kip-digitize %s/swing.take.json -o %s/swing.angles.sto",
                     dir, dir);
  rc |= kip_test_run("kip-smooth %s/swing.angles.sto --columns phi,theta,psi "
                     "--calibration %s/rods.calib.ini -o %s/swing.smoothed.sto",
                     dir, dir, dir);
  rc |= kip_test_run("kip-validate %s/swing.smoothed.sto -o "
                     "%s/swing.film.validate.sto",
                     dir, dir);
  rc |= kip_test_run("kip-validate torques %s/kipup.smoothed.sto -o "
                     "%s/kipup.film.torques.sto",
                     dir, dir);
  return rc;
}

/* The report's pages after the title page, in order; the overlay page is
 * a photograph, checked for an image rather than for sparse ink; the
 * appendix (each figure's inputs and commands) closes it. */
static const char *const page_ids[] = {
    "overlay", "fig05",  "fig06",       "fig07", "fig08",   "fig10", "fig12",
    "fig13",   "fig14",  "fig15",       "fig16", "fig17",   "fig18", "stops",
    "beyond",  "sticks", "convergence", "model", "torques", "power", "com",
    "chrono",  "table1", "summary",     "errors"};
enum { NPAGES = 1 + sizeof page_ids / sizeof page_ids[0] };

static int read_pgm(const char *path, int *w, int *h, unsigned char **px) {
  FILE *fp = fopen(path, "rb");
  if (!fp)
    return -1;
  int maxv;
  if (fscanf(fp, "P5 %d %d %d", w, h, &maxv) != 3 || maxv != 255) {
    fclose(fp);
    return -1;
  }
  fgetc(fp);
  *px = malloc((size_t)*w * *h);
  size_t got = fread(*px, 1, (size_t)*w * *h, fp);
  fclose(fp);
  return got == (size_t)*w * *h ? 0 : -1;
}

static int count_pages(void) {
  char cmd[1200], line[256];
  snprintf(cmd, sizeof cmd, "pdfinfo %s 2>/dev/null", pdf);
  FILE *fp = popen(cmd, "r");
  int pages = -1;
  while (fp && fgets(line, sizeof line, fp))
    if (!strncmp(line, "Pages:", 6))
      pages = atoi(line + 6);
  if (fp)
    pclose(fp);
  return pages;
}

/* Each figure page, rendered by poppler, has ink in its plot area (the
 * region the figures draw into, below the title), not just a frame. */
static void test_pages_have_content(void) {
  CHECK(make_inputs() == 0, "inputs");
  CHECK(kip_test_run("kip-report --dir %s -o %s --png-dir %s", dir, pdf,
                     pngs) == 0,
        "report");
  int pages = count_pages();
  printf("  %d pages\n", pages);
  /* then the appendix: each figure's inputs and commands, a page or a few */
  /* (its length follows the paths' and the commands': a deep KIP_TMP
   * takes more lines) */
  CHECK(pages >= NPAGES + 1 && pages <= NPAGES + 8,
        "title page + %d figures + the appendix, got %d pages", NPAGES - 1,
        pages);
  char cmd[1400];
  snprintf(cmd, sizeof cmd, "pdftoppm -r 40 -gray %s %s/page", pdf, dir);
  CHECK(system(cmd) == 0, "pdftoppm");
  for (int p = 2; p <= pages && p <= NPAGES; p++) {
    char path[700];
    /* pdftoppm pads page numbers to the width of the page count. */
    snprintf(path, sizeof path, "%s/page-%0*d.pgm", dir, pages >= 10 ? 2 : 1,
             p);
    int w, h;
    unsigned char *px;
    if (read_pgm(path, &w, &h, &px)) {
      CHECK(0, "cannot read %s", path);
      continue;
    }
    /* Inside the plot frame (12 %..56 % of the page height, 18 %..88 % of
     * its width): an empty panel has no ink there at all. */
    long dark = 0, total = 0;
    double sum = 0, sum2 = 0;
    for (int y = h * 12 / 100; y < h * 56 / 100; y++)
      for (int x = w * 18 / 100; x < w * 88 / 100; x++, total++) {
        dark += px[y * w + x] < 160;
        sum += px[y * w + x];
        sum2 += (double)px[y * w + x] * px[y * w + x];
      }
    free(px);
    double frac = (double)dark / total, mean = sum / total;
    double sd = sqrt(fmax(0, sum2 / total - mean * mean));
    const char *id = p - 2 < NPAGES - 1 ? page_ids[p - 2] : "appendix";
    printf("  page %d (%s): %.1f %% of the plot area inked, grey sd %.0f\n", p,
           id, 100 * frac, sd);
    if (!strcmp(id, "overlay"))
      /* The frames: mid-grey with dark bodies and white tapes. */
      CHECK(frac > 0.3 && sd > 10,
            "page %d (%s): no picture (ink %.3f, sd "
            "%.1f)",
            p, id, frac, sd);
    else if (!strcmp(id, "appendix"))
      /* Text, as much as the figures' inputs need: the last page may hold
       * a line or two. */
      CHECK(frac > 0 && frac < 0.6, "page %d (%s) ink %.3f", p, id, frac);
    else
      CHECK(frac > 0.005 && frac < 0.6, "page %d (%s) ink %.3f", p, id, frac);
  }
}

/* Captions name the files the figures were drawn from. */
static void test_captions_name_inputs(void) {
  char cmd[1400], txt[700];
  snprintf(txt, sizeof txt, "%s/report.txt", dir);
  snprintf(cmd, sizeof cmd, "pdftotext -layout %s %s", pdf, txt);
  CHECK(system(cmd) == 0, "pdftotext");
  FILE *fp = fopen(txt, "r");
  static char text[1 << 20];
  size_t n = fp ? fread(text, 1, sizeof text - 1, fp) : 0;
  text[n] = '\0';
  if (fp)
    fclose(fp);
  /* Runs of blanks and line ends as one space: a phrase may wrap; and
   * none where a line ends in a hyphen, where Pango breaks a long option
   * ("--overlay-" / "png") or path. */
  size_t w = 0;
  for (size_t r = 0; r < n; r++) {
    int blank = text[r] == ' ' || text[r] == '\n' || text[r] == '\t';
    if (!blank) {
      text[w++] = text[r];
      continue;
    }
    size_t e = r;
    int newline = 0;
    for (; e < n && (text[e] == ' ' || text[e] == '\n' || text[e] == '\t'); e++)
      newline |= text[e] == '\n';
    if (!(newline && w > 0 && text[w - 1] == '-') && w > 0)
      text[w++] = ' ';
    r = e - 1;
  }
  text[w] = '\0';
  const char *names[] = {
      "swing.validate.sto", "kipup.restarts.validate.sto", "kipup.validate.sto",
      "limits.ini", "quasi.example.2.005.sto", "data/kipup.sto",
      "mintime.sd2.sto", "mintime.sd3.sto", "mintime.sd3.history.sto",
      "mintime.direct.sto", "mintime.direct.history.sto", "kipup.angles.sto",
      "kipup.smoothed.sto", "kipup.overlay.png", "sd2.example.sto",
      "sd2.example.history.sto", "mintime.sd2.initial.sto",
      "mintime.sd2.feasible.sto", "kipup.take.json", "rods.calib.ini",
      "data/kipup.take.truth.sto", "kipup.film.validate.sto",
      "swing.film.validate.sto", "swing.angles.sto",
      /* the options that made them (command= lines) */
      "--calibration", "--problem example", "--overlay-png"};
  for (size_t k = 0; k < sizeof names / sizeof names[0]; k++)
    CHECK(strstr(text, names[k]) != NULL, "no caption names %s", names[k]);
  /* The title page's headline figures. */
  const char *head[] = {"Frame rate:",
                        "frames/s",
                        "Digitizing sigma:",
                        "Validation RMS:",
                        "against 2.16 s, the thesis subject",
                        "Table of errors per stage"};
  for (size_t k = 0; k < sizeof head / sizeof head[0]; k++)
    CHECK(strstr(text, head[k]) != NULL, "the report has no '%s'", head[k]);
}

/* kip-digitize --overlay-png: a 2 x 2 sheet of frames (each 1.5 times the
 * take's 320 x 240, 1 px gutters), for the report; a name not ending in
 * .png is a usage error. */
static void test_overlay_png(void) {
  char path[700];
  snprintf(path, sizeof path, "%s/kipup.overlay.png", dir);
  FILE *fp = fopen(path, "rb");
  unsigned char hdr[24] = {0};
  size_t got = fp ? fread(hdr, 1, sizeof hdr, fp) : 0;
  if (fp)
    fclose(fp);
  CHECK(got == 24 && !memcmp(hdr + 1, "PNG", 3), "%s is not a PNG", path);
  unsigned w = (unsigned)hdr[16] << 24 | hdr[17] << 16 | hdr[18] << 8 | hdr[19];
  unsigned h = (unsigned)hdr[20] << 24 | hdr[21] << 16 | hdr[22] << 8 | hdr[23];
  CHECK(w == 2 * 480 + 1 && h == 2 * 360 + 1, "sheet %ux%u", w, h);
  int rc = kip_test_run("kip-digitize %s/kipup.take.json --overlay-png "
                        "%s/x.pdf -o %s/x.sto 2>/dev/null",
                        dir, dir, dir);
  CHECK(rc == 2, "--overlay-png x.pdf: exit %d", rc);
}

static int same_file(const char *a, const char *b) {
  char cmd[1400];
  snprintf(cmd, sizeof cmd, "cmp -s %s %s", a, b);
  return system(cmd) == 0;
}

/* Change the swing's computed phi: Figure 6 changes, Figure 8 does not;
 * the same inputs give the same bytes. */
static void test_figures_follow_inputs(void) {
  char again[700], a6[720], b6[720], a8[720], b8[720], path[720];
  snprintf(again, sizeof again, "%s/png2", dir);
  CHECK(kip_test_run("kip-report --dir %s -o %s/again.pdf --png-dir %s", dir,
                     dir, again) == 0,
        "rerun");
  snprintf(a6, sizeof a6, "%s/fig06.png", pngs);
  snprintf(b6, sizeof b6, "%s/fig06.png", again);
  snprintf(a8, sizeof a8, "%s/fig08.png", pngs);
  snprintf(b8, sizeof b8, "%s/fig08.png", again);
  CHECK(same_file(a6, b6) && same_file(a8, b8), "deterministic PNGs");
  snprintf(path, sizeof path, "%s/again.pdf", dir);
  CHECK(same_file(pdf, path), "deterministic PDF");
  snprintf(path, sizeof path, "%s/swing.validate.sto", dir);
  kip_sto s;
  CHECK(kip_sto_read(path, &s) == 0, "%s", kip_error_message());
  int j = kip_sto_col(&s, "phi_c1");
  for (size_t i = 0; i < s.nrows; i++)
    s.data[i * s.ncols + j] *= 1.5;
  CHECK(kip_sto_write(path, &s) == 0, "write");
  kip_sto_free(&s);
  CHECK(kip_test_run("kip-report --dir %s -o %s/again.pdf --png-dir %s", dir,
                     dir, again) == 0,
        "rerun");
  CHECK(!same_file(a6, b6), "Figure 6 did not change with its input");
  CHECK(same_file(a8, b8), "Figure 8 changed although its input did not");

  /* One theta value of the smoothed film (the test's own copy), 20 deg
   * off: Figure 5 changes, Figure 6 does not. */
  char a5[720], b5[720];
  snprintf(a5, sizeof a5, "%s/fig05.png", pngs);
  snprintf(b5, sizeof b5, "%s/fig05.png", again);
  CHECK(same_file(a5, b5), "Figure 5 changed although its input did not");
  snprintf(path, sizeof path, "%s/kipup.smoothed.sto", dir);
  CHECK(kip_sto_read(path, &s) == 0, "%s", kip_error_message());
  j = kip_sto_col(&s, "theta");
  CHECK(j > 0 && s.nrows > 40, "theta column");
  s.data[40 * s.ncols + j] += 20 * M_PI / 180;
  CHECK(kip_sto_write(path, &s) == 0, "write");
  kip_sto_free(&s);
  char a6b[720], cp[3000];
  snprintf(a6b, sizeof a6b, "%s/fig06.b.png", dir);
  snprintf(cp, sizeof cp, "cp %s %s", b6, a6b);
  CHECK(system(cp) == 0, "cp");
  CHECK(kip_test_run("kip-report --dir %s -o %s/again.pdf --png-dir %s", dir,
                     dir, again) == 0,
        "rerun");
  CHECK(!same_file(a5, b5), "Figure 5 did not change with its input");
  CHECK(same_file(a6b, b6), "Figure 6 changed although its input did not");

  /* Figures 13 and 14 share the drawing code but not their data: scale the
   * starting guess's shoulder torque, and only Figure 13 changes. */
  char a13[720], b13[720], a14[720], b14[720];
  snprintf(a13, sizeof a13, "%s/fig13.png", dir);
  snprintf(b13, sizeof b13, "%s/fig13.png", again);
  snprintf(a14, sizeof a14, "%s/fig14.png", dir);
  snprintf(b14, sizeof b14, "%s/fig14.png", again);
  snprintf(cp, sizeof cp, "cp %s %s && cp %s %s", b13, a13, b14, a14);
  CHECK(system(cp) == 0, "cp");
  snprintf(path, sizeof path, "%s/mintime.sd2.initial.sto", dir);
  CHECK(kip_sto_read(path, &s) == 0, "%s", kip_error_message());
  j = kip_sto_col(&s, "u1");
  for (size_t i = 0; j > 0 && i < s.nrows; i++)
    s.data[i * s.ncols + j] *= 0.5;
  CHECK(kip_sto_write(path, &s) == 0, "write");
  kip_sto_free(&s);
  CHECK(kip_test_run("kip-report --dir %s -o %s/again.pdf --png-dir %s", dir,
                     dir, again) == 0,
        "rerun");
  CHECK(!same_file(a13, b13), "Figure 13 did not change with its input");
  CHECK(same_file(a14, b14), "Figure 14 changed although its input did not");
}

/* Run the report with one input moved away (or replaced by text): exit 1,
 * one line naming the figure and the file; then put it back. */
static void expect_missing(const char *file, const char *replacement,
                           const char *figure) {
  char path[700], keep[720], err[700], out[700], line[1024] = "";
  snprintf(path, sizeof path, "%s/%s", dir, file);
  snprintf(keep, sizeof keep, "%s.keep", path);
  snprintf(err, sizeof err, "%s/err", dir);
  snprintf(out, sizeof out, "%s/missing.pdf", dir);
  unlink(out);
  CHECK(rename(path, keep) == 0, "rename %s", path);
  if (replacement)
    kip_test_write_file(path, replacement);
  int rc = kip_test_run("kip-report --dir %s -o %s 2>%s", dir, out, err);
  FILE *fp = fopen(err, "r");
  if (fp) {
    if (!fgets(line, sizeof line, fp))
      line[0] = '\0';
    fclose(fp);
  }
  printf("  %s", line);
  CHECK(rc == 1, "%s: exit %d", file, rc);
  CHECK(strstr(line, figure) && strstr(line, path), "%s: message '%s'", file,
        line);
  CHECK(access(out, F_OK) != 0, "%s: a report was written", file);
  CHECK(rename(keep, path) == 0, "restore %s", path);
}

/* Every new figure's inputs: missing or malformed, the message names the
 * figure that needed the file. */
static void test_missing_inputs(void) {
  expect_missing("kipup.overlay.png", NULL, "the digitizing overlay page");
  expect_missing("kipup.overlay.png", "not a png\n",
                 "the digitizing overlay page");
  expect_missing("kipup.smoothed.sto", NULL, "Figure 5");
  expect_missing("quasi.example.2.25.initial.sto", NULL, "Figure 10");
  expect_missing("quasi.example.2.25.history.sto", NULL, "Figure 10");
  expect_missing("sd2.example.history.sto", NULL, "Figure 12");
  expect_missing("mintime.sd2.initial.sto", NULL, "Figure 13");
  expect_missing("mintime.sd2.feasible.sto", NULL, "Figure 14");
  expect_missing("kipup.take.json", "{\"format\": 1,}\n",
                 "the table of errors");
  expect_missing("rods.calib.ini", "[digitize]\nangle_sd = 1\n",
                 "the table of errors");
  expect_missing("kipup.film.validate.sto", NULL, "Figure 7");
  expect_missing("swing.film.validate.sto", NULL, "Figure 6");
  expect_missing("swing.angles.sto", NULL, "Figure 6");
}

/* A missing or malformed input: one line naming the file and the figure,
 * exit 1, no report written (nor the previous one destroyed). */
static void test_bad_input(void) {
  char path[700], err[700], line[1024] = "";
  snprintf(path, sizeof path, "%s/kipup.restarts.validate.sto", dir);
  snprintf(err, sizeof err, "%s/err", dir);
  FILE *fp = fopen(path, "w");
  fputs("validate\nversion=1\nnRows=1\nnColumns=2\nendheader\ntime\tphi\n"
        "0\tabc\n",
        fp);
  fclose(fp);
  char out[700];
  snprintf(out, sizeof out, "%s/bad.pdf", dir);
  kip_test_write_file(out, "previous");
  int rc = kip_test_run("kip-report --dir %s -o %s 2>%s", dir, out, err);
  fp = fopen(err, "r");
  if (fp) {
    if (!fgets(line, sizeof line, fp))
      line[0] = '\0';
    fclose(fp);
  }
  printf("  %s", line);
  CHECK(rc == 1, "exit %d", rc);
  CHECK(strstr(line, "Figure 7") &&
            strstr(line, "kipup.restarts.validate.sto:7"),
        "message '%s'", line);
  fp = fopen(out, "r");
  char prev[16] = "";
  if (fp) {
    if (!fgets(prev, sizeof prev, fp))
      prev[0] = '\0';
    fclose(fp);
  }
  CHECK(!strcmp(prev, "previous"), "previous report overwritten");
  unlink(path);
  rc = kip_test_run("kip-report --dir %s -o %s 2>%s", dir, out, err);
  CHECK(rc == 1, "missing input: exit %d", rc);
}

/* Entries of d whose name starts with '.', other than . and .. */
static int hidden_entries(const char *d) {
  DIR *dp = opendir(d);
  int n = 0;
  for (struct dirent *e; dp && (e = readdir(dp));)
    if (e->d_name[0] == '.' && strcmp(e->d_name, ".") &&
        strcmp(e->d_name, ".."))
      n++;
  if (dp)
    closedir(dp);
  return n;
}

/* The PDF and the PNGs commit together: when one PNG cannot be put in place
 * (a directory where it goes), the PDF and the PNGs already renamed get
 * their previous versions back. */
static void test_outputs_commit_together(void) {
  char out[700], png[700], fig05[760], blocker[760], inside[800], err[700];
  snprintf(out, sizeof out, "%s/pair.pdf", dir);
  snprintf(png, sizeof png, "%s/pair-png", dir);
  snprintf(fig05, sizeof fig05, "%s/fig05.png", png);
  snprintf(blocker, sizeof blocker, "%s/fig12.png", png);
  snprintf(inside, sizeof inside, "%s/x", blocker);
  snprintf(err, sizeof err, "%s/pair.err", dir);
  mkdir(png, 0777);
  mkdir(blocker, 0777);
  kip_test_write_file(inside, "x");
  kip_test_write_file(out, "previous");
  kip_test_write_file(fig05, "previous");
  int rc = kip_test_run("kip-report --dir %s -o %s --png-dir %s 2>%s", dir, out,
                        png, err);
  char line[1024] = "", prev[16] = "", prev_png[16] = "";
  FILE *fp = fopen(err, "r");
  if (fp) {
    if (!fgets(line, sizeof line, fp))
      line[0] = '\0';
    fclose(fp);
  }
  CHECK(rc == 1, "exit %d", rc);
  CHECK(strstr(line, "fig12.png: cannot replace: Is a directory"), "'%s'",
        line);
  if ((fp = fopen(out, "r"))) {
    if (!fgets(prev, sizeof prev, fp))
      prev[0] = '\0';
    fclose(fp);
  }
  if ((fp = fopen(fig05, "r"))) {
    if (!fgets(prev_png, sizeof prev_png, fp))
      prev_png[0] = '\0';
    fclose(fp);
  }
  CHECK(!strcmp(prev, "previous"), "the PDF was replaced without its PNGs");
  CHECK(!strcmp(prev_png, "previous"), "fig05.png was replaced alone");
  CHECK(hidden_entries(dir) == 0 && hidden_entries(png) == 0,
        "temporaries or kept versions left beside the report");
  unlink(inside);
  rmdir(blocker);
}

int main(void) {
  KIP_RUN(test_pages_have_content);
  KIP_RUN(test_outputs_commit_together);
  KIP_RUN(test_captions_name_inputs);
  KIP_RUN(test_overlay_png);
  KIP_RUN(test_figures_follow_inputs);
  KIP_RUN(test_missing_inputs);
  KIP_RUN(test_bad_input);
  KIP_TEST_EXIT();
}

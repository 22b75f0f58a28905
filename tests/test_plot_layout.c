/* kip_plot's layout, checked from what it records (kip_plot_layout) by
 * this file's own geometry: panels of seeded synthetic data of several
 * shapes (data in every corner, dense noise, a wide band, bang-bang steps,
 * reference lines, a stacked pair sharing its time axis).  No data segment,
 * point or band piece lies under a legend (each segment sampled every
 * 0.2 pt, each band piece on a 0.5 pt grid, against the legend's box);
 * every data point lies strictly inside its frame; no two text boxes
 * overlap; stacked panels share the tick step; the axes end near the
 * data; the text log gets plain text; the checker itself finds faults
 * planted in a layout. */
#include "kip_plot.h"
#include "kip_plot_rec.h"
#include "kip_test.h"

#include <cairo-pdf.h>

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

enum { NMAX = 4000 };

/* A small seeded generator (xorshift64*), uniform in [0, 1). */
static uint64_t rng_state;
static double uniform(void) {
  rng_state ^= rng_state >> 12;
  rng_state ^= rng_state << 25;
  rng_state ^= rng_state >> 27;
  return (double)((rng_state * 2685821657736338717ULL) >> 11) /
         9007199254740992.0;
}

static kip_range range_of(const double *v, size_t n) {
  kip_range r;
  kip_range_init(&r);
  kip_range_add(&r, v, n);
  return r;
}

/* ---- the independent checks ---------------------------------------------- */

static int in_rect(kip_plot_rect r, double x, double y, double d) {
  return x > r.x0 - d && x < r.x1 + d && y > r.y0 - d && y < r.y1 + d;
}

/* Whether primitive p has any sample under box: segments every 0.2 pt
 * (within their half width), band pieces on a 0.5 pt grid. */
static int prim_under(const kip_plot_prim *p, kip_plot_rect box) {
  if (p->kind == KIP_PRIM_BAND) {
    for (double x = fmin(p->x0, p->x1); x <= fmax(p->x0, p->x1); x += 0.5) {
      double a = p->x1 == p->x0 ? 0 : (x - p->x0) / (p->x1 - p->x0);
      double top = p->y0 + a * (p->y1 - p->y0),
             bot = p->b0 + a * (p->b1 - p->b0);
      for (double y = fmin(top, bot); y <= fmax(top, bot); y += 0.5)
        if (in_rect(box, x, y, 0))
          return 1;
    }
    return 0;
  }
  double len = hypot(p->x1 - p->x0, p->y1 - p->y0);
  int n = (int)(len / 0.2) + 1;
  for (int k = 0; k <= n; k++) {
    double a = (double)k / n;
    if (in_rect(box, p->x0 + a * (p->x1 - p->x0), p->y0 + a * (p->y1 - p->y0),
                p->r))
      return 1;
  }
  return 0;
}

static int legends_clear(const kip_plot_layout *l) {
  int bad = 0;
  for (int k = 0; k < l->npanels; k++)
    for (size_t j = 0; l->panel[k].has_legend && j < l->nprims; j++)
      if (l->prim[j].panel == k &&
          prim_under(&l->prim[j], l->panel[k].legend)) {
        const kip_plot_prim *p = &l->prim[j];
        printf("  legend of panel %d over a kind-%d primitive (%.1f,%.1f)-"
               "(%.1f,%.1f)\n",
               k, p->kind, p->x0, p->y0, p->x1, p->y1);
        bad++;
        break;
      }
  return bad == 0;
}

static int data_inside(const kip_plot_layout *l) {
  int bad = 0;
  for (size_t j = 0; j < l->nprims; j++) {
    const kip_plot_prim *p = &l->prim[j];
    if (p->kind == KIP_PRIM_REFERENCE)
      continue;
    kip_plot_rect f = l->panel[p->panel].frame;
    int ok = in_rect(f, p->x0, p->y0, 0) && in_rect(f, p->x1, p->y1, 0);
    if (p->kind == KIP_PRIM_BAND)
      ok = ok && in_rect(f, p->x0, p->b0, 0) && in_rect(f, p->x1, p->b1, 0);
    if (!ok && !bad++)
      printf("  a kind-%d primitive at (%.2f,%.2f) outside [%.2f %.2f %.2f "
             "%.2f]\n",
             p->kind, p->x0, p->y0, f.x0, f.y0, f.x1, f.y1);
  }
  return bad == 0;
}

static int texts_apart(const kip_plot_layout *l) {
  int bad = 0;
  for (size_t a = 0; a < l->ntexts; a++)
    for (size_t b = a + 1; b < l->ntexts; b++) {
      kip_plot_rect s = l->text[a].box, t = l->text[b].box;
      if (s.x0 < t.x1 && t.x0 < s.x1 && s.y0 < t.y1 && t.y0 < s.y1 && !bad++)
        printf("  %s '%s' over %s '%s'\n", l->text[a].role, l->text[a].text,
               l->text[b].role, l->text[b].text);
    }
  return bad == 0;
}

static int count_role(const kip_plot_layout *l, const char *role) {
  int n = 0;
  for (size_t k = 0; k < l->ntexts; k++)
    n += !strcmp(l->text[k].role, role);
  return n;
}

/* ---- drawing ------------------------------------------------------------- */

typedef void (*panel_fn)(cairo_t *cr);

/* fn drawn on a US-letter recording surface with the layout recorded. */
static void record(panel_fn fn, kip_plot_layout *l) {
  cairo_rectangle_t extent = {0, 0, 612, 792};
  cairo_surface_t *s =
      cairo_recording_surface_create(CAIRO_CONTENT_COLOR, &extent);
  cairo_t *cr = cairo_create(s);
  kip_plot_layout_reset(l);
  kip_plot_record_layout(s, l);
  fn(cr);
  kip_plot_record_layout(NULL, NULL);
  cairo_destroy(cr);
  cairo_surface_destroy(s);
}

static double xs[NMAX], ys[NMAX], lo[NMAX], hi[NMAX];

/* Points in every corner and the middle of every edge, joined by lines
 * along the frame: no place inside is free. */
static void draw_corners(cairo_t *cr) {
  size_t n = 0;
  for (int i = 0; i <= 40; i++) {
    double a = i / 40.0;
    xs[n] = a, ys[n++] = 0;
    xs[n] = a, ys[n++] = 1;
    xs[n] = 0, ys[n++] = a;
    xs[n] = 1, ys[n++] = a;
    xs[n] = a, ys[n++] = 0.5;
    xs[n] = 0.5, ys[n++] = a;
  }
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 200, range_of(xs, n), range_of(ys, n),
                 1, "time (s)", "&#952; (°)", "Every corner");
  kip_axes_points(&ax, xs, ys, n, kip_style_series(0), "points");
  double bx[5] = {0, 1, 1, 0, 0}, by[5] = {0, 0, 1, 1, 0};
  kip_axes_line(&ax, bx, by, 5, kip_style_series(1), "ψ<sub>1</sub>, border");
  kip_axes_end(&ax);
}

/* Dense seeded noise over the whole panel, as points and a line. */
static void draw_noise(cairo_t *cr) {
  rng_state = 0x9e3779b97f4a7c15ULL;
  size_t n = 3000;
  for (size_t i = 0; i < n; i++)
    xs[i] = (double)i / n * 2.06, ys[i] = 2 * uniform() - 1;
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 220, range_of(xs, n), range_of(ys, n),
                 1, "time (s)", "noise", "Dense noise");
  kip_axes_line(&ax, xs, ys, n, kip_style_series(3), "noise");
  kip_axes_points(&ax, xs, ys, 400, kip_style_series(0), "first 400");
  kip_axes_end(&ax);
}

/* A wide band with a curve in it, the band reaching both vertical ends. */
static void draw_band(cairo_t *cr) {
  size_t n = 500;
  kip_range yr;
  kip_range_init(&yr);
  for (size_t i = 0; i < n; i++) {
    xs[i] = 3.0 * i / (n - 1);
    ys[i] = sin(2 * xs[i]);
    lo[i] = ys[i] - 0.6, hi[i] = ys[i] + 0.6;
  }
  kip_range_add(&yr, lo, n);
  kip_range_add(&yr, hi, n);
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 180, range_of(xs, n), yr, 1,
                 "time (s)", "angle (deg)", "A band");
  kip_axes_band(&ax, xs, lo, hi, n, kip_style_band(1), "±1 sd");
  kip_axes_line(&ax, xs, ys, n, kip_style_series(1), "smoothed");
  kip_axes_end(&ax);
}

/* Bang-bang steps: few samples, long vertical segments between them, so
 * only a test of the segments (not of the samples) sees them cross. */
static void draw_steps(cairo_t *cr) {
  double t[8] = {0, 0.5, 0.5, 1.0, 1.0, 1.5, 1.5, 2.0};
  double u[8] = {1, 1, -1, -1, 1, 1, -1, -1};
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 160, range_of(t, 8), range_of(u, 8), 1,
                 "time (s)", "u", "Steps");
  kip_axes_line(&ax, t, u, 8, kip_style_series(0), "bang-bang control u");
  kip_axes_end(&ax);
}

/* Reference lines with labels: in the legend, and not under it. */
static void draw_references(cairo_t *cr) {
  size_t n = 200;
  for (size_t i = 0; i < n; i++)
    xs[i] = 2.0 * i / (n - 1), ys[i] = xs[i] * xs[i];
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 200, range_of(xs, n), range_of(ys, n),
                 1, "time (s)", "torque (ft-lb)", "References");
  kip_axes_line(&ax, xs, ys, n, kip_style_series(0), "torque");
  kip_axes_hline(&ax, 3.9, kip_style_reference(0), "upper limit");
  kip_axes_hline(&ax, 0.1, kip_style_reference(1), "lower limit");
  kip_axes_vline(&ax, 1.0, kip_style_reference(-1), "switch");
  kip_axes_vline(&ax, 1.9, kip_style_reference(2), "stop");
  kip_axes_end(&ax);
}

/* Two stacked panels sharing the time axis: different data spans, one
 * range and one tick step. */
static void draw_stacked(cairo_t *cr) {
  size_t n = 300;
  for (size_t i = 0; i < n; i++)
    xs[i] = 2.06 * i / (n - 1), ys[i] = 100 * sin(3 * xs[i]);
  double t2[2] = {0.3, 1.2}, v2[2] = {-0.004, 0.003};
  kip_range t = range_of(xs, n);
  kip_range_add(&t, t2, 2);
  kip_axes_shared sh = kip_axes_share(t, 400, KIP_SHARE_X);
  kip_axes ax;
  kip_axes_begin_shared(&ax, cr, 100, 100, 400, 150, &sh, NULL, t,
                        range_of(ys, n), NULL, "phi (deg)", "Upper");
  kip_axes_line(&ax, xs, ys, n, kip_style_series(0), "phi");
  kip_axes_end(&ax);
  kip_axes_begin_shared(&ax, cr, 100, 295, 400, 100, &sh, NULL, t,
                        range_of(v2, 2), "time (s)", "error (rad)", "Lower");
  kip_axes_line(&ax, t2, v2, 2, kip_style_series(1), "error");
  kip_axes_end(&ax);
}

static void check_panel(panel_fn fn, const char *what) {
  kip_plot_layout l = {0};
  record(fn, &l);
  CHECK(l.npanels >= 1 && l.nprims > 0 && !l.oom, "%s: nothing recorded", what);
  for (int k = 0; k < l.npanels; k++)
    CHECK(l.panel[k].has_legend, "%s: panel %d has no legend", what, k);
  CHECK(legends_clear(&l), "%s: a legend covers data", what);
  CHECK(data_inside(&l), "%s: data on or outside the frame", what);
  CHECK(texts_apart(&l), "%s: two texts overlap", what);
  CHECK(count_role(&l, "tick") >= 4, "%s: %d ticks", what,
        count_role(&l, "tick"));
  /* the library's own checker agrees */
  int n = kip_plot_layout_check(
      &l, KIP_CHECK_LEGENDS | KIP_CHECK_TEXTS | KIP_CHECK_INSIDE, NULL, NULL);
  CHECK(n == 0, "%s: kip_plot_layout_check finds %d faults", what, n);
  kip_plot_layout_free(&l);
}

static void test_corners(void) {
  check_panel(draw_corners, "corners");
}
static void test_noise(void) {
  check_panel(draw_noise, "noise");
}
static void test_band(void) {
  check_panel(draw_band, "band");
}
static void test_steps(void) {
  check_panel(draw_steps, "steps");
}

static void test_references(void) {
  check_panel(draw_references, "references");
  kip_plot_layout l = {0};
  record(draw_references, &l);
  int refs = 0;
  for (size_t j = 0; j < l.nprims; j++)
    refs += l.prim[j].kind == KIP_PRIM_REFERENCE;
  CHECK(refs == 4, "%d reference lines recorded", refs);
  kip_plot_layout_free(&l);
  /* each reference line's label is a legend entry */
  cairo_surface_t *s =
      cairo_recording_surface_create(CAIRO_CONTENT_COLOR, NULL);
  cairo_t *cr = cairo_create(s);
  kip_axes ax;
  kip_range r = {0, 1};
  kip_axes_begin(&ax, cr, 100, 100, 300, 200, r, r, 1, NULL, NULL, NULL);
  kip_axes_hline(&ax, 0.5, kip_style_reference(0), "limit");
  kip_axes_vline(&ax, 0.5, kip_style_reference(1), "stop");
  CHECK(ax.nlegend == 2 && !strcmp(ax.legend_text[1], "stop"),
        "%d legend entries", ax.nlegend);
  kip_axes_end(&ax);
  cairo_destroy(cr);
  cairo_surface_destroy(s);
  /* dark enough to see: no channel above 0.7 */
  for (int k = -1; k < 6; k++) {
    kip_style st = kip_style_reference(k);
    CHECK(st.r <= 0.7 && st.g <= 0.7 && st.b <= 0.7 && st.ndash > 0,
          "reference style %d: %.2f %.2f %.2f", k, st.r, st.g, st.b);
  }
}

static void test_stacked_share(void) {
  check_panel(draw_stacked, "stacked");
  kip_plot_layout l = {0};
  record(draw_stacked, &l);
  CHECK(l.npanels == 2, "%d panels", l.npanels);
  if (l.npanels == 2) {
    CHECK(l.panel[0].xstep == l.panel[1].xstep, "x steps %g, %g",
          l.panel[0].xstep, l.panel[1].xstep);
    /* the tick labels stand at the same x in both panels */
    double c[2][32];
    int n[2] = {0, 0};
    for (size_t k = 0; k < l.ntexts; k++) {
      const kip_plot_textbox *t = &l.text[k];
      int p = t->panel;
      /* the x ticks: below the frame */
      if (!strcmp(t->role, "tick") && p >= 0 && p < 2 &&
          t->box.y0 > l.panel[p].frame.y1 && n[p] < 32)
        c[p][n[p]++] = 0.5 * (t->box.x0 + t->box.x1);
    }
    CHECK(n[0] == n[1] && n[0] >= 3, "x ticks %d and %d", n[0], n[1]);
    for (int k = 0; k < n[0] && k < n[1]; k++)
      CHECK(fabs(c[0][k] - c[1][k]) < 0.5, "tick %d at %.1f and %.1f", k,
            c[0][k], c[1][k]);
  }
  kip_plot_layout_free(&l);
}

/* Data to 2.06 s: the axis ends past it, but not a whole step (2.5 s). */
static void test_axis_end_near_data(void) {
  cairo_surface_t *s =
      cairo_recording_surface_create(CAIRO_CONTENT_COLOR, NULL);
  cairo_t *cr = cairo_create(s);
  kip_range xr = {0, 2.06}, yr = {-3, 17};
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 200, xr, yr, 1, NULL, NULL, NULL);
  CHECK(ax.xmax > 2.06 && ax.xmax <= 2.06 + 0.1 * 2.06, "x to %g", ax.xmax);
  CHECK(ax.xmin < 0 && ax.xmin >= -0.1 * 2.06, "x from %g", ax.xmin);
  CHECK(ax.ymax > 17 && ax.ymax <= 17 + 0.1 * 20, "y to %g", ax.ymax);
  CHECK(ax.ymin < -3 && ax.ymin >= -3 - 0.1 * 20, "y from %g", ax.ymin);
  kip_axes_end(&ax);
  cairo_destroy(cr);
  cairo_surface_destroy(s);
}

typedef struct logged {
  char text[8][128];
  int n;
} logged;
static void log_fn(void *ctx, const char *role, const char *text) {
  logged *g = ctx;
  if (g->n < 8)
    snprintf(g->text[g->n++], sizeof g->text[0], "%s:%s", role, text);
}

/* Markup is drawn as such and logged plain; plain text with '<' and '&'
 * stays as it is; negative ticks get a true minus. */
static void test_text(void) {
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, 612, 792);
  cairo_t *cr = cairo_create(s);
  logged g = {0};
  kip_plot_log_text(s, log_fn, &g);
  kip_plot_layout l = {0};
  kip_plot_record_layout(s, &l);
  kip_range xr = {-2, 2}, yr = {-1, 1};
  kip_axes ax;
  kip_axes_begin(&ax, cr, 100, 100, 400, 200, xr, yr, 1, "t<sub>f</sub> (s)",
                 "|u| <= 1 & more", NULL);
  double x[2] = {-1.5, 1.5}, y[2] = {-0.5, 0.5};
  kip_axes_line(&ax, x, y, 2, kip_style_series(0), "φ, θ, ψ ± 1°");
  kip_axes_end(&ax);
  double h = kip_text_block(cr, 100, 400, 200, 10, 0, "one\ntwo");
  kip_plot_record_layout(NULL, NULL);
  kip_plot_log_text(NULL, NULL, NULL);
  CHECK(g.n == 4, "%d texts logged", g.n);
  CHECK(!strcmp(g.text[0], "xlabel:tf (s)"), "%s", g.text[0]);
  CHECK(!strcmp(g.text[1], "ylabel:|u| <= 1 & more"), "%s", g.text[1]);
  CHECK(!strcmp(g.text[2], "legend:φ, θ, ψ ± 1°"), "%s", g.text[2]);
  CHECK_CLOSE(h, 10 + 2 * 13, 1e-9);
  int minus = 0;
  for (size_t k = 0; k < l.ntexts; k++)
    minus += !strcmp(l.text[k].role, "tick") &&
             !strncmp(l.text[k].text, "\xe2\x88\x92", 3);
  CHECK(minus >= 2, "%d ticks with a minus sign", minus);
  /* something was inked where the legend is */
  cairo_surface_flush(s);
  kip_plot_rect lb = l.panel[0].legend;
  const unsigned char *d = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s), dark = 0;
  for (int yy = (int)lb.y0; yy < (int)lb.y1; yy++)
    for (int xx = (int)lb.x0; xx < (int)lb.x1; xx++)
      dark += d[yy * stride + 4 * xx + 1] < 128;
  CHECK(dark > 20, "%d dark pixels in the legend", dark);
  kip_plot_layout_free(&l);
  cairo_destroy(cr);
  cairo_surface_destroy(s);
}

/* The checker finds a planted legend over a segment, two overlapping
 * texts and a point on the frame. */
/* The figures' ASCII set in symbols, word by word: a column's name
 * (theta_sd) and a longer word (degrees) stay; text that is not markup is
 * escaped; tags are kept. */
static void test_typeset(void) {
  static const char *const cases[][2] = {
      {"theta (deg)", "θ (°)"},
      {"+-1 sd of phi", "±1 sd of φ"},
      {"0.12 deg RMS", "0.12° RMS"},
      {"deg/s^2", "°/s²"},
      {"t_f = 2 s", "t<sub>f</sub> = 2 s"},
      {"u1 and u2", "u<sub>1</sub> and u<sub>2</sub>"},
      {"I = 1.8 kg m^2", "I = 1.8 kg·m²"},
      {"theta_sd in degrees", "theta_sd in degrees"},
      {"psi >= -34.4 deg", "ψ ≥ -34.4°"},
      {"a < b & phi", "a &lt; b &amp; φ"},
      {"<b>psi</b> s^5", "<b>ψ</b> s^5"},
      /* verbatim (kip_text_verbatim): a command line stays as written */
      {"<tt>--columns phi,theta</tt> of phi",
       "<tt>--columns phi,theta</tt> of φ"},
  };
  for (size_t k = 0; k < sizeof cases / sizeof cases[0]; k++) {
    char *t = kip_plot_typeset(cases[k][0]);
    CHECK(!strcmp(t, cases[k][1]), "'%s' set as '%s', not '%s'", cases[k][0], t,
          cases[k][1]);
    kip_plot_plain_free(t);
  }
}

static void test_checker_finds_faults(void) {
  kip_plot_panel pa = {{0, 0, 100, 100}, {10, 10, 40, 30}, 1, 1, 1};
  kip_plot_prim pr[2] = {
      {KIP_PRIM_LINE, 0, 0.5, 50, 60, 5, 0, 0, 0.7},  /* crosses the legend */
      {KIP_PRIM_POINT, 0, 100, 50, 100, 50, 0, 0, 1}, /* on the frame */
  };
  kip_plot_textbox tx[2] = {{{0, 101, 10, 110}, 0, "tick", "0"},
                            {{8, 105, 30, 115}, 0, "xlabel", "time"}};
  kip_plot_layout l = {&pa, pr, tx, 1, 2, 2, 1, 2, 2, 0};
  CHECK(kip_plot_layout_check(&l, KIP_CHECK_LEGENDS, NULL, NULL) == 1,
        "the legend over the line");
  CHECK(kip_plot_layout_check(&l, KIP_CHECK_TEXTS, NULL, NULL) == 1,
        "the tick under the label");
  CHECK(kip_plot_layout_check(&l, KIP_CHECK_INSIDE, NULL, NULL) == 1,
        "the point on the frame");
  pr[0].y1 = 50; /* now below the legend: clear */
  CHECK(kip_plot_layout_check(&l, KIP_CHECK_LEGENDS, NULL, NULL) == 0,
        "a line below the legend");
  CHECK(prim_under(&pr[1], pa.frame), "the test's own sampling");
}

static cairo_status_t to_buf(void *closure, const unsigned char *data,
                             unsigned int len) {
  size_t *n = closure;
  /* a checksum and the length: enough to tell two PDFs apart */
  for (unsigned int k = 0; k < len; k++)
    n[1] = n[1] * 131 + data[k];
  n[0] += len;
  return CAIRO_STATUS_SUCCESS;
}

static void draw_pdf(size_t *sum) {
  cairo_surface_t *s =
      cairo_pdf_surface_create_for_stream(to_buf, sum, 612, 792);
  kip_plot_pdf_date(s);
  cairo_t *cr = cairo_create(s);
  draw_band(cr);
  kip_text_block(cr, 100, 500, 300, 9.5, 0, "θ<sub>1</sub> ± 0.2°, plain");
  cairo_destroy(cr);
  cairo_surface_finish(s);
  cairo_surface_destroy(s);
}

static void test_pdf_deterministic(void) {
  size_t a[2] = {0, 0}, b[2] = {0, 0};
  draw_pdf(a);
  draw_pdf(b);
  CHECK(a[0] > 1000 && a[0] == b[0] && a[1] == b[1], "%zu vs %zu bytes", a[0],
        b[0]);
}

int main(void) {
  KIP_RUN(test_corners);
  KIP_RUN(test_noise);
  KIP_RUN(test_band);
  KIP_RUN(test_steps);
  KIP_RUN(test_references);
  KIP_RUN(test_stacked_share);
  KIP_RUN(test_axis_end_near_data);
  KIP_RUN(test_text);
  KIP_RUN(test_typeset);
  KIP_RUN(test_checker_finds_faults);
  KIP_RUN(test_pdf_deterministic);
  kip_plot_release();
  KIP_TEST_EXIT();
}

#include "kip_plot.h"
#include "kip_plot_rec.h"

#include "kip_error.h"
#include "kip_outfile.h"

#include <cairo-pdf.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define TICK_FONT_SIZE 8.5
#define LABEL_FONT_SIZE 9.5
#define TITLE_FONT_SIZE 10.5
/* Legend geometry, pt: a row's height, padding, the swatch's length, the
 * inset from the frame and the clearance kept from any data. */
#define LEG_LINE 12.0
#define LEG_PAD 5.0
#define LEG_SWATCH 22.0
#define LEG_INSET 4.0
#define LEG_CLEAR 2.0

/* Black, a dark blue, an orange and a mid grey differ in lightness, so they
 * stay apart on a grey-scale printer; the dash patterns keep them apart
 * even where lightness is close. */
static const kip_style palette[] = {
    {0.00, 0.00, 0.00, 1.4, {0}, 0, 0},
    {0.00, 0.30, 0.65, 1.4, {5, 2.5}, 2, 0},
    {0.90, 0.45, 0.00, 1.6, {1.5, 2}, 2, 0},
    {0.50, 0.50, 0.50, 1.4, {7, 2, 1.5, 2}, 4, 0},
    {0.55, 0.10, 0.45, 1.4, {3, 3}, 2, 0},
    {0.00, 0.55, 0.45, 1.4, {9, 3}, 2, 0},
};
enum { NPALETTE = sizeof palette / sizeof palette[0] };

kip_style kip_style_series(int k) {
  return palette[k % NPALETTE];
}

kip_style kip_style_band(int k) {
  kip_style s = palette[k % NPALETTE];
  /* 80 % towards white */
  s.r = 0.8 + 0.2 * s.r;
  s.g = 0.8 + 0.2 * s.g;
  s.b = 0.8 + 0.2 * s.b;
  s.ndash = 0;
  return s;
}

/* Darkened to at most 70 % (grey 0.3 for none), so that a limit reads on
 * paper next to its series; the long-short dash is no series' pattern. */
kip_style kip_style_reference(int k) {
  kip_style s = {0.3, 0.3, 0.3, 1.0, {6, 1.5, 1.5, 1.5}, 4, 0};
  if (k >= 0) {
    const kip_style *p = &palette[k % NPALETTE];
    s.r = 0.7 * p->r, s.g = 0.7 * p->g, s.b = 0.7 * p->b;
  }
  return s;
}

void kip_range_init(kip_range *r) {
  r->lo = INFINITY;
  r->hi = -INFINITY;
}

void kip_range_add_value(kip_range *r, double v) {
  if (isfinite(v)) {
    r->lo = fmin(r->lo, v);
    r->hi = fmax(r->hi, v);
  }
}

void kip_range_add(kip_range *r, const double *v, size_t n) {
  for (size_t i = 0; i < n; i++)
    kip_range_add_value(r, v[i]);
}

/* ---- ranges and ticks ---------------------------------------------------- */

/* A tick step of 1, 2 or 5 times a power of ten giving about target ticks. */
static double nice_step(double span, int target) {
  double raw = span / target, p = pow(10, floor(log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}

/* The next 1-2-5 step above step. */
static double wider_step(double step) {
  double p = pow(10, floor(log10(step) + 1e-9)), f = step / p;
  return (f < 1.5 ? 2 : f < 3 ? 5 : 10) * p;
}

/* A fifth of a 1- or 5-step, a quarter of a 2-step. */
static double minor_step(double step) {
  double p = pow(10, floor(log10(step) + 1e-9)), f = step / p;
  return step / (f > 1.5 && f < 3 ? 4 : 5);
}

static void finite_range(kip_range *r) {
  if (!isfinite(r->lo) || !isfinite(r->hi)) {
    r->lo = 0;
    r->hi = 1;
  }
  if (r->hi - r->lo < 1e-12 * fmax(1, fabs(r->hi))) {
    double pad = fmax(fabs(r->hi) * 0.05, 1e-6);
    r->lo -= pad;
    r->hi += pad;
  }
}

/* An end rounded outward: to the tick when that adds at most 8 % of the
 * span, else to the minor tick. */
static double round_end(double v, double step, double span, int up) {
  double t = (up ? ceil(v / step - 1e-9) : floor(v / step + 1e-9)) * step;
  if (fabs(t - v) <= 0.08 * span)
    return t;
  double m = minor_step(step);
  return (up ? ceil(v / m - 1e-9) : floor(v / m + 1e-9)) * m;
}

/* Padded (2.5 % of the span, at least 3 pt of len) and rounded (nice);
 * step 0: chosen for about target ticks.  Returns the tick step. */
static double nice_range(kip_range *r, double len, double step, int target) {
  finite_range(r);
  double span = r->hi - r->lo;
  double pad = fmax(0.025 * span, 3 * span / fmax(len, 1));
  r->lo -= pad;
  r->hi += pad;
  span = r->hi - r->lo;
  if (!(step > 0))
    step = nice_step(span, target);
  double lo = round_end(r->lo, step, span, 0);
  double hi = round_end(r->hi, step, span, 1);
  r->lo = lo, r->hi = hi;
  return step;
}

double kip_axes_px(const kip_axes *ax, double x) {
  return ax->x + (x - ax->xmin) / (ax->xmax - ax->xmin) * ax->w;
}

double kip_axes_py(const kip_axes *ax, double y) {
  return ax->y + ax->h - (y - ax->ymin) / (ax->ymax - ax->ymin) * ax->h;
}

/* A tick's label, with a true minus sign (U+2212). */
static void format_tick(char *buf, size_t cap, double v, double step) {
  if (fabs(v) < step * 1e-6)
    v = 0;
  int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
  char num[40];
  if (fabs(v) >= 1e5 || (fabs(v) > 0 && fabs(v) < 1e-4))
    snprintf(num, sizeof num, "%.1e", fabs(v));
  else
    snprintf(num, sizeof num, "%.*f", dec, fabs(v));
  snprintf(buf, cap, "%s%s", v < 0 ? "\xe2\x88\x92" : "", num);
}

/* The first tick at or above lo, and the count up to hi. */
static int ticks(double lo, double hi, double step, double *first) {
  *first = ceil(lo / step - 1e-9) * step;
  return (int)floor((hi - *first) / step + 1e-9) + 1;
}

/* Whether the x tick labels at this step leave 6 pt between neighbours. */
static int x_labels_fit(cairo_t *cr, double lo, double hi, double step,
                        double w) {
  double v0, gap = step / (hi - lo) * w, widest = 0;
  int n = ticks(lo, hi, step, &v0);
  if (n > 60)
    return 0;
  char buf[48];
  for (int k = 0; k < n; k++) {
    format_tick(buf, sizeof buf, v0 + k * step, step);
    widest = fmax(widest, kip_plot_text_width(cr, buf, TICK_FONT_SIZE, 0));
  }
  return widest + 6 < gap;
}

/* ---- the text log and the box record -------------------------------------
 */

static struct {
  cairo_surface_t *surface;
  kip_plot_box *box;
} box_log;

void kip_plot_record_boxes(cairo_surface_t *s, kip_plot_box *box) {
  box_log.surface = s;
  box_log.box = box;
}

/* The four corners through the current transformation: a rotated label
 * (the y axis's) is recorded as the box it covers on the page. */
void kip_plot_note_box(cairo_t *cr, double x, double y, double w, double h) {
  kip_plot_box *b = box_log.box;
  if (!b || !box_log.surface || cairo_get_target(cr) != box_log.surface)
    return;
  kip_plot_rect r = kip_plot_rec_device_rect(cr, x, y, w, h);
  if (!b->n++) {
    b->x0 = r.x0, b->x1 = r.x1;
    b->y0 = r.y0, b->y1 = r.y1;
  }
  b->x0 = fmin(b->x0, r.x0), b->x1 = fmax(b->x1, r.x1);
  b->y0 = fmin(b->y0, r.y0), b->y1 = fmax(b->y1, r.y1);
}

static struct {
  cairo_surface_t *surface;
  kip_plot_text_fn fn;
  void *ctx;
} text_log;

void kip_plot_log_text(cairo_surface_t *s, kip_plot_text_fn fn, void *ctx) {
  text_log.surface = s;
  text_log.fn = fn;
  text_log.ctx = ctx;
}

/* The plain text (markup stripped), so that a reader or a test greps the
 * words drawn. */
static void log_text(cairo_t *cr, const char *role, const char *text) {
  if (!text || !text_log.fn || !text_log.surface ||
      cairo_get_target(cr) != text_log.surface)
    return;
  char *plain = kip_plot_plain(text);
  text_log.fn(text_log.ctx, role, plain);
  kip_plot_plain_free(plain);
}

/* Text drawn at (x, y) (kip_plot_text_at's anchors), its box noted for the
 * PNG's crop and recorded with role in the layout. */
static kip_plot_rect text_at(cairo_t *cr, double x, double y, double axf,
                             double ayf, const char *s, double size, int bold,
                             const char *role, int panel) {
  kip_plot_rect r = kip_plot_text_at(cr, x, y, axf, ayf, s, size, bold, 1);
  kip_plot_note_box(cr, r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0);
  if (role && kip_plot_rec_for(cr)) {
    char *plain = kip_plot_plain(s);
    kip_plot_rec_text(
        cr, panel, role,
        kip_plot_rec_device_rect(cr, r.x0, r.y0, r.x1 - r.x0, r.y1 - r.y0),
        plain);
    kip_plot_plain_free(plain);
  }
  return r;
}

/* ---- what a panel keeps until kip_axes_end ------------------------------- */

enum { OP_LINE, OP_POINTS, OP_BAND, OP_HLINE, OP_VLINE, OP_TEXT };

typedef struct kip_axes_op {
  int kind;
  kip_style s;
  size_t n;
  double *x, *y, *b; /* b: a band's lower edge */
  char *text;
} kip_axes_op;

/* A new op with room for n points (and a lower edge when band); NULL when
 * there is no memory (the op is then not drawn). */
static kip_axes_op *new_op(kip_axes *ax, int kind, kip_style s, size_t n,
                           int band) {
  if (ax->nops == ax->capops) {
    int nc = ax->capops ? 2 * ax->capops : 8;
    kip_axes_op *p = realloc(ax->ops, sizeof *p * (size_t)nc);
    if (!p)
      return NULL;
    ax->ops = p;
    ax->capops = nc;
  }
  kip_axes_op *op = &ax->ops[ax->nops];
  memset(op, 0, sizeof *op);
  op->kind = kind, op->s = s, op->n = n;
  size_t m = n ? n : 1;
  op->x = malloc(sizeof(double) * m);
  op->y = malloc(sizeof(double) * m);
  op->b = band ? malloc(sizeof(double) * m) : NULL;
  if (!op->x || !op->y || (band && !op->b)) {
    free(op->x), free(op->y), free(op->b);
    return NULL;
  }
  ax->nops++;
  return op;
}

static void free_ops(kip_axes *ax) {
  for (int k = 0; k < ax->nops; k++) {
    free(ax->ops[k].x), free(ax->ops[k].y), free(ax->ops[k].b);
    free(ax->ops[k].text);
  }
  free(ax->ops);
  ax->ops = NULL;
  ax->nops = ax->capops = 0;
}

static void add_legend(kip_axes *ax, const char *label, kip_style s, int band) {
  if (!label || ax->nlegend == KIP_LEGEND_MAX)
    return;
  log_text(ax->cr, "legend", label);
  snprintf(ax->legend_text[ax->nlegend], sizeof ax->legend_text[0], "%s",
           label);
  ax->legend_style[ax->nlegend] = s;
  ax->legend_is_band[ax->nlegend++] = band;
}

static void keep(kip_axes *ax, int kind, const double *x, const double *y,
                 const double *b, size_t n, kip_style s) {
  kip_axes_op *op = new_op(ax, kind, s, n, b != NULL);
  if (!op)
    return;
  memcpy(op->x, x, sizeof(double) * n);
  memcpy(op->y, y, sizeof(double) * n);
  if (b)
    memcpy(op->b, b, sizeof(double) * n);
}

void kip_axes_line(kip_axes *ax, const double *x, const double *y, size_t n,
                   kip_style s, const char *label) {
  keep(ax, OP_LINE, x, y, NULL, n, s);
  add_legend(ax, label, s, 0);
}

void kip_axes_points(kip_axes *ax, const double *x, const double *y, size_t n,
                     kip_style s, const char *label) {
  if (!s.marker)
    s.marker = 1;
  keep(ax, OP_POINTS, x, y, NULL, n, s);
  add_legend(ax, label, s, 2);
}

void kip_axes_band(kip_axes *ax, const double *x, const double *lo,
                   const double *hi, size_t n, kip_style s, const char *label) {
  keep(ax, OP_BAND, x, hi, lo, n, s);
  add_legend(ax, label, s, 1);
}

void kip_axes_hline(kip_axes *ax, double y, kip_style s, const char *label) {
  double v[1] = {y};
  keep(ax, OP_HLINE, v, v, NULL, 1, s);
  add_legend(ax, label, s, 0);
}

void kip_axes_vline(kip_axes *ax, double x, kip_style s, const char *label) {
  double v[1] = {x};
  keep(ax, OP_VLINE, v, v, NULL, 1, s);
  add_legend(ax, label, s, 0);
}

void kip_axes_text(kip_axes *ax, double x, double y, const char *text) {
  log_text(ax->cr, "text", text);
  kip_axes_op *op = new_op(ax, OP_TEXT, kip_style_series(0), 1, 0);
  if (!op)
    return;
  op->x[0] = x, op->y[0] = y;
  op->text = malloc(strlen(text) + 1);
  if (op->text)
    memcpy(op->text, text, strlen(text) + 1);
}

/* ---- begin --------------------------------------------------------------- */

/* The x step, widened until its labels fit; then the range rounded to it. */
static double fit_x(kip_axes *ax, kip_range *xr, double w) {
  kip_range r = *xr;
  double step = nice_range(&r, w, 0, 6);
  for (int k = 0; k < 4 && !x_labels_fit(ax->cr, r.lo, r.hi, step, w); k++) {
    r = *xr;
    step = nice_range(&r, w, wider_step(step), 6);
  }
  *xr = r;
  return step;
}

static void begin_panel(kip_axes *ax, cairo_t *cr, double x, double y, double w,
                        double h, const char *xlabel, const char *ylabel,
                        const char *title) {
  memset(ax, 0, sizeof *ax);
  log_text(cr, "title", title);
  log_text(cr, "xlabel", xlabel);
  log_text(cr, "ylabel", ylabel);
  ax->cr = cr;
  ax->x = x, ax->y = y, ax->w = w, ax->h = h;
  ax->panel = -1;
  snprintf(ax->xlabel, sizeof ax->xlabel, "%s", xlabel ? xlabel : "");
  snprintf(ax->ylabel, sizeof ax->ylabel, "%s", ylabel ? ylabel : "");
  snprintf(ax->title, sizeof ax->title, "%s", title ? title : "");
  if (title)
    ax->title_w = kip_plot_text_width(cr, title, TITLE_FONT_SIZE, 1);
}

void kip_axes_begin(kip_axes *ax, cairo_t *cr, double x, double y, double w,
                    double h, kip_range xr, kip_range yr, int nice,
                    const char *xlabel, const char *ylabel, const char *title) {
  kip_axes_begin_shared(ax, cr, x, y, w, h, NULL, NULL, xr, yr, xlabel, ylabel,
                        title);
  if (!nice) {
    finite_range(&xr);
    finite_range(&yr);
    ax->xmin = xr.lo, ax->xmax = xr.hi, ax->ymin = yr.lo, ax->ymax = yr.hi;
    ax->xstep = nice_step(xr.hi - xr.lo, 6);
    ax->ystep = nice_step(yr.hi - yr.lo, 5);
    ax->nice_y = 0;
  }
}

kip_axes_shared kip_axes_share(kip_range r, double len, int what) {
  kip_axes_shared s = {what, r, 0};
  s.step = nice_range(&s.r, len, 0, what == KIP_SHARE_X ? 6 : 5);
  return s;
}

void kip_axes_begin_shared(kip_axes *ax, cairo_t *cr, double x, double y,
                           double w, double h, const kip_axes_shared *xs,
                           const kip_axes_shared *ys, kip_range xr,
                           kip_range yr, const char *xlabel, const char *ylabel,
                           const char *title) {
  begin_panel(ax, cr, x, y, w, h, xlabel, ylabel, title);
  if (xs)
    xr = xs->r, ax->xstep = xs->step;
  else
    ax->xstep = fit_x(ax, &xr, w);
  if (ys)
    yr = ys->r, ax->ystep = ys->step;
  else
    ax->ystep = nice_range(&yr, h, 0, 5);
  ax->nice_y = 1;
  ax->xmin = xr.lo, ax->xmax = xr.hi, ax->ymin = yr.lo, ax->ymax = yr.hi;
}

/* ---- drawing the panel --------------------------------------------------- */

static void apply_style(cairo_t *cr, const kip_style *s) {
  cairo_set_source_rgb(cr, s->r, s->g, s->b);
  cairo_set_line_width(cr, s->width);
  cairo_set_dash(cr, s->dash, s->ndash, 0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

/* A primitive for the layout record: page points to device units. */
static void rec_prim(kip_axes *ax, int kind, double x0, double y0, double x1,
                     double y1, double b0, double b1, double r) {
  cairo_t *cr = ax->cr;
  if (!kip_plot_rec_for(cr))
    return;
  double bx0 = x0, bx1 = x1, dr = r, dz = 0;
  cairo_user_to_device(cr, &x0, &y0);
  cairo_user_to_device(cr, &x1, &y1);
  cairo_user_to_device(cr, &bx0, &b0);
  cairo_user_to_device(cr, &bx1, &b1);
  cairo_user_to_device_distance(cr, &dr, &dz);
  kip_plot_prim p = {kind, ax->panel, x0, y0, x1, y1, b0, b1, fabs(dr)};
  kip_plot_rec_prim(cr, &p);
}

static void draw_ticks(kip_axes *ax) {
  cairo_t *cr = ax->cr;
  char buf[48];
  double v0;
  int n = ticks(ax->xmin, ax->xmax, ax->xstep, &v0);
  for (int k = 0; k < n && k < 200; k++) {
    double v = v0 + k * ax->xstep, px = kip_axes_px(ax, v);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, px, ax->y);
    cairo_line_to(cr, px, ax->y + ax->h);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, px, ax->y + ax->h);
    cairo_line_to(cr, px, ax->y + ax->h + 3);
    cairo_stroke(cr);
    format_tick(buf, sizeof buf, v, ax->xstep);
    text_at(cr, px, ax->y + ax->h + 5, 0.5, 1, buf, TICK_FONT_SIZE, 0, "tick",
            ax->panel);
  }
  n = ticks(ax->ymin, ax->ymax, ax->ystep, &v0);
  for (int k = 0; k < n && k < 200; k++) {
    double v = v0 + k * ax->ystep, py = kip_axes_py(ax, v);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, ax->x, py);
    cairo_line_to(cr, ax->x + ax->w, py);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, ax->x - 3, py);
    cairo_line_to(cr, ax->x, py);
    cairo_stroke(cr);
    format_tick(buf, sizeof buf, v, ax->ystep);
    text_at(cr, ax->x - 5, py, 1, 0.5, buf, TICK_FONT_SIZE, 0, "tick",
            ax->panel);
  }
}

/* The widest y tick label, so that the y axis's label clears them all. */
static double widest_y_tick(kip_axes *ax) {
  char buf[48];
  double v0, widest = 0;
  int n = ticks(ax->ymin, ax->ymax, ax->ystep, &v0);
  for (int k = 0; k < n && k < 200; k++) {
    format_tick(buf, sizeof buf, v0 + k * ax->ystep, ax->ystep);
    widest = fmax(widest, kip_plot_text_width(ax->cr, buf, TICK_FONT_SIZE, 0));
  }
  return widest;
}

static void draw_frame(kip_axes *ax) {
  cairo_t *cr = ax->cr;
  double x = ax->x, y = ax->y, w = ax->w, h = ax->h;
  ax->panel = kip_plot_rec_panel(cr, kip_plot_rec_device_rect(cr, x, y, w, h),
                                 ax->xstep, ax->ystep);
  cairo_save(cr);
  cairo_set_line_width(cr, 0.5);
  cairo_set_dash(cr, NULL, 0, 0);
  draw_ticks(ax);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.8);
  cairo_rectangle(cr, x, y, w, h);
  cairo_stroke(cr);
  kip_plot_note_box(cr, x, y, w, h);
  if (*ax->xlabel)
    text_at(cr, x + w / 2, y + h + 19, 0.5, 1, ax->xlabel, LABEL_FONT_SIZE, 0,
            "xlabel", ax->panel);
  if (*ax->ylabel) {
    /* Centred 38 pt left of the frame, or further when a tick label is
     * wide: its capitals 4 pt clear of them. */
    double cx =
        fmin(x - 38, x - 9 - widest_y_tick(ax) - 0.5 * 0.729 * LABEL_FONT_SIZE);
    cairo_save(cr);
    cairo_translate(cr, cx, y + h / 2);
    cairo_rotate(cr, -M_PI / 2);
    text_at(cr, 0, 0, 0.5, 0.5, ax->ylabel, LABEL_FONT_SIZE, 0, "ylabel",
            ax->panel);
    cairo_restore(cr);
  }
  if (*ax->title)
    text_at(cr, x, y - 6, 0, 0, ax->title, TITLE_FONT_SIZE, 1, "title",
            ax->panel);
  cairo_restore(cr);
}

static void clip_to_area(kip_axes *ax) {
  cairo_rectangle(ax->cr, ax->x, ax->y, ax->w, ax->h);
  cairo_clip(ax->cr);
}

static void draw_line(kip_axes *ax, const kip_axes_op *op, int kind) {
  cairo_t *cr = ax->cr;
  apply_style(cr, &op->s);
  int pen = 0;
  double lx = 0, ly = 0;
  for (size_t i = 0; i < op->n; i++) {
    if (!isfinite(op->x[i]) || !isfinite(op->y[i])) {
      pen = 0;
      continue;
    }
    double px = kip_axes_px(ax, op->x[i]), py = kip_axes_py(ax, op->y[i]);
    if (pen)
      cairo_line_to(cr, px, py);
    else
      cairo_move_to(cr, px, py);
    int alone = !pen && (i + 1 == op->n || !isfinite(op->x[i + 1]) ||
                         !isfinite(op->y[i + 1]));
    if (pen || alone)
      rec_prim(ax, kind, pen ? lx : px, pen ? ly : py, px, py, 0, 0,
               op->s.width / 2);
    lx = px, ly = py;
    pen = 1;
    ax->drawn_points++;
  }
  cairo_stroke(cr);
}

static void marker(cairo_t *cr, int kind, double px, double py, double r) {
  switch (kind) {
  case 2: cairo_rectangle(cr, px - r, py - r, 2 * r, 2 * r); break;
  case 3:
    cairo_move_to(cr, px, py - r);
    cairo_line_to(cr, px + r, py + r);
    cairo_line_to(cr, px - r, py + r);
    cairo_close_path(cr);
    break;
  default: cairo_arc(cr, px, py, r, 0, 2 * M_PI);
  }
}

#define MARKER_R 1.6
/* A marker's reach: its radius (a square's corner) and half its stroke. */
#define MARKER_REACH (MARKER_R * 1.42 + 0.35)

static void draw_points(kip_axes *ax, const kip_axes_op *op) {
  cairo_t *cr = ax->cr;
  apply_style(cr, &op->s);
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_set_line_width(cr, 0.7);
  for (size_t i = 0; i < op->n; i++) {
    if (!isfinite(op->x[i]) || !isfinite(op->y[i]))
      continue;
    double px = kip_axes_px(ax, op->x[i]), py = kip_axes_py(ax, op->y[i]);
    cairo_new_sub_path(cr);
    marker(cr, op->s.marker, px, py, MARKER_R);
    rec_prim(ax, KIP_PRIM_POINT, px, py, px, py, 0, 0, MARKER_REACH);
    ax->drawn_points++;
  }
  cairo_stroke(cr);
}

static int band_ok(const kip_axes_op *op, size_t i) {
  return isfinite(op->x[i]) && isfinite(op->y[i]) && isfinite(op->b[i]);
}

/* One polygon per run of finite samples, each piece recorded. */
static void draw_band(kip_axes *ax, const kip_axes_op *op) {
  cairo_t *cr = ax->cr;
  cairo_set_source_rgb(cr, op->s.r, op->s.g, op->s.b);
  size_t i = 0, n = op->n;
  while (i < n) {
    while (i < n && !band_ok(op, i))
      i++;
    size_t a = i;
    while (i < n && band_ok(op, i))
      i++;
    if (i - a < 2)
      continue;
    for (size_t k = a; k + 1 < i; k++)
      rec_prim(ax, KIP_PRIM_BAND, kip_axes_px(ax, op->x[k]),
               kip_axes_py(ax, op->y[k]), kip_axes_px(ax, op->x[k + 1]),
               kip_axes_py(ax, op->y[k + 1]), kip_axes_py(ax, op->b[k]),
               kip_axes_py(ax, op->b[k + 1]), 0);
    for (size_t k = a; k < i; k++)
      cairo_line_to(cr, kip_axes_px(ax, op->x[k]), kip_axes_py(ax, op->y[k]));
    for (size_t k = i; k-- > a;)
      cairo_line_to(cr, kip_axes_px(ax, op->x[k]), kip_axes_py(ax, op->b[k]));
    cairo_close_path(cr);
    cairo_fill(cr);
  }
}

/* A reference line across the panel; a vertical one stops at vtop (the
 * data's top, below a legend given room above them). */
static void draw_reference(kip_axes *ax, const kip_axes_op *op, double vtop) {
  kip_axes_op seg = *op;
  double x[2], y[2];
  if (op->kind == OP_HLINE)
    x[0] = ax->xmin, x[1] = ax->xmax, y[0] = y[1] = op->y[0];
  else
    x[0] = x[1] = op->x[0], y[0] = ax->ymin, y[1] = vtop;
  seg.x = x, seg.y = y, seg.n = 2;
  draw_line(ax, &seg, KIP_PRIM_REFERENCE);
}

static void draw_ops(kip_axes *ax, double vtop) {
  cairo_t *cr = ax->cr;
  for (int k = 0; k < ax->nops; k++) {
    const kip_axes_op *op = &ax->ops[k];
    cairo_save(cr);
    if (op->kind != OP_TEXT)
      clip_to_area(ax);
    switch (op->kind) {
    case OP_LINE: draw_line(ax, op, KIP_PRIM_LINE); break;
    case OP_POINTS: draw_points(ax, op); break;
    case OP_BAND: draw_band(ax, op); break;
    case OP_HLINE:
    case OP_VLINE: draw_reference(ax, op, vtop); break;
    default:
      if (op->text) {
        cairo_set_source_rgb(cr, 0, 0, 0);
        text_at(cr, kip_axes_px(ax, op->x[0]), kip_axes_py(ax, op->y[0]), 0,
                0.5, op->text, TICK_FONT_SIZE, 0, "text", ax->panel);
      }
    }
    cairo_restore(cr);
  }
}

/* ---- the legend ---------------------------------------------------------- */

/* Whether an op, drawn with the axes' present ranges, meets box (page
 * units, already grown by the clearance); vertical reference lines end at
 * vtop. */
static int op_meets(const kip_axes *ax, const kip_axes_op *op,
                    kip_plot_rect box, double vtop) {
  kip_plot_prim p = {KIP_PRIM_LINE, 0, 0, 0, 0, 0, 0, 0, op->s.width / 2};
  if (op->kind == OP_HLINE || op->kind == OP_VLINE) {
    int h = op->kind == OP_HLINE;
    p.x0 = kip_axes_px(ax, h ? ax->xmin : op->x[0]);
    p.x1 = kip_axes_px(ax, h ? ax->xmax : op->x[0]);
    p.y0 = kip_axes_py(ax, h ? op->y[0] : ax->ymin);
    p.y1 = kip_axes_py(ax, h ? op->y[0] : vtop);
    return kip_plot_prim_meets(&p, box);
  }
  if (op->kind == OP_TEXT) {
    if (!op->text)
      return 0;
    kip_plot_rect t = kip_plot_text_at(ax->cr, kip_axes_px(ax, op->x[0]),
                                       kip_axes_py(ax, op->y[0]), 0, 0.5,
                                       op->text, TICK_FONT_SIZE, 0, 0);
    return t.x0 < box.x1 && box.x0 < t.x1 && t.y0 < box.y1 && box.y0 < t.y1;
  }
  p.kind = op->kind == OP_POINTS ? KIP_PRIM_POINT
           : op->kind == OP_BAND ? KIP_PRIM_BAND
                                 : KIP_PRIM_LINE;
  if (op->kind == OP_POINTS)
    p.r = MARKER_REACH;
  int have = 0;
  for (size_t i = 0; i < op->n; i++) {
    int ok = isfinite(op->x[i]) && isfinite(op->y[i]) &&
             (op->kind != OP_BAND || isfinite(op->b[i]));
    if (!ok) {
      have = 0;
      continue;
    }
    double px = kip_axes_px(ax, op->x[i]), py = kip_axes_py(ax, op->y[i]);
    double pb = op->kind == OP_BAND ? kip_axes_py(ax, op->b[i]) : 0;
    if (op->kind == OP_POINTS || !have)
      p.x0 = px, p.y0 = py, p.b0 = pb;
    p.x1 = px, p.y1 = py, p.b1 = pb;
    if ((op->kind != OP_BAND || have) && kip_plot_prim_meets(&p, box))
      return 1;
    p.x0 = px, p.y0 = py, p.b0 = pb;
    have = 1;
  }
  return 0;
}

static int box_free(const kip_axes *ax, kip_plot_rect box, double vtop) {
  kip_plot_rect b = {box.x0 - LEG_CLEAR, box.y0 - LEG_CLEAR, box.x1 + LEG_CLEAR,
                     box.y1 + LEG_CLEAR};
  for (int k = 0; k < ax->nops; k++)
    if (op_meets(ax, &ax->ops[k], b, vtop))
      return 0;
  return 1;
}

typedef struct legend_layout {
  double w, h;    /* the box */
  int rows, cols; /* entries run down the columns' rows */
  double colw[KIP_LEGEND_MAX];
} legend_layout;

static double entry_width(const kip_axes *ax, int k) {
  return LEG_SWATCH + LEG_PAD +
         kip_plot_text_width(ax->cr, ax->legend_text[k], TICK_FONT_SIZE, 0);
}

/* Entries in cols columns (filled row by row). */
static legend_layout legend_in_cols(const kip_axes *ax, int cols) {
  legend_layout L = {0};
  L.cols = cols;
  L.rows = (ax->nlegend + cols - 1) / cols;
  for (int k = 0; k < ax->nlegend; k++)
    L.colw[k % cols] = fmax(L.colw[k % cols], entry_width(ax, k));
  L.w = LEG_PAD;
  for (int c = 0; c < cols; c++)
    L.w += L.colw[c] + (c + 1 < cols ? 2 * LEG_PAD : LEG_PAD);
  L.h = L.rows * LEG_LINE + LEG_PAD;
  return L;
}

/* As many columns as fit in width w. */
static legend_layout legend_wide(const kip_axes *ax, double w) {
  legend_layout best = legend_in_cols(ax, 1);
  for (int c = 2; c <= ax->nlegend; c++) {
    legend_layout L = legend_in_cols(ax, c);
    if (L.w > w)
      break;
    best = L;
  }
  return best;
}

static void legend_swatch(kip_axes *ax, int k, double x, double yy) {
  cairo_t *cr = ax->cr;
  kip_style *s = &ax->legend_style[k];
  if (ax->legend_is_band[k] == 1) {
    cairo_set_source_rgb(cr, s->r, s->g, s->b);
    cairo_rectangle(cr, x, yy - 4, LEG_SWATCH, 8);
    cairo_fill(cr);
  } else if (ax->legend_is_band[k] == 2) {
    apply_style(cr, s);
    cairo_set_dash(cr, NULL, 0, 0);
    cairo_set_line_width(cr, 0.7);
    /* A fresh sub-path: the arc would otherwise be joined by a line to
     * the point where the previous entry's text ended. */
    cairo_new_sub_path(cr);
    marker(cr, s->marker ? s->marker : 1, x + LEG_SWATCH / 2, yy, 1.8);
    cairo_stroke(cr);
  } else {
    apply_style(cr, s);
    cairo_move_to(cr, x, yy);
    cairo_line_to(cr, x + LEG_SWATCH, yy);
    cairo_stroke(cr);
  }
}

static void draw_legend(kip_axes *ax, const legend_layout *L, double lx,
                        double ly) {
  cairo_t *cr = ax->cr;
  cairo_save(cr);
  kip_plot_note_box(cr, lx, ly, L->w, L->h);
  kip_plot_rect lb = kip_plot_rec_device_rect(cr, lx, ly, L->w, L->h);
  kip_plot_rec_legend(cr, ax->panel, lb);
  if (kip_plot_rec_for(cr)) {
    char *plain = kip_plot_plain(ax->legend_text[0]);
    kip_plot_rec_text(cr, ax->panel, "legend", lb, plain);
    kip_plot_plain_free(plain);
  }
  cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
  cairo_rectangle(cr, lx, ly, L->w, L->h);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 0.5);
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_stroke(cr);
  for (int k = 0; k < ax->nlegend; k++) {
    int c = k % L->cols, row = k / L->cols;
    double x = lx + LEG_PAD;
    for (int j = 0; j < c; j++)
      x += L->colw[j] + 2 * LEG_PAD;
    double yy = ly + LEG_PAD + row * LEG_LINE + LEG_LINE / 2 - 1;
    legend_swatch(ax, k, x, yy);
    cairo_set_source_rgb(cr, 0, 0, 0);
    /* the entry's text: inside the legend's box, not a box of its own */
    kip_plot_text_at(cr, x + LEG_SWATCH + LEG_PAD, yy, 0, 0.5,
                     ax->legend_text[k], TICK_FONT_SIZE, 0, 1);
  }
  cairo_restore(cr);
}

/* The first free place of box L inside the frame: the four corners, the
 * middles of the four edges; returns 0 when none is free. */
static int inner_place(const kip_axes *ax, const legend_layout *L, double vtop,
                       double *lx, double *ly) {
  double l = ax->x + LEG_INSET, r = ax->x + ax->w - L->w - LEG_INSET;
  double t = ax->y + LEG_INSET, b = ax->y + ax->h - L->h - LEG_INSET;
  double cx = ax->x + (ax->w - L->w) / 2, cy = ax->y + (ax->h - L->h) / 2;
  double px[8] = {r, l, r, l, cx, cx, r, l};
  double py[8] = {t, t, b, b, t, b, cy, cy};
  if (r < l || b < t)
    return 0;
  for (int k = 0; k < 8; k++) {
    kip_plot_rect box = {px[k], py[k], px[k] + L->w, py[k] + L->h};
    if (box_free(ax, box, vtop)) {
      *lx = px[k], *ly = py[k];
      return 1;
    }
  }
  return 0;
}

/* No place is free: the y range grows at the top until the legend, laid
 * out across the frame, fits above every datum; vertical reference lines
 * then end at the old top.  Returns that top. */
static double make_room(kip_axes *ax, legend_layout *L, double *lx,
                        double *ly) {
  double top = ax->ymax;
  *L = legend_wide(ax, ax->w - 2 * LEG_INSET);
  double strip = L->h + LEG_INSET + 2 * LEG_CLEAR + 1;
  double frac = fmin(strip / ax->h, 0.6);
  double span = (ax->ymax - ax->ymin) / (1 - frac);
  ax->ymax = ax->ymin + span;
  if (ax->nice_y) {
    double m = minor_step(ax->ystep);
    ax->ymax = ceil(ax->ymax / m - 1e-9) * m;
  }
  *ly = ax->y + LEG_INSET;
  double r = ax->x + ax->w - L->w - LEG_INSET, l = ax->x + LEG_INSET;
  double c = ax->x + (ax->w - L->w) / 2;
  double px[3] = {r, l, c};
  *lx = r;
  for (int k = 0; k < 3; k++) {
    kip_plot_rect box = {px[k], *ly, px[k] + L->w, *ly + L->h};
    if (box_free(ax, box, top)) {
      *lx = px[k];
      break;
    }
  }
  return top;
}

void kip_axes_end(kip_axes *ax) {
  double vtop = ax->ymax, lx = 0, ly = 0;
  legend_layout L = {0};
  int placed = 0;
  if (ax->nlegend) {
    L = legend_in_cols(ax, 1);
    placed = inner_place(ax, &L, vtop, &lx, &ly);
    if (!placed) {
      L = legend_wide(ax, ax->w - 2 * LEG_INSET);
      placed = inner_place(ax, &L, vtop, &lx, &ly);
    }
    if (!placed)
      vtop = make_room(ax, &L, &lx, &ly);
  }
  draw_frame(ax);
  draw_ops(ax, vtop);
  if (ax->nlegend)
    draw_legend(ax, &L, lx, ly);
  free_ops(ax);
}

/* ---- text blocks and files ----------------------------------------------- */

double kip_text_block(cairo_t *cr, double x, double y, double w, double size,
                      int bold, const char *text) {
  log_text(cr, "text", text);
  cairo_save(cr);
  cairo_set_source_rgb(cr, 0, 0, 0);
  double widest = 0;
  int n = kip_plot_text_lines(cr, x, y, w, size, bold, text, &widest);
  double lh = size * 1.3;
  /* From the first line's ascent to the last one's descent. */
  if (widest > 0) {
    kip_plot_note_box(cr, x, y, widest, n * lh);
    if (kip_plot_rec_for(cr)) {
      char *plain = kip_plot_plain(text);
      kip_plot_rec_text(cr, -1, "block",
                        kip_plot_rec_device_rect(cr, x, y, widest, n * lh),
                        plain);
      kip_plot_plain_free(plain);
    }
  }
  cairo_restore(cr);
  return size + n * lh;
}

cairo_status_t kip_plot_to_file(void *closure, const unsigned char *data,
                                unsigned int len) {
  return fwrite(data, 1, len, (FILE *)closure) == len
             ? CAIRO_STATUS_SUCCESS
             : CAIRO_STATUS_WRITE_ERROR;
}

int kip_plot_finish_png(cairo_surface_t *s, const char *path, kip_outfile *out,
                        kip_outfile_ready *r) {
  int st = kip_outfile_open(out, path);
  if (st)
    return st;
  if (cairo_surface_write_to_png_stream(s, kip_plot_to_file, out->fp) !=
      CAIRO_STATUS_SUCCESS) {
    kip_outfile_abort(out);
    return kip_error(KIP_ESYSTEM, "%s: cannot write the PNG", path);
  }
  return kip_outfile_finish(out, r);
}

int kip_plot_write_png(cairo_surface_t *s, const char *path) {
  kip_outfile out;
  kip_outfile_ready r;
  int st = kip_plot_finish_png(s, path, &out, &r);
  if (st)
    return st;
  if ((st = kip_outfile_publish(&r, 1)))
    kip_outfile_abort(&out);
  else
    kip_outfile_release(&out);
  return st;
}

void kip_plot_pdf_date(cairo_surface_t *pdf) {
  const char *e = getenv("SOURCE_DATE_EPOCH");
  char *end = NULL, buf[32];
  long long t = e && *e ? strtoll(e, &end, 10) : -1;
  time_t tt = (time_t)t;
  struct tm tm;
  if (t >= 0 && end && !*end && gmtime_r(&tt, &tm))
    strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  else
    snprintf(buf, sizeof buf, "2026-01-01T00:00:00Z");
  cairo_pdf_surface_set_metadata(pdf, CAIRO_PDF_METADATA_CREATE_DATE, buf);
}

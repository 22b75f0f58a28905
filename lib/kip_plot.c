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

#define FONT "DejaVu Sans"
#define TICK_FONT_SIZE 8.5
#define LABEL_FONT_SIZE 9.5
#define TITLE_FONT_SIZE 10.5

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

/* A tick step of 1, 2 or 5 times a power of ten giving about target ticks. */
static double nice_step(double span, int target) {
  double raw = span / target, p = pow(10, floor(log10(raw))), f = raw / p;
  return (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * p;
}

static void fix_range(kip_range *r, int nice, int target) {
  if (!isfinite(r->lo) || !isfinite(r->hi)) {
    r->lo = 0;
    r->hi = 1;
  }
  if (r->hi - r->lo < 1e-12 * fmax(1, fabs(r->hi))) {
    double pad = fmax(fabs(r->hi) * 0.05, 1e-6);
    r->lo -= pad;
    r->hi += pad;
  }
  if (nice) {
    double st = nice_step(r->hi - r->lo, target);
    r->lo = floor(r->lo / st + 1e-9) * st;
    r->hi = ceil(r->hi / st - 1e-9) * st;
  }
}

double kip_axes_px(const kip_axes *ax, double x) {
  return ax->x + (x - ax->xmin) / (ax->xmax - ax->xmin) * ax->w;
}

double kip_axes_py(const kip_axes *ax, double y) {
  return ax->y + ax->h - (y - ax->ymin) / (ax->ymax - ax->ymin) * ax->h;
}

static void set_font(cairo_t *cr, double size, int bold) {
  cairo_select_font_face(cr, FONT, CAIRO_FONT_SLANT_NORMAL,
                         bold ? CAIRO_FONT_WEIGHT_BOLD
                              : CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, size);
}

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
  for (int k = 0; k < 4; k++) {
    double px = x + (k & 1 ? w : 0), py = y + (k & 2 ? h : 0);
    cairo_user_to_device(cr, &px, &py);
    if (!b->n++) {
      b->x0 = b->x1 = px;
      b->y0 = b->y1 = py;
    }
    b->x0 = fmin(b->x0, px), b->x1 = fmax(b->x1, px);
    b->y0 = fmin(b->y0, py), b->y1 = fmax(b->y1, py);
  }
}

/* Text anchored at (x, y): ax, ay in {0, 0.5, 1} of its width and height. */
static void text_at(cairo_t *cr, double x, double y, double axf, double ayf,
                    const char *s, const char *role, int panel) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, s, &e);
  double ox = x - axf * e.width - e.x_bearing,
         oy = y + ayf * e.height - (e.height + e.y_bearing);
  kip_plot_note_box(cr, ox + e.x_bearing, oy + e.y_bearing, e.width, e.height);
  if (role)
    kip_plot_rec_text(cr, panel, role,
                      kip_plot_rec_device_rect(cr, ox + e.x_bearing,
                                               oy + e.y_bearing, e.width,
                                               e.height),
                      s);
  cairo_move_to(cr, ox, oy);
  cairo_show_text(cr, s);
}

static void format_tick(char *buf, size_t cap, double v, double step) {
  if (fabs(v) < step * 1e-6)
    v = 0;
  int dec = step >= 1 ? 0 : (int)ceil(-log10(step) - 1e-9);
  if (fabs(v) >= 1e5 || (fabs(v) > 0 && fabs(v) < 1e-4))
    snprintf(buf, cap, "%.1e", v);
  else
    snprintf(buf, cap, "%.*f", dec, v);
}

static void draw_ticks(kip_axes *ax) {
  cairo_t *cr = ax->cr;
  set_font(cr, TICK_FONT_SIZE, 0);
  char buf[32];
  double xs = nice_step(ax->xmax - ax->xmin, 6);
  for (double v = ceil(ax->xmin / xs - 1e-9) * xs; v <= ax->xmax + 1e-9 * xs;
       v += xs) {
    double px = kip_axes_px(ax, v);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, px, ax->y);
    cairo_line_to(cr, px, ax->y + ax->h);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, px, ax->y + ax->h);
    cairo_line_to(cr, px, ax->y + ax->h + 3);
    cairo_stroke(cr);
    format_tick(buf, sizeof buf, v, xs);
    text_at(cr, px, ax->y + ax->h + 5, 0.5, 1, buf, "tick", ax->panel);
  }
  double ys = nice_step(ax->ymax - ax->ymin, 5);
  for (double v = ceil(ax->ymin / ys - 1e-9) * ys; v <= ax->ymax + 1e-9 * ys;
       v += ys) {
    double py = kip_axes_py(ax, v);
    cairo_set_source_rgb(cr, 0.88, 0.88, 0.88);
    cairo_move_to(cr, ax->x, py);
    cairo_line_to(cr, ax->x + ax->w, py);
    cairo_stroke(cr);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_move_to(cr, ax->x - 3, py);
    cairo_line_to(cr, ax->x, py);
    cairo_stroke(cr);
    format_tick(buf, sizeof buf, v, ys);
    text_at(cr, ax->x - 5, py, 1, 0.5, buf, "tick", ax->panel);
  }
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

static void log_text(cairo_t *cr, const char *role, const char *text) {
  if (text && text_log.fn && text_log.surface &&
      cairo_get_target(cr) == text_log.surface)
    text_log.fn(text_log.ctx, role, text);
}

void kip_axes_begin(kip_axes *ax, cairo_t *cr, double x, double y, double w,
                    double h, kip_range xr, kip_range yr, int nice,
                    const char *xlabel, const char *ylabel, const char *title) {
  memset(ax, 0, sizeof *ax);
  log_text(cr, "title", title);
  log_text(cr, "xlabel", xlabel);
  log_text(cr, "ylabel", ylabel);
  fix_range(&xr, nice, 6);
  fix_range(&yr, nice, 5);
  ax->cr = cr;
  ax->x = x, ax->y = y, ax->w = w, ax->h = h;
  ax->xmin = xr.lo, ax->xmax = xr.hi, ax->ymin = yr.lo, ax->ymax = yr.hi;
  ax->panel = kip_plot_rec_panel(cr, kip_plot_rec_device_rect(cr, x, y, w, h),
                                 nice_step(ax->xmax - ax->xmin, 6),
                                 nice_step(ax->ymax - ax->ymin, 5));
  cairo_save(cr);
  cairo_set_line_width(cr, 0.5);
  cairo_set_dash(cr, NULL, 0, 0);
  draw_ticks(ax);
  cairo_set_source_rgb(cr, 0, 0, 0);
  cairo_set_line_width(cr, 0.8);
  cairo_rectangle(cr, x, y, w, h);
  cairo_stroke(cr);
  kip_plot_note_box(cr, x, y, w, h);
  set_font(cr, LABEL_FONT_SIZE, 0);
  if (xlabel)
    text_at(cr, x + w / 2, y + h + 19, 0.5, 1, xlabel, "xlabel", ax->panel);
  if (ylabel) {
    cairo_save(cr);
    cairo_translate(cr, x - 38, y + h / 2);
    cairo_rotate(cr, -M_PI / 2);
    text_at(cr, 0, 0, 0.5, 0.5, ylabel, "ylabel", ax->panel);
    cairo_restore(cr);
  }
  if (title) {
    set_font(cr, TITLE_FONT_SIZE, 1);
    cairo_text_extents_t e;
    cairo_text_extents(cr, title, &e);
    ax->title_w = e.x_advance;
    text_at(cr, x, y - 6, 0, 0, title, "title", ax->panel);
  }
  cairo_restore(cr);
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

static void apply_style(cairo_t *cr, const kip_style *s) {
  cairo_set_source_rgb(cr, s->r, s->g, s->b);
  cairo_set_line_width(cr, s->width);
  cairo_set_dash(cr, s->dash, s->ndash, 0);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
}

static void clip_to_area(kip_axes *ax) {
  cairo_rectangle(ax->cr, ax->x, ax->y, ax->w, ax->h);
  cairo_clip(ax->cr);
}

static void remember(kip_axes *ax, double px, double py, size_t i, size_t n) {
  ax->drawn_points++;
  /* Keep an even sample of at most a few hundred points per series. */
  size_t every = n / 400 + 1;
  if (i % every == 0 && ax->nsamples < KIP_AXES_SAMPLES) {
    ax->sx[ax->nsamples] = (float)px;
    ax->sy[ax->nsamples++] = (float)py;
  }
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

void kip_axes_line(kip_axes *ax, const double *x, const double *y, size_t n,
                   kip_style s, const char *label) {
  cairo_t *cr = ax->cr;
  cairo_save(cr);
  clip_to_area(ax);
  apply_style(cr, &s);
  int pen = 0;
  double lx = 0, ly = 0;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(x[i]) || !isfinite(y[i])) {
      pen = 0;
      continue;
    }
    double px = kip_axes_px(ax, x[i]), py = kip_axes_py(ax, y[i]);
    if (pen)
      cairo_line_to(cr, px, py);
    else
      cairo_move_to(cr, px, py);
    if (pen || i + 1 == n || !isfinite(x[i + 1]) || !isfinite(y[i + 1]))
      rec_prim(ax, ax->prim_kind, pen ? lx : px, pen ? ly : py, px, py, 0, 0,
               s.width / 2);
    lx = px, ly = py;
    pen = 1;
    remember(ax, px, py, i, n);
  }
  cairo_stroke(cr);
  cairo_restore(cr);
  add_legend(ax, label, s, 0);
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

void kip_axes_points(kip_axes *ax, const double *x, const double *y, size_t n,
                     kip_style s, const char *label) {
  cairo_t *cr = ax->cr;
  cairo_save(cr);
  clip_to_area(ax);
  apply_style(cr, &s);
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_set_line_width(cr, 0.7);
  if (!s.marker)
    s.marker = 1;
  for (size_t i = 0; i < n; i++) {
    if (!isfinite(x[i]) || !isfinite(y[i]))
      continue;
    double px = kip_axes_px(ax, x[i]), py = kip_axes_py(ax, y[i]);
    cairo_new_sub_path(cr);
    marker(cr, s.marker, px, py, 1.6);
    rec_prim(ax, KIP_PRIM_POINT, px, py, px, py, 0, 0, 1.6 + 0.35);
    remember(ax, px, py, i, n);
  }
  cairo_stroke(cr);
  cairo_restore(cr);
  add_legend(ax, label, s, 2);
}

void kip_axes_band(kip_axes *ax, const double *x, const double *lo,
                   const double *hi, size_t n, kip_style s, const char *label) {
  cairo_t *cr = ax->cr;
  cairo_save(cr);
  clip_to_area(ax);
  cairo_set_source_rgb(cr, s.r, s.g, s.b);
  /* One polygon per run of finite samples. */
  size_t i = 0;
  while (i < n) {
    while (i < n && !(isfinite(x[i]) && isfinite(lo[i]) && isfinite(hi[i])))
      i++;
    size_t a = i;
    while (i < n && isfinite(x[i]) && isfinite(lo[i]) && isfinite(hi[i]))
      i++;
    if (i - a < 2)
      continue;
    for (size_t k = a; k + 1 < i; k++)
      rec_prim(ax, KIP_PRIM_BAND, kip_axes_px(ax, x[k]), kip_axes_py(ax, hi[k]),
               kip_axes_px(ax, x[k + 1]), kip_axes_py(ax, hi[k + 1]),
               kip_axes_py(ax, lo[k]), kip_axes_py(ax, lo[k + 1]), 0);
    for (size_t k = a; k < i; k++)
      cairo_line_to(cr, kip_axes_px(ax, x[k]), kip_axes_py(ax, hi[k]));
    for (size_t k = i; k-- > a;)
      cairo_line_to(cr, kip_axes_px(ax, x[k]), kip_axes_py(ax, lo[k]));
    cairo_close_path(cr);
    cairo_fill(cr);
  }
  cairo_restore(cr);
  add_legend(ax, label, s, 1);
}

void kip_axes_hline(kip_axes *ax, double y, kip_style s, const char *label) {
  double x[2] = {ax->xmin, ax->xmax}, v[2] = {y, y};
  ax->prim_kind = KIP_PRIM_REFERENCE;
  kip_axes_line(ax, x, v, 2, s, label);
  ax->prim_kind = KIP_PRIM_LINE;
}

void kip_axes_vline(kip_axes *ax, double x, kip_style s, const char *label) {
  double v[2] = {x, x}, y[2] = {ax->ymin, ax->ymax};
  ax->prim_kind = KIP_PRIM_REFERENCE;
  kip_axes_line(ax, v, y, 2, s, label);
  ax->prim_kind = KIP_PRIM_LINE;
}

void kip_axes_text(kip_axes *ax, double x, double y, const char *text) {
  log_text(ax->cr, "text", text);
  cairo_save(ax->cr);
  set_font(ax->cr, TICK_FONT_SIZE, 0);
  cairo_set_source_rgb(ax->cr, 0, 0, 0);
  text_at(ax->cr, kip_axes_px(ax, x), kip_axes_py(ax, y), 0, 0.5, text, "text",
          ax->panel);
  cairo_restore(ax->cr);
}

static int points_inside(const kip_axes *ax, double x, double y, double w,
                         double h) {
  int c = 0;
  for (int k = 0; k < ax->nsamples; k++)
    c += ax->sx[k] >= x && ax->sx[k] <= x + w && ax->sy[k] >= y &&
         ax->sy[k] <= y + h;
  return c;
}

static void legend_swatch(kip_axes *ax, int k, double x, double yy,
                          double swatch) {
  cairo_t *cr = ax->cr;
  kip_style *s = &ax->legend_style[k];
  if (ax->legend_is_band[k] == 1) {
    cairo_set_source_rgb(cr, s->r, s->g, s->b);
    cairo_rectangle(cr, x, yy - 4, swatch, 8);
    cairo_fill(cr);
  } else if (ax->legend_is_band[k] == 2) {
    apply_style(cr, s);
    cairo_set_dash(cr, NULL, 0, 0);
    cairo_set_line_width(cr, 0.7);
    /* A fresh sub-path: the arc would otherwise be joined by a line to
     * the point where the previous entry's text ended. */
    cairo_new_sub_path(cr);
    marker(cr, s->marker ? s->marker : 1, x + swatch / 2, yy, 1.8);
    cairo_stroke(cr);
  } else {
    apply_style(cr, s);
    cairo_move_to(cr, x, yy);
    cairo_line_to(cr, x + swatch, yy);
    cairo_stroke(cr);
  }
}

static void legend_row(kip_axes *ax, double x, double yy, double swatch,
                       double pad) {
  cairo_t *cr = ax->cr;
  for (int k = 0; k < ax->nlegend; k++) {
    legend_swatch(ax, k, x, yy, swatch);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, x + swatch + pad, yy, 0, 0.5, ax->legend_text[k], NULL, 0);
    cairo_text_extents_t e;
    cairo_text_extents(cr, ax->legend_text[k], &e);
    x += swatch + 2 * pad + e.x_advance + pad;
  }
}

void kip_axes_end(kip_axes *ax) {
  if (!ax->nlegend)
    return;
  cairo_t *cr = ax->cr;
  cairo_save(cr);
  set_font(cr, TICK_FONT_SIZE, 0);
  double tw = 0, line = 12, pad = 5, swatch = 22;
  for (int k = 0; k < ax->nlegend; k++) {
    cairo_text_extents_t e;
    cairo_text_extents(cr, ax->legend_text[k], &e);
    tw = fmax(tw, e.x_advance);
  }
  double bw = swatch + tw + 3 * pad, bh = ax->nlegend * line + pad;
  /* Four inner corners; if every one hides data, go below the panel. */
  double cx[4] = {ax->x + ax->w - bw - 4, ax->x + 4, ax->x + ax->w - bw - 4,
                  ax->x + 4};
  double cy[4] = {ax->y + 4, ax->y + 4, ax->y + ax->h - bh - 4,
                  ax->y + ax->h - bh - 4};
  int best = 0, bestc = 1 << 30;
  for (int k = 0; k < 4; k++) {
    int c = points_inside(ax, cx[k], cy[k], bw, bh);
    if (c < bestc)
      bestc = c, best = k;
  }
  double lx = cx[best], ly = cy[best];
  if (bestc > 0) {
    /* Every corner hides data: lay the entries out in one row above the
     * panel, right-aligned beside the title, if they fit there. */
    double row = pad;
    for (int k = 0; k < ax->nlegend; k++) {
      cairo_text_extents_t e;
      cairo_text_extents(cr, ax->legend_text[k], &e);
      row += swatch + 2 * pad + e.x_advance + pad;
    }
    if (row < ax->w - ax->title_w - 12) {
      kip_plot_rect lb = kip_plot_rec_device_rect(cr, ax->x + ax->w - row,
                                                  ax->y - 19, row, 12);
      kip_plot_rec_legend(cr, ax->panel, lb);
      kip_plot_rec_text(cr, ax->panel, "legend", lb, ax->legend_text[0]);
      legend_row(ax, ax->x + ax->w - row, ax->y - 13, swatch, pad);
      cairo_restore(cr);
      return;
    }
  }
  kip_plot_note_box(cr, lx, ly, bw, bh);
  kip_plot_rect lb = kip_plot_rec_device_rect(cr, lx, ly, bw, bh);
  kip_plot_rec_legend(cr, ax->panel, lb);
  kip_plot_rec_text(cr, ax->panel, "legend", lb, ax->legend_text[0]);
  cairo_set_source_rgba(cr, 1, 1, 1, 0.92);
  cairo_rectangle(cr, lx, ly, bw, bh);
  cairo_fill_preserve(cr);
  cairo_set_source_rgb(cr, 0.6, 0.6, 0.6);
  cairo_set_line_width(cr, 0.5);
  cairo_set_dash(cr, NULL, 0, 0);
  cairo_stroke(cr);
  for (int k = 0; k < ax->nlegend; k++) {
    double yy = ly + pad + k * line + line / 2 - 1;
    legend_swatch(ax, k, lx + pad, yy, swatch);
    cairo_set_source_rgb(cr, 0, 0, 0);
    text_at(cr, lx + 2 * pad + swatch, yy, 0, 0.5, ax->legend_text[k], NULL, 0);
  }
  cairo_restore(cr);
}

static double line_width(cairo_t *cr, const char *line) {
  cairo_text_extents_t e;
  cairo_text_extents(cr, line, &e);
  return e.x_advance;
}

double kip_text_block(cairo_t *cr, double x, double y, double w, double size,
                      int bold, const char *text) {
  log_text(cr, "text", text);
  cairo_save(cr);
  set_font(cr, size, bold);
  cairo_set_source_rgb(cr, 0, 0, 0);
  double lh = size * 1.3, yy = y + size, widest = 0;
  char line[1400] = "", word[256];
  const char *p = text;
  while (*p) {
    /* Next word (a newline in the text forces a break). */
    size_t k = 0;
    int forced = 0;
    while (*p == ' ')
      p++;
    while (*p && *p != ' ' && *p != '\n' && k + 1 < sizeof word)
      word[k++] = *p++;
    word[k] = '\0';
    if (*p == '\n') {
      forced = 1;
      p++;
    }
    char trial[1300];
    snprintf(trial, sizeof trial, "%s%s%s", line, *line ? " " : "", word);
    cairo_text_extents_t e;
    cairo_text_extents(cr, trial, &e);
    if (e.x_advance > w && *line) {
      widest = fmax(widest, line_width(cr, line));
      cairo_move_to(cr, x, yy);
      cairo_show_text(cr, line);
      yy += lh;
      snprintf(line, sizeof line, "%s", word);
    } else {
      snprintf(line, sizeof line, "%s", trial);
    }
    if (forced) {
      widest = fmax(widest, line_width(cr, line));
      cairo_move_to(cr, x, yy);
      cairo_show_text(cr, line);
      yy += lh;
      line[0] = '\0';
    }
  }
  if (*line) {
    widest = fmax(widest, line_width(cr, line));
    cairo_move_to(cr, x, yy);
    cairo_show_text(cr, line);
    yy += lh;
  }
  /* From the first line's ascent to the last one's descent. */
  if (widest > 0) {
    kip_plot_note_box(cr, x, y, widest, yy - y - size);
    kip_plot_rec_text(cr, -1, "block",
                      kip_plot_rec_device_rect(cr, x, y, widest, yy - y - size),
                      text);
  }
  cairo_restore(cr);
  return yy - y;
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

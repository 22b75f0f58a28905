/* kip_plot_layout: what kip_plot drew on one surface, kept for tests and
 * for kip-report --check-layout, and the checks run on it: a legend over
 * data, two texts over each other, data outside its frame.  Everything is
 * in the device units of the recorded surface. */
#include "kip_plot.h"
#include "kip_plot_rec.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static struct {
  cairo_surface_t *surface;
  kip_plot_layout *layout;
} rec;

void kip_plot_record_layout(cairo_surface_t *s, kip_plot_layout *l) {
  rec.surface = s;
  rec.layout = l;
}

void kip_plot_layout_reset(kip_plot_layout *l) {
  l->npanels = 0;
  l->nprims = 0;
  l->ntexts = 0;
}

void kip_plot_layout_free(kip_plot_layout *l) {
  free(l->panel);
  free(l->prim);
  free(l->text);
  memset(l, 0, sizeof *l);
}

/* The layout being recorded for cr's surface, or NULL. */
kip_plot_layout *kip_plot_rec_for(cairo_t *cr) {
  return rec.layout && rec.surface && cairo_get_target(cr) == rec.surface
             ? rec.layout
             : NULL;
}

/* Room for one more of n items of size sz in *v (cap items); 0 when there
 * is no memory, then the layout says so (oom) and the item is dropped. */
static int grow(kip_plot_layout *l, void **v, size_t n, size_t *cap,
                size_t sz) {
  if (n < *cap)
    return 1;
  size_t nc = *cap ? 2 * *cap : 64;
  void *p = realloc(*v, nc * sz);
  if (!p) {
    l->oom = 1;
    return 0;
  }
  *v = p;
  *cap = nc;
  return 1;
}

/* The device rectangle covering the user rectangle (x, y, w, h). */
kip_plot_rect kip_plot_rec_device_rect(cairo_t *cr, double x, double y,
                                       double w, double h) {
  kip_plot_rect r = {INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (int k = 0; k < 4; k++) {
    double px = x + (k & 1 ? w : 0), py = y + (k & 2 ? h : 0);
    cairo_user_to_device(cr, &px, &py);
    r.x0 = fmin(r.x0, px), r.x1 = fmax(r.x1, px);
    r.y0 = fmin(r.y0, py), r.y1 = fmax(r.y1, py);
  }
  return r;
}

int kip_plot_rec_panel(cairo_t *cr, kip_plot_rect frame, double xstep,
                       double ystep) {
  kip_plot_layout *l = kip_plot_rec_for(cr);
  if (!l || !grow(l, (void **)&l->panel, (size_t)l->npanels, &l->cappanels,
                  sizeof *l->panel))
    return -1;
  kip_plot_panel *p = &l->panel[l->npanels];
  memset(p, 0, sizeof *p);
  p->frame = frame;
  p->xstep = xstep;
  p->ystep = ystep;
  return l->npanels++;
}

void kip_plot_rec_legend(cairo_t *cr, int panel, kip_plot_rect box) {
  kip_plot_layout *l = kip_plot_rec_for(cr);
  if (l && panel >= 0 && panel < l->npanels) {
    l->panel[panel].legend = box;
    l->panel[panel].has_legend = 1;
  }
}

void kip_plot_rec_prim(cairo_t *cr, const kip_plot_prim *p) {
  kip_plot_layout *l = kip_plot_rec_for(cr);
  if (!l ||
      !grow(l, (void **)&l->prim, l->nprims, &l->capprims, sizeof *l->prim))
    return;
  l->prim[l->nprims++] = *p;
}

void kip_plot_rec_text(cairo_t *cr, int panel, const char *role,
                       kip_plot_rect box, const char *text) {
  kip_plot_layout *l = kip_plot_rec_for(cr);
  if (!l ||
      !grow(l, (void **)&l->text, l->ntexts, &l->captexts, sizeof *l->text))
    return;
  kip_plot_textbox *t = &l->text[l->ntexts++];
  t->box = box;
  t->panel = panel;
  snprintf(t->role, sizeof t->role, "%s", role);
  snprintf(t->text, sizeof t->text, "%s", text ? text : "");
}

/* ---- geometry ------------------------------------------------------------ */

static int rects_overlap(kip_plot_rect a, kip_plot_rect b, double eps) {
  return a.x0 < b.x1 - eps && b.x0 < a.x1 - eps && a.y0 < b.y1 - eps &&
         b.y0 < a.y1 - eps;
}

/* Liang-Barsky: whether the segment (x0,y0)-(x1,y1) meets the rectangle. */
static int segment_meets(kip_plot_rect r, double x0, double y0, double x1,
                         double y1) {
  double t0 = 0, t1 = 1, dx = x1 - x0, dy = y1 - y0;
  double p[4] = {-dx, dx, -dy, dy};
  double q[4] = {x0 - r.x0, r.x1 - x0, y0 - r.y0, r.y1 - y0};
  for (int k = 0; k < 4; k++) {
    if (p[k] == 0) {
      if (q[k] < 0)
        return 0;
      continue;
    }
    double t = q[k] / p[k];
    if (p[k] < 0)
      t0 = fmax(t0, t);
    else
      t1 = fmin(t1, t);
    if (t0 > t1)
      return 0;
  }
  return 1;
}

static kip_plot_rect inflate(kip_plot_rect r, double d) {
  return (kip_plot_rect){r.x0 - d, r.y0 - d, r.x1 + d, r.y1 + d};
}

/* A band piece: the trapezoid between its two edges over [x0, x1]; its
 * bounding box is tight for the short pieces a band is drawn in. */
static kip_plot_rect band_box(const kip_plot_prim *p) {
  return (kip_plot_rect){
      fmin(p->x0, p->x1), fmin(fmin(p->y0, p->y1), fmin(p->b0, p->b1)),
      fmax(p->x0, p->x1), fmax(fmax(p->y0, p->y1), fmax(p->b0, p->b1))};
}

int kip_plot_prim_meets(const kip_plot_prim *p, kip_plot_rect r) {
  if (p->kind == KIP_PRIM_BAND)
    return rects_overlap(band_box(p), r, 0);
  return segment_meets(inflate(r, p->r), p->x0, p->y0, p->x1, p->y1);
}

static const char *prim_name(int kind) {
  switch (kind) {
  case KIP_PRIM_LINE: return "line";
  case KIP_PRIM_POINT: return "point";
  case KIP_PRIM_BAND: return "band";
  case KIP_PRIM_REFERENCE: return "reference line";
  default: return "text";
  }
}

/* ---- checks -------------------------------------------------------------- */

static void fault(kip_plot_fault_fn fn, void *ctx, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
static void fault(kip_plot_fault_fn fn, void *ctx, const char *fmt, ...) {
  char buf[600];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  if (fn)
    fn(ctx, buf);
}

static const char *panel_title(const kip_plot_layout *l, int panel) {
  for (size_t k = 0; k < l->ntexts; k++)
    if (l->text[k].panel == panel && !strcmp(l->text[k].role, "title"))
      return l->text[k].text;
  return "";
}

/* Each legend against every primitive of its panel (one fault a legend). */
static int check_legends(const kip_plot_layout *l, kip_plot_fault_fn fn,
                         void *ctx) {
  int n = 0;
  for (int k = 0; k < l->npanels; k++) {
    const kip_plot_panel *pa = &l->panel[k];
    if (!pa->has_legend)
      continue;
    for (size_t j = 0; j < l->nprims; j++) {
      const kip_plot_prim *p = &l->prim[j];
      if (p->panel != k || !kip_plot_prim_meets(p, pa->legend))
        continue;
      fault(fn, ctx,
            "legend [%.1f %.1f %.1f %.1f] of panel %d '%s' covers a %s "
            "(%.1f,%.1f)-(%.1f,%.1f)",
            pa->legend.x0, pa->legend.y0, pa->legend.x1, pa->legend.y1, k,
            panel_title(l, k), prim_name(p->kind), p->x0, p->y0, p->x1, p->y1);
      n++;
      break;
    }
  }
  return n;
}

static int check_texts(const kip_plot_layout *l, kip_plot_fault_fn fn,
                       void *ctx) {
  int n = 0;
  for (size_t a = 0; a < l->ntexts; a++)
    for (size_t b = a + 1; b < l->ntexts; b++) {
      const kip_plot_textbox *s = &l->text[a], *t = &l->text[b];
      if (!rects_overlap(s->box, t->box, 0.05))
        continue;
      fault(fn, ctx,
            "%s '%s' [%.1f %.1f %.1f %.1f] overlaps %s '%s' [%.1f %.1f %.1f "
            "%.1f]",
            s->role, s->text, s->box.x0, s->box.y0, s->box.x1, s->box.y1,
            t->role, t->text, t->box.x0, t->box.y0, t->box.x1, t->box.y1);
      n++;
    }
  return n;
}

/* Every data point (the ends of lines, the points, the bands' corners;
 * not the reference lines, which run frame to frame) strictly inside its
 * frame: one fault a panel, with how many primitives stray. */
static int prim_inside(const kip_plot_prim *p, kip_plot_rect f, double *px,
                       double *py) {
  double xs[4] = {p->x0, p->x1, p->x0, p->x1};
  double ys[4] = {p->y0, p->y1, p->b0, p->b1};
  for (int c = 0; c < (p->kind == KIP_PRIM_BAND ? 4 : 2); c++)
    if (!(xs[c] > f.x0 && xs[c] < f.x1 && ys[c] > f.y0 && ys[c] < f.y1)) {
      *px = xs[c], *py = ys[c];
      return 0;
    }
  return 1;
}

static int check_inside(const kip_plot_layout *l, kip_plot_fault_fn fn,
                        void *ctx) {
  int n = 0;
  for (int k = 0; k < l->npanels; k++) {
    kip_plot_rect f = l->panel[k].frame;
    size_t out = 0;
    double fx = 0, fy = 0;
    const char *kind = "";
    for (size_t j = 0; j < l->nprims; j++) {
      const kip_plot_prim *p = &l->prim[j];
      double px, py;
      if (p->panel != k || p->kind == KIP_PRIM_REFERENCE ||
          prim_inside(p, f, &px, &py))
        continue;
      if (!out++)
        fx = px, fy = py, kind = prim_name(p->kind);
    }
    if (out) {
      fault(fn, ctx,
            "panel %d '%s': %zu primitives reach its frame [%.1f %.1f %.1f "
            "%.1f] or beyond, the first a %s at (%.1f,%.1f)",
            k, panel_title(l, k), out, f.x0, f.y0, f.x1, f.y1, kind, fx, fy);
      n++;
    }
  }
  return n;
}

int kip_plot_layout_check(const kip_plot_layout *l, int what,
                          kip_plot_fault_fn fn, void *ctx) {
  int n = 0;
  if (l->oom)
    fault(fn, ctx, "the layout record ran out of memory"), n++;
  if (what & KIP_CHECK_LEGENDS)
    n += check_legends(l, fn, ctx);
  if (what & KIP_CHECK_TEXTS)
    n += check_texts(l, fn, ctx);
  if (what & KIP_CHECK_INSIDE)
    n += check_inside(l, fn, ctx);
  return n;
}

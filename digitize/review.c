/* kip-digitize review: a window on each frame the digitizer could not
 * measure, for a person to digitize it by hand.
 *
 * Each flagged frame is shown (OpenCV's highgui, through lib/video) with
 * the fitted lines drawn: the links measured in their colours, a fit that
 * was judged out dashed, a link digitized by hand in white.  The person
 * clicks the two ends of the selected link's tape (keys 1, 2, 3 select the
 * arm, torso, legs; the first link not measured is selected on arrival),
 * or accepts the drawn fit (a), rejects it (r), or undoes the link's
 * correction (u); n or space and p step through the flagged frames, + and
 * - zoom, q or Escape quits.  Every correction is written at once to the
 * corrections file, a whole new file renamed over the old one, so that
 * nothing is lost when the window is closed; the frame is then fitted
 * again with the corrections (a torso given by hand gives the legs their
 * hip) and drawn anew. */
#include "digitize.h"

#include "kip_cli.h"
#include "kip_error.h"

#include <cairo.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

enum { VIEW_W = 1200, VIEW_H = 900 };

typedef struct view {
  dig_review_ctx *x;
  int i;            /* index into the flagged frames */
  int link;         /* the link the clicks are for */
  int zoom;         /* display pixels per image pixel */
  double cx, cy;    /* image point at the view's centre */
  double ox, oy;    /* image point at the view's top-left */
  int have_first;   /* one end clicked */
  double fx, fy;    /* it */
  int dirty;        /* corrections changed since the last save */
  char status[160]; /* the last thing done, shown */
} view;

static const double link_rgb[DIG_NLINKS][3] = {
    {1, 0.25, 0.25}, {0.25, 1, 0.25}, {0.35, 0.55, 1}};

static const char *reason_word(int r) {
  switch (r) {
  case DIG_OK: return "ok";
  case DIG_HIDDEN: return "hidden";
  case DIG_MERGED: return "merged";
  case DIG_AMBIGUOUS: return "ambiguous";
  case DIG_FLAGGED: return "flagged";
  case DIG_DEPENDS: return "depends";
  case DIG_MANUAL: return "manual";
  default: return "?";
  }
}

/* The angles left out for their own sd though their links are fitted
 * (uncert.c's drop_angles): the status line says so, or the frame would
 * read "ok" throughout. */
static const char *imprecise_angles(const dig_frame *f) {
  static const char *const says[8] = {"",
                                      "   (phi: sd over --max-sd)",
                                      "   (theta: sd over --max-sd)",
                                      "   (phi, theta: sd over --max-sd)",
                                      "   (psi: sd over --max-sd)",
                                      "   (phi, psi: sd over --max-sd)",
                                      "   (theta, psi: sd over --max-sd)",
                                      "   (all: sd over --max-sd)"};
  int m = 0;
  for (int a = 0; a < 3; a++)
    if (isnan(f->angle[a]) && f->angle_reason[a] == DIG_HIDDEN &&
        f->fit[dig_angle_link(a, 0)].reason == DIG_OK &&
        f->fit[dig_angle_link(a, 1)].reason == DIG_OK)
      m |= 1 << a;
  return says[m];
}

static int frame_of(const view *v) {
  return v->x->flagged[v->i];
}

static const kip_frame *image_of(const view *v, int j) {
  for (int p = 0; p < v->x->npages; p++)
    if (v->x->pages[p].frame == j)
      return &v->x->pages[p].img;
  return NULL;
}

/* The first link of frame j that is not measured (the arm if all are). */
static int first_missing(const dig_frame *f) {
  for (int k = 0; k < DIG_NLINKS; k++)
    if (!dig_usable(&f->fit[k]))
      return k;
  return DIG_ARM;
}

/* The view's size and origin: the whole frame at the zoom if it fits,
 * else a window of it about the centre (cx, cy). */
static void place_view(view *v, const kip_frame *img, double cx, double cy,
                       int *vw, int *vh) {
  *vw = img->w * v->zoom < VIEW_W ? img->w * v->zoom : VIEW_W;
  *vh = img->h * v->zoom < VIEW_H ? img->h * v->zoom : VIEW_H;
  double hw = 0.5 * *vw / v->zoom, hh = 0.5 * *vh / v->zoom;
  v->ox = fmin(fmax(cx - hw, 0), img->w - 2 * hw);
  v->oy = fmin(fmax(cy - hh, 0), img->h - 2 * hh);
}

static void draw_line(cairo_t *cr, const double *e, const double *rgb,
                      int dashed, double zoom) {
  static const double dash[] = {4, 3};
  cairo_set_source_rgba(cr, rgb[0], rgb[1], rgb[2], 0.95);
  cairo_set_line_width(cr, 1.5 / zoom);
  double d[2] = {dash[0] / zoom, dash[1] / zoom};
  cairo_set_dash(cr, d, dashed ? 2 : 0, 0);
  cairo_move_to(cr, e[0], e[1]);
  cairo_line_to(cr, e[2], e[3]);
  cairo_stroke(cr);
  cairo_set_dash(cr, d, 0, 0);
}

static void draw_text(cairo_t *cr, double x, double y, const char *t) {
  cairo_set_source_rgba(cr, 0, 0, 0, 0.6);
  cairo_text_extents_t te;
  cairo_text_extents(cr, t, &te);
  cairo_rectangle(cr, x - 2, y - te.height - 3, te.x_advance + 4,
                  te.height + 6);
  cairo_fill(cr);
  cairo_set_source_rgb(cr, 1, 1, 0.7);
  cairo_move_to(cr, x, y);
  cairo_show_text(cr, t);
}

/* Why a link may be missing from frame f: its tape smeared over more than
 * DIG_SMEAR_NOTE of its widths in the exposure (dig_smear_summary, from the
 * frames either side), or, where no frame near placed it, the take's tape
 * did in a tenth of its frames (its 90th percentile, S); in widths of the
 * take's tapes, as kip-digitize's note on stderr.  Into t; 0 where no link
 * did. */
static int smear_note(const dig_frame *f, double width, const dig_smear *S,
                      char *t, size_t cap) {
  int len = snprintf(t, cap, "smeared in the exposure:");
  int any = 0;
  for (int k = 0; k < DIG_NLINKS && len < (int)cap; k++) {
    double px = f->smear_px[k];
    int take = isnan(px) && S;
    if (take)
      px = S->p90_px[k];
    if (dig_usable(&f->fit[k]) || !(px > DIG_SMEAR_NOTE * width))
      continue;
    len += snprintf(t + len, cap - (size_t)len,
                    "  %s %.0f px (%.1f tape widths%s)", dig_link_name(k), px,
                    px / width, take ? ", the take's 90th percentile" : "");
    any = 1;
  }
  return any;
}

static int show(view *v, kip_window *win) {
  int j = frame_of(v);
  const kip_frame *img = image_of(v, j);
  const dig_frame *f = &v->x->fr[j];
  int vw, vh;
  place_view(v, img, v->cx, v->cy, &vw, &vh);
  cairo_surface_t *s = cairo_image_surface_create(CAIRO_FORMAT_RGB24, vw, vh);
  cairo_t *cr = cairo_create(s);
  cairo_save(cr);
  cairo_scale(cr, v->zoom, v->zoom);
  cairo_translate(cr, -v->ox, -v->oy);
  dig_draw_frame(cr, img);
  for (int k = 0; k < DIG_NLINKS; k++) {
    const dig_link_fit *g = &f->fit[k];
    static const double white[3] = {1, 1, 1};
    if (g->reason == DIG_MANUAL && g->manual == DIG_MANUAL_VALUE)
      draw_line(cr, g->end, white, 0, v->zoom);
    else if (g->reason == DIG_OK)
      draw_line(cr, g->end, link_rgb[k], 0, v->zoom);
    else if (g->nfull >= 3) /* a fit judged out: there to accept */
      draw_line(cr, g->end, link_rgb[k], 1, v->zoom);
  }
  cairo_set_source_rgb(cr, 1, 0, 1);
  cairo_set_line_width(cr, 1.0 / v->zoom);
  cairo_arc(cr, v->x->R->bx, v->x->R->by, 3.0 / v->zoom, 0, 2 * M_PI);
  cairo_stroke(cr);
  if (v->have_first) {
    double r = 4.0 / v->zoom;
    cairo_set_source_rgb(cr, 1, 1, 1);
    cairo_move_to(cr, v->fx - r, v->fy);
    cairo_line_to(cr, v->fx + r, v->fy);
    cairo_move_to(cr, v->fx, v->fy - r);
    cairo_line_to(cr, v->fx, v->fy + r);
    cairo_stroke(cr);
  }
  cairo_restore(cr);
  char t[256];
  cairo_select_font_face(cr, "sans", CAIRO_FONT_SLANT_NORMAL,
                         CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 13);
  snprintf(t, sizeof t, "frame %d (%d of %d)   arm %s  torso %s  legs %s%s", j,
           v->i + 1, v->x->nflagged, reason_word(f->fit[0].reason),
           reason_word(f->fit[1].reason), reason_word(f->fit[2].reason),
           imprecise_angles(f));
  draw_text(cr, 6, 18, t);
  snprintf(t, sizeof t,
           "%s: click its two ends   1 2 3 link   a accept  r reject  u undo"
           "   n p frame   + - zoom   q quit",
           dig_link_name(v->link));
  draw_text(cr, 6, vh - 8, t);
  if (v->status[0])
    draw_text(cr, 6, 38, v->status);
  if (smear_note(f, v->x->R->width, v->x->smear, t, sizeof t))
    draw_text(cr, 6, v->status[0] ? 58 : 38, t);
  cairo_destroy(cr);
  cairo_surface_flush(s);
  int st = cairo_surface_status(s) != CAIRO_STATUS_SUCCESS
               ? kip_error(KIP_ESYSTEM, "cairo: %s",
                           cairo_status_to_string(cairo_surface_status(s)))
               : kip_window_show(win, cairo_image_surface_get_data(s), vw, vh,
                                 cairo_image_surface_get_stride(s));
  cairo_surface_destroy(s);
  return st;
}

/* Save the corrections and fit the frame again with them. */
static int changed(view *v) {
  dig_review_ctx *x = v->x;
  int st = dig_corrections_write(x->corrections_path, x->C, x->take_path);
  if (st)
    return st;
  dig_refit_frame(x->fr, x->n, frame_of(v), x->pool, x->G, x->R, x->C,
                  x->click_sd);
  x->saved++;
  return KIP_OK;
}

static int set_correction(view *v, double x1, double y1, double x2, double y2) {
  dig_correction c = {frame_of(v), v->link, x1, y1, x2, y2};
  int st = dig_corrections_set(v->x->C, &c);
  if (!st)
    st = changed(v);
  return st;
}

static void go_to(view *v, int i) {
  if (i < 0 || i >= v->x->nflagged)
    return;
  v->i = i;
  v->have_first = 0;
  const kip_frame *img = image_of(v, frame_of(v));
  v->cx = 0.5 * img->w, v->cy = 0.5 * img->h; /* centred on arrival */
  v->link = first_missing(&v->x->fr[frame_of(v)]);
}

/* One key; returns 1 to quit. */
static int key(view *v, int k, int *st) {
  kip_progress("kip-digitize review: frame %d: key %d", frame_of(v), k);
  const dig_link_fit *g = &v->x->fr[frame_of(v)].fit[v->link];
  v->status[0] = '\0';
  switch (k) {
  case 'q':
  case 27: return 1;
  case 'n':
  case ' ': go_to(v, v->i + 1); break;
  case 'p': go_to(v, v->i - 1); break;
  case '1':
  case '2':
  case '3':
    v->link = k - '1';
    v->have_first = 0;
    break;
  case '+':
  case '=':
    if (v->zoom < 8)
      v->zoom++;
    break;
  case '-':
    if (v->zoom > 1)
      v->zoom--;
    break;
  case 'a':
    if (g->nfull >= 3 || (g->reason == DIG_MANUAL && g->manual)) {
      *st = set_correction(v, g->end[0], g->end[1], g->end[2], g->end[3]);
      snprintf(v->status, sizeof v->status, "%s accepted",
               dig_link_name(v->link));
    } else
      snprintf(v->status, sizeof v->status, "%s: no fit to accept",
               dig_link_name(v->link));
    break;
  case 'r':
    *st = set_correction(v, NAN, NAN, NAN, NAN);
    snprintf(v->status, sizeof v->status, "%s rejected",
             dig_link_name(v->link));
    break;
  case 'u':
    dig_corrections_remove(v->x->C, frame_of(v), v->link);
    *st = changed(v);
    v->have_first = 0;
    snprintf(v->status, sizeof v->status, "%s: correction undone",
             dig_link_name(v->link));
    break;
  default: break;
  }
  return 0;
}

static void click(view *v, int x, int y, int *st) {
  double ix = v->ox + (x + 0.5) / v->zoom, iy = v->oy + (y + 0.5) / v->zoom;
  kip_progress("kip-digitize review: frame %d, %s: click at %.2f,%.2f",
               frame_of(v), dig_link_name(v->link), ix, iy);
  if (!v->have_first) {
    v->have_first = 1;
    v->fx = ix, v->fy = iy;
    v->cx = ix, v->cy = iy; /* zooming in keeps the end in view */
    snprintf(v->status, sizeof v->status, "%s: one end at %.1f,%.1f",
             dig_link_name(v->link), ix, iy);
    return;
  }
  v->have_first = 0;
  if (hypot(ix - v->fx, iy - v->fy) < 2) {
    snprintf(v->status, sizeof v->status, "the ends are too close");
    return;
  }
  *st = set_correction(v, v->fx, v->fy, ix, iy);
  snprintf(v->status, sizeof v->status, "%s digitized by hand",
           dig_link_name(v->link));
  /* on to the next link the chain still misses, in this frame */
  v->link = first_missing(&v->x->fr[frame_of(v)]);
}

int dig_review(dig_review_ctx *x) {
  if (x->nflagged == 0)
    return KIP_OK;
  kip_window *win;
  char title[256];
  snprintf(title, sizeof title, "kip-digitize review: %s", x->take_path);
  int st = kip_window_open(title, &win);
  if (st)
    return st;
  view v;
  memset(&v, 0, sizeof v);
  v.x = x;
  const kip_frame *img = image_of(&v, x->flagged[0]);
  v.zoom =
      x->zoom ? x->zoom : (int)fmax(1, fmin(VIEW_W / img->w, VIEW_H / img->h));
  if (v.zoom > 8)
    v.zoom = 8;
  go_to(&v, 0);
  st = show(&v, win);
  while (!st) {
    int kind, k, cx, cy;
    st = kip_window_wait(win, 50, &kind, &k, &cx, &cy);
    if (st || kind == KIP_WIN_CLOSED)
      break;
    if (kind == KIP_WIN_NONE)
      continue;
    if (kind == KIP_WIN_KEY && key(&v, k, &st))
      break;
    if (kind == KIP_WIN_CLICK)
      click(&v, cx, cy, &st);
    if (!st)
      st = show(&v, win);
  }
  kip_window_close(win);
  return st;
}

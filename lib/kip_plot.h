/* kip_plot: the figures of kipup, drawn with cairo, their text set by
 * Pango.
 *
 * One visual style for every plot: a small palette that survives grey-scale
 * printing (colours differ in lightness and every series has its own dash
 * pattern too), readable fonts, ticks at 1-2-5 steps, axis labels with
 * units, and legends placed where they cover no data.  A figure is drawn by
 * a function on a cairo context, so the same code makes a PDF page and a
 * PNG.
 *
 * Text: every string kip_plot draws (titles, axis, tick and legend labels,
 * kip_axes_text, kip_text_block) may be Pango markup: "&#952;" or the
 * UTF-8 "θ", "ψ<sub>1</sub>", "±", "°", "kg m²"; a string that is not
 * valid markup (a plain "a < b & c") is drawn as it is.  The text log and
 * the layout record get the plain text, markup stripped.  The font is
 * DejaVu Sans (Debian's fonts-dejavu-core), or fontconfig's nearest.
 *
 * A panel is drawn whole by kip_axes_end: kip_axes_begin fixes its ranges,
 * kip_axes_line, _points, _band, _hline, _vline and _text keep what to
 * draw, and kip_axes_end chooses where the legend goes (where it covers no
 * data, growing the y range at the top to make room when no place is
 * free), then draws the grid, the frame, the labels, the data and the
 * legend.  So every kip_axes_begin needs its kip_axes_end (which frees
 * what was kept), and kip_axes_px/py give the final positions only after
 * kip_axes_end: a figure that draws on a panel with cairo itself does so
 * after it. */
#ifndef KIP_PLOT_H
#define KIP_PLOT_H

#include "kip_outfile.h"

#include <cairo.h>
#include <stddef.h>

typedef struct kip_style {
  double r, g, b;
  double width;   /* pt */
  double dash[4]; /* pt, on/off; ndash = 0: solid */
  int ndash;
  int marker; /* 0 none, 1 circle, 2 square, 3 triangle */
} kip_style;

/* The k-th series style of the palette (cycles). */
kip_style kip_style_series(int k);
/* A light fill for +-sd bands of series k. */
kip_style kip_style_band(int k);
/* A limit, stop or reference line belonging to series k (k < 0: to none,
 * a dark grey): series k's colour darkened, thinner, in short dashes no
 * series uses, dark enough to read on paper; give it a label so that it
 * appears in the legend. */
kip_style kip_style_reference(int k);

enum { KIP_LEGEND_MAX = 12 };

struct kip_axes_op; /* what a panel will draw (kip_plot.c) */

typedef struct kip_axes {
  cairo_t *cr;
  double x, y, w, h;             /* plot area on the page, pt */
  double xmin, xmax, ymin, ymax; /* data range (final after kip_axes_end) */
  double xstep, ystep;           /* tick steps */
  int nlegend;
  char legend_text[KIP_LEGEND_MAX][160];
  kip_style legend_style[KIP_LEGEND_MAX];
  int legend_is_band[KIP_LEGEND_MAX];
  size_t drawn_points; /* finite points drawn (for tests) */
  double title_w;      /* pt taken by the title above the panel */
  int panel;           /* its index in the layout record (-1: none) */
  int nice_y;          /* the y range may be rounded after growing */
  char xlabel[200], ylabel[200], title[240];
  /* What kip_axes_end draws, kept by the drawing calls. */
  struct kip_axes_op *ops;
  int nops, capops;
} kip_axes;

/* Data ranges: start with kip_range_init, grow with kip_range_add, then
 * pad to nice limits inside kip_axes_begin. */
typedef struct kip_range {
  double lo, hi;
} kip_range;
/* cairo's stream writer into the FILE * given as the closure. */
cairo_status_t kip_plot_to_file(void *closure, const unsigned char *data,
                                unsigned int len);
/* The surface as a PNG at path, through a temporary and a rename
 * (kip_outfile); errors name the path. */
int kip_plot_write_png(cairo_surface_t *s, const char *path);
/* The same, finished in out's temporary but not put in place, for PNGs
 * that commit together with other outputs (kip_outfile_publish). */
int kip_plot_finish_png(cairo_surface_t *s, const char *path, kip_outfile *out,
                        kip_outfile_ready *r);
/* A PDF surface's creation date: SOURCE_DATE_EPOCH when set (the
 * reproducible-builds convention), else a fixed date; never the clock, so
 * the same inputs give the same bytes (tests/cli/determinism.sh). */
void kip_plot_pdf_date(cairo_surface_t *pdf);

void kip_range_init(kip_range *r);
void kip_range_add(kip_range *r, const double *v, size_t n);
void kip_range_add_value(kip_range *r, double v);

/* A panel at (x, y, w, h) on the page: its frame, ticks, grid and labels
 * (drawn by kip_axes_end).  nice: pad the ranges a little (2.5 %, at
 * least 3 pt) so no data lie on the frame, then extend each end to a tick
 * mark when that adds at most 8 % of the span, else to the next minor
 * tick (a fifth of a step; a quarter of a 2-step); the x tick step is
 * widened until its labels do not touch.  !nice: the ranges as given. */
void kip_axes_begin(kip_axes *ax, cairo_t *cr, double x, double y, double w,
                    double h, kip_range xr, kip_range yr, int nice,
                    const char *xlabel, const char *ylabel, const char *title);
/* Sibling panels (stacked ones sharing the time axis, or side by side
 * sharing y): one range and one tick step for the shared axis, fixed from
 * the union of every panel's data before the first panel is begun:
 *
 *   kip_range t = ...;  (every panel's times)
 *   kip_axes_shared sh = kip_axes_share(t, w, KIP_SHARE_X);
 *   for each panel p:
 *     kip_axes_begin_shared(&ax, cr, x, y_p, w, h_p, &sh, NULL, t, yr_p,
 *                           xlabel_p, ylabel_p, title_p);
 *
 * what = KIP_SHARE_X: r is the x data and len the panels' width (pt);
 * KIP_SHARE_Y: r is the y data and len their height.  Use two shares for
 * both axes.  The range is padded and rounded as kip_axes_begin's nice
 * one.  A panel whose legend needs room grows its y range at the top even
 * when y is shared; its y tick step stays the shared one. */
enum { KIP_SHARE_X = 1, KIP_SHARE_Y = 2 };
typedef struct kip_axes_shared {
  int what;
  kip_range r;
  double step;
} kip_axes_shared;
kip_axes_shared kip_axes_share(kip_range r, double len, int what);
/* kip_axes_begin with x and/or y taken from shares (NULL: none): xs must
 * be a KIP_SHARE_X share, ys a KIP_SHARE_Y one; the other axis is xr or yr
 * made nice as kip_axes_begin's. */
void kip_axes_begin_shared(kip_axes *ax, cairo_t *cr, double x, double y,
                           double w, double h, const kip_axes_shared *xs,
                           const kip_axes_shared *ys, kip_range xr,
                           kip_range yr, const char *xlabel, const char *ylabel,
                           const char *title);

/* A line through (x[i], y[i]); NaN breaks it.  label may be NULL. */
void kip_axes_line(kip_axes *ax, const double *x, const double *y, size_t n,
                   kip_style s, const char *label);
/* Markers only. */
void kip_axes_points(kip_axes *ax, const double *x, const double *y, size_t n,
                     kip_style s, const char *label);
/* A filled band between lo and hi. */
void kip_axes_band(kip_axes *ax, const double *x, const double *lo,
                   const double *hi, size_t n, kip_style s, const char *label);
/* A horizontal or vertical reference line across the panel (recorded as
 * KIP_PRIM_REFERENCE); with a label it has a legend entry. */
void kip_axes_hline(kip_axes *ax, double y, kip_style s, const char *label);
void kip_axes_vline(kip_axes *ax, double x, kip_style s, const char *label);
/* Text at data coordinates. */
void kip_axes_text(kip_axes *ax, double x, double y, const char *text);
/* Draws the panel and its legend: at the first of the four inner corners
 * and the middles of the four edges where the legend's box (with a 2 pt
 * clearance) meets no segment, point, band piece, reference line or text
 * of the panel, its entries in one column, else in as many columns as
 * fit the frame's width; if no place is free, the y range grows at the
 * top by the legend's rows and the legend goes there, above all data
 * (vertical reference lines then stop below it).  Frees what the panel
 * kept. */
void kip_axes_end(kip_axes *ax);

/* Data to page coordinates. */
double kip_axes_px(const kip_axes *ax, double x);
double kip_axes_py(const kip_axes *ax, double y);

/* Every text drawn on one surface, passed to fn as it is drawn (role:
 * "title", "xlabel", "ylabel", "legend", "text"), so that a program can
 * list its labels for a reader or a test without parsing the PDF; text
 * measured on other surfaces (scratch surfaces for layout) is not passed.
 * NULL surface: none.  One surface at a time: the report draws one. */
typedef void (*kip_plot_text_fn)(void *ctx, const char *role, const char *text);
void kip_plot_log_text(cairo_surface_t *s, kip_plot_text_fn fn, void *ctx);

/* The boxes a figure draws (axes frames, tick and axis labels, titles,
 * legends, text blocks, and what a figure notes itself), united in device
 * coordinates of one surface, so that a PNG can be cropped to its figure.
 * Recording draws nothing: a PDF is the same with or without it.  NULL
 * surface: none.  One surface at a time. */
typedef struct kip_plot_box {
  double x0, y0, x1, y1; /* device units; empty while n == 0 */
  int n;
} kip_plot_box;
void kip_plot_record_boxes(cairo_surface_t *s, kip_plot_box *box);
/* A rectangle in cr's user space, added to the record when there is one
 * for cr's surface (for what a figure draws without kip_plot). */
void kip_plot_note_box(cairo_t *cr, double x, double y, double w, double h);

/* Wrapped text (Pango markup or plain, newlines kept) in a box of width w
 * starting at (x, y), lines 1.3 size apart, the first baseline at
 * y + size; returns the height used (size + lines * 1.3 size).  size in
 * pt. */
double kip_text_block(cairo_t *cr, double x, double y, double w, double size,
                      int bold, const char *text);
/* The same for text that must read as written (command lines, paths):
 * monospace, never typeset (no "phi" set as a symbol), not markup. */
double kip_text_verbatim(cairo_t *cr, double x, double y, double w, double size,
                         const char *text);

/* ---- the layout record: what was drawn where, for tests and checks ----
 * kip_plot_record_layout(s, l) keeps, for every panel drawn on surface s,
 * its frame, tick steps and legend box, every data primitive (each line
 * segment, point, band piece and reference line, with its half width),
 * and every text's box (ink extents) with its role ("title", "xlabel",
 * "ylabel", "tick", "legend" for a legend's whole box, "text" for
 * kip_axes_text, "block" for kip_text_block), all in device units of s.
 * Recording draws nothing.  NULL surface: stop.  One surface at a time.
 * kip-report --check-layout and tests/test_plot_layout.c read it. */
typedef struct kip_plot_rect {
  double x0, y0, x1, y1;
} kip_plot_rect;
enum {
  KIP_PRIM_LINE,     /* a segment (x0,y0)-(x1,y1) of a polyline */
  KIP_PRIM_POINT,    /* a marker at (x0,y0) = (x1,y1) */
  KIP_PRIM_BAND,     /* a band piece: edges (x0,y0)-(x1,y1), (x0,b0)-(x1,b1) */
  KIP_PRIM_REFERENCE /* a reference line across the panel (hline, vline) */
};
typedef struct kip_plot_prim {
  int kind, panel;
  double x0, y0, x1, y1, b0, b1;
  double r; /* half the stroke's width, or the marker's radius (device) */
} kip_plot_prim;
typedef struct kip_plot_panel {
  kip_plot_rect frame, legend; /* legend: valid when has_legend */
  int has_legend;
  double xstep, ystep; /* the tick steps, data units */
} kip_plot_panel;
typedef struct kip_plot_textbox {
  kip_plot_rect box;
  int panel; /* -1: not a panel's (kip_text_block) */
  char role[8];
  char text[96]; /* plain text (markup stripped), cut */
} kip_plot_textbox;
typedef struct kip_plot_layout {
  kip_plot_panel *panel;
  kip_plot_prim *prim;
  kip_plot_textbox *text;
  int npanels;
  size_t nprims, ntexts;
  size_t cappanels, capprims, captexts;
  int oom; /* a record was dropped for want of memory */
} kip_plot_layout;
/* Start with a zeroed layout; reset empties it (keeps its memory), free
 * releases it. */
void kip_plot_record_layout(cairo_surface_t *s, kip_plot_layout *l);
void kip_plot_layout_reset(kip_plot_layout *l);
void kip_plot_layout_free(kip_plot_layout *l);
/* Whether primitive p touches rectangle r (a segment or point inflated by
 * its half width; a band piece by its bounding box). */
int kip_plot_prim_meets(const kip_plot_prim *p, kip_plot_rect r);
/* The faults of a layout, each passed to fn as a sentence naming the two
 * boxes (or the box and the primitive); returns how many.  what: */
enum {
  KIP_CHECK_LEGENDS = 1, /* a legend over any primitive of its panel */
  KIP_CHECK_TEXTS = 2,   /* two text boxes overlapping */
  KIP_CHECK_INSIDE = 4   /* a data point on or outside its frame */
};
typedef void (*kip_plot_fault_fn)(void *ctx, const char *fault);
int kip_plot_layout_check(const kip_plot_layout *l, int what,
                          kip_plot_fault_fn fn, void *ctx);

/* Lets go of Pango's font map that kip_plot's text filled (cairo's and
 * fontconfig's caches stay reachable until exit): call once, at the end
 * of a program that drew text, after every surface is destroyed.  Text
 * may be drawn again after it. */
void kip_plot_release(void);

#endif

/* --overlay: every n-th frame with the fitted link lines, the bar and the
 * vertical reference drawn on it, one PDF page per frame, so a person can
 * check the tracking at a glance.  --overlay-png: four of those frames,
 * spread over the take, on one PNG sheet, because the report (cairo) can
 * place a PNG but cannot read a PDF. */
#include "digitize.h"

#include "kip_error.h"
#include "kip_outfile.h"
#include "kip_plot.h"

#include <cairo-pdf.h>
#include <cairo.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

/* Under LeakSanitizer (make SANITIZE=1): fontconfig, which cairo's text
 * calls load, loses a few hundred bytes of its own pattern cache at exit
 * (libfontconfig 2.14), and D-Bus, which Qt opens under the review's
 * highgui window, keeps a buffer of its connection.  Those leaks are
 * suppressed by name here, as the sanitizer's documented default hook, so
 * that ours stay visible; the same lines are in tests/lsan.supp for runs
 * with LSAN_OPTIONS. */
const char *__lsan_default_suppressions(void);
const char *__lsan_default_suppressions(void) {
  return "leak:libfontconfig.so\nleak:libdbus-1.so\n";
}

void dig_draw_frame(cairo_t *cr, const kip_frame *img) {
  cairo_surface_t *s =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, img->w, img->h);
  unsigned char *d = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < img->h; y++) {
    uint32_t *row = (uint32_t *)(d + (size_t)y * stride);
    for (int x = 0; x < img->w; x++) {
      uint32_t g = img->px[(size_t)y * img->w + x];
      row[x] = g << 16 | g << 8 | g;
    }
  }
  cairo_surface_mark_dirty(s);
  cairo_set_source_surface(cr, s, 0, 0);
  cairo_pattern_set_filter(cairo_get_source(cr), CAIRO_FILTER_NEAREST);
  cairo_paint(cr);
  cairo_surface_destroy(s);
}

/* A fitted line from its first to its last cross-section, a little
 * beyond both. */
static void line(cairo_t *cr, const dig_link_fit *f, double r, double g,
                 double b) {
  const double *e = f->end;
  cairo_set_source_rgba(cr, r, g, b, 0.9);
  cairo_set_line_width(cr, 0.6);
  cairo_move_to(cr, e[0] - 4 * f->line.ux, e[1] - 4 * f->line.uy);
  cairo_line_to(cr, e[2] + 4 * f->line.ux, e[3] + 4 * f->line.uy);
  cairo_stroke(cr);
}

static void page(cairo_t *cr, const dig_overlay_page *p, const dig_frame *f,
                 const dig_refs *R, const dig_geom *G, double edge_x,
                 int height) {
  (void)G;
  dig_draw_frame(cr, &p->img);
  /* vertical reference through the edge */
  double ym = 0.5 * height;
  cairo_set_source_rgba(cr, 1, 0.8, 0, 0.8);
  cairo_set_line_width(cr, 0.5);
  double t = 0.5 * height / fabs(R->vy);
  cairo_move_to(cr, edge_x - t * R->vx, ym - t * R->vy);
  cairo_line_to(cr, edge_x + t * R->vx, ym + t * R->vy);
  cairo_stroke(cr);
  static const double col[3][3] = {{1, 0.2, 0.2}, {0.2, 1, 0.2}, {0.3, 0.5, 1}};
  for (int k = 0; k < DIG_NLINKS; k++)
    if (f->fit[k].reason == DIG_OK)
      line(cr, &f->fit[k], col[k][0], col[k][1], col[k][2]);
    else if (dig_usable(&f->fit[k])) /* by hand */
      line(cr, &f->fit[k], 1, 1, 1);
  cairo_set_source_rgba(cr, 1, 0, 1, 0.9);
  cairo_arc(cr, R->bx, R->by, 2.5, 0, 2 * M_PI);
  cairo_stroke(cr);
  char buf[160];
  snprintf(buf, sizeof buf, "frame %d  phi %.2f  theta %.2f  psi %.2f deg",
           p->frame, f->angle[0] * 180 / M_PI, f->angle[1] * 180 / M_PI,
           f->angle[2] * 180 / M_PI);
  cairo_set_source_rgb(cr, 1, 1, 0.6);
  cairo_select_font_face(cr, "sans", CAIRO_FONT_SLANT_NORMAL,
                         CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(cr, 8);
  cairo_move_to(cr, 4, height - 4);
  cairo_show_text(cr, buf);
}

static int ends_with(const char *s, const char *suffix) {
  size_t n = strlen(s), k = strlen(suffix);
  return n >= k && strcmp(s + n - k, suffix) == 0;
}

/* The PNG sheet: SHEET_COLS x SHEET_ROWS pages at SHEET_SCALE, the first
 * and the last page and evenly spaced ones between. */
enum { SHEET_COLS = 2, SHEET_ROWS = 2 };
#define SHEET_SCALE 1.5

static int write_sheet(const char *path, const dig_overlay_page *pages, int n,
                       const dig_frame *fr, const dig_refs *R,
                       const dig_geom *G, double edge_x, int height) {
  if (n == 0)
    return kip_error(KIP_EINPUT, "%s: no frames to draw", path);
  int cells = SHEET_COLS * SHEET_ROWS, show = n < cells ? n : cells;
  int w = pages[0].img.w, h = pages[0].img.h;
  int cw = (int)(SHEET_SCALE * w), ch = (int)(SHEET_SCALE * h);
  cairo_surface_t *s = cairo_image_surface_create(
      CAIRO_FORMAT_RGB24, SHEET_COLS * cw + SHEET_COLS - 1,
      SHEET_ROWS * ch + SHEET_ROWS - 1);
  cairo_t *cr = cairo_create(s);
  cairo_set_source_rgb(cr, 1, 1, 1); /* the 1 px gutters */
  cairo_paint(cr);
  for (int k = 0; k < show; k++) {
    int i = show > 1 ? (int)lround((double)k * (n - 1) / (show - 1)) : 0;
    cairo_save(cr);
    cairo_translate(cr, (k % SHEET_COLS) * (cw + 1),
                    (k / SHEET_COLS) * (ch + 1));
    cairo_scale(cr, SHEET_SCALE, SHEET_SCALE);
    page(cr, &pages[i], &fr[pages[i].frame], R, G, edge_x, height);
    cairo_restore(cr);
  }
  cairo_destroy(cr);
  int st = cairo_surface_status(s) != CAIRO_STATUS_SUCCESS
               ? kip_error(KIP_ESYSTEM, "%s: cairo: %s", path,
                           cairo_status_to_string(cairo_surface_status(s)))
               : kip_plot_write_png(s, path);
  cairo_surface_destroy(s);
  return st;
}

int dig_overlay_write(const char *path, const dig_overlay_page *pages, int n,
                      const dig_frame *fr, const dig_refs *R, const dig_geom *G,
                      double edge_x, int height) {
  if (ends_with(path, ".png"))
    return write_sheet(path, pages, n, fr, R, G, edge_x, height);
  kip_outfile out;
  int st = kip_outfile_open(&out, path);
  if (st)
    return st;
  int w = n ? pages[0].img.w : 16, h = n ? pages[0].img.h : 16;
  cairo_surface_t *s = cairo_pdf_surface_create_for_stream(
      kip_plot_to_file, out.fp, 2.0 * w, 2.0 * h);
  kip_plot_pdf_date(s);
  cairo_t *cr = cairo_create(s);
  cairo_scale(cr, 2, 2);
  for (int i = 0; i < n; i++) {
    page(cr, &pages[i], &fr[pages[i].frame], R, G, edge_x, height);
    cairo_show_page(cr);
  }
  cairo_destroy(cr);
  cairo_surface_finish(s);
  cairo_status_t cst = cairo_surface_status(s);
  cairo_surface_destroy(s);
  if (cst != CAIRO_STATUS_SUCCESS) {
    kip_outfile_abort(&out);
    return kip_error(KIP_ESYSTEM, "%s: cairo: %s", path,
                     cairo_status_to_string(cst));
  }
  return kip_outfile_commit(&out);
}

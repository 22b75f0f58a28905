/* png_edges PNG: "W H LEFT TOP RIGHT BOTTOM", the image's size and, from
 * each edge, how many pixels in the nearest non-white one lies (the size
 * in that direction when the image is all white); for
 * tests/cli/report_labels.sh, which checks that a figure's PNG is cropped to
 * the figure with a small margin.  Exit 1 if the PNG cannot be read. */
#include <cairo.h>
#include <stdint.h>
#include <stdio.h>

static int white(const unsigned char *row, int x) {
  uint32_t p = ((const uint32_t *)row)[x] & 0xffffff;
  return p == 0xffffff;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fputs("usage: png_edges PNG\n", stderr);
    return 2;
  }
  cairo_surface_t *s = cairo_image_surface_create_from_png(argv[1]);
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    fprintf(stderr, "%s: cannot read the PNG\n", argv[1]);
    return 1;
  }
  cairo_surface_flush(s);
  int w = cairo_image_surface_get_width(s),
      h = cairo_image_surface_get_height(s);
  int stride = cairo_image_surface_get_stride(s);
  const unsigned char *d = cairo_image_surface_get_data(s);
  int left = w, right = w, top = h, bottom = h;
  for (int y = 0; y < h; y++)
    for (int x = 0; x < w; x++)
      if (!white(d + (size_t)y * stride, x)) {
        if (x < left)
          left = x;
        if (w - 1 - x < right)
          right = w - 1 - x;
        if (y < top)
          top = y;
        if (h - 1 - y < bottom)
          bottom = h - 1 - y;
      }
  printf("%d %d %d %d %d %d\n", w, h, left, top, right, bottom);
  cairo_surface_destroy(s);
  cairo_debug_reset_static_data();
  return 0;
}

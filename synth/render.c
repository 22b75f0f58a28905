/* One frame: the scene drawn with cairo (anti-aliased shapes) at several
 * instants inside the open shutter and averaged (motion blur), the lamp at
 * the brightness of the flash light it caught, vignetting, sensor noise.
 * Compression is left to the writer (MJPG) or done by a JPEG round trip
 * (PNG sequences), so every take carries a lossy codec's artefacts. */
#include "synth.h"

#include "kip_error.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

static int make_background(synth_renderer *r);

int synth_renderer_init(synth_renderer *r, const synth_scene *sc,
                        const synth_body *b) {
  memset(r, 0, sizeof *r);
  r->sc = sc;
  r->body = b;
  r->surf =
      cairo_image_surface_create(CAIRO_FORMAT_RGB24, sc->width, sc->height);
  r->acc = malloc(sizeof *r->acc * (size_t)sc->width * (size_t)sc->height);
  if (cairo_surface_status(r->surf) != CAIRO_STATUS_SUCCESS || !r->acc) {
    synth_renderer_free(r);
    return kip_error(KIP_ESYSTEM, "out of memory for a %dx%d frame", sc->width,
                     sc->height);
  }
  int st = KIP_OK;
  if (sc->texture > 0 || sc->gradient_x != 0 || sc->gradient_y != 0)
    st = make_background(r);
  if (st)
    synth_renderer_free(r);
  return st;
}

void synth_renderer_free(synth_renderer *r) {
  if (r->surf)
    cairo_surface_destroy(r->surf);
  if (r->bg)
    cairo_surface_destroy(r->bg);
  if (r->mask)
    cairo_surface_destroy(r->mask);
  free(r->acc);
  memset(r, 0, sizeof *r);
}

/* World metres, the bar at the origin, y up, rolled with the camera. */
static void world(cairo_t *cr, const synth_scene *sc) {
  cairo_identity_matrix(cr);
  cairo_translate(cr, sc->bar_x, sc->bar_y);
  cairo_scale(cr, sc->ppm, -sc->ppm);
  cairo_rotate(cr, sc->roll);
}

static void flat_background(cairo_t *cr, const synth_scene *sc) {
  cairo_identity_matrix(cr);
  cairo_set_source_rgb(cr, sc->bg_left / 255, sc->bg_left / 255,
                       sc->bg_left / 255);
  cairo_paint(cr);
  /* The window: everything right of a true vertical, sharp edge. */
  world(cr, sc);
  double big = 4.0 * (sc->width + sc->height) / sc->ppm;
  cairo_rectangle(cr, sc->window_x / sc->ppm, -big, 2 * big, 2 * big);
  cairo_set_source_rgb(cr, sc->bg_right / 255, sc->bg_right / 255,
                       sc->bg_right / 255);
  cairo_fill(cr);
}

/* A deterministic hash of a lattice point and the seed, in [0, 1). */
static double lattice(long ix, long iy, unsigned long long seed) {
  unsigned long long h = seed * 0x9E3779B97F4A7C15ULL;
  h ^= (unsigned long long)ix * 0xC2B2AE3D27D4EB4FULL;
  h ^= (unsigned long long)iy * 0x165667B19E3779F9ULL;
  h ^= h >> 29, h *= 0xBF58476D1CE4E5B9ULL, h ^= h >> 32;
  return (double)(h >> 11) / 9007199254740992.0;
}

/* Value noise: random levels on a lattice texture_scale px apart,
 * interpolated smoothly, in [-1, 1]: a plaster wall's blotches, not
 * pixel noise, so it survives the median of the still background. */
static double texture_at(const synth_scene *sc, double x, double y) {
  double u = x / sc->texture_scale, v = y / sc->texture_scale;
  long ix = (long)floor(u), iy = (long)floor(v);
  double fx = u - ix, fy = v - iy;
  fx = fx * fx * (3 - 2 * fx), fy = fy * fy * (3 - 2 * fy);
  double a = lattice(ix, iy, sc->seed), b = lattice(ix + 1, iy, sc->seed);
  double c = lattice(ix, iy + 1, sc->seed),
         d = lattice(ix + 1, iy + 1, sc->seed);
  double t = (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
  return 2 * t - 1;
}

/* The textured or graded background, drawn once: the flat one, then the
 * texture and the light gradient on top of it. */
static int make_background(synth_renderer *r) {
  const synth_scene *sc = r->sc;
  r->bg = cairo_image_surface_create(CAIRO_FORMAT_RGB24, sc->width, sc->height);
  if (cairo_surface_status(r->bg) != CAIRO_STATUS_SUCCESS)
    return kip_error(KIP_ESYSTEM, "out of memory for a %dx%d frame", sc->width,
                     sc->height);
  cairo_t *cr = cairo_create(r->bg);
  flat_background(cr, sc);
  cairo_destroy(cr);
  cairo_surface_flush(r->bg);
  unsigned char *data = cairo_image_surface_get_data(r->bg);
  int stride = cairo_image_surface_get_stride(r->bg);
  for (int y = 0; y < sc->height; y++) {
    uint32_t *row = (uint32_t *)(data + (size_t)y * stride);
    for (int x = 0; x < sc->width; x++) {
      double g = (row[x] >> 8) & 0xff;
      g += sc->texture * texture_at(sc, x + 0.5, y + 0.5);
      g += sc->gradient_x * ((x + 0.5) / sc->width - 0.5);
      g += sc->gradient_y * ((y + 0.5) / sc->height - 0.5);
      uint32_t v = (uint32_t)lround(g < 0 ? 0 : g > 255 ? 255 : g);
      row[x] = v << 16 | v << 8 | v;
    }
  }
  cairo_surface_mark_dirty(r->bg);
  return KIP_OK;
}

static void background(cairo_t *cr, const synth_renderer *r) {
  if (!r->bg) {
    flat_background(cr, r->sc);
    return;
  }
  cairo_identity_matrix(cr);
  cairo_set_source_surface(cr, r->bg, 0, 0);
  cairo_paint(cr);
}

static void lamp(cairo_t *cr, const synth_scene *sc, double fraction) {
  double f = fraction > 1 ? 1 : fraction;
  double g = (sc->lamp_off + (sc->lamp_on - sc->lamp_off) * f) / 255;
  cairo_identity_matrix(cr);
  cairo_set_source_rgb(cr, g, g, g);
  cairo_arc(cr, sc->lamp_x, sc->lamp_y, sc->lamp_r, 0, 2 * M_PI);
  cairo_fill(cr);
}

static void accumulate(synth_renderer *r, double weight) {
  cairo_surface_flush(r->surf);
  const unsigned char *data = cairo_image_surface_get_data(r->surf);
  int stride = cairo_image_surface_get_stride(r->surf);
  int w = r->sc->width, h = r->sc->height;
  for (int y = 0; y < h; y++) {
    const uint32_t *row = (const uint32_t *)(data + (size_t)y * stride);
    float *a = r->acc + (size_t)y * w;
    for (int x = 0; x < w; x++)
      a[x] += (float)(weight * ((row[x] >> 8) & 0xff));
  }
}

static void vignette(synth_renderer *r) {
  const synth_scene *sc = r->sc;
  double cx = 0.5 * sc->width, cy = 0.5 * sc->height;
  double r2max = cx * cx + cy * cy;
  for (int y = 0; y < sc->height; y++)
    for (int x = 0; x < sc->width; x++) {
      double dx = x + 0.5 - cx, dy = y + 0.5 - cy;
      r->acc[(size_t)y * sc->width + x] *=
          (float)(1 - sc->vignetting * (dx * dx + dy * dy) / r2max);
    }
}

int synth_render(synth_renderer *r, const synth_shot *shot, kip_frame *out) {
  const synth_scene *sc = r->sc;
  size_t n = (size_t)sc->width * (size_t)sc->height;
  memset(r->acc, 0, n * sizeof *r->acc);
  cairo_t *cr = cairo_create(r->surf);
  int S = shot->motion ? sc->subframes : 1;
  for (int s = 0; s < S; s++) {
    background(cr, r);
    world(cr, sc);
    if (shot->motion) {
      synth_pose p;
      double t = shot->t_open + (s + 0.5) / S * shot->exposure;
      synth_motion_pose(shot->motion, t, &p);
      synth_body_draw(cr, r->body, sc, &p, shot->hidden);
    }
    if (shot->rods)
      synth_rods_draw(cr, r->body, sc, shot->rods, shot->nrods);
    lamp(cr, sc, shot->lamp);
    accumulate(r, 1.0 / S);
  }
  cairo_status_t cst = cairo_status(cr);
  cairo_destroy(cr);
  if (cst != CAIRO_STATUS_SUCCESS)
    return kip_error(KIP_ESYSTEM, "cairo: %s", cairo_status_to_string(cst));
  if (shot->gain != 1)
    for (size_t i = 0; i < n; i++)
      r->acc[i] *= (float)shot->gain;
  vignette(r);
  if (sc->noise > 0)
    kip_video_add_noise(r->acc, sc->width, sc->height, sc->noise,
                        shot->noise_seed);
  if (!out->px || out->w != sc->width || out->h != sc->height) {
    kip_frame_free(out);
    int st = kip_frame_alloc(out, sc->width, sc->height);
    if (st)
      return st;
  }
  for (size_t i = 0; i < n; i++) {
    float v = roundf(r->acc[i]);
    out->px[i] = (unsigned char)(v < 0 ? 0 : v > 255 ? 255 : v);
  }
  return KIP_OK;
}

/* A standard normal from a hash of (seed, j): Box-Muller on two uniforms. */
static double hashed_normal(unsigned long long seed, int j) {
  double u1 = lattice(j, 7, seed ^ 0x5DEECE66DULL);
  double u2 = lattice(j, 11, seed ^ 0x5DEECE66DULL);
  return sqrt(-2 * log(1 - u1)) * cos(2 * M_PI * u2);
}

double synth_flicker_gain(const synth_scene *sc, int j) {
  if (sc->flicker <= 0)
    return 1;
  double g = 1 + sc->flicker * hashed_normal(sc->seed, j);
  return g < 0.2 ? 0.2 : g;
}

/* The white in a mask surface, in full pixels. */
static double mask_area(cairo_surface_t *s) {
  cairo_surface_flush(s);
  const unsigned char *d = cairo_image_surface_get_data(s);
  int stride = cairo_image_surface_get_stride(s);
  int w = cairo_image_surface_get_width(s),
      h = cairo_image_surface_get_height(s);
  double sum = 0;
  for (int y = 0; y < h; y++) {
    const uint32_t *row = (const uint32_t *)(d + (size_t)y * stride);
    for (int x = 0; x < w; x++)
      sum += (row[x] >> 8) & 0xff;
  }
  return sum / 255;
}

int synth_visibility(synth_renderer *r, const synth_pose *p,
                     const int hidden[SYNTH_NTAPES], double vis[SYNTH_NTAPES]) {
  const synth_scene *sc = r->sc;
  if (!r->mask) {
    r->mask =
        cairo_image_surface_create(CAIRO_FORMAT_RGB24, sc->width, sc->height);
    if (cairo_surface_status(r->mask) != CAIRO_STATUS_SUCCESS)
      return kip_error(KIP_ESYSTEM, "out of memory for a %dx%d mask", sc->width,
                       sc->height);
  }
  for (int k = 0; k < SYNTH_NTAPES; k++) {
    if (sc->arm_tapes == 1 && k == SYNTH_TAPE_UPPER_ARM) {
      vis[k] = vis[SYNTH_TAPE_LOWER_ARM]; /* one tape: the lower's */
      continue;
    }
    /* Everything black but tape k, so what is drawn in front of it
     * blots it out; the image's edges clip it. */
    cairo_t *cr = cairo_create(r->mask);
    cairo_set_source_rgb(cr, 0, 0, 0);
    cairo_paint(cr);
    world(cr, sc);
    synth_body_mask(cr, r->body, sc, p, hidden, k);
    cairo_status_t cst = cairo_status(cr);
    cairo_destroy(cr);
    if (cst != CAIRO_STATUS_SUCCESS)
      return kip_error(KIP_ESYSTEM, "cairo: %s", cairo_status_to_string(cst));
    double area = synth_tape_area(r->body, sc, k);
    vis[k] = area > 0 ? fmin(1, mask_area(r->mask) / area) : 0;
  }
  return KIP_OK;
}

/* The scene file: camera, background, bar, lamp (docs/formats.md §6.7;
 * the takes it makes: docs/model.md §2.3).  Every key is required except
 * the ones with a default below, and an unknown key is an error (kip_ini),
 * so a misspelt noise level cannot silently film a clean take. */
#include "synth.h"

#include "kip_error.h"
#include "kip_ini.h"

#include <math.h>
#include <string.h>

/* Where the tapes sit, as fractions of their link from its proximal joint
 * (the bar for the arm): between the joint centres, clear of the joints.
 * The scene may move them (body.*_span); these are its defaults. */
const double synth_tape_span[SYNTH_NTAPES][2] = {
    {0.12, 0.42}, {0.52, 0.86}, {0.10, 0.90}, {0.08, 0.80}};

typedef struct scene_key {
  const char *key;
  size_t off;
  double lo, hi;
  int required;
  double def;
} scene_key;

#define OFF(f) offsetof(synth_scene, f)
static const scene_key keys[] = {
    {"image.pixels_per_metre", OFF(ppm), 1, 1e5, 1, 0},
    {"camera.frame_rate", OFF(frame_rate), 0.1, 1e5, 1, 0},
    {"camera.shutter", OFF(shutter), 0.001, 1, 1, 0},
    {"camera.roll_deg", OFF(roll), -45, 45, 0, 0},
    {"camera.noise_sigma", OFF(noise), 0, 100, 0, 0},
    {"camera.vignetting", OFF(vignetting), 0, 0.9, 0, 0},
    {"bar.x", OFF(bar_x), -1e5, 1e5, 1, 0},
    {"bar.y", OFF(bar_y), -1e5, 1e5, 1, 0},
    {"background.left", OFF(bg_left), 0, 255, 1, 0},
    {"background.right", OFF(bg_right), 0, 255, 1, 0},
    {"background.window_x", OFF(window_x), -1e5, 1e5, 1, 0},
    {"body.grey", OFF(body_grey), 0, 255, 1, 0},
    {"body.tape_grey", OFF(tape_grey), 0, 255, 1, 0},
    {"body.tape_width", OFF(tape_width), 0.001, 1, 1, 0},
    {"body.torso_tape_offset", OFF(torso_tape_offset), -0.5, 0.5, 0, 0},
    {"strobe.x", OFF(lamp_x), -1e5, 1e5, 1, 0},
    {"strobe.y", OFF(lamp_y), -1e5, 1e5, 1, 0},
    {"strobe.radius", OFF(lamp_r), 0.5, 1e4, 1, 0},
    {"strobe.off", OFF(lamp_off), 0, 255, 1, 0},
    {"strobe.on", OFF(lamp_on), 0, 255, 1, 0},
    {"strobe.hz", OFF(strobe_hz), 0.01, 1e5, 1, 0},
    {"strobe.flash", OFF(flash), 1e-7, 1, 1, 0},
    {"strobe.phase", OFF(phase), -1e5, 1e5, 0, NAN},
    /* variety: optional, the defaults leave the scene as it was */
    {"camera.flicker", OFF(flicker), 0, 0.5, 0, 0},
    {"background.texture", OFF(texture), 0, 255, 0, 0},
    {"background.texture_scale", OFF(texture_scale), 1, 1e4, 0, 6},
    {"background.gradient_x", OFF(gradient_x), -255, 255, 0, 0},
    {"background.gradient_y", OFF(gradient_y), -255, 255, 0, 0},
    {"body.width_scale", OFF(width_scale), 0.2, 5, 0, 1},
    {"body.arm_grey", OFF(arm_grey), 0, 255, 0, NAN},
    {"body.arm_tape_width", OFF(tape_w[0]), 0.001, 1, 0, NAN},
    {"body.torso_tape_width", OFF(tape_w[2]), 0.001, 1, 0, NAN},
    {"body.legs_tape_width", OFF(tape_w[3]), 0.001, 1, 0, NAN},
};

/* A tape's ends along its link, "lo, hi" as fractions (0 <= lo < hi). */
static int span_key(kip_ini *ini, const char *key, const double def[2],
                    double out[2]) {
  out[0] = def[0], out[1] = def[1];
  const kip_ini_entry *e = kip_ini_find(ini, key);
  if (!e)
    return KIP_OK;
  size_t n = 2;
  int st = kip_ini_doubles(ini, key, out, &n);
  if (!st && (n != 2 || !(out[0] >= 0 && out[0] < out[1] && out[1] <= 1.5)))
    st = kip_error(KIP_EINPUT,
                   "%s:%d: %s: want two fractions of the link, 0 <= lo < hi "
                   "<= 1.5",
                   ini->path, e->line, key);
  return st;
}

/* body.tape_caps = butt (the default) or round. */
static int caps_key(kip_ini *ini, int *round) {
  const kip_ini_entry *e = kip_ini_find(ini, "body.tape_caps");
  *round = 0;
  if (!e || strcmp(e->value, "butt") == 0)
    return KIP_OK;
  if (strcmp(e->value, "round") == 0) {
    *round = 1;
    return KIP_OK;
  }
  return kip_error(KIP_EINPUT, "%s:%d: body.tape_caps: butt or round",
                   ini->path, e->line);
}

static int int_key(kip_ini *ini, const char *key, int lo, int hi, int def,
                   int *out) {
  double x = def;
  int st = kip_ini_double_opt(ini, key, &x);
  if (st)
    return st;
  const kip_ini_entry *e = kip_ini_find(ini, key);
  if (x != floor(x) || x < lo || x > hi)
    return kip_error(KIP_EINPUT, "%s:%d: %s must be an integer in [%d, %d]",
                     ini->path, e ? e->line : 0, key, lo, hi);
  *out = (int)x;
  return KIP_OK;
}

int synth_scene_read(const char *path, synth_scene *sc) {
  kip_ini ini;
  memset(sc, 0, sizeof *sc);
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  for (size_t k = 0; k < sizeof keys / sizeof keys[0] && !st; k++) {
    double *x = (double *)((char *)sc + keys[k].off);
    *x = keys[k].def;
    st = keys[k].required ? kip_ini_double(&ini, keys[k].key, x)
                          : kip_ini_double_opt(&ini, keys[k].key, x);
    if (!st && !isnan(*x) && (*x < keys[k].lo || *x > keys[k].hi)) {
      const kip_ini_entry *e = kip_ini_find(&ini, keys[k].key);
      st =
          kip_error(KIP_EINPUT, "%s:%d: %s = %g is out of range [%g, %g]", path,
                    e ? e->line : 0, keys[k].key, *x, keys[k].lo, keys[k].hi);
    }
  }
  int seed = 1;
  if (!st)
    st = int_key(&ini, "image.width", 16, 8192, 0, &sc->width);
  if (!st)
    st = int_key(&ini, "image.height", 16, 8192, 0, &sc->height);
  if (!st)
    st = int_key(&ini, "camera.subframes", 1, 256, 8, &sc->subframes);
  if (!st)
    st = int_key(&ini, "camera.jpeg_quality", 1, 100, 85, &sc->quality);
  if (!st)
    st = int_key(&ini, "camera.seed", 0, 2147483647, 1, &seed);
  if (!st)
    st = int_key(&ini, "camera.mirror", 0, 1, 0, &sc->mirror);
  if (!st)
    st = int_key(&ini, "body.arm_tapes", 1, 2, 2, &sc->arm_tapes);
  static const char *const spans[SYNTH_NTAPES] = {
      "body.lower_arm_span", "body.upper_arm_span", "body.torso_span",
      "body.legs_span"};
  for (int k = 0; k < SYNTH_NTAPES && !st; k++)
    st = span_key(&ini, spans[k], synth_tape_span[k], sc->span[k]);
  if (!st)
    st = caps_key(&ini, &sc->round_caps);
  if (!st)
    st = kip_ini_check_unused(&ini);
  kip_ini_free(&ini);
  sc->seed = (unsigned long long)seed;
  sc->roll *= M_PI / 180;
  if (isnan(sc->arm_grey))
    sc->arm_grey = sc->body_grey * 0.9;
  if (isnan(sc->tape_w[0]))
    sc->tape_w[0] = sc->tape_width;
  sc->tape_w[1] = sc->tape_w[0];
  for (int k = 2; k < SYNTH_NTAPES; k++)
    if (isnan(sc->tape_w[k]))
      sc->tape_w[k] = sc->tape_width;
  return st;
}

/* kip-synth: film a take that the study's lost film is replaced by.
 *
 *   kip-synth MOTION.sto --scene SCENE.ini -o take.avi     a performance
 *   kip-synth --lamp-only --duration 10 --scene ... -o c.avi  strobe clip
 *   kip-synth --rods 10,-35,60 --duration 2 --scene ... -o r.avi  rods
 *
 * Writes the video (MJPG in AVI, or a PNG sequence dir/%04d.png) and a
 * truth file with the exact angles at each frame's mid-exposure instant,
 * the exact frame times and the flash light each frame caught.  The same
 * --seed gives the same take, byte for byte. */
#include "kip_cli.h"
#include "kip_error.h"
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROG "kip-synth"

typedef struct args {
  const char *motion, *scene, *out, *truth, *subject;
  double frame_rate, start, duration;
  long seed;
  int lamp_only, no_strobe;
  double rods[32];
  int nrods;
  int hide_tape, hide_first, hide_count;
} args;

static void usage(FILE *fp) {
  fputs(
      "usage: " PROG " MOTION.sto --scene SCENE -o VIDEO [options]\n"
      "       " PROG " --lamp-only --duration S --scene SCENE -o VIDEO\n"
      "       " PROG " --rods DEG,DEG,... --duration S --scene SCENE -o VIDEO\n"
      "\n"
      "Render the take a camera looking along the bar would record: window\n"
      "edge, rolled camera, the bar end-on, the body with the subject's\n"
      "widths, four white tapes, a strobe lamp, shutter blur, noise,\n"
      "vignetting and lossy compression.\n"
      "\n"
      "-o, --out VIDEO     take.avi (MJPG) or DIR/%04d.png (PNG sequence)\n"
      "--scene FILE        scene file (see data/scene.ini)\n"
      "--truth FILE        truth series (default: VIDEO with .truth.sto)\n"
      "--subject FILE      body sizes and links (default data/subject.ini)\n"
      "--frame-rate F      frames/s, overrides the scene (any real number)\n"
      "--seed N            noise and strobe phase seed, overrides the scene\n"
      "--start S           motion time of the first frame's opening (s)\n"
      "--duration S        film only this long (required without MOTION)\n"
      "--hide TAPE,FIRST,COUNT  cover a tape (lower_arm, upper_arm, torso,\n"
      "                    legs) in COUNT frames from FIRST\n"
      "--no-strobe         the lamp never flashes\n"
      "--lamp-only         a strobe calibration clip: the lamp and the wall\n"
      "--rods DEG,...      static rods from the bar at these angles from the\n"
      "                    downward vertical (counterclockwise), for\n"
      "                    kip-digitize calibrate\n"
      "-v, --verbose       progress on stderr\n"
      "\n"
      "exit status: 0 success, 1 bad input, 2 usage error\n",
      fp);
}

static int parse_long(const char *opt, const char *s, long lo, long hi,
                      long *out) {
  double x;
  int st = kip_cli_double(opt, s, &x);
  if (st)
    return st;
  if (x != floor(x) || x < lo || x > hi)
    return kip_error(KIP_EUSAGE, "%s: want an integer in [%ld, %ld], not '%s'",
                     opt, lo, hi, s);
  *out = (long)x;
  return KIP_OK;
}

static int parse_hide(const char *s, args *a) {
  char name[32];
  int first, count, used = 0;
  if (sscanf(s, "%31[a-z_],%d,%d%n", name, &first, &count, &used) != 3 ||
      s[used] || first < 0 || count < 1)
    return kip_error(KIP_EUSAGE, "--hide: want TAPE,FIRST,COUNT, not '%s'", s);
  for (int k = 0; k < SYNTH_NTAPES; k++)
    if (strcmp(name, synth_tape_names[k]) == 0) {
      a->hide_tape = k;
      a->hide_first = first;
      a->hide_count = count;
      return KIP_OK;
    }
  return kip_error(KIP_EUSAGE,
                   "--hide: unknown tape '%s' (lower_arm, upper_arm, torso, "
                   "legs)",
                   name);
}

static int parse_args(int argc, char **argv, args *a) {
  memset(a, 0, sizeof *a);
  a->subject = "data/subject.ini";
  a->frame_rate = NAN;
  a->start = NAN;
  a->duration = NAN;
  a->seed = -1;
  a->hide_tape = -1;
  for (int i = 1; i < argc; i++) {
    const char *o = argv[i];
    const char *v = i + 1 < argc ? argv[i + 1] : NULL;
    int st = KIP_OK, takes = 1;
#define IS(s) (strcmp(o, s) == 0)
    if (IS("-v") || IS("--verbose")) {
      kip_cli_set_verbose(1);
      takes = 0;
    } else if (IS("--lamp-only")) {
      a->lamp_only = 1;
      takes = 0;
    } else if (IS("--no-strobe")) {
      a->no_strobe = 1;
      takes = 0;
    } else if (o[0] == '-' && o[1] && !v) {
      return kip_error(KIP_EUSAGE, "%s needs a value (see --help)", o);
    } else if (IS("-o") || IS("--out")) {
      a->out = v;
    } else if (IS("--scene")) {
      a->scene = v;
    } else if (IS("--truth")) {
      a->truth = v;
    } else if (IS("--subject")) {
      a->subject = v;
    } else if (IS("--frame-rate")) {
      st = kip_cli_double(o, v, &a->frame_rate);
      if (!st && !(a->frame_rate > 0))
        st = kip_error(KIP_EUSAGE, "--frame-rate must be positive");
    } else if (IS("--start")) {
      st = kip_cli_double(o, v, &a->start);
    } else if (IS("--duration")) {
      st = kip_cli_double(o, v, &a->duration);
      if (!st && !(a->duration > 0))
        st = kip_error(KIP_EUSAGE, "--duration must be positive");
    } else if (IS("--seed")) {
      st = parse_long(o, v, 0, 2147483647L, &a->seed);
    } else if (IS("--rods")) {
      st = kip_cli_doubles(o, v, a->rods, 32, &a->nrods);
    } else if (IS("--hide")) {
      st = parse_hide(v, a);
    } else if (o[0] == '-' && o[1]) {
      return kip_error(KIP_EUSAGE, "unknown option '%s' (see --help)", o);
    } else if (a->motion) {
      return kip_error(KIP_EUSAGE, "more than one MOTION ('%s', '%s')",
                       a->motion, o);
    } else {
      a->motion = o;
      takes = 0;
    }
#undef IS
    if (st)
      return st;
    i += takes;
  }
  int modes = !!a->motion + a->lamp_only + (a->nrods > 0);
  if (modes != 1)
    return kip_error(KIP_EUSAGE, "give exactly one of MOTION, --lamp-only, "
                                 "--rods (see --help)");
  if (!a->scene)
    return kip_error(KIP_EUSAGE, "--scene FILE is required");
  if (!a->out || !*a->out)
    return kip_error(KIP_EUSAGE, "-o VIDEO is required");
  if (!a->motion && isnan(a->duration))
    return kip_error(KIP_EUSAGE, "--duration is required without a MOTION");
  return KIP_OK;
}

/* take.avi -> take.truth.sto; dir/%04d.png -> dir.truth.sto */
static char *truth_path(const char *out) {
  size_t n = strlen(out);
  char *p = malloc(n + 16);
  if (!p)
    return NULL;
  strcpy(p, out);
  char *pct = strchr(p, '%');
  char *cut = pct ? strrchr(p, '/') : strrchr(p, '.');
  char *slash = strrchr(p, '/');
  if (pct && cut)
    *cut = '\0';
  else if (cut && (!slash || cut > slash))
    *cut = '\0';
  strcat(p, ".truth.sto");
  return p;
}

typedef struct film {
  args a;
  synth_scene sc;
  synth_body body;
  synth_motion motion;
  int have_motion;
  double exposure;
  int nframes;
  kip_sto truth;
  char *truth_file;
} film;

static int setup(film *f, int argc, char **argv) {
  args *a = &f->a;
  int st = synth_scene_read(a->scene, &f->sc);
  if (st)
    return st;
  synth_scene *sc = &f->sc;
  if (!isnan(a->frame_rate))
    sc->frame_rate = a->frame_rate;
  if (a->seed >= 0)
    sc->seed = (unsigned long long)a->seed;
  if (isnan(sc->phase)) /* an unsynchronised generator: phase from seed */
    sc->phase =
        fmod((double)sc->seed * 0.6180339887498949, 1.0) / sc->strobe_hz;
  if ((st = synth_body_from_subject(a->subject, &f->body)))
    return st;
  f->exposure = sc->shutter / sc->frame_rate;
  double t0 = 0, t1 = 0;
  if (a->motion) {
    if ((st = synth_motion_read(a->motion, &f->motion)))
      return st;
    f->have_motion = 1;
    t0 = isnan(a->start) ? f->motion.t0 : a->start;
    t1 = f->motion.t1;
    if (t0 < f->motion.t0 || t0 >= t1)
      return kip_error(KIP_EUSAGE, "--start %g is outside the motion [%g, %g]",
                       t0, f->motion.t0, t1);
    if (!isnan(a->duration))
      t1 = fmin(t1, t0 + a->duration);
  } else {
    t0 = isnan(a->start) ? 0 : a->start;
    t1 = t0 + a->duration;
  }
  /* Every exposure lies inside the motion. */
  f->nframes = (int)floor((t1 - t0 - f->exposure) * sc->frame_rate + 1e-9) + 1;
  if (f->nframes < 1)
    return kip_error(KIP_EINPUT, "%s: shorter than one exposure",
                     a->motion ? a->motion : "--duration");
  a->start = t0;
  f->truth_file = a->truth ? strdup(a->truth) : truth_path(a->out);
  if (!f->truth_file)
    return kip_error(KIP_ESYSTEM, "out of memory");
  static const char *const cols_m[] = {"time",  "phi",    "theta", "psi",
                                       "frame", "t_open", "flash"};
  static const char *const cols_s[] = {"time", "frame", "t_open", "flash"};
  st = f->have_motion ? kip_sto_init(&f->truth, "truth", 7, cols_m)
                      : kip_sto_init(&f->truth, "truth", 4, cols_s);
  if (st)
    return st;
  kip_sto *t = &f->truth;
  st = kip_sto_set_meta(t, "command", "%s", kip_cli_command_line(argc, argv));
  if (!st)
    st = kip_sto_set_meta(t, "source", "%s",
                          a->motion      ? a->motion
                          : a->lamp_only ? "lamp only"
                                         : "static rods");
  if (!st)
    st = kip_sto_set_meta(t, "scene_file", "%s", a->scene);
  if (!st)
    st = kip_sto_set_meta(t, "subject_file", "%s", a->subject);
  if (!st)
    st = kip_sto_set_meta(t, "video", "%s", a->out);
  if (!st)
    st = kip_sto_set_meta(t, "frame_rate", "%.12g", sc->frame_rate);
  if (!st)
    st = kip_sto_set_meta(t, "exposure", "%.12g", f->exposure);
  if (!st)
    st = kip_sto_set_meta(t, "frames", "%d", f->nframes);
  if (!st)
    st = kip_sto_set_meta(t, "strobe", "%s",
                          a->no_strobe ? "off" : "square-wave generator");
  if (!st)
    st = kip_sto_set_meta(t, "strobe_hz", "%.12g", sc->strobe_hz);
  if (!st)
    st = kip_sto_set_meta(t, "strobe_phase", "%.12g", sc->phase);
  if (!st)
    st = kip_sto_set_meta(t, "flash_duration", "%.12g", sc->flash);
  if (!st)
    st = kip_sto_set_meta(t, "seed", "%llu", sc->seed);
  if (!st)
    st = kip_sto_set_meta(t, "camera",
                          "roll_deg=%.6g bar_x=%.6g bar_y=%.6g "
                          "pixels_per_metre=%.6g %dx%d",
                          sc->roll * 180 / M_PI, sc->bar_x, sc->bar_y, sc->ppm,
                          sc->width, sc->height);
  if (!st && f->have_motion && sc->torso_tape_offset != 0)
    st = kip_sto_set_meta(t, "torso_tape_offset",
                          "%.6g m across the torso from the shoulder-hip "
                          "line (positive: toward the back), parallel to it",
                          sc->torso_tape_offset);
  if (!st && f->a.hide_tape >= 0)
    st = kip_sto_set_meta(t, "hidden", "%s frames %d..%d",
                          synth_tape_names[f->a.hide_tape], f->a.hide_first,
                          f->a.hide_first + f->a.hide_count - 1);
  if (!st && a->nrods) {
    char buf[1024];
    size_t n = 0;
    for (int i = 0; i < a->nrods; i++)
      n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%.10g", i ? "," : "",
                            a->rods[i]);
    st = kip_sto_set_meta(t, "rod_angles_deg", "%s", buf);
  }
  if (!st)
    st = kip_sto_set_meta(t, "columns",
                          "time = mid-exposure (s, motion clock); t_open = "
                          "shutter opening; flash = flashes of light caught");
  return st;
}

static int film_frames(film *f, kip_vwriter *wr) {
  synth_scene *sc = &f->sc;
  synth_renderer r;
  int st = synth_renderer_init(&r, sc, &f->body);
  if (st)
    return st;
  double rods[32];
  for (int i = 0; i < f->a.nrods; i++)
    rods[i] = f->a.rods[i] * M_PI / 180;
  kip_frame fr = {0, 0, NULL};
  for (int j = 0; j < f->nframes && !st; j++) {
    synth_shot shot;
    memset(&shot, 0, sizeof shot);
    shot.motion = f->have_motion ? &f->motion : NULL;
    shot.rods = f->a.nrods ? rods : NULL;
    shot.nrods = f->a.nrods;
    shot.t_open = f->a.start + j / sc->frame_rate;
    shot.exposure = f->exposure;
    shot.lamp =
        f->a.no_strobe
            ? 0
            : synth_flash_fraction(sc, shot.t_open, shot.t_open + f->exposure);
    if (f->a.hide_tape >= 0 && j >= f->a.hide_first &&
        j < f->a.hide_first + f->a.hide_count)
      shot.hidden[f->a.hide_tape] = 1;
    shot.noise_seed = sc->seed * 0x9E3779B97F4A7C15ULL + (unsigned)j;
    st = synth_render(&r, &shot, &fr);
    /* The scene's JPEG quality for both outputs; the AVI's own MJPEG
     * encoding comes on top, as a scanned film compressed again would. */
    if (!st)
      st = kip_video_jpeg_roundtrip(&fr, sc->quality);
    if (!st)
      st = kip_vwriter_write(wr, &fr);
    double tm = shot.t_open + 0.5 * f->exposure;
    if (!st && f->have_motion) {
      synth_pose p;
      synth_motion_pose(&f->motion, tm, &p);
      double row[7] = {tm, p.phi, p.theta, p.psi, j, shot.t_open, shot.lamp};
      st = kip_sto_append_row(&f->truth, row);
    } else if (!st) {
      double row[4] = {tm, j, shot.t_open, shot.lamp};
      st = kip_sto_append_row(&f->truth, row);
    }
    if (j % 25 == 0)
      kip_progress(PROG ": frame %d of %d", j, f->nframes);
  }
  kip_frame_free(&fr);
  synth_renderer_free(&r);
  return st;
}

int main(int argc, char **argv) {
  if (kip_cli_help_or_version(argc, argv, PROG, usage))
    return 0;
  film f;
  memset(&f, 0, sizeof f);
  int st = parse_args(argc, argv, &f.a);
  if (!st)
    st = setup(&f, argc, argv);
  kip_vwriter *wr = NULL;
  if (!st)
    st = kip_vwriter_open(f.a.out, f.sc.width, f.sc.height, f.sc.frame_rate,
                          f.sc.quality, &wr);
  if (!st)
    st = film_frames(&f, wr);
  /* The truth goes first: a take without its truth is worse than none. */
  if (!st)
    st = kip_sto_write(f.truth_file, &f.truth);
  if (!st) {
    st = kip_vwriter_commit(wr);
    wr = NULL;
  }
  if (wr)
    kip_vwriter_abort(wr);
  if (!st)
    kip_progress(PROG ": %d frames at %.6g frames/s -> %s, %s", f.nframes,
                 f.sc.frame_rate, f.a.out, f.truth_file);
  if (f.have_motion)
    synth_motion_free(&f.motion);
  kip_sto_free(&f.truth);
  free(f.truth_file);
  if (st)
    kip_die(PROG, st);
  return 0;
}

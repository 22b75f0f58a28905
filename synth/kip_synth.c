/* kip-synth: film a take that the study's lost film is replaced by.
 *
 *   kip-synth MOTION.sto --scene SCENE.ini -o take.avi     a performance
 *   kip-synth --lamp-only --duration 10 --scene ... -o c.avi  strobe clip
 *   kip-synth --rods 10,-35,60 --duration 2 --scene ... -o r.avi  rods
 *
 * Writes the video (MJPG in AVI, H.264 in MP4, or a PNG sequence
 * dir/%04d.png) and a truth file with the exact angles at each frame's
 * mid-exposure instant, the exact frame times and the flash light each
 * frame caught.  The same --seed gives the same take, byte for byte. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_outfile.h"
#include "synth.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define PROG "kip-synth"

typedef struct args {
  const char *motion, *scene, *out, *truth, *subject;
  double frame_rate, container_rate, start, duration;
  long seed;
  int lamp_only, no_strobe, visibility;
  double rods[32];
  int nrods;
  int hide_tape, hide_first, hide_count;
} args;

static void usage(FILE *fp) {
  fputs(
      "Usage: " PROG " MOTION.sto --scene SCENE -o VIDEO [options]\n"
      "       " PROG " --lamp-only --duration S --scene SCENE -o VIDEO\n"
      "       " PROG " --rods DEG,DEG,... --duration S --scene SCENE -o VIDEO\n"
      "\n"
      "Render the take a camera looking along the bar would record: window\n"
      "edge, rolled camera, the bar end-on, the body with the subject's\n"
      "widths, four white tapes, a strobe lamp, shutter blur, noise,\n"
      "vignetting and lossy compression.\n"
      "\n"
      "-o, --out VIDEO     take.avi (MJPG), take.mp4 (H.264, as phones and\n"
      "                    camcorders write) or DIR/%04d.png (PNG sequence)\n"
      "--scene FILE        scene file (see data/scene.ini)\n"
      "--truth FILE        truth series (default: VIDEO with .truth.sto)\n"
      "--subject FILE      body sizes and links (default data/subject.ini)\n"
      "--frame-rate F      frames/s, overrides the scene (any real number)\n"
      "--container-rate F  the rate the AVI's header claims (default: the\n"
      "                    frame rate), as a telecined or retimed film's does\n"
      "--seed N            noise and strobe phase seed, overrides the scene\n"
      "--start S           motion time of the first frame's opening (s)\n"
      "--duration S        film only this long (required without MOTION)\n"
      "--hide TAPE,FIRST,COUNT  cover a tape (lower_arm, upper_arm, torso,\n"
      "                    legs) in COUNT frames from FIRST\n"
      "--no-strobe         the lamp never flashes\n"
      "--visibility        the truth file gets each tape's visible fraction\n"
      "                    per frame (vis_lower_arm vis_upper_arm vis_torso\n"
      "                    vis_legs) and its smear over the exposure, in\n"
      "                    tape widths (smear_lower_arm ... smear_legs), for\n"
      "                    scoring a digitizer\n"
      "--lamp-only         a strobe calibration clip: the lamp and the wall\n"
      "--rods DEG,...      static rods from the bar at these angles from the\n"
      "                    downward vertical (counterclockwise), for\n"
      "                    kip-digitize calibrate\n"
      "-v, --verbose       progress on stderr\n"
      "\n"
      "exit status: 0 success, 1 bad input, 2 usage error\n",
      fp);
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

enum {
  OPT_OUT,
  OPT_SCENE,
  OPT_TRUTH,
  OPT_SUBJECT,
  OPT_FRAME_RATE,
  OPT_CONTAINER_RATE,
  OPT_SEED,
  OPT_START,
  OPT_DURATION,
  OPT_HIDE,
  OPT_NO_STROBE,
  OPT_VISIBILITY,
  OPT_LAMP_ONLY,
  OPT_RODS
};
static const kip_cli_opt options[] = {
    {"--out", 'o', 1, OPT_OUT},
    {"--scene", 0, 1, OPT_SCENE},
    {"--truth", 0, 1, OPT_TRUTH},
    {"--subject", 0, 1, OPT_SUBJECT},
    {"--frame-rate", 0, 1, OPT_FRAME_RATE},
    {"--container-rate", 0, 1, OPT_CONTAINER_RATE},
    {"--seed", 0, 1, OPT_SEED},
    {"--start", 0, 1, OPT_START},
    {"--duration", 0, 1, OPT_DURATION},
    {"--hide", 0, 1, OPT_HIDE},
    {"--no-strobe", 0, 0, OPT_NO_STROBE},
    {"--visibility", 0, 0, OPT_VISIBILITY},
    {"--lamp-only", 0, 0, OPT_LAMP_ONLY},
    {"--rods", 0, 1, OPT_RODS},
    {NULL, 0, 0, 0}};

static int parse_one(kip_cli *c, int id, args *a) {
  const char *o = c->opt, *v = c->value;
  switch (id) {
  case OPT_OUT: a->out = v; return KIP_OK;
  case OPT_SCENE: a->scene = v; return KIP_OK;
  case OPT_TRUTH: a->truth = v; return KIP_OK;
  case OPT_SUBJECT: a->subject = v; return KIP_OK;
  case OPT_FRAME_RATE: return kip_cli_positive(o, v, &a->frame_rate);
  case OPT_CONTAINER_RATE: return kip_cli_positive(o, v, &a->container_rate);
  case OPT_SEED: return kip_cli_long(o, v, 0, 2147483647L, &a->seed);
  case OPT_START: return kip_cli_double(o, v, &a->start);
  case OPT_DURATION: return kip_cli_positive(o, v, &a->duration);
  case OPT_HIDE: return parse_hide(v, a);
  case OPT_NO_STROBE: a->no_strobe = 1; return KIP_OK;
  case OPT_VISIBILITY: a->visibility = 1; return KIP_OK;
  case OPT_LAMP_ONLY: a->lamp_only = 1; return KIP_OK;
  case OPT_RODS: return kip_cli_doubles(o, v, a->rods, 32, &a->nrods);
  case KIP_CLI_OPERAND:
    if (a->motion)
      return kip_error(KIP_EUSAGE, "more than one MOTION ('%s', '%s')",
                       a->motion, v);
    a->motion = v;
    return KIP_OK;
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

static int parse_args(int argc, char **argv, args *a) {
  memset(a, 0, sizeof *a);
  a->subject = kip_cli_data("subject.ini");
  a->frame_rate = NAN;
  a->container_rate = NAN;
  a->start = NAN;
  a->duration = NAN;
  a->seed = -1;
  a->hide_tape = -1;
  kip_cli c;
  kip_cli_init(&c, PROG, options, usage, argc, argv, 1);
  for (int id; (id = kip_cli_next(&c)) != KIP_CLI_END;) {
    int st = parse_one(&c, id, a);
    if (st)
      return st;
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
  if (!a->motion && a->visibility)
    return kip_error(KIP_EUSAGE, "--visibility needs a MOTION (tapes)");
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
  static const char *const cols_m[] = {"time",
                                       "phi",
                                       "theta",
                                       "psi",
                                       "frame",
                                       "t_open",
                                       "flash",
                                       "vis_lower_arm",
                                       "vis_upper_arm",
                                       "vis_torso",
                                       "vis_legs",
                                       "smear_lower_arm",
                                       "smear_upper_arm",
                                       "smear_torso",
                                       "smear_legs"};
  static const char *const cols_s[] = {"time", "frame", "t_open", "flash"};
  st = f->have_motion
           ? kip_sto_init(&f->truth, "truth", a->visibility ? 15 : 7, cols_m)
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
                          "pixels_per_metre=%.6g %dx%d%s",
                          sc->roll * 180 / M_PI, sc->bar_x, sc->bar_y, sc->ppm,
                          sc->width, sc->height,
                          sc->mirror ? " mirrored (the scene's x before the "
                                       "flip; the performer faces image-left)"
                                     : "");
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

/* Each tape's smear over the exposure opening at t_open (--visibility's
 * columns smear_*, in the tape's widths). */
static void tape_smears(film *f, double t_open, double smear[]) {
  synth_pose p0, p1;
  synth_motion_pose(&f->motion, t_open, &p0);
  synth_motion_pose(&f->motion, t_open + f->exposure, &p1);
  for (int k = 0; k < SYNTH_NTAPES; k++)
    smear[k] = synth_tape_smear(&f->body, &f->sc, &p0, &p1, k);
}

/* The frame as filmed from the performer's other side: each row reversed
 * (the camera's roll, the window edge and the lamp with it). */
static void mirror_frame(kip_frame *fr) {
  for (int y = 0; y < fr->h; y++) {
    unsigned char *row = fr->px + (size_t)y * fr->w;
    for (int a = 0, b = fr->w - 1; a < b; a++, b--) {
      unsigned char t = row[a];
      row[a] = row[b], row[b] = t;
    }
  }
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
    shot.gain = synth_flicker_gain(sc, j);
    st = synth_render(&r, &shot, &fr);
    if (!st && sc->mirror)
      mirror_frame(&fr);
    /* The scene's JPEG quality for every output; the AVI's own MJPEG
     * encoding (or the MP4's H.264) comes on top, as a scanned film
     * compressed again would. */
    if (!st)
      st = kip_video_jpeg_roundtrip(&fr, sc->quality);
    if (!st)
      st = kip_vwriter_write(wr, &fr);
    double tm = shot.t_open + 0.5 * f->exposure;
    if (!st && f->have_motion) {
      synth_pose p;
      synth_motion_pose(&f->motion, tm, &p);
      double row[15] = {tm, p.phi, p.theta, p.psi, j, shot.t_open, shot.lamp};
      if (f->a.visibility)
        st = synth_visibility(&r, &p, shot.hidden, row + 7);
      if (!st && f->a.visibility)
        tape_smears(f, shot.t_open, row + 11);
      if (!st)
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

/* The video and its truth replace the previous take together, so a failure
 * (a full disk while the video is written) leaves the old pair whole,
 * never a new truth beside an old video.  Frees wr. */
static int commit_take(film *f, kip_vwriter *wr) {
  kip_outfile truth;
  kip_outfile_ready ready[2];
  int st = kip_outfile_open(&truth, f->truth_file);
  if (st) {
    kip_vwriter_abort(wr);
    return st;
  }
  st = kip_sto_write_unpublished(&f->truth, &truth, &ready[0]);
  if (!st)
    st = kip_vwriter_finish(wr, &ready[1]);
  if (!st)
    st = kip_outfile_publish(ready, 2);
  if (st) {
    kip_outfile_abort(&truth);
    kip_vwriter_abort(wr);
  } else {
    kip_outfile_release(&truth);
    kip_vwriter_release(wr);
  }
  return st;
}

int main(int argc, char **argv) {
  film f;
  memset(&f, 0, sizeof f);
  int st = parse_args(argc, argv, &f.a);
  if (!st)
    st = setup(&f, argc, argv);
  kip_vwriter *wr = NULL;
  if (!st)
    st = kip_vwriter_open(f.a.out, f.sc.width, f.sc.height,
                          isnan(f.a.container_rate) ? f.sc.frame_rate
                                                    : f.a.container_rate,
                          f.sc.quality, &wr);
  if (!st)
    st = film_frames(&f, wr);
  if (!st)
    st = commit_take(&f, wr);
  else if (wr)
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

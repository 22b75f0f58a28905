/* kip-ingest VIDEO --strobe-hz F: open a take, check it, time it by the
 * strobe and write the take manifest (take.json, docs/formats.md §5).
 *
 * The strobe is either in the take itself or in a separate calibration
 * clip filmed at the same speed setting (--calibration, as the study did);
 * the clip's frame rate is the take's. */
#include "ingest.h"

#include "kip_cli.h"
#include "kip_error.h"
#include "kip_take.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int kip_ingest_take(int argc, char **argv);

typedef struct take_args {
  const char *video, *calib, *out;
  double strobe_hz, tolerance;
  int roi[4], have_roi, allow_dups;
  char options[1024];
} take_args;

static int parse_roi(const char *s, int roi[4]) {
  double v[4];
  int n;
  int st = kip_cli_doubles("--strobe-roi", s, v, 4, &n);
  if (st)
    return st;
  if (n != 4)
    return kip_error(KIP_EUSAGE, "--strobe-roi: want x,y,w,h, not '%s'", s);
  for (int k = 0; k < 4; k++) {
    if (v[k] != floor(v[k]) || v[k] < 0 || v[k] > 1e5)
      return kip_error(KIP_EUSAGE, "--strobe-roi: '%s' is not 4 pixel counts",
                       s);
    roi[k] = (int)v[k];
  }
  return KIP_OK;
}

static int parse_args(int argc, char **argv, take_args *a) {
  memset(a, 0, sizeof *a);
  a->out = "take.json";
  a->strobe_hz = NAN;
  a->tolerance = 5;
  size_t used = 0;
  for (int i = 0; i < argc; i++) {
    const char *o = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;
    int st = KIP_OK, takes = 1;
#define IS(s) (strcmp(o, s) == 0)
    if (IS("-v") || IS("--verbose")) {
      kip_cli_set_verbose(1);
      takes = 0;
    } else if (IS("--allow-duplicates")) {
      a->allow_dups = 1;
      takes = 0;
    } else if (o[0] == '-' && o[1] && !v) {
      return kip_error(KIP_EUSAGE, "%s needs a value (see --help)", o);
    } else if (IS("-o") || IS("--out")) {
      a->out = v;
    } else if (IS("--strobe-hz")) {
      st = kip_cli_double(o, v, &a->strobe_hz);
      if (!st && !(a->strobe_hz > 0))
        st = kip_error(KIP_EUSAGE, "--strobe-hz must be positive");
    } else if (IS("--calibration")) {
      a->calib = v;
    } else if (IS("--strobe-roi")) {
      st = parse_roi(v, a->roi);
      a->have_roi = 1;
    } else if (IS("--nominal-tolerance")) {
      st = kip_cli_double(o, v, &a->tolerance);
      if (!st && !(a->tolerance > 0))
        st = kip_error(KIP_EUSAGE, "--nominal-tolerance must be positive");
    } else if (o[0] == '-' && o[1]) {
      return kip_error(KIP_EUSAGE, "unknown option '%s' (see --help)", o);
    } else if (a->video) {
      return kip_error(KIP_EUSAGE, "more than one VIDEO ('%s', '%s')", a->video,
                       o);
    } else {
      a->video = o;
      takes = 0;
    }
#undef IS
    if (st)
      return st;
    if (o[0] == '-' && used < sizeof a->options)
      used += (size_t)snprintf(a->options + used, sizeof a->options - used,
                               "%s%s%s%s", used ? " " : "", o, takes ? " " : "",
                               takes ? v : "");
    i += takes;
  }
  if (!a->video)
    return kip_error(KIP_EUSAGE, "missing VIDEO (see --help)");
  if (isnan(a->strobe_hz))
    return kip_error(KIP_EUSAGE, "--strobe-hz F is required: the strobe's "
                                 "frequency times the take");
  if (!*a->out)
    return kip_error(KIP_EUSAGE, "empty output file name");
  return KIP_OK;
}

static int copy_ints(int **dst, const int *src, int n) {
  *dst = malloc(sizeof **dst * (size_t)(n ? n : 1));
  if (!*dst)
    return kip_error(KIP_ESYSTEM, "out of memory");
  if (n)
    memcpy(*dst, src, sizeof **dst * (size_t)n);
  return KIP_OK;
}

/* The take's frames the strobe saw, as frame indices. */
static int strobe_list(const ingest_lamp *l, int frames, kip_take *t) {
  t->strobe_frames = malloc(sizeof *t->strobe_frames * (size_t)(l->nseen + 1));
  if (!t->strobe_frames)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (int j = 0; j < frames; j++)
    if (l->seen[j])
      t->strobe_frames[t->n_strobe++] = j;
  return KIP_OK;
}

static int check_nominal(const take_args *a, const ingest_clip *c,
                         const ingest_rate *r) {
  if (c->nominal_fps <= 0)
    return KIP_OK;
  double rel = fabs(r->rate - c->nominal_fps) / c->nominal_fps;
  if (rel * 100 <= a->tolerance)
    return KIP_OK;
  return kip_error(KIP_EINPUT,
                   "%s: a %g Hz strobe times it at %.4f frames/s but the file "
                   "says %.4g (%.0f %% apart): is --strobe-hz right? "
                   "(--nominal-tolerance to accept)",
                   c->path, a->strobe_hz, r->rate, c->nominal_fps, 100 * rel);
}

static int ingest(const take_args *a, int argc, char **argv) {
  ingest_clip take, clip;
  ingest_lamp lamp;
  ingest_rate rate;
  kip_take t;
  memset(&clip, 0, sizeof clip);
  memset(&lamp, 0, sizeof lamp);
  kip_take_init(&t);
  int st = ingest_clip_scan(a->video, &take);
  if (st)
    return st;
  if (take.ndups && !a->allow_dups)
    st = kip_error(KIP_EINPUT,
                   "%s: frame %d duplicates frame %d (%d duplicated frames: a "
                   "transcoded take?); --allow-duplicates flags them instead",
                   a->video, take.dups[0], take.dups[0] - 1, take.ndups);
  const ingest_clip *timing = &take;
  if (!st && a->calib) {
    st = ingest_clip_scan(a->calib, &clip);
    timing = &clip;
  }
  if (!st)
    st = ingest_lamp_find(timing, a->have_roi ? a->roi : NULL, &lamp);
  if (!st)
    kip_progress("kip-ingest: lamp at %d,%d,%d,%d, %d flash frames of %d",
                 lamp.roi[0], lamp.roi[1], lamp.roi[2], lamp.roi[3], lamp.nseen,
                 timing->frames);
  if (!st)
    st = ingest_frame_rate(timing->path, lamp.seen, timing->frames,
                           a->strobe_hz, &rate);
  if (!st)
    st = check_nominal(a, timing, &rate);
  if (!st && a->calib && take.nominal_fps > 0 && clip.nominal_fps > 0 &&
      fabs(take.nominal_fps - clip.nominal_fps) > 1e-3 * clip.nominal_fps)
    st = kip_error(KIP_EINPUT,
                   "%s: the take says %g frames/s, the calibration clip %s %g: "
                   "not the same speed setting",
                   a->video, take.nominal_fps, a->calib, clip.nominal_fps);
  if (!st) {
    t.video = strdup(a->video);
    t.timing_video = strdup(timing->path);
    t.command = strdup(kip_cli_command_line(argc, argv));
    t.options = strdup(a->options);
    if (!t.video || !t.timing_video || !t.command || !t.options)
      st = kip_error(KIP_ESYSTEM, "out of memory");
  }
  if (!st) {
    t.frames = take.frames;
    t.width = take.width;
    t.height = take.height;
    t.frame_rate = rate.rate;
    t.frame_rate_sd = rate.rate_sd;
    t.strobe_hz = a->strobe_hz;
    t.timing_frames = timing->frames;
    memcpy(t.strobe_roi, lamp.roi, sizeof t.strobe_roi);
    t.roi_in_take = !a->calib;
    t.flash_threshold = lamp.threshold;
    t.flashes_expected = rate.flashes;
    t.shutter = rate.shutter;
    t.shutter_sd = rate.shutter_sd;
    t.nominal_fps = take.nominal_fps;
    st = strobe_list(&lamp, timing->frames, &t);
  }
  if (!st)
    st = copy_ints(&t.flagged_frames, take.dups, take.ndups);
  if (!st) {
    t.n_flagged = take.ndups;
    st = kip_take_write(a->out, &t);
  }
  if (!st)
    kip_progress("kip-ingest: %d frames, %.5f +- %.5f frames/s (allowed "
                 "%.5f..%.5f; %d of %d flashes seen, shutter %.3f) -> %s",
                 t.frames, t.frame_rate, t.frame_rate_sd, rate.rate_lo,
                 rate.rate_hi, t.n_strobe, t.flashes_expected, t.shutter,
                 a->out);
  kip_take_free(&t);
  ingest_lamp_free(&lamp);
  ingest_clip_free(&clip);
  ingest_clip_free(&take);
  return st;
}

int kip_ingest_take(int argc, char **argv) {
  take_args a;
  int st = parse_args(argc, argv, &a);
  if (st)
    return st;
  return ingest(&a, argc, argv);
}

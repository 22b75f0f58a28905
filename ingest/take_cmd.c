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

enum {
  OPT_OUT,
  OPT_STROBE_HZ,
  OPT_CALIBRATION,
  OPT_STROBE_ROI,
  OPT_NOMINAL_TOLERANCE,
  OPT_ALLOW_DUPLICATES
};
static const kip_cli_opt options[] = {
    {"--out", 'o', 1, OPT_OUT},
    {"--strobe-hz", 0, 1, OPT_STROBE_HZ},
    {"--calibration", 0, 1, OPT_CALIBRATION},
    {"--strobe-roi", 0, 1, OPT_STROBE_ROI},
    {"--nominal-tolerance", 0, 1, OPT_NOMINAL_TOLERANCE},
    {"--allow-duplicates", 0, 0, OPT_ALLOW_DUPLICATES},
    {NULL, 0, 0, 0}};

static int parse_one(const kip_cli *c, int id, take_args *a) {
  const char *o = c->opt, *v = c->value;
  switch (id) {
  case OPT_OUT: a->out = v; return KIP_OK;
  case OPT_STROBE_HZ: return kip_cli_positive(o, v, &a->strobe_hz);
  case OPT_CALIBRATION: a->calib = v; return KIP_OK;
  case OPT_STROBE_ROI: a->have_roi = 1; return parse_roi(v, a->roi);
  case OPT_NOMINAL_TOLERANCE: return kip_cli_positive(o, v, &a->tolerance);
  case OPT_ALLOW_DUPLICATES: a->allow_dups = 1; return KIP_OK;
  case KIP_CLI_OPERAND:
    if (a->video)
      return kip_error(KIP_EUSAGE, "more than one VIDEO ('%s', '%s')", a->video,
                       v);
    a->video = v;
    return KIP_OK;
  default: return KIP_EUSAGE; /* KIP_CLI_ERROR: the message is recorded */
  }
}

/* The options as given, for the manifest's provenance. */
static void record_option(const kip_cli *c, take_args *a, size_t *used) {
  if (*used < sizeof a->options)
    *used += (size_t)snprintf(a->options + *used, sizeof a->options - *used,
                              "%s%s%s%s", *used ? " " : "", c->opt,
                              c->value ? " " : "", c->value ? c->value : "");
}

static int parse_args(kip_cli *c, take_args *a) {
  memset(a, 0, sizeof *a);
  c->opts = options;
  a->out = "take.json";
  a->strobe_hz = NAN;
  a->tolerance = 5;
  size_t used = 0;
  for (int id; (id = kip_cli_next(c)) != KIP_CLI_END;) {
    int st = parse_one(c, id, a);
    if (st)
      return st;
    if (id >= 0)
      record_option(c, a, &used);
  }
  if (!a->video)
    return kip_error(KIP_EUSAGE, "missing VIDEO (try '%s --help')", c->prog);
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
                   "says %.4g (%.0f %% apart): is --strobe-hz right?  A "
                   "telecined or retimed film, whose file runs at another rate "
                   "than the camera did, needs --nominal-tolerance %.0f",
                   c->path, a->strobe_hz, r->rate, c->nominal_fps, 100 * rel,
                   ceil(100 * rel + 1));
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

int kip_ingest_take(kip_cli *c) {
  take_args a;
  int st = parse_args(c, &a);
  if (st)
    return st;
  /* The manifest's command is the arguments after the program's name. */
  return ingest(&a, c->argc - 1, c->argv + 1);
}

/* kip_take: take.json, written here in its own layout (one member a line,
 * eight frame times a line, integers without ".0") and read back through
 * kip_json, i.e. jansson's tree.  jansson keeps no line per value, so the
 * reader's messages name the member and the entry of a list instead;
 * kip-ingest writes one member per key, which locates a value as well. */
#define _POSIX_C_SOURCE 200809L
#include "kip_take.h"

#include "kip_error.h"
#include "kip_json.h"
#include "kip_outfile.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

void kip_take_init(kip_take *t) {
  memset(t, 0, sizeof *t);
}

void kip_take_free(kip_take *t) {
  free(t->video);
  free(t->timing_video);
  free(t->strobe_frames);
  free(t->flagged_frames);
  free(t->command);
  free(t->options);
  memset(t, 0, sizeof *t);
}

static void write_ints(FILE *fp, const int *v, int n) {
  fputc('[', fp);
  for (int i = 0; i < n; i++)
    fprintf(fp, "%s%d", i ? ", " : "", v[i]);
  fputc(']', fp);
}

static void member(FILE *fp, const char *key) {
  fputs(",\n  ", fp);
  kip_json_write_string(fp, key);
  fputs(": ", fp);
}

static void member_num(FILE *fp, const char *key, double x) {
  member(fp, key);
  kip_json_write_number(fp, x);
}

static void member_str(FILE *fp, const char *key, const char *s) {
  member(fp, key);
  kip_json_write_string(fp, s ? s : "");
}

int kip_take_write(const char *path, const kip_take *t) {
  /* A name in another encoding than UTF-8 (a file's, or an argument in the
   * command) would make a take.json jansson cannot read back. */
  const char *const keys[] = {"video", "timing_video", "command", "options"};
  const char *const text[] = {t->video, t->timing_video, t->command,
                              t->options};
  for (int k = 0; k < 4; k++)
    if (text[k] && !kip_json_is_text(text[k]))
      return kip_error(KIP_EINPUT,
                       "%s: \"%s\" is not UTF-8 text, which JSON must be", path,
                       keys[k]);
  kip_outfile out;
  int st = kip_outfile_open(&out, path);
  if (st)
    return st;
  FILE *fp = out.fp;
  fputs("{\n  \"format\": \"kipup take 1\"", fp);
  member_str(fp, "video", t->video);
  member_num(fp, "frames", t->frames);
  member_num(fp, "width", t->width);
  member_num(fp, "height", t->height);
  member_num(fp, "frame_rate", t->frame_rate);
  member_num(fp, "frame_rate_sd", t->frame_rate_sd);
  member_num(fp, "strobe_hz", t->strobe_hz);
  member(fp, "strobe_frames");
  write_ints(fp, t->strobe_frames, t->n_strobe);
  member(fp, "flagged_frames");
  write_ints(fp, t->flagged_frames, t->n_flagged);
  member_str(fp, "timing_video", t->timing_video);
  member_num(fp, "timing_frames", t->timing_frames);
  member(fp, "strobe_roi");
  write_ints(fp, t->strobe_roi, 4);
  member(fp, "roi_in_take");
  fputs(t->roi_in_take ? "true" : "false", fp);
  member_num(fp, "flash_threshold", t->flash_threshold);
  member_num(fp, "flashes_expected", t->flashes_expected);
  member_num(fp, "shutter", t->shutter);
  member_num(fp, "shutter_sd", t->shutter_sd);
  member_num(fp, "nominal_fps", t->nominal_fps);
  member(fp, "frame_times");
  fputc('[', fp);
  for (int j = 0; j < t->frames; j++)
    fprintf(fp, "%s%.9g", j ? (j % 8 ? ", " : ",\n    ") : "",
            j / t->frame_rate);
  fputc(']', fp);
  member_str(fp, "command", t->command);
  member_str(fp, "options", t->options);
  fputs("\n}\n", fp);
  return kip_outfile_commit(&out);
}

/* ---- reading ------------------------------------------------------------ */
/* jansson keeps no line per value: messages name the member, and the entry
 * of a list by its index ("FILE: \"strobe_frames\"[3]: ..."). */
typedef struct reader {
  const char *path;
  const json_t *root;
} reader;

/* What a value is, for messages; JSON_REAL stands for every number
 * (kip_json reads them all as reals), JSON_TRUE for true and false. */
static json_type kind(const json_t *v) {
  json_type t = json_typeof(v);
  return t == JSON_INTEGER ? JSON_REAL : t == JSON_FALSE ? JSON_TRUE : t;
}

static const char *kind_name(json_type t) {
  switch (t) {
  case JSON_OBJECT: return "an object";
  case JSON_ARRAY: return "an array";
  case JSON_STRING: return "a string";
  case JSON_REAL: return "a number";
  case JSON_TRUE: return "true or false";
  default: return "null";
  }
}

static int need(reader *r, const char *key, json_type type,
                const json_t **out) {
  const json_t *v = json_object_get(r->root, key);
  *out = NULL;
  if (!v)
    return kip_error(KIP_EINPUT, "%s: no member \"%s\"", r->path, key);
  if (kind(v) != type)
    return kip_error(KIP_EINPUT, "%s: \"%s\" has the wrong type: %s, not %s",
                     r->path, key, kind_name(kind(v)), kind_name(type));
  *out = v;
  return KIP_OK;
}

static int need_num(reader *r, const char *key, double lo, double hi,
                    double *x) {
  const json_t *v = NULL;
  int st = need(r, key, JSON_REAL, &v);
  if (st)
    return st;
  double d = json_number_value(v);
  if (!(d >= lo && d <= hi))
    return kip_error(KIP_EINPUT, "%s: \"%s\" = %g is out of range [%g, %g]",
                     r->path, key, d, lo, hi);
  *x = d;
  return KIP_OK;
}

static int need_int(reader *r, const char *key, int lo, int hi, int *x) {
  double d = 0; /* set when st is KIP_OK; -O3 cannot tell */
  int st = need_num(r, key, lo, hi, &d);
  if (st)
    return st;
  if (d != floor(d))
    return kip_error(KIP_EINPUT, "%s: \"%s\" is not an integer", r->path, key);
  *x = (int)d;
  return KIP_OK;
}

static int need_str(reader *r, const char *key, char **s) {
  const json_t *v = NULL;
  int st = need(r, key, JSON_STRING, &v);
  if (st)
    return st;
  if (!(*s = strdup(json_string_value(v))))
    return kip_error(KIP_ESYSTEM, "out of memory");
  return KIP_OK;
}

/* An array of integers in [lo, hi); strictly increasing when sorted. */
static int need_ints(reader *r, const char *key, int lo, int hi, int sorted,
                     int **out, int *n) {
  const json_t *v = NULL;
  int st = need(r, key, JSON_ARRAY, &v);
  if (st)
    return st;
  size_t len = json_array_size(v);
  *n = (int)len;
  *out = malloc(sizeof **out * (len ? len : 1));
  if (!*out)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t k = 0; k < len; k++) {
    const json_t *e = json_array_get(v, k);
    double d = json_number_value(e); /* 0 for what is no number */
    if (!json_is_number(e) || d != floor(d) || d < lo || d >= hi)
      return kip_error(KIP_EINPUT,
                       "%s: \"%s\"[%zu]: not a frame index in [%d, %d)",
                       r->path, key, k, lo, hi);
    (*out)[k] = (int)d;
    if (sorted && k && (*out)[k] <= (*out)[k - 1])
      return kip_error(KIP_EINPUT,
                       "%s: \"%s\"[%zu]: %d after %d, not increasing", r->path,
                       key, k, (*out)[k], (*out)[k - 1]);
  }
  return KIP_OK;
}

static int read_members(reader *r, kip_take *t) {
  const json_t *v = NULL;
  int st;
  if ((st = need(r, "format", JSON_STRING, &v)))
    return st;
  if (strcmp(json_string_value(v), "kipup take 1") != 0)
    return kip_error(KIP_EINPUT, "%s: unknown format \"%s\"", r->path,
                     json_string_value(v));
  if ((st = need_str(r, "video", &t->video)) ||
      (st = need_int(r, "frames", 1, 100000000, &t->frames)) ||
      (st = need_int(r, "width", 1, 100000, &t->width)) ||
      (st = need_int(r, "height", 1, 100000, &t->height)) ||
      (st = need_num(r, "frame_rate", 1e-6, 1e9, &t->frame_rate)) ||
      (st = need_num(r, "frame_rate_sd", 0, 1e9, &t->frame_rate_sd)) ||
      (st = need_num(r, "strobe_hz", 1e-6, 1e9, &t->strobe_hz)) ||
      (st = need_str(r, "timing_video", &t->timing_video)) ||
      (st = need_int(r, "timing_frames", 1, 100000000, &t->timing_frames)) ||
      (st = need_ints(r, "strobe_frames", 0, t->timing_frames, 1,
                      &t->strobe_frames, &t->n_strobe)) ||
      (st = need_ints(r, "flagged_frames", 0, t->frames, 1, &t->flagged_frames,
                      &t->n_flagged)))
    return st;
  int *roi = NULL, nroi = 0;
  if ((st = need_ints(r, "strobe_roi", 0, 100000, 0, &roi, &nroi)))
    return free(roi), st;
  if (nroi != 4) {
    free(roi);
    return kip_error(KIP_EINPUT, "%s: \"strobe_roi\" needs 4 numbers", r->path);
  }
  memcpy(t->strobe_roi, roi, sizeof t->strobe_roi);
  free(roi);
  if ((st = need(r, "roi_in_take", JSON_TRUE, &v)))
    return st;
  t->roi_in_take = json_is_true(v);
  if ((st = need_num(r, "flash_threshold", 0, 1e9, &t->flash_threshold)) ||
      (st = need_int(r, "flashes_expected", 0, 100000000,
                     &t->flashes_expected)) ||
      (st = need_num(r, "shutter", 0, 1, &t->shutter)) ||
      (st = need_num(r, "shutter_sd", 0, 1, &t->shutter_sd)) ||
      (st = need_num(r, "nominal_fps", 0, 1e9, &t->nominal_fps)) ||
      (st = need_str(r, "command", &t->command)) ||
      (st = need_str(r, "options", &t->options)))
    return st;
  if ((st = need(r, "frame_times", JSON_ARRAY, &v)))
    return st;
  size_t n = json_array_size(v);
  if (n != (size_t)t->frames)
    return kip_error(KIP_EINPUT,
                     "%s: \"frame_times\" has %zu entries, not frames = %d",
                     r->path, n, t->frames);
  /* kip-ingest writes frame j at j / frame_rate, and the readers time the
   * frames by frame_rate alone: times that say otherwise mean an edited or
   * damaged manifest, which must not be half believed. */
  for (size_t j = 0; j < n; j++) {
    const json_t *e = json_array_get(v, j);
    double want = (double)j / t->frame_rate;
    if (!json_is_number(e))
      return kip_error(KIP_EINPUT, "%s: \"frame_times\"[%zu]: not a number",
                       r->path, j);
    if (!(fabs(json_number_value(e) - want) <= 1e-7 * fmax(1, want)))
      return kip_error(KIP_EINPUT,
                       "%s: \"frame_times\"[%zu]: %.9g is not %zu / "
                       "frame_rate = %.9g s",
                       r->path, j, json_number_value(e), j, want);
  }
  /* The lamp in the take itself: the take timed itself, and the lamp's
   * region (masked by kip-digitize) lies inside its frames. */
  if (t->roi_in_take) {
    const int *q = t->strobe_roi;
    if (t->timing_frames != t->frames)
      return kip_error(KIP_EINPUT,
                       "%s: \"timing_frames\" = %d, but the take (%d frames) "
                       "timed itself (\"roi_in_take\")",
                       r->path, t->timing_frames, t->frames);
    if (q[2] < 1 || q[3] < 1 || q[0] + q[2] > t->width ||
        q[1] + q[3] > t->height)
      return kip_error(KIP_EINPUT,
                       "%s: \"strobe_roi\" %d,%d,%d,%d is not inside the "
                       "%dx%d frame",
                       r->path, q[0], q[1], q[2], q[3], t->width, t->height);
  }
  return KIP_OK;
}

int kip_take_read(const char *path, kip_take *t) {
  kip_take_init(t);
  json_t *root;
  int st = kip_json_read(path, &root);
  if (st)
    return st;
  reader r = {path, root};
  if (!json_is_object(root))
    st = kip_error(KIP_EINPUT, "%s: a take manifest is a JSON object, not %s",
                   path, kind_name(kind(root)));
  else
    st = read_members(&r, t);
  json_decref(root);
  if (st)
    kip_take_free(t);
  return st;
}

char *kip_take_video_path(const char *manifest, const char *video) {
  struct stat sb;
  const char *slash = strrchr(manifest, '/');
  if (video[0] == '/' || !slash || stat(video, &sb) == 0)
    return strdup(video);
  size_t d = (size_t)(slash - manifest) + 1;
  char *p = malloc(d + strlen(video) + 1);
  if (!p)
    return NULL;
  memcpy(p, manifest, d);
  strcpy(p + d, video);
  if (stat(p, &sb) != 0) {
    free(p);
    return strdup(video);
  }
  return p;
}

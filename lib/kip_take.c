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
typedef struct reader {
  const char *path;
  const kip_json *root;
} reader;

static int need(reader *r, const char *key, kip_json_type type,
                const kip_json **out) {
  const kip_json *v = kip_json_get(r->root, key);
  *out = NULL;
  if (!v)
    return kip_error(KIP_EINPUT, "%s: no member \"%s\"", r->path, key);
  if (v->type != type)
    return kip_error(KIP_EINPUT, "%s:%d: \"%s\" has the wrong type", r->path,
                     v->line, key);
  *out = v;
  return KIP_OK;
}

static int need_num(reader *r, const char *key, double lo, double hi,
                    double *x) {
  const kip_json *v = NULL;
  int st = need(r, key, KIP_JSON_NUMBER, &v);
  if (st)
    return st;
  if (!(v->num >= lo && v->num <= hi))
    return kip_error(KIP_EINPUT, "%s:%d: \"%s\" = %g is out of range", r->path,
                     v->line, key, v->num);
  *x = v->num;
  return KIP_OK;
}

static int need_int(reader *r, const char *key, int lo, int hi, int *x) {
  double d;
  int st = need_num(r, key, lo, hi, &d);
  if (st)
    return st;
  if (d != floor(d))
    return kip_error(KIP_EINPUT, "%s: \"%s\" is not an integer", r->path, key);
  *x = (int)d;
  return KIP_OK;
}

static int need_str(reader *r, const char *key, char **s) {
  const kip_json *v = NULL;
  int st = need(r, key, KIP_JSON_STRING, &v);
  if (st)
    return st;
  if (!(*s = strdup(v->str)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  return KIP_OK;
}

/* An array of integers in [lo, hi); strictly increasing when sorted. */
static int need_ints(reader *r, const char *key, int lo, int hi, int sorted,
                     int **out, int *n) {
  const kip_json *v = NULL;
  int st = need(r, key, KIP_JSON_ARRAY, &v);
  if (st)
    return st;
  *n = (int)v->n;
  *out = malloc(sizeof **out * (v->n ? v->n : 1));
  if (!*out)
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (size_t k = 0; k < v->n; k++) {
    const kip_json *e = &v->items[k];
    if (e->type != KIP_JSON_NUMBER || e->num != floor(e->num) || e->num < lo ||
        e->num >= hi)
      return kip_error(KIP_EINPUT,
                       "%s:%d: \"%s\": element %zu is not a frame index in "
                       "[%d, %d)",
                       r->path, e->line, key, k, lo, hi);
    (*out)[k] = (int)e->num;
    if (sorted && k && (*out)[k] <= (*out)[k - 1])
      return kip_error(KIP_EINPUT, "%s:%d: \"%s\" is not increasing", r->path,
                       e->line, key);
  }
  return KIP_OK;
}

static int read_members(reader *r, kip_take *t) {
  const kip_json *v = NULL;
  int st;
  if ((st = need(r, "format", KIP_JSON_STRING, &v)))
    return st;
  if (strcmp(v->str, "kipup take 1") != 0)
    return kip_error(KIP_EINPUT, "%s:%d: unknown format \"%s\"", r->path,
                     v->line, v->str);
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
  if ((st = need(r, "roi_in_take", KIP_JSON_BOOL, &v)))
    return st;
  t->roi_in_take = (int)v->num;
  if ((st = need_num(r, "flash_threshold", 0, 1e9, &t->flash_threshold)) ||
      (st = need_int(r, "flashes_expected", 0, 100000000,
                     &t->flashes_expected)) ||
      (st = need_num(r, "shutter", 0, 1, &t->shutter)) ||
      (st = need_num(r, "shutter_sd", 0, 1, &t->shutter_sd)) ||
      (st = need_num(r, "nominal_fps", 0, 1e9, &t->nominal_fps)) ||
      (st = need_str(r, "command", &t->command)) ||
      (st = need_str(r, "options", &t->options)))
    return st;
  if ((st = need(r, "frame_times", KIP_JSON_ARRAY, &v)))
    return st;
  if ((int)v->n != t->frames)
    return kip_error(KIP_EINPUT,
                     "%s:%d: \"frame_times\" has %zu entries, not "
                     "frames = %d",
                     r->path, v->line, v->n, t->frames);
  /* kip-ingest writes frame j at j / frame_rate, and the readers time the
   * frames by frame_rate alone: times that say otherwise mean an edited or
   * damaged manifest, which must not be half believed. */
  for (size_t j = 0; j < v->n; j++) {
    const kip_json *e = &v->items[j];
    double want = (double)j / t->frame_rate;
    if (e->type != KIP_JSON_NUMBER ||
        !(fabs(e->num - want) <= 1e-7 * fmax(1, want)))
      return kip_error(KIP_EINPUT,
                       "%s:%d: \"frame_times\": entry %zu is not %zu / "
                       "frame_rate = %.9g s",
                       r->path, e->line, j, j, want);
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
  kip_json root;
  int st = kip_json_read(path, &root);
  if (st)
    return st;
  reader r = {path, &root};
  if (root.type != KIP_JSON_OBJECT)
    st = kip_error(KIP_EINPUT, "%s:%d: a take manifest is a JSON object", path,
                   root.line);
  else
    st = read_members(&r, t);
  kip_json_free(&root);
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

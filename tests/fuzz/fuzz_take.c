/* Fuzz target: the take manifest (lib/kip_take.c): the JSON file reader and
 * the manifest's consistency checks.  An accepted manifest must also
 * survive kip_take_write and read back equal, since kip-ingest writes what
 * kip-digitize reads. */
#include "fuzz.h"

#include "kip_take.h"

static int same_str(const char *a, const char *b) {
  return a && b && strcmp(a, b) == 0;
}

static void take_check(const kip_take *t) {
  const int *q = t->strobe_roi;
  kip_fuzz_require(!t->roi_in_take ||
                       (t->timing_frames == t->frames && q[2] >= 1 &&
                        q[3] >= 1 && q[0] + q[2] <= t->width &&
                        q[1] + q[3] <= t->height),
                   "a lamp in the take lies inside its frames");
  kip_fuzz_require(t->frames >= 1 && t->width >= 1 && t->height >= 1,
                   "sizes are positive");
  kip_fuzz_require(t->frame_rate > 0 && t->strobe_hz > 0, "rates positive");
  for (int k = 0; k < t->n_strobe; k++)
    kip_fuzz_require(
        t->strobe_frames[k] >= 0 && t->strobe_frames[k] < t->timing_frames &&
            (k == 0 || t->strobe_frames[k] > t->strobe_frames[k - 1]),
        "strobe frames increase inside the timing clip");
  for (int k = 0; k < t->n_flagged; k++)
    kip_fuzz_require(
        t->flagged_frames[k] >= 0 && t->flagged_frames[k] < t->frames &&
            (k == 0 || t->flagged_frames[k] > t->flagged_frames[k - 1]),
        "flagged frames increase inside the take");
}

static void take_same(const kip_take *a, const kip_take *b) {
  int same =
      same_str(a->video, b->video) &&
      same_str(a->timing_video, b->timing_video) &&
      same_str(a->command, b->command) && same_str(a->options, b->options) &&
      a->frames == b->frames && a->width == b->width &&
      a->height == b->height && a->frame_rate == b->frame_rate &&
      a->frame_rate_sd == b->frame_rate_sd && a->strobe_hz == b->strobe_hz &&
      a->timing_frames == b->timing_frames &&
      !memcmp(a->strobe_roi, b->strobe_roi, sizeof a->strobe_roi) &&
      a->roi_in_take == b->roi_in_take &&
      a->flash_threshold == b->flash_threshold &&
      a->flashes_expected == b->flashes_expected && a->shutter == b->shutter &&
      a->shutter_sd == b->shutter_sd && a->nominal_fps == b->nominal_fps &&
      a->n_strobe == b->n_strobe && a->n_flagged == b->n_flagged &&
      !memcmp(a->strobe_frames, b->strobe_frames,
              sizeof(int) * (size_t)a->n_strobe) &&
      !memcmp(a->flagged_frames, b->flagged_frames,
              sizeof(int) * (size_t)a->n_flagged);
  kip_fuzz_require(same, "a written manifest reads back equal");
}

KIP_FUZZ_TARGET(take) {
  const char *path = kip_fuzz_file("take.json", data, size);
  kip_take t;
  int st = kip_take_read(path, &t);
  if (st) {
    kip_fuzz_refusal(st, path);
    kip_fuzz_require(!t.video && !t.strobe_frames && !t.flagged_frames,
                     "refusal frees all");
    return 0;
  }
  take_check(&t);
  char again[600];
  snprintf(again, sizeof again, "%s/again.json", kip_fuzz_dir());
  kip_fuzz_require(kip_take_write(again, &t) == KIP_OK, "write");
  kip_take u;
  kip_fuzz_require(kip_take_read(again, &u) == KIP_OK, "written reads back");
  take_same(&t, &u);
  kip_take_free(&u);
  kip_take_free(&t);
  return 0;
}

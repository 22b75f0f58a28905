/* take.json (docs/formats.md §5): the manifest kip-ingest writes is read
 * back the same, and the strict JSON reader refuses what is not quite JSON
 * or not quite a manifest, naming the file and line. */
#include "kip_error.h"
#include "kip_json.h"
#include "kip_take.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <stdlib.h>
#include <string.h>

static int parse_fails(const char *text, const char *expect) {
  kip_json v;
  int st = kip_json_parse(text, "t.json", &v);
  if (st == 0) {
    kip_json_free(&v);
    return 0;
  }
  return strstr(kip_error_message(), expect) != NULL;
}

static void test_json_strict(void) {
  kip_json v;
  CHECK(kip_json_parse("{\"a\": [1, -2.5e3, true, null, \"x\\n\\u0041\"]}",
                       "t.json", &v) == 0,
        "%s", kip_error_message());
  const kip_json *a = kip_json_get(&v, "a");
  CHECK(a && a->type == KIP_JSON_ARRAY && a->n == 5, "array");
  if (a && a->n == 5) {
    CHECK_CLOSE(a->items[1].num, -2500, 0);
    CHECK(a->items[2].type == KIP_JSON_BOOL && a->items[2].num == 1, "true");
    CHECK(a->items[3].type == KIP_JSON_NULL, "null");
    CHECK(strcmp(a->items[4].str, "x\nA") == 0, "escapes: '%s'",
          a->items[4].str);
  }
  kip_json_free(&v);
  CHECK(parse_fails("{\"a\": [1, 2,]}", "t.json:1: trailing comma"),
        "trailing comma: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": 1, \"a\": 2}", "duplicate"), "duplicate key");
  CHECK(parse_fails("{\"a\": NaN}", "t.json:1"), "NaN");
  CHECK(parse_fails("{\"a\": 01}", "leading zero"), "leading zero");
  CHECK(parse_fails("{\"a\": 1}\n\nx", "t.json:3: text after"),
        "garbage after: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": \"open", "unterminated"), "unterminated");
  CHECK(parse_fails("", "end of file"), "empty");
}

static void fill(kip_take *t) {
  static int strobe[] = {3, 8, 12, 17};
  static int flagged[] = {5};
  kip_take_init(t);
  t->video = strdup("take dir/take \"1\".avi");
  t->timing_video = strdup("calib.avi");
  t->command = strdup("kip-ingest take.avi --strobe-hz 13.44");
  t->options = strdup("--strobe-hz 13.44");
  t->frames = 20;
  t->width = 320;
  t->height = 240;
  t->frame_rate = 62.10123456789;
  t->frame_rate_sd = 0.0012;
  t->strobe_hz = 13.44;
  t->timing_frames = 621;
  t->strobe_roi[0] = 11, t->strobe_roi[1] = 12, t->strobe_roi[2] = 10,
  t->strobe_roi[3] = 9;
  t->flash_threshold = 123.5;
  t->flashes_expected = 135;
  t->shutter = 0.5;
  t->shutter_sd = 0.01;
  t->nominal_fps = 62.1;
  t->strobe_frames = malloc(sizeof strobe);
  memcpy(t->strobe_frames, strobe, sizeof strobe);
  t->n_strobe = 4;
  t->flagged_frames = malloc(sizeof flagged);
  memcpy(t->flagged_frames, flagged, sizeof flagged);
  t->n_flagged = 1;
}

static void test_take_round_trip(void) {
  kip_take t, r;
  fill(&t);
  char path[512];
  snprintf(path, sizeof path, "%s", kip_test_path("take_rt.json"));
  CHECK(kip_take_write(path, &t) == 0, "%s", kip_error_message());
  CHECK(kip_take_read(path, &r) == 0, "%s", kip_error_message());
  CHECK(strcmp(r.video, t.video) == 0, "video '%s'", r.video);
  CHECK(r.frames == 20 && r.width == 320 && r.height == 240, "size");
  CHECK(r.frame_rate == t.frame_rate, "rate %.17g", r.frame_rate);
  CHECK(r.n_strobe == 4 && r.strobe_frames[3] == 17, "strobe frames");
  CHECK(r.n_flagged == 1 && r.flagged_frames[0] == 5, "flagged");
  CHECK(r.strobe_roi[1] == 12 && r.strobe_roi[3] == 9, "roi");
  CHECK(r.roi_in_take == 0 && r.timing_frames == 621, "timing");
  kip_take_free(&r);
  kip_take_free(&t);
}

static void test_take_refusals(void) {
  kip_take t;
  char path[512];
  snprintf(path, sizeof path, "%s", kip_test_path("take_bad.json"));
  kip_test_write_file(path, "{\"format\": \"kipup take 1\", \"video\": 3}");
  CHECK(kip_take_read(path, &t) != 0 &&
            strstr(kip_error_message(), "\"video\" has the wrong type"),
        "%s", kip_error_message());
  kip_test_write_file(path, "[1, 2]");
  CHECK(kip_take_read(path, &t) != 0 &&
            strstr(kip_error_message(), "take_bad.json:1: a take manifest"),
        "%s", kip_error_message());
  /* A strobe frame outside the clip is caught with its line. */
  fill(&t);
  t.strobe_frames[3] = 700;
  CHECK(kip_take_write(path, &t) == 0, "write");
  kip_take_free(&t);
  kip_take r;
  CHECK(kip_take_read(path, &r) != 0 &&
            strstr(kip_error_message(), "\"strobe_frames\": element 3"),
        "%s", kip_error_message());
  CHECK(kip_take_read(kip_test_path("no_such.json"), &r) != 0 &&
            strstr(kip_error_message(), "cannot open"),
        "%s", kip_error_message());
}

int main(void) {
  KIP_RUN(test_json_strict);
  KIP_RUN(test_take_round_trip);
  KIP_RUN(test_take_refusals);
  KIP_TEST_EXIT();
}

/* take.json (docs/formats.md §5): the manifest kip-ingest writes is read back the
 * same, and the strict JSON reader (jansson under lib/kip_json.c) refuses
 * what is not quite JSON, naming FILE:LINE:COLUMN, or not quite a manifest,
 * naming the member and entry.  The quirk cases fail if a guard of
 * kip_json is removed: jansson by default keeps the last of duplicate keys,
 * refuses integers beyond json_int_t and scalars at the top, and skips a
 * NUL byte after a number. */
#include "kip_error.h"
#include "kip_json.h"
#include "kip_take.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <float.h>
#include <stdlib.h>
#include <string.h>

static int parse_len(const char *text, size_t len, const char *expect) {
  json_t *v;
  int st = kip_json_parse(text, len, "t.json", &v);
  if (st == 0) {
    json_decref(v);
    return 0;
  }
  return v == NULL && strstr(kip_error_message(), expect) != NULL;
}

static int parse_fails(const char *text, const char *expect) {
  return parse_len(text, strlen(text), expect);
}

static void test_json_strict(void) {
  json_t *v;
  const char *text = "{\"a\": [1, -2.5e3, true, null, \"x\\n\\u0041\"]}";
  CHECK(kip_json_parse(text, strlen(text), "t.json", &v) == 0, "%s",
        kip_error_message());
  const json_t *a = json_object_get(v, "a");
  CHECK(json_is_array(a) && json_array_size(a) == 5, "array");
  if (json_array_size(a) == 5) {
    CHECK_CLOSE(json_number_value(json_array_get(a, 1)), -2500, 0);
    CHECK(json_is_true(json_array_get(a, 2)), "true");
    CHECK(json_is_null(json_array_get(a, 3)), "null");
    CHECK(strcmp(json_string_value(json_array_get(a, 4)), "x\nA") == 0,
          "escapes: '%s'", json_string_value(json_array_get(a, 4)));
  }
  json_decref(v);
  CHECK(
      parse_fails("{\"a\": [1, 2,]}", "t.json:1:13: trailing comma before ']'"),
      "trailing comma: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": 1,\n  }", "t.json:2:3: trailing comma before '}'"),
        "trailing comma: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": 1, \"a\": 2}", "t.json:1:12: duplicate key \"a\""),
        "duplicate key: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": NaN}", "t.json:1:9: invalid token near 'NaN'"),
        "NaN: %s", kip_error_message());
  CHECK(parse_fails("[-Infinity]", "t.json:1:2: invalid token"), "-inf: %s",
        kip_error_message());
  CHECK(parse_fails("[1e400]", "t.json:1:6: real number overflow"),
        "overflow: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": 01}", "t.json:1:7: invalid token near '0'"),
        "leading zero: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": 1}\n\nx",
                    "t.json:3:1: text after the JSON value near 'x'"),
        "garbage after: %s", kip_error_message());
  CHECK(parse_fails("{\"a\": \"open", "t.json:1:11: unterminated string"),
        "unterminated: %s", kip_error_message());
  CHECK(parse_fails("[\"caf\xe9\"]", "t.json:1:5: unable to decode byte 0xe9"),
        "Latin-1: %s", kip_error_message());
  CHECK(parse_fails("[\"a\\u0000b\"]", "t.json:1:11: \\u0000 in a string"),
        "\\u0000: %s", kip_error_message());
  CHECK(parse_fails("", "t.json:1: unexpected end of file"), "empty: %s",
        kip_error_message());
  CHECK(parse_fails("{\n", "t.json:2: unexpected end of file"), "open: %s",
        kip_error_message());
  char deep[2100];
  memset(deep, '[', sizeof deep);
  CHECK(parse_len(deep, sizeof deep, "t.json:1:2049: maximum parsing depth"),
        "deep: %s", kip_error_message());
}

/* What kip_json asks of jansson beyond its defaults. */
static void test_json_guards(void) {
  /* A NUL byte: jansson would read "[1\0]" as [1]. */
  CHECK(parse_len("[1\0]", 4, "t.json:1:3: NUL byte in a text file"), "NUL: %s",
        kip_error_message());
  CHECK(parse_len("{\n \"a\": \"\0\"}", 12, "t.json:2:8: NUL byte"), "NUL: %s",
        kip_error_message());
  CHECK(parse_fails("\xEF\xBB\xBF{}", "t.json:1:1: byte-order mark"), "BOM: %s",
        kip_error_message());
  /* Integers are reals, also beyond json_int_t; scalars at the top. */
  json_t *v;
  const char *big = "[7, 12345678901234567890123]";
  CHECK(kip_json_parse(big, strlen(big), "t.json", &v) == 0, "%s",
        kip_error_message());
  CHECK(json_is_real(json_array_get(v, 0)) &&
            json_real_value(json_array_get(v, 1)) == 1.2345678901234568e22,
        "integers as reals");
  json_decref(v);
  CHECK(kip_json_parse("3", 1, "t.json", &v) == 0 && json_is_real(v),
        "a number at the top: %s", kip_error_message());
  json_decref(v);
}

/* The writer: every double back bit for bit through jansson, never "nan". */
static void test_json_numbers(void) {
  const double x[] = {0.1 + 0.2, 1e-300,  DBL_MAX,
                      DBL_MIN,   -0.0,    62.10123456789,
                      5e-324,    1 / 3.0, 123456789012345678.0};
  char buf[64];
  for (size_t k = 0; k < sizeof x / sizeof x[0]; k++) {
    FILE *fp = fmemopen(buf, sizeof buf, "w");
    kip_json_write_number(fp, x[k]);
    fclose(fp);
    json_t *v;
    CHECK(kip_json_parse(buf, strlen(buf), "t.json", &v) == 0 &&
              json_number_value(v) == x[k] &&
              signbit(json_number_value(v)) == signbit(x[k]),
          "%.17g wrote '%s'", x[k], buf);
    json_decref(v);
  }
  const double bad[] = {NAN, INFINITY, -INFINITY};
  for (size_t k = 0; k < 3; k++) {
    FILE *fp = fmemopen(buf, sizeof buf, "w");
    kip_json_write_number(fp, bad[k]);
    fclose(fp);
    CHECK(strcmp(buf, "null") == 0, "%g wrote '%s'", bad[k], buf);
  }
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
            strstr(kip_error_message(), "take_bad.json: a take manifest is a "
                                        "JSON object, not an array"),
        "%s", kip_error_message());
  /* A strobe frame outside the clip is caught with its index. */
  fill(&t);
  t.strobe_frames[3] = 700;
  CHECK(kip_take_write(path, &t) == 0, "write");
  kip_take_free(&t);
  kip_take r;
  CHECK(kip_take_read(path, &r) != 0 &&
            strstr(kip_error_message(), "\"strobe_frames\"[3]: not a frame "
                                        "index in [0, 621)"),
        "%s", kip_error_message());
  CHECK(kip_take_read(kip_test_path("no_such.json"), &r) != 0 &&
            strstr(kip_error_message(), "cannot open"),
        "%s", kip_error_message());
  CHECK(kip_take_read("tests", &r) != 0 &&
            strcmp(kip_error_message(), "tests: read error: Is a directory") ==
                0,
        "%s", kip_error_message());
  /* Frame times are checked entry by entry. */
  fill(&t);
  CHECK(kip_take_write(path, &t) == 0, "write");
  kip_take_free(&t);
  FILE *fp = fopen(path, "r");
  char text[4096];
  size_t n = fp ? fread(text, 1, sizeof text - 1, fp) : 0;
  if (fp)
    fclose(fp);
  text[n] = '\0';
  char *ft = strstr(text, "\"frame_times\": [0, ");
  CHECK(ft != NULL, "frame_times in '%s'", text);
  if (ft) {
    memcpy(ft + strlen("\"frame_times\": [0, "), "0.5", 3);
    kip_test_write_file(path, text);
    CHECK(kip_take_read(path, &r) != 0 &&
              strstr(kip_error_message(),
                     "take_bad.json: \"frame_times\"[1]: 0.5") &&
              strstr(kip_error_message(), "is not 1 / frame_rate = "),
          "%s", kip_error_message());
  }
  /* A name jansson could not read back is not written. */
  fill(&t);
  free(t.video);
  t.video = strdup("caf\xe9.avi");
  CHECK(kip_take_write(path, &t) != 0 &&
            strstr(kip_error_message(), "\"video\" is not UTF-8 text"),
        "%s", kip_error_message());
  kip_take_free(&t);
}

int main(void) {
  KIP_RUN(test_json_strict);
  KIP_RUN(test_json_guards);
  KIP_RUN(test_json_numbers);
  KIP_RUN(test_take_round_trip);
  KIP_RUN(test_take_refusals);
  KIP_TEST_EXIT();
}

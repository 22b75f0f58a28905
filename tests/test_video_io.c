/* The OpenCV shim (lib/video/kip_video.h): takes written as MJPG AVI, H.264
 * MP4 and PNG sequences read back with their size and frame count, nothing
 * appears before commit and nothing is left after abort, noise is
 * deterministic, and the image operations the film stages rely on behave. */
#include "kip_error.h"
#include "kip_test.h"
#include "kip_testutil.h"
#include "video/kip_video.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static void pattern(kip_frame *f, int j) {
  for (int y = 0; y < f->h; y++)
    for (int x = 0; x < f->w; x++)
      f->px[y * f->w + x] =
          (unsigned char)(((x / 8 + y / 8 + j) % 2) ? 200 : 40);
}

static int exists(const char *p) {
  struct stat st;
  return stat(p, &st) == 0;
}

static int count_frames(const char *path, int *w, int *h, double *mean_err) {
  kip_vreader *r;
  if (kip_vreader_open(path, &r))
    return -1;
  kip_frame f = {0, 0, NULL}, ref;
  kip_frame_alloc(&ref, 64, 48);
  int n = 0, got = 1;
  double err = 0;
  while (kip_vreader_next(r, &f, &got) == 0 && got) {
    pattern(&ref, n);
    for (int i = 0; i < f.w * f.h && f.w == 64; i++)
      err += abs(f.px[i] - ref.px[i]);
    *w = f.w, *h = f.h;
    n++;
  }
  *mean_err = n ? err / (n * 64.0 * 48.0) : 0;
  kip_frame_free(&f);
  kip_frame_free(&ref);
  kip_vreader_close(r);
  return n;
}

static void write_take(const char *path, int n, int commit) {
  kip_vwriter *wr;
  CHECK(kip_vwriter_open(path, 64, 48, 62.1, 90, &wr) == 0, "%s",
        kip_error_message());
  kip_frame f;
  kip_frame_alloc(&f, 64, 48);
  for (int j = 0; j < n; j++) {
    pattern(&f, j);
    CHECK(kip_vwriter_write(wr, &f) == 0, "%s", kip_error_message());
  }
  kip_frame_free(&f);
  if (commit)
    CHECK(kip_vwriter_commit(wr) == 0, "%s", kip_error_message());
  else
    kip_vwriter_abort(wr);
}

/* A 12-frame take written to name and read back: its frames, size and
 * rate, its codec (inter: whether it predicts frames from others) and a
 * mean error below max_err after the codec. */
static void round_trip(const char *name, double max_err, double fps_tol,
                       const char *codec, int inter) {
  char path[512];
  snprintf(path, sizeof path, "%s", kip_test_path(name));
  unlink(path);
  write_take(path, 12, 1);
  int w = 0, h = 0;
  double err;
  CHECK(count_frames(path, &w, &h, &err) == 12, "%s: 12 frames", name);
  CHECK(w == 64 && h == 48, "%s: size %dx%d", name, w, h);
  CHECK(err < max_err, "%s: mean abs error %g", name, err);
  kip_vreader *r;
  CHECK(kip_vreader_open(path, &r) == 0, "reopen");
  CHECK_CLOSE(kip_vreader_nominal_fps(r), 62.1, fps_tol);
  CHECK(kip_vreader_frame_hint(r) == 12, "hint %d", kip_vreader_frame_hint(r));
  CHECK(strcmp(kip_vreader_codec(r), codec) == 0, "%s: codec '%s'", name,
        kip_vreader_codec(r));
  CHECK(kip_vreader_inter_frame(r) == inter, "%s: inter-frame %d", name,
        kip_vreader_inter_frame(r));
  kip_vreader_close(r);
}

static void test_avi_round_trip(void) {
  round_trip("io.avi", 6, 1e-3, "MJPG", 0);
}

/* H.264 in MP4 (an inter-frame codec): the file an MP4 whose video track
 * is AVC ('ftyp' and 'avc1' boxes). */
static void test_mp4_round_trip(void) {
  round_trip("io.mp4", 12, 1e-2, "avc1", 1);
  char cmd[1200];
  const char *path = kip_test_path("io.mp4");
  snprintf(cmd, sizeof cmd, "grep -q ftyp %s && grep -q avc1 %s", path, path);
  CHECK(system(cmd) == 0, "%s: an MP4 with an AVC track", path);
}

/* A name that says neither container is refused, and nothing written. */
static void test_writer_refuses_other_names(void) {
  kip_vwriter *wr;
  const char *path = kip_test_path("io.mov");
  CHECK(kip_vwriter_open(path, 64, 48, 62.1, 90, &wr) == KIP_EUSAGE &&
            strstr(kip_error_message(), "io.mov: want NAME.avi"),
        "%s", kip_error_message());
  CHECK(!exists(path), "nothing written");
}

static void test_png_sequence(void) {
  char dir[512], pat[600];
  snprintf(dir, sizeof dir, "%s", kip_test_path("io_png"));
  snprintf(pat, sizeof pat, "%s/%%04d.png", dir);
  write_take(pat, 5, 1);
  int w = 0, h = 0;
  double err;
  CHECK(count_frames(dir, &w, &h, &err) == 5, "directory of 5 frames");
  CHECK(err == 0, "PNG is lossless (%g)", err);
  CHECK(count_frames(pat, &w, &h, &err) == 5, "pattern of 5 frames");
  kip_vreader *r;
  CHECK(kip_vreader_open(dir, &r) == 0, "reopen");
  CHECK(strcmp(kip_vreader_codec(r), "images") == 0 &&
            !kip_vreader_inter_frame(r),
        "codec '%s'", kip_vreader_codec(r));
  kip_vreader_close(r);
  /* A second take replaces the first whole. */
  write_take(pat, 3, 1);
  CHECK(count_frames(dir, &w, &h, &err) == 3, "replaced by 3 frames");
}

static void test_abort_leaves_nothing(void) {
  char path[512];
  snprintf(path, sizeof path, "%s", kip_test_path("aborted.avi"));
  unlink(path);
  write_take(path, 4, 0);
  CHECK(!exists(path), "no output after abort");
  char cmd[700];
  snprintf(cmd, sizeof cmd, "ls -a %s | grep -q '^\\.aborted'",
           kip_test_path(""));
  CHECK(system(cmd) != 0, "no temporary left");
}

static void test_reader_refusals(void) {
  kip_vreader *r;
  char dir[512];
  snprintf(dir, sizeof dir, "%s", kip_test_path("io_empty"));
  mkdir(dir, 0755);
  CHECK(kip_vreader_open(dir, &r) == KIP_EINPUT &&
            strstr(kip_error_message(), "no image files"),
        "%s", kip_error_message());
  CHECK(kip_vreader_open(kip_test_path("none.avi"), &r) == KIP_EINPUT &&
            strstr(kip_error_message(), "cannot open"),
        "%s", kip_error_message());
  char junk[512];
  snprintf(junk, sizeof junk, "%s", kip_test_path("junk.avi"));
  kip_test_write_file(junk, "this is not a video at all\n");
  CHECK(kip_vreader_open(junk, &r) == KIP_EINPUT, "junk refused");
}

/* A container with no frames opens, reads none, and kip-ingest says so. */
static void test_no_frames(void) {
  char path[512], json[512];
  snprintf(path, sizeof path, "%s", kip_test_path("zero.avi"));
  snprintf(json, sizeof json, "%s", kip_test_path("zero.json"));
  write_take(path, 0, 1);
  int w = 0, h = 0;
  double err;
  CHECK(count_frames(path, &w, &h, &err) == 0, "no frames read");
  unlink(json);
  CHECK(kip_test_run("kip-ingest %s --strobe-hz 13.44 -o %s 2>/dev/null", path,
                     json) == 1,
        "kip-ingest refuses an empty take");
  CHECK(!exists(json), "no manifest written");
}

static void test_noise_deterministic(void) {
  float a[100] = {0}, b[100] = {0}, c[100] = {0};
  kip_video_add_noise(a, 10, 10, 2.0, 7);
  kip_video_add_noise(b, 10, 10, 2.0, 7);
  kip_video_add_noise(c, 10, 10, 2.0, 8);
  CHECK(memcmp(a, b, sizeof a) == 0, "same seed, same noise");
  CHECK(memcmp(a, c, sizeof a) != 0, "other seed, other noise");
  double s2 = 0;
  for (int i = 0; i < 100; i++)
    s2 += a[i] * a[i];
  CHECK(s2 / 100 > 1.5 && s2 / 100 < 7, "variance %g near 4", s2 / 100);
}

static void test_tophat_and_blobs(void) {
  kip_frame f;
  kip_frame_alloc(&f, 40, 30);
  memset(f.px, 100, 40 * 30);
  for (int x = 5; x < 35; x++) /* a 2 px bright stroke */
    f.px[10 * 40 + x] = f.px[11 * 40 + x] = 230;
  for (int y = 0; y < 30; y++) /* a broad bright area: an edge */
    for (int x = 30; x < 40; x++)
      if (y > 15)
        f.px[y * 40 + x] = 180;
  unsigned char th[1200];
  kip_video_tophat(&f, 7, th);
  CHECK(th[10 * 40 + 20] == 130, "stroke kept: %d", th[10 * 40 + 20]);
  CHECK(th[25 * 40 + 35] == 0, "broad area removed: %d", th[25 * 40 + 35]);
  unsigned char mask[1200];
  for (int i = 0; i < 1200; i++)
    mask[i] = th[i] > 50;
  int labels[1200], n = 0;
  kip_blob *b = NULL;
  CHECK(kip_video_components(mask, 40, 30, labels, &b, &n) == 0, "labels");
  CHECK(n == 1 && b[0].area == 60 && b[0].w == 30 && b[0].h == 2,
        "one 30x2 blob (n %d)", n);
  free(b);
  kip_frame_free(&f);
}

int main(void) {
  KIP_RUN(test_avi_round_trip);
  KIP_RUN(test_mp4_round_trip);
  KIP_RUN(test_writer_refuses_other_names);
  KIP_RUN(test_png_sequence);
  KIP_RUN(test_abort_leaves_nothing);
  KIP_RUN(test_reader_refusals);
  KIP_RUN(test_no_frames);
  KIP_RUN(test_noise_deterministic);
  KIP_RUN(test_tophat_and_blobs);
  KIP_TEST_EXIT();
}

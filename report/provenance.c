/* What the report's data are, decided from the data themselves: a take
 * that came with a truth file was rendered by kip-synth (a real film has
 * none), and the truth file names the motion it was rendered from; a
 * motion is a simulation when kip-optimize simulate wrote it.  The labels
 * and captions say "synthetic", "simulated" or "film" from this, never
 * "measured" for data nobody measured. */
#include "kip_error.h"
#include "kip_take.h"
#include "report.h"

#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* kip-synth writes the truth beside the video: take.avi -> take.truth.sto. */
void report_truth_beside(const char *video, char *out, size_t cap) {
  snprintf(out, cap, "%s", video);
  char *dot = strrchr(out, '.'), *slash = strrchr(out, '/');
  if (dot && (!slash || dot > slash))
    *dot = '\0';
  size_t n = strlen(out);
  snprintf(out + n, cap - n, ".truth.sto");
}

static int exists(const char *path) {
  struct stat st;
  return stat(path, &st) == 0 && S_ISREG(st.st_mode);
}

/* The take's video as the manifest names it, resolved beside the
 * manifest; "" when the manifest cannot be read (the figures that need
 * it say why). */
static void take_video(const char *manifest, char *video, size_t cap) {
  kip_take take;
  kip_take_init(&take);
  video[0] = '\0';
  if (kip_take_read(manifest, &take) == KIP_OK) {
    char *path = kip_take_video_path(manifest, take.video);
    snprintf(video, cap, "%s", path ? path : take.video);
    free(path);
  }
  kip_take_free(&take);
}

void report_find_provenance(report_inputs *in) {
  report_provenance *p = &in->prov;
  memset(p, 0, sizeof *p);
  take_video(in->take, p->video, sizeof p->video);
  if (!*in->truth && *p->video) {
    char beside[sizeof in->truth];
    report_truth_beside(p->video, beside, sizeof beside);
    if (exists(beside))
      snprintf(in->truth, sizeof in->truth, "%s", beside);
  }
  kip_sto t;
  if (!*in->truth || kip_sto_read(in->truth, &t) != KIP_OK)
    return; /* no truth: film (a malformed one is the table's to name) */
  p->synthetic = 1;
  const char *src = kip_sto_meta(&t, "source");
  snprintf(p->source, sizeof p->source, "%s", src ? src : "");
  kip_sto_free(&t);
}

const char *report_film_words(const report_inputs *in) {
  return in->prov.synthetic ? "digitized from the synthetic take" : "film";
}

static int same_file(const char *a, const char *b) {
  struct stat sa, sb;
  return *a && *b && stat(a, &sa) == 0 && stat(b, &sb) == 0 &&
         sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void report_series_words(const report_inputs *in, const char *path,
                         const char *what, char *buf, size_t cap) {
  kip_sto s;
  if (!path || kip_sto_read(path, &s) != KIP_OK) {
    snprintf(buf, cap, "%s (%s)", what, path ? path : "?");
    return;
  }
  const char *cmd = kip_sto_meta(&s, "command");
  int simulated = !strcmp(s.name, "motion") || (cmd && strstr(cmd, "simulate"));
  int digitized = !strcmp(s.name, "angles") || !strcmp(s.name, "smoothed");
  if (simulated && in->prov.synthetic && same_file(path, in->prov.source))
    snprintf(buf, cap, "simulated %s (the synthetic take's source)", what);
  else if (simulated)
    snprintf(buf, cap, "simulated %s", what);
  else if (digitized)
    snprintf(buf, cap, "%s %s", what, report_film_words(in));
  else
    snprintf(buf, cap, "%s (%s)", what, path);
  kip_sto_free(&s);
}

void report_validated_words(const report_inputs *in, const kip_sto *validate,
                            const char *what, char *buf, size_t cap) {
  report_series_words(in, kip_sto_meta(validate, "source"), what, buf, cap);
}

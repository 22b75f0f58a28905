/* kip_take: the take manifest (take.json, docs/formats.md §5) that kip-ingest
 * writes and kip-digitize reads.
 *
 * It says which video holds the take, its size, and how it was timed: the
 * frame rate measured from the strobe with its standard deviation, the
 * frames in which a flash was seen, and the frames the reader should not
 * trust.  Frame j is taken at time j / frame_rate (first frame at 0). */
#ifndef KIP_TAKE_H
#define KIP_TAKE_H

typedef struct kip_take {
  char *video; /* the take, as kip-ingest was given it */
  int frames, width, height;
  double frame_rate, frame_rate_sd; /* frames/s */
  double strobe_hz;                 /* the generator's frequency */
  char *timing_video;     /* the clip whose flashes timed it (take or calib) */
  int timing_frames;      /* frames in that clip */
  int strobe_roi[4];      /* lamp x, y, w, h in the timing clip (pixels) */
  int roi_in_take;        /* the lamp is in the take itself (mask it there) */
  double flash_threshold; /* lamp mean grey level that counts as a flash */
  int *strobe_frames;     /* frames of the timing clip that saw a flash */
  int n_strobe;
  int flashes_expected;       /* flashes the fit puts inside the clip */
  double shutter, shutter_sd; /* open fraction of the frame period */
  int *flagged_frames;        /* frames of the take not to be trusted */
  int n_flagged;
  double nominal_fps; /* what the container claims (0: none) */
  char *command;      /* provenance */
  char *options;
} kip_take;

void kip_take_init(kip_take *t);
void kip_take_free(kip_take *t);
/* Atomic write (temporary + rename); strings that are not UTF-8 are
 * refused (JSON holds nothing else). */
int kip_take_write(const char *path, const kip_take *t);
/* Strict read: every required member present with the right type and
 * consistent values.  Errors name the file and the member, and the entry
 * of a list by its index (FILE: "frame_times"[12]: ...); JSON syntax
 * errors name FILE:LINE:COLUMN. */
int kip_take_read(const char *path, kip_take *t);

/* Resolve the take's video path: as written when it exists, otherwise
 * relative to the directory of the manifest.  Returns a malloc'ed path. */
char *kip_take_video_path(const char *manifest, const char *video);

#endif

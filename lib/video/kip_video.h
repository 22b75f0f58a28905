/* kip_video: the C face of OpenCV for the film stages.
 *
 * OpenCV has no C API any more, so this header is the one place the film
 * stages meet it: reading a take (any container OpenCV opens, an image
 * directory, or a printf pattern such as dir/%04d.png), writing one (MJPG
 * in AVI, or a PNG sequence), and the few image operations that OpenCV does
 * better than we would by hand.  Frames are 8-bit grey: the film of the
 * study was black and white, and the tapes and the strobe are luminance.
 * Every fallible call returns a kip_error status (kip_error.h). */
#ifndef KIP_VIDEO_H
#define KIP_VIDEO_H

#include "kip_outfile.h"

#ifdef __cplusplus
extern "C" {
#endif

/* A grey frame; px holds h rows of w bytes (stride == w). */
typedef struct kip_frame {
  int w, h;
  unsigned char *px;
} kip_frame;

/* Allocate px for w x h (zeroed); free with kip_frame_free. */
int kip_frame_alloc(kip_frame *f, int w, int h);
void kip_frame_free(kip_frame *f);

/* ---- reading --------------------------------------------------------- */
typedef struct kip_vreader kip_vreader;

/* Open path: a directory (its *.png, *.jpg, *.jpeg, *.tif, *.bmp files in
 * name order), a pattern with a printf %d conversion (frames from index 0
 * or 1 until the first missing file), or a video file.  Errors: missing
 * path, nothing OpenCV can open, an empty directory. */
int kip_vreader_open(const char *path, kip_vreader **r);
/* Next frame into f (reallocated as needed); *got = 0 at the end.  A frame
 * that cannot be decoded, or a video that ends before its header says, is
 * an error naming the path and the frame index. */
int kip_vreader_next(kip_vreader *r, kip_frame *f, int *got);
/* Frame rate the container claims (0 when it has none, e.g. images):
 * only a cross-check, the strobe times the take. */
double kip_vreader_nominal_fps(const kip_vreader *r);
/* The video's codec, its fourcc as text ("MJPG", "avc1", ...; "" when the
 * container gives none), or "images" for a sequence of image files. */
const char *kip_vreader_codec(const kip_vreader *r);
/* 1 if the codec predicts frames from others (H.264, HEVC, MPEG-4, VP9,
 * AV1, any not known to code each frame alone, a video that names none),
 * whose errors follow the motion; 0 for MJPG, lossless and raw video, and
 * image files. */
int kip_vreader_inter_frame(const kip_vreader *r);
/* Frames the container claims (-1 when unknown). */
int kip_vreader_frame_hint(const kip_vreader *r);
void kip_vreader_close(kip_vreader *r);

/* ---- writing --------------------------------------------------------- */
typedef struct kip_vwriter kip_vwriter;

/* Write a take to path: "*.avi" is MJPG (FFmpeg's encoder, its own rate
 * control: quality is unused, compress frames first with
 * kip_video_jpeg_roundtrip to set a JPEG quality); "*.mp4" is H.264
 * (FFmpeg's libx264, at the bit rate OpenCV gives it); a path with a printf %d
 * conversion ("dir/%04d.png") is a PNG sequence in a new directory.  Nothing
 * appears at path until kip_vwriter_commit: frames go to a hidden temporary
 * beside it. */
int kip_vwriter_open(const char *path, int w, int h, double fps, int quality,
                     kip_vwriter **wr);
int kip_vwriter_write(kip_vwriter *wr, const kip_frame *f);
/* Close and rename into place (replacing an earlier take). */
int kip_vwriter_commit(kip_vwriter *wr);
/* Close and remove the temporary; path is left as it was. */
void kip_vwriter_abort(kip_vwriter *wr);
/* For a take whose video commits together with other outputs
 * (kip_outfile_publish): close and check the video, leaving it complete in
 * its temporary, described by *r.  On failure the temporary is removed;
 * kip_vwriter_abort then only frees wr. */
int kip_vwriter_finish(kip_vwriter *wr, kip_outfile_ready *r);
/* After a successful kip_outfile_publish: free wr. */
void kip_vwriter_release(kip_vwriter *wr);

/* ---- image operations ------------------------------------------------ */
/* Gaussian sensor noise of sd sigma (grey levels) added to a float image
 * (w*h values), from OpenCV's generator seeded with seed: deterministic. */
int kip_video_add_noise(float *img, int w, int h, double sigma,
                        unsigned long long seed);
/* Compress to JPEG at quality and decode again in place: the artefacts of a
 * lossy codec, for outputs (PNG) that do not compress themselves. */
int kip_video_jpeg_roundtrip(kip_frame *f, int quality);

/* White top-hat with a square element of side k (odd): the frame minus
 * its morphological opening, so thin bright strokes (tapes) stand out of
 * any background level and broad shapes and edges vanish.  out is w*h.
 * kip-digitize runs its own on every frame (digitize/tophat.c, half the
 * instructions); tests/test_digitize_tophat.c holds it to this one. */
int kip_video_tophat(const kip_frame *f, int k, unsigned char *out);

/* One 8-connected component of a binary mask. */
typedef struct kip_blob {
  int x, y, w, h; /* bounding box */
  int area;       /* pixels */
} kip_blob;

/* Label the non-zero pixels of mask (w*h): labels[i] = 0 for background,
 * 1..*n for components; blobs[k-1] describes label k.  *blobs is
 * malloc'ed (free it), *n may be 0. */
int kip_video_components(const unsigned char *mask, int w, int h, int *labels,
                         kip_blob **blobs, int *n);
/* The same inside the region x0, y0, rw, rh only: labels outside it are
 * left as they were (bounding boxes are in whole-image coordinates). */
int kip_video_components_roi(const unsigned char *mask, int w, int h, int x0,
                             int y0, int rw, int rh, int *labels,
                             kip_blob **blobs, int *n);

/* ---- a window (kip-digitize review) ----------------------------------- */
typedef struct kip_window kip_window;

/* Open a window named title on the display (OpenCV's highgui).  Errors:
 * no display (DISPLAY unset). */
int kip_window_open(const char *title, kip_window **w);
/* Show an image: h rows of w pixels, 4 bytes each (blue, green, red, and
 * one unused: cairo's RGB24), stride bytes apart. */
int kip_window_show(kip_window *win, const unsigned char *px, int w, int h,
                    int stride);
/* The next event within ms milliseconds: *kind 0 none, 1 a key (*key its
 * code), 2 a left click at (*x, *y) in the shown image's pixels, 3 the
 * window was closed. */
enum { KIP_WIN_NONE, KIP_WIN_KEY, KIP_WIN_CLICK, KIP_WIN_CLOSED };
int kip_window_wait(kip_window *win, int ms, int *kind, int *key, int *x,
                    int *y);
void kip_window_close(kip_window *win);

#ifdef __cplusplus
}
#endif

#endif

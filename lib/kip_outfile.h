/* kip_outfile: outputs that appear whole or not at all.
 *
 * A stage writes into a temporary file beside the target and renames it
 * over the target only when everything was written and flushed, so a
 * failure, a full disk or a signal never leaves a half-written output and
 * never destroys the previous one. */
#ifndef KIP_OUTFILE_H
#define KIP_OUTFILE_H

#include <stdio.h>

#ifdef __cplusplus
extern "C" {
#endif

typedef struct kip_outfile {
  FILE *fp;
  char *path;     /* final name */
  char *tmp_path; /* temporary name in the same directory */
} kip_outfile;

/* Create the temporary file for path.  On failure returns KIP_ESYSTEM with a
 * message naming path. */
int kip_outfile_open(kip_outfile *out, const char *path);

/* Flush, close and rename over the target; any write error seen on the way
 * is reported here and the temporary removed. */
int kip_outfile_commit(kip_outfile *out);

/* Discard the temporary; the target is left as it was. */
void kip_outfile_abort(kip_outfile *out);

/* ---- several outputs that belong together ---------------------------------
 * A take's video and its truth file, a report's PDF and its PNGs: a reader
 * must never find a new one beside an old one.  Each is written to its
 * temporary and finished (complete, checked, not yet in place); then
 * kip_outfile_publish renames them all over their targets, or none: if one
 * rename fails, the targets already replaced get their previous versions
 * back and every temporary is still there for its abort. */
typedef struct kip_outfile_ready {
  const char *tmp;  /* the finished temporary */
  const char *path; /* the target it replaces */
  int is_dir;       /* a directory of files (a PNG sequence) */
} kip_outfile_ready;

/* Flush, close and check the temporary, like kip_outfile_commit but
 * without the rename; *r describes it for kip_outfile_publish.  On failure
 * the temporary is removed (as by kip_outfile_abort). */
int kip_outfile_finish(kip_outfile *out, kip_outfile_ready *r);

/* Put n finished outputs in place together (signals held meanwhile). */
int kip_outfile_publish(const kip_outfile_ready *r, int n);

/* After a successful publish: forget the temporary that is now the target
 * and free out. */
void kip_outfile_release(kip_outfile *out);

/* Temporaries that another library fills (OpenCV's video writer): removed
 * on SIGINT, SIGTERM and SIGHUP like kip_outfile's own until forgotten.
 * is_dir: a directory of files (one level deep, a PNG sequence), removed
 * with its files.  Returns KIP_ESYSTEM when no slot or memory is left. */
int kip_outfile_track(const char *path, int is_dir);
void kip_outfile_forget(const char *path);

#ifdef __cplusplus
}
#endif

#endif

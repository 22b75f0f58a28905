/* kip_outfile: outputs that appear whole or not at all.
 *
 * A stage writes into a temporary file beside the target and renames it
 * over the target only when everything was written and flushed, so a
 * failure, a full disk or a signal never leaves a half-written output and
 * never destroys the previous one. */
#ifndef KIP_OUTFILE_H
#define KIP_OUTFILE_H

#include <stdio.h>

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

/* Temporaries that another library fills (OpenCV's video writer): removed
 * on SIGINT, SIGTERM and SIGHUP like kip_outfile's own until forgotten.
 * is_dir: a directory of files (one level deep, a PNG sequence), removed
 * with its files.  Returns KIP_ESYSTEM when no slot or memory is left. */
int kip_outfile_track(const char *path, int is_dir);
void kip_outfile_forget(const char *path);

#endif

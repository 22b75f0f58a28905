/* kip-ingest: the first stage (Ghosh 1974, Ch. 2.4).
 *
 *   kip-ingest subject FILE [-o model.ini]   anthropometry -> model file
 *   kip-ingest VIDEO --strobe-hz F [-o take.json]   a take, timed
 *
 * main() only dispatches; each mode lives in its own file. */
#include "ingest.h"
#include "kip_error.h"

#include <stdio.h>
#include <string.h>

#define PROG "kip-ingest"

static void usage(FILE *fp) {
  fputs(
      "Usage: " PROG " subject FILE [-o MODEL]\n"
      "       " PROG " VIDEO --strobe-hz F [-o TAKE.json] [options]\n"
      "       " PROG " --help | --version\n"
      "\n"
      "subject FILE   read a subject file (Hanavan's 25 dimensions, arm\n"
      "               spread, optional [bar]); print Hanavan's 15 segments,\n"
      "               the three links and the constants A..R of eq. 2.2.1\n"
      "               in SI and in the thesis units (slug ft^2, ft-lb)\n"
      "-o, --out MODEL  also write the model file ([links], SI)\n"
      "-v, --verbose    accepted; this mode has no progress to show\n"
      "\n"
      "VIDEO          a take: any video OpenCV reads, a directory of images\n"
      "               or a pattern dir/%04d.png.  Checks it (no frames,\n"
      "               undecodable frames, size changes, duplicated frames),\n"
      "               finds the strobe lamp, the frames that saw a flash,\n"
      "               and measures the frame rate with its sd; writes the\n"
      "               take manifest (default take.json)\n"
      "--strobe-hz F          the strobe generator's frequency (required)\n"
      "--calibration CLIP     time the take by a strobe clip filmed at the\n"
      "                       same speed setting instead of the take itself\n"
      "--strobe-roi x,y,w,h   the lamp's region (default: found by its\n"
      "                       flashing)\n"
      "--nominal-tolerance P  refuse when the measured rate is more than P %\n"
      "                       from the container's (default 5)\n"
      "--allow-duplicates     flag duplicated frames instead of refusing\n"
      "-o, --out FILE         the manifest (written atomically)\n"
      "-v, --verbose          progress on stderr\n"
      "\n"
      "exit status: 0 success, 1 bad input, 2 usage error\n",
      fp);
}

int main(int argc, char **argv) {
  if (argc < 2) {
    usage(stderr);
    return 2;
  }
  kip_cli c;
  int st;
  if (strcmp(argv[1], "subject") == 0) {
    kip_cli_init(&c, PROG " subject", NULL, usage, argc, argv, 2);
    st = kip_ingest_subject(&c);
  } else {
    kip_cli_init(&c, PROG, NULL, usage, argc, argv, 1);
    st = kip_ingest_take(&c);
  }
  if (st)
    kip_die(c.prog, st);
  return 0;
}

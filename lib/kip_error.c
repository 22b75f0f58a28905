#include "kip_error.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One message is enough: the programs are single-threaded and report the
 * first failure, which is the one that names the bad input. */
static char kip_error_buf[1024];

int kip_error(int code, const char *fmt, ...) {
  /* Formatted aside first: callers wrap the previous message, passing
   * kip_error_message() itself as an argument, and vsnprintf must not
   * write the buffer it is reading. */
  char buf[sizeof kip_error_buf];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  memcpy(kip_error_buf, buf, sizeof buf);
  /* Messages quote bits of the input, which may hold line breaks and other
   * control characters (a JSON "\n" escape, a stray CR); the message must
   * stay the one line PIPELINE.md promises. */
  for (char *c = kip_error_buf; *c; c++)
    if (((unsigned char)*c < 0x20 && *c != '\t') || *c == 0x7f)
      *c = '?';
  return code;
}

const char *kip_error_message(void) { return kip_error_buf; }

int kip_exit_code(int status) {
  if (status == KIP_OK)
    return 0;
  return status == KIP_EUSAGE ? 2 : 1;
}

_Noreturn void kip_die(const char *prog, int status) {
  fprintf(stderr, "%s: %s\n", prog,
          kip_error_buf[0] ? kip_error_buf : "unknown error");
  exit(kip_exit_code(status));
}

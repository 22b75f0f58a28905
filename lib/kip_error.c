#include "kip_error.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* One message is enough: the programs report the first failure, which is
 * the one that names the bad input.  kip-optimize's shooting integrates on
 * worker threads, which may fail at once: the buffer is written under a
 * lock (the message read is the last one written). */
static char kip_error_buf[1024];
static pthread_mutex_t kip_error_lock = PTHREAD_MUTEX_INITIALIZER;

int kip_error(int code, const char *fmt, ...) {
  /* Formatted aside first: callers wrap the previous message, passing
   * kip_error_message() itself as an argument, and vsnprintf must not
   * write the buffer it is reading. */
  char buf[sizeof kip_error_buf];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  /* Messages quote bits of the input, which may hold line breaks and other
   * control characters (a JSON "\n" escape, a stray CR); the message must
   * stay the one line docs/formats.md §1 promises. */
  for (char *c = buf; *c; c++)
    if (((unsigned char)*c < 0x20 && *c != '\t') || *c == 0x7f)
      *c = '?';
  pthread_mutex_lock(&kip_error_lock);
  memcpy(kip_error_buf, buf, sizeof buf);
  pthread_mutex_unlock(&kip_error_lock);
  return code;
}

const char *kip_error_message(void) {
  return kip_error_buf;
}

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

/* Shared by the fuzz targets (tests/fuzz/fuzz_*.c; README.md, "Fuzzing").
 *
 * Each target is one function built two ways: by `make fuzz` (clang,
 * -DKIP_FUZZ_LIBFUZZER) as the libFuzzer entry point, and inside
 * tests/test_fuzz_regress.c (the normal build, gcc, `make check`) under its
 * own name, so every crasher kept in tests/fuzz/regress/ replays with every
 * `make check`, with and without SANITIZE=1.
 *
 * A target feeds the bytes to one parser and then checks what the parser
 * promises (kip_fuzz_require): a refusal is one line naming the input; an
 * accepted input has the invariants its reader documents.  A broken promise
 * aborts, which libFuzzer reports like a crash. */
#ifndef KIP_FUZZ_H
#define KIP_FUZZ_H

#include "kip_error.h"

#include <fcntl.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifdef KIP_FUZZ_LIBFUZZER
#define KIP_FUZZ_TARGET(name)                                                  \
  int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
#else
#define KIP_FUZZ_TARGET(name)                                                  \
  int kip_fuzz_##name(const uint8_t *data, size_t size)
#endif

/* The input being replayed (tests/test_fuzz_regress.c), for messages. */
static const char *kip_fuzz_input = "";

#define kip_fuzz_require(cond, what)                                           \
  do {                                                                         \
    if (!(cond)) {                                                             \
      fprintf(stderr, "fuzz: broken promise: %s (%s:%d) %s: %s\n", what,       \
              __FILE__, __LINE__, kip_fuzz_input, kip_error_message());        \
      abort();                                                                 \
    }                                                                          \
  } while (0)

/* The repository's top directory, for the fixed inputs some targets need
 * (a model and limits beside the fuzzed boundary conditions). */
static inline const char *kip_fuzz_top(void) {
  const char *t = getenv("KIP_TOP");
  return t && *t ? t : ".";
}

/* A private directory for the files of this process: the readers under
 * test take paths.  KIP_FUZZ_TMP (tests/fuzz/run.sh, on tmpfs) or KIP_TMP
 * (tests/run.sh) are removed by the script that made them. */
static inline const char *kip_fuzz_dir(void) {
  static char dir[256];
  if (!dir[0]) {
    const char *base = getenv("KIP_FUZZ_TMP");
    if (!base || !*base)
      base = getenv("KIP_TMP");
    if (!base || !*base)
      base = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    snprintf(dir, sizeof dir, "%s/kipfuzz.XXXXXX", base);
    if (!mkdtemp(dir)) {
      perror("fuzz: mkdtemp");
      abort();
    }
  }
  return dir;
}

/* Write the input to DIR/name and return the path (static storage). */
static inline const char *kip_fuzz_file(const char *name, const uint8_t *data,
                                        size_t size) {
  static char path[512];
  snprintf(path, sizeof path, "%s/%s", kip_fuzz_dir(), name);
  int fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0 || (size && write(fd, data, size) != (ssize_t)size)) {
    perror("fuzz: write input");
    abort();
  }
  close(fd);
  return path;
}

/* The input as a read-only stream in memory (an empty input reads as an
 * empty file: fmemopen refuses size 0). */
static inline FILE *kip_fuzz_stream(const uint8_t *data, size_t size) {
  FILE *fp = size ? fmemopen((void *)data, size, "r") : fopen("/dev/null", "r");
  if (!fp) {
    perror("fuzz: fmemopen");
    abort();
  }
  return fp;
}

/* A refusal: the status says bad input (an input of a few kilobytes never
 * needs so much memory that an allocation fails: "out of memory" here is a
 * size taken on trust from the file), and the message is one line that
 * starts with the input's name. */
static inline void kip_fuzz_refusal(int st, const char *name) {
  const char *msg = kip_error_message();
  kip_fuzz_require(st == KIP_EINPUT, "refusal status");
  kip_fuzz_require(strchr(msg, '\n') == NULL, "one-line message");
  kip_fuzz_require(strncmp(msg, name, strlen(name)) == 0,
                   "message names the input");
}

#endif

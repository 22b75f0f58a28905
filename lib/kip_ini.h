/* kip_ini: the small key=value files of kipup (subject, limits, boundary
 * conditions, programs), parsed by Debian's inih (kip_ini.c says how).
 *
 *   # comment            ; comment
 *   [section]
 *   key = value          # trailing comment
 *
 * Keys are looked up as "section.key".  Every key must be used by the
 * program that reads the file (kip_ini_check_unused), so a misspelt key is
 * an error instead of a silently ignored measurement; a key twice, a key
 * without a value, a line without '=' are errors too.  Leading blanks do
 * not matter (an indented line is a line of its own).  inih's buffers set
 * two limits, refused with the line number rather than cut: a key=value of
 * at most a mebibyte and a section name of at most 49 characters.  A UTF-8
 * byte-order mark at the start is skipped. */
#ifndef KIP_INI_H
#define KIP_INI_H

#include <stddef.h>
#include <stdio.h>

typedef struct kip_ini_entry {
  char *key; /* "section.key" (or "key" before any section) */
  char *value;
  int line;
  int used;
} kip_ini_entry;

typedef struct kip_ini {
  char *path;
  size_t n;
  kip_ini_entry *e;
} kip_ini;

int kip_ini_read(const char *path, kip_ini *ini);
/* The same from an open stream (name is used in messages). */
int kip_ini_read_stream(FILE *fp, const char *name, kip_ini *ini);
void kip_ini_free(kip_ini *ini);

/* The entry for key (marked used), or NULL. */
const kip_ini_entry *kip_ini_find(kip_ini *ini, const char *key);

/* A required number; errors name path:line (or the missing key). */
int kip_ini_double(kip_ini *ini, const char *key, double *out);
/* An optional number: *out keeps its value when key is absent. */
int kip_ini_double_opt(kip_ini *ini, const char *key, double *out);
/* A list of numbers separated by commas or spaces; *n in: capacity, out:
 * count. */
int kip_ini_doubles(kip_ini *ini, const char *key, double *out, size_t *n);

/* Error naming the first key nobody asked for. */
int kip_ini_check_unused(const kip_ini *ini);

#endif

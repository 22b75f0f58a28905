/* kip_ini: inih parses; this layer adds line numbers, used-key tracking and
 * kipup's strictness, and guards against inih's compile-time defaults as
 * Debian builds libinih (r55, checked on the installed library):
 *
 *   - an indented line continues the previous value (INI_ALLOW_MULTILINE):
 *     "a = 1" then "  b = 2" would give a second value for 'a';
 *   - inline comments start only at a ';' after a space, never at '#';
 *   - a line longer than its 200-byte buffer (INI_MAX_LINE) is split, the
 *     rest read as the next line (and the line numbers shift) -- unless,
 *     as here, Debian's run-time switches put the buffer on the heap and
 *     let it grow (to INI_LINE_MAX);
 *   - a section name is cut to 49 characters without a word (MAX_SECTION);
 *   - 'name: value' is a pair too, '[s] text' drops the text, '[ s ]'
 *     keeps the blanks in the name, '[]' and empty names and values are
 *     accepted;
 *   - a UTF-8 byte-order mark is skipped on the first line only;
 *   - the handler is not told the line number.
 *
 * So inih is fed through ini_parse_stream() by our own reader, which reads
 * each line whole (getline, any length), counts it, drops a leading BOM,
 * strips a '#' or ';' comment wherever it starts and the blanks around what
 * is left, refuses what kipup never accepted (no '=', an empty key or
 * value, a malformed section header) and what inih would split, cut or
 * read otherwise (a line longer than INI_LINE_MAX, a section name over 49
 * characters, a ':' in a key), and hands inih one clean line at a time:
 * the handler then knows the line number, and inih never sees an indented
 * line or a comment. */
#define _POSIX_C_SOURCE 200809L
#include "kip_ini.h"

#include "kip_error.h"

#include <ctype.h>
#include <errno.h>
#include <ini.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* inih's section buffer (ini.c: MAX_SECTION 50, with its NUL). */
enum { INIH_MAX_SECTION = 49 };

/* Debian's libinih makes its compile-time options run-time switches (a
 * Debian patch; upstream inih has none): with its line buffer on the heap
 * and growing, a key=value may be as long as this (a torque program of many
 * pieces), instead of the 200 bytes of the default stack buffer. */
enum { INI_LINE_MAX = 1 << 20 };

typedef struct reader {
  FILE *fp;
  kip_ini *ini;
  char *buf; /* the current line, as read */
  size_t cap;
  const char *rest; /* what inih has not yet been given of the clean line */
  int line;         /* of the line inih is parsing */
  int st;           /* the first error (KIP_OK while none) */
  int read_errno;   /* errno of a failed read, 0 at end of file */
} reader;

static char *trim(char *s) {
  while (isspace((unsigned char)*s))
    s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1]))
    *--e = '\0';
  return s;
}

/* The line without its comment and outer blanks, checked the way kipup
 * always read INI files; KIP_OK with *out = "" for a blank line. */
static int clean_line(reader *r, char *raw, char **out) {
  const char *path = r->ini->path;
  raw[strcspn(raw, "#;")] = '\0';
  char *s = trim(raw);
  *out = s;
  if (!*s)
    return KIP_OK;
  if (*s == '[') {
    char *close = strchr(s, ']');
    if (!close || close[1] != '\0' || close == s + 1)
      return kip_error(KIP_EINPUT, "%s:%d: malformed section header '%s'", path,
                       r->line, s);
    *close = '\0';
    char *name = trim(s + 1);
    if (strlen(name) > INIH_MAX_SECTION)
      return kip_error(KIP_EINPUT,
                       "%s:%d: section name longer than %d characters", path,
                       r->line, INIH_MAX_SECTION);
    /* inih reads "[name]" with the blanks inside the brackets trimmed. */
    *out = name - 1;
    name[-1] = '[';
    strcat(name, "]");
    return KIP_OK;
  }
  char *eq = strchr(s, '=');
  if (!eq)
    return kip_error(KIP_EINPUT, "%s:%d: expected key = value, got '%.40s'",
                     path, r->line, s);
  *eq = '\0';
  char *key = trim(s), *value = trim(eq + 1);
  if (!*key)
    return kip_error(KIP_EINPUT, "%s:%d: empty key", path, r->line);
  if (!*value)
    return kip_error(KIP_EINPUT, "%s:%d: key '%s' has no value", path, r->line,
                     key);
  /* inih splits at the first '=' or ':'. */
  if (strchr(key, ':'))
    return kip_error(KIP_EINPUT, "%s:%d: ':' in key '%s'", path, r->line, key);
  /* inih reads "key=value". */
  size_t klen = strlen(key);
  key[klen] = '=';
  memmove(key + klen + 1, value, strlen(value) + 1);
  *out = key;
  return KIP_OK;
}

/* Hand inih what fits of the rest of the clean line, fgets-style: inih
 * grows its buffer and asks again until the line with its newline is in. */
static char *give(reader *r, char *str, int num) {
  size_t left = strlen(r->rest), room = (size_t)num - 1;
  size_t n = left < room ? left : room;
  memcpy(str, r->rest, n);
  str[n] = '\0';
  r->rest += n;
  return str;
}

/* inih's fgets-style reader: one clean line (with its newline) into str,
 * num bytes at a time, or NULL at the end of the file or at the first
 * error. */
static char *read_line(char *str, int num, void *stream) {
  reader *r = stream;
  if (r->st)
    return NULL;
  if (r->rest && *r->rest)
    return give(r, str, num);
  errno = 0;
  if (getline(&r->buf, &r->cap, r->fp) < 0) {
    r->read_errno = ferror(r->fp) ? (errno ? errno : EIO) : 0;
    return NULL;
  }
  r->line++;
  char *s = r->buf, *clean;
  if (r->line == 1 && strncmp(s, "\xEF\xBB\xBF", 3) == 0)
    s += 3;
  if ((r->st = clean_line(r, s, &clean)))
    return NULL;
  /* inih cuts a line at its buffer's largest size; refuse it instead. */
  size_t len = strlen(clean);
  if (len + 2 > INI_LINE_MAX) {
    r->st = kip_error(
        KIP_EINPUT, "%s:%d: line too long: %s has %zu characters, at most %d",
        r->ini->path, r->line, *clean == '[' ? "[section]" : "key=value", len,
        INI_LINE_MAX - 2);
    return NULL;
  }
  /* Room for the newline: a last line may have none and fill getline's
   * buffer. */
  size_t off = (size_t)(clean - r->buf);
  if (off + len + 2 > r->cap) {
    char *grown = realloc(r->buf, off + len + 2);
    if (!grown) {
      r->st = kip_error(KIP_ESYSTEM, "out of memory");
      return NULL;
    }
    r->buf = grown;
    r->cap = off + len + 2;
    clean = grown + off;
  }
  clean[len] = '\n';
  clean[len + 1] = '\0';
  r->rest = clean;
  return give(r, str, num);
}

static int add_entry(reader *r, const char *section, const char *key,
                     const char *value) {
  kip_ini *ini = r->ini;
  size_t klen = strlen(section) + strlen(key) + 2;
  char *full = malloc(klen);
  if (!full)
    return kip_error(KIP_ESYSTEM, "out of memory");
  snprintf(full, klen, "%s%s%s", section, *section ? "." : "", key);
  for (size_t i = 0; i < ini->n; i++)
    if (strcmp(ini->e[i].key, full) == 0) {
      int first = ini->e[i].line;
      free(full);
      return kip_error(KIP_EINPUT,
                       "%s:%d: duplicate key '%s' (first on line %d)",
                       ini->path, r->line, key, first);
    }
  kip_ini_entry *ne = realloc(ini->e, (ini->n + 1) * sizeof *ne);
  if (!ne) {
    free(full);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  ini->e = ne;
  ne[ini->n] = (kip_ini_entry){full, strdup(value), r->line, 0};
  if (!ne[ini->n].value) {
    free(full);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  ini->n++;
  return KIP_OK;
}

/* inih's handler: nonzero to go on. */
static int on_pair(void *user, const char *section, const char *name,
                   const char *value) {
  reader *r = user;
  r->st = add_entry(r, section, name, value);
  return r->st == KIP_OK;
}

int kip_ini_read_stream(FILE *fp, const char *name, kip_ini *ini) {
  memset(ini, 0, sizeof *ini);
  if (!(ini->path = strdup(name)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  reader r = {.fp = fp, .ini = ini};
  ini_use_stack = false;
  ini_allow_realloc = true;
  ini_initial_alloc = 256;
  ini_max_line = INI_LINE_MAX;
  int bad = ini_parse_stream(read_line, &r, on_pair, &r);
  free(r.buf);
  int st = r.st;
  /* A directory opens but does not read: say so instead of "missing key". */
  if (!st && r.read_errno)
    st = kip_error(KIP_EINPUT, "%s: read error: %s", name,
                   strerror(r.read_errno));
  /* Every line inih sees is one it accepts; should it still complain, its
   * line number is ours (one line handed per line read). */
  if (!st && bad)
    st = kip_error(KIP_EINPUT, "%s:%d: not a line of an INI file", name,
                   bad > 0 ? bad : r.line);
  if (st)
    kip_ini_free(ini);
  return st;
}

int kip_ini_read(const char *path, kip_ini *ini) {
  memset(ini, 0, sizeof *ini);
  FILE *fp = fopen(path, "r");
  if (!fp)
    return kip_error(KIP_EINPUT, "%s: cannot open: %s", path, strerror(errno));
  int st = kip_ini_read_stream(fp, path, ini);
  fclose(fp);
  return st;
}

void kip_ini_free(kip_ini *ini) {
  for (size_t i = 0; i < ini->n; i++) {
    free(ini->e[i].key);
    free(ini->e[i].value);
  }
  free(ini->e);
  free(ini->path);
  memset(ini, 0, sizeof *ini);
}

const kip_ini_entry *kip_ini_find(kip_ini *ini, const char *key) {
  for (size_t i = 0; i < ini->n; i++)
    if (strcmp(ini->e[i].key, key) == 0) {
      ini->e[i].used = 1;
      return &ini->e[i];
    }
  return NULL;
}

static int parse_number(const kip_ini *ini, const kip_ini_entry *e,
                        const char *text, double *out) {
  char *end;
  errno = 0;
  double x = strtod(text, &end);
  while (isspace((unsigned char)*end))
    end++;
  if (end == text || *end || errno == ERANGE || !isfinite(x))
    return kip_error(KIP_EINPUT, "%s:%d: %s: not a finite number: '%s'",
                     ini->path, e->line, e->key, text);
  *out = x;
  return KIP_OK;
}

int kip_ini_double_opt(kip_ini *ini, const char *key, double *out) {
  const kip_ini_entry *e = kip_ini_find(ini, key);
  return e ? parse_number(ini, e, e->value, out) : KIP_OK;
}

int kip_ini_double(kip_ini *ini, const char *key, double *out) {
  if (!kip_ini_find(ini, key))
    return kip_error(KIP_EINPUT, "%s: missing key '%s'", ini->path, key);
  return kip_ini_double_opt(ini, key, out);
}

int kip_ini_doubles(kip_ini *ini, const char *key, double *out, size_t *n) {
  const kip_ini_entry *e = kip_ini_find(ini, key);
  if (!e)
    return kip_error(KIP_EINPUT, "%s: missing key '%s'", ini->path, key);
  char *copy = strdup(e->value);
  if (!copy)
    return kip_error(KIP_ESYSTEM, "out of memory");
  size_t cap = *n, k = 0;
  int st = KIP_OK;
  char *save = NULL;
  for (char *tok = strtok_r(copy, ", \t", &save); tok;
       tok = strtok_r(NULL, ", \t", &save)) {
    if (k == cap) {
      st = kip_error(KIP_EINPUT, "%s:%d: %s: more than %zu values", ini->path,
                     e->line, key, cap);
      break;
    }
    if ((st = parse_number(ini, e, tok, &out[k])))
      break;
    k++;
  }
  free(copy);
  *n = k;
  return st;
}

int kip_ini_check_unused(const kip_ini *ini) {
  for (size_t i = 0; i < ini->n; i++)
    if (!ini->e[i].used)
      return kip_error(KIP_EINPUT, "%s:%d: unknown key '%s'", ini->path,
                       ini->e[i].line, ini->e[i].key);
  return KIP_OK;
}

#define _POSIX_C_SOURCE 200809L
#include "kip_ini.h"

#include "kip_error.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static char *trim(char *s) {
  while (isspace((unsigned char)*s))
    s++;
  char *e = s + strlen(s);
  while (e > s && isspace((unsigned char)e[-1]))
    *--e = '\0';
  return s;
}

static void strip_comment(char *s) {
  for (char *c = s; *c; c++)
    if (*c == '#' || *c == ';') {
      *c = '\0';
      return;
    }
}

static int add_entry(kip_ini *ini, const char *section, const char *key,
                     const char *value, int line) {
  size_t klen = strlen(section) + strlen(key) + 2;
  char *full = malloc(klen);
  if (!full)
    return kip_error(KIP_ESYSTEM, "out of memory");
  snprintf(full, klen, "%s%s%s", section, *section ? "." : "", key);
  for (size_t i = 0; i < ini->n; i++)
    if (strcmp(ini->e[i].key, full) == 0) {
      int first = ini->e[i].line;
      free(full);
      return kip_error(KIP_EINPUT, "%s:%d: duplicate key '%s' (first on line %d)",
                       ini->path, line, key, first);
    }
  kip_ini_entry *ne = realloc(ini->e, (ini->n + 1) * sizeof *ne);
  if (!ne) {
    free(full);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  ini->e = ne;
  ne[ini->n] = (kip_ini_entry){full, strdup(value), line, 0};
  if (!ne[ini->n].value) {
    free(full);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  ini->n++;
  return KIP_OK;
}

static int parse_line(kip_ini *ini, char *raw, int line, char *section,
                      size_t seccap) {
  strip_comment(raw);
  char *s = trim(raw);
  if (!*s)
    return KIP_OK;
  if (*s == '[') {
    char *close = strchr(s, ']');
    if (!close || close[1] != '\0' || close == s + 1)
      return kip_error(KIP_EINPUT, "%s:%d: malformed section header '%s'",
                       ini->path, line, s);
    *close = '\0';
    char *name = trim(s + 1);
    if (strlen(name) >= seccap)
      return kip_error(KIP_EINPUT, "%s:%d: section name too long", ini->path,
                       line);
    strcpy(section, name);
    return KIP_OK;
  }
  char *eq = strchr(s, '=');
  if (!eq)
    return kip_error(KIP_EINPUT, "%s:%d: expected key = value, got '%.40s'",
                     ini->path, line, s);
  *eq = '\0';
  char *key = trim(s), *value = trim(eq + 1);
  if (!*key)
    return kip_error(KIP_EINPUT, "%s:%d: empty key", ini->path, line);
  if (!*value)
    return kip_error(KIP_EINPUT, "%s:%d: key '%s' has no value", ini->path,
                     line, key);
  return add_entry(ini, section, key, value, line);
}

int kip_ini_read_stream(FILE *fp, const char *name, kip_ini *ini) {
  memset(ini, 0, sizeof *ini);
  if (!(ini->path = strdup(name)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  char section[128] = "";
  char *buf = NULL;
  size_t cap = 0;
  int line = 0, st = KIP_OK;
  while (getline(&buf, &cap, fp) >= 0) {
    line++;
    if ((st = parse_line(ini, buf, line, section, sizeof section)))
      break;
  }
  free(buf);
  /* A directory opens but does not read: say so instead of "missing key". */
  if (!st && ferror(fp))
    st = kip_error(KIP_EINPUT, "%s: read error: %s", name, strerror(errno));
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
      st = kip_error(KIP_EINPUT, "%s:%d: %s: more than %zu values",
                     ini->path, e->line, key, cap);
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

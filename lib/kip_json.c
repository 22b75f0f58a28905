/* kip_json: jansson parses; this layer reads the file, sets jansson's
 * flags, guards against a NUL byte (which jansson skips after a number:
 * "[1\0]" reads as [1]) and turns json_error_t into kipup's one-line
 * "FILE:LINE:COLUMN: what", in kipup's words where jansson's would puzzle
 * ("trailing comma" for "unexpected token near ']'").  The writers stay
 * hand-written for take.json's layout (kip_json.h). */
#define _POSIX_C_SOURCE 200809L
#include "kip_json.h"

#include "kip_error.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Duplicate keys refused; numbers all reals (no "too big integer"); any
 * value at the top. */
enum {
  PARSE_FLAGS =
      JSON_REJECT_DUPLICATES | JSON_DECODE_INT_AS_REAL | JSON_DECODE_ANY
};

/* The line and column (in characters, as jansson counts them) of byte at. */
static void where(const char *text, size_t at, int *line, int *col) {
  *line = 1, *col = 1;
  for (size_t k = 0; k < at; k++)
    if (text[k] == '\n')
      ++*line, *col = 1;
    else if (((unsigned char)text[k] & 0xC0) != 0x80)
      ++*col;
}

/* The token jansson quotes ("... near 'TOKEN'"), or "". */
static const char *near(const char *msg, char *buf, size_t cap) {
  const char *q = strstr(msg, " near '");
  size_t n = q ? strlen(q + 7) : 0;
  if (!n || n > cap)
    return "";
  memcpy(buf, q + 7, n - 1); /* without the closing quote */
  buf[n - 1] = '\0';
  return buf;
}

/* The closing bracket at byte pos - 1 follows a comma. */
static int trailing_comma(const char *text, size_t len, int pos) {
  if (pos < 2 || (size_t)pos > len ||
      (text[pos - 1] != ']' && text[pos - 1] != '}'))
    return 0;
  int k = pos - 2;
  while (k > 0 && (text[k] == ' ' || text[k] == '\t' || text[k] == '\r' ||
                   text[k] == '\n'))
    k--;
  return text[k] == ',';
}

static int syntax_error(const char *text, size_t len, const char *name,
                        const json_error_t *e) {
  char tok[JSON_ERROR_TEXT_LENGTH], what[JSON_ERROR_TEXT_LENGTH + 64];
  const char *t = near(e->text, tok, sizeof tok);
  switch (json_error_code(e)) {
  case json_error_out_of_memory: return kip_error(KIP_ESYSTEM, "out of memory");
  case json_error_premature_end_of_input:
    snprintf(what, sizeof what, "%s",
             *t == '"' ? "unterminated string" : "unexpected end of file");
    break;
  case json_error_end_of_input_expected:
    snprintf(what, sizeof what, "text after the JSON value near '%s'", t);
    break;
  case json_error_duplicate_key:
    snprintf(what, sizeof what, "duplicate key %s", t);
    break;
  case json_error_null_character:
    snprintf(what, sizeof what, "\\u0000 in a string");
    break;
  default:
    if (trailing_comma(text, len, e->position))
      snprintf(what, sizeof what, "trailing comma before '%c'",
               text[e->position - 1]);
    else
      snprintf(what, sizeof what, "%s", e->text);
  }
  /* Column 0: nothing read on that line yet (an empty file). */
  if (e->column > 0)
    return kip_error(KIP_EINPUT, "%s:%d:%d: %s", name, e->line, e->column,
                     what);
  return kip_error(KIP_EINPUT, "%s:%d: %s", name, e->line > 0 ? e->line : 1,
                   what);
}

int kip_json_parse(const char *text, size_t len, const char *name,
                   json_t **root) {
  *root = NULL;
  int line, col;
  const char *nul = memchr(text, '\0', len);
  if (nul) {
    where(text, (size_t)(nul - text), &line, &col);
    return kip_error(KIP_EINPUT, "%s:%d:%d: NUL byte in a text file", name,
                     line, col);
  }
  if (len >= 3 && memcmp(text, "\xEF\xBB\xBF", 3) == 0)
    return kip_error(KIP_EINPUT, "%s:1:1: byte-order mark (JSON has none)",
                     name);
  json_error_t e;
  if (!(*root = json_loadb(text, len, PARSE_FLAGS, &e)))
    return syntax_error(text, len, name, &e);
  return KIP_OK;
}

int kip_json_read(const char *path, json_t **root) {
  *root = NULL;
  FILE *fp = fopen(path, "rb");
  if (!fp)
    return kip_error(KIP_EINPUT, "%s: cannot open: %s", path, strerror(errno));
  size_t cap = 4096, n = 0;
  char *buf = NULL;
  int bad = 0;
  for (;;) {
    char *t = realloc(buf, cap);
    if (!t) {
      free(buf);
      fclose(fp);
      return kip_error(KIP_ESYSTEM, "out of memory");
    }
    buf = t;
    errno = 0;
    n += fread(buf + n, 1, cap - n, fp);
    if (n < cap) {
      bad = ferror(fp) ? (errno ? errno : EIO) : 0;
      break;
    }
    cap *= 2;
  }
  fclose(fp);
  /* A directory opens but does not read. */
  int st =
      bad ? kip_error(KIP_EINPUT, "%s: read error: %s", path, strerror(bad))
          : kip_json_parse(buf, n, path, root);
  free(buf);
  return st;
}

int kip_json_is_text(const char *s) {
  json_t *j = json_string(s); /* NULL unless UTF-8 */
  int ok = j != NULL;
  json_decref(j);
  return ok;
}

void kip_json_write_string(FILE *fp, const char *s) {
  fputc('"', fp);
  for (; *s; s++) {
    unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\')
      fprintf(fp, "\\%c", c);
    else if (c == '\n')
      fputs("\\n", fp);
    else if (c == '\t')
      fputs("\\t", fp);
    else if (c < 0x20)
      fprintf(fp, "\\u%04x", c);
    else
      fputc(c, fp);
  }
  fputc('"', fp);
}

void kip_json_write_number(FILE *fp, double x) {
  if (!isfinite(x))
    fputs("null", fp);
  else
    fprintf(fp, "%.17g", x);
}

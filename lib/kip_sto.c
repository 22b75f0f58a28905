#define _POSIX_C_SOURCE 200809L
#include "kip_sto.h"

#include "kip_error.h"
#include "kip_outfile.h"

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

int kip_sto_init(kip_sto *s, const char *name, size_t ncols,
                 const char *const *names) {
  memset(s, 0, sizeof *s);
  s->name = strdup(name);
  s->ncols = ncols;
  s->colnames = calloc(ncols, sizeof *s->colnames);
  if (!s->name || !s->colnames)
    goto nomem;
  for (size_t j = 0; j < ncols; j++)
    if (!(s->colnames[j] = strdup(names[j])))
      goto nomem;
  return KIP_OK;
nomem:
  kip_sto_free(s);
  return kip_error(KIP_ESYSTEM, "out of memory");
}

void kip_sto_free(kip_sto *s) {
  if (s->colnames)
    for (size_t j = 0; j < s->ncols; j++)
      free(s->colnames[j]);
  for (size_t k = 0; k < s->nmeta; k++) {
    free(s->meta_keys[k]);
    free(s->meta_vals[k]);
  }
  free(s->meta_keys);
  free(s->meta_vals);
  free(s->colnames);
  free(s->data);
  free(s->name);
  memset(s, 0, sizeof *s);
}

int kip_sto_append_row(kip_sto *s, const double *row) {
  if (s->nrows == s->cap_rows) {
    size_t cap = s->cap_rows ? 2 * s->cap_rows : 256;
    if (cap > SIZE_MAX / sizeof(double) / s->ncols)
      return kip_error(KIP_ESYSTEM, "series too large");
    double *d = realloc(s->data, cap * s->ncols * sizeof *d);
    if (!d)
      return kip_error(KIP_ESYSTEM, "out of memory");
    s->data = d;
    s->cap_rows = cap;
  }
  memcpy(s->data + s->nrows * s->ncols, row, s->ncols * sizeof *row);
  s->nrows++;
  return KIP_OK;
}

static int set_meta_str(kip_sto *s, const char *key, const char *val) {
  for (size_t k = 0; k < s->nmeta; k++)
    if (strcmp(s->meta_keys[k], key) == 0) {
      char *v = strdup(val);
      if (!v)
        return kip_error(KIP_ESYSTEM, "out of memory");
      free(s->meta_vals[k]);
      s->meta_vals[k] = v;
      return KIP_OK;
    }
  char **nk = realloc(s->meta_keys, (s->nmeta + 1) * sizeof *nk);
  if (!nk)
    return kip_error(KIP_ESYSTEM, "out of memory");
  s->meta_keys = nk;
  char **nv = realloc(s->meta_vals, (s->nmeta + 1) * sizeof *nv);
  if (!nv)
    return kip_error(KIP_ESYSTEM, "out of memory");
  s->meta_vals = nv;
  s->meta_keys[s->nmeta] = strdup(key);
  s->meta_vals[s->nmeta] = strdup(val);
  if (!s->meta_keys[s->nmeta] || !s->meta_vals[s->nmeta]) {
    free(s->meta_keys[s->nmeta]);
    free(s->meta_vals[s->nmeta]);
    return kip_error(KIP_ESYSTEM, "out of memory");
  }
  s->nmeta++;
  return KIP_OK;
}

int kip_sto_set_meta(kip_sto *s, const char *key, const char *fmt, ...) {
  char buf[4096];
  va_list ap;
  va_start(ap, fmt);
  vsnprintf(buf, sizeof buf, fmt, ap);
  va_end(ap);
  /* A newline in a value would end the header line early. */
  for (char *c = buf; *c; c++)
    if (*c == '\n' || *c == '\r')
      *c = ' ';
  int st = set_meta_str(s, key, buf);
  if (st)
    s->meta_lost = 1;
  return st;
}

const char *kip_sto_meta(const kip_sto *s, const char *key) {
  for (size_t k = 0; k < s->nmeta; k++)
    if (strcmp(s->meta_keys[k], key) == 0)
      return s->meta_vals[k];
  return NULL;
}

int kip_sto_col(const kip_sto *s, const char *name) {
  for (size_t j = 0; j < s->ncols; j++)
    if (strcmp(s->colnames[j], name) == 0)
      return (int)j;
  return -1;
}

/* ---- reading ---------------------------------------------------------- */

typedef struct {
  FILE *fp;
  const char *path;
  char *line;
  size_t cap;
  long lineno;
} line_reader;

/* Next line without its end-of-line (LF or CRLF); 0 at end of file. */
static int next_line(line_reader *r) {
  ssize_t n = getline(&r->line, &r->cap, r->fp);
  if (n < 0)
    return 0;
  r->lineno++;
  while (n > 0 && (r->line[n - 1] == '\n' || r->line[n - 1] == '\r'))
    r->line[--n] = '\0';
  return 1;
}

static int parse_count(const char *v, size_t *out) {
  char *end;
  errno = 0;
  long long x = strtoll(v, &end, 10);
  if (errno || end == v || *end || x < 0)
    return -1;
  *out = (size_t)x;
  return 0;
}

/* A plain decimal [+-]digits[.digits][(e|E)[+-]digits] of at most 19
 * significant digits, the mantissa M at most 2^53 and the power of ten
 * 10^e with |e| <= 22: then M and 10^|e| are exact doubles and one
 * multiplication or division rounds their exact product or quotient
 * correctly (Clinger 1990's fast path), so the value is strtod's to the
 * bit, at a tenth of its cost (strtod was most of reading a long series).
 * 0 where the cell is not of that form (then strtod decides). */
static int parse_decimal(const char *p, double *out) {
  static const double pow10[23] = {
      1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
      1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  int neg = *p == '-', any = 0, digits = 0, e10 = 0;
  if (*p == '-' || *p == '+')
    p++;
  uint64_t m = 0;
  for (; *p == '0'; p++)
    any = 1;
  for (; *p >= '0' && *p <= '9'; p++, any = 1, digits++) {
    if (digits == 19)
      return 0;
    m = 10 * m + (uint64_t)(*p - '0');
  }
  if (*p == '.') {
    for (p++; m == 0 && *p == '0'; p++, e10--)
      any = 1;
    for (; *p >= '0' && *p <= '9'; p++, any = 1, digits++, e10--) {
      if (digits == 19)
        return 0;
      m = 10 * m + (uint64_t)(*p - '0');
    }
  }
  if (!any)
    return 0;
  if (*p == 'e' || *p == 'E') {
    p++;
    int eneg = *p == '-', ed = 0, ev = 0;
    if (*p == '-' || *p == '+')
      p++;
    for (; *p >= '0' && *p <= '9'; p++, ed++) {
      if (ed == 4)
        return 0;
      ev = 10 * ev + (*p - '0');
    }
    if (ed == 0)
      return 0;
    e10 += eneg ? -ev : ev;
  }
  if (*p || m > (1ULL << 53))
    return 0;
  double v = 0.0;
  if (m != 0) {
    if (e10 < -22 || e10 > 22)
      return 0;
    v = e10 < 0 ? (double)m / pow10[-e10] : (double)m * pow10[e10];
  }
  *out = neg ? -v : v;
  return 1;
}

/* A cell is a number or nan; inf is refused because no measurement is
 * infinite and it would poison every statistic downstream. */
int kip_sto_parse_number(const char *c, double *out) {
  double x;
  if (!parse_decimal(c, &x)) {
    char *end;
    if (!*c)
      return -1;
    x = strtod(c, &end);
    if (end == c || *end)
      return -1;
  }
  if (isinf(x))
    return -2;
  *out = x;
  return 0;
}

static int is_angle_column(const char *name) {
  return strncmp(name, "phi", 3) == 0 || strncmp(name, "theta", 5) == 0 ||
         strncmp(name, "psi", 3) == 0;
}

typedef struct {
  size_t nrows, ncols;
  int have_rows, have_cols, in_degrees;
} sto_header;

static int read_header(line_reader *r, kip_sto *s, sto_header *h) {
  if (!next_line(r))
    return kip_error(KIP_EINPUT, "%s:1: empty file, expected a .sto header",
                     r->path);
  if (!r->line[0] || strchr(r->line, '='))
    return kip_error(KIP_EINPUT,
                     "%s:1: malformed header: first line must be the series "
                     "name",
                     r->path);
  if (!(s->name = strdup(r->line)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  for (;;) {
    if (!next_line(r))
      return kip_error(KIP_EINPUT,
                       "%s:%ld: malformed header: end of file before "
                       "'endheader'",
                       r->path, r->lineno);
    if (strcmp(r->line, "endheader") == 0)
      break;
    char *eq = strchr(r->line, '=');
    if (!eq || eq == r->line)
      return kip_error(KIP_EINPUT,
                       "%s:%ld: malformed header: expected key=value, got "
                       "'%.40s'",
                       r->path, r->lineno, r->line);
    *eq = '\0';
    const char *key = r->line, *val = eq + 1;
    if (strcmp(key, "nRows") == 0) {
      if (parse_count(val, &h->nrows))
        return kip_error(KIP_EINPUT, "%s:%ld: malformed header: nRows='%s'",
                         r->path, r->lineno, val);
      h->have_rows = 1;
    } else if (strcmp(key, "nColumns") == 0) {
      if (parse_count(val, &h->ncols) || h->ncols < 1)
        return kip_error(KIP_EINPUT, "%s:%ld: malformed header: nColumns='%s'",
                         r->path, r->lineno, val);
      h->have_cols = 1;
    } else if (strcmp(key, "inDegrees") == 0) {
      if (strcmp(val, "yes") && strcmp(val, "no"))
        return kip_error(KIP_EINPUT,
                         "%s:%ld: malformed header: inDegrees must be yes or "
                         "no",
                         r->path, r->lineno);
      h->in_degrees = strcmp(val, "yes") == 0;
    } else if (strcmp(key, "version") == 0 || strcmp(key, "DataType") == 0) {
      /* format keys, not provenance */
    } else if (set_meta_str(s, key, val)) {
      return KIP_ESYSTEM;
    }
  }
  if (!h->have_rows || !h->have_cols)
    return kip_error(KIP_EINPUT,
                     "%s:%ld: malformed header: nRows and nColumns are "
                     "required",
                     r->path, r->lineno);
  return KIP_OK;
}

static int read_column_names(line_reader *r, kip_sto *s, const sto_header *h) {
  if (!next_line(r))
    return kip_error(KIP_EINPUT, "%s:%ld: missing column-name line", r->path,
                     r->lineno + 1);
  /* Count the names before allocating: nColumns is only a claim of the
   * file, and nColumns=9999999999 must not allocate gigabytes. */
  size_t count = 0;
  for (const char *c = r->line; *c;) {
    while (*c == '\t')
      c++;
    if (*c)
      count++;
    while (*c && *c != '\t')
      c++;
  }
  if (count > h->ncols)
    return kip_error(KIP_EINPUT,
                     "%s:%ld: wrong column count: more than nColumns=%zu "
                     "names",
                     r->path, r->lineno, h->ncols);
  if (count != h->ncols)
    return kip_error(KIP_EINPUT,
                     "%s:%ld: wrong column count: %zu names, nColumns=%zu",
                     r->path, r->lineno, count, h->ncols);
  s->ncols = h->ncols;
  if (!(s->colnames = calloc(h->ncols, sizeof *s->colnames)))
    return kip_error(KIP_ESYSTEM, "out of memory");
  size_t j = 0;
  char *save = NULL;
  for (char *tok = strtok_r(r->line, "\t", &save); tok;
       tok = strtok_r(NULL, "\t", &save))
    if (!(s->colnames[j++] = strdup(tok)))
      return kip_error(KIP_ESYSTEM, "out of memory");
  if (strcmp(s->colnames[0], "time") != 0)
    return kip_error(KIP_EINPUT, "%s:%ld: first column must be 'time'", r->path,
                     r->lineno);
  for (size_t a = 0; a < j; a++)
    for (size_t b = a + 1; b < j; b++)
      if (strcmp(s->colnames[a], s->colnames[b]) == 0)
        return kip_error(KIP_EINPUT, "%s:%ld: duplicate column '%s'", r->path,
                         r->lineno, s->colnames[a]);
  return KIP_OK;
}

static int parse_row(line_reader *r, const kip_sto *s, double *row) {
  size_t j = 0;
  char *p = r->line;
  for (;;) {
    char *tab = strchr(p, '\t');
    if (tab)
      *tab = '\0';
    if (j == s->ncols)
      return kip_error(KIP_EINPUT,
                       "%s:%ld: wrong column count: more than %zu cells",
                       r->path, r->lineno, s->ncols);
    int bad = kip_sto_parse_number(p, &row[j]);
    if (bad)
      return kip_error(KIP_EINPUT, "%s:%ld: column '%s': %s '%.30s'", r->path,
                       r->lineno, s->colnames[j],
                       bad == -2 ? "infinite value" : "not a number", p);
    j++;
    if (!tab)
      break;
    p = tab + 1;
  }
  if (j != s->ncols)
    return kip_error(KIP_EINPUT,
                     "%s:%ld: wrong column count: %zu cells, expected %zu",
                     r->path, r->lineno, j, s->ncols);
  return KIP_OK;
}

static int read_rows(line_reader *r, kip_sto *s, const sto_header *h) {
  double *row = malloc(s->ncols * sizeof *row);
  if (!row)
    return kip_error(KIP_ESYSTEM, "out of memory");
  int st = KIP_OK;
  double prev_time = -INFINITY;
  while (next_line(r)) {
    if (!r->line[0]) {
      /* Blank lines are tolerated only at the very end. */
      long at = r->lineno;
      while (next_line(r))
        if (r->line[0]) {
          st = kip_error(KIP_EINPUT, "%s:%ld: blank line inside the data",
                         r->path, at);
          goto done;
        }
      break;
    }
    if ((st = parse_row(r, s, row)))
      goto done;
    if (isnan(row[0]) || row[0] <= prev_time) {
      st = kip_error(KIP_EINPUT, "%s:%ld: non-increasing time %.9g after %.9g",
                     r->path, r->lineno, row[0], prev_time);
      goto done;
    }
    prev_time = row[0];
    if (h->in_degrees)
      for (size_t j = 1; j < s->ncols; j++)
        if (is_angle_column(s->colnames[j]))
          row[j] *= M_PI / 180.0;
    if ((st = kip_sto_append_row(s, row)))
      goto done;
  }
  if (s->nrows != h->nrows)
    st = kip_error(KIP_EINPUT, "%s:%ld: nRows=%zu but %zu data rows", r->path,
                   r->lineno, h->nrows, s->nrows);
done:
  free(row);
  return st;
}

int kip_sto_read_stream(FILE *fp, const char *name, kip_sto *s) {
  memset(s, 0, sizeof *s);
  line_reader r = {.fp = fp, .path = name};
  sto_header h = {0};
  int st = read_header(&r, s, &h);
  if (!st)
    st = read_column_names(&r, s, &h);
  if (!st)
    st = read_rows(&r, s, &h);
  /* A directory opens but does not read: say so, not "empty file". */
  if (ferror(r.fp))
    st = kip_error(KIP_EINPUT, "%s: read error: %s", name, strerror(errno));
  free(r.line);
  if (st)
    kip_sto_free(s);
  return st;
}

int kip_sto_read(const char *path, kip_sto *s) {
  memset(s, 0, sizeof *s);
  FILE *fp = fopen(path, "r");
  if (!fp)
    return kip_error(KIP_EINPUT, "%s: cannot open: %s", path, strerror(errno));
  int st = kip_sto_read_stream(fp, path, s);
  fclose(fp);
  return st;
}

/* ---- writing ---------------------------------------------------------- */

/* %.10g without printf's arbitrary-precision path, which costs some two
 * thousand instructions a number and was half of kip-smooth's run on a
 * long series.  For 1e-4 <= |x| < 1e10 after rounding (%g's fixed style)
 * the ten significant digits are the exact value |x| 10^(9-E) rounded half
 * to even (as glibc rounds in the default mode), computed in 128-bit
 * integers: x = m 2^-shift with m < 2^53 (from the bits, no frexp),
 * 10^(9-E) <= 10^13 < 2^44 (a table), so m 10^(9-E) < 2^97, then shifted
 * right by shift <= 66 bits with the remainder deciding the rounding.  E
 * starts from the binary exponent, floor((e2 - 1) log10 2), which is the
 * decimal one or one below it (no log10): the first try then shows ten or
 * eleven digits and says which.  Everything else goes to snprintf.
 * tests/test_sto.c checks it against snprintf. */
static int format_fixed10(double x, char *buf) {
#ifdef __SIZEOF_INT128__
  typedef unsigned __int128 u128;
  static const uint64_t pow10[14] = {1ULL,
                                     10ULL,
                                     100ULL,
                                     1000ULL,
                                     10000ULL,
                                     100000ULL,
                                     1000000ULL,
                                     10000000ULL,
                                     100000000ULL,
                                     1000000000ULL,
                                     10000000000ULL,
                                     100000000000ULL,
                                     1000000000000ULL,
                                     10000000000000ULL};
  double ax = fabs(x);
  if (!(ax >= 9e-5 && ax < 1e10))
    return 0;
  uint64_t bits;
  memcpy(&bits, &ax, sizeof bits);
  /* normal here: ax = (2^52 + fraction) 2^(biased - 1075) */
  uint64_t m = (bits & ((1ULL << 52) - 1)) | (1ULL << 52);
  int biased = (int)(bits >> 52);
  int shift = 1075 - biased; /* ax = m 2^-shift; shift > 0 here */
  int e2 = biased - 1022;    /* ax in [2^(e2-1), 2^e2) */
  /* floor((e2 - 1) log10 2) as (e2 - 1) 78913 / 2^18, floored: exact for
   * |e2| < 1650, and without a call to floor */
  int t = (e2 - 1) * 78913;
  int E = t >= 0 ? t >> 18 : -((-t + (1 << 18) - 1) >> 18);
  uint64_t D = 0;
  for (int tries = 0; tries < 3; tries++) {
    int k = 9 - E;
    if (k < 0 || k > 13 || shift <= 0 || shift > 120)
      return 0;
    u128 N = (u128)m * pow10[k];
    u128 q = N >> shift, r = N - (q << shift), half = (u128)1 << (shift - 1);
    if (r > half || (r == half && (q & 1)))
      q++;
    D = (uint64_t)q;
    if (D >= 10000000000ULL && D != 10000000000ULL) {
      E++;
      continue;
    }
    if (D < 1000000000ULL) {
      E--;
      continue;
    }
    break;
  }
  if (D == 10000000000ULL) { /* rounded up to the next power of ten */
    D = 1000000000ULL;
    E++;
  }
  if (D < 1000000000ULL || D > 9999999999ULL || E < -4 || E > 9)
    return 0;
  static const char pairs[] = "00010203040506070809"
                              "10111213141516171819"
                              "20212223242526272829"
                              "30313233343536373839"
                              "40414243444546474849"
                              "50515253545556575859"
                              "60616263646566676869"
                              "70717273747576777879"
                              "80818283848586878889"
                              "90919293949596979899";
  char dig[10];
  for (int i = 8; i >= 0; i -= 2) { /* two digits a division */
    unsigned two = (unsigned)(D % 100);
    D /= 100;
    dig[i] = pairs[2 * two];
    dig[i + 1] = pairs[2 * two + 1];
  }
  int last = 9; /* the last significant digit after stripping zeros */
  while (last > 0 && last > E && dig[last] == '0')
    last--;
  char *o = buf;
  if (x < 0)
    *o++ = '-';
  if (E >= 0) {
    for (int i = 0; i <= E; i++)
      *o++ = dig[i];
    if (last > E) {
      *o++ = '.';
      for (int i = E + 1; i <= last; i++)
        *o++ = dig[i];
    }
  } else {
    *o++ = '0';
    *o++ = '.';
    for (int i = 0; i < -E - 1; i++)
      *o++ = '0';
    for (int i = 0; i <= last; i++)
      *o++ = dig[i];
  }
  *o = '\0';
  return 1;
#else
  (void)x;
  (void)buf;
  return 0;
#endif
}

void kip_sto_format_number(double x, char buf[32]) {
  if (isnan(x))
    strcpy(buf, "nan");
  else if (x == 0.0)
    strcpy(buf, signbit(x) ? "-0" : "0");
  else if (!format_fixed10(x, buf))
    snprintf(buf, 32, "%.10g", x); /* 10 digits: far below any error */
}

/* A data row as one string, each cell followed by a tab or the newline,
 * written with one call (a call per cell and per separator was a fifth
 * of the writing). */
static void write_row(FILE *fp, const double *row, size_t ncols, char *line) {
  char *o = line;
  for (size_t j = 0; j < ncols; j++) {
    kip_sto_format_number(row[j], o);
    o += strlen(o);
    *o++ = j + 1 < ncols ? '\t' : '\n';
  }
  fwrite(line, 1, (size_t)(o - line), fp);
}

int kip_sto_write_unpublished(const kip_sto *s, kip_outfile *out,
                              kip_outfile_ready *r) {
  if (s->meta_lost) {
    kip_error(KIP_ESYSTEM, "%s: out of memory for its header", out->path);
    kip_outfile_abort(out);
    return KIP_ESYSTEM;
  }
  FILE *fp = out->fp;
  fprintf(fp, "%s\nversion=1\nnRows=%zu\nnColumns=%zu\ninDegrees=no\n", s->name,
          s->nrows, s->ncols);
  for (size_t k = 0; k < s->nmeta; k++)
    fprintf(fp, "%s=%s\n", s->meta_keys[k], s->meta_vals[k]);
  fputs("endheader\n", fp);
  for (size_t j = 0; j < s->ncols; j++)
    fprintf(fp, "%s%c", s->colnames[j], j + 1 < s->ncols ? '\t' : '\n');
  char *line = malloc(s->ncols * 33 + 1); /* 31 characters a cell at most */
  if (!line) {
    kip_error(KIP_ESYSTEM, "%s: out of memory", out->path);
    kip_outfile_abort(out);
    return KIP_ESYSTEM;
  }
  for (size_t i = 0; i < s->nrows; i++)
    write_row(fp, &s->data[i * s->ncols], s->ncols, line);
  free(line);
  return kip_outfile_finish(out, r);
}

int kip_sto_write(const char *path, const kip_sto *s) {
  kip_outfile out;
  kip_outfile_ready r;
  int st = kip_outfile_open(&out, path);
  if (!st)
    st = kip_sto_write_unpublished(s, &out, &r);
  if (!st)
    st = kip_outfile_publish(&r, 1);
  if (st)
    kip_outfile_abort(&out);
  else
    kip_outfile_release(&out);
  return st;
}

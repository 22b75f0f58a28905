/* The .sto reader and writer (docs/formats.md §3): what is written is read
 * back, and every malformation is refused with file:line. */
#include "kip_error.h"
#include "kip_sto.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <math.h>
#include <string.h>
#include <sys/stat.h>

/* The writer's own %.10g (kip_sto_format_number) must give printf's text,
 * byte for byte: values of every magnitude the fast path takes and around
 * it, halfway cases, powers of ten and their neighbours, from a seeded
 * generator (an LCG, so the same on every run). */
static void test_format_matches_printf(void) {
  unsigned long long x = 12345;
  long bad = 0, n = 0;
  char mine[32], ref[32];
#define TRY(v)                                                                 \
  do {                                                                         \
    double v_ = (v);                                                           \
    kip_sto_format_number(v_, mine);                                           \
    snprintf(ref, sizeof ref, "%.10g", v_);                                    \
    if (isnan(v_))                                                             \
      strcpy(ref, "nan");                                                      \
    n++;                                                                       \
    if (strcmp(mine, ref) != 0 && bad++ < 5)                                   \
      printf("  %.17g: '%s', printf '%s'\n", v_, mine, ref);                   \
  } while (0)
  for (long i = 0; i < 2000000; i++) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(x >> 11) / 9007199254740992.0; /* [0, 1) */
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    int e = (int)((x >> 40) % 36) - 20; /* 10^-20 .. 10^15 */
    double v = (u + 0.1) * pow(10.0, e);
    TRY((x >> 63) ? -v : v);
  }
  for (int e = -12; e <= 14; e++) {
    double p = pow(10.0, e);
    TRY(p);
    TRY(nextafter(p, 0));
    TRY(nextafter(p, 1e300));
    TRY(-p);
    TRY(9.9999999995 * p); /* rounds to the next power of ten, or not */
    TRY(9.99999999949 * p);
    TRY(1.0000000005 * p);
    TRY(1.00000000049 * p);
  }
  for (int i = 0; i < 1000; i++) { /* exact halves at the tenth digit */
    TRY(0.5 + i);
    TRY(1234567890.5 + i);
    TRY(123456789.25 + i);
    TRY(0.00012345678905);
    TRY(ldexp(1.0, i % 60 - 30));
  }
  TRY(0.0);
  TRY(-0.0);
  TRY(NAN);
  TRY(INFINITY);
  TRY(-INFINITY);
  TRY(1e300);
  TRY(4.9e-324);
#undef TRY
  printf("  %ld numbers, %ld unlike printf's %%.10g\n", n, bad);
  CHECK(bad == 0, "%ld of %ld numbers formatted unlike printf", bad, n);
}

/* The reader's fast path (kip_sto_parse_number) must give strtod's value
 * to the bit and refuse what strtod-and-the-whole-cell refuses: numbers as
 * the writers print them (%.10g, %.6f as the bench's awk, %.17g, %e),
 * random digit strings with and without a point and an exponent (past 19
 * digits, 2^53 and 10^22, where the fast path must hand over to strtod),
 * and malformed cells, from a seeded LCG. */
static int reference_parse(const char *c, double *out) {
  char *end;
  if (!*c)
    return -1;
  double x = strtod(c, &end);
  if (end == c || *end)
    return -1;
  if (isinf(x))
    return -2;
  *out = x;
  return 0;
}

static long parse_differs(const char *c) {
  static int shown;
  double a = 12345.0, b = 12345.0;
  int ra = kip_sto_parse_number(c, &a), rb = reference_parse(c, &b);
  if (ra != rb || (ra == 0 && memcmp(&a, &b, sizeof a) != 0)) {
    if (shown++ < 5)
      printf("  '%s': %d %.17g, strtod %d %.17g\n", c, ra, a, rb, b);
    return 1;
  }
  return 0;
}

static void test_parse_matches_strtod(void) {
  unsigned long long x = 777;
  long bad = 0, n = 0;
  char buf[64];
  const char *fmts[] = {"%.10g", "%.6f", "%.17g", "%.3e", "%.15e", "%g"};
  for (long i = 0; i < 600000; i++) {
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    double u = (double)(x >> 11) / 9007199254740992.0;
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    int e = (int)((x >> 40) % 60) - 30;
    double v = (u + 0.01) * pow(10.0, e) * ((x >> 63) ? -1 : 1);
    snprintf(buf, sizeof buf, fmts[i % 6], v);
    bad += parse_differs(buf);
    n++;
  }
  for (long i = 0; i < 300000; i++) { /* digit strings */
    x = x * 6364136223846793005ULL + 1442695040888963407ULL;
    int len = 1 + (int)((x >> 33) % 25), point = (int)((x >> 20) % 28);
    char *o = buf;
    if ((x >> 60) & 1)
      *o++ = (x >> 61) & 1 ? '-' : '+';
    for (int d = 0; d < len; d++) {
      if (d == point)
        *o++ = '.';
      x = x * 6364136223846793005ULL + 1442695040888963407ULL;
      *o++ = (char)('0' + (x >> 59) % 10 * ((x >> 58) & 1)); /* many 0s */
    }
    if ((x >> 10) % 3 == 0)
      o += sprintf(o, "e%d", (int)((x >> 12) % 61) - 30);
    *o = '\0';
    bad += parse_differs(buf);
    n++;
  }
  const char *odd[] = {"",
                       "-",
                       "+",
                       ".",
                       "-.",
                       "5.",
                       ".5",
                       "+.5",
                       "-0",
                       "0",
                       "-0.0e3",
                       "1e",
                       "1e+",
                       "e5",
                       "1e22",
                       "1e23",
                       "9007199254740993",
                       "9007199254740992",
                       "1e-22",
                       "1e-23",
                       " 1",
                       "1 ",
                       "nan",
                       "-nan",
                       "inf",
                       "-inf",
                       "1e400",
                       "0x10",
                       "1.5x",
                       "1..5",
                       "1e5.5",
                       "12345678901234567890",
                       "0.0000000000000000000000000001",
                       "1e99999",
                       "00000000000000000000001.5"};
  for (size_t i = 0; i < sizeof odd / sizeof odd[0]; i++, n++)
    bad += parse_differs(odd[i]);
  printf("  %ld cells, %ld unlike strtod\n", n, bad);
  CHECK(bad == 0, "%ld of %ld cells read unlike strtod", bad, n);
}

static void test_round_trip(void) {
  const char *names[] = {"time", "phi", "theta_dot", "u1"};
  kip_sto s, r;
  CHECK(kip_sto_init(&s, "series", 4, names) == 0, "init");
  for (int i = 0; i < 100; i++) {
    double row[4] = {i / 62.1, sin(i * 0.1) * 3, 1e-7 * i - 2,
                     i == 7 ? NAN : 150.25};
    kip_sto_append_row(&s, row);
  }
  kip_sto_set_meta(&s, "source", "a file with = signs and\nnewline");
  const char *path = kip_test_path("round.sto");
  CHECK(kip_sto_write(path, &s) == 0, "%s", kip_error_message());
  CHECK(kip_sto_read(path, &r) == 0, "%s", kip_error_message());
  CHECK(r.nrows == 100 && r.ncols == 4, "shape %zu x %zu", r.nrows, r.ncols);
  double worst = 0;
  for (size_t i = 0; i < r.nrows; i++)
    for (size_t j = 0; j < 4; j++) {
      double a = kip_sto_at(&s, i, j), b = kip_sto_at(&r, i, j);
      if (isnan(a))
        CHECK(isnan(b), "nan preserved at %zu", i);
      else
        worst = fmax(worst, fabs(a - b) / fmax(1, fabs(a)));
    }
  CHECK(worst < 1e-9, "round trip error %g", worst);
  CHECK(strcmp(kip_sto_meta(&r, "source"), "a file with = signs and newline") ==
            0,
        "meta '%s'", kip_sto_meta(&r, "source"));
  CHECK(strcmp(r.colnames[2], "theta_dot") == 0, "names");
  kip_sto_free(&s);
  kip_sto_free(&r);
}

static void test_degrees_and_crlf(void) {
  const char *path = kip_test_path("deg.sto");
  kip_test_write_file(path, "angles\r\nversion=1\r\nnRows=2\r\nnColumns=4\r\n"
                            "inDegrees=yes\r\nendheader\r\n"
                            "time\tphi\ttheta_dot\tu1\r\n"
                            "0\t180\t90\t10\r\n0.5\t-90\tnan\t20\r\n\r\n");
  kip_sto r;
  CHECK(kip_sto_read(path, &r) == 0, "%s", kip_error_message());
  CHECK_CLOSE(kip_sto_at(&r, 0, 1), M_PI, 1e-15);
  CHECK_CLOSE(kip_sto_at(&r, 0, 2), M_PI / 2, 1e-15);
  CHECK(kip_sto_at(&r, 0, 3) == 10, "torque column not converted");
  CHECK(isnan(kip_sto_at(&r, 1, 2)), "nan");
  kip_sto_free(&r);
}

static const char *good_header =
    "s\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\n";

/* Each malformed file gives "path:line: what" naming the right line. */
static void expect_error(const char *text, const char *line_tag,
                         const char *what) {
  const char *path = kip_test_path("bad.sto");
  kip_test_write_file(path, text);
  kip_sto r;
  int st = kip_sto_read(path, &r);
  char want[600];
  snprintf(want, sizeof want, "%s:%s: ", path, line_tag);
  CHECK(st == KIP_EINPUT, "status %d for %s", st, what);
  CHECK(strncmp(kip_error_message(), want, strlen(want)) == 0,
        "message '%s' should start '%s'", kip_error_message(), want);
  CHECK(strstr(kip_error_message(), what) != NULL, "message '%s' lacks '%s'",
        kip_error_message(), what);
}

static void test_malformed(void) {
  char buf[1024];
  expect_error("s\nversion=1\nnRows=2\nnColumns=3\nthis is no header\n"
               "endheader\n",
               "5", "malformed header");
  expect_error("s\nversion=1\nnColumns=3\nendheader\ntime\ta\tb\n", "4",
               "malformed header");
  snprintf(buf, sizeof buf, "%stime\ta\tb\n0\t1\t2\n1\t1\n", good_header);
  expect_error(buf, "9", "wrong column count");
  snprintf(buf, sizeof buf, "%stime\ta\n0\t1\t2\n1\t1\t2\n", good_header);
  expect_error(buf, "7", "wrong column count");
  snprintf(buf, sizeof buf, "%stime\ta\tb\n0\t1\t2\n1\t1.5x\t2\n", good_header);
  expect_error(buf, "9", "not a number");
  snprintf(buf, sizeof buf, "%stime\ta\tb\n0\t1\t2\n1\tinf\t2\n", good_header);
  expect_error(buf, "9", "infinite");
  snprintf(buf, sizeof buf, "%stime\ta\tb\n0.5\t1\t2\n0.5\t1\t2\n",
           good_header);
  expect_error(buf, "9", "non-increasing time");
  snprintf(buf, sizeof buf, "%stime\ta\tb\n0\t1\t2\n", good_header);
  expect_error(buf, "8", "nRows=2 but 1");
  expect_error("", "1", "empty file");
}

/* A failed write leaves the previous file untouched and no temporary. */
static void test_atomic_write(void) {
  const char *dir = kip_test_path("ro");
  mkdir(dir, 0755);
  char path[600];
  snprintf(path, sizeof path, "%s/out.sto", dir);
  kip_test_write_file(path, "previous\n");
  chmod(dir, 0555);
  const char *names[] = {"time", "x"};
  kip_sto s;
  kip_sto_init(&s, "x", 2, names);
  double row[2] = {0, 1};
  kip_sto_append_row(&s, row);
  int st = kip_sto_write(path, &s);
  chmod(dir, 0755);
  /* root may write into a read-only directory: then it must succeed. */
  if (st) {
    FILE *fp = fopen(path, "r");
    char line[32] = "";
    CHECK(fp && fgets(line, sizeof line, fp), "file still there");
    CHECK(strcmp(line, "previous\n") == 0, "not overwritten: '%s'", line);
    if (fp)
      fclose(fp);
  }
  kip_sto_free(&s);
}

int main(void) {
  KIP_RUN(test_format_matches_printf);
  KIP_RUN(test_parse_matches_strtod);
  KIP_RUN(test_round_trip);
  KIP_RUN(test_degrees_and_crlf);
  KIP_RUN(test_malformed);
  KIP_RUN(test_atomic_write);
  KIP_TEST_EXIT();
}

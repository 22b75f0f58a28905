/* The INI reader (lib/kip_ini.c): inih under a layer that keeps kipup's
 * dialect and line numbers.  The quirk cases fail if a guard of that layer
 * is removed: inih itself would continue an indented line, keep a '#'
 * comment in the value, split a long line, cut a long section name, or
 * take 'name: value' for a pair. */
#include "kip_error.h"
#include "kip_ini.h"
#include "kip_test.h"

#include <stdlib.h>
#include <string.h>

/* Parse text; KIP_OK or the status, with the message in kip_error_message. */
static int parse(const char *text, kip_ini *ini) {
  FILE *fp = fmemopen((void *)text, strlen(text), "r");
  int st = kip_ini_read_stream(fp, "t.ini", ini);
  fclose(fp);
  return st;
}

/* The text is refused with a message containing expect. */
static int refused(const char *text, const char *expect) {
  kip_ini ini;
  if (parse(text, &ini) == KIP_OK) {
    kip_ini_free(&ini);
    return 0;
  }
  return ini.n == 0 && strstr(kip_error_message(), expect) != NULL &&
         !strchr(kip_error_message(), '\n');
}

/* The entry key in text has value and line. */
static int entry(kip_ini *ini, const char *key, const char *value, int line) {
  const kip_ini_entry *e = kip_ini_find(ini, key);
  return e && strcmp(e->value, value) == 0 && e->line == line;
}

static void test_ini_dialect(void) {
  kip_ini ini;
  int st = parse("# whole-line comment\n"
                 "; another\n"
                 "top = 1\n"
                 "\n"
                 "[links]   # trailing comment after a section\n"
                 "m1 = 2.5   # kg\n"
                 "m2=3;no space before the comment\n"
                 "  l1 = 0.5\r\n"
                 "[ spaced ]\n"
                 "list = 1, 2 3\t4\n"
                 "eq = a = b\n",
                 &ini);
  CHECK(st == KIP_OK, "%s", kip_error_message());
  if (st)
    return;
  CHECK(ini.n == 6, "%zu entries", ini.n);
  CHECK(entry(&ini, "top", "1", 3), "top");
  CHECK(entry(&ini, "links.m1", "2.5", 6), "m1");
  CHECK(entry(&ini, "links.m2", "3", 7), "m2");
  CHECK(entry(&ini, "links.l1", "0.5", 8), "l1");
  CHECK(entry(&ini, "spaced.eq", "a = b", 11), "eq");
  double v[8];
  size_t n = 8;
  CHECK(kip_ini_doubles(&ini, "spaced.list", v, &n) == 0 && n == 4 && v[3] == 4,
        "list: %s", kip_error_message());
  CHECK(kip_ini_check_unused(&ini) == 0, "%s", kip_error_message());
  kip_ini_free(&ini);
}

static void test_ini_refusals(void) {
  CHECK(refused("a = 1\nb = 2\na = 3\n",
                "t.ini:3: duplicate key 'a' (first on line 1)"),
        "%s", kip_error_message());
  CHECK(refused("[s]\nx = 1\n[s]\nx = 2\n", "t.ini:4: duplicate key 'x'"), "%s",
        kip_error_message());
  CHECK(refused("a = 1\nb =   # nothing\n", "t.ini:2: key 'b' has no value"),
        "%s", kip_error_message());
  CHECK(refused("= 1\n", "t.ini:1: empty key"), "%s", kip_error_message());
  CHECK(refused("a = 1\nhello\n", "t.ini:2: expected key = value"), "%s",
        kip_error_message());
  CHECK(refused("[s] text\n", "t.ini:1: malformed section header"), "%s",
        kip_error_message());
  CHECK(refused("[]\n", "t.ini:1: malformed section header"), "%s",
        kip_error_message());
  CHECK(refused("[s\n", "t.ini:1: malformed section header"), "%s",
        kip_error_message());

  kip_ini ini;
  CHECK(parse("[shoulder]\nupper = abc\nuper = 1\n", &ini) == 0, "parse");
  double x;
  CHECK(kip_ini_double(&ini, "shoulder.upper", &x) != 0 &&
            strcmp(kip_error_message(),
                   "t.ini:2: shoulder.upper: not a finite number: 'abc'") == 0,
        "%s", kip_error_message());
  CHECK(kip_ini_check_unused(&ini) != 0 &&
            strcmp(kip_error_message(),
                   "t.ini:3: unknown key 'shoulder.uper'") == 0,
        "%s", kip_error_message());
  CHECK(kip_ini_double(&ini, "stops.K", &x) != 0 &&
            strcmp(kip_error_message(), "t.ini: missing key 'stops.K'") == 0,
        "%s", kip_error_message());
  kip_ini_free(&ini);

  CHECK(kip_ini_read("/nonexistent/k.ini", &ini) != 0 &&
            strcmp(kip_error_message(), "/nonexistent/k.ini: cannot open: No "
                                        "such file or directory") == 0,
        "%s", kip_error_message());
  CHECK(kip_ini_read("tests", &ini) != 0 &&
            strcmp(kip_error_message(), "tests: read error: Is a directory") ==
                0,
        "%s", kip_error_message());
}

/* inih continues a value on an indented line (INI_ALLOW_MULTILINE): here
 * 'b' would be a second value of 'a', refused as a duplicate. */
static void test_ini_indented_line(void) {
  kip_ini ini;
  int st = parse("a = 1\n  b = 2\n\tc = 3\n", &ini);
  CHECK(st == 0, "%s", kip_error_message());
  if (st)
    return;
  CHECK(entry(&ini, "a", "1", 1) && entry(&ini, "b", "2", 2) &&
            entry(&ini, "c", "3", 3),
        "three keys");
  kip_ini_free(&ini);
}

/* inih ends a value only at "space ;": '#' and a bare ';' would stay in it. */
static void test_ini_inline_comments(void) {
  kip_ini ini;
  int st = parse("a = 1 # c\nb = 2;c\nc = 3 ; c\n", &ini);
  CHECK(st == 0, "%s", kip_error_message());
  if (st)
    return;
  CHECK(entry(&ini, "a", "1", 1) && entry(&ini, "b", "2", 2) &&
            entry(&ini, "c", "3", 3),
        "values without comments");
  kip_ini_free(&ini);
}

/* inih's default 200-byte buffer would split a longer line and read the
 * rest as the next one; with its buffer growing, long values are read
 * whole (a program of many pieces), a long comment does not count, and the
 * line numbers after them stay right. */
static void test_ini_long_lines(void) {
  enum { LONG = 5000 };
  static char text[2 * LONG + 100];
  /* A long comment, then a key. */
  strcpy(text, "# ");
  memset(text + 2, 'c', LONG);
  strcpy(text + 2 + LONG, "\nafter = 1\n");
  kip_ini ini;
  int st = parse(text, &ini);
  CHECK(st == 0 && entry(&ini, "after", "1", 2), "long comment: %s",
        st ? kip_error_message() : "wrong entry");
  if (!st)
    kip_ini_free(&ini);
  /* A value of LONG characters across many of inih's buffers, a key after
   * it, and a last line with no newline. */
  strcpy(text, "a = 1\nlist = ");
  memset(text + 13, '7', LONG);
  strcpy(text + 13 + LONG, "\nnext = 2\nlast = 3");
  st = parse(text, &ini);
  CHECK(st == 0, "%d characters: %s", LONG, kip_error_message());
  if (!st) {
    const kip_ini_entry *e = kip_ini_find(&ini, "list");
    CHECK(e && strlen(e->value) == LONG && e->line == 2, "value not whole");
    CHECK(entry(&ini, "next", "2", 3) && entry(&ini, "last", "3", 4),
          "the lines after a long one");
    kip_ini_free(&ini);
  }
  /* Beyond the largest buffer (a mebibyte): refused, not cut. */
  char *huge = malloc((1 << 20) + 32);
  if (huge) {
    strcpy(huge, "a = 1\nv = ");
    memset(huge + 10, '7', 1 << 20);
    strcpy(huge + 10 + (1 << 20), "\n");
    CHECK(refused(huge, "t.ini:2: line too long: key=value has 1048578 "
                        "characters, at most 1048574"),
          "%s", kip_error_message());
    free(huge);
  }
}

/* inih cuts a section name to 49 characters without a word. */
static void test_ini_long_section(void) {
  char text[200], key[100];
  memset(key, 's', 49);
  strcpy(key + 49, ".k");
  snprintf(text, sizeof text, "[%.49s]\nk = 1\n", key);
  kip_ini ini;
  int st = parse(text, &ini);
  CHECK(st == 0 && entry(&ini, key, "1", 2), "49 characters: %s",
        st ? kip_error_message() : "wrong key");
  if (!st)
    kip_ini_free(&ini);
  char name[61];
  memset(name, 's', 60);
  name[60] = '\0';
  snprintf(text, sizeof text, "a = 1\n[%s]\nk = 1\n", name);
  CHECK(refused(text, "t.ini:2: section name longer than 49 characters"), "%s",
        kip_error_message());
}

/* inih takes "name: value" for a pair; kipup never did. */
static void test_ini_colon(void) {
  CHECK(refused("a: 1\n", "t.ini:1: expected key = value, got 'a: 1'"), "%s",
        kip_error_message());
  CHECK(refused("a:b = 1\n", "t.ini:1: ':' in key 'a:b'"), "%s",
        kip_error_message());
  kip_ini ini;
  int st = parse("path = a:b\n", &ini);
  CHECK(st == 0 && entry(&ini, "path", "a:b", 1), "':' in a value: %s",
        kip_error_message());
  if (!st)
    kip_ini_free(&ini);
}

/* A UTF-8 byte-order mark at the start is skipped, also before a comment
 * or a section (inih skips it, but only after the comment is stripped). */
static void test_ini_bom(void) {
  kip_ini ini;
  int st = parse("\xEF\xBB\xBF# saved with a BOM\n[s]\nk = 1\n", &ini);
  CHECK(st == 0 && entry(&ini, "s.k", "1", 3), "BOM, comment: %s",
        st ? kip_error_message() : "wrong entry");
  if (!st)
    kip_ini_free(&ini);
  st = parse("\xEF\xBB\xBF[s]\nk = 1\n", &ini);
  CHECK(st == 0 && entry(&ini, "s.k", "1", 2), "BOM, section: %s",
        st ? kip_error_message() : "wrong entry");
  if (!st)
    kip_ini_free(&ini);
}

int main(void) {
  KIP_RUN(test_ini_dialect);
  KIP_RUN(test_ini_refusals);
  KIP_RUN(test_ini_indented_line);
  KIP_RUN(test_ini_inline_comments);
  KIP_RUN(test_ini_long_lines);
  KIP_RUN(test_ini_long_section);
  KIP_RUN(test_ini_colon);
  KIP_RUN(test_ini_bom);
  KIP_TEST_EXIT();
}

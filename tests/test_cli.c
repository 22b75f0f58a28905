/* kip_cli's option parser, as the specification of every program's command
 * line: the forms an option may take, where options end, and the values
 * the typed readers accept.  tests/cli/cli_convention.sh checks the same
 * convention through each program. */
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_test.h"

#include <string.h>

enum { OUT, RATE, FAST };
static const kip_cli_opt opts[] = {{"--out", 'o', 1, OUT},
                                   {"--rate", 0, 1, RATE},
                                   {"--fast", 'f', 0, FAST},
                                   {NULL, 0, 0, 0}};

static void no_usage(FILE *fp) {
  (void)fp;
}

/* The ids and values kip_cli_next returns for argv, as "id=value ..." */
static const char *parse(int argc, char **argv) {
  static char got[512];
  size_t n = 0;
  kip_cli c;
  kip_cli_init(&c, "kip-test", opts, no_usage, argc, argv, 1);
  got[0] = '\0';
  for (int id; (id = kip_cli_next(&c)) != KIP_CLI_END && n < sizeof got;) {
    n += (size_t)snprintf(got + n, sizeof got - n, "%s%d=%s", n ? " " : "", id,
                          id == KIP_CLI_ERROR ? kip_error_message()
                          : c.value           ? c.value
                                              : "");
    if (id == KIP_CLI_ERROR)
      break;
  }
  return got;
}

#define EXPECT(want, ...)                                                      \
  do {                                                                         \
    char *argv_[] = {"kip-test", __VA_ARGS__};                                 \
    const char *got_ = parse((int)(sizeof argv_ / sizeof argv_[0]), argv_);    \
    CHECK(strcmp(got_, want) == 0, "got '%s', want '%s'", got_, want);         \
  } while (0)

static void test_forms_of_a_value(void) {
  EXPECT("0=a.sto", "--out", "a.sto");
  EXPECT("0=a.sto", "--out=a.sto");
  EXPECT("0=a.sto", "-o", "a.sto");
  EXPECT("0=a.sto", "-oa.sto");
  EXPECT("0=", "--out=");             /* an empty value is the program's */
  EXPECT("1=-0.5", "--rate", "-0.5"); /* a value may start with a dash */
  EXPECT("2= 2= -2=x", "--fast", "-f", "x");
}

static void test_operands(void) {
  EXPECT("-2=in.sto 0=o", "in.sto", "-o", "o");
  EXPECT("-2=-", "-"); /* "-" is an operand */
  EXPECT("2= -2=--rate -2=-f", "--fast", "--", "--rate", "-f");
}

static void test_refusals(void) {
  EXPECT("-3=unknown option '--bogus' (try 'kip-test --help')", "--bogus");
  EXPECT("-3=unknown option '--ra' (try 'kip-test --help')", "--ra", "1");
  EXPECT("-3=unknown option '-x' (try 'kip-test --help')", "-x");
  EXPECT("-3=unknown option '-fo' (try 'kip-test --help')", "-fo");
  EXPECT("-3=--rate needs a value", "--rate");
  EXPECT("-3=-o needs a value", "-o");
  EXPECT("-3=--fast takes no value", "--fast=1");
}

static void test_numbers(void) {
  double x;
  long n;
  int k;
  CHECK(kip_cli_double("--tf", "1.5e-1", &x) == KIP_OK && x == 0.15, "%g", x);
  CHECK(kip_cli_double("--tf", "abc", &x) == KIP_EUSAGE &&
            !strcmp(kip_error_message(), "--tf 'abc': not a number"),
        "'%s'", kip_error_message());
  CHECK(kip_cli_double("--tf", "nan", &x) == KIP_EUSAGE, "nan refused");
  CHECK(kip_cli_double("--tf", "1e999", &x) == KIP_EUSAGE, "overflow refused");
  CHECK(kip_cli_positive("--tf", "0", &x) == KIP_EUSAGE &&
            !strcmp(kip_error_message(), "--tf '0': must be positive"),
        "'%s'", kip_error_message());
  CHECK(kip_cli_long("--n", "7", 1, 9, &n) == KIP_OK && n == 7, "%ld", n);
  CHECK(kip_cli_long("--n", "2.5", 1, 9, &n) == KIP_EUSAGE &&
            !strcmp(kip_error_message(), "--n '2.5': want a whole number 1-9"),
        "'%s'", kip_error_message());
  CHECK(kip_cli_long("--n", "10", 1, 9, &n) == KIP_EUSAGE, "range");
  CHECK(kip_cli_long("--n", "x", 1, 9, &n) == KIP_EUSAGE &&
            !strcmp(kip_error_message(), "--n 'x': not a number"),
        "'%s'", kip_error_message());
  static const char *const words[] = {"none", "coulomb", NULL};
  CHECK(kip_cli_choice("--friction", "coulomb", words, &k) == KIP_OK && k == 1,
        "%d", k);
  CHECK(kip_cli_choice("--friction", "viscous", words, &k) == KIP_EUSAGE &&
            !strcmp(kip_error_message(),
                    "--friction 'viscous': one of none, coulomb"),
        "'%s'", kip_error_message());
  double v[3];
  CHECK(kip_cli_doubles("--bar", "1,2", v, 3, &k) == KIP_OK && k == 2 &&
            v[1] == 2,
        "%d", k);
  CHECK(kip_cli_doubles("--bar", "1,2,3,4", v, 3, &k) == KIP_EUSAGE, "cap");
}

int main(void) {
  KIP_RUN(test_forms_of_a_value);
  KIP_RUN(test_operands);
  KIP_RUN(test_refusals);
  KIP_RUN(test_numbers);
  KIP_TEST_EXIT();
}

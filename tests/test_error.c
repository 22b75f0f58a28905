/* kip_error's promises (docs/formats.md §1): a message is one line whatever
 * the input quoted in it holds, and wrapping the previous message in a new
 * one works (callers pass kip_error_message() itself as an argument). */
#include "kip_error.h"
#include "kip_test.h"

#include <string.h>

static void test_wrap_previous_message(void) {
  kip_error(KIP_EINPUT, "limits.ini: shoulder lower limit above upper limit");
  int st = kip_error(KIP_EINPUT, "Figure 8 needs %s: %s", "limits.ini",
                     kip_error_message());
  CHECK(st == KIP_EINPUT, "status %d", st);
  CHECK(strcmp(kip_error_message(),
               "Figure 8 needs limits.ini: limits.ini: shoulder lower limit "
               "above upper limit") == 0,
        "'%s'", kip_error_message());
}

static void test_one_line(void) {
  kip_error(KIP_EINPUT, "take.json:2: unknown format \"%s\"", "a\nb\rc\x1b");
  CHECK(strcmp(kip_error_message(), "take.json:2: unknown format \"a?b?c?\"") ==
            0,
        "'%s'", kip_error_message());
  kip_error(KIP_EINPUT, "x.sto:9: got '%s'", "time\tphi");
  CHECK(strchr(kip_error_message(), '\t') != NULL, "tabs are kept: '%s'",
        kip_error_message());
}

static void test_exit_codes(void) {
  CHECK(kip_exit_code(KIP_OK) == 0, "ok");
  CHECK(kip_exit_code(KIP_EINPUT) == 1, "input");
  CHECK(kip_exit_code(KIP_EUSAGE) == 2, "usage");
  CHECK(kip_exit_code(KIP_ENUMERIC) == 1, "numeric");
  CHECK(kip_exit_code(KIP_ESYSTEM) == 1, "system");
}

int main(void) {
  KIP_RUN(test_wrap_previous_message);
  KIP_RUN(test_one_line);
  KIP_RUN(test_exit_codes);
  KIP_TEST_EXIT();
}

/* kip-optimize: the minimum-time kip-up (thesis Chapter 3) and the forward
 * simulations it stands on.
 *
 *   kip-optimize simulate --program P -o motion.sto   replay a torque program
 *   kip-optimize search -o program.ini                coarse bang-bang search
 *   kip-optimize --method M -o mintime.sto           the minimum-time kip-up
 */
#include "kip_cli.h"
#include "kip_error.h"
#include "commands/optimize_cmds.h"

#include <stdio.h>
#include <string.h>

int main(int argc, char **argv) {
  if (argc < 2) {
    kip_method_usage(stderr);
    return 2;
  }
  const char *cmd = argv[1];
  /* Sub-commands see their own name as argv[0], for provenance lines. */
  if (!strcmp(cmd, "simulate")) {
    argv[1] = (char *)"kip-optimize simulate";
    return kip_simulate_cmd(argc - 1, argv + 1);
  }
  if (!strcmp(cmd, "search")) {
    argv[1] = (char *)"kip-optimize search";
    return kip_search_cmd(argc - 1, argv + 1);
  }
  if (cmd[0] == '-')
    return kip_method_cmd(argc, argv);
  kip_die("kip-optimize",
          kip_error(KIP_EUSAGE,
                    "unknown command '%s' (try 'kip-optimize --help')", cmd));
}

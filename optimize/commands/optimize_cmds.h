#ifndef OPTIMIZE_CMDS_H
#define OPTIMIZE_CMDS_H

#include <stdio.h>

/* Sub-commands of kip-optimize; each returns the process exit code. */
int kip_simulate_cmd(int argc, char **argv);
int kip_search_cmd(int argc, char **argv);
/* kip-optimize --method M ... */
int kip_method_cmd(int argc, char **argv);
void kip_method_usage(FILE *fp);

#endif

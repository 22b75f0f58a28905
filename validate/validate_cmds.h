/* kip-validate's subcommands beside the verification itself. */
#ifndef VALIDATE_CMDS_H
#define VALIDATE_CMDS_H

/* kip-validate torques SERIES -o TORQUES (torques.c): argv[1] is
 * "torques". */
int validate_torques_main(int argc, char **argv);

#endif

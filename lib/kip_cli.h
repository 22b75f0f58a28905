/* kip_cli: what every kipup program does the same way (docs/formats.md §1):
 * --help, --version, -v, progress on stderr when it is a terminal. */
#ifndef KIP_CLI_H
#define KIP_CLI_H

#include "kip_limits.h"
#include "kip_model.h"
#include "kip_sto.h"

#include <stdio.h>

#define KIP_VERSION "0.1"

/* Verbosity: progress is shown when stderr is a terminal or -v was given. */
void kip_cli_set_verbose(int verbose);
int kip_cli_verbose(void);
void kip_progress(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* For programs whose first argument may be --help/-h or --version: prints
 * the usage or "PROG (kipup) VERSION" and returns 1 (exit 0 then), else 0. */
int kip_cli_help_or_version(int argc, char **argv, const char *prog,
                            void (*usage)(FILE *));

/* Parse a comma-separated list of numbers ("0,0.6,1.2"); KIP_EUSAGE with a
 * message naming the option on error. */
int kip_cli_doubles(const char *opt, const char *text, double *out,
                    int cap, int *n);
int kip_cli_double(const char *opt, const char *text, double *out);

/* Model constants and stops from a model (or subject) file and a limits
 * file; I_scale (may be NULL) multiplies I1..I3 first. */
int kip_cli_load_model(const char *model_path, const char *limits_path,
                       const double *I_scale, int use_stops, kip_model *m,
                       kip_limits *lim, kip_links *L);

/* Record the model constants A..R (SI) in a series header. */
int kip_cli_record_consts(kip_sto *s, const kip_consts *c);

/* The command line as one string, for provenance headers. */
const char *kip_cli_command_line(int argc, char **argv);

#endif

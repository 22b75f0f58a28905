/* kip_cli: what every kipup program does the same way (docs/formats.md §1):
 * one option parser with one set of messages, --help, --version, -v,
 * progress on stderr when it is a terminal, the model loaded from its
 * files, the default inputs found. */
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

/* ---- the one command-line convention of every program -------------------
 *
 * Options are "--name VALUE", "--name=VALUE", "-x VALUE" or "-xVALUE";
 * "--" ends them; "-" alone is an operand.  Names must be given whole (no
 * abbreviations, so a new option never changes what an old command line
 * means).  Every program also takes -h/--help, --version and -v/--verbose,
 * which the parser handles itself.  Usage errors are recorded with
 * kip_error(KIP_EUSAGE) as
 *
 *   unknown option '--bogus' (try 'PROG --help')
 *   --x needs a value
 *   --x takes no value
 *   --x 'abc': not a number
 *
 * and the program prints them as "PROG: ..." (kip_die) and exits 2; PROG is
 * the program's name ("kip-optimize simulate" for a subcommand), never the
 * path it was run by. */
typedef struct kip_cli_opt {
  const char *name; /* long name, "--out" */
  char letter;      /* short name, or 0 */
  int has_value;    /* 1 if the option takes a value */
  int id;           /* what kip_cli_next returns for it (>= 0) */
} kip_cli_opt;

enum { KIP_CLI_END = -1, KIP_CLI_OPERAND = -2, KIP_CLI_ERROR = -3 };

typedef struct kip_cli {
  const char *prog;        /* "kip-digitize" or "kip-digitize calibrate" */
  const kip_cli_opt *opts; /* ends with a {NULL} entry */
  void (*usage)(FILE *);   /* --help's text */
  int argc;
  char **argv;
  int next;          /* index of the next argument */
  int operands_only; /* after "--" */
  const char *opt;   /* the option found: its long name */
  const char *value; /* its value, or the operand */
} kip_cli;

/* Parse argv[first..argc-1]. */
void kip_cli_init(kip_cli *c, const char *prog, const kip_cli_opt *opts,
                  void (*usage)(FILE *), int argc, char **argv, int first);

/* The next option's id (with c->opt and, if it takes one, c->value set),
 * KIP_CLI_OPERAND (c->value is the operand), KIP_CLI_END, or KIP_CLI_ERROR
 * (message recorded; the status is KIP_EUSAGE).  --help and --version print
 * to stdout and exit 0; -v turns progress on. */
int kip_cli_next(kip_cli *c);

/* The usage error for an unexpected operand: "unexpected argument 'X'
 * (try 'PROG --help')"; returns KIP_EUSAGE. */
int kip_cli_extra_operand(const kip_cli *c, const char *what);

/* Values of options, checked; KIP_EUSAGE with the message above on error.
 * opt names the option in the message ("--tf"). */
int kip_cli_double(const char *opt, const char *text, double *out);
/* A number > 0. */
int kip_cli_positive(const char *opt, const char *text, double *out);
/* A whole number in [lo, hi]: "--x '0': want a whole number 1-64". */
int kip_cli_long(const char *opt, const char *text, long lo, long hi,
                 long *out);
int kip_cli_int(const char *opt, const char *text, int lo, int hi, int *out);
/* A comma-separated list of numbers ("0,0.6,1.2"), at most cap. */
int kip_cli_doubles(const char *opt, const char *text, double *out, int cap,
                    int *n);
/* One word of a NULL-terminated list: *out is its index; "--x 'abc': one
 * of a, b, c" otherwise. */
int kip_cli_choice(const char *opt, const char *text,
                   const char *const *choices, int *out);

/* Model constants and stops from a model (or subject) file and a limits
 * file; I_scale (may be NULL) multiplies I1..I3 first. */
int kip_cli_load_model(const char *model_path, const char *limits_path,
                       const double *I_scale, int use_stops, kip_model *m,
                       kip_limits *lim, kip_links *L);

/* The path of a default input (the sample subject, the limits, Table 1):
 * "data/NAME" in the working directory, as in a clone of the repository;
 * else the copy `make install` put in PREFIX/share/kipup beside the
 * installed program (found from the program's own path, so an installed
 * tree may be moved); else "data/NAME", which a missing-file message then
 * names. */
const char *kip_cli_data(const char *name);

/* Record the model constants A..R (SI) in a series header. */
int kip_cli_record_consts(kip_sto *s, const kip_consts *c);

/* The command line as one string, for provenance headers (the program by
 * its name, without its directory). */
const char *kip_cli_command_line(int argc, char **argv);

#endif

/* kip_error: the single error convention of kipup.
 *
 * Like GSL, every library function that can fail returns an int status
 * (KIP_OK on success) and leaves a one-line, human-readable message that
 * names the input and what was wrong with it.  Only the command-line
 * programs turn a status into an exit code, so library code never exits. */
#ifndef KIP_ERROR_H
#define KIP_ERROR_H

enum {
  KIP_OK = 0,
  KIP_EINPUT = 1,   /* bad input file or value: exit 1 (docs/formats.md §1) */
  KIP_EUSAGE = 2,   /* bad command line: exit 2 */
  KIP_ENUMERIC = 3, /* an integrator or solver failed: exit 1 */
  KIP_ESYSTEM = 4,  /* I/O or memory failure: exit 1 */
};

/* Record a message (printf-style) and return code, so callers can write
 * `return kip_error(KIP_EINPUT, "%s:%d: ...", path, line);`. */
int kip_error(int code, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

/* The message of the most recent kip_error() call ("" if none). */
const char *kip_error_message(void);

/* The exit code docs/formats.md §1 gives a status. */
int kip_exit_code(int status);

/* For programs: print "prog: message" to stderr and exit with the code for
 * status.  Never returns. */
_Noreturn void kip_die(const char *prog, int status);

#endif

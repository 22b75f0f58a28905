/* kip_sto: series files in OpenSim Storage (.sto) format (docs/formats.md
 * §3).
 *
 * The reader is strict on purpose: a series that is silently misread turns
 * into plausible nonsense three stages later, so every departure from the
 * format is an error naming the file and line. */
#ifndef KIP_STO_H
#define KIP_STO_H

#include "kip_outfile.h"

#include <stddef.h>
#include <stdio.h>

typedef struct kip_sto {
  char *name;      /* first line of the file */
  size_t nrows;    /* data rows */
  size_t ncols;    /* columns including time */
  char **colnames; /* ncols names; colnames[0] is "time" */
  double *data;    /* row-major, nrows * ncols; angles in radians */
  size_t nmeta;    /* header key=value pairs other than the format keys */
  char **meta_keys;
  char **meta_vals;
  size_t cap_rows; /* allocated rows */
  /* A header line that could not be stored (out of memory): kip_sto_write
   * refuses the series then, so a caller that records many provenance
   * lines need not check each one, and no output lacks one silently. */
  int meta_lost;
} kip_sto;

/* A new, empty series with the given columns (names[0] must be "time"). */
int kip_sto_init(kip_sto *s, const char *name, size_t ncols,
                 const char *const *names);
void kip_sto_free(kip_sto *s);

int kip_sto_append_row(kip_sto *s, const double *row);

/* Set a metadata key (replacing an earlier value); printf-style value. */
int kip_sto_set_meta(kip_sto *s, const char *key, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));
/* NULL when absent. */
const char *kip_sto_meta(const kip_sto *s, const char *key);

/* Column index by name, or -1. */
int kip_sto_col(const kip_sto *s, const char *name);

static inline double kip_sto_at(const kip_sto *s, size_t row, size_t col) {
  return s->data[row * s->ncols + col];
}

/* Read path.  Angles given with inDegrees=yes are converted to radians: the
 * columns whose names start with phi, theta or psi (values, rates,
 * accelerations and their sd).  Errors: "path:line: what" (KIP_EINPUT). */
int kip_sto_read(const char *path, kip_sto *s);
/* The same from an open stream (name is used in messages); the fuzz target
 * reads from memory through it. */
int kip_sto_read_stream(FILE *fp, const char *name, kip_sto *s);

/* A cell as the reader reads it: strtod's value, bit for bit, where the
 * whole cell is a number (0; it may be nan), else -1, or -2 for an
 * infinite value (refused). */
int kip_sto_parse_number(const char *c, double *out);

/* A cell as the writer writes it: printf's %.10g ("nan" for NaN). */
void kip_sto_format_number(double x, char buf[32]);

/* Write atomically (temporary file + rename), inDegrees=no. */
int kip_sto_write(const char *path, const kip_sto *s);
/* The same into out (opened by kip_outfile_open), finished but not put in
 * place: for a series that commits together with other outputs
 * (kip_outfile_publish). */
int kip_sto_write_unpublished(const kip_sto *s, kip_outfile *out,
                              kip_outfile_ready *r);

#endif

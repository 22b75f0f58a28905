#include "kip_cli.h"

#include "kip_error.h"
#include "kip_links_io.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

static int verbose = -1;

void kip_cli_set_verbose(int v) {
  verbose = v;
}

int kip_cli_verbose(void) {
  if (verbose < 0)
    verbose = isatty(STDERR_FILENO);
  return verbose;
}

void kip_progress(const char *fmt, ...) {
  if (!kip_cli_verbose())
    return;
  va_list ap;
  va_start(ap, fmt);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputc('\n', stderr);
}

int kip_cli_double(const char *opt, const char *text, double *out) {
  char *end;
  errno = 0;
  double x = strtod(text, &end);
  if (end == text || *end || errno || !isfinite(x))
    return kip_error(KIP_EUSAGE, "%s '%s': not a number", opt, text);
  *out = x;
  return KIP_OK;
}

int kip_cli_positive(const char *opt, const char *text, double *out) {
  int st = kip_cli_double(opt, text, out);
  if (!st && !(*out > 0))
    st = kip_error(KIP_EUSAGE, "%s '%s': must be positive", opt, text);
  return st;
}

int kip_cli_long(const char *opt, const char *text, long lo, long hi,
                 long *out) {
  double x = 0; /* set when st is KIP_OK; -O3 cannot tell */
  int st = kip_cli_double(opt, text, &x);
  if (st)
    return st;
  if (x != floor(x) || x < (double)lo || x > (double)hi)
    return kip_error(KIP_EUSAGE, "%s '%s': want a whole number %ld-%ld", opt,
                     text, lo, hi);
  *out = (long)x;
  return KIP_OK;
}

int kip_cli_int(const char *opt, const char *text, int lo, int hi, int *out) {
  long v = 0;
  int st = kip_cli_long(opt, text, lo, hi, &v);
  if (!st)
    *out = (int)v;
  return st;
}

int kip_cli_doubles(const char *opt, const char *text, double *out, int cap,
                    int *n) {
  char buf[4096];
  if (strlen(text) >= sizeof buf)
    return kip_error(KIP_EUSAGE, "%s: list too long", opt);
  strcpy(buf, text);
  *n = 0;
  char *save = NULL;
  for (char *tok = strtok_r(buf, ",", &save); tok;
       tok = strtok_r(NULL, ",", &save)) {
    if (*n == cap)
      return kip_error(KIP_EUSAGE, "%s: more than %d values", opt, cap);
    int st = kip_cli_double(opt, tok, &out[*n]);
    if (st)
      return st;
    (*n)++;
  }
  if (*n == 0)
    return kip_error(KIP_EUSAGE, "%s: empty list", opt);
  return KIP_OK;
}

int kip_cli_choice(const char *opt, const char *text,
                   const char *const *choices, int *out) {
  char list[256];
  size_t used = 0;
  list[0] = '\0';
  for (int k = 0; choices[k]; k++) {
    if (!strcmp(text, choices[k])) {
      *out = k;
      return KIP_OK;
    }
    used += (size_t)snprintf(list + used, sizeof list - used, "%s%s",
                             k ? ", " : "", choices[k]);
    if (used >= sizeof list)
      used = sizeof list - 1;
  }
  return kip_error(KIP_EUSAGE, "%s '%s': one of %s", opt, text, list);
}

/* ---- the option parser --------------------------------------------------- */

void kip_cli_init(kip_cli *c, const char *prog, const kip_cli_opt *opts,
                  void (*usage)(FILE *), int argc, char **argv, int first) {
  *c = (kip_cli){.prog = prog,
                 .opts = opts,
                 .usage = usage,
                 .argc = argc,
                 .argv = argv,
                 .next = first};
}

/* The options every program takes, handled here. */
enum { COMMON_HELP = -100, COMMON_VERSION, COMMON_VERBOSE };
static const kip_cli_opt common_opts[] = {{"--help", 'h', 0, COMMON_HELP},
                                          {"--version", 0, 0, COMMON_VERSION},
                                          {"--verbose", 'v', 0, COMMON_VERBOSE},
                                          {NULL, 0, 0, 0}};

static const kip_cli_opt *find_long(const kip_cli_opt *t, const char *name,
                                    size_t len) {
  for (; t->name; t++)
    if (strlen(t->name + 2) == len && !strncmp(t->name + 2, name, len))
      return t;
  return NULL;
}

static const kip_cli_opt *find_short(const kip_cli_opt *t, char letter) {
  for (; t->name; t++)
    if (t->letter && t->letter == letter)
      return t;
  return NULL;
}

static int unknown(const kip_cli *c, const char *arg) {
  kip_error(KIP_EUSAGE, "unknown option '%s' (try '%s --help')", arg, c->prog);
  return KIP_CLI_ERROR;
}

/* "kip-optimize simulate" is kip-optimize's. */
static void print_version(const char *prog) {
  size_t n = strcspn(prog, " ");
  printf("%.*s (kipup) %s\n", (int)n, prog, KIP_VERSION);
}

static int common(kip_cli *c, int id) {
  switch (id) {
  case COMMON_HELP: c->usage(stdout); exit(0);
  case COMMON_VERSION: print_version(c->prog); exit(0);
  default: kip_cli_set_verbose(1); return kip_cli_next(c);
  }
}

/* A long option, "--name" or "--name=value". */
static int long_option(kip_cli *c, const char *arg) {
  const char *name = arg + 2, *eq = strchr(name, '=');
  size_t len = eq ? (size_t)(eq - name) : strlen(name);
  const kip_cli_opt *o = find_long(c->opts, name, len);
  if (!o)
    o = find_long(common_opts, name, len);
  if (!o)
    return unknown(c, arg);
  c->opt = o->name;
  if (!o->has_value) {
    if (eq) {
      kip_error(KIP_EUSAGE, "%s takes no value", c->opt);
      return KIP_CLI_ERROR;
    }
    return o->id < 0 ? common(c, o->id) : o->id;
  }
  if (eq)
    c->value = eq + 1;
  else if (c->next < c->argc)
    c->value = c->argv[c->next++];
  else {
    kip_error(KIP_EUSAGE, "%s needs a value", c->opt);
    return KIP_CLI_ERROR;
  }
  return o->id;
}

/* A short option, "-x", "-x value" or "-xvalue". */
static int short_option(kip_cli *c, const char *arg) {
  const kip_cli_opt *o = find_short(c->opts, arg[1]);
  if (!o)
    o = find_short(common_opts, arg[1]);
  if (!o || (!o->has_value && arg[2]))
    return unknown(c, arg);
  c->opt = o->name;
  if (!o->has_value)
    return o->id < 0 ? common(c, o->id) : o->id;
  if (arg[2])
    c->value = arg + 2;
  else if (c->next < c->argc)
    c->value = c->argv[c->next++];
  else {
    kip_error(KIP_EUSAGE, "-%c needs a value", arg[1]);
    return KIP_CLI_ERROR;
  }
  return o->id;
}

int kip_cli_next(kip_cli *c) {
  c->opt = NULL;
  c->value = NULL;
  if (c->next >= c->argc)
    return KIP_CLI_END;
  const char *arg = c->argv[c->next++];
  if (c->operands_only || arg[0] != '-' || !arg[1]) {
    c->value = arg;
    return KIP_CLI_OPERAND;
  }
  if (!strcmp(arg, "--")) {
    c->operands_only = 1;
    return kip_cli_next(c);
  }
  return arg[1] == '-' ? long_option(c, arg) : short_option(c, arg);
}

int kip_cli_extra_operand(const kip_cli *c, const char *what) {
  return kip_error(KIP_EUSAGE, "unexpected argument '%s' (try '%s --help')",
                   what, c->prog);
}

int kip_cli_load_model(const char *model_path, const char *limits_path,
                       const double *I_scale, int use_stops, kip_model *m,
                       kip_limits *lim, kip_links *L) {
  int st = kip_links_load(model_path, L);
  if (!st && limits_path)
    st = kip_limits_read(limits_path, lim);
  if (st)
    return st;
  if (I_scale) {
    L->I1 *= I_scale[0];
    L->I2 *= I_scale[1];
    L->I3 *= I_scale[2];
  }
  memset(m, 0, sizeof *m);
  kip_consts_from_links(L, &m->c);
  if (limits_path)
    m->stops = lim->stops;
  m->use_stops = use_stops && limits_path;
  return KIP_OK;
}

/* PREFIX/bin/PROG -> PREFIX/share/kipup/NAME, if that file exists. */
static int installed_copy(const char *name, char *out, size_t cap) {
  char exe[4096];
  ssize_t n = readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n <= 0)
    return 0;
  exe[n] = '\0';
  char *slash = strrchr(exe, '/');
  if (!slash)
    return 0;
  *slash = '\0';
  if (snprintf(out, cap, "%s/../share/kipup/%s", exe, name) >= (int)cap)
    return 0;
  return access(out, R_OK) == 0;
}

const char *kip_cli_data(const char *name) {
  enum { SLOTS = 16 };
  static struct { char name[64], path[4200]; } found[SLOTS];
  static int nfound;
  for (int k = 0; k < nfound; k++)
    if (!strcmp(found[k].name, name))
      return found[k].path;
  if (nfound == SLOTS || strlen(name) >= sizeof found[0].name)
    return name; /* not reached by the programs' few defaults */
  char *path = found[nfound].path;
  snprintf(found[nfound].name, sizeof found[0].name, "%s", name);
  snprintf(path, sizeof found[0].path, "data/%s", name);
  if (access(path, F_OK) != 0 &&
      !installed_copy(name, path, sizeof found[0].path))
    snprintf(path, sizeof found[0].path, "data/%s", name);
  return found[nfound++].path;
}

int kip_cli_record_consts(kip_sto *s, const kip_consts *c) {
  const double v[] = {c->A, c->B, c->C, c->D, c->E, c->F,
                      c->J, c->M, c->N, c->V, c->W, c->R};
  const char *names = "ABCDEFJMNVWR";
  int st = KIP_OK;
  for (int k = 0; k < 12 && !st; k++) {
    char key[2] = {names[k], 0};
    st = kip_sto_set_meta(s, key, "%.10g", v[k]);
  }
  return st;
}

/* The program by its name, not the path it was run by (build/rel/bin/...),
 * so that a provenance line reads the same wherever the program lives. */
const char *kip_cli_command_line(int argc, char **argv) {
  static char buf[2048];
  size_t n = 0;
  buf[0] = '\0';
  for (int i = 0; i < argc && n + 2 < sizeof buf; i++) {
    const char *a = argv[i], *slash = i ? NULL : strrchr(a, '/');
    n += (size_t)snprintf(buf + n, sizeof buf - n, "%s%s", i ? " " : "",
                          slash ? slash + 1 : a);
  }
  return buf;
}

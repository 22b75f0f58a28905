/* kip-optimize --method direct from several starts (the kip-up's NLP has
 * many local minima within a few per cent of each other, so the answer is
 * the best of several, and the output says how they were spread).
 *
 * The starts: each --guess ("collocation" is collocation's own guess, the
 * default), and with --starts N as many more as make N: collocation's
 * guess stretched to other final times, and the motions of bang-bang
 * torque programs (the coarse family of kip-optimize search, at points
 * spread over it).  Each start is solved and certified by
 * direct_from_start in a process of its own, as many at once as there are
 * CPUs (or --threads), one thread each (the last ones running take the
 * cores the finished ones leave, direct_par_lend): IPOPT and MUMPS are not
 * made to share a process, and a start's answer cannot depend on the
 * others' or on the order they finish in.  A child hands its result back
 * in a file of raw values (bit for bit what it computed).  The output is
 * the converged start with the smallest t_f; the header has every start's
 * outcome, the distribution (best, median, worst, how many converged, how
 * many found the best), and the history runs on across the starts in their
 * order.  When none converges, the failed start with the smallest terminal
 * error is kept as the best iterate. */
#include "direct_starts.h"

#include "direct_par.h"

#include "kip_cli.h"
#include "kip_error.h"
#include "kip_outfile.h"
#include "kip_simulate.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <unistd.h>

/* Two converged starts found the same minimum when their t_f agree to
 * this (relative): the solves' own tolerance on t_f is far tighter. */
#define SAME_MINIMUM 1e-4

typedef struct start_outcome {
  char name[600];
  int status; /* KIP_OK: converged and certified */
  double tf, terminal_error;
  double H_tf; /* its H(t_f) check (NAN where the method has none) */
  char why[480];
} start_outcome;

/* What a child hands back: the fixed part, then the arrays. */
typedef struct child_result {
  int status, has_switching, converged, iterations, has_sens;
  size_t n, hist_n;
  double tf, terminal_error;
  char why[480];
} child_result;

/* ---- the starts ---------------------------------------------------------- */

typedef struct start {
  char name[600];  /* as the header lists it */
  char file[1024]; /* a guess file, or "" for collocation's guess */
  double tf;       /* collocation's guess: its final time (0: default) */
} start;

static const char *start_file(const char *name) {
  return strcmp(name, DIRECT_START_COLLOCATION) ? name : NULL;
}

/* The bang-bang program at point q of the coarse family (shoulder at level
 * a until ts, then its upper limit; hip upper until th1, level b until th2,
 * then lower), simulated on the problem's own model to t_end: a guess
 * file. */
static int program_guess(const ocp *p, const double q[5], double t_end,
                         const char *path) {
  kip_program pr;
  memset(&pr, 0, sizeof pr);
  pr.npieces[0] = 2;
  pr.level[0][0] = q[0], pr.start[0][1] = q[1], pr.level[0][1] = 1;
  pr.npieces[1] = 3;
  pr.level[1][0] = 1, pr.start[1][1] = q[2], pr.level[1][1] = q[3];
  pr.start[1][2] = q[4], pr.level[1][2] = 0;
  kip_sim_opts so = {t_end, 0.002, 1e-8, 1e-8};
  kip_performer pf = {{1, 1, 1}, 0, 0, 0, 0, 1};
  kip_sto s;
  int st = kip_simulate(&p->model, &p->limits, &pr, p->x0, &so, &pf, &s);
  if (!st)
    st = kip_sto_write(path, &s);
  kip_sto_free(&s);
  return st;
}

/* --starts N: after the user's, collocation's guess at other final times,
 * then programs spread over the coarse family; deterministic, so the same
 * N gives the same starts. */
static int generate_starts(const ocp *p, int want, const char *dir, start *s,
                           int *n) {
  if (strlen(dir) > 900)
    return kip_error(KIP_ESYSTEM,
                     "%.40s...: a working directory's name too "
                     "long",
                     dir);
  static const double tfs[] = {1.8, 2.0, 2.4, 2.6, 2.8};
  for (size_t k = 0; k < sizeof tfs / sizeof tfs[0] && *n < want; k++) {
    snprintf(s[*n].name, sizeof s[*n].name, "collocation at %.1f s", tfs[k]);
    s[*n].file[0] = '\0';
    s[*n].tf = tfs[k];
    (*n)++;
  }
  static const double a[] = {0.2, 0.8}, ts[] = {0.5, 1.0}, b[] = {0.3, 0.7},
                      th2[] = {1.1, 1.5};
  for (int k = 0; k < 16 && *n < want; k++) {
    double q[5] = {a[k & 1], ts[(k >> 1) & 1], 0.1, b[(k >> 2) & 1],
                   th2[(k >> 3) & 1]};
    snprintf(s[*n].name, sizeof s[*n].name,
             "program a %.1f ts %.1f b %.1f th2 %.1f", q[0], q[1], q[3], q[4]);
    snprintf(s[*n].file, sizeof s[*n].file, "%s/program%d.sto", dir, k);
    s[*n].tf = 0;
    int st = program_guess(p, q, 2.2, s[*n].file);
    if (st)
      return st;
    (*n)++;
  }
  return KIP_OK;
}

/* ---- a start in a child process ------------------------------------------ */

static int write_all(FILE *fp, const void *v, size_t size, size_t n) {
  return n == 0 || fwrite(v, size, n, fp) == n;
}

static int read_all(FILE *fp, void *v, size_t size, size_t n) {
  return n == 0 || fread(v, size, n, fp) == n;
}

/* IPOPT iterations per mesh for each of several starts, unless
 * --max-iter says otherwise.  A start that converges does so in well under
 * this: the 16-start search's converging starts took 56-176 on their first
 * collocation mesh, the demo's two file starts 69 and 84, and fewer on
 * every later one.  The ones that do not wander to the limit: with 3000
 * they were most of a search's time (about five times the search's time
 * with 3000 as with 600), and from 600 to 300 the search went from 39 s to
 * 37 s, each time with the same 10 of 16 converged and the same best
 * (tests/bench_direct.sh times the search). */
#define DIRECT_START_MAX_ITER 300
/* ... and per shooting mesh, where a start that converges needs well
 * under a hundred Newton steps (the 16-start search's: 21-72 on the fine
 * mesh, the dearest) ... */
#define DIRECT_START_SHOOT_MAX_ITER 200
/* ... and fewer on the first, started from the collocation's optimum on
 * the same nodes: there the converging starts took 19-32, and the two
 * that did not converge wandered for all 200 at a t_f 9 % above the
 * others', a quarter of the search's time. */
#define DIRECT_START_SHOOT_FIRST_MAX_ITER 80

/* The child: solve, then hand everything back in path; its exit status
 * says only whether the file is whole. */
static _Noreturn void run_child(const ocp *p, const method_opts *o,
                                const start *s, const char *path,
                                const volatile int *running, int jobs) {
  if (running)
    direct_par_lend(running, jobs);
  method_opts one = *o;
  if (one.max_iter <= 0) {
    one.max_iter = DIRECT_START_MAX_ITER;
    one.shoot_max_iter = DIRECT_START_SHOOT_MAX_ITER;
    one.shoot_first_max_iter = DIRECT_START_SHOOT_FIRST_MAX_ITER;
  }
  one.guess = s->file[0] ? s->file : NULL;
  one.tf = s->tf > 0 ? s->tf : o->tf;
  one.nstarts = 0;
  one.threads = 1;
  one.verbose = 0;
  kip_cli_set_verbose(0);
  static ocp_sens sens;
  sens.n = 0;
  one.sens = &sens;
  ocp_solution sol = {0};
  ocp_history hist = {0};
  static ocp_notes notes;
  memset(&notes, 0, sizeof notes);
  int st = direct_from_start(p, &one, &sol, &hist, &notes);
  child_result r = {.status = st,
                    .has_switching = sol.switching != NULL,
                    .converged = sol.converged,
                    .iterations = sol.iterations,
                    .has_sens = sens.n > 0,
                    .n = sol.n,
                    .hist_n = hist.n,
                    .tf = sol.tf,
                    .terminal_error = sol.terminal_error};
  snprintf(r.why, sizeof r.why, "%s", st ? kip_error_message() : "");
  FILE *fp = fopen(path, "wb");
  int ok =
      fp && write_all(fp, &r, sizeof r, 1) &&
      write_all(fp, sol.t, sizeof *sol.t, sol.n) &&
      write_all(fp, sol.x, sizeof *sol.x, sol.n * p->nx) &&
      write_all(fp, sol.u, sizeof *sol.u, sol.n * p->nu) &&
      (!r.has_switching ||
       write_all(fp, sol.switching, sizeof *sol.switching, sol.n * p->nu)) &&
      write_all(fp, hist.rows, sizeof *hist.rows, hist.n * 6) &&
      write_all(fp, &notes, sizeof notes, 1) &&
      (!r.has_sens || write_all(fp, &sens, sizeof sens, 1));
  if (fp && fclose(fp))
    ok = 0;
  _exit(ok ? 0 : 1);
}

/* The parent reads a child's file back: the solution, its notes, its
 * history rows (appended to hist), its sensitivities. */
static int read_child(const ocp *p, const char *path, child_result *r,
                      ocp_solution *sol, ocp_notes *notes, ocp_history *hist,
                      ocp_sens *sens) {
  FILE *fp = fopen(path, "rb");
  int ok = fp && read_all(fp, r, sizeof *r, 1);
  int st = KIP_OK;
  if (ok && r->n) {
    st = ocp_solution_alloc(sol, p, r->n, r->has_switching);
    ok = !st && read_all(fp, sol->t, sizeof *sol->t, r->n) &&
         read_all(fp, sol->x, sizeof *sol->x, r->n * p->nx) &&
         read_all(fp, sol->u, sizeof *sol->u, r->n * p->nu) &&
         (!r->has_switching ||
          read_all(fp, sol->switching, sizeof *sol->switching, r->n * p->nu));
    sol->tf = r->tf;
    sol->terminal_error = r->terminal_error;
    sol->iterations = r->iterations;
    sol->converged = r->converged;
  }
  double row[6];
  for (size_t k = 0; ok && k < r->hist_n; k++)
    if ((ok = read_all(fp, row, sizeof row, 1)))
      st = ocp_history_add(hist, (int)row[0], row[1], row[2], row[3], row[4],
                           row[5]);
  ok = ok && read_all(fp, notes, sizeof *notes, 1) &&
       (!r->has_sens || read_all(fp, sens, sizeof *sens, 1));
  if (fp)
    fclose(fp);
  if (!st && !ok)
    st = kip_error(KIP_ESYSTEM, "a start's result could not be read back");
  return st;
}

/* ---- the header ---------------------------------------------------------- */

/* The number a note begins with (NAN when there is no such note). */
static double note_number(const ocp_notes *notes, const char *key) {
  for (int k = 0; k < notes->n; k++)
    if (!strcmp(notes->key[k], key))
      return atof(notes->value[k]);
  return NAN;
}

static int cmp_double(const void *a, const void *b) {
  double x = *(const double *)a, y = *(const double *)b;
  return (x > y) - (x < y);
}

static void note_distribution(ocp_notes *notes, const start_outcome *s, int n,
                              int best) {
  double tf[DIRECT_MAX_STARTS];
  int nconv = 0, found = 0;
  for (int k = 0; k < n; k++)
    if (s[k].status == KIP_OK)
      tf[nconv++] = s[k].tf;
  qsort(tf, (size_t)nconv, sizeof *tf, cmp_double);
  for (int k = 0; best >= 0 && k < n; k++)
    found += s[k].status == KIP_OK &&
             fabs(s[k].tf - s[best].tf) <= SAME_MINIMUM * s[best].tf;
  if (nconv)
    ocp_note(notes, "starts_spread",
             "%d of %d starts converged; t_f best %.6f s, median %.6f s, "
             "worst %.6f s (%.2f %% apart); %d of them found the best "
             "(within %.0e)",
             nconv, n, tf[0],
             nconv % 2 ? tf[nconv / 2]
                       : 0.5 * (tf[nconv / 2 - 1] + tf[nconv / 2]),
             tf[nconv - 1], 100 * (tf[nconv - 1] - tf[0]) / tf[0], found,
             SAME_MINIMUM);
  else
    ocp_note(notes, "starts_spread", "0 of %d starts converged", n);
}

/* Why a start failed, short enough for sixteen of them on one header
 * line: the child's message without the "direct: " and "IPOPT: " it
 * begins with, and up to the first " (" or ";". */
static void short_why(const char *why, char *out, size_t size) {
  static const char *const lead[] = {"direct: ", "IPOPT: "};
  for (size_t k = 0; k < sizeof lead / sizeof lead[0]; k++)
    if (!strncmp(why, lead[k], strlen(lead[k])))
      why += strlen(lead[k]);
  size_t len = strcspn(why, ";(");
  while (len > 0 && why[len - 1] == ' ')
    len--;
  snprintf(out, size, "%.*s", (int)(len < 70 ? len : 70), why);
}

static void note_starts(ocp_notes *notes, const start_outcome *s, int n,
                        int best) {
  char buf[sizeof notes->value[0]] = "", entry[720], why[80];
  size_t len = 0;
  for (int k = 0; k < n; k++) {
    if (s[k].status == KIP_OK)
      snprintf(entry, sizeof entry, "%s%.600s: %.6f s (H(t_f) %.2g%s)",
               k ? "; " : "", s[k].name, s[k].tf, s[k].H_tf,
               k == best ? ", best" : "");
    else {
      short_why(s[k].why, why, sizeof why);
      snprintf(entry, sizeof entry, "%s%.600s: not converged (%s)",
               k ? "; " : "", s[k].name, why);
    }
    /* the rest counted rather than cut off mid-word */
    if (len + strlen(entry) + 40 >= sizeof buf) {
      snprintf(buf + len, sizeof buf - len, "; and %d more starts", n - k);
      break;
    }
    len += (size_t)snprintf(buf + len, sizeof buf - len, "%s", entry);
  }
  ocp_note(notes, "starts", "%s", buf);
  note_distribution(notes, s, n, best);
  if (best >= 0)
    ocp_note(notes, "local_minimum",
             "the best of %d starts' local minima (from %s); the problem has "
             "others, see starts",
             n, s[best].name);
}

/* ---- the driver ---------------------------------------------------------- */

/* Every start file is read first: a bad one is refused before minutes go
 * into the others. */
static int check_start_files(const ocp *p, const method_opts *o) {
  for (int k = 0; k < o->nstarts; k++) {
    ocp_guess g;
    const char *f = start_file(o->starts[k]);
    if (!f)
      continue;
    if (strcmp(p->name, "kipup"))
      return kip_error(KIP_EUSAGE, "--guess is for the kip-up");
    int st = ocp_guess_open(p, f, &g);
    if (st)
      return st;
    ocp_guess_close(&g);
  }
  return KIP_OK;
}

static int parallel_jobs(const method_opts *o, int n) {
  long cpus = o->threads > 0 ? o->threads : sysconf(_SC_NPROCESSORS_ONLN);
  return (int)(cpus < 1 ? 1 : cpus > n ? n : cpus);
}

/* How many starts are running, in memory the children see (NULL when it
 * cannot be had: then no child borrows a core). */
static volatile int *shared_counter(void) {
  void *m = mmap(NULL, sizeof(int), PROT_READ | PROT_WRITE,
                 MAP_SHARED | MAP_ANONYMOUS, -1, 0);
  return m == MAP_FAILED ? NULL : m;
}

/* Run every start, jobs at a time; result k in dir/start<k>.bin.  The
 * shared count of running starts lets the last ones borrow the cores that
 * finished starts leave (direct_par_lend): a start that ends hands its
 * count to the next, so that only the search's tail lends. */
static int run_starts(const ocp *p, const method_opts *o, const start *s, int n,
                      const char *dir) {
  int jobs = parallel_jobs(o, n), running = 0, next = 0, st = KIP_OK;
  volatile int *counted = shared_counter();
  pid_t pid[DIRECT_MAX_STARTS];
  while (next < n || running) {
    while (!st && next < n && running < jobs) {
      char path[700];
      snprintf(path, sizeof path, "%s/start%d.bin", dir, next);
      kip_progress("direct: start %d of %d: %s", next + 1, n, s[next].name);
      fflush(NULL);
      if (counted && running >= *counted)
        __atomic_add_fetch(counted, 1, __ATOMIC_RELAXED);
      pid_t c = fork();
      if (c < 0) {
        st = kip_error(KIP_ESYSTEM, "cannot start a process for a start");
        break;
      }
      if (c == 0)
        run_child(p, o, &s[next], path, counted, jobs);
      pid[next++] = c;
      running++;
    }
    if (!running)
      break;
    int status;
    pid_t done = wait(&status);
    if (done < 0)
      break;
    running--;
    if (counted && (st || next == n))
      __atomic_sub_fetch(counted, 1, __ATOMIC_RELAXED);
    for (int k = 0; k < next; k++)
      if (pid[k] == done && !(WIFEXITED(status) && !WEXITSTATUS(status)))
        st = st ? st
                : kip_error(KIP_ESYSTEM, "start %s: its process failed",
                            s[k].name);
  }
  if (counted)
    munmap((void *)counted, sizeof(int));
  return st;
}

/* The starts of o: the --guess list, then the generated ones. */
static int list_starts(const ocp *p, const method_opts *o, const char *dir,
                       start *s, int *n) {
  *n = 0;
  for (int k = 0; k < o->nstarts; k++, (*n)++) {
    snprintf(s[*n].name, sizeof s[*n].name, "%.500s", o->starts[k]);
    snprintf(s[*n].file, sizeof s[*n].file, "%.1000s",
             start_file(o->starts[k]) ? o->starts[k] : "");
    s[*n].tf = 0;
  }
  if (!*n && o->nauto) { /* collocation's guess first, as the default */
    snprintf(s[0].name, sizeof s[0].name, "%s", DIRECT_START_COLLOCATION);
    s[0].file[0] = '\0';
    s[0].tf = 0;
    *n = 1;
  }
  if (o->nauto > *n && strcmp(p->name, "kipup"))
    return kip_error(KIP_EUSAGE, "--starts is for the kip-up");
  return generate_starts(p, o->nauto, dir, s, n);
}

/* Gather the children's results: the best (or the fallback) into sol,
 * notes and *o->sens; every start's outcome into out. */
static int gather(const ocp *p, const method_opts *o, const start *s, int n,
                  const char *dir, ocp_solution *sol, ocp_history *hist,
                  ocp_notes *notes, start_outcome *out, int *best) {
  static ocp_notes run_notes;
  static ocp_sens run_sens;
  int fallback = -1, iters = 0, st = KIP_OK;
  *best = -1;
  for (int k = 0; k < n && !st; k++) {
    char path[700];
    snprintf(path, sizeof path, "%s/start%d.bin", dir, k);
    child_result r;
    ocp_solution run = {0};
    size_t h0 = hist->n;
    memset(&run_notes, 0, sizeof run_notes);
    run_sens.n = 0;
    st = read_child(p, path, &r, &run, &run_notes, hist, &run_sens);
    for (size_t q = h0; q < hist->n; q++)
      hist->rows[q * 6] += iters;
    iters += r.iterations;
    start_outcome *so = &out[k];
    snprintf(so->name, sizeof so->name, "%.500s", s[k].name);
    so->status = st ? st : r.status;
    so->tf = run.n ? run.tf : NAN;
    so->terminal_error = run.n ? run.terminal_error : INFINITY;
    so->H_tf = note_number(&run_notes, "H_tf");
    snprintf(so->why, sizeof so->why, "%s", r.why);
    int better = !so->status
                     ? *best < 0 || run.tf < out[*best].tf
                     : *best < 0 && run.n &&
                           (fallback < 0 ||
                            run.terminal_error < out[fallback].terminal_error);
    if (better) {
      ocp_solution tmp = *sol;
      *sol = run;
      run = tmp;
      *notes = run_notes;
      if (o->sens)
        *o->sens = run_sens;
      if (!so->status)
        *best = k, fallback = -1;
      else
        fallback = k;
    }
    ocp_solution_free(&run);
  }
  sol->iterations = iters;
  return st;
}

static void remove_dir(const char *dir, int n) {
  char path[700];
  for (int k = 0; k < n; k++) {
    snprintf(path, sizeof path, "%s/start%d.bin", dir, k);
    unlink(path);
  }
  for (int k = 0; k < 16; k++) {
    snprintf(path, sizeof path, "%s/program%d.sto", dir, k);
    unlink(path);
  }
  rmdir(dir);
  kip_outfile_forget(dir);
}

int method_direct(const ocp *p, const method_opts *o, ocp_solution *sol,
                  ocp_history *hist, ocp_notes *notes) {
  if (o->nstarts <= 1 && o->nauto <= 1) {
    method_opts one = *o;
    one.guess = o->nstarts ? start_file(o->starts[0]) : NULL;
    return direct_from_start(p, &one, sol, hist, notes);
  }
  if (o->nstarts > DIRECT_MAX_STARTS || o->nauto > DIRECT_MAX_STARTS)
    return kip_error(KIP_EUSAGE, "at most %d starts", DIRECT_MAX_STARTS);
  int st = check_start_files(p, o);
  if (st)
    return st;
  const char *tmp = getenv("TMPDIR");
  char dir[600];
  snprintf(dir, sizeof dir, "%.500s/kip-starts.XXXXXX",
           tmp && *tmp ? tmp : "/tmp");
  if (!mkdtemp(dir))
    return kip_error(KIP_ESYSTEM, "%s: cannot create a working directory", dir);
  kip_outfile_track(dir, 1); /* a signal removes it */
  static start s[DIRECT_MAX_STARTS];
  static start_outcome out[DIRECT_MAX_STARTS];
  int n = 0, best = -1;
  st = list_starts(p, o, dir, s, &n);
  if (!st)
    st = run_starts(p, o, s, n, dir);
  if (!st)
    st = gather(p, o, s, n, dir, sol, hist, notes, out, &best);
  remove_dir(dir, n);
  if (st)
    return st;
  for (int k = 0; k < n; k++)
    if (out[k].status == KIP_EUSAGE || out[k].status == KIP_EINPUT)
      return kip_error(out[k].status, "%s: %s", out[k].name, out[k].why);
  note_starts(notes, out, n, best);
  if (best < 0) {
    char last[700] = "";
    for (int k = 0; k < n; k++)
      snprintf(last, sizeof last, "%.200s: %.480s", out[k].name, out[k].why);
    return kip_error(KIP_ENUMERIC, "no start converged (last: %s)", last);
  }
  return KIP_OK;
}

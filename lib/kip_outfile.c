#define _POSIX_C_SOURCE 200809L
#include "kip_outfile.h"

#include "kip_error.h"

#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

/* Temporaries still open, so that SIGINT/SIGTERM/SIGHUP can remove them
 * before the process dies.  A stage holds at most a few outputs at once.
 * The handler reads these arrays, so a slot's flag is set before its path
 * is published, and signals are blocked while a slot changes hands. */
#define KIP_MAX_PENDING 64 /* a report: its PDF and a PNG per figure */
static char *volatile pending[KIP_MAX_PENDING];
static volatile sig_atomic_t pending_dir[KIP_MAX_PENDING]; /* 1: directory */
static volatile sig_atomic_t pending_own[KIP_MAX_PENDING]; /* 1: strdup'ed */
static int handlers_installed;
static const int kip_signals[] = {SIGINT, SIGTERM, SIGHUP};

/* A directory's files, then the directory, with system calls only
 * (opendir/readdir may allocate, which a signal handler must not). */
static void remove_dir_in_handler(const char *dir) {
  int fd = open(dir, O_RDONLY | O_DIRECTORY);
  if (fd >= 0) {
    char buf[4096];
    long n;
    while ((n = syscall(SYS_getdents64, fd, buf, sizeof buf)) > 0)
      for (long off = 0; off < n;) {
        struct dirent64_raw {
          unsigned long long ino;
          long long off;
          unsigned short reclen;
          unsigned char type;
          char name[];
        } *d = (struct dirent64_raw *)(buf + off);
        const char *nm = d->name;
        if (!(nm[0] == '.' && (!nm[1] || (nm[1] == '.' && !nm[2]))))
          unlinkat(fd, nm, 0);
        off += d->reclen;
      }
    close(fd);
  }
  rmdir(dir);
}

static void remove_pending_and_reraise(int sig) {
  for (int i = 0; i < KIP_MAX_PENDING; i++) {
    char *p = pending[i];
    if (!p)
      continue;
    if (pending_dir[i])
      remove_dir_in_handler(p);
    else
      unlink(p); /* async-signal-safe */
  }
  signal(sig, SIG_DFL);
  raise(sig);
}

/* A signal the process was started with ignored (nohup's SIGHUP, SIGINT of
 * a background job) stays ignored: the caller asked for that. */
static void install_handlers(void) {
  if (handlers_installed)
    return;
  handlers_installed = 1;
  for (size_t k = 0; k < sizeof kip_signals / sizeof kip_signals[0]; k++) {
    struct sigaction old, sa;
    if (sigaction(kip_signals[k], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
      continue;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = remove_pending_and_reraise;
    sigemptyset(&sa.sa_mask);
    for (size_t j = 0; j < sizeof kip_signals / sizeof kip_signals[0]; j++)
      sigaddset(&sa.sa_mask, kip_signals[j]);
    sigaction(kip_signals[k], &sa, NULL);
  }
}

static void block_signals(sigset_t *old) {
  sigset_t set;
  sigemptyset(&set);
  for (size_t k = 0; k < sizeof kip_signals / sizeof kip_signals[0]; k++)
    sigaddset(&set, kip_signals[k]);
  sigprocmask(SIG_BLOCK, &set, old);
}

static void restore_signals(const sigset_t *old) {
  sigprocmask(SIG_SETMASK, old, NULL);
}

/* Replace the slot holding old (NULL: a free slot) by new_path; -1 when
 * there is none. */
static int pending_set(char *old, char *new_path, int is_dir, int own) {
  for (int i = 0; i < KIP_MAX_PENDING; i++)
    if (pending[i] == old) {
      pending[i] = NULL;
      pending_dir[i] = is_dir;
      pending_own[i] = own;
      pending[i] = new_path;
      return 0;
    }
  return -1;
}

int kip_outfile_open(kip_outfile *out, const char *path) {
  memset(out, 0, sizeof *out);
  size_t n = strlen(path);
  const char *slash = strrchr(path, '/');
  size_t dirlen = slash ? (size_t)(slash - path) + 1 : 0;
  out->path = strdup(path);
  out->tmp_path = malloc(n + 16);
  if (!out->path || !out->tmp_path) {
    kip_outfile_abort(out);
    return kip_error(KIP_ESYSTEM, "%s: out of memory", path);
  }
  /* Hidden name in the same directory so rename() stays atomic. */
  memcpy(out->tmp_path, path, dirlen);
  sprintf(out->tmp_path + dirlen, ".%s.XXXXXX", path + dirlen);
  install_handlers();
  /* No signal between creating the temporary and registering it. */
  sigset_t blocked;
  block_signals(&blocked);
  int fd = mkstemp(out->tmp_path);
  if (fd < 0) {
    int e = errno;
    restore_signals(&blocked);
    free(out->tmp_path);
    out->tmp_path = NULL;
    kip_outfile_abort(out);
    return kip_error(KIP_ESYSTEM, "%s: cannot create output: %s", path,
                     strerror(e));
  }
  pending_set(NULL, out->tmp_path, 0, 0);
  restore_signals(&blocked);
  out->fp = fdopen(fd, "w");
  if (!out->fp) {
    close(fd);
    kip_outfile_abort(out);
    return kip_error(KIP_ESYSTEM, "%s: cannot open output", path);
  }
  return KIP_OK;
}

int kip_outfile_finish(kip_outfile *out, kip_outfile_ready *r) {
  int bad = ferror(out->fp) || fflush(out->fp) != 0;
  int e = errno;
  if (fclose(out->fp) != 0 && !bad) {
    bad = 1;
    e = errno;
  }
  out->fp = NULL;
  if (bad) {
    kip_error(KIP_ESYSTEM, "%s: write failed: %s", out->path, strerror(e));
    kip_outfile_abort(out);
    return KIP_ESYSTEM;
  }
  /* mkstemp makes 0600 files; outputs are ordinary files for the user. */
  mode_t mask = umask(0);
  umask(mask);
  chmod(out->tmp_path, 0666 & ~mask);
  *r = (kip_outfile_ready){out->tmp_path, out->path, 0};
  return KIP_OK;
}

void kip_outfile_release(kip_outfile *out) {
  sigset_t blocked;
  block_signals(&blocked);
  pending_set(out->tmp_path, NULL, 0, 0);
  restore_signals(&blocked);
  free(out->tmp_path);
  free(out->path);
  memset(out, 0, sizeof *out);
}

int kip_outfile_commit(kip_outfile *out) {
  kip_outfile_ready r;
  int st = kip_outfile_finish(out, &r);
  if (!st)
    st = kip_outfile_publish(&r, 1);
  if (st)
    kip_outfile_abort(out);
  else
    kip_outfile_release(out);
  return st;
}

/* ---- publishing ----------------------------------------------------------
 * Each target's previous version is kept aside under its temporary's name
 * with ".prev" until every rename has succeeded.  A file is kept by a hard
 * link, so the target never disappears: rename() replaces it atomically.  A
 * directory cannot be replaced by rename() unless empty, so it is moved
 * aside first (a reader may briefly find no take there). */
typedef struct published {
  char prev[4200];
  int had_prev; /* the target existed and is kept at prev */
  int moved;    /* the temporary is now the target */
} published;

static void remove_tree(const char *path, int is_dir) {
  if (is_dir)
    remove_dir_in_handler(path);
  else
    unlink(path);
}

static int keep_previous(const kip_outfile_ready *r, published *p) {
  struct stat st;
  snprintf(p->prev, sizeof p->prev, "%s.prev", r->tmp);
  if (lstat(r->path, &st) != 0)
    return errno == ENOENT ? 0 : -1;
  /* A file never replaces a directory, nor a take's directory a file. */
  if (!S_ISDIR(st.st_mode) != !r->is_dir) {
    errno = r->is_dir ? ENOTDIR : EISDIR;
    return -1;
  }
  /* No hard links on this file system: then a moment without a target. */
  int ok = r->is_dir
               ? rename(r->path, p->prev) == 0
               : link(r->path, p->prev) == 0 || rename(r->path, p->prev) == 0;
  p->had_prev = ok;
  return ok ? 0 : -1;
}

/* Undo outputs 0..k-1 (and k's kept previous version). */
static void roll_back(const kip_outfile_ready *r, published *p, int k) {
  for (int i = k; i >= 0; i--) {
    if (p[i].moved)
      rename(r[i].path, r[i].tmp); /* the new version becomes a temporary */
    if (p[i].had_prev)
      rename(p[i].prev, r[i].path);
  }
}

int kip_outfile_publish(const kip_outfile_ready *r, int n) {
  published *p = calloc((size_t)(n ? n : 1), sizeof *p);
  if (!p)
    return kip_error(KIP_ESYSTEM, "%s: out of memory", n ? r[0].path : "?");
  sigset_t blocked;
  block_signals(&blocked);
  int st = KIP_OK;
  for (int i = 0; i < n && !st; i++) {
    if (keep_previous(&r[i], &p[i]) != 0) {
      st = kip_error(KIP_ESYSTEM, "%s: cannot replace: %s", r[i].path,
                     strerror(errno));
    } else if (rename(r[i].tmp, r[i].path) != 0) {
      st = kip_error(KIP_ESYSTEM, "%s: cannot write output: %s", r[i].path,
                     strerror(errno));
    } else {
      p[i].moved = 1;
      continue;
    }
    roll_back(r, p, i);
  }
  for (int i = 0; i < n && !st; i++)
    if (p[i].had_prev)
      remove_tree(p[i].prev, r[i].is_dir);
  restore_signals(&blocked);
  free(p);
  return st;
}

void kip_outfile_abort(kip_outfile *out) {
  if (out->fp)
    fclose(out->fp);
  if (out->tmp_path) {
    sigset_t blocked;
    block_signals(&blocked);
    unlink(out->tmp_path);
    pending_set(out->tmp_path, NULL, 0, 0);
    restore_signals(&blocked);
  }
  free(out->tmp_path);
  free(out->path);
  memset(out, 0, sizeof *out);
}

int kip_outfile_track(const char *path, int is_dir) {
  install_handlers();
  char *copy = strdup(path);
  if (!copy)
    return kip_error(KIP_ESYSTEM, "%s: out of memory", path);
  sigset_t blocked;
  block_signals(&blocked);
  int bad = pending_set(NULL, copy, is_dir, 1);
  restore_signals(&blocked);
  if (bad) {
    free(copy);
    return kip_error(KIP_ESYSTEM, "%s: too many outputs at once", path);
  }
  return KIP_OK;
}

void kip_outfile_forget(const char *path) {
  sigset_t blocked;
  block_signals(&blocked);
  for (int i = 0; i < KIP_MAX_PENDING; i++) {
    char *p = pending[i];
    if (p && pending_own[i] && strcmp(p, path) == 0) {
      pending[i] = NULL;
      restore_signals(&blocked);
      free(p);
      return;
    }
  }
  restore_signals(&blocked);
}

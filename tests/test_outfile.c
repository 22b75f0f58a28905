/* kip_outfile's promise for outputs that belong together (a take's video
 * and truth, a report's PDF and PNGs): kip_outfile_publish puts them all in
 * place or none, and leaves nothing of its own behind either way. */
#include "kip_error.h"
#include "kip_outfile.h"
#include "kip_test.h"
#include "kip_testutil.h"

#include <dirent.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

static char dir[512];

static void read_file(const char *path, char *buf, size_t cap) {
  buf[0] = '\0';
  FILE *fp = fopen(path, "r");
  if (!fp)
    return;
  size_t n = fread(buf, 1, cap - 1, fp);
  buf[n] = '\0';
  fclose(fp);
}

/* Entries of dir whose name starts with '.', other than . and .. */
static int hidden_entries(const char *d) {
  DIR *dp = opendir(d);
  int n = 0;
  for (struct dirent *e; dp && (e = readdir(dp));)
    if (e->d_name[0] == '.' && strcmp(e->d_name, ".") &&
        strcmp(e->d_name, ".."))
      n++;
  if (dp)
    closedir(dp);
  return n;
}

static int prepare(kip_outfile *out, kip_outfile_ready *r, const char *name,
                   const char *text) {
  char path[700];
  snprintf(path, sizeof path, "%s/%s", dir, name);
  int st = kip_outfile_open(out, path);
  if (st)
    return st;
  fputs(text, out->fp);
  return kip_outfile_finish(out, r);
}

static void test_all_replaced(void) {
  char a[700], b[700], got[64];
  snprintf(a, sizeof a, "%s/a.txt", dir);
  snprintf(b, sizeof b, "%s/b.txt", dir);
  kip_test_write_file(a, "old a");
  unlink(b); /* a new output beside a replaced one */
  kip_outfile f[2];
  kip_outfile_ready r[2];
  CHECK(prepare(&f[0], &r[0], "a.txt", "new a") == KIP_OK, "a");
  CHECK(prepare(&f[1], &r[1], "b.txt", "new b") == KIP_OK, "b");
  read_file(a, got, sizeof got);
  CHECK(!strcmp(got, "old a"), "finished but not published: a is '%s'", got);
  CHECK(kip_outfile_publish(r, 2) == KIP_OK, "%s", kip_error_message());
  kip_outfile_release(&f[0]);
  kip_outfile_release(&f[1]);
  read_file(a, got, sizeof got);
  CHECK(!strcmp(got, "new a"), "a is '%s'", got);
  read_file(b, got, sizeof got);
  CHECK(!strcmp(got, "new b"), "b is '%s'", got);
  CHECK(hidden_entries(dir) == 0, "temporaries or kept versions left");
}

/* The second target cannot be replaced (a directory where a file goes): the
 * first, already renamed, gets its previous version back. */
static void test_none_replaced(void) {
  char a[700], b[700], inside[760], got[64];
  snprintf(a, sizeof a, "%s/a.txt", dir);
  snprintf(b, sizeof b, "%s/c.txt", dir);
  snprintf(inside, sizeof inside, "%s/x", b);
  kip_test_write_file(a, "old a");
  mkdir(b, 0777);
  kip_test_write_file(inside, "x");
  kip_outfile f[2];
  kip_outfile_ready r[2];
  CHECK(prepare(&f[0], &r[0], "a.txt", "new a") == KIP_OK, "a");
  CHECK(prepare(&f[1], &r[1], "c.txt", "new c") == KIP_OK, "c");
  int st = kip_outfile_publish(r, 2);
  CHECK(st == KIP_ESYSTEM, "published over a directory");
  CHECK(strstr(kip_error_message(), "c.txt: cannot replace: Is a directory"),
        "'%s'", kip_error_message());
  read_file(a, got, sizeof got);
  CHECK(!strcmp(got, "old a"), "a is '%s', not its previous version", got);
  CHECK(access(r[0].tmp, F_OK) == 0 && access(r[1].tmp, F_OK) == 0,
        "the temporaries are gone before their abort");
  kip_outfile_abort(&f[0]);
  kip_outfile_abort(&f[1]);
  CHECK(hidden_entries(dir) == 0, "temporaries or kept versions left");
  unlink(inside);
  rmdir(b);
}

/* A directory of files (a PNG sequence) replaces the previous one whole. */
static void test_directory_replaced(void) {
  char take[700], tmp[700], f1[760], got[64];
  snprintf(take, sizeof take, "%s/seq", dir);
  snprintf(tmp, sizeof tmp, "%s/.seq.new", dir);
  snprintf(f1, sizeof f1, "%s/0000.png", take);
  mkdir(take, 0777);
  kip_test_write_file(f1, "old frame");
  mkdir(tmp, 0777);
  snprintf(f1, sizeof f1, "%s/0000.png", tmp);
  kip_test_write_file(f1, "new frame");
  kip_outfile_ready r = {tmp, take, 1};
  CHECK(kip_outfile_publish(&r, 1) == KIP_OK, "%s", kip_error_message());
  snprintf(f1, sizeof f1, "%s/0000.png", take);
  read_file(f1, got, sizeof got);
  CHECK(!strcmp(got, "new frame"), "frame is '%s'", got);
  CHECK(hidden_entries(dir) == 0, "the previous take was not removed");
  unlink(f1);
  rmdir(take);
}

int main(void) {
  snprintf(dir, sizeof dir, "%s", kip_test_path("outfile"));
  mkdir(dir, 0777);
  KIP_RUN(test_all_replaced);
  KIP_RUN(test_none_replaced);
  KIP_RUN(test_directory_replaced);
  KIP_TEST_EXIT();
}

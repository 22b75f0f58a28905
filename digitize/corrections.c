/* The corrections file: tapes digitized by hand (docs/formats.md §4.3).
 *
 *   # kipup corrections 1: take.json
 *   frame<TAB>link<TAB>x1<TAB>y1<TAB>x2<TAB>y2
 *   131<TAB>torso<TAB>151.5<TAB>97.25<TAB>120.0<TAB>104.5
 *   58<TAB>legs<TAB>nan<TAB>nan<TAB>nan<TAB>nan
 *
 * One line per frame and link: the two ends of the tape as a person
 * clicked them (pixels from the top-left, as everywhere), or four nan: the
 * fit rejected by hand.  kip-digitize review writes it, a whole new file
 * at every correction (temporary + rename); kip-digitize --corrections
 * reads it strictly (a line that is not six fields, an unknown link, a
 * frame outside the take or a link given twice is refused with its line)
 * and measures the corrected links from the clicks: reason 6, and an sd
 * from the click precision over the clicked length. */
#include "digitize.h"

#include "kip_error.h"
#include "kip_outfile.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static const char *const link_names[DIG_NLINKS] = {"arm", "torso", "legs"};

const char *dig_link_name(int k) {
  return k >= 0 && k < DIG_NLINKS ? link_names[k] : "?";
}

void dig_corrections_free(dig_corrections *C) {
  free(C->c);
  memset(C, 0, sizeof *C);
}

int dig_corrections_find(const dig_corrections *C, int frame, int link) {
  for (int i = 0; i < C->n; i++)
    if (C->c[i].frame == frame && C->c[i].link == link)
      return i;
  return -1;
}

int dig_corrections_set(dig_corrections *C, const dig_correction *c) {
  int i = dig_corrections_find(C, c->frame, c->link);
  if (i >= 0) {
    C->c[i] = *c;
    return KIP_OK;
  }
  if (C->n == C->cap) {
    int cap = C->cap ? 2 * C->cap : 32;
    dig_correction *p = realloc(C->c, sizeof *p * (size_t)cap);
    if (!p)
      return kip_error(KIP_ESYSTEM, "out of memory");
    C->c = p;
    C->cap = cap;
  }
  C->c[C->n++] = *c;
  return KIP_OK;
}

void dig_corrections_remove(dig_corrections *C, int frame, int link) {
  int i = dig_corrections_find(C, frame, link);
  if (i < 0)
    return;
  memmove(C->c + i, C->c + i + 1, sizeof *C->c * (size_t)(C->n - i - 1));
  C->n--;
}

static int cmp_corr(const void *a, const void *b) {
  const dig_correction *x = a, *y = b;
  if (x->frame != y->frame)
    return x->frame < y->frame ? -1 : 1;
  return (x->link > y->link) - (x->link < y->link);
}

/* A number, or nan. */
static int parse_num(const char *s, double *x) {
  if (strcmp(s, "nan") == 0) {
    *x = NAN;
    return 1;
  }
  char *end;
  errno = 0;
  *x = strtod(s, &end);
  return end != s && *end == '\0' && errno == 0 && isfinite(*x);
}

/* One line's six tab-separated fields (line without its end). */
static int parse_line(const char *path, int ln, char *line, int frames,
                      dig_correction *c) {
  char *f[7];
  int n = 0;
  for (char *p = line;; p++) {
    f[n++] = p;
    p = strchr(p, '\t');
    if (!p || n == 7)
      break;
    *p = '\0';
  }
  if (n != 6)
    return kip_error(KIP_EINPUT,
                     "%s:%d: want 6 tab-separated fields (frame link x1 y1 "
                     "x2 y2), not %d",
                     path, ln, n);
  char *end;
  long fr = strtol(f[0], &end, 10);
  if (end == f[0] || *end || fr < 0 || fr >= frames)
    return kip_error(KIP_EINPUT,
                     "%s:%d: frame '%s': not a frame of the take "
                     "(0 to %d)",
                     path, ln, f[0], frames - 1);
  c->frame = (int)fr;
  c->link = -1;
  for (int k = 0; k < DIG_NLINKS; k++)
    if (strcmp(f[1], link_names[k]) == 0)
      c->link = k;
  if (c->link < 0)
    return kip_error(KIP_EINPUT, "%s:%d: link '%s': one of arm, torso, legs",
                     path, ln, f[1]);
  double *v[4] = {&c->x1, &c->y1, &c->x2, &c->y2};
  int nans = 0;
  for (int i = 0; i < 4; i++) {
    if (!parse_num(f[2 + i], v[i]))
      return kip_error(KIP_EINPUT, "%s:%d: '%s' is not a pixel coordinate",
                       path, ln, f[2 + i]);
    nans += isnan(*v[i]);
  }
  if (nans != 0 && nans != 4)
    return kip_error(KIP_EINPUT,
                     "%s:%d: give both ends, or four nan for a rejected fit",
                     path, ln);
  if (!nans && hypot(c->x2 - c->x1, c->y2 - c->y1) < 2)
    return kip_error(KIP_EINPUT,
                     "%s:%d: the two ends are less than 2 px apart: no "
                     "direction",
                     path, ln);
  return KIP_OK;
}

int dig_corrections_read(const char *path, int frames, dig_corrections *C) {
  memset(C, 0, sizeof *C);
  FILE *fp = fopen(path, "r");
  if (!fp)
    return kip_error(KIP_EINPUT, "%s: cannot open: %s", path, strerror(errno));
  char buf[1024];
  int ln = 0, st = KIP_OK;
  while (!st && fgets(buf, sizeof buf, fp)) {
    ln++;
    size_t len = strlen(buf);
    if (len == sizeof buf - 1 && buf[len - 1] != '\n') {
      st = kip_error(KIP_EINPUT, "%s:%d: line too long", path, ln);
      break;
    }
    while (len && (buf[len - 1] == '\n' || buf[len - 1] == '\r'))
      buf[--len] = '\0';
    if (len == 0 || buf[0] == '#')
      continue;
    if (strncmp(buf, "frame\tlink", 10) == 0)
      continue; /* the column names */
    dig_correction c;
    st = parse_line(path, ln, buf, frames, &c);
    if (!st && dig_corrections_find(C, c.frame, c.link) >= 0)
      st = kip_error(KIP_EINPUT, "%s:%d: frame %d, %s: corrected twice", path,
                     ln, c.frame, link_names[c.link]);
    if (!st)
      st = dig_corrections_set(C, &c);
  }
  if (!st && ferror(fp))
    st = kip_error(KIP_EINPUT, "%s: read error: %s", path, strerror(errno));
  fclose(fp);
  if (st)
    dig_corrections_free(C);
  return st;
}

int dig_corrections_write(const char *path, dig_corrections *C,
                          const char *take) {
  qsort(C->c, (size_t)C->n, sizeof *C->c, cmp_corr);
  kip_outfile out;
  int st = kip_outfile_open(&out, path);
  if (st)
    return st;
  fprintf(out.fp,
          "# kipup corrections 1: tapes digitized by hand for %s\n"
          "# the two ends of each tape (px from the top-left); four nan: the "
          "fit rejected\n"
          "frame\tlink\tx1\ty1\tx2\ty2\n",
          take);
  for (int i = 0; i < C->n; i++) {
    const dig_correction *c = &C->c[i];
    if (isnan(c->x1))
      fprintf(out.fp, "%d\t%s\tnan\tnan\tnan\tnan\n", c->frame,
              link_names[c->link]);
    else
      fprintf(out.fp, "%d\t%s\t%.2f\t%.2f\t%.2f\t%.2f\n", c->frame,
              link_names[c->link], c->x1, c->y1, c->x2, c->y2);
  }
  return kip_outfile_commit(&out);
}

int dig_manual_fit(const dig_correction *c, double ax, double ay,
                   double click_sd, dig_link_fit *f) {
  memset(f, 0, sizeof *f);
  f->reason = DIG_MANUAL;
  if (isnan(c->x1)) {
    f->manual = DIG_MANUAL_REJECTED;
    return 0;
  }
  f->manual = DIG_MANUAL_VALUE;
  /* along the chain: from the end nearer the link's joint */
  double x1 = c->x1, y1 = c->y1, x2 = c->x2, y2 = c->y2;
  if (hypot(x2 - ax, y2 - ay) < hypot(x1 - ax, y1 - ay)) {
    double t = x1;
    x1 = x2, x2 = t;
    t = y1, y1 = y2, y2 = t;
  }
  double L = hypot(x2 - x1, y2 - y1);
  f->line.cx = x1;
  f->line.cy = y1;
  f->line.ux = (x2 - x1) / L;
  f->line.uy = (y2 - y1) / L;
  f->angle = atan2(f->line.uy, f->line.ux);
  f->end[0] = x1, f->end[1] = y1, f->end[2] = x2, f->end[3] = y2;
  f->nfull = (int)L;
  /* each end placed to within click_sd across the line: the direction to
   * within sqrt(2) click_sd over the length */
  f->manual_sd = sqrt(2.0) * click_sd / L;
  return 1;
}

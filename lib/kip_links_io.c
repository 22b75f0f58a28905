#include "kip_links_io.h"

#include "kip_error.h"
#include "kip_ini.h"
#include "kip_outfile.h"
#include "kip_subject.h"

#include <math.h>
#include <stddef.h>
#include <string.h>

static const struct {
  const char *key, *unit;
  size_t off;
} link_fields[] = {
    {"l1", "m", offsetof(kip_links, l1)},
    {"l2", "m", offsetof(kip_links, l2)},
    {"r1", "m", offsetof(kip_links, r1)},
    {"r2", "m", offsetof(kip_links, r2)},
    {"r3", "m", offsetof(kip_links, r3)},
    {"m1", "kg", offsetof(kip_links, m1)},
    {"m2", "kg", offsetof(kip_links, m2)},
    {"m3", "kg", offsetof(kip_links, m3)},
    {"I1", "kg m^2", offsetof(kip_links, I1)},
    {"I2", "kg m^2", offsetof(kip_links, I2)},
    {"I3", "kg m^2", offsetof(kip_links, I3)},
    {"IB", "kg m^2", offsetof(kip_links, IB)},
    {"g", "m/s^2", offsetof(kip_links, g)},
};
enum { NFIELDS = sizeof link_fields / sizeof link_fields[0] };

static double *field(kip_links *L, int k) {
  return (double *)((char *)L + link_fields[k].off);
}

int kip_links_check(const kip_links *L, const char *source) {
  for (int k = 0; k < NFIELDS; k++) {
    double v = *field((kip_links *)L, k);
    /* r may be zero (a CG at the hinge); nothing may be negative. */
    int may_be_zero = link_fields[k].key[0] == 'r' ||
                      strcmp(link_fields[k].key, "IB") == 0;
    if (!isfinite(v) || v < 0 || (v == 0 && !may_be_zero))
      return kip_error(KIP_EINPUT, "%s: %s = %g: must be %s", source,
                       link_fields[k].key, v,
                       may_be_zero ? "non-negative" : "positive");
  }
  return KIP_OK;
}

static int load_model_file(kip_ini *ini, kip_links *L) {
  char key[32];
  for (int k = 0; k < NFIELDS; k++) {
    snprintf(key, sizeof key, "links.%s", link_fields[k].key);
    int st = kip_ini_double(ini, key, field(L, k));
    if (st)
      return st;
  }
  return kip_ini_check_unused(ini);
}

int kip_links_load(const char *path, kip_links *L) {
  kip_ini ini;
  int st = kip_ini_read(path, &ini);
  if (st)
    return st;
  int is_subject = 0;
  for (size_t i = 0; i < ini.n; i++)
    if (strncmp(ini.e[i].key, "subject.", 8) == 0)
      is_subject = 1;
  memset(L, 0, sizeof *L);
  if (is_subject) {
    kip_ini_free(&ini);
    kip_subject s;
    kip_hanavan h;
    if ((st = kip_subject_load(path, &s, &h, L)))
      return st;
  } else {
    st = load_model_file(&ini, L);
    kip_ini_free(&ini);
    if (st)
      return st;
  }
  return kip_links_check(L, path);
}

void kip_links_print(FILE *fp, const kip_links *L) {
  fputs("[links]\n", fp);
  for (int k = 0; k < NFIELDS; k++)
    fprintf(fp, "%-3s = %.10g   # %s\n", link_fields[k].key,
            *field((kip_links *)L, k), link_fields[k].unit);
}

int kip_links_write(const char *path, const kip_links *L,
                    const char *provenance) {
  kip_outfile out;
  int st = kip_outfile_open(&out, path);
  if (st)
    return st;
  fputs("# kipup model file: three-link kip-up model, SI units\n", out.fp);
  if (provenance)
    fprintf(out.fp, "# %s\n", provenance);
  kip_links_print(out.fp, L);
  return kip_outfile_commit(&out);
}

/* kip-ingest subject: a subject file -> Hanavan's segments -> the links.
 *
 * Prints everything a reader needs to check the model by hand, in SI and
 * in the units of the thesis (which tabulates in ft, slug, ft-lb), and
 * optionally writes the model file the later stages read. */
#include "ingest.h"
#include "kip_cli.h"
#include "kip_error.h"
#include "kip_links_io.h"
#include "kip_model.h"
#include "kip_subject.h"
#include "kip_units.h"

#include <stdio.h>
#include <string.h>

typedef struct subject_args {
  const char *in;
  const char *out; /* NULL: print only */
} subject_args;

enum { OPT_OUT };
static const kip_cli_opt options[] = {{"--out", 'o', 1, OPT_OUT},
                                      {NULL, 0, 0, 0}};

/* -v is taken (every program takes it) but reading a subject is instant. */
static int parse_args(kip_cli *c, subject_args *a) {
  memset(a, 0, sizeof *a);
  c->opts = options;
  for (int id; (id = kip_cli_next(c)) != KIP_CLI_END;) {
    if (id == KIP_CLI_ERROR)
      return KIP_EUSAGE;
    if (id == OPT_OUT)
      a->out = c->value;
    else if (a->in)
      return kip_error(KIP_EUSAGE, "more than one FILE ('%s', '%s')", a->in,
                       c->value);
    else
      a->in = c->value;
  }
  if (!a->in)
    return kip_error(KIP_EUSAGE, "missing FILE (usage: kip-ingest "
                                 "subject FILE [-o MODEL])");
  if (a->out && !*a->out)
    return kip_error(KIP_EUSAGE, "empty output file name");
  return KIP_OK;
}

static void print_segments(const kip_hanavan *h) {
  double m = 0, V = 0;
  printf("# Hanavan's 15 segments (SI; cg from the proximal end, inertias "
         "about the CG)\n");
  printf("%-12s %9s %11s %8s %8s %8s %11s %11s\n", "segment", "mass_kg",
         "volume_m3", "rho", "length_m", "cg_m", "I_trans", "I_long");
  for (int i = 0; i < h->nseg; i++) {
    const kip_segment *s = &h->seg[i];
    printf("%-12s %9.4f %11.4e %8.1f %8.4f %8.4f %11.4e %11.4e\n", s->name,
           s->mass, s->volume, s->density, s->length, s->cg, s->I_trans,
           s->I_long);
    m += s->mass;
    V += s->volume;
  }
  printf("%-12s %9.4f %11.4e %8.1f\n\n", "total", m, V, m / V);
}

static void print_standing(const kip_subject *s, const kip_hanavan *h) {
  double z;
  if (kip_hanavan_standing_cg(s, h, &z, NULL) == KIP_OK)
    printf("# standing whole-body CG height: %.4f m = %.4f of stature\n\n", z,
           z / s->dim[KIP_DIM_STATURE]);
}

static void print_links(const kip_links *L) {
  static const double ft2 = KIP_SLUGFT2;
  printf("# three links (docs/model.md section 3)\n");
  printf("    %12s         %12s\n", "SI", "thesis");
  printf("l1  %12.5f m       %12.5f ft\n", L->l1, L->l1 / KIP_FT);
  printf("l2  %12.5f m       %12.5f ft\n", L->l2, L->l2 / KIP_FT);
  printf("r1  %12.5f m       %12.5f ft\n", L->r1, L->r1 / KIP_FT);
  printf("r2  %12.5f m       %12.5f ft\n", L->r2, L->r2 / KIP_FT);
  printf("r3  %12.5f m       %12.5f ft\n", L->r3, L->r3 / KIP_FT);
  printf("m1  %12.5f kg      %12.5f slug\n", L->m1, L->m1 / KIP_SLUG);
  printf("m2  %12.5f kg      %12.5f slug\n", L->m2, L->m2 / KIP_SLUG);
  printf("m3  %12.5f kg      %12.5f slug\n", L->m3, L->m3 / KIP_SLUG);
  printf("I1  %12.5f kg m^2  %12.5f slug ft^2\n", L->I1, L->I1 / ft2);
  printf("I2  %12.5f kg m^2  %12.5f slug ft^2\n", L->I2, L->I2 / ft2);
  printf("I3  %12.5f kg m^2  %12.5f slug ft^2\n", L->I3, L->I3 / ft2);
  printf("IB  %12.5e kg m^2  %12.5e slug ft^2\n", L->IB, L->IB / ft2);
  printf("g   %12.5f m/s^2   %12.5f ft/s^2\n\n", L->g, L->g / KIP_FT);
}

static void print_consts(const kip_links *L) {
  kip_consts c;
  kip_consts_from_links(L, &c);
  const struct {
    const char *name;
    double v;
  } inertial[] = {{"A", c.A}, {"B", c.B}, {"C", c.C}, {"D", c.D},
                  {"E", c.E}, {"F", c.F}, {"J", c.J}},
    gravity[] = {{"M", c.M}, {"N", c.N}, {"V", c.V}, {"W", c.W}, {"R", c.R}};
  printf("# constants of eq. 2.2.1\n");
  for (size_t i = 0; i < sizeof inertial / sizeof inertial[0]; i++)
    printf("%-3s %12.5f kg m^2  %12.5f slug ft^2\n", inertial[i].name,
           inertial[i].v, inertial[i].v / KIP_SLUGFT2);
  for (size_t i = 0; i < sizeof gravity / sizeof gravity[0]; i++)
    printf("%-3s %12.5f N m     %12.5f ft-lb\n", gravity[i].name, gravity[i].v,
           gravity[i].v / KIP_FTLB);
}

int kip_ingest_subject(kip_cli *c) {
  subject_args a;
  kip_subject s;
  kip_hanavan h;
  kip_links L;
  int st;
  if ((st = parse_args(c, &a)))
    return st;
  if ((st = kip_subject_load(a.in, &s, &h, &L)) ||
      (st = kip_links_check(&L, a.in)))
    return st;
  /* The model file first: if it cannot be written, no table suggests
   * that it was. */
  if (a.out) {
    char prov[512];
    snprintf(prov, sizeof prov,
             "from subject file %s by kip-ingest (Hanavan 1964 solids, "
             "Barter segment weights)",
             a.in);
    if ((st = kip_links_write(a.out, &L, prov)))
      return st;
  }
  printf("# kip-ingest subject %s\n", a.in);
  print_segments(&h);
  print_standing(&s, &h);
  print_links(&L);
  print_consts(&L);
  return fflush(stdout) == 0 ? KIP_OK
                             : kip_error(KIP_ESYSTEM, "stdout: write failed");
}

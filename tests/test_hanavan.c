/* test_hanavan: the subject model (lib/kip_subject.c).
 *
 * The solids are checked against closed forms worked out here by hand (and
 * a general frustum against numerical integration), the sample subject
 * against physical plausibility and the hand cross-check of docs/model.md
 * §9.5, and the subject reader against the errors a user makes.  Runs from
 * the repo root; temporary files go to $KIP_TMP (or /tmp). */
#define _POSIX_C_SOURCE 200809L
#include "kip_test.h"

#include "kip_error.h"
#include "kip_subject.h"
#include "kip_units.h"

#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#ifndef M_PI
#define M_PI 3.14159265358979323846
#endif

static const char *SAMPLE = "data/subject.ini";

static int load_sample(kip_subject *s, kip_hanavan *h, kip_links *L) {
  int st = kip_subject_read(SAMPLE, s);
  if (st) {
    printf("  %s: %s\n", SAMPLE, kip_error_message());
    return st;
  }
  if (h && (st = kip_hanavan_compute(s, h)))
    printf("  hanavan: %s\n", kip_error_message());
  if (!st && h && L && (st = kip_links_from_hanavan(s, h, L)))
    printf("  links: %s\n", kip_error_message());
  return st;
}

/* ---- solids ---------------------------------------------------------------
 */

static void test_frustum_equal_radii_is_cylinder(void) {
  double R = 0.05, L = 0.3, m = 2.0;
  kip_solid k;
  CHECK(kip_frustum(R, R, L, m, &k) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(k.volume, M_PI * 0.0025 * 0.3, 1e-14);
  CHECK_CLOSE(k.cg, 0.15, 1e-14);
  /* m (3 R^2 + L^2) / 12 = 2 (0.0075 + 0.09) / 12 */
  CHECK_CLOSE(k.I_trans, 2.0 * 0.0975 / 12.0, 1e-14);
  CHECK_CLOSE(k.I_long, 0.5 * 2.0 * 0.0025, 1e-14);
}

static void test_frustum_cone(void) {
  double R = 0.1, L = 0.4, m = 3.0;
  kip_solid k;
  CHECK(kip_frustum(R, 0.0, L, m, &k) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(k.volume, M_PI * 0.01 * 0.4 / 3.0, 1e-14);
  CHECK_CLOSE(k.cg, 0.1, 1e-14); /* L/4 from the base */
  /* 3/80 m (4 R^2 + L^2) = 3/80 * 3 * (0.04 + 0.16) = 0.0225 */
  CHECK_CLOSE(k.I_trans, 0.0225, 1e-14);
  CHECK_CLOSE(k.I_long, 0.3 * 3.0 * 0.01, 1e-14); /* 3/10 m R^2 */
  /* Apex first: the same cone, CG at 3L/4 from the proximal (apex) end. */
  CHECK(kip_frustum(0.0, R, L, m, &k) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(k.cg, 0.3, 1e-14);
  CHECK_CLOSE(k.I_trans, 0.0225, 1e-14);
}

/* A general frustum against the integrals done numerically, slice by slice
 * (Simpson's rule: exact for the cubics of V and its first moment, error
 * O(h^4) for the quartics of the inertias, about 1e-14 relative here). */
static void test_frustum_numeric(void) {
  double a = 0.06, b = 0.035, L = 0.27, m = 1.7;
  int n = 2000;
  double h = L / n, V = 0, Vz = 0, Ir4 = 0, Ir2z2 = 0;
  for (int i = 0; i <= n; i++) {
    double z = i * h, r = a + (b - a) * z / L;
    double w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    V += w * M_PI * r * r;
    Vz += w * M_PI * r * r * z;
    Ir4 += w * M_PI * r * r * r * r;
    Ir2z2 += w * M_PI * r * r * z * z;
  }
  V *= h / 3, Vz *= h / 3, Ir4 *= h / 3, Ir2z2 *= h / 3;
  double rho = m / V, cg = Vz / V;
  double I_end = rho * (Ir4 / 4 + Ir2z2);
  kip_solid k;
  CHECK(kip_frustum(a, b, L, m, &k) == KIP_OK, "%s", kip_error_message());
  CHECK(fabs(k.volume / V - 1) < 1e-12, "V %.15g vs %.15g", k.volume, V);
  CHECK(fabs(k.cg / cg - 1) < 1e-12, "cg %.15g vs %.15g", k.cg, cg);
  double It = I_end - m * cg * cg, Il = rho * Ir4 / 2;
  CHECK(fabs(k.I_trans / It - 1) < 1e-11, "I_trans %.15g vs %.15g", k.I_trans,
        It);
  CHECK(fabs(k.I_long / Il - 1) < 1e-11, "I_long %.15g vs %.15g", k.I_long, Il);
}

static void test_sphere(void) {
  kip_solid k;
  CHECK(kip_sphere(0.05, 0.5, &k) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(k.volume, 4.0 / 3.0 * M_PI * 1.25e-4, 1e-15);
  CHECK_CLOSE(k.cg, 0.05, 1e-15);
  CHECK_CLOSE(k.I_trans, 0.4 * 0.5 * 0.0025, 1e-15); /* 2/5 m R^2 */
  CHECK_CLOSE(k.I_long, 5e-4, 1e-15);
}

static void test_elliptical_cylinder(void) {
  /* a = 0.2 (lateral), b = 0.1, L = 0.5, m = 10:
   * V = pi 0.01, I_trans = 10 (0.03 + 0.25) / 12, I_long = 10 0.05 / 4 */
  kip_solid k;
  CHECK(kip_elliptical_cylinder(0.2, 0.1, 0.5, 10.0, &k) == KIP_OK, "%s",
        kip_error_message());
  CHECK_CLOSE(k.volume, M_PI * 0.01, 1e-15);
  CHECK_CLOSE(k.cg, 0.25, 1e-15);
  CHECK_CLOSE(k.I_trans, 0.28 / 1.2, 1e-14);
  CHECK_CLOSE(k.I_long, 0.125, 1e-14);
}

static void test_ellipsoid(void) {
  /* a = 0.1, c = 0.15, m = 5: V = 4/3 pi 0.0015, I_trans = (0.01 + 0.0225),
   * I_long = 2/5 5 0.01 */
  kip_solid k;
  CHECK(kip_ellipsoid(0.1, 0.15, 5.0, &k) == KIP_OK, "%s", kip_error_message());
  CHECK_CLOSE(k.volume, 4.0 / 3.0 * M_PI * 0.0015, 1e-15);
  CHECK_CLOSE(k.cg, 0.15, 1e-15);
  CHECK_CLOSE(k.I_trans, 0.0325, 1e-15);
  CHECK_CLOSE(k.I_long, 0.02, 1e-15);
  /* a = c is a sphere */
  kip_solid s;
  kip_ellipsoid(0.1, 0.1, 5.0, &k);
  kip_sphere(0.1, 5.0, &s);
  CHECK_CLOSE(k.I_trans, s.I_trans, 1e-15);
  CHECK_CLOSE(k.volume, s.volume, 1e-15);
}

static void test_solid_bad_input(void) {
  kip_solid k;
  CHECK(kip_frustum(0, 0, 1, 1, &k) == KIP_EINPUT, "both radii zero");
  CHECK(kip_frustum(0.1, -0.1, 1, 1, &k) == KIP_EINPUT, "negative radius");
  CHECK(kip_frustum(0.1, 0.1, 1, 0, &k) == KIP_EINPUT, "zero mass");
  CHECK(kip_elliptical_cylinder(0.1, 0.1, 0, 1, &k) == KIP_EINPUT, "L = 0");
  CHECK(kip_ellipsoid(-1, 1, 1, &k) == KIP_EINPUT, "a < 0");
  CHECK(kip_sphere(0, 1, &k) == KIP_EINPUT, "R = 0");
}

/* ---- the sample subject ---------------------------------------------------
 */

static void test_masses_sum_to_weight(void) {
  kip_subject s;
  kip_hanavan h;
  if (load_sample(&s, &h, NULL)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  CHECK_CLOSE(s.dim[KIP_DIM_WEIGHT], 150.0 * 0.45359237, 1e-12);
  CHECK(h.nseg == 15, "nseg = %d", h.nseg);
  double sum = 0;
  for (int i = 0; i < h.nseg; i++) {
    CHECK(h.seg[i].mass > 0, "%s mass %g", h.seg[i].name, h.seg[i].mass);
    sum += h.seg[i].mass;
  }
  CHECK(fabs(sum / s.dim[KIP_DIM_WEIGHT] - 1) < 1e-9, "sum %.12g vs %.12g", sum,
        s.dim[KIP_DIM_WEIGHT]);
  /* Left and right halves of each Barter group are equal. */
  for (int i = KIP_SEG_HAND_L; i < KIP_NSEG; i += 2)
    CHECK_CLOSE(h.seg[i].mass, h.seg[i + 1].mass, 1e-14);
}

/* Barter for W = 150: HNT 82.5, UA 9.1, FA 5.5, H 2.2, UL 30.2, LL 14.6,
 * F 4.5 lb, sum 148.6, so every group is scaled by 150/148.6. */
static void test_barter_groups(void) {
  kip_subject s;
  kip_hanavan h;
  if (load_sample(&s, &h, NULL)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  const kip_segment *g = h.seg;
  double k = 150.0 / 148.6 * 0.45359237;
  CHECK_CLOSE(g[KIP_SEG_HEAD].mass + g[KIP_SEG_UPPER_TORSO].mass +
                  g[KIP_SEG_LOWER_TORSO].mass,
              82.5 * k, 1e-12);
  CHECK_CLOSE(2 * g[KIP_SEG_UPPER_ARM_L].mass, 9.1 * k, 1e-12);
  CHECK_CLOSE(2 * g[KIP_SEG_FOREARM_L].mass, 5.5 * k, 1e-12);
  CHECK_CLOSE(2 * g[KIP_SEG_HAND_L].mass, 2.2 * k, 1e-12);
  CHECK_CLOSE(2 * g[KIP_SEG_THIGH_L].mass, 30.2 * k, 1e-12);
  CHECK_CLOSE(2 * g[KIP_SEG_SHANK_L].mass, 14.6 * k, 1e-12);
  CHECK_CLOSE(2 * g[KIP_SEG_FOOT_L].mass, 4.5 * k, 1e-12);
  /* Each solid is homogeneous, and its density is that of a body (between
   * fat and bone, roughly 0.8 to 1.3 g/cm^3). */
  for (int i = 0; i < h.nseg; i++) {
    CHECK_CLOSE(g[i].density, g[i].mass / g[i].volume, 1e-12);
    CHECK(g[i].density > 800 && g[i].density < 1300, "%s: rho = %g", g[i].name,
          g[i].density);
  }
}

/* Hand-computed geometry of two segments of the sample subject. */
static void test_segment_geometry(void) {
  kip_subject s;
  kip_hanavan h;
  if (load_sample(&s, &h, NULL)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  double in = 0.0254;
  /* thigh: trochanteric 35.0 - tibiale 18.2 = 16.8 in */
  CHECK_CLOSE(h.seg[KIP_SEG_THIGH_L].length, 16.8 * in, 1e-12);
  /* shank: 18.2 - 2.6 = 15.6 in; upper torso 55.8 - 48.5 = 7.3 in */
  CHECK_CLOSE(h.seg[KIP_SEG_SHANK_R].length, 15.6 * in, 1e-12);
  CHECK_CLOSE(h.seg[KIP_SEG_UPPER_TORSO].length, 7.3 * in, 1e-12);
  /* hand sphere: R = 11.4 in / (2 pi) */
  double R = 11.4 * in / (2 * M_PI);
  CHECK_CLOSE(h.seg[KIP_SEG_HAND_L].cg, R, 1e-12);
  CHECK_CLOSE(h.seg[KIP_SEG_HAND_L].volume, 4.0 / 3.0 * M_PI * R * R * R,
              1e-12);
  /* head: ellipsoid, polar semi-axis (68.0 - 55.8)/2 = 6.1 in */
  CHECK_CLOSE(h.seg[KIP_SEG_HEAD].cg, 6.1 * in, 1e-12);
}

static void test_standing_cg(void) {
  kip_subject s;
  kip_hanavan h;
  if (load_sample(&s, &h, NULL)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  double z, zs[KIP_NSEG];
  CHECK(kip_hanavan_standing_cg(&s, &h, &z, zs) == KIP_OK, "%s",
        kip_error_message());
  double frac = z / s.dim[KIP_DIM_STATURE];
  CHECK(frac > 0.54 && frac < 0.58, "CG at %.4f of stature", frac);
  CHECK(zs[KIP_SEG_HEAD] < s.dim[KIP_DIM_STATURE] && zs[KIP_SEG_FOOT_L] > 0,
        "segments out of the body: head %g, foot %g", zs[KIP_SEG_HEAD],
        zs[KIP_SEG_FOOT_L]);
}

static void check_near(const char *name, double got, double want, double rel) {
  CHECK(fabs(got / want - 1) <= rel, "%s = %.4g, cross-check %.4g (%.0f%%)",
        name, got, want, 100 * (got / want - 1));
}

static void test_links_cross_check(void) {
  kip_subject s;
  kip_hanavan h;
  kip_links L;
  if (load_sample(&s, &h, &L)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  /* docs/model.md §9.5, thesis units converted here. */
  const double ft = 0.3048, slug = 14.5939, sft2 = slug * ft * ft;
  check_near("m1", L.m1, 0.53 * slug, 0.35);
  check_near("m2", L.m2, 2.59 * slug, 0.35);
  check_near("m3", L.m3, 1.55 * slug, 0.35);
  check_near("l1", L.l1, 2.1 * ft, 0.35);
  check_near("l2", L.l2, 1.73 * ft, 0.35);
  check_near("r1", L.r1, 1.1 * ft, 0.35);
  check_near("r2", L.r2, 0.57 * ft, 0.35);
  check_near("r3", L.r3, 1.2 * ft, 0.35);
  check_near("I1", L.I1, 0.24 * sft2, 0.35);
  check_near("I2", L.I2, 1.3 * sft2, 0.35);
  check_near("I3", L.I3, 1.3 * sft2, 0.35);
  CHECK_CLOSE(L.m1 + L.m2 + L.m3, s.dim[KIP_DIM_WEIGHT], 1e-12);
  CHECK_CLOSE(L.g, 9.80665, 1e-15);
  /* l2: shoulder 55.8 - trochanteric 35.0 in */
  CHECK_CLOSE(L.l2, 20.8 * 0.0254, 1e-12);
  /* The bar: 1-3/16 in solid steel, 58 in long, 1/2 m R^2. */
  double R = 1.1875 / 2 * 0.0254, mb = 7850 * M_PI * R * R * 58 * 0.0254;
  CHECK_CLOSE(L.IB, 0.5 * mb * R * R, 1e-15);
}

/* Spreading the arms by 2a shortens their sagittal lengths by cos a and
 * mixes I_long into their lateral inertia. */
static void test_arm_spread(void) {
  kip_subject s;
  kip_hanavan h;
  kip_links L0, L;
  if (load_sample(&s, &h, NULL)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  double spread = s.arm_spread, a = spread / 2;
  CHECK_CLOSE(spread, 20 * M_PI / 180, 1e-15);
  s.arm_spread = 0;
  kip_links_from_hanavan(&s, &h, &L0);
  s.arm_spread = spread;
  kip_links_from_hanavan(&s, &h, &L);
  const kip_segment *g = h.seg;
  double arm = g[KIP_SEG_HAND_L].cg + g[KIP_SEG_FOREARM_L].length +
               g[KIP_SEG_UPPER_ARM_L].length;
  CHECK_CLOSE(L0.l1, arm, 1e-14);
  CHECK_CLOSE(L.l1, arm * cos(a), 1e-14);
  CHECK_CLOSE(L.r1, L0.r1 * cos(a), 1e-14);
  /* I1(a) = sum[I_t cos^2 + I_l sin^2] + cos^2 a (parallel-axis part). */
  double It = 0, Il = 0;
  for (int i = KIP_SEG_HAND_L; i <= KIP_SEG_FOREARM_R; i++) {
    It += g[i].I_trans;
    Il += g[i].I_long;
  }
  double pa = L0.I1 - It;
  CHECK_CLOSE(
      L.I1, It * cos(a) * cos(a) + Il * sin(a) * sin(a) + pa * cos(a) * cos(a),
      1e-14);
}

/* ---- subject files --------------------------------------------------------
 */

static char *slurp(const char *path) {
  FILE *fp = fopen(path, "r");
  if (!fp)
    return NULL;
  char *buf = malloc(1 << 16);
  size_t n = buf ? fread(buf, 1, (1 << 16) - 1, fp) : 0;
  fclose(fp);
  if (buf)
    buf[n] = '\0';
  return buf;
}

/* The sample file with the first line containing `find` replaced by
 * `repl` (NULL: deleted), written to a temporary file; *line is its line
 * number. */
static int write_variant(const char *find, const char *repl, char *path,
                         size_t cap, int *line) {
  const char *dir = getenv("KIP_TMP");
  static int serial;
  snprintf(path, cap, "%s/test_hanavan_%ld_%d.ini", dir && *dir ? dir : "/tmp",
           (long)getpid(), serial++);
  char *text = slurp(SAMPLE);
  if (!text)
    return -1;
  char *hit = strstr(text, find);
  if (!hit) {
    free(text);
    return -1;
  }
  char *bol = hit;
  while (bol > text && bol[-1] != '\n')
    bol--;
  char *eol = strchr(hit, '\n');
  eol = eol ? eol + 1 : hit + strlen(hit);
  *line = 1;
  for (char *c = text; c < bol; c++)
    *line += *c == '\n';
  FILE *fp = fopen(path, "w");
  if (!fp) {
    free(text);
    return -1;
  }
  fwrite(text, 1, (size_t)(bol - text), fp);
  if (repl)
    fprintf(fp, "%s\n", repl);
  fputs(eol, fp);
  fclose(fp);
  free(text);
  return 0;
}

/* Reading the variant fails with KIP_EINPUT and a message that names the
 * file (and the line, when line > 0) and contains `what`. */
static void expect_error(const char *find, const char *repl, const char *what,
                         int with_line) {
  char path[512], want[600];
  int line = 0;
  kip_subject s;
  if (write_variant(find, repl, path, sizeof path, &line)) {
    CHECK(0, "could not write a variant of %s", SAMPLE);
    return;
  }
  int st = kip_subject_read(path, &s);
  const char *msg = kip_error_message();
  CHECK(st == KIP_EINPUT, "'%s' -> status %d", repl ? repl : "(deleted)", st);
  if (with_line)
    snprintf(want, sizeof want, "%s:%d: ", path, line);
  else
    snprintf(want, sizeof want, "%s: ", path);
  CHECK(strncmp(msg, want, strlen(want)) == 0, "message '%s', want '%s...'",
        msg, want);
  CHECK(strstr(msg, what) != NULL, "message '%s' lacks '%s'", msg, what);
  remove(path);
}

static void test_file_errors(void) {
  expect_error("weight = 150.0", "weight = heavy", "not a finite number", 1);
  expect_error("tibiale_height", NULL, "missing key 'subject.tibiale_height'",
               0);
  expect_error("weight = 150.0", "weight = -150.0",
               "subject.weight: must be positive", 1);
  /* a misspelt copy inserted before the real key, so nothing is missing */
  expect_error("chest_depth", "chest_dept = 9.1\nchest_depth = 9.1",
               "unknown key 'subject.chest_dept'", 1);
  expect_error("units = in-lb", "units = furlongs", "expected 'in-lb' or 'SI'",
               1);
  expect_error("tibiale_height", "tibiale_height = 40.0",
               "must be less than subject.trochanteric_height", 1);
  expect_error("density_kg_m3", "density_kg_m3 = 0",
               "bar.density_kg_m3: must be positive", 1);
  expect_error("arm_spread_angle_deg", "arm_spread_angle_deg = 200",
               "must be in [0, 180)", 1);
}

/* A file in SI and a file without [bar] give the same subject. */
static void test_si_units_and_bar_default(void) {
  kip_subject ref, s;
  if (load_sample(&ref, NULL, NULL)) {
    CHECK(0, "sample subject did not load");
    return;
  }
  const char *dir = getenv("KIP_TMP");
  char path[512];
  snprintf(path, sizeof path, "%s/test_hanavan_si_%ld.ini",
           dir && *dir ? dir : "/tmp", (long)getpid());
  FILE *fp = fopen(path, "w");
  if (!fp) {
    CHECK(0, "cannot write %s", path);
    return;
  }
  fprintf(fp, "[subject]\nunits = SI\n");
  for (int k = 0; k < KIP_NDIM; k++)
    fprintf(fp, "%s = %.17g\n", kip_dim_names[k], ref.dim[k]);
  fprintf(fp, "arm_spread_angle_deg = 20\n");
  fclose(fp);
  int st = kip_subject_read(path, &s);
  CHECK(st == KIP_OK, "%s", kip_error_message());
  for (int k = 0; k < KIP_NDIM; k++)
    CHECK_CLOSE(s.dim[k], ref.dim[k], 1e-15);
  CHECK_CLOSE(s.bar_diameter, ref.bar_diameter, 1e-15);
  CHECK_CLOSE(s.bar_length, ref.bar_length, 1e-15);
  CHECK_CLOSE(s.bar_density, 7850, 1e-15);
  CHECK_CLOSE(s.bar_diameter, 1.1875 * 0.0254, 1e-15);
  CHECK_CLOSE(s.arm_spread, ref.arm_spread, 1e-15);
  remove(path);
}

int main(void) {
  KIP_RUN(test_frustum_equal_radii_is_cylinder);
  KIP_RUN(test_frustum_cone);
  KIP_RUN(test_frustum_numeric);
  KIP_RUN(test_sphere);
  KIP_RUN(test_elliptical_cylinder);
  KIP_RUN(test_ellipsoid);
  KIP_RUN(test_solid_bad_input);
  KIP_RUN(test_masses_sum_to_weight);
  KIP_RUN(test_barter_groups);
  KIP_RUN(test_segment_geometry);
  KIP_RUN(test_standing_cg);
  KIP_RUN(test_links_cross_check);
  KIP_RUN(test_arm_spread);
  KIP_RUN(test_file_errors);
  KIP_RUN(test_si_units_and_bar_default);
  KIP_TEST_EXIT();
}

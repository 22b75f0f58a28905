/* kip_body: the joints' positions, the centre of mass, the mechanical
 * energy and the joints' power, against independent truths: hand values,
 * the model's own potential (computed from its constants, not from
 * positions), conservation in a passive swing and the work-energy theorem
 * on a driven one. */
#include "kip_body.h"
#include "kip_limits.h"
#include "kip_simulate.h"
#include "kip_test.h"
#include "kip_testmodel.h"

#include <stdlib.h>
#include <string.h>

/* Hanging straight down and held out horizontally to the front, by hand:
 * the CG's distance from the bar is the mass-weighted sum of each link's
 * CG distance along the straight body. */
static void test_com_by_hand(void) {
  kip_links L = kip_test_links();
  double mass = L.m1 + L.m2 + L.m3;
  double reach =
      (L.m1 * L.r1 + L.m2 * (L.l1 + L.r2) + L.m3 * (L.l1 + L.l2 + L.r3)) / mass;
  double hang[KIP_NX] = {0}, front[KIP_NX] = {M_PI / 2}, com[2];
  kip_body_com(&L, hang, com);
  CHECK_CLOSE(com[0], 0, 1e-12);
  CHECK_CLOSE(com[1], -reach, 1e-12);
  kip_body_com(&L, front, com);
  CHECK_CLOSE(com[0], reach, 1e-12);
  CHECK_CLOSE(com[1], 0, 1e-12);
}

/* docs/formats.md §7: a positive phi swings the arms toward image-right
 * (+x), each link keeps its length, and a positive theta turns the torso
 * counterclockwise from the arm line. */
static void test_points_convention(void) {
  kip_links L = kip_test_links();
  double X[KIP_NX] = {0.3, 0, 0.4, 0, -0.5, 0}, x[4], y[4];
  kip_body_points(&L, X, x, y);
  CHECK(x[KIP_BODY_SHOULDER] > 0 && y[KIP_BODY_SHOULDER] < 0, "arm %g %g", x[1],
        y[1]);
  CHECK_CLOSE(hypot(x[1], y[1]), L.l1, 1e-12);
  CHECK_CLOSE(hypot(x[2] - x[1], y[2] - y[1]), L.l2, 1e-12);
  CHECK_CLOSE(hypot(x[3] - x[2], y[3] - y[2]), 2 * L.r3, 1e-12);
  /* the cross product arm x torso is positive: counterclockwise by theta */
  double ax = x[1], ay = y[1], tx = x[2] - x[1], ty = y[2] - y[1];
  CHECK_CLOSE(atan2(ax * ty - ay * tx, ax * tx + ay * ty), 0.4, 1e-12);
  double lx = x[3] - x[2], ly = y[3] - y[2];
  CHECK_CLOSE(atan2(tx * ly - ty * lx, tx * lx + ty * ly), -0.5, 1e-12);
}

/* The whole weight at the CG's height is the model's potential energy,
 * which kip_model computes from the constants M..R, not from positions. */
static void test_com_is_the_potential(void) {
  kip_links L = kip_test_links();
  kip_consts c;
  kip_consts_from_links(&L, &c);
  unsigned long seed = 7;
  double worst = 0;
  for (int k = 0; k < 200; k++) {
    double X[KIP_NX];
    for (int i = 0; i < KIP_NX; i++)
      X[i] = kip_test_rand(&seed, -3.2, 3.2);
    double com[2];
    kip_body_com(&L, X, com);
    double weight = (L.m1 + L.m2 + L.m3) * L.g;
    worst = fmax(worst, fabs(weight * com[1] - kip_potential_energy(&c, X)));
  }
  CHECK(worst < 1e-10, "m g y_cg - V up to %g J", worst);
}

/* The spring energy is 1/2 K p^2 per stop and its slope is minus the stop
 * torque (finite differences), so it is the springs' potential. */
static void test_stop_energy(void) {
  kip_model m = kip_test_model(1);
  double X[KIP_NX] = {0, 0, -0.7, 0, 2.3, 0};
  CHECK_CLOSE(kip_stop_energy(&m, X), 0.5 * m.stops.K * (0.2 * 0.2 + 0.2 * 0.2),
              1e-9);
  double tau[2], dtau[2], h = 1e-6;
  kip_stop_torques(&m, X, tau, dtau);
  for (int j = 0; j < 2; j++) {
    double Xp[KIP_NX], Xm[KIP_NX];
    memcpy(Xp, X, sizeof Xp);
    memcpy(Xm, X, sizeof Xm);
    Xp[j ? KIP_PSI : KIP_THETA] += h;
    Xm[j ? KIP_PSI : KIP_THETA] -= h;
    double slope =
        (kip_stop_energy(&m, Xp) - kip_stop_energy(&m, Xm)) / (2 * h);
    CHECK_CLOSE(slope, -tau[j], 1e-6);
  }
  m.use_stops = 0;
  CHECK(kip_stop_energy(&m, X) == 0, "no stops, no spring energy");
}

/* No limits at all: every program level gives u = 0. */
static kip_limits zero_limits(const kip_model *m) {
  kip_limits lim;
  memset(&lim, 0, sizeof lim);
  for (int i = 0; i < KIP_NU; i++)
    lim.hi[i].cap = lim.lo[i].cap = INFINITY;
  lim.stops = m->stops;
  return lim;
}

enum { NT = 4001 };

/* A passive swing (no voluntary torque, the stops off) keeps its energy to
 * the integrator's tolerance. */
static void test_passive_conserves_energy(void) {
  kip_model m = kip_test_model(0);
  kip_limits lim = zero_limits(&m);
  kip_program p;
  memset(&p, 0, sizeof p);
  p.npieces[0] = p.npieces[1] = 1;
  double X0[KIP_NX] = {0.9, -0.5, 0.4, 1.0, -0.3, 0.8};
  double *t = malloc(sizeof *t * NT), (*X)[KIP_NX] = malloc(sizeof *X * NT);
  for (int k = 0; k < NT; k++)
    t[k] = 2.0 * k / (NT - 1);
  CHECK(kip_simulate_states(&m, &lim, &p, X0, 1e-11, 1e-11, NT, t, X) == 0,
        "simulate");
  double E0 = kip_mechanical_energy(&m, X0), worst = 0, swing = 0;
  for (int k = 0; k < NT; k++) {
    worst = fmax(worst, fabs(kip_mechanical_energy(&m, X[k]) - E0));
    swing = fmax(swing, fabs(kip_kinetic_energy(&m.c, X[k])));
  }
  CHECK(swing > 10, "the body moves: kinetic energy up to %g J", swing);
  printf("  passive: drift %g J of %g J\n", worst, swing);
  CHECK(worst < 1e-6 * swing, "energy drifts %g J of %g J", worst, swing);
  free(t), free(X);
}

/* Driven by the shoulder and hip from Table 1's initial state, which lies
 * inside the shoulder's stop (data/limits.ini), the energy's change is the
 * joints' work: E(t) - E(0) = integral of u1 theta' + u2 psi' dt. */
static void test_work_energy_theorem(void) {
  kip_model m = kip_test_model(1);
  kip_limits lim;
  CHECK(kip_limits_read("data/limits.ini", &lim) == 0, "limits");
  m.stops = lim.stops;
  kip_program p;
  memset(&p, 0, sizeof p);
  p.npieces[0] = p.npieces[1] = 2;
  p.level[0][0] = 0.9, p.level[0][1] = 0.1, p.start[0][1] = 0.6;
  p.level[1][0] = 0.2, p.level[1][1] = 0.8, p.start[1][1] = 0.9;
  p.ramp = 0.05;
  double X0[KIP_NX] = {0.34, -2.3, 0.305, -0.66, -0.087, -1.2};
  double *t = malloc(sizeof *t * NT), (*X)[KIP_NX] = malloc(sizeof *X * NT);
  for (int k = 0; k < NT; k++)
    t[k] = 1.5 * k / (NT - 1);
  CHECK(kip_simulate_states(&m, &lim, &p, X0, 1e-11, 1e-11, NT, t, X) == 0,
        "simulate");
  double E0 = kip_mechanical_energy(&m, X0), work = 0, worst = 0, scale = 0;
  double springs = 0, prev = 0;
  for (int k = 0; k < NT; k++) {
    double u[KIP_NU], P[KIP_NU];
    kip_program_controls(&lim, &p, t[k], X[k], u);
    kip_joint_power(X[k], u, P);
    if (k)
      work += 0.5 * (prev + P[0] + P[1]) * (t[k] - t[k - 1]);
    prev = P[0] + P[1];
    double dE = kip_mechanical_energy(&m, X[k]) - E0;
    worst = fmax(worst, fabs(dE - work));
    scale = fmax(scale, fabs(work));
    springs = fmax(springs, kip_stop_energy(&m, X[k]));
  }
  /* Without the springs' energy in E the balance would be off by this. */
  CHECK(springs > 1, "the stops hold up to %g J", springs);
  CHECK(scale > 50, "the joints do %g J of work", scale);
  printf("  work-energy: worst %g J, work %g J, springs %g J\n", worst, scale,
         springs);
  CHECK(worst < 1e-4 * scale && worst < 0.01 * springs,
        "E - E0 - work up to %g J (work up to %g J)", worst, scale);
  free(t), free(X);
}

int main(void) {
  KIP_RUN(test_com_by_hand);
  KIP_RUN(test_points_convention);
  KIP_RUN(test_com_is_the_potential);
  KIP_RUN(test_stop_energy);
  KIP_RUN(test_passive_conserves_energy);
  KIP_RUN(test_work_energy_theorem);
  KIP_TEST_EXIT();
}

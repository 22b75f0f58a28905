/* kip_model: the three-link kip-up model of docs/model.md §3.
 *
 * Links: 1 = both arms (bar O to shoulder A), 2 = head-neck-torso (A to hip
 * B), 3 = both legs.  Generalized coordinates q = (phi, theta, psi): phi is
 * link 1 from the downward vertical, theta link 2 relative to link 1, psi
 * link 3 relative to link 2.  State X = (phi, phi', theta, theta', psi,
 * psi'); controls u = (u1 shoulder, u2 hip), positive increasing theta and
 * psi.  Everything is SI (m, kg, N m, s, rad). */
#ifndef KIP_MODEL_H
#define KIP_MODEL_H

enum { KIP_NX = 6, KIP_NU = 2 };
enum {
  KIP_PHI = 0,
  KIP_PHI_DOT,
  KIP_THETA,
  KIP_THETA_DOT,
  KIP_PSI,
  KIP_PSI_DOT
};

/* Physical link parameters (the thesis's Figure 3 nomenclature,
 * docs/model.md §3.2). */
typedef struct kip_links {
  double l1, l2;     /* O to A, A to B (m) */
  double r1, r2, r3; /* CG distance from the proximal hinge (m) */
  double m1, m2, m3; /* kg */
  double I1, I2, I3; /* about the link's own CG, axis parallel to bar */
  double IB;         /* the bar's own inertia about its axis (kg m^2) */
  double g;          /* m/s^2 */
} kip_links;

/* The constants of eq. 2.2.1 (kg m^2 for A..J, N m for M..R). */
typedef struct kip_consts {
  double A, B, C, D, E, F, J, M, N, V, W, R;
} kip_consts;

/* Joint stops (docs/model.md §5.4): stiff torsional springs beyond a
 * range.  An infinite bound means no stop on that side. */
typedef struct kip_stops {
  double K;                  /* N m/rad */
  double theta_lo, theta_hi; /* rad */
  double psi_lo, psi_hi;     /* rad */
} kip_stops;

typedef struct kip_model {
  kip_consts c;
  kip_stops stops;
  int use_stops; /* 0: no stop torques (energy tests, verification) */
} kip_model;

void kip_consts_from_links(const kip_links *L, kip_consts *c);

/* Mass matrix M(theta, psi) of eqs. 2.2.6-2.2.9 (symmetric 3x3). */
void kip_mass_matrix(const kip_consts *c, double theta, double psi,
                     double Mq[3][3]);

/* Right sides d1..d3 without control and stop torques (velocity and
 * gravity terms); the torques enter d2, d3 additively. */
void kip_rhs_free(const kip_consts *c, const double X[KIP_NX], double d[3]);

/* The four stops, each a side of a joint's range. */
enum {
  KIP_STOP_SHOULDER_LO, /* theta below theta_lo */
  KIP_STOP_SHOULDER_HI, /* theta above theta_hi */
  KIP_STOP_HIP_LO,      /* psi below psi_lo */
  KIP_STOP_HIP_HI,      /* psi above psi_hi */
  KIP_NSTOPS
};
/* "shoulder_lo", ...: names for headers. */
extern const char *const kip_stop_names[KIP_NSTOPS];
/* How far X lies past each stop (rad, 0 where it does not); the spring
 * torque of a stop is K times its penetration.  A stop that is not there
 * (an infinite bound) has penetration 0. */
void kip_stop_penetration(const kip_stops *s, const double X[KIP_NX],
                          double pen[KIP_NSTOPS]);
/* The stop angle of stop k (rad; infinite when there is none). */
double kip_stop_angle(const kip_stops *s, int k);

/* Stop torques (shoulder, hip) at X, and their derivatives with respect to
 * theta and psi. */
void kip_stop_torques(const kip_model *m, const double X[KIP_NX], double tau[2],
                      double dtau[2]);

/* X' = f(X,u) = A(X) + B(X) u  (A includes the stop torques when enabled).
 * Bcols, when not NULL, receives B as two columns B1, B2. */
void kip_f(const kip_model *m, const double X[KIP_NX], const double u[KIP_NU],
           double Xdot[KIP_NX]);
void kip_f_split(const kip_model *m, const double X[KIP_NX], double Ax[KIP_NX],
                 double Bcols[KIP_NU][KIP_NX]);

/* Analytic Jacobians f_X (row-major 6x6) and f_u (6x2). */
void kip_jacobians(const kip_model *m, const double X[KIP_NX],
                   const double u[KIP_NU], double fX[KIP_NX][KIP_NX],
                   double fu[KIP_NX][KIP_NU]);

/* f and its Jacobians at once, as kip_f and kip_jacobians give them (to
 * the bit), sharing the mass matrix, its factor and the trigonometry. */
void kip_f_jacobians(const kip_model *m, const double X[KIP_NX],
                     const double u[KIP_NU], double Xdot[KIP_NX],
                     double fX[KIP_NX][KIP_NX], double fu[KIP_NX][KIP_NU]);

/* The second derivatives of w^T f(X, u) for a weight w (6) on the state
 * equations, over z = (X, u): H is 8 x 8, row-major, symmetric.  Only the
 * accelerations weigh (the rows X'_2k = X_2k+1 are linear); the stops'
 * springs are linear past their angles and add nothing (their kink is not
 * differentiable, as with kip_jacobians, the side being the one X is
 * on).  From the Lagrangian structure with M's derivatives up to the
 * third; a Newton step of the collocation needs it for every interval. */
void kip_f_hessian(const kip_model *m, const double X[KIP_NX],
                   const double u[KIP_NU], const double w[KIP_NX],
                   double H[KIP_NX + KIP_NU][KIP_NX + KIP_NU]);

/* Kinetic and potential energy (J), potential zero at the hinge level. */
double kip_kinetic_energy(const kip_consts *c, const double X[KIP_NX]);
double kip_potential_energy(const kip_consts *c, const double X[KIP_NX]);

/* The momentum conjugate to phi (verification model, eq. 2.3.1). */
double kip_phi_momentum(const kip_consts *c, const double X[KIP_NX]);

/* Gravity stiffness (d^2 V/dq^2) at the hanging rest state, for the
 * linearized swing. */
void kip_gravity_stiffness_at_rest(const kip_consts *c, double Kq[3][3]);

#endif

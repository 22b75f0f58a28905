/* kip_simulate: the forward simulator of the full model (docs/model.md §3,
 * with the limits and joint stops of §5.3-5.4).
 *
 * A torque program gives each control as a fraction of the range available
 * at the current state,  u_i = S_i^lo(X) + level_i(t) (S_i^hi(X) - S_i^lo(X)),
 * with level_i piecewise constant in time.  Level 0 is the lower limit, 1
 * the upper, so a program of 0s and 1s is bang-bang and any program in
 * [0, 1] respects the limits by construction. */
#ifndef KIP_SIMULATE_H
#define KIP_SIMULATE_H

#include "kip_limits.h"
#include "kip_model.h"
#include "kip_sto.h"

enum { KIP_PROGRAM_MAX = 32 };
/* Output rows a simulation may write (10 million: hours at 500 Hz). */
#define KIP_SIM_MAX_ROWS 1e7

/* Levels given at many times, linear between them: the controls of a
 * minimum-time solution as fractions of their ranges. */
typedef struct kip_level_table {
  size_t n;
  double *t;             /* n increasing times, t[0] = 0 */
  double *level[KIP_NU]; /* n each */
  char *source;          /* the solution file they came from */
} kip_level_table;

typedef struct kip_program {
  int npieces[KIP_NU];
  double start[KIP_NU][KIP_PROGRAM_MAX]; /* s, start[i][0] = 0 */
  double level[KIP_NU][KIP_PROGRAM_MAX]; /* fraction of the range */
  /* s: a level change takes this long, linearly from its start time (a
   * muscle's activation time); 0 switches at once. */
  double ramp;
  /* Not NULL: the levels come from this table instead of the pieces
   * (owned by the program: kip_program_free). */
  kip_level_table *table;
} kip_program;

void kip_program_free(kip_program *p);

/* level_i(t), right-continuous at the switches (continuous with a ramp). */
double kip_program_level(const kip_program *p, int i, double t);

/* The "perturbed performer" of a sample motion: the body that made the
 * motion differs from the model a stage later assumes (inertia scale
 * factors), and the torso flexes, so the torso tape deviates from the
 * shoulder-hip line by a smooth bump flex(t) = amp sin^2(pi (t-t0)/(t1-t0))
 * on [t0, t1] (seen as theta + flex and psi - flex on film). */
typedef struct kip_performer {
  double I_scale[3];                 /* multiplies I1, I2, I3 */
  double flex_amp, flex_t0, flex_t1; /* rad, s, s; amp 0: none */
  double activation_time;            /* s: the program's ramp */
  double strength; /* the torque limits times this (1: as given) */
} kip_performer;

/* The bounds of lim times s (s > 0): the polynomials and caps scaled, so
 * that the sign clipping stays where it was. */
void kip_limits_scale(kip_limits *lim, double s);

typedef struct kip_sim_opts {
  double t_end;  /* s */
  double dt_out; /* s between output rows */
  double rtol, atol;
} kip_sim_opts;

/* A program file: [initial] phi ... psi_dot (rad, rad/s); [shoulder] and
 * [hip] with `start = ...` (s) and `level = ...`, or instead [controls]
 * solution = FILE (a minimum-time solution whose controls, as fractions of
 * its own limits, become a level table); [simulation] t_end, rate (Hz);
 * optional [performer] I1_scale.. I3_scale, flex_deg, flex_start,
 * flex_end, activation_time (s; sets the program's ramp), strength.  The
 * caller frees p (kip_program_free). */
int kip_program_read(const char *path, kip_program *p, double X0[KIP_NX],
                     kip_sim_opts *opts, kip_performer *perf);

/* Integrate from X0 and write the motion: time, phi, phi_dot, phi_ddot,
 * theta, theta_dot, theta_ddot, psi, psi_dot, psi_ddot, u1, u2 and the
 * model's own theta_link, psi_link (without the torso flex). */
int kip_simulate(const kip_model *m, const kip_limits *lim,
                 const kip_program *p, const double X0[KIP_NX],
                 const kip_sim_opts *opts, const kip_performer *perf,
                 kip_sto *out);

/* The same integration reporting only the state at the end, optionally at
 * many times (for searches): states[k] = X(times[k]), times increasing. */
int kip_simulate_states(const kip_model *m, const kip_limits *lim,
                        const kip_program *p, const double X0[KIP_NX],
                        double rtol, double atol, int ntimes,
                        const double *times, double (*states)[KIP_NX]);

/* The controls a program applies at state X and time t. */
void kip_program_controls(const kip_limits *lim, const kip_program *p, double t,
                          const double X[KIP_NX], double u[KIP_NU]);

#endif

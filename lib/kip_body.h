/* kip_body: what a biomechanist reads off the model's state (docs/model.md
 * §3): where the joints are, the centre of mass, the energy stored in the
 * joint stops' springs, the total mechanical energy and the power at each
 * joint.  Positions are in metres about the bar, x toward the performer's
 * front (image-right), y up (docs/formats.md §7): hanging straight down,
 * phi = theta = psi = 0, every link points along -y. */
#ifndef KIP_BODY_H
#define KIP_BODY_H

#include "kip_model.h"

/* The points of the stick figure, in this order. */
enum {
  KIP_BODY_BAR,      /* O, the hands on the bar: (0, 0) */
  KIP_BODY_SHOULDER, /* A, l1 from O along link 1 */
  KIP_BODY_HIP,      /* B, l2 from A along link 2 */
  KIP_BODY_FEET,     /* the legs drawn to twice their CG distance r3 (the
                        model has no leg length, only r3) */
  KIP_BODY_NPOINTS
};

/* The stick figure's points at state X (only the angles are read). */
void kip_body_points(const kip_links *L, const double X[KIP_NX],
                     double x[KIP_BODY_NPOINTS], double y[KIP_BODY_NPOINTS]);

/* The whole body's centre of mass (the three links' CGs weighted by their
 * masses), com[0] = x, com[1] = y. */
void kip_body_com(const kip_links *L, const double X[KIP_NX], double com[2]);

/* The energy the joint stops' springs hold at X: 1/2 K p^2 per stop for
 * its penetration p (J; 0 without stops, m->use_stops == 0).  The stop
 * torque -K p is minus its derivative, so it is the springs' potential. */
double kip_stop_energy(const kip_model *m, const double X[KIP_NX]);

/* Kinetic + gravitational potential + stop springs' energy (J). */
double kip_mechanical_energy(const kip_model *m, const double X[KIP_NX]);

/* The power the voluntary torques put in at each joint (W): shoulder
 * u1 theta', hip u2 psi' (torque times the joint's relative angular
 * velocity).  Their sum is dE/dt of kip_mechanical_energy along the model's
 * motion: the work-energy theorem, the stops' springs being inside E. */
void kip_joint_power(const double X[KIP_NX], const double u[KIP_NU],
                     double power[KIP_NU]);

#endif

/* direct_ms: the multiple-shooting defect of one mesh interval, with the
 * control linear across it, and its Jacobian from the variational
 * equations.
 *
 * On [t_k, t_k + h], h = tf D, the state is integrated (direct_rk.h) from x0
 * with u linear from u0 to u1, exactly the control ocp_replay integrates:
 *
 *   defect = x1 - X(t_k + h; x0, u0, u1, tf)
 *
 * (the sign of direct_hs's, so the multipliers mean the same).
 *
 * Why shooting for the kip-up: its terminal state is extremely sensitive to
 * local errors (the joint stops are stiff springs the optimum leans on;
 * the replay of a sound control at rtol 1e-10 and 1e-11 differs by 1e-5),
 * so a collocation rule, however refined, leaves a replay error orders
 * above 1e-3 unless the mesh has thousands of nodes.  Integrating each
 * interval to rtol 1e-10 makes the NLP's defects the replay's own local
 * errors.  The Jacobian columns x0, u0, u1, tf are the sensitivities,
 * the derivatives of the integrator's own steps (11 directions for the
 * kip-up, the steps set by the state's error test); the x1 columns are I. */
#ifndef DIRECT_MS_H
#define DIRECT_MS_H

#include "problem/ocp.h"

typedef struct direct_ms direct_ms;

int direct_ms_create(direct_ms **ms, const ocp *p, double rtol);
void direct_ms_free(direct_ms *ms);

/* Instance i of ms for a worker thread (i = 0 is ms itself; the others are
 * created on first use, with ms's problem and tolerance, and freed with
 * ms).  Each interval is integrated from a fresh start and ms holds no
 * state while integrating, so every instance is ms itself, and the defect
 * and Jacobian do not depend on the thread that computes them. */
int direct_ms_instance(direct_ms *ms, int i, direct_ms **out);

/* rtol: the integrator's relative and absolute tolerance for the state. */
/* The defect (nx) of the interval of normalized length D at final time tf;
 * J, when not NULL, the nx x (2 (nx + nu) + 1) row-major Jacobian with
 * columns x0, u0, x1, u1, tf (direct_hs_defect's layout). */
int direct_ms_defect(direct_ms *ms, const double *x0, const double *u0,
                     const double *x1, const double *u1, double tf, double D,
                     double *defect, double *J);

/* The state at normalized time a in [0, 1] of that interval, from x0 with
 * u linear from u0 to u1: what a refined mesh's new node inherits, so that
 * the refined start has the old solution's defects. */
int direct_ms_state_at(direct_ms *ms, const double *x0, const double *u0,
                       const double *u1, double tf, double D, double a,
                       double *x);

#endif

/* direct_mesh: normalized meshes for the collocation and the
 * transfer of an iterate (with its multipliers) to a refined mesh. */
#ifndef DIRECT_MESH_H
#define DIRECT_MESH_H

#include "direct_nlp.h"

/* tau = 0, 1/m, ..., 1 (m intervals) into an allocated point of m+1 nodes. */
void direct_mesh_uniform(direct_point *d);

/* out = old with nodes added at the normalized times pts[0..npts) (any
 * order; points outside (0, 1), or within 1e-12 of a node or of each other,
 * are dropped).  Old nodes keep their values; new nodes get states by cubic
 * Hermite interpolation with f as the rate (as ocp_solution_write
 * interpolates), controls linearly (as the replay does), defect multipliers
 * those of the interval they came from (they approximate -lambda, which
 * does not depend on the mesh), and limit multipliers as densities per unit
 * tau (they scale with the node's share of the mesh), so a warm start
 * begins near the old solution's KKT point. */
int direct_mesh_insert(const ocp *p, const direct_point *old, const double *pts,
                       size_t npts, direct_point *out);

#endif

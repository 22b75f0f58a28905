/* direct_guess: a starting iterate for the collocation NLP when nothing
 * better is known. */
#ifndef DIRECT_GUESS_H
#define DIRECT_GUESS_H

#include "direct_nlp.h"

/* On d's mesh (tau set) with final time tf: every (position, rate) pair of
 * states -- found from the dynamics, where x_i' = x_{i+1} exactly -- follows
 * the cubic that meets both ends in value and rate, so the guess is
 * kinematically consistent; other states run linearly.  The controls are
 * the least-squares fit of f_u u = x'_guess - f(x, 0) at each node, clipped
 * to the limits.  Multipliers zero (a cold start). */
int direct_guess(const ocp *p, double tf, direct_point *d);

/* From a solution file (mintime.sto of any method: time, the states by
 * their names, u1, u2) on d's mesh (tau set): t_f its last time, states
 * and controls interpolated linearly, the controls clipped to the limits
 * at the interpolated states.  Multipliers zero.  Errors name the file. */
int direct_guess_file(const ocp *p, const char *path, direct_point *d);

#endif

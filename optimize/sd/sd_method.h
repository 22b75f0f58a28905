/* The Formulation 1 method (sd_f1.c), called by method_sd1. */
#ifndef SD_METHOD_H
#define SD_METHOD_H

#include "problem/methods.h"

int sd1_method(const ocp *p, const method_opts *o, ocp_solution *sol,
               ocp_history *hist, ocp_notes *notes);

#endif

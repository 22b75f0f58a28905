/* Fuzz target: torque-program files (lib/kip_simulate.c), what
 * `kip-optimize simulate --program` reads. */
#include "fuzz.h"

#include "kip_simulate.h"

#include <math.h>

KIP_FUZZ_TARGET(program) {
  const char *path = kip_fuzz_file("program.ini", data, size);
  kip_program p;
  kip_sim_opts o;
  kip_performer perf;
  double X0[KIP_NX];
  memset(&perf, 0, sizeof perf);
  int st = kip_program_read(path, &p, X0, &o, &perf);
  if (st) {
    kip_fuzz_refusal(st, path);
    return 0;
  }
  kip_fuzz_require(o.t_end > 0 && o.dt_out > 0 && isfinite(o.dt_out),
                   "positive duration and step");
  /* kip_simulate counts its rows in an int. */
  kip_fuzz_require(o.t_end / o.dt_out < 1e9, "a countable number of rows");
  for (int i = 0; i < KIP_NU; i++) {
    kip_fuzz_require(p.npieces[i] >= 1 && p.npieces[i] <= KIP_PROGRAM_MAX,
                     "pieces");
    for (int k = 0; k <= 16; k++) {
      double lv = kip_program_level(&p, i, k * (o.t_end / 16));
      kip_fuzz_require(lv >= 0 && lv <= 1, "levels in [0, 1]");
    }
  }
  kip_program_free(&p);
  return 0;
}

/* Fuzz target: kip-synth's scene file (synth/scene.c). */
#include "fuzz.h"

#include "../../synth/synth.h"

#include <math.h>

KIP_FUZZ_TARGET(scene) {
  const char *path = kip_fuzz_file("scene.ini", data, size);
  synth_scene sc;
  int st = synth_scene_read(path, &sc);
  if (st) {
    kip_fuzz_refusal(st, path);
    return 0;
  }
  kip_fuzz_require(sc.width >= 16 && sc.height >= 16 && sc.subframes >= 1 &&
                       sc.frame_rate > 0 && sc.strobe_hz > 0 &&
                       isfinite(sc.ppm),
                   "scene in range");
  return 0;
}

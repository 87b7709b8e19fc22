/* A minimal host: open a session, measure the target, aim at a nominal point and measure there.
 *
 *   cc -std=c99 host_example.c -I<prefix>/include -L<prefix>/lib -lomnimeter_plugin
 *   ./a.out share/sessions/fake-demo.json
 *
 * CI builds and runs it against the fake demo session (tests/plugin/CMakeLists.txt). */
#include <stdio.h>

#include "omnimeter/omnimeter.h"

int main(int argc, char** argv) {
  const char* config = argc > 1 ? argv[1] : "share/sessions/fake-demo.json";
  const double nominal_mm[3] = {100.0, -50.0, 2000.0};
  omnimeter_session* s = NULL;
  omnimeter_point p;
  omnimeter_status st;

  /* 1. The library the host loaded must speak the ABI the host was compiled against. */
  if (omnimeter_abi_version() != OMNIMETER_ABI_VERSION) {
    fprintf(stderr, "omnimeter ABI %u, expected %d\n", omnimeter_abi_version(),
            OMNIMETER_ABI_VERSION);
    return 1;
  }
  /* 2. Open: on failure the reason is omnimeter_last_error(NULL) on this thread. */
  if (omnimeter_open(config, &s) != OMNIMETER_OK) {
    fprintf(stderr, "cannot open %s: %s\n", config, omnimeter_last_error(NULL));
    return 1;
  }
  /* 3. Measure where the stage points now; struct_size tells the library our struct's size. */
  p.struct_size = sizeof p;
  st = omnimeter_measure_point(s, &p);
  if (st == OMNIMETER_OK) {
    printf("point in %s: %.4f %.4f %.4f mm, var_x %.6f mm^2, pan %.5f deg, %d dots\n", p.frame_name,
           p.xyz_mm[0], p.xyz_mm[1], p.xyz_mm[2], p.cov_mm2[0], p.pan_deg, (int)p.dots_used);
  } else {
    fprintf(stderr, "measure failed (%s): %s\n", omnimeter_status_name(st),
            omnimeter_last_error(s));
  }
  /* 4. Aim at a nominal point, then measure the target there. */
  st = omnimeter_measure_at(s, nominal_mm, &p);
  if (st != OMNIMETER_OK) {
    fprintf(stderr, "measure_at failed (%s): %s\n", omnimeter_status_name(st),
            omnimeter_last_error(s));
    omnimeter_close(s);
    return 1;
  }
  printf("at nominal: %.4f %.4f %.4f mm (frame %lld)\n", p.xyz_mm[0], p.xyz_mm[1], p.xyz_mm[2],
         (long long)p.frame_id);
  omnimeter_close(s);
  return 0;
}

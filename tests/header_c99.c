/* The public header compiles as strict C99 and its entry points link from C. */
#include "prt.h"
#include "prt_homework.h"

#include <stdio.h>
#include <string.h>

int main(void) {
  prt_context_desc desc = {sizeof desc};
  double y[9];
  (void)desc;
  if (strcmp(prt_status_string(PRT_ERROR_IO), "PRT_ERROR_IO") != 0) return 1;
  if (prt_sh_count(2) != 9) return 1;
  if (prt_sh_eval(2, 0.0, 0.0, 1.0, y) != PRT_OK) return 1;
  printf("prt %s from C99: Y00 = %.6f\n", prt_version(), y[0]);
  return 0;
}

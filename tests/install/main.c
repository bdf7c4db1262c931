#include <prt.h>
#include <stdio.h>

int main(void) {
  prt_context* ctx = NULL;
  float white[4 * 4 * 3];
  prt_image faces[6];
  double light[3];
  prt_project_desc desc = {sizeof desc};
  int i;
  for (i = 0; i < 4 * 4 * 3; ++i) white[i] = 1.0f;
  for (i = 0; i < 6; ++i) {
    faces[i].pixels = white;
    faces[i].width = faces[i].height = 4;
    faces[i].channels = 3;
    faces[i].row_stride = 0;
  }
  desc.order = 0;
  if (prt_context_create(NULL, &ctx) != PRT_OK) {
    fprintf(stderr, "%s\n", prt_last_error(NULL));
    return 1;
  }
  if (prt_env_project_cube(ctx, faces, &desc, light) != PRT_OK) {
    fprintf(stderr, "%s\n", prt_last_error(ctx));
    return 1;
  }
  prt_context_destroy(ctx);
  printf("L00 = %.9f (expected 2 sqrt(pi) = 3.544907702)\n", light[0]);
  /* float basis: Y00 carries float rounding (6e-8 relative); allow 1e-6 */
  return (light[0] > 3.544904 && light[0] < 3.544911) ? 0 : 1;
}

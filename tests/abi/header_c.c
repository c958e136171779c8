/* Compiled as C89 and C99 with -Wall -Wextra -pedantic -Werror: the umbrella header must
 * be clean in every C a lab might use. */
#include "otforce/otforce.h"

int otf_header_test_uses(void);
int otf_header_test_uses(void) {
    otf_frames_options options;
    options.struct_size = (uint32_t)sizeof options;
    return (int)options.struct_size + OTF_OK + OTF_FRAME_HAPTIC_MM + OTF_WALL_PERPENDICULAR;
}

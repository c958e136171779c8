/* Compiled as C89, C99 and (renamed by the compiler flag) C++17 with -Wall -Wextra
 * -pedantic -Werror: the drivers' umbrella header must be as clean as libotforce's. */
#include "otforce/drivers.h"

int otf_drivers_header_test_uses(void);
int otf_drivers_header_test_uses(void) {
    otf_stage_options options;
    options.struct_size = (uint32_t)sizeof options;
    return (int)options.struct_size + OTF_AXIS_Z + OTF_E_IO;
}

// C entry points of otforce/device.h. The thread message is this library's own copy of
// the otf::thread_last_error() that libotforce keeps for its calls.
#include "capi/guard.hpp"
#include "otforce/device.h"

extern "C" {

OTF_API const char* otf_drivers_last_error(void) { return otf::thread_last_error().c_str(); }

OTF_API int otf_drivers_last_error_copy(char* buf, size_t buf_len) {
    return otf::thread_last_error().copy_to(buf, buf_len);
}

}  // extern "C"

// Compiled as C++17 with -Wall -Wextra -pedantic -Werror: the C header must also be a
// clean C++ header, with C linkage.
#include "otforce/otforce.h"

#include <type_traits>

static_assert(std::is_same<decltype(&otf_strerror), const char* (*)(int)>::value,
              "otf_strerror keeps its C signature");

int otf_header_test_uses() {
    otf_frames_options options{};
    options.struct_size = sizeof options;
    return static_cast<int>(options.struct_size) + OTF_OK;
}

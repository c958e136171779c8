// Where the tools find their helper files at run time: beside the executable (the build
// tree) and in the installed tree, at OTF_MODULE_DIR_FROM_BIN relative to the executable's
// folder (CMake sets it from the install layout, so the tree stays relocatable).
#pragma once

#include <string>
#include <vector>

namespace otf::cli {

// The folder of the running executable (from /proc/self/exe), without a trailing slash.
std::string executable_dir();

// The paths to try, in order, for a module or helper program called `name`.
std::vector<std::string> module_candidates(const std::string& name);

// The function `symbol` of the module `name` (dlopen on first use); a module that cannot be
// found or lacks it is a std::runtime_error listing what was tried, `what` saying which.
void* module_function(const std::string& name, const char* symbol, const std::string& what);

// Ends the BLAS library's worker threads if it started any at load time (they busy-wait;
// a BLAS call would start them again); nothing without OpenBLAS.
void stop_idle_blas_threads();

}  // namespace otf::cli

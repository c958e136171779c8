#include "cli/modules.hpp"

#include <dlfcn.h>
#include <unistd.h>

#include <climits>
#include <stdexcept>

namespace otf::cli {

std::string executable_dir() {
    char buffer[PATH_MAX];
    const ssize_t n = readlink("/proc/self/exe", buffer, sizeof buffer - 1);
    if (n <= 0) return ".";
    const std::string path(buffer, static_cast<std::size_t>(n));
    const std::size_t slash = path.rfind('/');
    return slash == std::string::npos ? "." : path.substr(0, slash);
}

std::vector<std::string> module_candidates(const std::string& name) {
    const std::string dir = executable_dir();
    return {dir + "/" + name, dir + "/" + OTF_MODULE_DIR_FROM_BIN + "/" + name};
}

void* module_function(const std::string& name, const char* symbol, const std::string& what) {
    std::string tried;
    for (const std::string& path : module_candidates(name)) {
        void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (handle == nullptr) {
            tried += "\n  " + std::string(dlerror());
            continue;
        }
        if (void* function = dlsym(handle, symbol)) return function;
        tried += "\n  " + path + ": no " + symbol;
    }
    throw std::runtime_error("cannot load " + what + " " + name + ":" + tried);
}

void stop_idle_blas_threads() {
    // OpenBLAS (behind OpenCV's LAPACK on Debian) starts its worker threads when it is
    // loaded, and each spins on sched_yield for 2^28 cycles (OPENBLAS_THREAD_TIMEOUT,
    // driver/others/blas_server.c) before it sleeps: a tenth of a second of a core that
    // the tool's own work needs. The tools call no BLAS themselves; a BLAS call (from
    // OpenCV) starts them again.
    using Shutdown = int (*)();
    if (auto shutdown = reinterpret_cast<Shutdown>(dlsym(RTLD_DEFAULT, "blas_thread_shutdown_"))) shutdown();
}

}  // namespace otf::cli

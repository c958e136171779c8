// libFuzzer target: otf-teleop's task reader on arbitrary bytes. A task comes out whole
// (a trapped id, and a goal or a valid site of finite angles) or an InputError does.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cli/cli.hpp"
#include "otf-teleop/task.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    try {
        const otf::teleop::Task task =
            otf::teleop::parse_task(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
        if (task.has_goal) {
            if (!task.goal_um.allFinite()) std::abort();
        } else {
            if (task.angles_deg.empty() || task.site >= task.angles_deg.size()) std::abort();
            for (double a : task.angles_deg)
                if (!std::isfinite(a)) std::abort();
        }
    } catch (const otf::cli::InputError&) {
        // refused, with a message: correct
    }
    return 0;
}

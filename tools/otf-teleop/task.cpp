#include "otf-teleop/task.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli/cli.hpp"

namespace otf::teleop {

Task parse_task(const std::string& json_text, const std::string& where) {
    using otf::cli::InputError;
    nlohmann::json root;
    try {
        root = nlohmann::json::parse(json_text);
    } catch (const nlohmann::json::exception& e) {
        throw InputError(where + ": not JSON: " + e.what());
    }
    if (!root.is_object()) throw InputError(where + ": not a JSON object");
    auto whole = [&](const char* key, bool required) -> std::int32_t {
        if (!root.contains(key)) {
            if (required) throw InputError(where + ": missing \"" + key + "\"");
            return 0;
        }
        const nlohmann::json& v = root[key];
        if (!v.is_number() || v.get<double>() != std::floor(v.get<double>()) || std::fabs(v.get<double>()) > 1e9)
            throw InputError(where + ": \"" + key + "\" must be a whole number");
        return static_cast<std::int32_t>(v.get<double>());
    };
    auto numbers = [&](const char* key) {
        std::vector<double> out;
        if (!root.contains(key)) return out;
        if (!root[key].is_array()) throw InputError(where + ": \"" + key + "\" must be an array of numbers");
        for (const nlohmann::json& e : root[key]) {
            if (!e.is_number() || !std::isfinite(e.get<double>()))
                throw InputError(where + ": \"" + key + "\" must hold finite numbers");
            out.push_back(e.get<double>());
        }
        return out;
    };
    Task task;
    task.trapped_id = whole("trapped_id", true);
    const std::vector<double> goal = numbers("goal_um");
    if (!goal.empty()) {
        if (goal.size() != 3) throw InputError(where + ": \"goal_um\" must hold 3 numbers");
        task.has_goal = true;
        task.goal_um = Eigen::Vector3d(goal[0], goal[1], goal[2]);
        return task;
    }
    task.anchor_id = whole("anchor_id", true);
    task.angles_deg = numbers("angles_deg");
    if (task.angles_deg.empty()) throw InputError(where + ": \"angles_deg\" needs at least one angle");
    const std::int32_t site = whole("site", false);
    if (site < 0 || static_cast<std::size_t>(site) >= task.angles_deg.size())
        throw InputError(where + ": \"site\" must index \"angles_deg\"");
    task.site = static_cast<std::size_t>(site);
    return task;
}

Task read_task(const std::string& path) {
    // A task is a few lines: read at most 64 KiB, so an endless stream (/dev/zero, a FIFO
    // that never closes) is refused at once instead of filling the memory.
    constexpr std::size_t limit = 64 * 1024;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw otf::cli::InputError(path + ": cannot open");
    std::string text(limit + 1, '\0');
    in.read(&text[0], static_cast<std::streamsize>(text.size()));
    text.resize(static_cast<std::size_t>(in.gcount()));
    if (text.size() > limit) throw otf::cli::InputError(path + ": larger than 64 KiB: not a task file");
    if (text.find('\0') != std::string::npos) throw otf::cli::InputError(path + ": holds a NUL byte: not a task file");
    return parse_task(text, path);
}

}  // namespace otf::teleop

#include "cli/device_cli.hpp"

#include <cerrno>
#include <cstdlib>

#include "otforce/drivers.h"

namespace otf::cli {

namespace {
double strict_number(const std::string& text, const std::string& what) {
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE)
        throw UsageError(what + " takes a number, not '" + text + "'");
    return value;
}
}  // namespace

DeviceCommand parse_device_command(const std::vector<std::string>& argv,
                                   const std::vector<std::pair<std::string, int>>& commands) {
    if (argv.empty()) throw UsageError("no device URI given");
    if (argv.size() < 2) throw UsageError("no command given");
    DeviceCommand out{argv[0], argv[1], {}, {}};
    int wanted = -1;
    for (const auto& c : commands)
        if (c.first == out.command) wanted = c.second;
    if (wanted < 0) throw UsageError("unknown command '" + out.command + "'");
    std::size_t i = 2;
    for (; i < argv.size() && static_cast<int>(out.numbers.size()) < wanted; ++i) {
        if (argv[i].rfind("--", 0) == 0) break;
        out.numbers.push_back(strict_number(argv[i], out.command));
    }
    if (static_cast<int>(out.numbers.size()) != wanted)
        throw UsageError(out.command + " takes " + std::to_string(wanted) + " numbers");
    out.rest.assign(argv.begin() + static_cast<std::ptrdiff_t>(i), argv.end());
    return out;
}

void check_device(int status) {
    if (status != OTF_OK) check(status, otf_drivers_last_error());
}

std::vector<double> number_list(const std::string& text, const std::string& option) {
    std::vector<double> out;
    std::size_t start = 0;
    while (start <= text.size()) {
        const std::size_t comma = text.find(',', start);
        const std::size_t end = comma == std::string::npos ? text.size() : comma;
        out.push_back(strict_number(text.substr(start, end - start), "--" + option));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    return out;
}

}  // namespace otf::cli

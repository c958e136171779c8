// What the device tools (otf-stage, otf-haptic) share on top of cli.hpp: the command line
// "TOOL URI COMMAND [NUMBERS...] [--options]" and status checks against
// libotforce_drivers' thread message.
#pragma once

#include <string>
#include <vector>

#include "cli/cli.hpp"

namespace otf::cli {

struct DeviceCommand {
    std::string uri;
    std::string command;
    std::vector<double> numbers;     // the positional numbers after the command
    std::vector<std::string> rest;   // the --options, for Args
};

// Splits argv (without the program name); `numbers` is how many positionals each command
// takes. Unknown commands and wrong counts are usage errors.
DeviceCommand parse_device_command(const std::vector<std::string>& argv,
                                   const std::vector<std::pair<std::string, int>>& commands);

// check() with the message of the failing libotforce_drivers call.
void check_device(int status);

// "1,2.5,4" -> {1, 2.5, 4}; anything else is a usage error naming `option`.
std::vector<double> number_list(const std::string& text, const std::string& option);

}  // namespace otf::cli

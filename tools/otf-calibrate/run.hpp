// otf-calibrate run: a whole escape-force calibration on the simulated rig.
#pragma once

#include "cli/cli.hpp"

namespace otf::calibrate {

cli::Report run(const cli::Args& args);

}  // namespace otf::calibrate

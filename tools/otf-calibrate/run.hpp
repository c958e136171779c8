// otf-calibrate run and run-active: whole calibrations on the simulated rig.
#pragma once

#include "cli/cli.hpp"

namespace otf::calibrate {

cli::Report run(const cli::Args& args);
// otf-calibrate run-active: an active calibration recorded on the simulated rig.
cli::Report run_active(const cli::Args& args);

}  // namespace otf::calibrate

// otf-calibrate's data commands: escape ramps, the height fit and the power spectrum.
#pragma once

#include "cli/cli.hpp"

namespace otf::calibrate {

cli::Report escape(const cli::Args& args, const std::string& input);
cli::Report heights(const cli::Args& args, const std::string& input);
cli::Report psd(const cli::Args& args, const std::string& input);

}  // namespace otf::calibrate

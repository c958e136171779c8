// otf-calibrate's data commands: escape ramps, the height fit and the power spectrum.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "cli/table.hpp"

namespace otf::calibrate {

// Escape-ramp samples in the columns of the ramp CSV (ramp,t_s,stage_velocity_um_s,
// offset_x_um,offset_y_um); a NaN offset marks a lost bead.
struct EscapeSamples {
    std::vector<std::int32_t> ramp;
    std::vector<double> t_s, stage_velocity_um_s, offset_x_um, offset_y_um;
};

cli::Report escape(const cli::Args& args, const std::string& input);
// The escape fit of samples, with the options of `command` (escape or run). The drag is
// taken ramp_height_um above the glass (0: in bulk); escape reads it from --ramp-height-um,
// run passes the height its world put the bead at.
cli::Report escape_fit(const cli::Args& args, const EscapeSamples& samples, const std::string& command,
                       double ramp_height_um);
cli::Report heights(const cli::Args& args, const std::string& input);
// psd.cpp: passive and active power-spectrum calibration.
cli::Report psd(const cli::Args& args, const std::string& input);
cli::Report active(const cli::Args& args, const std::string& input);
// The same fits of a table already in memory (run-active's recording); `input` names it.
cli::Report calibrate_table(const cli::Args& args, const cli::Table& table, const std::string& input, bool active);

}  // namespace otf::calibrate

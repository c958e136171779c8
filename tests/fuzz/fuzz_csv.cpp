// libFuzzer target: the tools' CSV reader (tools/cli/csv.hpp) on arbitrary bytes. Every
// input must be read or refused with an InputError; nothing else may escape, and every
// number read must be finite or an explicit missing value.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "cli/cli.hpp"
#include "cli/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::string path = "/tmp/otf-fuzz-csv-" + std::to_string(getpid()) + ".csv";
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f == nullptr) return 0;
    std::fwrite(data, 1, size, f);
    std::fclose(f);
    try {
        const otf::cli::Csv csv = otf::cli::Csv::read(
            path, {{"ramp", true, false}, {"t_s", true, false}, {"offset_x_um", false, true}});
        for (const char* name : {"ramp", "t_s"})
            for (double v : csv.column(name))
                if (!std::isfinite(v)) std::abort();  // a required number must be a number
    } catch (const otf::cli::InputError&) {
        // refused with a message naming the file, line and column: correct
    }
    return 0;
}

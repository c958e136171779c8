// Reading the tools' CSV input: a header row naming the columns, then one row of numbers
// per line. Every problem is an InputError naming the file, the line and the column, so a
// lab can fix its file instead of guessing.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <vector>

namespace otf::cli {

struct CsvColumn {
    std::string name;
    bool required = true;
    bool empty_is_nan = false;  // an empty cell means "missing" (e.g. a lost bead), read as NaN
};

class Csv {
public:
    // Reads `path`; the header must name every required column (others are ignored).
    // Shows a progress bar on a terminal while reading a large file.
    static Csv read(const std::string& path, const std::vector<CsvColumn>& columns);

    bool has(const std::string& name) const { return values_.count(name) != 0; }
    const std::vector<double>& column(const std::string& name) const;
    std::size_t rows() const { return lines_.size(); }
    // "FILE:LINE" of a data row, for errors found after reading.
    std::string where(std::size_t row) const;

private:
    std::string path_;
    std::map<std::string, std::vector<double>> values_;
    std::vector<std::size_t> lines_;  // file line of each data row
};

}  // namespace otf::cli

#include "cli/csv.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "cli/cli.hpp"
#include "cli/progress.hpp"

namespace otf::cli {

namespace {

std::string trim(const std::string& text) {
    const std::size_t first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos) return "";
    return text.substr(first, text.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> split(const std::string& line) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    for (;;) {
        const std::size_t comma = line.find(',', start);
        cells.push_back(trim(line.substr(start, comma - start)));
        if (comma == std::string::npos) return cells;
        start = comma + 1;
    }
}

}  // namespace

Csv Csv::read(const std::string& path, const std::vector<CsvColumn>& columns) {
    std::error_code ignored;
    if (std::filesystem::is_directory(path, ignored))
        throw InputError(path + ": is a directory, not a CSV file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(path + ": cannot open the file for reading");
    in.seekg(0, std::ios::end);
    const auto size = static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0));
    in.seekg(0);
    Progress progress("reading " + path, size);

    Csv csv;
    csv.path_ = path;
    std::string line;
    std::size_t line_number = 0;
    // The header: the first line that is not empty.
    std::vector<std::string> header;
    while (header.empty() && std::getline(in, line)) {
        ++line_number;
        if (!trim(line).empty()) header = split(line);
    }
    if (header.empty()) throw InputError(path + ": the file is empty; it needs a header row");
    std::vector<int> index(columns.size(), -1);  // header position of each wanted column
    for (std::size_t c = 0; c < columns.size(); ++c) {
        for (std::size_t h = 0; h < header.size(); ++h)
            if (header[h] == columns[c].name) index[c] = static_cast<int>(h);
        if (index[c] < 0 && columns[c].required)
            throw InputError(path + ":" + std::to_string(line_number) + ": missing column '" +
                             columns[c].name + "' in the header");
        if (index[c] >= 0) csv.values_[columns[c].name];
    }
    while (std::getline(in, line)) {
        ++line_number;
        if (line_number % 4096 == 0) progress.update(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)));
        if (trim(line).empty()) continue;
        const std::vector<std::string> cells = split(line);
        const std::string where = path + ":" + std::to_string(line_number);
        if (cells.size() != header.size())
            throw InputError(where + ": " + std::to_string(cells.size()) + " fields; the header has " +
                             std::to_string(header.size()));
        for (std::size_t c = 0; c < columns.size(); ++c) {
            if (index[c] < 0) continue;
            const std::string& cell = cells[static_cast<std::size_t>(index[c])];
            const std::string at = where + ", column " + std::to_string(index[c] + 1) + " (" +
                                   columns[c].name + ")";
            double value = std::nan("");
            if (cell.empty()) {
                if (!columns[c].empty_is_nan) throw InputError(at + ": the field is empty");
            } else {
                char* end = nullptr;
                errno = 0;
                value = std::strtod(cell.c_str(), &end);
                if (end == cell.c_str() || *end != '\0')
                    throw InputError(at + ": '" + cell + "' is not a number");
                if (!std::isfinite(value) || errno == ERANGE)
                    throw InputError(at + ": '" + cell + "' is not a finite number");
            }
            csv.values_[columns[c].name].push_back(value);
        }
        csv.lines_.push_back(line_number);
    }
    if (in.bad()) throw InputError(path + ": read error after line " + std::to_string(line_number));
    return csv;
}

const std::vector<double>& Csv::column(const std::string& name) const { return values_.at(name); }

std::string Csv::where(std::size_t row) const {
    return path_ + ":" + std::to_string(row < lines_.size() ? lines_[row] : 0);
}

}  // namespace otf::cli

#include "cli/table.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <stdexcept>
#include <system_error>

#include "cli/cli.hpp"
#include "cli/modules.hpp"

namespace otf::cli {

namespace {

std::string lower(std::string text) {
    std::transform(text.begin(), text.end(), text.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
}

std::string joined(const std::vector<std::string>& names) {
    std::string out;
    for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}

bool all_digits(const std::string& text) {
    return !text.empty() && std::all_of(text.begin(), text.end(), [](unsigned char c) { return std::isdigit(c); });
}

bool is_file(const std::string& path) {
    struct stat st {};
    return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

TableRequest table_request(const Args& args, std::vector<ColumnSpec> columns) {
    TableRequest request;
    request.columns = std::move(columns);
    request.first_column = args.text("column", "");
    const double mb = args.number_in("max-input-mb", 1024, 1, 1048576);
    request.max_bytes = static_cast<std::uint64_t>(mb * 1048576.0);
    return request;
}

Table::Table(std::string label, std::map<std::string, std::vector<double>> values, std::size_t rows,
             std::vector<LineRun> lines)
    : label_(std::move(label)), values_(std::move(values)), rows_(rows), lines_(std::move(lines)) {}

const std::vector<double>& Table::column(const std::string& name) const { return values_.at(name); }

std::string Table::where(std::size_t row) const {
    if (!lines_.empty()) {
        // The last run that starts at or before the row (the first starts at row 0).
        const auto run = std::upper_bound(lines_.begin(), lines_.end(), row,
                                          [](std::size_t r, const LineRun& l) { return r < l.row; });
        const LineRun& l = *(run - 1);
        return label_ + ":" + std::to_string(l.line + row - l.row);
    }
    return label_ + ", row " + std::to_string(row + 1);
}

void check_size(const std::string& label, std::uint64_t bytes, const TableRequest& request) {
    if (bytes > request.max_bytes)
        throw InputError(label + ": more than " + std::to_string(request.max_bytes >> 20) +
                         " MB of data, the input limit; raise it with --max-input-mb if the file "
                         "is meant to be this large");
}

std::vector<int> resolve_columns(const std::vector<std::string>& names, std::size_t count,
                                 const TableRequest& request, const std::string& place) {
    std::vector<std::string> lowered;
    for (const std::string& n : names) lowered.push_back(lower(n));
    for (std::size_t i = 0; i < lowered.size(); ++i)
        for (std::size_t j = i + 1; j < lowered.size(); ++j)
            if (!lowered[i].empty() && lowered[i] == lowered[j])
                throw InputError(place + ": columns " + std::to_string(i + 1) + " and " +
                                 std::to_string(j + 1) + " are both named '" + names[j] +
                                 "'; which one is meant cannot be told");
    auto by_name = [&](const ColumnSpec& c) {
        std::vector<std::string> wanted = {lower(c.name)};
        for (const std::string& a : c.aliases) wanted.push_back(lower(a));
        for (const std::string& w : wanted)
            for (std::size_t h = 0; h < lowered.size(); ++h)
                if (lowered[h] == w) return static_cast<int>(h);
        return -1;
    };
    std::vector<int> index(request.columns.size(), -1);
    const std::string& chosen = request.first_column;
    if (!chosen.empty()) {
        int column = -1;
        if (all_digits(chosen)) {
            const unsigned long n = std::stoul(chosen.size() > 9 ? "0" : chosen);
            if (n < 1 || n > count)
                throw UsageError("--column " + chosen + ": " + place + " has " + std::to_string(count) +
                                 " column" + (count == 1 ? "" : "s"));
            column = static_cast<int>(n - 1);
        } else {
            const auto it = std::find(lowered.begin(), lowered.end(), lower(chosen));
            if (names.empty())
                throw UsageError("--column " + chosen + ": " + place +
                                 " has no header, so its columns have numbers, not names");
            if (it == lowered.end())
                throw UsageError("--column " + chosen + ": " + place + " has no such column; its header has: " +
                                 joined(names));
            column = static_cast<int>(it - lowered.begin());
        }
        index[0] = column;
    }
    for (std::size_t c = chosen.empty() ? 0 : 1; c < request.columns.size(); ++c) {
        if (!names.empty()) index[c] = by_name(request.columns[c]);
        else if (chosen.empty() && c < count) index[c] = static_cast<int>(c);
    }
    for (std::size_t c = 0; c < request.columns.size(); ++c) {
        if (index[c] >= 0 || !request.columns[c].required) continue;
        if (!names.empty())
            throw InputError(place + ": missing column '" + request.columns[c].name +
                             "' in the header, which has: " + joined(names) +
                             " (--column NAME chooses one by name)");
        std::vector<std::string> order;
        for (const ColumnSpec& s : request.columns) order.push_back(s.name);
        throw InputError(place + " has no header and " + std::to_string(count) + " column" +
                         (count == 1 ? "" : "s") + "; without a header the columns are read as " +
                         joined(order) + ", in that order");
    }
    return index;
}

namespace {

std::string first_bytes(const std::string& path, std::size_t n) {
    std::FILE* f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) return "";
    std::string bytes(n, '\0');
    bytes.resize(std::fread(&bytes[0], 1, n, f));
    std::fclose(f);
    return bytes;
}

bool ends_with(const std::string& text, const std::string& suffix) {
    return text.size() >= suffix.size() && text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

using ReadFunction = int (*)(const char*, const char*, const TableRequest*, Table**, char*, std::size_t);

// The binary readers' module (binary_table.cpp), loaded on first use like the plots'.
ReadFunction readers_module() {
    static const ReadFunction read = reinterpret_cast<ReadFunction>(
        module_function("otf-readers.so", "otf_readers_module_read", "the file readers' module"));
    return read;
}

}  // namespace

bool is_binary_table(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;  // a pipe: text
    const std::string head = first_bytes(path, 16);
    return head.compare(0, 8, "\x89HDF\r\n\x1a\n") == 0 || head.compare(0, 6, "\x93NUMPY") == 0 ||
           head.compare(0, 4, "PK\x03\x04") == 0 || head.compare(0, 10, "MATLAB 5.0") == 0 ||
           head.compare(0, 10, "MATLAB 7.3") == 0 || ends_with(path, ".h5") || ends_with(path, ".hdf5") ||
           ends_with(path, ".npy") || ends_with(path, ".npz") || ends_with(path, ".mat");
}

Table read_binary_table_module(const std::string& path, const std::string& name, const TableRequest& request) {
    Table* table = nullptr;
    char error[1024] = {0};
    const int code = readers_module()(path.c_str(), name.c_str(), &request, &table, error, sizeof error);
    if (code == 3) throw InputError(error);
    if (code == 2) throw UsageError(error);
    if (code != 0) throw std::runtime_error(error);
    Table out = std::move(*table);
    delete table;
    return out;
}

Table Table::read(const std::string& source, const TableRequest& request) {
    std::string path = source, name;
    if (!is_file(source)) {
        const std::size_t colon = source.rfind(':');
        if (colon != std::string::npos && colon > 0 && is_file(source.substr(0, colon))) {
            path = source.substr(0, colon);
            name = source.substr(colon + 1);
        }
    }
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0)
        throw InputError(path + ": cannot open the file for reading (" +
                         std::generic_category().message(errno) + ")");
    if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, not a data file");
    if (!name.empty() || is_binary_table(path)) return read_binary_table_module(path, name, request);
    return read_text_table(path, request);
}

}  // namespace otf::cli

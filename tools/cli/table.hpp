// Reading the data files labs have into named columns of numbers, for otf-calibrate and
// otf-learn: delimited text (comma, tab, semicolon or whitespace, sniffed; a UTF-8 BOM,
// CRLF and # comments allowed; header names matched without case or quotes; or no header
// at all), HDF5 (FILE.h5:/group/dataset), NumPy .npy and .npz (FILE.npz:name) and MATLAB
// .mat (FILE.mat:name; v5 through matio, v7.3 through HDF5). Every problem is an
// InputError naming the file and the place, and nothing is silently dropped: an empty
// line inside the data, a short row, a NUL byte, a repeated column name are refused.
// Every reader is bounded: a file larger than the limit is refused before it is read, a
// stream (a pipe, /dev/zero) once it passes the limit.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace otf::cli {

struct ColumnSpec {
    std::string name;                    // the documented name; matched without case
    bool required = true;
    bool empty_is_nan = false;           // an empty cell means "missing" (a lost bead): NaN
    std::vector<std::string> aliases = {};  // other names accepted in a header
};

struct TableRequest {
    // The columns in their documented order: a headerless file's columns are these, in
    // this order (as many as it has).
    std::vector<ColumnSpec> columns;
    // --column N|NAME: where the first column comes from instead (1-based number or a
    // header name); the others are then read by name, or not at all without a header.
    std::string first_column = {};
    std::uint64_t max_bytes = std::uint64_t{1} << 30;  // --max-input-mb
};

class Args;

// Where a text table's rows lie in its file, as runs: row `row` is on line `line` and each
// row after it on the next line, up to the next run (a comment line starts one), so a
// million rows need one entry, not a million.
struct LineRun {
    std::size_t row, line;
};

// The request of a tool's command line: its columns, --column and --max-input-mb (which
// the command must accept as options).
TableRequest table_request(const Args& args, std::vector<ColumnSpec> columns);

class Table {
public:
    // `source` is a path, or PATH:NAME for a dataset, array or variable inside a file.
    static Table read(const std::string& source, const TableRequest& request);

    bool has(const std::string& name) const { return values_.count(name) != 0; }
    const std::vector<double>& column(const std::string& name) const;
    std::size_t rows() const { return rows_; }
    // "FILE:LINE" of a data row (text), or "SOURCE, row N" (binary), for later errors.
    std::string where(std::size_t row) const;

    // For the readers: a table of `rows` values per named column.
    Table(std::string label, std::map<std::string, std::vector<double>> values, std::size_t rows,
          std::vector<LineRun> lines);

private:
    std::string label_;
    std::map<std::string, std::vector<double>> values_;
    std::size_t rows_;
    std::vector<LineRun> lines_;  // text: the rows' file lines, in row order; empty for binary
};

// Shared by the readers (table.cpp): which file column (0-based, -1 = absent) each
// requested column comes from, given the file's column names (empty without a header) and
// count. `place` prefixes errors ("FILE:1").
std::vector<int> resolve_columns(const std::vector<std::string>& names, std::size_t count,
                                 const TableRequest& request, const std::string& place);

// The readers of table.cpp's dispatch: text here; the binary formats in a module
// (otf-readers.so, binary_table.cpp) loaded only when a binary file is read.
Table read_text_table(const std::string& path, const TableRequest& request);
// Whether `path` (no :NAME) is one of the binary formats, by its first bytes or name.
bool is_binary_table(const std::string& path);
Table read_binary_table(const std::string& path, const std::string& name, const TableRequest& request);

// Refuses a file whose size (bytes) passes the request's limit, naming the option.
void check_size(const std::string& label, std::uint64_t bytes, const TableRequest& request);

}  // namespace otf::cli

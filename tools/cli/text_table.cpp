// Delimited text: read whole (bounded) into memory, then parsed line by line without a
// copy per line (a large file in two halves on two threads, its errors still reported
// in file order with their lines). The delimiter is the most frequent of comma, tab and semicolon on the
// first line that is not a comment, or else runs of whitespace.
#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <string_view>
#include <system_error>
#include <thread>
#include <type_traits>

#include "cli/cli.hpp"
#include "cli/progress.hpp"
#include "cli/table.hpp"

namespace otf::cli {

namespace {

constexpr std::size_t max_line_bytes = std::size_t{1} << 20;

// The whole file, refused past the limit; a NUL byte (binary data, /dev/zero, UTF-16) is
// refused at once with its line, so an endless stream ends within one chunk.
std::string slurp(const std::string& path, const TableRequest& request) {
    std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(path.c_str(), "rb"), std::fclose);
    if (!f) throw InputError(path + ": cannot open the file for reading (" +
                             std::generic_category().message(errno) + ")");
    struct stat st {};
    std::uint64_t size = 0;
    if (::fstat(fileno(f.get()), &st) == 0 && S_ISREG(st.st_mode)) {
        size = static_cast<std::uint64_t>(st.st_size);
        check_size(path, size, request);
    }
    std::string text;
    if (size > 0) text.reserve(static_cast<std::size_t>(size));
    Progress progress("reading " + path, static_cast<std::size_t>(size));
    char chunk[1 << 16];
    std::size_t lines = 1;
    for (;;) {
        const std::size_t n = std::fread(chunk, 1, sizeof chunk, f.get());
        if (n == 0) break;
        if (const void* nul = std::memchr(chunk, '\0', n)) {
            const std::size_t at = static_cast<const char*>(nul) - chunk;
            lines += static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) +
                     static_cast<std::size_t>(std::count(chunk, chunk + at, '\n'));
            const bool utf16 = text.empty() && n >= 2 &&
                               ((chunk[0] == '\xff' && chunk[1] == '\xfe') || (chunk[0] == '\xfe' && chunk[1] == '\xff'));
            throw InputError(path + ":" + std::to_string(lines) +
                             (utf16 ? ": the file is UTF-16 text; save it as UTF-8"
                                    : ": a NUL byte: this is binary data, not a text table"));
        }
        text.append(chunk, n);
        check_size(path, text.size(), request);
        progress.update(text.size());
    }
    if (std::ferror(f.get())) throw InputError(path + ": read error after " + std::to_string(text.size()) + " bytes");
    progress.update(size);
    return text;
}

// Plain loops: string_view's find_first_not_of calls memchr once per character, which a
// million short lines pay for several times each.
bool space(char c) { return c == ' ' || c == '\t'; }

std::size_t first_content(std::string_view line) {
    std::size_t i = 0;
    while (i < line.size() && space(line[i])) ++i;
    return i;
}

bool blank(std::string_view line) { return first_content(line) == line.size(); }

bool comment(std::string_view line) {
    const std::size_t first = first_content(line);
    return first < line.size() && line[first] == '#';
}

std::string_view trim_spaces(std::string_view cell) {
    const std::size_t first = first_content(cell);
    if (first == cell.size()) return {};
    std::size_t last = cell.size();
    while (space(cell[last - 1])) --last;
    return cell.substr(first, last - first);
}

std::string_view trim(std::string_view cell) {
    cell = trim_spaces(cell);
    if (cell.size() >= 2 && (cell.front() == '"' || cell.front() == '\'') && cell.back() == cell.front())
        cell = cell.substr(1, cell.size() - 2);
    return cell;
}

// Splits into cells (views into line); delimiter 0 = runs of whitespace.
void split(std::string_view line, char delimiter, std::vector<std::string_view>& cells) {
    cells.clear();
    if (delimiter == 0) {
        std::size_t i = 0;
        while (i < line.size()) {
            while (i < line.size() && space(line[i])) ++i;
            if (i == line.size()) break;
            const std::size_t start = i;
            while (i < line.size() && !space(line[i])) ++i;
            cells.push_back(trim(line.substr(start, i - start)));
        }
        return;
    }
    std::size_t start = 0;
    for (;;) {
        const std::size_t at = line.find(delimiter, start);
        cells.push_back(trim(line.substr(start, at == std::string_view::npos ? std::string_view::npos : at - start)));
        if (at == std::string_view::npos) return;
        start = at + 1;
    }
}

char sniff(std::string_view line) {
    std::size_t best = 0;
    char chosen = 0;
    for (char d : {',', '\t', ';'}) {
        const auto n = static_cast<std::size_t>(std::count(line.begin(), line.end(), d));
        if (n > best) best = n, chosen = d;
    }
    return chosen;
}

// A cell's number, or why not (for the message).
bool number(std::string_view cell, double* value, std::string* reason) {
    if (!parse_decimal(cell.data(), cell.data() + cell.size(), value, reason)) {
        if (cell.find(',') != std::string_view::npos) *reason += " (a decimal comma? use a point)";
        return false;
    }
    return true;
}

struct Line {
    std::string_view text;
    std::size_t number;
};

// The rows of one stretch of the data: each requested column's values and each row's line
// number, the first blank line that no data has followed yet, and whether the stretch
// had a data line before any error. A stretch stops at its first error (kept, to be
// thrown in file order).
struct Part {
    std::vector<std::vector<double>> columns;
    std::vector<std::size_t> lines;
    std::size_t pending_empty_line = 0;
    bool data_seen = false;
    std::exception_ptr error;
};

// What the data's lines need to be read: the file's name, its layout and the columns.
struct Layout {
    const std::string& path;
    const TableRequest& request;
    char delimiter;
    std::size_t width;
    bool header;
    const std::vector<int>& index;
    std::size_t row_bytes;  // the first row's, to reserve room for the rows
};

// The line at the front of `rest`, numbered line_number + 1; false at the end.
bool next_line(std::string_view& rest, std::size_t& line_number, const std::string& path, Line* line) {
    if (rest.empty()) return false;
    const std::size_t end = rest.find('\n');
    std::string_view l = rest.substr(0, end);
    rest.remove_prefix(end == std::string_view::npos ? rest.size() : end + 1);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    ++line_number;
    if (l.size() > max_line_bytes)
        throw InputError(path + ":" + std::to_string(line_number) + ": the line is longer than " +
                         std::to_string(max_line_bytes) + " bytes; this is not a table of numbers");
    *line = {l, line_number};
    return true;
}

// One data row into `part`, or the error that names its line, column and field.
void take(const Layout& layout, const Line& line, std::vector<std::string_view>& cells, Part& part) {
    // One column (so no delimiter but white space was found) and no white space inside
    // the line: the line is the cell, as split would find it, without its bookkeeping.
    const std::string_view inner = trim_spaces(line.text);
    const bool one_cell = layout.width == 1 && std::none_of(inner.begin(), inner.end(), space);
    if (one_cell) cells.assign(1, trim(inner));
    else split(line.text, layout.delimiter, cells);
    auto where = [&] { return layout.path + ":" + std::to_string(line.number); };
    if (cells.size() != layout.width)
        throw InputError(where() + ": " + std::to_string(cells.size()) + " field" + (cells.size() == 1 ? "" : "s") +
                         "; the " + (layout.header ? "header has " : "first row has ") + std::to_string(layout.width));
    for (std::size_t c = 0; c < layout.index.size(); ++c) {
        if (layout.index[c] < 0) continue;
        const std::string_view cell = cells[static_cast<std::size_t>(layout.index[c])];
        double value = std::nan("");
        if (cell.empty()) {
            if (!layout.request.columns[c].empty_is_nan)
                throw InputError(where() + ", column " + std::to_string(layout.index[c] + 1) + " (" +
                                 layout.request.columns[c].name + "): the field is empty");
        } else {
            std::string reason;
            if (!number(cell, &value, &reason))
                throw InputError(where() + ", column " + std::to_string(layout.index[c] + 1) + " (" +
                                 layout.request.columns[c].name + "): '" + std::string(cell) + "' " + reason);
        }
        part.columns[c].push_back(value);
    }
    part.lines.push_back(line.number);
}

// The lines of `text`, the first of them numbered first_line + 1, as data rows: comments
// skipped, a blank line an error once data follows it. `progress` (may be null) follows
// the bytes read, `done` bytes before this stretch.
Part read_part(const Layout& layout, std::string_view text, std::size_t first_line, Progress* progress,
               std::size_t done) {
    Part part;
    std::vector<std::string_view> cells;
    std::string_view rest = text;
    std::size_t line_number = first_line;
    Line line{};
    // Nothing may leave: on a second thread an exception would end the program.
    try {
        part.columns.resize(layout.index.size());
        // Room for every row at the first row's length, so the columns grow once or twice.
        const std::size_t expected_rows = text.size() / std::max<std::size_t>(layout.row_bytes, 2) + 16;
        part.lines.reserve(expected_rows);
        for (std::size_t c = 0; c < layout.index.size(); ++c)
            if (layout.index[c] >= 0) part.columns[c].reserve(expected_rows);
        while (next_line(rest, line_number, layout.path, &line)) {
            if (progress != nullptr && (line.number & 0xffff) == 0) progress->update(done + text.size() - rest.size());
            if (comment(line.text)) continue;
            if (blank(line.text)) {
                if (part.pending_empty_line == 0) part.pending_empty_line = line.number;
                continue;
            }
            part.data_seen = true;
            if (part.pending_empty_line != 0)
                throw InputError(layout.path + ":" + std::to_string(part.pending_empty_line) +
                                 ": an empty line inside the data (a sample would be lost); remove it");
            take(layout, line, cells, part);
        }
    } catch (...) {  // InputError, or no memory: rethrown by the caller, in file order
        part.error = std::current_exception();
    }
    return part;
}

// Files this large are parsed in two halves at once: the numbers are most of the time.
constexpr std::size_t parallel_bytes = std::size_t{1} << 22;

}  // namespace

Table read_text_table(const std::string& path, const TableRequest& request) {
    std::string text = slurp(path, request);
    std::string_view rest(text);
    if (rest.substr(0, 3) == "\xEF\xBB\xBF") rest.remove_prefix(3);  // UTF-8 BOM
    std::size_t line_number = 0;

    // The first line with content: a header, or already data when every cell is a number.
    Line first{};
    bool found = false;
    while (next_line(rest, line_number, path, &first))
        if (!blank(first.text) && !comment(first.text)) {
            found = true;
            break;
        }
    if (!found) throw InputError(path + ": the file is empty; it needs a header row or data");
    const char delimiter = sniff(first.text);
    std::vector<std::string_view> cells;
    split(first.text, delimiter, cells);
    bool header = false;
    for (std::string_view c : cells) {
        double v;
        std::string reason;
        if (!number(c, &v, &reason)) header = true;
    }
    std::vector<std::string> names;
    if (header)
        for (std::string_view c : cells) names.emplace_back(c);
    const std::size_t width = cells.size();
    const std::vector<int> index =
        resolve_columns(names, width, request, path + ":" + std::to_string(first.number));
    const Layout layout{path, request, delimiter, width, header, index, first.text.size() + 1};

    Progress progress("parsing " + path, text.size());
    const std::size_t done = text.size() - rest.size();
    Part head;
    head.columns.resize(index.size());
    if (!header) take(layout, first, cells, head);
    // The rest in one stretch, or in two on two threads, split after a newline; the second
    // stretch's lines are numbered on from the first's.
    std::string_view second;
    if (rest.size() >= parallel_bytes && std::thread::hardware_concurrency() >= 2) {
        const std::size_t cut = rest.find('\n', rest.size() / 2);
        if (cut != std::string_view::npos) {
            second = rest.substr(cut + 1);
            rest = rest.substr(0, cut + 1);
        }
    }
    Part tail;
    tail.columns.resize(index.size());
    std::thread worker;
    if (!second.empty()) {
        const std::size_t second_first_line =
            line_number + static_cast<std::size_t>(std::count(rest.begin(), rest.end(), '\n'));
        // The line number by value: it goes out of scope before the thread reads it.
        worker = std::thread([&, second_first_line] { tail = read_part(layout, second, second_first_line, nullptr, 0); });
    }
    Part body = read_part(layout, rest, line_number, &progress, done);  // keeps its error: no throw
    if (worker.joinable()) worker.join();
    // In file order: the first stretch's error; a blank line it ended on, once the second
    // has data; the second's error.
    if (body.error) std::rethrow_exception(body.error);
    if (body.pending_empty_line != 0 && tail.data_seen)
        throw InputError(path + ":" + std::to_string(body.pending_empty_line) +
                         ": an empty line inside the data (a sample would be lost); remove it");
    if (tail.error) std::rethrow_exception(tail.error);
    progress.update(text.size());

    // The stretches joined; the body alone (one stretch, a header) is moved, not copied.
    auto join = [](auto& head_part, auto& body_part, auto& tail_part) {
        if (head_part.empty() && tail_part.empty()) return std::move(body_part);
        std::remove_reference_t<decltype(body_part)> all;
        all.reserve(head_part.size() + body_part.size() + tail_part.size());
        for (auto* p : {&head_part, &body_part, &tail_part}) {
            all.insert(all.end(), p->begin(), p->end());
            std::remove_reference_t<decltype(body_part)>().swap(*p);  // freed as it is copied
        }
        return all;
    };
    std::map<std::string, std::vector<double>> values;
    std::vector<std::size_t> lines = join(head.lines, body.lines, tail.lines);
    for (std::size_t c = 0; c < index.size(); ++c)
        if (index[c] >= 0) values[request.columns[c].name] = join(head.columns[c], body.columns[c], tail.columns[c]);
    const std::size_t rows = lines.size();
    return Table(path, std::move(values), rows, std::move(lines));
}

}  // namespace otf::cli

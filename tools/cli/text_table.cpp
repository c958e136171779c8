// Delimited text: a regular file mapped, a stream read whole (bounded), then parsed line
// by line without a copy per line (a large file in two halves on two threads, its errors
// still reported in file order with their lines). The delimiter is the most frequent of
// comma, tab and semicolon on the first line that is not a comment, or else runs of
// whitespace.
#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <exception>
#include <memory>
#include <string_view>
#include <system_error>
#include <thread>

#include "cli/cli.hpp"
#include "cli/progress.hpp"
#include "cli/table.hpp"

namespace otf::cli {

namespace {

constexpr std::size_t max_line_bytes = std::size_t{1} << 20;

// The newlines in `text`, by memchr: vectorised in the C library, where std::count is not.
std::size_t newlines(std::string_view text) {
    std::size_t n = 0;
    const char* const end = text.data() + text.size();
    for (const char* p = text.data(); (p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)))) != nullptr; ++p) ++n;
    return n;
}

// The error for a NUL byte at `at` in `text` (binary data, /dev/zero, UTF-16), with its line.
InputError nul_error(const std::string& path, std::string_view text, std::size_t at) {
    const std::size_t line = 1 + newlines(text.substr(0, at));
    const bool utf16 = text.size() >= 2 && ((text[0] == '\xff' && text[1] == '\xfe') || (text[0] == '\xfe' && text[1] == '\xff'));
    return InputError(path + ":" + std::to_string(line) +
                      (utf16 ? ": the file is UTF-16 text; save it as UTF-8"
                             : ": a NUL byte: this is binary data, not a text table"));
}

// A mapped file that another program cuts short while it is read raises SIGBUS at the
// first page past its new end. While a file is mapped, that signal ends the tool as bad
// input does (exit 3), with a message naming the file, not with a crash. Only
// async-signal-safe calls in the handler; the path is copied when the file is mapped.
class TruncationGuard {
public:
    explicit TruncationGuard(const std::string& path) {
        const std::size_t n = std::min(path.size(), sizeof path_ - 1);
        std::memcpy(path_, path.data(), n);
        path_[n] = '\0';
        struct sigaction action {};
        action.sa_handler = on_sigbus;
        sigemptyset(&action.sa_mask);
        ::sigaction(SIGBUS, &action, &previous_);
    }
    ~TruncationGuard() { ::sigaction(SIGBUS, &previous_, nullptr); }
    TruncationGuard(const TruncationGuard&) = delete;
    TruncationGuard& operator=(const TruncationGuard&) = delete;

private:
    static void say(const char* text) {
        if (::write(STDERR_FILENO, text, std::strlen(text)) < 0) return;  // nothing else to do
    }
    static void on_sigbus(int) {
        say(program_invocation_short_name);
        say(": ");
        say(path_);
        say(": the file became shorter while it was read (is another program still writing it?)\n");
        ::_exit(exit_bad_input);
    }
    static char path_[1024];
    struct sigaction previous_ {};
};
char TruncationGuard::path_[1024];

// The file's bytes, refused past the size limit or with a NUL byte. A regular file is
// mapped: its page-cache pages are read where they lie, with no copy and no zeroed pages
// of our own (3.4 ms CPU for a 13 MB file, where reading it into memory takes 24 ms on
// this VM), under a TruncationGuard. A stream (a pipe, /dev/zero) is read in chunks, each
// checked, so an endless one ends within one chunk.
class Text {
public:
    Text(const std::string& path, const TableRequest& request) {
        struct Descriptor {
            int fd;
            ~Descriptor() {
                if (fd >= 0) ::close(fd);
            }
        } const file{::open(path.c_str(), O_RDONLY | O_CLOEXEC)};
        const int fd = file.fd;
        if (fd < 0)
            throw InputError(path + ": cannot open the file for reading (" +
                             std::generic_category().message(errno) + ")");
        struct stat st {};
        if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
            const auto size = static_cast<std::uint64_t>(st.st_size);
            check_size(path, size, request);
            if (size == 0) return;
            // MAP_POPULATE: the pages mapped in one call, not one fault each.
            void* map = ::mmap(nullptr, static_cast<std::size_t>(size), PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
            if (map != MAP_FAILED) {
                guard_ = std::make_unique<TruncationGuard>(path);
                map_ = map;
                size_ = static_cast<std::size_t>(size);
                const std::string_view all = view();
                if (const void* nul = std::memchr(all.data(), '\0', all.size())) {
                    const InputError error = nul_error(path, all, static_cast<std::size_t>(static_cast<const char*>(nul) - all.data()));
                    release();
                    throw error;
                }
                return;
            }
        }
        read_stream(path, fd, request, static_cast<std::size_t>(S_ISREG(st.st_mode) ? st.st_size : 0));
    }
    ~Text() { release(); }
    Text(const Text&) = delete;
    Text& operator=(const Text&) = delete;

    std::string_view view() const {
        return map_ != nullptr ? std::string_view(static_cast<const char*>(map_), size_) : std::string_view(owned_);
    }

private:
    void read_stream(const std::string& path, int fd, const TableRequest& request, std::size_t size) {
        if (size > 0) owned_.reserve(size);
        Progress progress("reading " + path, size);
        char chunk[1 << 16];
        for (;;) {
            const ssize_t n = ::read(fd, chunk, sizeof chunk);
            if (n < 0 && errno == EINTR) continue;
            if (n < 0) throw InputError(path + ": read error after " + std::to_string(owned_.size()) + " bytes");
            if (n == 0) break;
            const std::size_t before = owned_.size();
            owned_.append(chunk, static_cast<std::size_t>(n));
            if (const void* nul = std::memchr(owned_.data() + before, '\0', static_cast<std::size_t>(n)))
                throw nul_error(path, owned_, static_cast<std::size_t>(static_cast<const char*>(nul) - owned_.data()));
            check_size(path, owned_.size(), request);
            progress.update(owned_.size());
        }
        progress.update(size);
    }
    void release() {
        if (map_ != nullptr) ::munmap(map_, size_);
        map_ = nullptr;
        guard_.reset();
    }
    std::unique_ptr<TruncationGuard> guard_;
    void* map_ = nullptr;
    std::size_t size_ = 0;
    std::string owned_;
};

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

std::string_view unquote(std::string_view cell) {
    if (cell.size() >= 2 && (cell.front() == '"' || cell.front() == '\'') && cell.back() == cell.front())
        cell = cell.substr(1, cell.size() - 2);
    return cell;
}

std::string_view trim(std::string_view cell) { return unquote(trim_spaces(cell)); }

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

// The rows of one stretch of the data: each requested column's values and where the rows
// lie in the file, the first blank line that no data has followed yet, and whether the
// stretch had a data line before any error. A stretch stops at its first error (kept, to
// be thrown in file order).
struct Part {
    std::vector<std::vector<double>> columns;
    std::vector<LineRun> lines;
    std::size_t rows = 0;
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
    double rows_per_byte;  // of the data's first lines, to reserve room for the rows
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

// The row's place in `part`: a new run unless it is on the line after the previous row's.
void count_row(const Line& line, Part& part) {
    if (part.lines.empty() || part.lines.back().line + (part.rows - part.lines.back().row) != line.number)
        part.lines.push_back({part.rows, line.number});
    ++part.rows;
}

// One data row into `part`, or the error that names its line, column and field.
void take(const Layout& layout, const Line& line, std::vector<std::string_view>& cells, Part& part) {
    // One column (so the delimiter is white space): a line that reads as a number is the
    // cell split would find (a number has no white space inside), without its bookkeeping.
    // Any other line goes the long way below, for its message.
    if (layout.width == 1) {
        const std::string_view cell = unquote(trim_spaces(line.text));
        double value;
        std::string reason;
        if (!cell.empty() && parse_decimal(cell.data(), cell.data() + cell.size(), &value, &reason)) {
            for (std::size_t c = 0; c < layout.index.size(); ++c)
                if (layout.index[c] >= 0) part.columns[c].push_back(value);
            count_row(line, part);
            return;
        }
    }
    split(line.text, layout.delimiter, cells);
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
    count_row(line, part);
}

// The lines of `text`, the first of them numbered first_line + 1, as data rows: comments
// skipped, a blank line an error once data follows it. Room is reserved for `rows` rows.
// `progress` (may be null) follows the bytes read, `done` bytes before this stretch.
Part read_part(const Layout& layout, std::string_view text, std::size_t first_line, std::size_t rows,
               Progress* progress, std::size_t done) {
    Part part;
    std::vector<std::string_view> cells;
    std::string_view rest = text;
    std::size_t line_number = first_line;
    Line line{};
    // Nothing may leave: on a second thread an exception would end the program.
    try {
        part.columns.resize(layout.index.size());
        for (std::size_t c = 0; c < layout.index.size(); ++c)
            if (layout.index[c] >= 0) part.columns[c].reserve(rows);
        while (next_line(rest, line_number, layout.path, &line)) {
            if (progress != nullptr && (line.number & 0xffff) == 0) progress->update(done + text.size() - rest.size());
            const std::size_t first = first_content(line.text);
            if (first == line.text.size()) {
                if (part.pending_empty_line == 0) part.pending_empty_line = line.number;
                continue;
            }
            if (line.text[first] == '#') continue;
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

// Rows per byte of the data's first 64 KiB (its lines, comments and all), for reserving.
double rows_per_byte(std::string_view data) {
    const std::string_view sample = data.substr(0, std::size_t{1} << 16);
    return static_cast<double>(std::max<std::size_t>(newlines(sample), 1)) /
           static_cast<double>(std::max<std::size_t>(sample.size(), 1));
}

}  // namespace

Table read_text_table(const std::string& path, const TableRequest& request) {
    const Text file(path, request);
    const std::string_view text = file.view();
    std::string_view rest = text;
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
    // Without a header the first line is data: the data start with it.
    if (!header) {
        rest = text.substr(static_cast<std::size_t>(first.text.data() - text.data()));
        line_number = first.number - 1;
    }
    const Layout layout{path, request, delimiter, width, header, index, rows_per_byte(rest)};
    // An eighth more than the first lines' rate: later lines may be shorter (a sign, fewer digits).
    auto rows_in = [&](std::string_view t) { return static_cast<std::size_t>(1.125 * layout.rows_per_byte * t.size()) + 16; };

    Progress progress("parsing " + path, text.size());
    const std::size_t done = text.size() - rest.size();
    // The data in one stretch, or in two on two threads, split after a newline; the second
    // stretch's lines are numbered on from the first's. The first stretch reserves room for
    // all the rows, so the second's are appended without moving it.
    const std::size_t all_rows = rows_in(rest);
    std::string_view second;
    if (rest.size() >= parallel_bytes && std::thread::hardware_concurrency() >= 2) {
        const std::size_t cut = rest.find('\n', rest.size() / 2);
        if (cut != std::string_view::npos) {
            second = rest.substr(cut + 1);
            rest = rest.substr(0, cut + 1);
        }
    }
    Part tail;
    std::thread worker;
    if (!second.empty()) {
        // The thread numbers its lines on from the first stretch's itself, so that this
        // one starts parsing at once.
        worker = std::thread([&, first_stretch = rest, line_number] {
            const std::size_t second_first_line = line_number + newlines(first_stretch);
            tail = read_part(layout, second, second_first_line, rows_in(second), nullptr, 0);
        });
    }
    Part body = read_part(layout, rest, line_number, all_rows, &progress, done);  // keeps its error: no throw
    if (worker.joinable()) worker.join();
    // In file order: the first stretch's error; a blank line it ended on, once the second
    // has data; the second's error.
    if (body.error) std::rethrow_exception(body.error);
    if (body.pending_empty_line != 0 && tail.data_seen)
        throw InputError(path + ":" + std::to_string(body.pending_empty_line) +
                         ": an empty line inside the data (a sample would be lost); remove it");
    if (tail.error) std::rethrow_exception(tail.error);
    progress.update(text.size());

    // The second stretch appended to the first, its rows numbered on.
    std::map<std::string, std::vector<double>> values;
    for (std::size_t c = 0; c < index.size(); ++c) {
        if (index[c] < 0) continue;
        std::vector<double>& column = body.columns[c];
        if (!tail.columns.empty()) {
            column.insert(column.end(), tail.columns[c].begin(), tail.columns[c].end());
            std::vector<double>().swap(tail.columns[c]);
        }
        values[request.columns[c].name] = std::move(column);
    }
    for (const LineRun& run : tail.lines) body.lines.push_back({body.rows + run.row, run.line});
    return Table(path, std::move(values), body.rows + tail.rows, std::move(body.lines));
}

}  // namespace otf::cli

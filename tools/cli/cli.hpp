// What every otforce command-line tool shares: argument parsing, the exit codes, the
// human table and the --json report, and mapping library status codes to messages.
#pragma once

#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cli/modules.hpp"

namespace otf::cli {

// Exit codes: a contract with scripts.
enum Exit { exit_ok = 0, exit_failure = 1, exit_usage = 2, exit_bad_input = 3 };

// Thrown for a malformed command line (exit 2) and for input the library refuses (exit 3).
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};
struct InputError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// A decimal number as a person writes it: an optional sign, digits with at most one
// point, an optional exponent. Hex, "nan", "inf", thousands separators, spaces and NUL
// bytes are refused; a magnitude beyond double range is refused, one below it that is
// still representable (subnormal, like 1e-323) is read. Returns false with the reason.
bool parse_decimal(const char* begin, const char* end, double* value, std::string* reason);

// `--name value` options and `--flag` switches after a subcommand. Every name must be one
// of those declared, so a misspelt option is a usage error, not a silent default; an
// option given twice is a usage error too (which one was meant?).
class Args {
public:
    Args(std::vector<std::string> argv, const std::vector<std::string>& value_options,
         const std::vector<std::string>& flags);
    bool flag(const std::string& name) const;
    // The option as a number; `fallback` when absent. Text that is not a decimal number
    // (parse_decimal) is a usage error.
    double number(const std::string& name, double fallback) const;
    // The same, refused as a usage error unless low <= value <= high.
    double number_in(const std::string& name, double fallback, double low, double high) const;
    // A required number: its absence is a usage error naming `command`.
    double number(const std::string& name, const std::string& command) const;
    // The option as text; `fallback` when absent.
    std::string text(const std::string& name, const std::string& fallback) const;
    bool has(const std::string& name) const { return values_.count(name) != 0; }

private:
    std::map<std::string, std::string> values_;
    std::vector<std::string> flags_;
};

// One row of a report: a stable JSON key, a label and unit for people, and the value (or,
// when `text` is set, a word such as a model's name).
struct Row {
    std::string key;
    std::string label;
    std::string unit;
    double value;
    std::string text = {};
};

// A tool's result: its rows, whether the fit behind them converged, why it is not a
// result to use even so (`refusals`), and warnings about a result that still stands.
struct Report {
    Report(std::vector<Row> rows_, bool converged_ = true)  // NOLINT: a plain row list is converged
        : rows(std::move(rows_)), converged(converged_) {}
    std::vector<Row> rows;
    bool converged;
    std::vector<std::string> refusals;
    std::vector<std::string> warnings;
};

// Prints a usable report on stdout and returns exit_ok; its warnings go to stderr too and
// under "warnings" in the JSON. A fit that did not converge or was refused is never
// printed where a script would read it as a calibration: its best estimate goes to stderr
// with the reasons, and the exit code is exit_failure.
Exit emit(const char* tool, const Report& report, bool json);

// Prints rows as an aligned table, or as one JSON object keyed by Row::key, written with
// nlohmann-json: a non-finite value is null (and "-" in the table) and is named under
// "warnings", with any given warnings; with warnings_key the "warnings" array is there
// even when empty (a fit's report: the key is part of its contract).
void print_report(const std::vector<Row>& rows, bool json);
// The warnings of the rows whose value is not finite.
std::vector<std::string> non_finite_warnings(const std::vector<Row>& rows);
void print_report_to(std::FILE* out, const std::vector<Row>& rows, bool json,
                     const std::vector<std::string>& warnings = {}, bool warnings_key = false);

// Removes and returns the one positional word (the input file) from words, which holds
// options with values (`value_options`, named without --) and `flags`: `otf-learn --json
// FILE` works as well as `otf-learn FILE --json`. An unknown option is reported before a
// missing file; no file, or two, is a usage error naming `command`.
std::string take_input(std::vector<std::string>& words, const std::vector<std::string>& value_options,
                       const std::vector<std::string>& flags, const std::string& command);

// One number through a printf format, for plot notes and messages.
std::string format_value(const char* format, double value);

// Throws the right error when a libotforce call did not return OTF_OK.
void check(int status);
// The same for a library with its own thread message (libotforce_drivers).
void check(int status, const std::string& message);

// Runs a tool's body and turns its exceptions into a message on stderr and an exit code.
template <class Body>
int run(const char* tool, Body&& body) {
    stop_idle_blas_threads();
    try {
        return body();
    } catch (const UsageError& e) {
        std::fprintf(stderr, "%s: %s (try --help)\n", tool, e.what());
        return exit_usage;
    } catch (const InputError& e) {
        std::fprintf(stderr, "%s: %s\n", tool, e.what());
        return exit_bad_input;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", tool, e.what());
        return exit_failure;
    }
}

}  // namespace otf::cli

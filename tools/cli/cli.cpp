#include "cli/cli.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cctype>
#include <cstdlib>

#include <nlohmann/json.hpp>

#include "otforce/otforce.h"

namespace otf::cli {

namespace {
bool contains(const std::vector<std::string>& list, const std::string& item) {
    return std::find(list.begin(), list.end(), item) != list.end();
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Clinger's fast path (W. D. Clinger, "How to read floating point numbers accurately",
// PLDI 1990, section 5): digits worth at most 2^53 and a power of ten of at most 22 are
// both exact doubles, so one multiplication or division rounds once, correctly, to the
// double from_chars gives, in 230 instructions where from_chars takes 320 on a trace's
// "4.815034e-03". False for anything else, which is left to the full reading.
bool read_exactly(const char* p, const char* end, double* value) {
    static constexpr double powers[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                                        1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    constexpr std::ptrdiff_t max_digits = 19;  // cannot overflow 64 bits
    const bool negative = p != end && *p == '-';
    if (p != end && (*p == '+' || *p == '-')) ++p;
    // Up to 19 digits in all (no overflow of 64 bits); a digit left over sends the number to
    // the full reading.
    std::uint64_t digits = 0;
    const char* stop = end - p > max_digits ? p + max_digits : end;
    const char* const whole = p;
    for (; p != stop && is_digit(*p); ++p) digits = 10 * digits + static_cast<std::uint64_t>(*p - '0');
    std::ptrdiff_t count = p - whole, exponent = 0;
    if (p != end && *p == '.') {
        const char* const fraction = ++p;
        stop = end - p > max_digits - count ? p + (max_digits - count) : end;
        for (; p != stop && is_digit(*p); ++p) digits = 10 * digits + static_cast<std::uint64_t>(*p - '0');
        exponent = fraction - p;
        count -= exponent;
    }
    if (count == 0 || (p != end && is_digit(*p))) return false;
    if (p != end && (*p == 'e' || *p == 'E')) {
        ++p;
        const bool down = p != end && *p == '-';
        if (p != end && (*p == '+' || *p == '-')) ++p;
        if (p == end || end - p > 3) return false;  // no exponent, or one of four digits or more
        std::ptrdiff_t e = 0;
        for (; p != end && is_digit(*p); ++p) e = 10 * e + (*p - '0');
        exponent += down ? -e : e;
    }
    constexpr std::ptrdiff_t max_power = 22;
    if (p != end || digits > (std::uint64_t{1} << 53) || exponent < -max_power || exponent > max_power) return false;
    const double exact = static_cast<double>(digits);
    const double v = exponent < 0 ? exact / powers[-exponent] : exact * powers[exponent];
    *value = negative ? -v : v;
    return true;
}
}  // namespace

bool parse_decimal(const char* begin, const char* end, double* value, std::string* reason) {
    if (read_exactly(begin, end, value)) return true;
    // The common case at once: from_chars reads exactly this grammar (below) but for
    // "inf" and "nan", which start with neither a digit nor a point, and takes no '+'.
    if (begin != end) {
        const char* start = *begin == '+' ? begin + 1 : begin;
        const char* lead = start != end && *start == '-' && start == begin ? start + 1 : start;
        if (lead != end && (is_digit(*lead) || *lead == '.')) {
            const auto [last, error] = std::from_chars(start, end, *value);
            if (error == std::errc() && last == end) return true;
        }
    }
    // The grammar first: [+-] digits [. digits] [eE [+-] digits], at least one digit.
    const char* p = begin;
    if (p != end && (*p == '+' || *p == '-')) ++p;
    const char* mantissa = p;
    std::size_t digits = 0;
    while (p != end && is_digit(*p)) ++p, ++digits;
    if (p != end && *p == '.') {
        ++p;
        while (p != end && is_digit(*p)) ++p, ++digits;
    }
    bool ok = digits > 0;
    if (ok && p != end && (*p == 'e' || *p == 'E')) {
        ++p;
        if (p != end && (*p == '+' || *p == '-')) ++p;
        std::size_t exponent_digits = 0;
        while (p != end && is_digit(*p)) ++p, ++exponent_digits;
        ok = exponent_digits > 0;
    }
    if (!ok || p != end) {
        const std::string text(begin, end);
        std::string lowered;
        for (char c : text) lowered += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        const std::size_t sign = !lowered.empty() && (lowered[0] == '+' || lowered[0] == '-') ? 1 : 0;
        if (lowered.compare(sign, 3, "nan") == 0 || lowered.compare(sign, 3, "inf") == 0)
            *reason = "is not a finite number";
        else if (lowered.compare(sign, 2, "0x") == 0)
            *reason = "is not a decimal number (hexadecimal is not read)";
        else
            *reason = "is not a number";
        return false;
    }
    // from_chars takes no leading '+'; the grammar has been checked, so it reads all.
    const char* start = *begin == '+' ? begin + 1 : begin;
    const auto [last, error] = std::from_chars(start, end, *value);
    if (error == std::errc::result_out_of_range) {
        // Overflow is refused. Underflow: strtod gives the subnormal (1e-323 is a finite
        // double) or zero when even that is too small.
        const std::string text(start, end);
        errno = 0;
        const double v = std::strtod(text.c_str(), nullptr);
        if (std::isinf(v)) {
            *reason = "is not a finite number (beyond the range of a double, about 1.8e308)";
            return false;
        }
        if (v == 0.0 && std::any_of(mantissa, end, [](char c) { return c >= '1' && c <= '9'; }) &&
            std::any_of(mantissa, end, [](char c) { return c == 'e' || c == 'E'; })) {
            *reason = "is too small for a double (below about 4.9e-324)";
            return false;
        }
        *value = v;
        return true;
    }
    if (error != std::errc() || last != end) {
        *reason = "is not a number";
        return false;
    }
    return true;
}

Args::Args(std::vector<std::string> argv, const std::vector<std::string>& value_options,
           const std::vector<std::string>& flags) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& arg = argv[i];
        if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
        const std::string name = arg.substr(2);
        if (contains(flags, name)) {
            if (contains(flags_, name)) throw UsageError("option '" + arg + "' is given twice");
            flags_.push_back(name);
        } else if (contains(value_options, name)) {
            if (i + 1 >= argv.size()) throw UsageError("option '" + arg + "' needs a value");
            if (values_.count(name) != 0)
                throw UsageError("option '" + arg + "' is given twice ('" + values_[name] + "' and '" +
                                 argv[i + 1] + "')");
            values_[name] = argv[++i];
        } else {
            throw UsageError("unknown option '" + arg + "'");
        }
    }
}

bool Args::flag(const std::string& name) const { return contains(flags_, name); }

double Args::number(const std::string& name, double fallback) const {
    const auto it = values_.find(name);
    if (it == values_.end()) return fallback;
    const std::string& text = it->second;
    double value = 0;
    std::string reason;
    if (text.find('\0') != std::string::npos ||
        !parse_decimal(text.data(), text.data() + text.size(), &value, &reason))
        throw UsageError("--" + name + " takes a number, not '" + text + "': it " +
                         (reason.empty() ? "holds a NUL byte" : reason));
    return value;
}

double Args::number_in(const std::string& name, double fallback, double low, double high) const {
    const double value = number(name, fallback);
    if (has(name) && !(value >= low && value <= high))
        throw UsageError("--" + name + " takes a number from " + format_value("%g", low) + " to " +
                         format_value("%g", high) + ", not " + values_.at(name));
    return value;
}

std::string Args::text(const std::string& name, const std::string& fallback) const {
    const auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
}

double Args::number(const std::string& name, const std::string& command) const {
    if (values_.count(name) == 0) throw UsageError(command + " needs --" + name);
    return number(name, 0.0);
}

namespace {

// A value as nlohmann-json writes it: an integral value as an integer (80, not 80.0),
// a non-finite one as null.
nlohmann::json json_value(const Row& r) {
    if (!r.text.empty()) return r.text;
    if (!std::isfinite(r.value)) return nullptr;
    if (r.value == std::floor(r.value) && std::fabs(r.value) < 9007199254740992.0)
        return static_cast<std::int64_t>(r.value);
    return r.value;
}

}  // namespace

void print_report(const std::vector<Row>& rows, bool json) { print_report_to(stdout, rows, json); }

std::vector<std::string> non_finite_warnings(const std::vector<Row>& rows) {
    std::vector<std::string> warnings;
    for (const Row& r : rows)
        if (r.text.empty() && !std::isfinite(r.value))
            warnings.push_back(r.key + " is not a finite number (" + format_value("%g", r.value) +
                               "); it is reported as null");
    return warnings;
}

void print_report_to(std::FILE* out, const std::vector<Row>& rows, bool json,
                     const std::vector<std::string>& given_warnings, bool warnings_key) {
    std::vector<std::string> warnings = given_warnings;
    for (const std::string& w : non_finite_warnings(rows)) warnings.push_back(w);
    if (json) {
        // One object, keys in report order. Every token (key, number, null, string,
        // array) is nlohmann-json's; only the separators ", " and ": " are laid out here,
        // the layout scripts have always read.
        std::string text = "{";
        for (std::size_t i = 0; i < rows.size(); ++i)
            text += (i ? ", " : "") + nlohmann::json(rows[i].key).dump() + ": " + json_value(rows[i]).dump();
        if (warnings_key || !warnings.empty())
            text += std::string(rows.empty() ? "" : ", ") + "\"warnings\": " + nlohmann::json(warnings).dump();
        text += "}\n";
        std::fputs(text.c_str(), out);
        return;
    }
    std::size_t width = 0;
    for (const Row& r : rows) width = std::max(width, r.label.size());
    for (const Row& r : rows) {
        if (!r.text.empty())
            std::fprintf(out, "%-*s  %12s", static_cast<int>(width), r.label.c_str(), r.text.c_str());
        else if (std::isfinite(r.value))
            std::fprintf(out, "%-*s  %12.6g", static_cast<int>(width), r.label.c_str(), r.value);
        else
            std::fprintf(out, "%-*s  %12s", static_cast<int>(width), r.label.c_str(), "-");
        std::fprintf(out, r.unit.empty() ? "\n" : "  %s\n", r.unit.c_str());
    }
    for (const std::string& w : warnings) std::fprintf(out, "warning: %s\n", w.c_str());
}

Exit emit(const char* tool, const Report& report, bool json) {
    if (report.converged && report.refusals.empty()) {
        for (const std::string& w : report.warnings) std::fprintf(stderr, "%s: warning: %s\n", tool, w.c_str());
        if (json)  // the table shows them itself
            for (const std::string& w : non_finite_warnings(report.rows))
                std::fprintf(stderr, "%s: warning: %s\n", tool, w.c_str());
        print_report_to(stdout, report.rows, json, report.warnings, true);
        return exit_ok;
    }
    std::string why = report.converged ? "" : "the fit did not converge";
    for (const std::string& r : report.refusals) why += (why.empty() ? "" : "; ") + r;
    std::fprintf(stderr, "%s: %s; its best estimate, which is not a calibration:\n", tool, why.c_str());
    print_report_to(stderr, report.rows, json, report.warnings, true);
    return exit_failure;
}

std::string take_input(std::vector<std::string>& words, const std::vector<std::string>& value_options,
                       const std::vector<std::string>& flags, const std::string& command) {
    std::vector<std::size_t> positional;
    for (std::size_t i = 0; i < words.size(); ++i) {
        if (words[i].rfind("--", 0) != 0) {
            positional.push_back(i);
            continue;
        }
        const std::string name = words[i].substr(2);
        if (contains(value_options, name)) ++i;  // its value
        else if (!contains(flags, name)) throw UsageError("unknown option '" + words[i] + "'");
    }
    if (positional.empty()) throw UsageError(command + " needs an input file");
    if (positional.size() > 1)
        throw UsageError(command + " takes one input file; '" + words[positional[1]] + "' is a second");
    std::string path = words[positional[0]];
    words.erase(words.begin() + static_cast<std::ptrdiff_t>(positional[0]));
    return path;
}

std::string format_value(const char* format, double value) {
    char text[64];
    std::snprintf(text, sizeof text, format, value);
    return text;
}

void check(int status) {
    if (status != OTF_OK) check(status, otf_last_error());
}

void check(int status, const std::string& message) {
    if (status == OTF_OK) return;
    if (status == OTF_E_INVALID_ARG || status == OTF_E_DOMAIN) throw InputError(message);
    throw std::runtime_error(message + " (" + otf_strerror(status) + ")");
}

}  // namespace otf::cli

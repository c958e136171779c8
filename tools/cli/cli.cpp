#include "cli/cli.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>

#include "otforce/otforce.h"

namespace otf::cli {

namespace {
bool contains(const std::vector<std::string>& list, const std::string& item) {
    return std::find(list.begin(), list.end(), item) != list.end();
}
}  // namespace

Args::Args(std::vector<std::string> argv, const std::vector<std::string>& value_options,
           const std::vector<std::string>& flags) {
    for (std::size_t i = 0; i < argv.size(); ++i) {
        const std::string& arg = argv[i];
        if (arg.rfind("--", 0) != 0) throw UsageError("unexpected argument '" + arg + "'");
        const std::string name = arg.substr(2);
        if (contains(flags, name)) {
            flags_.push_back(name);
        } else if (contains(value_options, name)) {
            if (i + 1 >= argv.size()) throw UsageError("option '" + arg + "' needs a value");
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
    const char* text = it->second.c_str();
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(text, &end);
    if (end == text || *end != '\0' || errno == ERANGE)
        throw UsageError("--" + name + " takes a number, not '" + it->second + "'");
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

void print_report(const std::vector<Row>& rows, bool json) { print_report_to(stdout, rows, json); }

void print_report_to(std::FILE* out, const std::vector<Row>& rows, bool json) {
    if (json) {
        std::fprintf(out, "{");
        for (std::size_t i = 0; i < rows.size(); ++i)
            std::fprintf(out, "%s\"%s\": %.17g", i ? ", " : "", rows[i].key.c_str(), rows[i].value);
        std::fprintf(out, "}\n");
        return;
    }
    std::size_t width = 0;
    for (const Row& r : rows) width = std::max(width, r.label.size());
    for (const Row& r : rows) {
        std::fprintf(out, "%-*s  %12.6g", static_cast<int>(width), r.label.c_str(), r.value);
        std::fprintf(out, r.unit.empty() ? "\n" : "  %s\n", r.unit.c_str());
    }
}

Exit emit(const char* tool, const Report& report, bool json) {
    if (report.converged) {
        print_report(report.rows, json);
        return exit_ok;
    }
    std::fprintf(stderr, "%s: the fit did not converge; its best estimate, which is not a "
                         "calibration:\n", tool);
    print_report_to(stderr, report.rows, json);
    return exit_failure;
}

std::string take_input(std::vector<std::string>& words, const std::string& command) {
    if (words.empty() || words.front().rfind("--", 0) == 0)
        throw UsageError(command + " needs an input file");
    std::string path = words.front();
    words.erase(words.begin());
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

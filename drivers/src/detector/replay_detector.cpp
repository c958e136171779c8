// replay: a recorded detector trace (docs/file-formats.md, "Detector traces"): the header
// t_s,NAME_V,... and one row of numbers per sample, read whole and strictly (a short row,
// a value that is not a finite decimal number, an empty line inside the data, a time that
// does not increase are refused with the file and line), then played back.
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "clock.hpp"
#include "core/error.hpp"
#include "detector/backend.hpp"
#include "serial/ascii.hpp"
#include "sim/bounded_file.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

constexpr std::size_t max_trace_bytes = std::size_t{64} << 20;

struct Trace {
    std::vector<DetectorChannel> channels;
    std::vector<double> t_s;
    std::vector<std::array<double, max_detector_channels>> volts;
};

std::vector<DetectorChannel> header_channels(const std::string& line, const std::string& where) {
    const std::vector<std::string> names = split(line, ',');
    if (names.size() < 2 || trim(names[0]) != "t_s")
        throw Error(OTF_E_INVALID_ARG, where + ": the header must be t_s,NAME_V,... (at least one channel)");
    if (names.size() - 1 > static_cast<std::size_t>(max_detector_channels))
        throw Error(OTF_E_INVALID_ARG, where + ": " + std::to_string(names.size() - 1) + " channels; at most " +
                                           std::to_string(max_detector_channels));
    std::vector<DetectorChannel> channels;
    std::set<std::string> seen;
    for (std::size_t i = 1; i < names.size(); ++i) {
        const std::string name = trim(names[i]);
        if (name.size() < 3 || name.compare(name.size() - 2, 2, "_V") != 0)
            throw Error(OTF_E_INVALID_ARG, where + ": column '" + name + "' must be a name ending in _V (volts)");
        const std::string bare = name.substr(0, name.size() - 2);
        if (!seen.insert(bare).second) throw Error(OTF_E_INVALID_ARG, where + ": column '" + name + "' occurs twice");
        channels.push_back({bare, INFINITY, -INFINITY});
    }
    return channels;
}

// A decimal number (docs/file-formats.md): strtod alone would also read hexadecimal,
// "infinity" and leading blanks.
double decimal(const std::string& field, const std::string& where) {
    const std::string text = trim(field);
    if (text.find_first_not_of("0123456789+-.eE") != std::string::npos)
        throw Error(OTF_E_INVALID_ARG, where + ": '" + text + "' is not a decimal number");
    return parse_number(text, where);
}

Trace read_trace(const std::string& path) {
    std::string text = read_bounded_file(path, max_trace_bytes, "replay: detector trace");
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
    std::istringstream in(text);
    Trace trace;
    std::string line;
    int number = 0, blank_at = 0;
    bool header = false;
    while (std::getline(in, line)) {
        ++number;
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::string where = "replay: " + path + " line " + std::to_string(number);
        if (trim(line).empty()) {
            if (blank_at == 0) blank_at = number;
            continue;
        }
        if (trim(line)[0] == '#') continue;
        if (blank_at != 0 && header)
            throw Error(OTF_E_INVALID_ARG, "replay: " + path + " line " + std::to_string(blank_at) +
                                               ": an empty line inside the data (a sample would be lost)");
        blank_at = 0;
        if (!header) {
            trace.channels = header_channels(line, where);
            header = true;
            continue;
        }
        const std::vector<std::string> f = split(line, ',');
        if (f.size() != trace.channels.size() + 1)
            throw Error(OTF_E_INVALID_ARG, where + ": " + std::to_string(f.size()) + " fields; the header has " +
                                               std::to_string(trace.channels.size() + 1));
        std::array<double, max_detector_channels> v{};
        double t = 0;
        try {
            t = decimal(f[0], where + " t_s");
            for (std::size_t c = 0; c < trace.channels.size(); ++c) {
                v[c] = decimal(f[c + 1], where + " " + trace.channels[c].name + "_V");
                trace.channels[c].min_V = std::min(trace.channels[c].min_V, v[c]);
                trace.channels[c].max_V = std::max(trace.channels[c].max_V, v[c]);
            }
        } catch (const Error& e) {
            throw Error(OTF_E_INVALID_ARG, e.what());
        }
        if (!trace.t_s.empty() && !(t > trace.t_s.back()))
            throw Error(OTF_E_INVALID_ARG, where + ": t_s must increase");
        trace.t_s.push_back(t);
        trace.volts.push_back(v);
    }
    if (!header) throw Error(OTF_E_INVALID_ARG, "replay: detector trace '" + path + "' has no header t_s,NAME_V,...");
    if (trace.t_s.empty()) throw Error(OTF_E_INVALID_ARG, "replay: detector trace '" + path + "' has no rows");
    return trace;
}

class ReplayDetector : public DetectorBackend {
public:
    ReplayDetector(std::string path, Trace trace, bool real_time)
        : path_(std::move(path)), trace_(std::move(trace)), real_time_(real_time) {}

    const std::vector<DetectorChannel>& channels() const override { return trace_.channels; }

    DetectorSample sample() override {
        const double now_s = monotonic_s();
        if (!started_) {
            start_s_ = now_s;
            started_ = true;
        }
        const std::size_t rows = trace_.t_s.size();
        if (real_time_) {
            // The row recorded at the time since the first read; past the last row by one
            // of the recording's intervals, the recording has ended.
            const double t = trace_.t_s[0] + (now_s - start_s_);
            while (next_ + 1 < rows && trace_.t_s[next_ + 1] <= t) ++next_;
            const double interval = rows > 1 ? trace_.t_s[rows - 1] - trace_.t_s[rows - 2] : 0;
            if (next_ + 1 == rows && t > trace_.t_s[rows - 1] + interval) end();
        } else if (taken_) {
            if (next_ + 1 == rows) end();
            ++next_;
        }
        taken_ = true;
        DetectorSample s;
        s.time_s = start_s_ + (trace_.t_s[next_] - trace_.t_s[0]);
        s.index = next_;
        s.count = static_cast<int>(trace_.channels.size());
        s.volts = trace_.volts[next_];
        return s;
    }

    DeviceInfo device_info() const override {
        return {{"file", path_},
                {"rows", std::to_string(trace_.t_s.size())},
                {"duration_s", Uri::format(trace_.t_s.back() - trace_.t_s.front())},
                {"pace", real_time_ ? "real" : "rows"}};
    }

private:
    [[noreturn]] void end() const {
        throw Error(OTF_E_END_OF_STREAM, "replay: " + path_ + " has no more rows (" +
                                             std::to_string(trace_.t_s.size()) + " played)");
    }

    std::string path_;
    Trace trace_;
    bool real_time_;
    bool started_ = false, taken_ = false;
    double start_s_ = 0;
    std::size_t next_ = 0;
};

}  // namespace

std::unique_ptr<DetectorBackend> open_replay_detector(const Uri& uri) {
    uri.allow_keys({"pace"});
    const std::string pace = uri.text("pace", "real");
    if (pace != "real" && pace != "rows")
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': pace must be real or rows");
    if (uri.path().empty()) throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': replay: needs a FILE");
    return std::make_unique<ReplayDetector>(uri.path(), read_trace(uri.path()), pace == "real");
}

}  // namespace otf::drivers

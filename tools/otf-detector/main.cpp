// otf-detector: the position detector (a quadrant photodiode through a DAQ card, the
// simulated rig's, a recorded trace) from the command line, through libotforce_drivers.
#include <dirent.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cli/device_cli.hpp"
#include "cli/progress.hpp"
#include "device_tools/report.hpp"
#include "otforce/drivers.h"

namespace {

using otf::cli::Args;
using otf::cli::check_device;
using otf::cli::Row;

const char* const usage_text =
    "usage: otf-detector URI COMMAND [--options]\n"
    "       otf-detector list [--json]\n"
    "\n"
    "Reads a position detector: a quadrant photodiode or any analog detector through a\n"
    "data-acquisition card (comedi:///dev/comedi0?channels=0,1&range=0&aref=diff), the\n"
    "simulated rig's (sim:?world=W&rd_um_per_V=0.5&noise_V=0.002), a recorded trace\n"
    "(replay:FILE.csv), or a camera's region of interest around the beam, whose frames give\n"
    "the bead's offset in um (roi+sim:?world=W&fps=1000&roi=218,218,64,64; channels x, y;\n"
    "every <name>_V below is then <name>_um). The calls made to comedilib are in\n"
    "docs/protocols/comedi.md.\n"
    "\n"
    "commands:\n"
    "  list                 the Comedi devices (/dev/comedi*), their driver and board, or\n"
    "                       why they cannot be opened\n"
    "  info                 channels, their ranges, one sample and what the device said\n"
    "                       at open             -> channels, <name>_min_V, <name>_max_V,\n"
    "                                              <name>_V, device {...}\n"
    "  read                 one sample          -> <name>_V ..., time_s, index, saturated\n"
    "  read --seconds S     sample at --rate-hz for S s -> samples, repeated, skipped, rate_hz,\n"
    "                                              <name>_mean_V, <name>_sd_V, <name>_min_V,\n"
    "                                              <name>_max_V, <name>_saturated; a camera\n"
    "                                              also undetected, dropped, frame_rate_hz,\n"
    "                                              detect_ms_median,\n"
    "                                              detect_ms_p99, latency_ms_median and\n"
    "                                              latency_ms_p99 (mid-exposure to offset)\n"
    "                       (--csv: every sample as t_s,<name>_V,... from 0, the format\n"
    "                       replay: plays back)\n"
    "\n"
    "options:\n"
    "  --timeout-s T        longest wait for the device, oldest sample accepted (default 0.5)\n"
    "  --seconds S          read for S s (at most 3600)\n"
    "  --rate-hz F          samples a second while reading (default 1000, at most 20000)\n"
    "  --rd-um-per-V R,...  the displacement sensitivity Rd of a calibration, one value or\n"
    "                       one per channel: also <name>_mean_um and <name>_sd_um\n"
    "  --zero-V V,...       the volts with the bead at the trap centre (default 0)\n"
    "  --csv                every sample, CSV with a header (read --seconds)\n"
    "  --json               one JSON object instead of a table\n"
    "  --help, --version\n"
    "\n"
    "exit codes: 0 ok, 1 failure (device fault), 2 usage error, 3 bad input (an unknown\n"
    "scheme, a missing device, a bad channel list or subdevice)\n";

using DetectorPtr = std::unique_ptr<otf_detector, decltype(&otf_detector_free)>;

struct Channels {
    std::vector<std::string> names;
    std::string unit = "V";  // "um" for a camera source (roi+), which needs no Rd
};

Channels channels_of(otf_detector* d) {
    int32_t count = 0;
    check_device(otf_detector_channel_count(&count, d));
    Channels c;
    for (int32_t i = 0; i < count; ++i) {
        char name[64];
        check_device(otf_detector_channel_name_copy(name, sizeof name, d, i) < 0 ? OTF_E_INTERNAL : OTF_OK);
        c.names.push_back(name);
    }
    int32_t unit = OTF_DETECTOR_UNIT_VOLTS;
    check_device(otf_detector_unit(&unit, d));
    if (unit == OTF_DETECTOR_UNIT_UM) c.unit = "um";
    return c;
}

std::string device_text(const otf_detector* d) {
    const int length = otf_detector_device_info_copy(nullptr, 0, d);
    std::string text(static_cast<std::size_t>(length > 0 ? length : 0) + 1, '\0');
    otf_detector_device_info_copy(text.data(), text.size(), d);
    text.resize(static_cast<std::size_t>(length > 0 ? length : 0));
    return text;
}

// One value, or one per channel, for --rd-um-per-V and --zero-V.
std::vector<double> per_channel(const Args& args, const std::string& option, std::size_t count, double fallback) {
    if (!args.has(option)) return std::vector<double>(count, fallback);
    const std::vector<double> v = otf::cli::number_list(args.text(option, ""), "--" + option);
    if (v.size() == 1) return std::vector<double>(count, v[0]);
    if (v.size() != count)
        throw otf::cli::UsageError("--" + option + " takes one value or one per channel (" + std::to_string(count) + ")");
    return v;
}

struct Stats {
    double sum = 0, sum2 = 0, min = INFINITY, max = -INFINITY;
    long saturated = 0;
    void add(double v, bool at_end) {
        sum += v;
        sum2 += v * v;
        min = std::min(min, v);
        max = std::max(max, v);
        saturated += at_end ? 1 : 0;
    }
};

// Reads at rate_hz for seconds (stopping early at the end of a recording), as the session's
// loop would: the reads never wait for the device, so the pace is the caller's.
std::vector<Row> read_for(otf_detector* d, const Channels& c, const Args& args, double seconds, bool csv) {
    using Clock = std::chrono::steady_clock;
    const double rate_hz = args.number_in("rate-hz", 1000, 1, 20000);
    const std::size_t n = c.names.size();
    const std::vector<double> rd = per_channel(args, "rd-um-per-V", n, 0);
    const std::vector<double> zero = per_channel(args, "zero-V", n, 0);
    if (c.unit == "um" && (args.has("rd-um-per-V") || args.has("zero-V")))
        throw otf::cli::UsageError("--rd-um-per-V and --zero-V go with a detector in volts; this one reads um");
    const std::string u = "_" + c.unit;
    std::vector<Stats> stats(n);
    std::vector<double> volts(n);
    std::vector<double> detect_s, latency_s;  // a camera's, per sample read
    otf_detector_sample s{}, first{};
    long samples = 0, repeated = 0;
    std::uint64_t last_index = 0;
    double first_s = 0, last_s = 0;
    if (csv) {
        std::string header = "t_s";
        for (const std::string& name : c.names) header += "," + name + u;
        std::puts(header.c_str());
    }
    otf::cli::Progress progress("read", 100);
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(1.0 / rate_hz));
    const auto t0 = Clock::now();
    auto next = t0;
    for (;;) {
        s.struct_size = sizeof s;
        const int status = otf_detector_read(volts.data(), n, &s, d);
        if (status == OTF_E_END_OF_STREAM) break;
        check_device(status);
        // A read that came before the source's next sample returns the same one again: it
        // is counted once (a recorded trace holds every sample once).
        const bool repeat = samples > 0 && s.index == last_index;
        repeated += repeat ? 1 : 0;
        if (samples == 0) first_s = s.time_s, first = s;
        last_index = s.index;
        if (!repeat) {
            last_s = s.time_s;
            ++samples;
            for (std::size_t i = 0; i < n; ++i) stats[i].add(volts[i], (s.saturated >> i) & 1u);
            if (c.unit == "um") detect_s.push_back(s.detect_s), latency_s.push_back(s.latency_s);
        }
        if (csv && !repeat) {
            std::printf("%.9f", s.time_s - first_s);
            for (double v : volts) std::printf(",%.9g", v);
            std::putchar('\n');
        }
        const double t = std::chrono::duration<double>(Clock::now() - t0).count();
        progress.update(static_cast<std::size_t>(std::min(1.0, t / seconds) * 100));
        if (t >= seconds) break;
        next += period;
        std::this_thread::sleep_until(next);
    }
    std::vector<Row> rows;
    rows.push_back({"samples", "samples read", "", static_cast<double>(samples)});
    rows.push_back({"repeated", "reads that found no new sample yet", "", static_cast<double>(repeated)});
    rows.push_back({"skipped", "samples the source made that the reads skipped", "", static_cast<double>(s.skipped)});
    rows.push_back({"rate_hz", "samples a second (by their times)", "Hz",
                    samples > 1 && last_s > first_s ? (samples - 1) / (last_s - first_s) : NAN});
    if (c.unit == "um") {
        rows.push_back({"undetected", "camera frames without the bead, since open", "", static_cast<double>(s.undetected)});
        rows.push_back({"dropped", "camera frames the detector never got, since open", "", static_cast<double>(s.dropped)});
        // Frames the detector's thread took per second of the camera's time, while reading.
        const double made = static_cast<double>(s.index - first.index);
        const double missed = static_cast<double>((s.dropped - first.dropped) + (s.undetected - first.undetected));
        rows.push_back({"frame_rate_hz", "frames the detector took a second", "Hz",
                        last_s > first_s ? (made - missed) / (last_s - first_s) : NAN});
        const auto quantile = [](std::vector<double> v, double q) {
            if (v.empty()) return static_cast<double>(NAN);
            std::sort(v.begin(), v.end());
            return 1e3 * v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
        };
        rows.push_back({"detect_ms_median", "detection of a frame, median", "ms", quantile(detect_s, 0.5)});
        rows.push_back({"detect_ms_p99", "detection of a frame, 99th percentile", "ms", quantile(detect_s, 0.99)});
        rows.push_back({"latency_ms_median", "mid-exposure to offset ready, median (live cameras)", "ms", quantile(latency_s, 0.5)});
        rows.push_back({"latency_ms_p99", "mid-exposure to offset ready, 99th percentile", "ms", quantile(latency_s, 0.99)});
    }
    for (std::size_t i = 0; i < n; ++i) {
        const Stats& st = stats[i];
        const double mean = samples > 0 ? st.sum / samples : NAN;
        const double sd = samples > 1 ? std::sqrt(std::max(0.0, (st.sum2 - samples * mean * mean) / (samples - 1))) : NAN;
        const std::string& name = c.names[i];
        rows.push_back({name + "_mean" + u, name + " mean", c.unit, mean});
        rows.push_back({name + "_sd" + u, name + " standard deviation", c.unit, sd});
        rows.push_back({name + "_min" + u, name + " minimum", c.unit, st.min});
        rows.push_back({name + "_max" + u, name + " maximum", c.unit, st.max});
        rows.push_back({name + "_saturated", name + " samples at an end of the range", "", static_cast<double>(st.saturated)});
        if (!args.has("rd-um-per-V") || samples == 0) continue;
        double offset = NAN;
        check_device(otf_detector_offset_um(&offset, 1, &mean, &zero[i], &rd[i], 1));
        rows.push_back({name + "_mean_um", name + " mean offset (Rd (V - V0))", "um", offset});
        rows.push_back({name + "_sd_um", name + " offset standard deviation", "um", std::fabs(rd[i]) * sd});
    }
    if (samples == 0) throw std::runtime_error("the source gave no sample (a recording with no rows left)");
    for (std::size_t i = 0; i < n; ++i)
        if (stats[i].saturated > 0)
            std::fprintf(stderr, "otf-detector: warning: %s was at an end of its range in %ld of %ld samples: "
                                 "the bead may be further out than it reads\n",
                         c.names[i].c_str(), stats[i].saturated, samples);
    return rows;
}

std::vector<Row> one_sample(otf_detector* d, const Channels& c, bool with_ranges) {
    std::vector<Row> rows;
    const std::size_t n = c.names.size();
    if (with_ranges) {
        rows.push_back({"channels", "channels", "", static_cast<double>(n)});
        for (std::size_t i = 0; i < n; ++i) {
            double lo = 0, hi = 0;
            check_device(otf_detector_channel_range(&lo, &hi, d, static_cast<int32_t>(i)));
            rows.push_back({c.names[i] + "_min_" + c.unit, c.names[i] + " range from", c.unit, lo});
            rows.push_back({c.names[i] + "_max_" + c.unit, c.names[i] + " range to", c.unit, hi});
        }
    }
    std::vector<double> volts(n);
    otf_detector_sample s{};
    s.struct_size = sizeof s;
    check_device(otf_detector_read(volts.data(), n, &s, d));
    for (std::size_t i = 0; i < n; ++i) rows.push_back({c.names[i] + "_" + c.unit, c.names[i], c.unit, volts[i]});
    if (!with_ranges) {
        rows.push_back({"time_s", "sample time (CLOCK_MONOTONIC)", "s", s.time_s});
        rows.push_back({"index", "sample index", "", static_cast<double>(s.index)});
        rows.push_back({"saturated", "channels at an end of the range (bit c: channel c)", "", static_cast<double>(s.saturated)});
    }
    return rows;
}

// /dev/comedi0, /dev/comedi1, ...: the character devices Comedi's udev rule makes.
void list_devices(bool json) {
    std::vector<std::string> paths;
    if (DIR* dev = opendir("/dev")) {
        while (const dirent* e = readdir(dev)) {
            const std::string name = e->d_name;
            if (name.rfind("comedi", 0) != 0 || name.size() == 6 ||
                name.find_first_not_of("0123456789", 6) != std::string::npos)
                continue;
            struct stat info {};
            if (stat(("/dev/" + name).c_str(), &info) == 0 && S_ISCHR(info.st_mode)) paths.push_back("/dev/" + name);
        }
        closedir(dev);
    }
    std::sort(paths.begin(), paths.end());
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (const std::string& path : paths) {
        nlohmann::ordered_json entry;
        entry["device"] = path;
        const std::string uri = "comedi://" + path + "?channels=0";
        otf_detector* raw = nullptr;
        if (otf_detector_open(&raw, uri.c_str(), nullptr) == OTF_OK) {
            const DetectorPtr d(raw, otf_detector_free);
            for (const auto& [key, value] : otf::tools::parse_device_info(device_text(d.get())))
                if (key == "driver" || key == "board" || key == "subdevice") entry[key] = value;
            entry["uri"] = "comedi://" + path + "?subdevice=" + entry.value("subdevice", "0") + "&channels=0,1";
        } else {
            entry["why"] = otf_drivers_last_error();
        }
        list.push_back(entry);
    }
    if (json) {
        nlohmann::ordered_json j;
        j["devices"] = list;
        otf::tools::print_json(j);
        return;
    }
    if (paths.empty()) {
        std::puts("no Comedi devices (/dev/comedi*): is the card's driver loaded and attached (comedi_config)?");
        return;
    }
    for (const auto& e : list)
        std::printf("%-14s %s\n", e["device"].get<std::string>().c_str(),
                    e.contains("why") ? e["why"].get<std::string>().c_str()
                                      : (e.value("driver", "") + " " + e.value("board", "") + "  " +
                                         e["uri"].get<std::string>()).c_str());
}

int body(const std::vector<std::string>& argv) {
    if (!argv.empty() && argv[0] == "--help") {
        std::fputs(usage_text, stdout);
        return otf::cli::exit_ok;
    }
    if (!argv.empty() && argv[0] == "--version") {
        std::printf("otf-detector (otforce) %s\n", otf_version_string());
        return otf::cli::exit_ok;
    }
    if (!argv.empty() && argv[0] == "list") {
        const Args args({argv.begin() + 1, argv.end()}, {}, {"json"});
        list_devices(args.flag("json"));
        return otf::cli::exit_ok;
    }
    const otf::cli::DeviceCommand c = otf::cli::parse_device_command(argv, {{"info", 0}, {"read", 0}});
    const Args args(c.rest, {"timeout-s", "seconds", "rate-hz", "rd-um-per-V", "zero-V"}, {"json", "csv"});
    const bool timed = args.has("seconds");
    const double seconds = timed ? args.number("seconds", 0) : 0;
    if (timed && !(seconds > 0 && seconds <= 3600)) throw otf::cli::UsageError("--seconds must be in (0, 3600]");
    if (c.command == "info" && timed) throw otf::cli::UsageError("--seconds goes with read");
    if (args.flag("csv") && !timed) throw otf::cli::UsageError("--csv goes with read --seconds S");
    if (args.flag("csv") && args.flag("json")) throw otf::cli::UsageError("give --csv or --json, not both");
    otf_detector_options options;
    check_device(otf_detector_options_init(&options, sizeof options));
    options.timeout_s = args.number("timeout-s", options.timeout_s);
    otf_detector* raw = nullptr;
    check_device(otf_detector_open(&raw, c.uri.c_str(), &options));
    const DetectorPtr detector(raw, otf_detector_free);
    const Channels channels = channels_of(detector.get());
    if (timed) {
        const std::vector<Row> rows = read_for(detector.get(), channels, args, seconds, args.flag("csv"));
        if (!args.flag("csv")) otf::tools::print_rows(rows, {}, args.flag("json"));
        return otf::cli::exit_ok;
    }
    const std::vector<Row> rows = one_sample(detector.get(), channels, c.command == "info");
    otf::tools::DeviceInfo device;
    if (c.command == "info") device = otf::tools::parse_device_info(device_text(detector.get()));
    otf::tools::print_rows(rows, device, args.flag("json"));
    return otf::cli::exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    return otf::cli::run("otf-detector", [&] { return body({argv + 1, argv + argc}); });
}

// otf-bench-drivers: the serial drivers against otf-emu. Prints one JSON object (built whole,
// then written, so a failure leaves nothing on stdout); every measured figure stands next to
// its baseline from the same run:
//   - stage command rate: the byte-time limit of the link (10 bits per byte, 8N1);
//   - a 1 kHz loop sending stage targets: the stream thread against calling the stage directly;
//   - a 1 kHz loop on the Haply 2DIY: the same loop on the sim: stylus (no link at all), and
//     how fast the samples follow; and how long a stalled board takes to be found, against
//     the timeout;
//   - a 1 kHz loop reading the position detector: replay: (a table look-up; the floor),
//     sim: (the world stepped to each read) and comedi: through a libcomedi given with
//     --comedi-lib (the I/O thread's hand-over), with the age of each sample.
#include <dlfcn.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli.hpp"
#include "otforce/drivers.h"

extern char** environ;

namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

const char* const usage_text =
    "usage: otf-bench-drivers OTF_EMU [--seconds S] [--comedi-lib LIBCOMEDI]\n"
    "\n"
    "Measures the serial drivers against the emulator OTF_EMU (the otf-emu binary) and prints\n"
    "one JSON object: the stage's command rate at 19200 and 115200 baud against the link's\n"
    "byte-time limit; a 1 kHz loop sending stage targets, directly and through the stream\n"
    "thread; a 1 kHz loop on the Haply 2DIY, against the same loop on the sim: stylus; and\n"
    "the time a stalled Haply board takes to be found, against the timeout; a 1 kHz loop\n"
    "reading the position detector (replay:, sim:, and comedi: through LIBCOMEDI: the tests'\n"
    "stand-in, tests/fake-comedi/libcomedi.so, answers as a comedi_test card), with the read\n"
    "call's latency and the age of the samples.\n"
    "\n"
    "options:\n"
    "  --seconds S          how long each figure runs (0.05 to 600; default 1)\n"
    "  --comedi-lib PATH    the libcomedi for the comedi: figure (none: not measured)\n"
    "  --help, --version\n"
    "\n"
    "exit codes: 0 ok, 1 failure, 2 usage error\n";

double since_s(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

void check(int status) {
    if (status != OTF_OK) throw std::runtime_error(otf_drivers_last_error());
}

// An otf-emu child on a fresh link, stopped when this goes out of scope.
class Emulator {
public:
    Emulator(const std::string& emu, const std::string& protocol, std::vector<std::string> options)
        : link_("/tmp/otf-bench-" + std::to_string(getpid()) + "-" + std::to_string(serial_++)) {
        std::vector<std::string> words = {emu, protocol, "--link", link_, "--lifetime-s", "600"};
        words.insert(words.end(), options.begin(), options.end());
        std::vector<char*> argv;
        for (std::string& w : words) argv.push_back(w.data());
        argv.push_back(nullptr);
        if (posix_spawn(&pid_, emu.c_str(), nullptr, nullptr, argv.data(), environ) != 0)
            throw std::runtime_error("cannot start " + emu);
        struct stat st;
        for (int i = 0; i < 500 && lstat(link_.c_str(), &st) != 0; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        if (lstat(link_.c_str(), &st) != 0) throw std::runtime_error(emu + " did not create " + link_);
    }
    ~Emulator() {
        kill(pid_, SIGTERM);
        int status;
        waitpid(pid_, &status, 0);
    }
    std::string uri(const std::string& scheme, const std::string& query = "") const {
        return scheme + "://" + link_ + query;
    }

private:
    static inline int serial_ = 0;
    std::string link_;
    pid_t pid_ = 0;
};

using StagePtr = std::unique_ptr<otf_stage, decltype(&otf_stage_free)>;
using HapticPtr = std::unique_ptr<otf_haptic, decltype(&otf_haptic_free)>;

StagePtr open_stage(const std::string& uri) {
    otf_stage* raw = nullptr;
    check(otf_stage_open(&raw, uri.c_str(), nullptr));
    return StagePtr(raw, otf_stage_free);
}

HapticPtr open_haptic(const std::string& uri, double timeout_s) {
    otf_haptic_options options;
    check(otf_haptic_options_init(&options, sizeof options));
    options.timeout_s = timeout_s;
    otf_haptic* raw = nullptr;
    check(otf_haptic_open(&raw, uri.c_str(), &options));
    return HapticPtr(raw, otf_haptic_free);
}

double percentile(std::vector<double> values, double q) {
    std::sort(values.begin(), values.end());
    return values[std::min(values.size() - 1, static_cast<std::size_t>(q * values.size()))];
}

// Moves back and forth for `seconds`; `all_axes` moves x, y and z (one setall) or only x.
Json command_rate(const StagePtr& stage, int baud, bool all_axes, double seconds) {
    const double a[3] = {12.345, 23.456, 34.567}, b[3] = {22.345, 33.456, 44.567};
    double x[3] = {12.345, 40, 40};
    long n = 0;
    const auto t0 = Clock::now();
    while (since_s(t0) < seconds) {
        if (all_axes) {
            check(otf_stage_move(nullptr, 0, nullptr, stage.get(), n % 2 ? a : b));
        } else {
            x[0] = n % 2 ? 12.345 : 22.345;
            check(otf_stage_move(nullptr, 0, nullptr, stage.get(), x));
        }
        ++n;
    }
    const double elapsed = since_s(t0);
    // Bytes on the wire per move (docs/protocols/jena-nv40.md J9, J10): the command and its
    // CR, then the XON.
    const int bytes = static_cast<int>(std::string(all_axes ? "setall,22.345,33.456,44.567\r" : "set,0,22.345\r").size()) + 1;
    const double limit_s = bytes * 10.0 / baud;
    return {{"baud", baud},
            {"command", all_axes ? "setall" : "set (one axis)"},
            {"bytes", bytes},
            {"commands", n},
            {"rate_hz", n / elapsed},
            {"round_trip_ms", 1000 * elapsed / n},
            {"byte_time_limit_ms", 1000 * limit_s},
            {"limit_rate_hz", 1 / limit_s},
            {"fraction_of_limit", limit_s / (elapsed / n)}};
}

// A 1 kHz haptic loop (sim stylus on a circle) that sends each tick's target to the stage,
// either through the stream (newest target wins) or by calling the stage directly.
Json stage_loop_1khz(const std::string& uri, bool stream, double seconds) {
    StagePtr stage = open_stage(uri);
    HapticPtr haptic = open_haptic("sim:?script=circle&radius_mm=10&period_s=1", 0.5);
    if (stream) check(otf_stage_stream_start(stage.get()));
    std::vector<double> call_us;
    call_us.reserve(static_cast<std::size_t>(seconds * 1000) + 16);  // no reallocation in the loop
    long ticks = 0, late = 0;
    const auto t0 = Clock::now();
    auto next = t0;
    while (since_s(t0) < seconds) {
        double p[3], v[3], target[3];
        int32_t buttons;
        check(otf_haptic_read(p, v, 1, &buttons, haptic.get()));
        for (int i = 0; i < 3; ++i) target[i] = 40 + 0.6 * p[i];  // physics.md section 2
        const auto c0 = Clock::now();
        if (stream)
            check(otf_stage_stream_target(stage.get(), target));
        else
            check(otf_stage_move(nullptr, 0, nullptr, stage.get(), target));
        call_us.push_back(1e6 * since_s(c0));
        ++ticks;
        next += std::chrono::milliseconds(1);
        if (Clock::now() > next + std::chrono::milliseconds(1)) ++late;  // missed a tick
        std::this_thread::sleep_until(next);
        if (Clock::now() > next + std::chrono::milliseconds(20)) next = Clock::now();
    }
    const double elapsed = since_s(t0);
    uint64_t targets = 0, moves = 0, superseded = 0;
    if (stream) {
        check(otf_stage_stream_stop(stage.get()));
        check(otf_stage_stream_stats(&targets, &moves, &superseded, stage.get()));
    }
    return {{"mode", stream ? "stream thread (newest target)" : "direct call (baseline)"},
            {"loop_rate_hz", ticks / elapsed},
            {"late_ticks", late},
            {"call_median_us", percentile(call_us, 0.5)},
            {"call_p99_us", percentile(call_us, 0.99)},
            {"call_max_us", percentile(call_us, 1.0)},
            {"stage_moves", stream ? moves : static_cast<uint64_t>(ticks)},
            {"targets_superseded", superseded}};
}

// A 1 kHz loop that alternates the force each tick and reads the stylus: on an absolute
// 1 ms schedule, so a late tick delays the next ones but none is skipped. A sample that
// differs from the tick before is a new exchange's.
// Calls tick() on an absolute 1 ms schedule for `seconds`, so a late tick delays the next
// ones but none is skipped: the loop's rate, its late ticks and the call's latency (keys
// <call>_median_us, ...). after() runs outside the timed call.
template <class Tick, class After>
Json loop_1khz(double seconds, const std::string& call, Tick&& tick, After&& after) {
    std::vector<double> call_us;
    call_us.reserve(static_cast<std::size_t>(seconds * 1000) + 16);  // no reallocation in the loop
    long ticks = 0, late = 0;
    const auto t0 = Clock::now();
    auto next = t0;
    while (since_s(t0) < seconds) {
        const auto c0 = Clock::now();
        tick(ticks);
        call_us.push_back(1e6 * since_s(c0));
        after(ticks);
        ++ticks;
        next += std::chrono::milliseconds(1);
        if (Clock::now() > next + std::chrono::milliseconds(1)) ++late;
        std::this_thread::sleep_until(next);
    }
    const double elapsed = since_s(t0);
    return {{"loop_rate_hz", ticks / elapsed},
            {"late_ticks", late},
            {call + "_median_us", percentile(call_us, 0.5)},
            {call + "_p99_us", percentile(call_us, 0.99)},
            {call + "_max_us", percentile(call_us, 1.0)},
            {"elapsed_s", elapsed}};
}

// A 1 kHz loop that alternates the force each tick and reads the stylus. A sample that
// differs from the tick before is a new exchange's.
Json haptic_loop_1khz(const std::string& uri, const std::string& label, double seconds) {
    HapticPtr haptic = open_haptic(uri, 0.5);
    long new_samples = 0;
    double last_x = NAN, p[3], v[3];
    Json out = {{"device", label}};
    const Json loop = loop_1khz(
        seconds, "call",
        [&](long tick) {
            const double force[3] = {tick % 2 ? 0.5 : -0.5, 0, 0};
            int32_t buttons;
            check(otf_haptic_set_force(nullptr, 0, haptic.get(), force));
            check(otf_haptic_read(p, v, 1, &buttons, haptic.get()));
        },
        [&](long) {
            new_samples += p[0] != last_x;
            last_x = p[0];
        });
    for (const auto& [key, value] : loop.items())
        if (key != "elapsed_s") out[key] = value;
    out["new_samples_per_s"] = new_samples / loop["elapsed_s"].get<double>();
    return out;
}

// The board stops answering after the open's four frames: the time until the handle
// reports it, in timeouts.
Json haply_stall(const std::string& emu) {
    const double timeout_s = 0.3;
    Emulator stalling(emu, "haply2diy", {"--stall-after", "4"});
    HapticPtr haptic = open_haptic(stalling.uri("haply2diy"), timeout_s);
    const auto t0 = Clock::now();
    double p[3], v[3];
    int32_t buttons;
    int status = OTF_OK;
    while (status == OTF_OK && since_s(t0) < 10 * timeout_s) {
        status = otf_haptic_read(p, v, 1, &buttons, haptic.get());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const double found_s = since_s(t0);
    return {{"timeout_s", timeout_s},
            {"status", otf_strerror(status)},
            {"found_after_s", found_s},
            {"timeouts", found_s / timeout_s}};
}

using DetectorPtr = std::unique_ptr<otf_detector, decltype(&otf_detector_free)>;

DetectorPtr open_detector(const std::string& uri, double timeout_s) {
    otf_detector_options options;
    check(otf_detector_options_init(&options, sizeof options));
    options.timeout_s = timeout_s;
    otf_detector* raw = nullptr;
    check(otf_detector_open(&raw, uri.c_str(), &options));
    return DetectorPtr(raw, otf_detector_free);
}

// A 1 kHz loop that reads the detector each tick: the read call's latency, and the age of
// the sample it got (the read's time minus the sample's).
Json detector_loop_1khz(const std::string& uri, const std::string& label, double seconds) {
    DetectorPtr detector = open_detector(uri, 0.5);
    std::vector<double> age_us;
    age_us.reserve(static_cast<std::size_t>(seconds * 1000) + 16);
    otf_detector_sample s{};
    double volts[OTF_DETECTOR_MAX_CHANNELS];
    uint64_t first_index = 0;
    Json out = {{"device", label}};
    const Json loop = loop_1khz(
        seconds, "read",
        [&](long) {
            s.struct_size = sizeof s;
            check(otf_detector_read(volts, OTF_DETECTOR_MAX_CHANNELS, &s, detector.get()));
        },
        [&](long tick) {
            timespec now;
            clock_gettime(CLOCK_MONOTONIC, &now);
            age_us.push_back(1e6 * (static_cast<double>(now.tv_sec) + 1e-9 * static_cast<double>(now.tv_nsec) - s.time_s));
            if (tick == 0) first_index = s.index;
        });
    for (const auto& [key, value] : loop.items())
        if (key != "elapsed_s") out[key] = value;
    out["sample_age_median_us"] = percentile(age_us, 0.5);
    out["sample_age_p99_us"] = percentile(age_us, 0.99);
    out["source_samples_per_s"] = static_cast<double>(s.index - first_index) / loop["elapsed_s"].get<double>();
    return out;
}

// The stand-in's driver hangs in a conversion: the time until a read reports the stall.
Json comedi_stall(const std::string& library) {
    const double timeout_s = 0.1;
    void* fake = dlopen(library.c_str(), RTLD_NOW);
    void (*hang_after)(long, unsigned) = nullptr;
    if (fake != nullptr) *reinterpret_cast<void**>(&hang_after) = dlsym(fake, "fake_comedi_hang_after");
    if (hang_after == nullptr) {
        if (fake != nullptr) dlclose(fake);
        return {{"measured", false}, {"why", "the library is not the tests' stand-in (no fake_comedi_hang_after)"}};
    }
    DetectorPtr detector = open_detector("comedi:///dev/comedi0?channels=0,1&lib=" + library, timeout_s);
    hang_after(10, 400);
    const auto t0 = Clock::now();
    double volts[2];
    int status = OTF_OK;
    while (status == OTF_OK && since_s(t0) < 20 * timeout_s) {
        status = otf_detector_read(volts, 2, nullptr, detector.get());
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    const double found_s = since_s(t0);
    hang_after(-1, 0);
    detector.reset();
    dlclose(fake);
    return {{"measured", true}, {"timeout_s", timeout_s}, {"status", otf_strerror(status)}, {"found_after_s", found_s}};
}

Json detector_loops(const std::string& comedi_lib, double seconds) {
    Json loops = Json::array();
    const std::string trace = "/tmp/otf-bench-detector-" + std::to_string(getpid()) + ".csv";
    {
        std::unique_ptr<std::FILE, int (*)(std::FILE*)> f(std::fopen(trace.c_str(), "w"), std::fclose);
        if (!f) throw std::runtime_error("cannot write " + trace);
        std::fputs("t_s,x_V,y_V\n", f.get());
        for (long i = 0; i <= static_cast<long>(seconds * 2000) + 2000; ++i)
            std::fprintf(f.get(), "%.6f,%.6f,%.6f\n", i * 0.0005, std::sin(i * 0.01), std::cos(i * 0.01));
    }
    loops.push_back(detector_loop_1khz("replay:" + trace, "replay: 2 kHz trace (a table look-up; floor)", seconds));
    std::remove(trace.c_str());
    {
        otf_sim_world* world = nullptr;
        check(otf_sim_world_new(&world, ("bench-detector-" + std::to_string(getpid())).c_str(), nullptr, nullptr));
        int32_t id = 0;
        check(otf_sim_world_trap(&id, world));
        loops.push_back(detector_loop_1khz("sim:?world=bench-detector-" + std::to_string(getpid()),
                                           "sim: the trapped bead, world stepped to each read", seconds));
        otf_sim_world_free(world);
    }
    if (!comedi_lib.empty())
        loops.push_back(detector_loop_1khz("comedi:///dev/comedi0?channels=0,1&lib=" + comedi_lib,
                                           "comedi: 2 channels at 2 kHz (I/O thread) through " + comedi_lib, seconds));
    return loops;
}

int run(const std::vector<std::string>& argv) {
    if (!argv.empty() && argv[0] == "--help") {
        std::fputs(usage_text, stdout);
        return otf::cli::exit_ok;
    }
    if (!argv.empty() && argv[0] == "--version") {
        std::printf("otf-bench-drivers (otforce) %s\n", otf_version_string());
        return otf::cli::exit_ok;
    }
    if (argv.empty() || argv[0].rfind("--", 0) == 0) throw otf::cli::UsageError("no OTF_EMU given");
    const std::string emu = argv[0];
    const otf::cli::Args args({argv.begin() + 1, argv.end()}, {"seconds", "comedi-lib"}, {});
    const std::string comedi_lib = args.text("comedi-lib", "");
    // Strictly: a typo read as 0 s would leave the loops without a sample to report.
    const double seconds = args.number("seconds", 1.0);
    if (!(seconds >= 0.05 && seconds <= 600)) throw otf::cli::UsageError("--seconds takes a number from 0.05 to 600");
    if (access(emu.c_str(), X_OK) != 0) throw otf::cli::UsageError("'" + emu + "' is not an executable otf-emu");

    Json rates = Json::array();
    for (int baud : {19200, 115200}) {
        Emulator emulator(emu, "jena-nv40", {"--baud", std::to_string(baud)});
        const StagePtr stage = open_stage(emulator.uri("jena-nv40", "?baud=" + std::to_string(baud)));
        rates.push_back(command_rate(stage, baud, false, seconds));
        rates.push_back(command_rate(stage, baud, true, seconds));
    }
    Json stage_loops = Json::array();
    {
        Emulator emulator(emu, "jena-nv40", {"--baud", "19200"});
        const std::string uri = emulator.uri("jena-nv40", "?baud=19200");
        stage_loops.push_back(stage_loop_1khz(uri, false, seconds));
        stage_loops.push_back(stage_loop_1khz(uri, true, seconds));
    }
    Json haptic_loops = Json::array();
    haptic_loops.push_back(haptic_loop_1khz("sim:?script=circle&radius_mm=10&period_s=1",
                                           "sim: circle (no link; baseline)", seconds));
    {
        Emulator emulator(emu, "haply2diy", {});
        haptic_loops.push_back(haptic_loop_1khz(emulator.uri("haply2diy"), "haply2diy on otf-emu", seconds));
    }
    {
        Emulator slow(emu, "haply2diy", {"--latency-ms", "20"});
        haptic_loops.push_back(haptic_loop_1khz(slow.uri("haply2diy"), "haply2diy on otf-emu answering in 20 ms", seconds));
    }
    const Json report = {{"link", "otf-emu on a pseudo-terminal, byte time modelled (none for the Haply's USB port)"},
                         {"command_rate", rates},
                         {"haptic_loop_1khz_with_stage_at_19200_baud", stage_loops},
                         {"haply_loop_1khz", haptic_loops},
                         {"haply_stall_detection", haply_stall(emu)},
                         {"detector_loop_1khz", detector_loops(comedi_lib, seconds)},
                         {"comedi_stall_detection", comedi_lib.empty() ? Json{{"measured", false}, {"why", "no --comedi-lib"}}
                                                                       : comedi_stall(comedi_lib)}};
    std::puts(report.dump().c_str());
    return otf::cli::exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    return otf::cli::run("otf-bench-drivers", [&] { return run({argv + 1, argv + argc}); });
}

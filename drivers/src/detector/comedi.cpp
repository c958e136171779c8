// comedi: an analog-input subdevice of a data-acquisition card through Linux's Comedi
// framework (comedilib). libcomedi is loaded at run time with dlopen, so that
// libotforce_drivers loads on a machine without it; comedilib.h (Debian libcomedi-dev) is
// read at build time for the types and the signatures the symbols are bound to. The calls,
// their order and their error returns follow docs/protocols/comedi.md (the row IDs below
// are that page's), from comedilib's own reference, sources and demo/inp.c.
#include <comedilib.h>
#include <dlfcn.h>

#include <cerrno>
#include <set>

#include "clock.hpp"
#include "core/error.hpp"
#include "detector/backend.hpp"
#include "serial/ascii.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

constexpr double max_rate_hz = 20000;

const char* subdevice_type_name(int type) {
    switch (type) {
        case COMEDI_SUBD_UNUSED: return "unused";
        case COMEDI_SUBD_AI: return "analog input";
        case COMEDI_SUBD_AO: return "analog output";
        case COMEDI_SUBD_DI: return "digital input";
        case COMEDI_SUBD_DO: return "digital output";
        case COMEDI_SUBD_DIO: return "digital I/O";
        case COMEDI_SUBD_COUNTER: return "counter";
        case COMEDI_SUBD_TIMER: return "timer";
        case COMEDI_SUBD_MEMORY: return "memory";
        case COMEDI_SUBD_CALIB: return "calibration";
        case COMEDI_SUBD_PROC: return "processor";
        case COMEDI_SUBD_SERIAL: return "serial";
        case COMEDI_SUBD_PWM: return "PWM";
    }
    return "unknown";
}

// A URI value that is a whole number from 0 (decimal digits only: "1.5", "-1", "0x2" and
// "" are refused).
unsigned whole_number(const Uri& uri, const std::string& key, const std::string& text) {
    if (text.empty() || text.size() > 9 || text.find_first_not_of("0123456789") != std::string::npos)
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': " + key + " '" + text + "' is not a whole number");
    return static_cast<unsigned>(std::stoul(text));
}

// The same, naming one of `count` things the device has (a subdevice, a channel).
unsigned one_of(const Uri& uri, const std::string& key, const std::string& text, int count, const std::string& things) {
    const unsigned value = whole_number(uri, key, text);
    if (value >= static_cast<unsigned>(count))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': " + key + " " + text + " does not exist: " +
                                           things + " has " + std::to_string(count) + " (0 to " +
                                           std::to_string(count - 1) + ")");
    return value;
}

// C4: comedi.h's analog references; the subdevice flag that says it can do each.
struct Aref {
    const char* name;
    unsigned value;
    int flag;
};
constexpr Aref arefs[] = {{"ground", AREF_GROUND, SDF_GROUND},
                          {"common", AREF_COMMON, SDF_COMMON},
                          {"diff", AREF_DIFF, SDF_DIFF},
                          {"other", AREF_OTHER, SDF_OTHER}};

struct Channel {
    unsigned number;
    lsampl_t maxdata;
    comedi_range range;
};

class ComediDetector : public DetectorBackend {
public:
    ComediDetector(const Uri& uri, const std::string& library) : path_(uri.device_path()) {
        library_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);  // C1
        if (library_ == nullptr)
            throw Error(OTF_E_IO, "comedi: cannot load " + library + " (" + dlerror() +
                                      "); install comedilib (Debian: libcomedi0), or name the library with lib=");
        try {
            bind();
            open_device();
            configure(uri);
        } catch (...) {
            if (device_ != nullptr) comedi_close_(device_);
            dlclose(library_);
            throw;
        }
    }

    ~ComediDetector() override {
        comedi_close_(device_);  // C10
        dlclose(library_);
    }

    const std::vector<DetectorChannel>& channels() const override { return channels_; }
    bool polled() const override { return true; }
    double period_s() const override { return period_s_; }
    DeviceInfo device_info() const override { return info_; }

    // C7, C8: one comedi_data_read per channel, in the list's order (with settle_ns,
    // comedi_data_read_delayed: the multiplexer settles before each conversion); the
    // sample's time is the middle of the conversions.
    DetectorSample sample() override {
        DetectorSample s;
        s.count = static_cast<int>(hardware_.size());
        const double start_s = monotonic_s();
        for (int c = 0; c < s.count; ++c) {
            const Channel& ch = hardware_[static_cast<std::size_t>(c)];
            lsampl_t raw = 0;
            const int got = settle_ns_ == 0
                                ? comedi_data_read_(device_, subdevice_, ch.number, range_, aref_, &raw)
                                : comedi_data_read_delayed_(device_, subdevice_, ch.number, range_, aref_, &raw, settle_ns_);
            if (got < 0)
                throw Error(OTF_E_DEVICE, std::string("comedi: ") + (settle_ns_ == 0 ? "comedi_data_read(" : "comedi_data_read_delayed(") + path_ + ", subdevice " +
                                              std::to_string(subdevice_) + ", channel " +
                                              std::to_string(ch.number) + ") failed: " + last_error());
            // C9: the ends of the converter's scale are where comedi_to_phys would give NaN
            // (its default out-of-range behaviour): the range's end, flagged.
            if (raw == 0 || raw >= ch.maxdata) {
                s.volts[c] = raw == 0 ? ch.range.min : ch.range.max;
                s.saturated |= 1u << c;
            } else {
                comedi_range range = ch.range;
                s.volts[c] = comedi_to_phys_(raw, &range, ch.maxdata);
            }
        }
        s.time_s = 0.5 * (start_s + monotonic_s());
        s.index = next_index_++;
        return s;
    }

private:
    template <class F>
    void symbol(F& f, const char* name) {
        f = reinterpret_cast<F>(dlsym(library_, name));
        if (f == nullptr) throw Error(OTF_E_IO, std::string("comedi: libcomedi has no ") + name);
    }

    void bind() {
        symbol(comedi_open_, "comedi_open");
        symbol(comedi_close_, "comedi_close");
        symbol(comedi_errno_, "comedi_errno");
        symbol(comedi_strerror_, "comedi_strerror");
        symbol(comedi_get_driver_name_, "comedi_get_driver_name");
        symbol(comedi_get_board_name_, "comedi_get_board_name");
        symbol(comedi_get_n_subdevices_, "comedi_get_n_subdevices");
        symbol(comedi_find_subdevice_by_type_, "comedi_find_subdevice_by_type");
        symbol(comedi_get_subdevice_type_, "comedi_get_subdevice_type");
        symbol(comedi_get_subdevice_flags_, "comedi_get_subdevice_flags");
        symbol(comedi_get_n_channels_, "comedi_get_n_channels");
        symbol(comedi_get_maxdata_, "comedi_get_maxdata");
        symbol(comedi_get_n_ranges_, "comedi_get_n_ranges");
        symbol(comedi_get_range_, "comedi_get_range");
        symbol(comedi_data_read_, "comedi_data_read");
        symbol(comedi_data_read_delayed_, "comedi_data_read_delayed");
        symbol(comedi_to_phys_, "comedi_to_phys");
    }

    // C11: comedi_errno() of the failed call and comedi_strerror's text for it.
    std::string last_error() const {
        const int code = comedi_errno_();
        const char* text = comedi_strerror_(code);
        return std::string(text != nullptr ? text : "unknown error") + " (comedi_errno " + std::to_string(code) + ")";
    }

    // C2: a path with no device behind it is the caller's mistake (bad input); one that is
    // there but cannot be opened (permissions, busy) is an I/O failure.
    void open_device() {
        device_ = comedi_open_(path_.c_str());
        if (device_ != nullptr) return;
        const int code = comedi_errno_();
        const std::string text = "comedi: cannot open " + path_ + ": " + last_error();
        if (code == ENOENT || code == ENODEV || code == ENXIO)
            throw Error(OTF_E_INVALID_ARG, text + "; is the card's comedi driver loaded and attached (comedi_config)?");
        if (code == EACCES || code == EPERM)
            throw Error(OTF_E_IO, text + "; your user needs access to it (on Debian: the iocard group)");
        throw Error(OTF_E_IO, text);
    }

    void configure(const Uri& uri) {
        const char* driver = comedi_get_driver_name_(device_);  // C3
        const char* board = comedi_get_board_name_(device_);
        info_.push_back({"device", path_});
        info_.push_back({"driver", driver != nullptr ? driver : ""});
        info_.push_back({"board", board != nullptr ? board : ""});
        choose_subdevice(uri);
        choose_aref(uri);
        choose_channels(uri);
        const double rate_hz = uri.number("rate_hz", 2000);
        if (!(rate_hz >= 1 && rate_hz <= max_rate_hz))
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': rate_hz " + Uri::format(rate_hz) +
                                               " must be from 1 to " + Uri::format(max_rate_hz));
        period_s_ = 1.0 / rate_hz;
        info_.push_back({"rate_hz", Uri::format(rate_hz)});
        // C8: at most 1 ms, so a sample of 8 channels stays within the 1 kHz loop's tick.
        settle_ns_ = whole_number(uri, "settle_ns", uri.text("settle_ns", "0"));
        if (settle_ns_ > 1000000)
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': settle_ns " + std::to_string(settle_ns_) +
                                               " is more than 1 ms (1000000 ns)");
        info_.push_back({"settle_ns", std::to_string(settle_ns_)});
    }

    // C4: subdevice= or the first analog-input one; it must be an analog input that reads.
    void choose_subdevice(const Uri& uri) {
        const int count = comedi_get_n_subdevices_(device_);
        if (count < 0) throw Error(OTF_E_IO, "comedi: comedi_get_n_subdevices(" + path_ + "): " + last_error());
        if (uri.has("subdevice")) {
            subdevice_ = one_of(uri, "subdevice", uri.text("subdevice", ""), count, path_);
        } else {
            const int found = comedi_find_subdevice_by_type_(device_, COMEDI_SUBD_AI, 0);
            if (found < 0)
                throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': " + path_ +
                                                   " has no analog-input subdevice");
            subdevice_ = static_cast<unsigned>(found);
        }
        const int type = comedi_get_subdevice_type_(device_, subdevice_);
        if (type != COMEDI_SUBD_AI)
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': subdevice " +
                                               std::to_string(subdevice_) + " of " + path_ + " is " +
                                               (type < 0 ? std::string("unreadable: ") + last_error()
                                                         : std::string("an ") + subdevice_type_name(type) +
                                                               " subdevice, not an analog input"));
        flags_ = comedi_get_subdevice_flags_(device_, subdevice_);
        if (flags_ < 0 || !(flags_ & SDF_READABLE))
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': subdevice " +
                                               std::to_string(subdevice_) + " cannot be read");
        info_.push_back({"subdevice", std::to_string(subdevice_)});
    }

    // C4: comedilib ignores an aref the subdevice cannot do; otforce refuses it.
    void choose_aref(const Uri& uri) {
        const std::string name = uri.text("aref", "ground");
        for (const Aref& a : arefs) {
            if (name != a.name) continue;
            if (!(flags_ & a.flag))
                throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': subdevice " +
                                                   std::to_string(subdevice_) + " cannot use aref=" + name);
            aref_ = a.value;
            info_.push_back({"aref", name});
            return;
        }
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': aref '" + name +
                                           "' is not one of ground, common, diff, other");
    }

    // C5, C6: every channel once, each with its maxdata and a range in volts.
    void choose_channels(const Uri& uri) {
        const int count = comedi_get_n_channels_(device_, subdevice_);
        if (count <= 0) throw Error(OTF_E_IO, "comedi: comedi_get_n_channels(" + path_ + "): " + last_error());
        const std::string list = uri.text("channels", "0,1");
        const std::string where = "device URI '" + uri.text() + "': channels";
        if (list.empty()) throw Error(OTF_E_INVALID_ARG, where + " is empty; give at least one channel");
        const std::vector<std::string> words = split(list, ',');
        if (words.size() > static_cast<std::size_t>(max_detector_channels))
            throw Error(OTF_E_INVALID_ARG, where + " lists " + std::to_string(words.size()) + "; at most " +
                                               std::to_string(max_detector_channels) + " are read");
        std::vector<std::string> names = uri.has("names") ? split(uri.text("names", ""), ',') : std::vector<std::string>{};
        if (uri.has("names") && names.size() != words.size())
            throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': names has " + std::to_string(names.size()) +
                                               " names for " + std::to_string(words.size()) + " channels");
        std::set<unsigned> seen;
        std::set<std::string> seen_names;
        range_ = whole_number(uri, "range", uri.text("range", "0"));
        for (std::size_t i = 0; i < words.size(); ++i) {
            Channel ch{one_of(uri, "channels", words[i], count, "subdevice " + std::to_string(subdevice_)), 0, {}};
            if (!seen.insert(ch.number).second)
                throw Error(OTF_E_INVALID_ARG, where + " lists channel " + words[i] + " twice");
            ch.maxdata = comedi_get_maxdata_(device_, subdevice_, ch.number);
            if (ch.maxdata == 0)
                throw Error(OTF_E_IO, "comedi: comedi_get_maxdata(channel " + words[i] + "): " + last_error());
            const int ranges = comedi_get_n_ranges_(device_, subdevice_, ch.number);
            if (ranges <= 0)
                throw Error(OTF_E_IO, "comedi: comedi_get_n_ranges(channel " + words[i] + "): " + last_error());
            if (range_ >= static_cast<unsigned>(ranges))
                throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': range " + std::to_string(range_) +
                                                   " does not exist on channel " + words[i] + ": it has " +
                                                   std::to_string(ranges) + " (0 to " + std::to_string(ranges - 1) + ")");
            const comedi_range* range = comedi_get_range_(device_, subdevice_, ch.number, range_);
            if (range == nullptr)
                throw Error(OTF_E_IO, "comedi: comedi_get_range(channel " + words[i] + "): " + last_error());
            if (range->unit != UNIT_volt)
                throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': range " + std::to_string(range_) +
                                                   " of channel " + words[i] + " is not in volts");
            ch.range = *range;
            const std::string name = names.empty() ? "ai" + words[i] : names[i];
            if (name.empty() || !seen_names.insert(name).second)
                throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': names must be distinct and not empty");
            hardware_.push_back(ch);
            channels_.push_back({name, ch.range.min, ch.range.max});
            info_.push_back({"channel_" + name, std::to_string(ch.number) + " maxdata " + std::to_string(ch.maxdata) +
                                                    " range " + std::to_string(range_) + " [" + Uri::format(ch.range.min) +
                                                    ", " + Uri::format(ch.range.max) + "] V"});
        }
    }

    const std::string path_;
    void* library_ = nullptr;
    comedi_t* device_ = nullptr;
    unsigned subdevice_ = 0, range_ = 0, aref_ = AREF_GROUND;
    int flags_ = 0;
    unsigned settle_ns_ = 0;
    double period_s_ = 0;
    std::uint64_t next_index_ = 0;
    std::vector<Channel> hardware_;
    std::vector<DetectorChannel> channels_;
    DeviceInfo info_;

    decltype(&::comedi_open) comedi_open_ = nullptr;
    decltype(&::comedi_close) comedi_close_ = nullptr;
    decltype(&::comedi_errno) comedi_errno_ = nullptr;
    decltype(&::comedi_strerror) comedi_strerror_ = nullptr;
    decltype(&::comedi_get_driver_name) comedi_get_driver_name_ = nullptr;
    decltype(&::comedi_get_board_name) comedi_get_board_name_ = nullptr;
    decltype(&::comedi_get_n_subdevices) comedi_get_n_subdevices_ = nullptr;
    decltype(&::comedi_find_subdevice_by_type) comedi_find_subdevice_by_type_ = nullptr;
    decltype(&::comedi_get_subdevice_type) comedi_get_subdevice_type_ = nullptr;
    decltype(&::comedi_get_subdevice_flags) comedi_get_subdevice_flags_ = nullptr;
    decltype(&::comedi_get_n_channels) comedi_get_n_channels_ = nullptr;
    decltype(&::comedi_get_maxdata) comedi_get_maxdata_ = nullptr;
    decltype(&::comedi_get_n_ranges) comedi_get_n_ranges_ = nullptr;
    decltype(&::comedi_get_range) comedi_get_range_ = nullptr;
    decltype(&::comedi_data_read) comedi_data_read_ = nullptr;
    decltype(&::comedi_data_read_delayed) comedi_data_read_delayed_ = nullptr;
    decltype(&::comedi_to_phys) comedi_to_phys_ = nullptr;
};

}  // namespace

std::unique_ptr<DetectorBackend> open_comedi_detector(const Uri& uri) {
    uri.allow_keys({"subdevice", "channels", "range", "aref", "rate_hz", "settle_ns", "names", "lib"});
    return std::make_unique<ComediDetector>(uri, uri.text("lib", "libcomedi.so.0"));
}

}  // namespace otf::drivers

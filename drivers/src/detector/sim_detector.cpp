// sim: the position detector of a simulated world (otforce/sim.h): the trapped bead's
// offset from the beam as a back-focal-plane detector reports it, volts = offset / Rd
// (physics.md section 6) plus white Gaussian detector noise, saturated at the range.
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "detector/backend.hpp"
#include "serial/ascii.hpp"
#include "sim/rig.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

const char* const axis_names[] = {"x", "y", "z"};

class SimDetector : public DetectorBackend {
public:
    SimDetector(std::shared_ptr<Rig> rig, int axes, const Xyz& rd_um_per_V, double noise_V, double range_V,
                std::uint64_t seed)
        : rig_(std::move(rig)), rd_um_per_V_(rd_um_per_V), noise_V_(noise_V), range_V_(range_V), random_(seed) {
        for (int a = 0; a < axes; ++a) channels_.push_back({axis_names[a], -range_V, range_V});
    }

    const std::vector<DetectorChannel>& channels() const override { return channels_; }

    DetectorSample sample() override {
        const Rig::BeadOffset seen = rig_->bead_offset();
        DetectorSample s;
        s.time_s = seen.time_s;
        s.index = next_index_++;
        s.count = static_cast<int>(channels_.size());
        for (int a = 0; a < s.count; ++a) {
            const double offset_um = seen.offset_um ? (*seen.offset_um)[a] : 0.0;
            double v = offset_um / rd_um_per_V_[a] + noise_V_ * normal_(random_);
            if (std::fabs(v) >= range_V_) {
                v = std::copysign(range_V_, v);
                s.saturated |= 1u << a;
            }
            s.volts[a] = v;
        }
        return s;
    }

    DeviceInfo device_info() const override {
        DeviceInfo info{{"world", rig_->name()}};
        for (std::size_t a = 0; a < channels_.size(); ++a)
            info.push_back({std::string("rd_") + axis_names[a] + "_um_per_V", Uri::format(rd_um_per_V_[a])});
        info.push_back({"noise_V", Uri::format(noise_V_)});
        info.push_back({"range_V", Uri::format(range_V_)});
        return info;
    }

private:
    std::shared_ptr<Rig> rig_;
    Xyz rd_um_per_V_;
    double noise_V_, range_V_;
    std::mt19937_64 random_;
    std::normal_distribution<double> normal_;
    std::uint64_t next_index_ = 0;
    std::vector<DetectorChannel> channels_;
};

// rd_um_per_V=R (every axis) or R1,R2[,R3] (one per axis): finite and non-zero.
Xyz sensitivities(const Uri& uri, int axes) {
    const std::string where = "device URI '" + uri.text() + "': rd_um_per_V";
    const std::vector<std::string> words = split(uri.text("rd_um_per_V", "0.5"), ',');
    if (words.size() != 1 && words.size() != static_cast<std::size_t>(axes))
        throw Error(OTF_E_INVALID_ARG, where + " takes one value or one per axis (" + std::to_string(axes) + ")");
    Xyz rd{};
    for (int a = 0; a < 3; ++a) {
        const std::string& w = words[words.size() == 1 ? 0 : static_cast<std::size_t>(std::min(a, axes - 1))];
        try {
            rd[a] = parse_number(w, where);
        } catch (const Error& e) {
            throw Error(OTF_E_INVALID_ARG, e.what());
        }
        if (rd[a] == 0) throw Error(OTF_E_INVALID_ARG, where + " must not be zero");
    }
    return rd;
}

}  // namespace

std::unique_ptr<DetectorBackend> open_sim_detector(const Uri& uri) {
    uri.allow_keys({"world", "rd_um_per_V", "noise_V", "range_V", "axes", "seed"});
    if (!uri.path().empty())
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': sim: takes no path (sim:?world=NAME)");
    const double axes = uri.number("axes", 2);
    if (axes != 2 && axes != 3) throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': axes must be 2 or 3");
    const Xyz rd = sensitivities(uri, static_cast<int>(axes));
    const double noise_V = uri.number("noise_V", 0.002);
    if (!(noise_V >= 0 && noise_V <= 10))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': noise_V must lie in [0, 10] V");
    const double range_V = uri.number("range_V", 10);
    if (!(range_V > 0 && range_V <= 100))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': range_V must lie in (0, 100] V");
    std::shared_ptr<Rig> rig = open_world(uri);
    const double seed = uri.number("seed", static_cast<double>(rig->options().seed));
    if (!(seed >= 0 && seed < 9007199254740992.0 && seed == std::floor(seed)))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': seed must be a whole number >= 0");
    return std::make_unique<SimDetector>(std::move(rig), static_cast<int>(axes), rd, noise_V, range_V,
                                         static_cast<std::uint64_t>(seed));
}

}  // namespace otf::drivers

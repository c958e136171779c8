// sim: a stage with a travel range, a slew-rate limit and a first-order lag, in real time.
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "stage/backend.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

using Clock = std::chrono::steady_clock;

// One axis: dp/dt = clamp((setpoint - p) / tau, -slew, +slew). The rate is slew-limited
// while the error exceeds slew*tau, then the error decays as exp(-t/tau); both phases are
// integrated in closed form, so the answer does not depend on how often it is asked.
double advance_axis(double position, double setpoint, double dt, double slew, double tau) {
    double error = setpoint - position;
    const double knee = slew * tau;
    if (std::fabs(error) > knee) {
        const double linear_time = (std::fabs(error) - knee) / slew;
        if (dt <= linear_time) return position + std::copysign(slew * dt, error);
        error = std::copysign(knee, error);
        dt -= linear_time;
    }
    return setpoint - error * std::exp(-dt / tau);
}

class SimStage : public StageBackend {
public:
    SimStage(double travel_um, double slew_um_s, double tau_s)
        : travel_um_(travel_um), slew_um_s_(slew_um_s), tau_s_(tau_s), last_(Clock::now()) {
        for (int i = 0; i < 3; ++i) position_[i] = setpoint_[i] = travel_um / 2;
    }
    Travel travel() override { return {{0, 0, 0}, {travel_um_, travel_um_, travel_um_}}; }
    void move(const Xyz& setpoint_um, int axes) override {
        update();
        for (int i = 0; i < 3; ++i)
            if (axes & (1 << i)) setpoint_[i] = setpoint_um[i];
    }
    Xyz position() override {
        update();
        return position_;
    }

private:
    void update() {
        const Clock::time_point now = Clock::now();
        const double dt = std::chrono::duration<double>(now - last_).count();
        last_ = now;
        for (int i = 0; i < 3; ++i)
            position_[i] = advance_axis(position_[i], setpoint_[i], dt, slew_um_s_, tau_s_);
    }
    double travel_um_, slew_um_s_, tau_s_;
    Xyz position_{}, setpoint_{};
    Clock::time_point last_;
};

double positive_key(const Uri& uri, const char* key, double fallback) {
    const double value = uri.number(key, fallback);
    if (!(value > 0))
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': " + key +
                                           " must be positive, not " + std::to_string(value));
    return value;
}

}  // namespace

std::unique_ptr<StageBackend> open_sim_stage(const Uri& uri) {
    uri.allow_keys({"travel_um", "slew_um_s", "tau_s"});
    if (!uri.path().empty())
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': sim: takes no path");
    return std::make_unique<SimStage>(positive_key(uri, "travel_um", 80.0),
                                      positive_key(uri, "slew_um_s", 1000.0),
                                      positive_key(uri, "tau_s", 0.002));
}

}  // namespace otf::drivers

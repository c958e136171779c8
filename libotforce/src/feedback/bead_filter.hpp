// The trapped bead's mean offset from noisy, irregularly timed offsets: a Kalman filter on
// the overdamped Langevin model of the trap (physics.md section 11).
#pragma once

#include <Eigen/Core>
#include <array>

namespace otf::feedback {

struct BeadFilterModel {
    Eigen::Vector3d stiffness_pN_per_um;  // kappa per axis
    Eigen::Vector3d drag_pN_s_per_um;     // gamma per axis, wall-corrected
    double thermal_energy_pN_um;          // k_B T
    double detector_noise_um;             // sd of one measurement
    double force_drift_pN_per_sqrt_s;     // the mean force's random walk
};

// What the filter settles to at a fixed sample period: physics.md section 11.
struct FilterSteadyState {
    double delay_s;     // lag of the mean estimate's impulse response (its DC group delay)
    double noise_pN;    // sd of the force estimate about the true mean force (x axis)
};

class BeadFilter {
public:
    explicit BeadFilter(const BeadFilterModel& model);

    // Takes the offset measured at time_s; false (and nothing changes) if time_s is older
    // than the filter's state or the offset is not finite.
    bool update(double time_s, const Eigen::Vector3d& offset_um);
    bool started() const { return started_; }
    double time_s() const { return time_s_; }
    // The mean offset: the thermal excursion about it removed.
    Eigen::Vector3d mean_um() const;
    FilterSteadyState steady_state(double period_s) const;

private:
    struct Axis {
        double stiffness_pN_per_um;
        double relax_per_s;   // kappa / gamma
        double thermal_var_um2;  // k_B T / kappa, the excursion's stationary variance
        double drift_um2_per_s;  // (force drift / kappa)^2
        Eigen::Vector2d x;    // mean, excursion
        Eigen::Matrix2d p;
        double alarm;         // EWMA of the normalised innovation (a contact detector)
    };
    static void predict(Axis& a, double dt_s);
    void correct(Axis& a, double z_um) const;

    std::array<Axis, 3> axes_;
    double measurement_var_um2_;
    bool started_ = false;
    double time_s_ = 0;
};

}  // namespace otf::feedback

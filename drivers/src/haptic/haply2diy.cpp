// Haply 2DIY over USB CDC, with the framing of Haply's open hAPI (Board/Device classes):
// host frames are [type][device ID][parameter bytes][little-endian float32...]; type 1 sets
// the motors and encoders up (motor mask, directions, encoder mask, directions, sensor and
// PWM counts, then offset and resolution per encoder; no reply), type 2 sends the motor
// torques and is answered with [device ID][encoder angle in degrees, float32...].
// The mechanism is hAPI's pantograph (hardware version 3: links l = 70 mm, L = 90 mm,
// motors d = 0 mm apart); the device is planar, so z is 0.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/error.hpp"
#include "haptic/backend.hpp"
#include "serial/ascii.hpp"
#include "serial/serial_link.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

constexpr double pi = 3.14159265358979323846;
constexpr double link_l_m = 0.07, link_L_m = 0.09, motor_gap_m = 0.0;
constexpr std::uint8_t type_setup = 1, type_torques = 2;

struct Point2 {
    double x, y;
};

// hAPI pantograph forward kinematics: the end effector E where the two distal links
// (length L) from the elbows A and B meet. Angles in radians; metres.
bool end_effector(double th1, double th2, Point2& e) {
    const double xa = link_l_m * std::cos(th1), ya = link_l_m * std::sin(th1);
    const double xb = motor_gap_m + link_l_m * std::cos(th2), yb = link_l_m * std::sin(th2);
    if (std::fabs(xb - xa) < 1e-12) return false;
    const double r = xa * xa + ya * ya, s = xb * xb + yb * yb;
    const double m = (ya - yb) / (xb - xa), n = 0.5 * (s - r) / (xb - xa);
    const double a = m * m + 1, b = 2 * (m * n - m * xa - ya);
    const double c = n * n - 2 * n * xa + r - link_L_m * link_L_m;
    const double disc = b * b - 4 * a * c;
    if (!(disc >= 0)) return false;
    e.y = (-b + std::sqrt(disc)) / (2 * a);
    e.x = m * e.y + n;
    return std::isfinite(e.x) && std::isfinite(e.y);
}

void put_float(std::string& frame, float value) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    for (int i = 0; i < 4; ++i) frame += static_cast<char>((bits >> (8 * i)) & 0xff);
}

float get_float(const std::string& bytes, std::size_t at) {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i)
        bits |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

class Haply2Diy : public HapticBackend {
public:
    Haply2Diy(std::unique_ptr<ByteLink> link, int device_id, HapticLimits limits, double timeout_s)
        : link_(std::move(link)), where_("haply2diy " + link_->path()),
          id_(static_cast<std::uint8_t>(device_id)), limits_(limits),
          timeout_s_(timeout_s) {
        // hAPI's hardware-version-3 set-up: actuator 1 on port 2, actuator 2 on port 1,
        // both counter-clockwise; encoders likewise, offsets 168 and 12 degrees,
        // 4880 counts per turn. Per port (1, 2): actuator 2, actuator 1.
        std::string frame;
        frame += static_cast<char>(type_setup);
        frame += static_cast<char>(id_);
        frame += std::string("\x03\x01\x01", 3);  // motor mask (ports 1, 2), directions
        frame += std::string("\x03\x01\x01", 3);  // encoder mask, directions
        frame += std::string("\x00\x00", 2);      // no analog sensors, no PWM pins
        for (float v : {12.0f, 4880.0f, 168.0f, 4880.0f}) put_float(frame, v);
        link_->write(frame, Deadline(timeout_s_));
        exchange();  // the first sample
    }

    HapticLimits limits() const override { return limits_; }

    HapticSample read() override {
        exchange();
        return sample_;
    }

    void set_force(const Xyz& force_N) override {
        force_N_ = force_N;
        exchange();
    }

private:
    // tau = J^T f, with the Jacobian of the forward kinematics by central differences.
    void torques(double& tau1, double& tau2) const {
        const double h = 1e-6;
        Point2 p1, m1, p2, m2;
        tau1 = tau2 = 0;
        if (!end_effector(th1_ + h, th2_, p1) || !end_effector(th1_ - h, th2_, m1) ||
            !end_effector(th1_, th2_ + h, p2) || !end_effector(th1_, th2_ - h, m2))
            return;
        const double fx = force_N_[0], fy = force_N_[1];
        tau1 = ((p1.x - m1.x) * fx + (p1.y - m1.y) * fy) / (2 * h);
        tau2 = ((p2.x - m2.x) * fx + (p2.y - m2.y) * fy) / (2 * h);
        // Near the forward-kinematic singularity (distal links in line) J grows without
        // bound, and a garbled angle can land there. Over the rest of the workspace each
        // column of J is at most 0.08 m long, so capping each torque at max_force x (l + L),
        // both scaled together to keep the direction, never changes a regular force.
        const double cap_N_m = limits_.max_force_N * (link_l_m + link_L_m);
        const double largest = std::max(std::fabs(tau1), std::fabs(tau2));
        if (largest > cap_N_m) {
            tau1 *= cap_N_m / largest;
            tau2 *= cap_N_m / largest;
        }
    }

    // One cycle: send the torques for the newest force, read the two encoder angles.
    void exchange() {
        const Deadline deadline(timeout_s_);
        double tau1, tau2;
        torques(tau1, tau2);
        std::string frame;
        frame += static_cast<char>(type_torques);
        frame += static_cast<char>(id_);
        put_float(frame, static_cast<float>(tau2));  // port 1 drives actuator 2
        put_float(frame, static_cast<float>(tau1));
        link_->write(frame, deadline);
        std::string reply;
        while (reply.size() < 9) {
            if (link_->read_some(reply, deadline) == 0) {
                if (reply.empty()) throw Error(OTF_E_TIMEOUT, where_ + ": no reply within the timeout");
                throw Error(OTF_E_PROTOCOL, where_ + ": partial reply '" + printable(reply) + "'");
            }
        }
        if (reply.size() != 9 || static_cast<std::uint8_t>(reply[0]) != id_)
            throw Error(OTF_E_PROTOCOL, where_ + ": garbled reply '" + printable(reply) +
                                            "' (expected device ID " + std::to_string(id_) +
                                            " and two angles)");
        // Port 1 carries encoder 2, port 2 encoder 1.
        const double angle2_deg = get_float(reply, 1), angle1_deg = get_float(reply, 5);
        Point2 e;
        const double th1 = angle1_deg * pi / 180, th2 = angle2_deg * pi / 180;
        if (!std::isfinite(angle1_deg) || !std::isfinite(angle2_deg) || !end_effector(th1, th2, e))
            throw Error(OTF_E_PROTOCOL, where_ + ": garbled reply: angles " +
                                            std::to_string(angle1_deg) + ", " +
                                            std::to_string(angle2_deg) +
                                            " deg are outside the mechanism");
        const auto now = std::chrono::steady_clock::now();
        const Xyz position{e.x * 1000, e.y * 1000, 0};
        if (have_sample_) {
            const double dt = std::chrono::duration<double>(now - sampled_at_).count();
            for (int i = 0; i < 3; ++i)
                sample_.velocity_mm_s[i] = dt > 0 ? (position[i] - sample_.position_mm[i]) / dt : 0;
        }
        sample_.position_mm = position;
        sampled_at_ = now;
        have_sample_ = true;
        th1_ = th1;
        th2_ = th2;
    }

    std::unique_ptr<ByteLink> link_;
    const std::string where_;  // for messages; made once, not on every 1 kHz exchange
    std::uint8_t id_;
    HapticLimits limits_;
    double timeout_s_;
    Xyz force_N_{};
    double th1_ = 0, th2_ = 0;
    HapticSample sample_;
    bool have_sample_ = false;
    std::chrono::steady_clock::time_point sampled_at_;
};

}  // namespace

std::unique_ptr<HapticBackend> haply2diy_over(std::unique_ptr<ByteLink> link, int device_id,
                                              HapticLimits limits, double timeout_s) {
    return std::make_unique<Haply2Diy>(std::move(link), device_id, limits, timeout_s);
}

std::unique_ptr<HapticBackend> open_haply2diy(const Uri& uri, double timeout_s) {
    uri.allow_keys({"baud", "device_id", "max_force_N", "damping_N_s_per_mm", "stiffness_N_per_mm"});
    const double id = uri.number("device_id", 5);
    if (id != std::floor(id) || id < 0 || id > 255)
        throw Error(OTF_E_INVALID_ARG, "device URI '" + uri.text() + "': device_id must be 0-255");
    const HapticLimits limits = limits_from_uri(uri, {2.0, 0.002, 0.3});
    return haply2diy_over(std::make_unique<SerialLink>(
                              uri.device_path(), serial_baud(uri.number("baud", 115200), "haply2diy")),
                          static_cast<int>(id), limits, timeout_s);
}

}  // namespace otf::drivers

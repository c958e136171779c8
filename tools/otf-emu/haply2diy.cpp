// The Haply 2DIY board as hAPI speaks to it: a type-1 frame sets the motors and encoders
// up, every type-2 frame carries one torque per motor and is answered with the device ID
// and one angle (degrees, little-endian float32) per encoder. The emulated joints rest at
// 150 and 30 degrees and yield to the torque sent (a compliance of 20 deg per N m), so a
// force the driver commands shows up in the position it reads back.
#include <bitset>
#include <cstdint>
#include <cstring>

#include "device.hpp"

namespace otf::emu {

namespace {

constexpr double rest_deg[2] = {150.0, 30.0};  // encoder 1, encoder 2
constexpr double compliance_deg_per_N_m = 20.0;

float get_float(const std::string& bytes, std::size_t at) {
    std::uint32_t bits = 0;
    for (int i = 0; i < 4; ++i)
        bits |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    float value;
    std::memcpy(&value, &bits, sizeof value);
    return value;
}

void put_float(std::string& out, float value) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    for (int i = 0; i < 4; ++i) out += static_cast<char>((bits >> (8 * i)) & 0xff);
}

int ports_in(std::uint8_t mask) { return static_cast<int>(std::bitset<4>(mask & 0x0f).count()); }

class Haply2Diy : public Device {
public:
    explicit Haply2Diy(const DeviceConfig&) {}

    std::optional<std::string> take_command(std::string& in) override {
        while (!in.empty()) {
            const auto type = static_cast<std::uint8_t>(in[0]);
            std::size_t length = 0;
            if (type == 1) {
                length = setup_length(in);
            } else if (type == 2) {
                length = 2 + pwms_ + 4 * motors_;
            } else {
                in.erase(0, 1);  // not a frame start: the real board skips it too
                continue;
            }
            if (length == 0 || in.size() < length) return std::nullopt;
            std::string frame = in.substr(0, length);
            in.erase(0, length);
            return frame;
        }
        return std::nullopt;
    }

    std::string reply(const std::string& frame) override {
        const auto id = static_cast<std::uint8_t>(frame[1]);
        if (frame[0] == 1) {
            std::size_t at = 2;
            const auto motor_mask = static_cast<std::uint8_t>(frame[at]);
            motors_ = ports_in(motor_mask);
            at += 1 + motors_;
            encoders_ = ports_in(static_cast<std::uint8_t>(frame[at]));
            at += 1 + encoders_;
            at += 1 + static_cast<std::uint8_t>(frame[at]);
            pwms_ = static_cast<std::uint8_t>(frame[at]);
            return "";
        }
        // Torques per port: port 1 drives encoder 2's joint, port 2 encoder 1's.
        double torque_port[2] = {0, 0};
        for (int i = 0; i < motors_ && i < 2; ++i) torque_port[i] = get_float(frame, 2 + pwms_ + 4 * i);
        const double angle1 = rest_deg[0] + compliance_deg_per_N_m * torque_port[1];
        const double angle2 = rest_deg[1] + compliance_deg_per_N_m * torque_port[0];
        std::string out(1, static_cast<char>(id));
        if (encoders_ >= 2) {
            put_float(out, static_cast<float>(angle2));  // port 1 first
            put_float(out, static_cast<float>(angle1));
        }
        return out;
    }

    // A binary frame has no checksum; the device ID is the one byte a driver can check.
    std::size_t garble_index(const std::string&) const override { return 0; }

private:
    // The length of a complete type-1 frame at the front of `in`, or 0 if not all there.
    static std::size_t setup_length(const std::string& in) {
        std::size_t at = 2;
        if (in.size() <= at) return 0;
        at += 1 + ports_in(static_cast<std::uint8_t>(in[at]));
        if (in.size() <= at) return 0;
        const int encoders = ports_in(static_cast<std::uint8_t>(in[at]));
        at += 1 + encoders;
        if (in.size() <= at) return 0;
        at += 1 + static_cast<std::uint8_t>(in[at]);
        if (in.size() <= at) return 0;
        at += 1 + static_cast<std::uint8_t>(in[at]);
        return at + 8 * encoders;
    }

    int motors_ = 0, encoders_ = 0, pwms_ = 0;
};

}  // namespace

std::unique_ptr<Device> make_haply2diy(const DeviceConfig& config) {
    return std::make_unique<Haply2Diy>(config);
}

}  // namespace otf::emu

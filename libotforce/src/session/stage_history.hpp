// Where the stage was at a given time (otforce/session.h, "Camera frames"): the targets the
// ticks commanded and the positions the stage measured, each in a fixed-size ring that one
// thread (the haptic loop) writes without allocating or locking and any thread reads.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <vector>

namespace otf::session {

// A ring of timestamped points with one writer and lock-free readers. Each slot carries a
// sequence number (a seqlock per slot): a reader that finds it changed while it read,
// because the writer lapped the ring, knows the point is gone instead of reading a torn one.
class PointRing {
public:
    struct Point {
        double t_s;
        Eigen::Vector3d xyz;
    };

    explicit PointRing(std::size_t capacity);

    // The writer. Points must come in non-decreasing time; an older one is ignored.
    void push(double t_s, const Eigen::Vector3d& xyz) noexcept;

    // The readers. Whether any point was ever overwritten (the oldest are gone).
    bool wrapped() const noexcept;
    // The points bracketing t_s: the last one at or before it and the first one after it,
    // either empty where none is kept. Both empty when the ring is empty.
    struct Bracket {
        std::optional<Point> before, after;
    };
    Bracket bracket(double t_s) const noexcept;
    std::optional<Point> newest() const noexcept;

private:
    struct Slot {
        std::atomic<std::uint64_t> sequence{0};  // 2n + 2 once point n is written whole
        std::atomic<double> t_s{0}, x{0}, y{0}, z{0};
    };
    std::optional<Point> read(std::uint64_t n) const noexcept;

    std::vector<Slot> slots_;
    std::atomic<std::uint64_t> written_{0};
    double last_t_s_ = -1e300;  // the writer's own
};

// The stage's position at an exposure time, from the commanded targets corrected by the
// measured positions (session.h).
class StageHistory {
public:
    // start_um: where the stage is before the first command.
    explicit StageHistory(const Eigen::Vector3d& start_um);

    // The haptic thread's writes.
    void commanded(double t_s, const Eigen::Vector3d& target_um) noexcept;
    void measured(double t_s, const Eigen::Vector3d& position_um) noexcept;

    // The position at t_s. Throws OTF_E_DOMAIN when t_s lies before what the rings keep.
    Eigen::Vector3d at(double t_s) const;
    // The newest tick time, if any tick has been recorded.
    std::optional<double> newest_command_s() const noexcept;

private:
    std::optional<Eigen::Vector3d> commanded_at(double t_s) const noexcept;
    Eigen::Vector3d residual_at(double t_s) const noexcept;

    Eigen::Vector3d start_um_;
    PointRing commanded_, measured_;
};

}  // namespace otf::session

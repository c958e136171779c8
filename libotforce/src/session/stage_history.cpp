#include "session/stage_history.hpp"

#include <string>

#include "core/error.hpp"

namespace otf::session {

namespace {
// 8 s of ticks at 1 kHz (session.h), and 100 s of measurements at 10 Hz.
constexpr std::size_t commanded_capacity = 8192;
constexpr std::size_t measured_capacity = 1024;

Eigen::Vector3d lerp(const PointRing::Point& a, const PointRing::Point& b, double t_s) {
    const double span = b.t_s - a.t_s;
    if (!(span > 0)) return b.xyz;
    return a.xyz + (b.xyz - a.xyz) * ((t_s - a.t_s) / span);
}
}  // namespace

PointRing::PointRing(std::size_t capacity) : slots_(capacity) {}

void PointRing::push(double t_s, const Eigen::Vector3d& xyz) noexcept {
    if (t_s < last_t_s_) return;
    last_t_s_ = t_s;
    const std::uint64_t n = written_.load(std::memory_order_relaxed);
    Slot& slot = slots_[n % slots_.size()];
    slot.sequence.store(2 * n + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    slot.t_s.store(t_s, std::memory_order_relaxed);
    slot.x.store(xyz.x(), std::memory_order_relaxed);
    slot.y.store(xyz.y(), std::memory_order_relaxed);
    slot.z.store(xyz.z(), std::memory_order_relaxed);
    slot.sequence.store(2 * n + 2, std::memory_order_release);
    written_.store(n + 1, std::memory_order_release);
}

std::optional<PointRing::Point> PointRing::read(std::uint64_t n) const noexcept {
    const Slot& slot = slots_[n % slots_.size()];
    const std::uint64_t before = slot.sequence.load(std::memory_order_acquire);
    if (before != 2 * n + 2) return std::nullopt;  // not written yet, or lapped
    Point p{slot.t_s.load(std::memory_order_relaxed),
            Eigen::Vector3d(slot.x.load(std::memory_order_relaxed),
                            slot.y.load(std::memory_order_relaxed),
                            slot.z.load(std::memory_order_relaxed))};
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.sequence.load(std::memory_order_relaxed) != before) return std::nullopt;
    return p;
}

bool PointRing::wrapped() const noexcept {
    return written_.load(std::memory_order_acquire) > slots_.size();
}

std::optional<PointRing::Point> PointRing::newest() const noexcept {
    const std::uint64_t count = written_.load(std::memory_order_acquire);
    if (count == 0) return std::nullopt;
    return read(count - 1);
}

PointRing::Bracket PointRing::bracket(double t_s) const noexcept {
    const std::uint64_t count = written_.load(std::memory_order_acquire);
    const std::uint64_t oldest = count > slots_.size() ? count - slots_.size() : 0;
    // The first point later than t_s. A point the writer has lapped is older than every
    // point kept, so it counts as "not later".
    std::uint64_t lo = oldest, hi = count;
    while (lo < hi) {
        const std::uint64_t mid = lo + (hi - lo) / 2;
        const std::optional<Point> p = read(mid);
        if (!p || p->t_s <= t_s) lo = mid + 1;
        else hi = mid;
    }
    Bracket b;
    if (lo > oldest) b.before = read(lo - 1);
    if (lo < count) b.after = read(lo);
    return b;
}

StageHistory::StageHistory(const Eigen::Vector3d& start_um)
    : start_um_(start_um), commanded_(commanded_capacity), measured_(measured_capacity) {}

void StageHistory::commanded(double t_s, const Eigen::Vector3d& target_um) noexcept {
    commanded_.push(t_s, target_um);
}

void StageHistory::measured(double t_s, const Eigen::Vector3d& position_um) noexcept {
    measured_.push(t_s, position_um);
}

std::optional<double> StageHistory::newest_command_s() const noexcept {
    const std::optional<PointRing::Point> p = commanded_.newest();
    if (!p) return std::nullopt;
    return p->t_s;
}

std::optional<Eigen::Vector3d> StageHistory::commanded_at(double t_s) const noexcept {
    const PointRing::Bracket b = commanded_.bracket(t_s);
    if (b.before && b.after) return lerp(*b.before, *b.after, t_s);
    // After the newest target the stage holds it (the stream keeps the last target).
    if (b.before) return b.before->xyz;
    // Before the first target nothing had moved the stage from its start, unless the
    // ring has lapped the targets that did.
    if (!commanded_.wrapped()) return start_um_;
    return std::nullopt;
}

// measured - commanded, interpolated between the measurements around t_s and held beyond
// the newest: the stage's lag behind its targets and any offset of its sensor.
Eigen::Vector3d StageHistory::residual_at(double t_s) const noexcept {
    const PointRing::Bracket b = measured_.bracket(t_s);
    auto residual = [&](const std::optional<PointRing::Point>& m) -> std::optional<PointRing::Point> {
        if (!m) return std::nullopt;
        const std::optional<Eigen::Vector3d> c = commanded_at(m->t_s);
        if (!c) return std::nullopt;
        return PointRing::Point{m->t_s, m->xyz - *c};
    };
    const std::optional<PointRing::Point> before = residual(b.before), after = residual(b.after);
    if (before && after) return lerp(*before, *after, t_s);
    if (before) return before->xyz;
    if (after) return after->xyz;
    return Eigen::Vector3d::Zero();
}

Eigen::Vector3d StageHistory::at(double t_s) const {
    require_finite("exposure_time_s", t_s);
    const std::optional<Eigen::Vector3d> command = commanded_at(t_s);
    if (!command)
        throw Error(OTF_E_DOMAIN, "the stage history no longer reaches back to " +
                                      std::to_string(t_s) + " s");
    return *command + residual_at(t_s);
}

}  // namespace otf::session

// otf-bench-guidance: the cost of one full force tick (field + fixture + drag + saturation)
// against scene size, with the grid and, measured in the same run, with every obstacle
// visited (OTF_INDEX_NONE). Prints JSON. A benchmark, not a test: it judges nothing by
// time except against the targets it reports.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "otforce/otforce.h"

namespace {

using otf::cli::check;
using Clock = std::chrono::steady_clock;

struct Deleter {
    void operator()(otf_scene* s) const { otf_scene_free(s); }
    void operator()(otf_guidance* g) const { otf_guidance_free(g); }
    void operator()(otf_frames* f) const { otf_frames_free(f); }
};
template <class T>
using Owned = std::unique_ptr<T, Deleter>;

// N obstacle spheres of 1.5-2.0 um at one per 100 um^2 (a dense sample), the trapped
// sphere, and an anchor with a selected binding site at the centre, so that the fixture
// acts for ticks near it.
Owned<otf_scene> make_scene(int obstacles, int index, double* side_um) {
    otf_scene_options opts;
    check(otf_scene_options_init(&opts, sizeof opts));
    opts.spatial_index = index;
    otf_scene* raw = nullptr;
    check(otf_scene_new(&raw, &opts));
    Owned<otf_scene> scene(raw);
    *side_um = std::sqrt(100.0 * obstacles);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> along(0, *side_um), radius(1.5, 2.0);
    const double origin[3] = {0, 0, 2}, anchor[3] = {*side_um / 2, *side_um / 2, 1.845};
    const double angles[2] = {0, 180};
    check(otf_scene_add_sphere(scene.get(), 0, OTF_ROLE_MOBILE, origin, 1.75));
    check(otf_scene_set_trapped(scene.get(), 0));
    check(otf_scene_add_sphere(scene.get(), 1, OTF_ROLE_ANCHOR, anchor, 1.845));
    for (int i = 0; i < obstacles; ++i) {
        const double c[3] = {along(rng), along(rng), 2};
        check(otf_scene_add_sphere(scene.get(), 2 + i, OTF_ROLE_OBSTACLE, c, radius(rng)));
    }
    check(otf_scene_set_pattern(scene.get(), 1, angles, 2));
    check(otf_scene_select_site(scene.get(), 0));
    check(otf_scene_commit(scene.get()));
    return scene;
}

// Nanoseconds per tick over random positions in the scene, run for at least min_s.
double ns_per_tick(otf_guidance* g, double side_um, double min_s) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> along(0, side_um), speed(-70, 70);
    std::vector<double> points(3 * 4096), velocities(3 * 4096);
    for (std::size_t i = 0; i < points.size(); ++i) {
        points[i] = i % 3 == 2 ? 2.0 : along(rng);
        velocities[i] = speed(rng);
    }
    otf_guidance_forces out;
    std::memset(&out, 0, sizeof out);
    out.struct_size = sizeof out;
    double sink = 0;
    long ticks = 0;
    const auto start = Clock::now();
    double elapsed = 0;
    do {
        for (int k = 0; k < 64; ++k, ++ticks) {
            const std::size_t i = 3 * (static_cast<std::size_t>(ticks) % 4096);
            check(otf_guidance_evaluate(&out, g, &points[i], &velocities[i], 10.0));
            sink += out.total_N[0];
        }
        elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    } while (elapsed < min_s);
    if (sink == 12345.678) std::puts("");  // keep the loop's work observable
    return elapsed / static_cast<double>(ticks) * 1e9;
}

const char* const usage_text =
    "usage: otf-bench-guidance [--quick] [--min-seconds S]\n"
    "\n"
    "Times one full guidance tick for scenes of 10 to 100000 obstacles, with the grid and\n"
    "with every obstacle visited, and prints JSON with the targets (<= 1 us at 100\n"
    "obstacles, <= 5 us at 100000, <= 0.5 % of a 1 ms haptic period).\n"
    "  --quick          10 to 1000 obstacles, short runs (a smoke test)\n"
    "  --min-seconds S  time each case for at least S seconds (default 0.3)\n";

}  // namespace

int main(int argc, char** argv) {
    return otf::cli::run("otf-bench-guidance", [&] {
        const std::vector<std::string> words(argv + 1, argv + argc);
        if (!words.empty() && (words[0] == "--help" || words[0] == "-h")) {
            std::fputs(usage_text, stdout);
            return otf::cli::exit_ok;
        }
        if (!words.empty() && words[0] == "--version") {
            std::printf("otf-bench-guidance (otforce) %s\n", otf_version_string());
            return otf::cli::exit_ok;
        }
        const otf::cli::Args args(words, {"min-seconds"}, {"quick"});
        const bool quick = args.flag("quick");
        const double min_s = args.number("min-seconds", quick ? 0.02 : 0.3);
        if (!(min_s > 0 && min_s < 60)) throw otf::cli::UsageError("--min-seconds must be in (0, 60)");

        otf_frames* raw_frames = nullptr;
        check(otf_frames_new(&raw_frames, nullptr));
        const Owned<otf_frames> frames(raw_frames);
        const std::vector<int> sizes = quick ? std::vector<int>{10, 100, 1000}
                                             : std::vector<int>{10, 100, 1000, 10000, 100000};
        std::printf("{\"benchmark\": \"guidance_tick\", \"version\": \"%s\", \"results\": [",
                    otf_version_string());
        double at_100 = 0, at_largest = 0, worst_share = 0;
        for (std::size_t s = 0; s < sizes.size(); ++s) {
            double ns[2];
            for (int index = 0; index < 2; ++index) {
                double side_um = 0;
                const Owned<otf_scene> scene = make_scene(sizes[s], index, &side_um);
                otf_guidance* raw = nullptr;
                check(otf_guidance_new(&raw, scene.get(), frames.get(), nullptr));
                const Owned<otf_guidance> guidance(raw);
                check(otf_guidance_engage(guidance.get(), 0.0));
                ns[index] = ns_per_tick(guidance.get(), side_um, min_s);
            }
            const double share = ns[0] / 1e6 * 100.0;
            worst_share = std::max(worst_share, share);
            if (sizes[s] == 100) at_100 = ns[0];
            at_largest = ns[0];
            std::printf("%s{\"obstacles\": %d, \"grid_ns_per_tick\": %.1f, \"naive_ns_per_tick\": %.1f, "
                        "\"speedup\": %.2f, \"haptic_budget_percent\": %.4f}",
                        s ? ", " : "", sizes[s], ns[0], ns[1], ns[1] / ns[0], share);
            std::fflush(stdout);
        }
        const bool full = !quick;
        std::printf("], \"targets\": {\"ns_at_100\": 1000, \"ns_at_100000\": 5000, "
                    "\"haptic_budget_percent\": 0.5}, \"meets_targets\": %s}\n",
                    full ? (at_100 <= 1000 && at_largest <= 5000 && worst_share <= 0.5 ? "true" : "false")
                         : "null");
        return otf::cli::exit_ok;
    });
}

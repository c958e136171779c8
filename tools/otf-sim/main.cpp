// otf-sim: the paper's Experiments I and II (section 8) in simulation, with a simulated
// operator under visual feedback only (V) and with haptic guidance (V+H).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/cli.hpp"
#include "cli/plot.hpp"
#include "cli/progress.hpp"
#include "otforce/otforce.h"
#include "sim/experiments.hpp"

namespace {

using otf::sim::Condition;
using json = nlohmann::ordered_json;

const char* const usage_text =
    "usage: otf-sim COMMAND [--trials N] [--seed S] [--json] [--plot out.png] [--trace F.csv]\n"
    "\n"
    "The paper's experiments with a simulated operator, under V (visual feedback only: no\n"
    "force displayed) and V+H (the guidance forces displayed).\n"
    "\n"
    "commands:\n"
    "  experiment1   steer four spheres past obstacles to an anchor (virtual scene, Fig. 9);\n"
    "                per condition, mean and sd over trials of completion_time_s,\n"
    "                steering_contact_s, steering_max_penetration_um, binding_contact_s,\n"
    "                binding_max_penetration_um, binding_max_angle_deg (Fig. 10)\n"
    "  experiment3   Experiment I's scene on the simulated rig (trap, solid spheres) under V+H\n"
    "                and V+H+F (the measured trap force felt too, from the bead's offset with\n"
    "                5 nm of detector noise): the six measures of experiment1, of where the\n"
    "                operator commands the sphere, plus escapes (re-trapped where the sphere\n"
    "                lies) and spheres placed within 60 s each\n"
    "  experiment2   bind two spheres left and right of an anchor on the simulated rig\n"
    "                (trap with finite escape force); per condition success_rate,\n"
    "                angle_deviation_deg, elevation_difference_um (Table 2, Fig. 13)\n"
    "\n"
    "options:\n"
    "  --trials N    trials per condition (default 20)\n"
    "  --seed S      first random seed (default 1); trial i uses S + i\n"
    "  --json        one JSON object: {\"conditions\": {\"V\": {...}, \"V+H\": {...}},\n"
    "                (experiment3: \"V+H\" and \"V+H+F\")\n"
    "                \"warnings\": [...]}; each measure has mean, sd and count (the trials\n"
    "                that gave a value); a measure no trial gave is null, with a warning\n"
    "  --plot F.png  bars with sd like the paper's figure\n"
    "  --trace F.csv experiment3: one row per engaged tick (what the hand felt and did, where\n"
    "                the trap and the bead were, their depth into the nearest sphere as it\n"
    "                is); tools/otf-sim/contacts.py summarises it contact by contact\n"
    "\n"
    "exit codes: 0 ok, 1 failure, 2 usage error, 3 a trace that cannot be written\n";

struct Stat {
    double mean = 0, sd = 0;
    std::size_t count = 0;
};

Stat stat(const std::vector<double>& v) {
    Stat s;
    s.count = v.size();
    if (v.empty()) return {NAN, NAN, 0};
    for (double x : v) s.mean += x;
    s.mean /= static_cast<double>(v.size());
    for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
    s.sd = v.size() > 1 ? std::sqrt(s.sd / static_cast<double>(v.size() - 1)) : 0.0;
    return s;
}

// A number for the JSON report: null where it is not finite (a measure of no trial).
json number(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

struct Measure {
    const char* key;
    const char* label;
    const char* unit;
    const char* axis;  // the plot's y axis: quantity (unit)
    std::vector<double> values[2];  // the two conditions
};

void report(const char* experiment, std::vector<Measure>& measures, int trials, long seed, bool json_out,
            const std::string& plot_path, const char* const (&names)[2]) {
    if (json_out) {
        json out = {{"experiment", experiment}, {"trials", trials}, {"seed", seed}};
        json warnings = json::array();
        for (int c = 0; c < 2; ++c) {
            json condition = json::object();
            for (const Measure& m : measures) {
                const Stat s = stat(m.values[c]);
                condition[m.key] = {{"mean", number(s.mean)}, {"sd", number(s.sd)}, {"count", s.count}};
                if (s.count == 0)
                    warnings.push_back(std::string(m.key) + " under " + names[c] +
                                       ": no trial gave a value (mean and sd are null)");
            }
            out["conditions"][names[c]] = condition;
        }
        out["warnings"] = warnings;
        std::printf("%s\n", out.dump().c_str());
    } else {
        std::printf("%-34s %22s %22s\n", "measure (mean +- sd)", names[0], names[1]);
        for (Measure& m : measures) {
            char cells[2][64];
            for (int c = 0; c < 2; ++c) {
                const Stat s = stat(m.values[c]);
                if (s.count == 0)
                    std::snprintf(cells[c], sizeof cells[c], "no value");
                else
                    std::snprintf(cells[c], sizeof cells[c], "%.3g +- %.2g %s", s.mean, s.sd, m.unit);
            }
            std::printf("%-34s %22s %22s\n", m.label, cells[0], cells[1]);
        }
    }
    for (const Measure& m : measures)
        for (int c = 0; c < 2; ++c)
            if (m.values[c].empty())
                std::fprintf(stderr, "otf-sim: %s under %s: no trial gave a value\n", m.key, names[c]);
    if (plot_path.empty()) return;
    std::vector<otf::cli::Plot> panels;
    for (Measure& m : measures) {
        otf::cli::Plot p;
        p.title = m.label;
        p.x_label = "condition";
        p.y_label = m.axis;
        p.x_categories = {names[0], names[1]};
        for (int c = 0; c < 2; ++c) {
            const Stat s = stat(m.values[c]);
            // Every measure here is a duration, depth, angle or rate: its sd whisker stops at 0.
            otf::cli::Series bar{names[c], {double(c)}, {s.mean}, otf::cli::Series::Style::bars,
                                 c ? 0x2ca02cu : 0x7f7f7fu, {s.sd}, {std::min(s.sd, s.mean)}};
            p.series.push_back(bar);
        }
        panels.push_back(p);
    }
    otf::cli::save_plots(plot_path, panels, 3);
}

}  // namespace

int main(int argc, char** argv) {
    return otf::cli::run("otf-sim", [&] {
        const std::vector<std::string> words(argv + 1, argv + argc);
        if (words.empty()) throw otf::cli::UsageError("no command given");
        if (words[0] == "--help" || words[0] == "-h") return std::fputs(usage_text, stdout), otf::cli::exit_ok;
        if (words[0] == "--version") {
            std::printf("otf-sim (otforce) %s\n", otf_version_string());
            return otf::cli::exit_ok;
        }
        const std::string command = words[0];
        if (command != "experiment1" && command != "experiment2" && command != "experiment3")
            throw otf::cli::UsageError("unknown command '" + command + "'");
        const otf::cli::Args args({words.begin() + 1, words.end()}, {"trials", "seed", "plot", "trace"}, {"json", "help"});
        if (args.flag("help")) return std::fputs(usage_text, stdout), otf::cli::exit_ok;
        const double trials_value = args.number("trials", 20);
        const double seed_value = args.number("seed", 1);
        if (!(trials_value >= 1 && trials_value <= 10000 && trials_value == std::floor(trials_value)))
            throw otf::cli::UsageError("--trials takes a whole number from 1 to 10000");
        if (!(seed_value >= 0 && seed_value < 1e15 && seed_value == std::floor(seed_value)))
            throw otf::cli::UsageError("--seed takes a whole number >= 0");
        const int trials = static_cast<int>(trials_value);
        const long seed = static_cast<long>(seed_value);
        const std::string plot_path = args.text("plot", "");
        const std::string trace_path = args.text("trace", "");
        if (!trace_path.empty() && command != "experiment3") throw otf::cli::UsageError("--trace is for experiment3");
        std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace(nullptr, std::fclose);
        if (!trace_path.empty()) {
            trace.reset(std::fopen(trace_path.c_str(), "w"));
            if (!trace) throw otf::cli::InputError("cannot write the trace '" + trace_path + "'");
            std::fputs(otf::sim::experiment_three_trace_header, trace.get());
        }
        const otf::sim::OperatorParams hand;
        const Condition conditions[2] = {Condition::visual, Condition::visual_haptic};
        otf::cli::Progress progress(command, static_cast<std::size_t>(2 * trials));
        std::size_t done = 0;
        static const char* const paper_names[2] = {"V", "V+H"};
        static const char* const feedback_names[2] = {"V+H", "V+H+F"};
        if (command == "experiment1" || command == "experiment3") {
            const bool three = command == "experiment3";
            std::vector<Measure> m = {
                {"completion_time_s", "task completion time", "s", "time (s)", {}},
                {"steering_contact_s", "steering: contact duration", "s", "contact time (s)", {}},
                {"steering_max_penetration_um", "steering: max penetration", "um", "penetration (um)", {}},
                {"binding_contact_s", "binding: contact duration", "s", "contact time (s)", {}},
                {"binding_max_penetration_um", "binding: max penetration", "um", "penetration (um)", {}},
                {"binding_max_angle_deg", "binding: max angular deviation", "deg", "angle (deg)", {}},
            };
            if (three) {
                m.push_back({"escapes", "escapes (4 spheres)", "", "escapes per trial", {}});
                m.push_back({"placed", "spheres placed (of 4)", "", "spheres placed", {}});
            }
            for (int c = 0; c < 2; ++c)
                for (int i = 0; i < trials; ++i) {
                    const auto trial_seed = static_cast<std::uint64_t>(seed + i);
                    otf::sim::ExperimentThreeTrial t;
                    if (three) t = otf::sim::run_experiment_three(c == 1, trial_seed, hand, trace.get());
                    else t.measures = otf::sim::run_experiment_one(conditions[c], trial_seed, hand);
                    const otf::sim::ExperimentOneTrial& e = t.measures;
                    const double v[8] = {e.completion_time_s, e.steering_contact_s, e.steering_max_penetration_um,
                                         e.binding_contact_s, e.binding_max_penetration_um, e.binding_max_angle_deg,
                                         static_cast<double>(t.escapes), static_cast<double>(t.placed)};
                    for (std::size_t k = 0; k < m.size(); ++k) m[k].values[c].push_back(v[k]);
                    progress.update(++done);
                }
            if (trace && std::fflush(trace.get()) != 0)
                throw std::runtime_error("writing the trace '" + trace_path + "' failed");
            report(three ? "3" : "1", m, trials, seed, args.flag("json"), plot_path, three ? feedback_names : paper_names);
        } else {
            std::vector<Measure> m = {
                {"success_rate", "success rate (no escape)", "", "share of spheres bound", {}},
                {"angle_deviation_deg", "in-plane angular deviation", "deg", "angle (deg)", {}},
                {"elevation_difference_um", "elevation difference", "um", "elevation (um)", {}},
            };
            for (int c = 0; c < 2; ++c)
                for (int i = 0; i < trials; ++i) {
                    for (const otf::sim::ExperimentTwoSphere& s :
                         otf::sim::run_experiment_two(conditions[c], static_cast<std::uint64_t>(seed + i), hand)) {
                        m[0].values[c].push_back(s.bound ? 1.0 : 0.0);
                        if (!s.bound) continue;
                        m[1].values[c].push_back(s.angle_deviation_deg);
                        m[2].values[c].push_back(s.elevation_difference_um);
                    }
                    progress.update(++done);
                }
            report("2", m, trials, seed, args.flag("json"), plot_path, paper_names);
        }
        return otf::cli::exit_ok;
    });
}

// otf-teleop: the main job. An operator at a haptic device steers a trapped microsphere
// past the others and binds it to an anchor at a chosen angle (paper Fig. 3). The session
// itself - the scene from the camera, the haptic tick, escapes, faults, the outcome - is
// otforce/session.h; this program is its scheduling and I/O: the threads, the keys, the
// bird's-eye view, the trial log and the report.
#include <pthread.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "cli/cli.hpp"
#include "cli/device_cli.hpp"
#include "otf-teleop/haptic_loop.hpp"
#include "otf-teleop/report.hpp"
#include "otf-teleop/rig.hpp"
#include "otf-teleop/spsc_ring.hpp"
#include "otf-teleop/task.hpp"
#include "otf-teleop/trial_log.hpp"
#include "otf-teleop/view.hpp"

namespace {

using Eigen::Vector3d;
using otf::cli::check;
using namespace otf::teleop;

constexpr double period_s = 0.001;  // the 1 kHz haptic loop

const char* const usage_text =
    "usage: otf-teleop [--haptic URI] [--stage URI] [--camera URI] [--beam-um X,Y,Z] [--pixel-um P]\n"
    "                  [--task TASK.json] [--duration-s T] [--condition V+H|V] [--log TRIAL.csv]\n"
    "                  [--view VIEW.png] [--snapshots DIR] [--video F.avi] [--window] [--seed S]\n"
    "                  [--baseline-s T] [--json] [--no-realtime]\n"
    "                  [--feedback guidance|trap|both] [--feedback-gain G] [--detector URI]\n"
    "                  [--rd-um-per-v R[,R,R]] [--stiffness-pn-per-um K[,K,K]] [--escape-force-pn F]\n"
    "\n"
    "Haptic teleoperation of an optical trap: steer the trapped sphere to a binding site of an\n"
    "anchor and bind it there, guided by the potential field, the virtual fixture and the drag.\n"
    "All three devices default to sim:, the simulated rig: a simulated operator at the stylus,\n"
    "the drivers' simulated stage, and a camera that renders the simulated specimen. Other URIs\n"
    "open real devices (see the drivers' README); a real camera needs --beam-um.\n"
    "\n"
    "options:\n"
    "  --beam-um X,Y,Z   where the beam sits in the camera frame, um (the simulated rig knows it)\n"
    "  --pixel-um P      one camera pixel in the sample, um (default 0.2)\n"
    "  --task F.json     {\"trapped_id\": N, \"anchor_id\": N, \"angles_deg\": [..], \"site\": K} or\n"
    "                    {\"trapped_id\": N, \"goal_um\": [x, y, z]}; ids are those printed at start-up\n"
    "                    (trapped_id 0: the sphere the beam holds). Without it: the sphere the beam\n"
    "                    holds, the nearest anchor, the side it approaches from.\n"
    "  --duration-s T    the longest session (default 30 s)\n"
    "  --condition C     V+H (default) displays the forces; V displays none\n"
    "  --feedback F      what the hand feels: guidance (default, the paper), trap (the measured\n"
    "                    trap force on the bead, from its offset that the position detector\n"
    "                    measures) or both\n"
    "  --feedback-gain G the trap force's scale to the hand, N per pN (default 0.4, >= 0)\n"
    "  --detector URI    the bead's position detector (comedi:..., replay:FILE, sim:, or a\n"
    "                    camera's region of interest around the beam, roi+CAMERA, which\n"
    "                    reads the offset in um with --beam-um and --pixel-um; see\n"
    "                    otf-detector); on the simulated rig its own (the trapped bead's true\n"
    "                    offset plus 1 nm of noise) without it, and 'roi' there is the\n"
    "                    simulated camera reading 64 x 64 px around the beam at 1000 frames/s\n"
    "  --rd-um-per-v R   the detector's displacement sensitivity, um/V, one value or one per\n"
    "                    channel (from otf-calibrate psd or active); needed with a real detector\n"
    "                    in volts, refused with a camera\n"
    "  --stiffness-pn-per-um K, --escape-force-pn F\n"
    "                    the trap's calibration (otf-calibrate); needed for trap feedback on a\n"
    "                    real rig, where the simulated world's trap is not there to read\n"
    "  --log F.csv       the trial log, one row per haptic tick, written as the session runs\n"
    "  --view F.png      the bird's-eye view at the end\n"
    "  --snapshots DIR   a bird's-eye PNG every second\n"
    "  --video F.avi     the bird's-eye view as a video (Motion JPEG, 20 frames per second)\n"
    "  --window          show the bird's-eye view in a window, where a display exists\n"
    "  --baseline-s T    first run the haptic thread T s doing nothing: the machine's timing floor\n"
    "  --json            the session report as one JSON object\n"
    "  --no-realtime     do not ask for SCHED_FIFO for the haptic thread\n"
    "\n"
    "keys (on a terminal): s engage, c clutch (zero force), q quit. The haptic device's first\n"
    "button engages too; after any fault the force stays off until the next engage.\n"
    "exit codes: 0 bound, escaped or out of time; 1 device failure or stopped early; 2 usage\n"
    "error; 3 bad input; 128 + N when signal N (INT, TERM, HUP, QUIT) ended the session, after\n"
    "the log and the report are written.\n";

volatile std::sig_atomic_t caught_signal = 0;
extern "C" void on_signal(int number) { caught_signal = number; }
const int handled_signals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// A message printed the first time, and counted after: "camera: timeout (177 times)".
// Messages that differ only in their numbers count as one.
class Once {
public:
    explicit Once(std::FILE* out) : out_(out) {}
    void say(const std::string& message) {
        std::string key;
        for (char c : message)
            if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.') || key.empty() || key.back() != '#')
                key += std::isdigit(static_cast<unsigned char>(c)) ? '#' : c;
        std::lock_guard<std::mutex> lock(mutex_);
        std::pair<std::string, unsigned long long>& entry = seen_.try_emplace(key, message, 0ULL).first->second;
        if (entry.second++ == 0) std::fprintf(out_, "otf-teleop: %s\n", message.c_str());
    }
    void summary() {
        std::lock_guard<std::mutex> lock(mutex_);
        for (const auto& entry : seen_)
            if (entry.second.second > 1)
                std::fprintf(out_, "otf-teleop: %s (%llu times)\n", entry.second.first.c_str(), entry.second.second);
    }

private:
    std::FILE* out_;
    std::mutex mutex_;
    std::map<std::string, std::pair<std::string, unsigned long long>> seen_;  // the first text, and the count
};

void require_writable(const std::string& path, const char* option) {
    std::FILE* f = std::fopen(path.c_str(), "a");
    if (f == nullptr) throw otf::cli::InputError(std::string(option) + " " + path + ": cannot write: " + std::strerror(errno));
    std::fclose(f);
}

bool ends_with(const std::string& s, const char* suffix) {
    const std::size_t n = std::strlen(suffix);
    return s.size() >= n && strcasecmp(s.c_str() + s.size() - n, suffix) == 0;
}

ViewState view_state(otf_session* session, const std::vector<Vector3d>& sites, const Shown& shown, double t,
                     const std::string& status) {
    ViewState v;
    std::int32_t ids[256], roles[256];
    double xyz[3 * 256], radius[256];
    std::size_t n = 0;
    if (otf_session_spheres(ids, roles, xyz, radius, nullptr, 256, &n, session) != OTF_OK) n = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (roles[i] == OTF_ROLE_TRAPPED) v.trapped_radius_um = radius[i];
        else v.spheres.push_back({ids[i], roles[i], Vector3d(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]), radius[i]});
    }
    v.sites_um = sites;
    v.trapped_um = Vector3d(shown.trapped[0], shown.trapped[1], shown.trapped[2]);
    v.force_N = Vector3d(shown.force[0], shown.force[1], shown.force[2]);
    v.time_s = t;
    v.status = status;
    return v;
}

// One frame into the session; its status.
int frame_in(otf_session* session, const Frame& f) {
    std::size_t count = 0;
    return otf_session_frame(&count, session, f.pixels.data(), f.width, f.height,
                             static_cast<std::size_t>(f.width) * sizeof(std::uint16_t), OTF_PIXEL_GRAY16,
                             f.exposure_s, nullptr);
}

std::string session_error(const otf_session* session) {
    char text[512];
    return otf_session_last_error_copy(text, sizeof text, session) >= 0 ? text : "";
}

}  // namespace

int main(int argc, char** argv) {
    return otf::cli::run("otf-teleop", [&]() -> int {
        const std::vector<std::string> words(argv + 1, argv + argc);
        if (!words.empty() && (words[0] == "--help" || words[0] == "-h")) return std::fputs(usage_text, stdout), otf::cli::exit_ok;
        if (!words.empty() && words[0] == "--version") return std::printf("otf-teleop (otforce) %s\n", otf_version_string()), otf::cli::exit_ok;
        const otf::cli::Args args(words, {"haptic", "stage", "camera", "beam-um", "pixel-um", "task", "duration-s", "condition",
                                          "log", "view", "snapshots", "seed", "video", "baseline-s", "feedback",
                                          "feedback-gain", "detector", "rd-um-per-v", "stiffness-pn-per-um",
                                          "escape-force-pn"},
                                  {"json", "no-realtime", "window"});
        const double duration_s = args.number("duration-s", 30.0);
        if (!(duration_s > 0 && duration_s <= 3600)) throw otf::cli::UsageError("--duration-s must be in (0, 3600]");
        const double baseline_s = args.number("baseline-s", 0.0);
        if (!(baseline_s >= 0 && baseline_s <= 600)) throw otf::cli::UsageError("--baseline-s must be in [0, 600]");
        const std::string condition = args.text("condition", "V+H");
        if (condition != "V+H" && condition != "V") throw otf::cli::UsageError("--condition takes V+H or V");
        const std::string feedback = args.text("feedback", "guidance");
        const std::int32_t feedback_mode = feedback == "guidance" ? OTF_FEEDBACK_GUIDANCE
                                           : feedback == "trap"   ? OTF_FEEDBACK_TRAP
                                           : feedback == "both"   ? OTF_FEEDBACK_BOTH
                                                                  : -1;
        if (feedback_mode < 0) throw otf::cli::UsageError("--feedback takes guidance, trap or both");
        const double feedback_gain = args.number("feedback-gain", 0.4);
        if (!(feedback_gain >= 0 && feedback_gain <= 1e6)) throw otf::cli::UsageError("--feedback-gain takes a gain from 0 to 1e6 N per pN");
        const double seed_value = args.number("seed", 1);
        if (!(seed_value >= 0 && seed_value < 1e15)) throw otf::cli::UsageError("--seed takes a whole number >= 0");
        // From here a signal ends the session cleanly: zero force, the stage held, the log and
        // the report written (the main loop below acts on it; a signal before it, at once).
        struct sigaction action {};
        action.sa_handler = on_signal;
        sigemptyset(&action.sa_mask);
        for (int s : handled_signals) sigaction(s, &action, nullptr);
        const bool json = args.flag("json");
        std::FILE* out = json ? stderr : stdout;  // with --json, the narrative goes to stderr
        Once once(stderr);

        // Every output is checked before the session starts.
        const std::string view_path = args.text("view", ""), snapshots = args.text("snapshots", ""),
                          video_path = args.text("video", "");
        if (args.has("view") && !ends_with(view_path, ".png")) throw otf::cli::UsageError("--view writes a PNG: give a .png path");
        if (args.has("video") && !ends_with(video_path, ".avi")) throw otf::cli::UsageError("--video writes Motion JPEG: give an .avi path");
        if (args.has("view")) require_writable(view_path, "--view");
        struct stat dir {};
        if (args.has("snapshots") && (stat(snapshots.c_str(), &dir) != 0 || !S_ISDIR(dir.st_mode) || access(snapshots.c_str(), W_OK) != 0))
            throw otf::cli::InputError("--snapshots " + snapshots + ": not a writable directory");
        TrialLog log(args.text("log", ""));
        const std::optional<Task> given_task = args.has("task") ? std::optional<Task>(read_task(args.text("task", ""))) : std::nullopt;

        Rig rig(args.text("haptic", "sim:"), args.text("stage", "sim:"), args.text("camera", "sim:"),
                static_cast<std::uint64_t>(seed_value));
        otf_session_options so;
        check(otf_session_options_init(&so, sizeof so));
        if (args.has("beam-um")) {
            const std::vector<double> b = otf::cli::number_list(args.text("beam-um", ""), "--beam-um");
            if (b.size() != 3) throw otf::cli::UsageError("--beam-um takes X,Y,Z");
            std::copy(b.begin(), b.end(), so.beam_camera_um);
        } else if (const std::optional<Vector3d> beam = rig.beam_camera_um()) {
            Eigen::Map<Vector3d>(so.beam_camera_um) = *beam;
        } else {
            throw otf::cli::UsageError("--beam-um X,Y,Z is needed on a real rig: where the beam sits in the camera frame");
        }
        so.pixel_size_um = args.number("pixel-um", rig.pixel_size_um().value_or(so.pixel_size_um));
        rig.travel(so.travel_min_um, so.travel_max_um);
        so.device_max_damping_N_s_per_mm = rig.haptic_damping_limit();
        so.feedback_mode = feedback_mode;
        so.feedback_gain_N_per_pN = feedback_gain;
        if (feedback_mode != OTF_FEEDBACK_GUIDANCE) {
            if (rig.simulated()) rig.trap_calibration(&so);
            if (args.has("stiffness-pn-per-um")) {
                std::vector<double> k = otf::cli::number_list(args.text("stiffness-pn-per-um", ""), "--stiffness-pn-per-um");
                if (k.size() == 1) k.assign(3, k[0]);
                if (k.size() != 3) throw otf::cli::UsageError("--stiffness-pn-per-um takes K or KX,KY,KZ");
                std::copy(k.begin(), k.end(), so.trap_stiffness_pN_per_um);
            } else if (!rig.simulated()) {
                throw otf::cli::UsageError("--feedback trap|both on a real rig needs --stiffness-pn-per-um and "
                                           "--escape-force-pn from a calibration");
            }
            if (args.has("escape-force-pn")) so.trap_escape_force_pN = args.number("escape-force-pn", 0);
            else if (!rig.simulated())
                throw otf::cli::UsageError("--feedback trap|both on a real rig needs --escape-force-pn from a calibration");
            std::vector<double> rd;
            if (args.has("rd-um-per-v")) rd = otf::cli::number_list(args.text("rd-um-per-v", ""), "--rd-um-per-v");
            if (const std::optional<double> noise_um =
                    rig.open_detector(args.text("detector", ""), rd, so.beam_camera_um, so.pixel_size_um))
                so.detector_noise_um = *noise_um;
        } else if (args.has("detector") || args.has("rd-um-per-v") || args.has("stiffness-pn-per-um") ||
                   args.has("escape-force-pn")) {
            throw otf::cli::UsageError("--detector, --rd-um-per-v, --stiffness-pn-per-um and --escape-force-pn "
                                       "go with --feedback trap|both");
        }
        otf_session* session = nullptr;
        check(otf_session_new(&session, rig.stage_start_um().data(), &so));
        std::unique_ptr<otf_session, void (*)(otf_session*)> owned(session, otf_session_free);

        // 1. Snapshot and vision: the scene, with ids (the session confirms a sphere in 2 frames).
        Frame frame;
        for (int k = 0; k < so.confirm_frames + 1; ++k) {
            rig.grab(&frame);
            check(frame_in(session, frame));
        }
        std::int32_t ids[256], roles[256], flags[256];
        double xyz[3 * 256], radius[256];
        std::size_t n = 0;
        check(otf_session_spheres(ids, roles, xyz, radius, flags, 256, &n, session));
        const Vector3d beam_on_slip = Eigen::Map<const Vector3d>(so.beam_camera_um) - rig.stage_start_um();
        std::fprintf(out, "vision: %zu spheres\n", n);
        std::int32_t under_beam = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const bool held = roles[i] != OTF_ROLE_ANCHOR && (Vector3d(xyz[3 * i], xyz[3 * i + 1], 0) - Vector3d(beam_on_slip.x(), beam_on_slip.y(), 0)).norm() < so.trap_capture_um;
            if (held) under_beam = ids[i];
            std::fprintf(out, "  id %2d  %-8s  (%6.2f, %6.2f) um  r %.2f um%s\n", ids[i],
                         roles[i] == OTF_ROLE_ANCHOR ? "anchor" : roles[i] == OTF_ROLE_MOBILE ? "mobile" : "unknown",
                         xyz[3 * i], xyz[3 * i + 1], radius[i], held ? "  (under the beam)" : "");
        }

        // 2. The task, and 3. the binding sites.
        Task task;
        if (given_task) {
            task = *given_task;
        } else {
            double best = HUGE_VAL;
            for (std::size_t i = 0; i < n && under_beam != 0; ++i) {
                const double d = (Vector3d(xyz[3 * i], xyz[3 * i + 1], 0) - Vector3d(beam_on_slip.x(), beam_on_slip.y(), 0)).norm();
                if (roles[i] == OTF_ROLE_ANCHOR && d < best) best = d, task.anchor_id = ids[i], task.angles_deg = {std::atan2(beam_on_slip.y() - xyz[3 * i + 1], beam_on_slip.x() - xyz[3 * i]) * 180.0 / M_PI};
            }
            if (under_beam == 0 || task.anchor_id == 0) throw otf::cli::InputError("no sphere under the beam, or no anchor in view: give --task");
        }
        if (task.has_goal) check(otf_session_set_goal(session, task.trapped_id, task.goal_um.data()));
        else check(otf_session_set_binding(session, task.trapped_id, task.anchor_id, task.angles_deg.data(), task.angles_deg.size(), task.site));
        std::vector<Vector3d> sites;
        Vector3d goal_um = task.goal_um;
        if (!task.has_goal) {
            otf_scene* scene = nullptr;
            check(otf_session_scene(&scene, session));
            std::vector<double> s(3 * task.angles_deg.size());
            std::size_t count = 0;
            const int status = otf_scene_binding_sites(s.data(), task.angles_deg.size(), &count, scene);
            otf_scene_free(scene);
            check(status);
            for (std::size_t k = 0; k < count; ++k) sites.emplace_back(s[3 * k], s[3 * k + 1], s[3 * k + 2]);
            goal_um = sites[task.site];
            std::fprintf(out, "task: bind to anchor %d at %.1f deg; site (%.2f, %.2f, %.2f) um\n", task.anchor_id,
                         task.angles_deg[task.site], goal_um.x(), goal_um.y(), goal_um.z());
        }
        rig.set_goal(goal_um);  // the simulated operator reaches for it
        Shown shown;
        const Vector3d start_sphere = beam_on_slip;
        const double zero[3] = {0, 0, 0};
        shown.set(start_sphere.data(), zero);
        if (!snapshots.empty()) save_view(snapshots + "/view-0000.png", view_state(session, sites, shown, 0, "start"));

        // 4. The loops. Signals reach only this thread: the others start with them blocked.
        sigset_t blocked;
        sigemptyset(&blocked);
        for (int s : handled_signals) sigaddset(&blocked, s);
        pthread_sigmask(SIG_BLOCK, &blocked, nullptr);
        rig.start_stream();
        std::atomic<bool> stop{false};
        std::atomic<std::int32_t> camera_status{OTF_OK};
        std::atomic<std::uint64_t> camera_frames{0}, camera_failures{0};
        std::vector<double> vision_s;  // the camera thread's alone
        std::thread camera_thread([&] {
            // An ordinary thread: rendering or detecting for tens of ms at real-time priority
            // would keep the drivers' (ordinary) stream thread off the CPU.
            Frame f;
            while (!stop) {
                try {
                    rig.grab(&f);  // waits for the camera's next exposure
                    const double began = monotonic_s();
                    if (frame_in(session, f) == OTF_OK) vision_s.push_back(monotonic_s() - began), ++camera_frames;
                    else once.say("vision: " + session_error(session));
                } catch (const std::exception& e) {
                    ++camera_failures;
                    once.say(std::string("camera: ") + e.what());
                    camera_status = rig.camera_status();
                }
            }
        });
        // The frames of the set-up are old by now: the force waits for a fresh one (3 s at most).
        for (const double give_up = monotonic_s() + 3.0; camera_frames == 0 && monotonic_s() < give_up;)
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        SpscRing<otf_session_event> to_main(4096);
        HapticLoop haptic(session, &rig, &log, &shown, &to_main, &stop, &camera_status);
        haptic.duration_s = duration_s;
        haptic.baseline_s = baseline_s;
        haptic.ask_realtime = !args.flag("no-realtime");
        haptic.display_forces = condition == "V+H";
        haptic.reserve();
        std::thread haptic_thread([&] {
            haptic.run();
            stop = true;
        });
        pthread_sigmask(SIG_UNBLOCK, &blocked, nullptr);

        // The keys on a terminal, the view, the events; a signal ends the session here.
        const bool terminal = isatty(STDIN_FILENO) == 1;
        termios saved{};
        if (terminal && tcgetattr(STDIN_FILENO, &saved) == 0) {
            termios raw = saved;
            raw.c_lflag &= static_cast<tcflag_t>(~(ICANON | ECHO));
            raw.c_cc[VMIN] = 0;
            raw.c_cc[VTIME] = 1;
            tcsetattr(STDIN_FILENO, TCSANOW, &raw);
            std::fprintf(out, "keys: s engage, c clutch, q quit\n");
        }
        const bool window = args.flag("window") && std::getenv("DISPLAY") != nullptr;
        if (args.flag("window") && !window) std::fprintf(stderr, "otf-teleop: no display: --window ignored\n");
        ViewOutputs outputs(window, video_path);
        const double started = monotonic_s();
        double last_frame = started, last_snapshot = started;
        int snapshot_index = 1;
        bool quit = false;
        auto on_key = [&](int key) {
            if (key == 's' && otf_session_engage(session) != OTF_OK) once.say("engage: " + session_error(session));
            if (key == 'c') otf_session_disengage(session);
            if (key == 'q') quit = true;
        };
        while (!stop) {
            char key = 0;
            if (terminal && read(STDIN_FILENO, &key, 1) == 1) on_key(key);
            else std::this_thread::sleep_for(std::chrono::milliseconds(20));
            otf_session_event e;
            while (to_main.pop(&e))
                if (e.kind == OTF_EVENT_FAULT && e.device != 0) once.say(std::string("fault: ") + device_name(e.device) + ": " + otf_strerror(e.status));
            if (outputs.any() && monotonic_s() - last_frame >= 0.05) {
                last_frame = monotonic_s();
                on_key(outputs.show(view_state(session, sites, shown, last_frame - started, "steering")));
            }
            if (!snapshots.empty() && monotonic_s() - last_snapshot >= 1.0) {
                last_snapshot = monotonic_s();
                char name[64];
                std::snprintf(name, sizeof name, "/view-%04d.png", snapshot_index++);
                save_view(snapshots + name, view_state(session, sites, shown, last_snapshot - started, "steering"));
            }
            if (caught_signal != 0 || quit) otf_session_finish(session, OTF_FINISH_INTERRUPTED);
        }
        if (terminal) tcsetattr(STDIN_FILENO, TCSANOW, &saved);
        haptic_thread.join();
        camera_thread.join();
        rig.stop();
        if (haptic.time_up) otf_session_finish(session, OTF_FINISH_TIME_LIMIT);
        otf_session_finish(session, OTF_FINISH_INTERRUPTED);  // kept only if nothing came first
        log.close();
        if (!haptic.failure.empty()) throw std::runtime_error("haptic loop: " + haptic.failure);

        // The report: the outcome, whether the trial counts, and the measures.
        SessionReport report;
        report.condition = condition;
        report.feedback = feedback;
        report.feedback_gain_N_per_pN = feedback_gain;
        if (const Rig::DetectorCounts counts = rig.detector_counts(); counts.camera)
            report.roi_undetected_dropped = std::make_pair(counts.undetected, counts.dropped);
        report.realtime = haptic.realtime;
        report.periods_s = std::move(haptic.periods_s);
        report.baseline_periods_s = std::move(haptic.baseline_periods_s);
        report.summary.struct_size = sizeof report.summary;
        check(otf_session_get_summary(&report.summary, session));
        if (report.summary.failed_device != 0) {
            const std::string message = rig.message(report.summary.failed_device);
            if (!message.empty()) otf_session_set_device_message(session, report.summary.failed_device, message.c_str());
        }
        char text[512];
        otf_session_outcome_copy(text, sizeof text, session);
        report.outcome = text;
        report.period_s = period_s;
        report.camera_frames = camera_frames;
        report.camera_failures = camera_failures;
        report.vision_s = vision_s;
        report.log_rows = log.rows();
        report.log_dropped = log.dropped();
        if (!task.has_goal && !haptic.path_t.empty()) {
            otf_scene* scene = nullptr;
            otf_trial_metrics m{};
            m.struct_size = sizeof m;
            check(otf_session_scene(&scene, session));
            if (otf_metrics_trial(&m, scene, haptic.path_t.data(), haptic.path_xyz.data(), haptic.path_t.size()) == OTF_OK)
                report.measures = m;
            otf_scene_free(scene);
        }
        if (args.has("view")) save_view(view_path, view_state(session, sites, shown, monotonic_s() - started, report.outcome));
        once.summary();
        if (json) std::printf("%s\n", report_json(report).dump(2).c_str());
        else print_table(stdout, report);
        if (report.summary.outcome == OTF_OUTCOME_DEVICE_FAILURE) std::fprintf(stderr, "otf-teleop: %s\n", report.outcome.c_str());
        if (caught_signal != 0) return 128 + static_cast<int>(caught_signal);
        const bool trial = report.summary.outcome == OTF_OUTCOME_BOUND || report.summary.outcome == OTF_OUTCOME_ESCAPED ||
                           report.summary.outcome == OTF_OUTCOME_TIME_LIMIT;
        if (!trial && report.summary.outcome != OTF_OUTCOME_DEVICE_FAILURE) std::fprintf(stderr, "otf-teleop: %s\n", report.outcome.c_str());
        return trial ? otf::cli::exit_ok : otf::cli::exit_failure;
    });
}

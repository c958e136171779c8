// otf-vision: sphere lists from camera frames, tracks over frames, and synthetic frames
// (otforce/vision.h; physics.md sections 1 and 9). Images are read and written with OpenCV's
// imgcodecs; everything else goes through the libotforce C API.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "camera/image_stack.hpp"
#include "otf-vision/scene_file.hpp"
#include "cli/cli.hpp"
#include "cli/progress.hpp"
#include "otforce/otforce.h"

namespace {

using otf::cli::Args;
using otf::cli::check;
using otf::cli::InputError;
using otf::cli::UsageError;
using json = nlohmann::ordered_json;

const char* const usage_text =
    "usage: otf-vision COMMAND ...\n"
    "\n"
    "Microspheres in camera frames: detection, classification, tracking, and the\n"
    "synthetic camera (physics.md sections 1 and 9). Coordinates: the centre of the top-left\n"
    "pixel is (0, 0); x to the right, y down.\n"
    "\n"
    "commands:\n"
    "  detect IMAGE [--page N] [DETECTION OPTIONS] [--fluorescence IMAGE]\n"
    "               [--json | --csv] [--overlay OUT.png]\n"
    "      the spheres of one frame (page N of a multi-page TIFF, from 0; default 0, with a\n"
    "      warning when the file has more): id, kind (anchor, mobile, unknown), model,\n"
    "      centre and radius in px and um, intensity, standard errors and a quality.\n"
    "      --fluorescence classifies from a fluorescence frame instead of intensities;\n"
    "      --overlay draws each detection with its id and kind on the frame.\n"
    "  track FRAMES... | STACK.tif | VIDEO [DETECTION OPTIONS] [--beam-x-px X --beam-y-px Y]\n"
    "               [--max-step-px D] [--max-missed N] [--json | --csv]\n"
    "      links the spheres of successive frames (every page of every file) into tracks\n"
    "      with stable ids; with a beam position, the sphere held there is marked trapped.\n"
    "  render SCENE.json -o OUT.png|OUT.tiff [--snr S] [--seed N] [--8bit] [--model M]\n"
    "      the synthetic camera: blurred spheres in an image model, background, shot and\n"
    "      read noise. SCENE.json: {\"width\": W, \"height\": H, \"spheres\": [{\"x_px\",\n"
    "      \"y_px\", \"r_px\", \"kind\"}]}, optional \"psf_sigma_px\", \"background_e\",\n"
    "      \"read_noise_e\", \"anchor_brightness\", \"model\", \"ring_width_px\", \"ring_ratio\".\n"
    "      16-bit output (PNG, TIFF, PGM) unless --8bit (any format OpenCV writes).\n"
    "\n"
    "detection options (detect and track):\n"
    "  --contrast C        auto (default), bright, dark or ring\n"
    "  --refine M          profile (default): the image model's least-squares fit; radial:\n"
    "                      no fit, the brightness centre and the half-height edge's radius\n"
    "                      (3-5 times faster on crowded frames; less precise for touching\n"
    "                      spheres, and a dome is sized at its half height)\n"
    "  --min-radius-px R   smallest sphere radius (default 2)\n"
    "  --max-radius-px R   largest (default 40)\n"
    "  --threshold V       a fixed pixel threshold instead of the automatic one\n"
    "  --pixel-size-um P   um per pixel (default 0.2)\n"
    "  models: bright-disc, dark-disc, dark-ring, bright-ring, dome\n"
    "\n"
    "Images: PNG, TIFF (8 or 16 bit, every page of a stack) and whatever OpenCV's imgcodecs\n"
    "reads; colour lit in one channel is that channel, other colour is converted to gray.\n"
    "\n"
    "options:\n"
    "  --json       one JSON object instead of a table\n"
    "  --csv        CSV with a header line instead of a table\n"
    "  --help       this text\n"
    "  --version    the tool and library versions\n"
    "\n"
    "exit codes: 0 ok, 1 failure, 2 usage error, 3 bad input (an unreadable, corrupt or\n"
    "truncated image or scene, a missing page, frames of different sizes)\n";

// The words that are not options or option values, in order.
std::vector<std::string> positionals(const std::vector<std::string>& words,
                                     const std::vector<std::string>& value_options,
                                     std::vector<std::string>& rest) {
    std::vector<std::string> found;
    for (std::size_t i = 0; i < words.size(); ++i) {
        const std::string& w = words[i];
        if (w.rfind("--", 0) != 0) {
            found.push_back(w);
            continue;
        }
        rest.push_back(w);
        for (const std::string& v : value_options)
            if (w == "--" + v && i + 1 < words.size()) rest.push_back(words[++i]);
    }
    return found;
}

// Removes `--name VALUE` from the option words and returns VALUE ("" when absent): Args
// reads numbers only, and these options name files.
std::string take_text(std::vector<std::string>& rest, const std::string& name) {
    std::string value;
    for (std::size_t i = 0; i < rest.size();) {
        if (rest[i] == "--" + name && i + 1 < rest.size()) {
            value = rest[i + 1];
            rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i),
                       rest.begin() + static_cast<std::ptrdiff_t>(i) + 2);
        } else {
            ++i;
        }
    }
    return value;
}

// Page `page` of an image file as an 8- or 16-bit grey frame, or InputError.
cv::Mat read_image(const std::string& path, std::size_t page = 0) {
    try {
        return otf::drivers::read_page(path, page);
    } catch (const otf::drivers::ImageError& e) {
        throw InputError(e.what());
    }
}

std::size_t pages_of(const std::string& path) {
    try {
        return otf::drivers::page_count(path);
    } catch (const otf::drivers::ImageError& e) {
        throw InputError(e.what());
    }
}

int32_t format_of(const cv::Mat& frame) {
    return frame.depth() == CV_8U ? OTF_PIXEL_GRAY8 : OTF_PIXEL_GRAY16;
}

using Vision = std::unique_ptr<otf_vision, decltype(&otf_vision_free)>;

// The options detect and track share.
const std::vector<std::string> detection_options = {"pixel-size-um", "min-radius-px", "max-radius-px",
                                                    "threshold", "contrast", "refine"};

int32_t contrast_of(const std::string& name) {
    if (name == "auto") return OTF_CONTRAST_AUTO;
    if (name == "bright") return OTF_CONTRAST_BRIGHT;
    if (name == "dark") return OTF_CONTRAST_DARK;
    if (name == "ring") return OTF_CONTRAST_RING;
    throw UsageError("--contrast takes auto, bright, dark or ring, not '" + name + "'");
}

int32_t refine_of(const std::string& name) {
    if (name == "profile") return OTF_REFINE_PROFILE;
    if (name == "radial") return OTF_REFINE_RADIAL;
    throw UsageError("--refine takes profile or radial, not '" + name + "'");
}

const char* model_name(int32_t model) {
    switch (model) {
        case OTF_MODEL_DARK_DISC: return "dark-disc";
        case OTF_MODEL_DARK_RING: return "dark-ring";
        case OTF_MODEL_BRIGHT_RING: return "bright-ring";
        case OTF_MODEL_DOME: return "dome";
    }
    return "bright-disc";
}

int32_t model_of(const std::string& name) {
    for (int32_t m = OTF_MODEL_BRIGHT_DISC; m <= OTF_MODEL_DOME; ++m)
        if (name == model_name(m)) return m;
    throw UsageError("--model takes bright-disc, dark-disc, dark-ring, bright-ring or dome, not '" + name + "'");
}

Vision make_vision(const Args& args, const std::string& contrast, const std::string& refine, bool fluorescence) {
    otf_vision_options o;
    check(otf_vision_options_init(&o, sizeof o));
    o.pixel_size_um = args.number("pixel-size-um", o.pixel_size_um);
    o.min_radius_px = args.number("min-radius-px", o.min_radius_px);
    o.max_radius_px = args.number("max-radius-px", o.max_radius_px);
    if (args.has("threshold")) {
        // No sentinel: a negative or non-finite threshold is a mistake, not "automatic".
        const double threshold = args.number("threshold", 0.0);
        if (!(threshold >= 0.0) || !std::isfinite(threshold))
            throw UsageError("--threshold takes a pixel value of 0 or more");
        o.threshold_policy = OTF_THRESHOLD_FIXED;
        o.threshold = threshold;
    }
    if (!contrast.empty()) o.contrast = contrast_of(contrast);
    if (!refine.empty()) o.refine = refine_of(refine);
    if (fluorescence) o.classify_channel = OTF_CLASSIFY_FLUORESCENCE;
    otf_vision* raw = nullptr;
    check(otf_vision_new(&raw, &o));
    return Vision(raw, otf_vision_free);
}

// CPU time of this thread, ms: the cost of a detection on one core, whatever else runs.
double thread_ms() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return 1e3 * static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_nsec);
}

std::vector<otf_sphere> detect(otf_vision* vision, const cv::Mat& frame, double* ms = nullptr) {
    std::size_t count = 0;
    const double t0 = thread_ms();
    check(otf_vision_detect(&count, vision, frame.data, frame.cols, frame.rows, frame.step,
                            format_of(frame)));
    if (ms != nullptr) *ms += thread_ms() - t0;
    std::vector<otf_sphere> spheres(count);
    check(otf_vision_spheres(spheres.data(), spheres.size(), vision, sizeof(otf_sphere)));
    return spheres;
}

const char* kind_name(int32_t kind) {
    switch (kind) {
        case OTF_SPHERE_ANCHOR: return "anchor";
        case OTF_SPHERE_MOBILE: return "mobile";
    }
    return "unknown";
}

// The frame scaled to 8-bit colour for drawing, its display range from the 0.1 % quantile
// to the maximum, so a dim frame is visible and bright spheres keep their contrast.
cv::Mat display_copy(const cv::Mat& frame) {
    cv::Mat f;
    frame.convertTo(f, CV_32F);
    std::vector<float> values(f.begin<float>(), f.end<float>());
    std::sort(values.begin(), values.end());
    const float lo = values[values.size() / 1000], hi = values.back();
    cv::Mat gray;
    f.convertTo(gray, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
    cv::Mat colour;
    cv::cvtColor(gray, colour, cv::COLOR_GRAY2BGR);
    return colour;
}

void write_image(const std::string& path, const cv::Mat& image) {
    bool written = false;
    try {
        written = cv::imwrite(path, image);
    } catch (const cv::Exception& e) {
        throw std::runtime_error("cannot write '" + path + "': " + e.what());
    }
    if (!written) throw std::runtime_error("cannot write '" + path + "' (is the extension .png or .tiff?)");
}

void write_overlay(const std::string& path, const cv::Mat& frame,
                   const std::vector<otf_sphere>& spheres) {
    cv::Mat canvas = display_copy(frame);
    for (const otf_sphere& s : spheres) {
        const cv::Scalar colour = s.kind == OTF_SPHERE_ANCHOR   ? cv::Scalar(0, 200, 255)
                                  : s.kind == OTF_SPHERE_MOBILE ? cv::Scalar(255, 200, 0)
                                                                : cv::Scalar(255, 0, 255);
        // Sub-pixel drawing: 4 fractional bits.
        const cv::Point centre(cvRound(s.x_px * 16), cvRound(s.y_px * 16));
        cv::circle(canvas, centre, cvRound(s.radius_px * 16), colour, 1, cv::LINE_AA, 4);
        // Id and kind letter inside the circle, clear of any touching neighbour, in black on
        // the bright disc.
        const std::string label = std::to_string(s.id) + kind_name(s.kind)[0];
        int baseline = 0;
        const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.3, 1, &baseline);
        cv::putText(canvas, label,
                    cv::Point(cvRound(s.x_px - text.width / 2.0), cvRound(s.y_px + text.height / 2.0)),
                    cv::FONT_HERSHEY_SIMPLEX, 0.3, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    }
    write_image(path, canvas);
}

// A non-finite value is null in JSON (nlohmann writes NaN as null) and flagged.
json sphere_json(const otf_sphere& s) {
    return {{"id", s.id},
            {"x_px", s.x_px},
            {"y_px", s.y_px},
            {"r_px", s.radius_px},
            {"x_um", s.x_um},
            {"y_um", s.y_um},
            {"r_um", s.radius_um},
            {"kind", kind_name(s.kind)},
            {"model", model_name(s.model)},
            {"intensity", s.intensity},
            {"sigma_px", s.sigma_px},
            {"sigma_r_px", s.sigma_radius_px},
            {"quality", s.quality},
            {"no_sigma", (s.flags & OTF_SPHERE_NO_SIGMA) != 0},
            {"at_edge", (s.flags & OTF_SPHERE_AT_EDGE) != 0},
            {"fitted", (s.flags & OTF_SPHERE_NO_FIT) == 0}};
}

// A number for CSV: empty when it is not finite.
std::string csv_number(const char* format, double v) {
    if (!std::isfinite(v)) return "";
    char text[64];
    std::snprintf(text, sizeof text, format, v);
    return text;
}

int detect_command(const std::vector<std::string>& words) {
    std::vector<std::string> value_options = detection_options;
    value_options.insert(value_options.end(), {"fluorescence", "overlay", "page"});
    std::vector<std::string> rest;
    const std::vector<std::string> files = positionals(words, value_options, rest);
    const std::string fluorescence = take_text(rest, "fluorescence");
    const std::string overlay = take_text(rest, "overlay");
    const std::string contrast = take_text(rest, "contrast");
    const std::string refine = take_text(rest, "refine");
    const Args args(rest, {"pixel-size-um", "min-radius-px", "max-radius-px", "threshold", "page"}, {"json", "csv"});
    if (files.size() != 1) throw UsageError("detect takes one IMAGE");
    if (args.flag("json") && args.flag("csv")) throw UsageError("choose --json or --csv");
    const double page_number = args.number("page", 0.0);
    if (!(page_number >= 0) || page_number != std::floor(page_number) || page_number > 1e9)
        throw UsageError("--page takes a whole number from 0");
    const std::size_t page = static_cast<std::size_t>(page_number);
    const Vision vision = make_vision(args, contrast, refine, !fluorescence.empty());
    const std::size_t pages = pages_of(files[0]);
    const cv::Mat frame = read_image(files[0], page);
    json warnings = json::array();
    if (pages > 1) {
        // Never a silent part of a file: say which page this is.
        const std::string text = "'" + files[0] + "' has " + std::to_string(pages) + " pages; detect read page " +
                                 std::to_string(page) + " (choose one with --page N, or track them all)";
        std::fprintf(stderr, "otf-vision: warning: %s\n", text.c_str());
        warnings.push_back(text);
    }
    double detect_ms = 0.0;
    std::vector<otf_sphere> spheres = detect(vision.get(), frame, &detect_ms);
    if (!fluorescence.empty()) {
        const cv::Mat glow = read_image(fluorescence);
        check(otf_vision_classify(vision.get(), glow.data, glow.cols, glow.rows, glow.step,
                                  format_of(glow)));
        check(otf_vision_spheres(spheres.data(), spheres.size(), vision.get(), sizeof(otf_sphere)));
    }
    if (!overlay.empty()) write_overlay(overlay, frame, spheres);

    if (args.flag("json")) {
        json out = {{"width", frame.cols}, {"height", frame.rows}, {"pages", pages}, {"page", page},
                    {"spheres", json::array()}};
        for (const otf_sphere& s : spheres) out["spheres"].push_back(sphere_json(s));
        out["detect_ms"] = detect_ms;
        out["warnings"] = warnings;
        std::printf("%s\n", out.dump().c_str());
    } else if (args.flag("csv")) {
        std::printf("id,kind,model,x_px,y_px,r_px,x_um,y_um,r_um,intensity,sigma_px,sigma_r_px,quality,flags\n");
        for (const otf_sphere& s : spheres)
            std::printf("%d,%s,%s,%.4f,%.4f,%.4f,%.5f,%.5f,%.5f,%.6g,%s,%s,%.4f,%d\n", s.id, kind_name(s.kind),
                        model_name(s.model), s.x_px, s.y_px, s.radius_px, s.x_um, s.y_um, s.radius_um, s.intensity,
                        csv_number("%.4f", s.sigma_px).c_str(), csv_number("%.4f", s.sigma_radius_px).c_str(),
                        s.quality, s.flags);
    } else {
        std::printf("%zu spheres in %d x %d px\n", spheres.size(), frame.cols, frame.rows);
        if (!spheres.empty())
            std::printf("%4s  %-7s  %-11s  %10s  %10s  %7s  %9s  %9s  %7s  %11s  %8s  %7s\n", "id", "kind", "model",
                        "x_px", "y_px", "r_px", "x_um", "y_um", "r_um", "intensity", "sigma_px", "quality");
        for (const otf_sphere& s : spheres) {
            const std::string sigma = std::isfinite(s.sigma_px) ? csv_number("%.4f", s.sigma_px) : "-";
            std::printf("%4d  %-7s  %-11s  %10.3f  %10.3f  %7.3f  %9.4f  %9.4f  %7.4f  %11.4g  %8s  %7.3f\n", s.id,
                        kind_name(s.kind), model_name(s.model), s.x_px, s.y_px, s.radius_px, s.x_um, s.y_um,
                        s.radius_um, s.intensity, sigma.c_str(), s.quality);
        }
    }
    return otf::cli::exit_ok;
}

// The frames of a track command, read one at a time: every page of each image file, or
// one video file.
class FrameSource {
public:
    explicit FrameSource(const std::vector<std::string>& files) {
        for (const std::string& f : files) {
            std::size_t pages = 0;
            try {
                pages = otf::drivers::page_count(f);
            } catch (const otf::drivers::ImageError& e) {
                if (files.size() != 1) throw InputError(e.what());
                video_.open(f);  // one file that is no image: perhaps a video
                if (!video_.isOpened()) throw InputError(std::string(e.what()) + ", nor a video OpenCV can decode");
                video_path_ = f;
                return;
            }
            for (std::size_t p = 0; p < pages; ++p) pages_.push_back({f, p});
        }
    }
    // Frames to come, or 0 for a video (unknown).
    std::size_t total() const { return pages_.size(); }
    bool next(cv::Mat& frame) {
        if (!video_path_.empty()) {
            cv::Mat image;
            if (!video_.read(image) || image.empty()) return false;
            try {
                frame = otf::drivers::grey_of(image, "'" + video_path_ + "' frame " + std::to_string(index_++));
            } catch (const otf::drivers::ImageError& e) {
                throw InputError(e.what());
            }
            return true;
        }
        if (index_ >= pages_.size()) return false;
        const auto& [path, page] = pages_[index_++];
        frame = read_image(path, page);
        return true;
    }
    // Where the last frame came from, for messages.
    std::string where() const {
        if (!video_path_.empty()) return "'" + video_path_ + "' frame " + std::to_string(index_ - 1);
        const auto& [path, page] = pages_[index_ - 1];
        return "'" + path + "'" + (page > 0 || pages_.size() > 1 ? " page " + std::to_string(page) : "");
    }

private:
    std::vector<std::pair<std::string, std::size_t>> pages_;
    cv::VideoCapture video_;
    std::string video_path_;
    std::size_t index_ = 0;
};

int track_command(const std::vector<std::string>& words) {
    std::vector<std::string> value_options = detection_options;
    value_options.insert(value_options.end(), {"beam-x-px", "beam-y-px", "max-step-px", "max-missed"});
    std::vector<std::string> rest;
    const std::vector<std::string> files = positionals(words, value_options, rest);
    const std::string contrast = take_text(rest, "contrast");
    const std::string refine = take_text(rest, "refine");
    std::vector<std::string> numbers = value_options;
    for (const char* text : {"contrast", "refine"}) numbers.erase(std::find(numbers.begin(), numbers.end(), text));
    const Args args(rest, numbers, {"json", "csv"});
    if (files.empty()) throw UsageError("track needs FRAMES, a STACK or a VIDEO");
    if (args.flag("json") && args.flag("csv")) throw UsageError("choose --json or --csv");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double beam_x = args.number("beam-x-px", nan), beam_y = args.number("beam-y-px", nan);
    if (std::isnan(beam_x) != std::isnan(beam_y))
        throw UsageError("give both --beam-x-px and --beam-y-px, or neither");
    const int32_t beam_on = std::isnan(beam_x) ? 0 : 1;

    const Vision vision = make_vision(args, contrast, refine, false);
    FrameSource source(files);
    otf_tracker_options to;
    check(otf_tracker_options_init(&to, sizeof to));
    to.max_step_px = args.number("max-step-px", to.max_step_px);
    const double missed = args.number("max-missed", to.max_missed_frames);
    if (missed < 0 || missed > 10000 || missed != static_cast<int32_t>(missed))
        throw UsageError("--max-missed takes a whole number of frames, 0 to 10000");
    to.max_missed_frames = static_cast<int32_t>(missed);
    otf_tracker* raw = nullptr;
    check(otf_tracker_new(&raw, &to));
    const std::unique_ptr<otf_tracker, decltype(&otf_tracker_free)> tracker(raw, otf_tracker_free);
    json rows = json::array();
    otf::cli::Progress progress("tracking", source.total());
    cv::Mat frame;
    int width = 0, height = 0;
    std::size_t f = 0;
    double detect_ms = 0.0;
    for (; source.next(frame); ++f) {
        if (f == 0) width = frame.cols, height = frame.rows;
        if (frame.cols != width || frame.rows != height)
            throw InputError(source.where() + " is " + std::to_string(frame.cols) + " x " + std::to_string(frame.rows) +
                             " px; the frames before it are " + std::to_string(width) + " x " + std::to_string(height));
        const std::vector<otf_sphere> spheres = detect(vision.get(), frame, &detect_ms);
        std::size_t n = 0;
        check(otf_tracker_update(&n, tracker.get(), spheres.data(), spheres.size(),
                                 sizeof(otf_sphere), beam_on, beam_on ? beam_x : 0.0,
                                 beam_on ? beam_y : 0.0));
        std::vector<otf_track> tracks(n);
        check(otf_tracker_tracks(tracks.data(), n, tracker.get(), sizeof(otf_track)));
        for (const otf_track& t : tracks)
            rows.push_back({{"frame", f},          {"id", t.id},
                            {"kind", kind_name(t.kind)}, {"x_px", t.x_px},
                            {"y_px", t.y_px},      {"r_px", t.radius_px},
                            {"detected", t.detection >= 0}, {"trapped", t.trapped == 1}});
        progress.update(f + 1);
    }
    if (f == 0) throw InputError("'" + files[0] + "' holds no frame");
    if (args.flag("json")) {
        const json out = {{"frames", f},   {"width", width},
                          {"height", height}, {"detect_ms_per_frame", detect_ms / static_cast<double>(f)},
                          {"tracks", rows}};
        std::printf("%s\n", out.dump().c_str());
        return otf::cli::exit_ok;
    }
    if (args.flag("csv")) std::printf("frame,id,kind,x_px,y_px,r_px,detected,trapped\n");
    else std::printf("%5s  %4s  %-7s  %10s  %10s  %7s  %8s  %7s\n", "frame", "id", "kind", "x_px",
                     "y_px", "r_px", "detected", "trapped");
    for (const json& r : rows) {
        const char* format = args.flag("csv") ? "%zu,%d,%s,%.4f,%.4f,%.4f,%d,%d\n"
                                              : "%5zu  %4d  %-7s  %10.3f  %10.3f  %7.3f  %8d  %7d\n";
        std::printf(format, r["frame"].get<std::size_t>(), r["id"].get<int>(),
                    r["kind"].get<std::string>().c_str(), r["x_px"].get<double>(),
                    r["y_px"].get<double>(), r["r_px"].get<double>(),
                    r["detected"].get<bool>() ? 1 : 0, r["trapped"].get<bool>() ? 1 : 0);
    }
    return otf::cli::exit_ok;
}

// Whether an image file of this name keeps 16-bit grey (PNG, TIFF, PGM); JPEG, BMP, WebP
// and the rest hold 8 bits.
bool holds_16_bits(const std::string& path) {
    const std::size_t dot = path.find_last_of('.');
    std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext == "png" || ext == "tif" || ext == "tiff" || ext == "pgm" || ext == "pnm";
}

int render_command(const std::vector<std::string>& words) {
    const std::vector<std::string> value_options = {"snr", "seed", "o", "model"};
    std::vector<std::string> rest;
    // -o is the one short option: treat it as --o.
    std::vector<std::string> normalised;
    for (const std::string& w : words) normalised.push_back(w == "-o" ? "--o" : w);
    const std::vector<std::string> files = positionals(normalised, value_options, rest);
    const std::string output = take_text(rest, "o");
    const std::string model = take_text(rest, "model");
    const Args args(rest, {"snr", "seed"}, {"8bit"});
    if (files.size() != 1) throw UsageError("render takes one SCENE.json");
    if (output.empty()) throw UsageError("render needs -o OUT.png or OUT.tiff");
    // 16 bits only where the format holds them: never an 8-bit file said to be 16-bit.
    if (!args.flag("8bit") && !holds_16_bits(output))
        throw UsageError("'" + output + "' cannot hold 16-bit pixels; write .png, .tiff or .pgm, or add --8bit");

    otf::vision_tool::SceneFile scene;
    {
        std::ifstream in(files[0]);
        if (!in) throw InputError("cannot open '" + files[0] + "'");
        try {
            scene = otf::vision_tool::parse_scene_file(in, 65536);
        } catch (const otf::vision_tool::SceneFileError& e) {
            throw InputError("'" + files[0] + "': " + e.what());
        }
    }
    otf_render_options& o = scene.options;
    o.snr = args.number("snr", o.snr);
    if (!model.empty()) o.model = model_of(model);
    const double seed = args.number("seed", 1.0);
    if (seed < 0 || seed > 9007199254740992.0 || seed != static_cast<double>(static_cast<uint64_t>(seed)))
        throw UsageError("--seed takes a whole number from 0 to 2^53");
    o.seed = static_cast<uint64_t>(seed);
    o.pixel_format = args.flag("8bit") ? OTF_PIXEL_GRAY8 : OTF_PIXEL_GRAY16;
    const int width = scene.width_px, height = scene.height_px;
    cv::Mat frame(height, width, args.flag("8bit") ? CV_8UC1 : CV_16UC1);
    check(otf_vision_render(frame.data, frame.total() * frame.elemSize(), width, height, frame.step,
                            &o, scene.spheres.data(), scene.spheres.size(), sizeof(otf_sphere)));
    write_image(output, frame);
    std::printf("%s: %d x %d px, %zu spheres, %s, SNR %g, seed %llu, %d bit\n", output.c_str(), width, height,
                scene.spheres.size(), model_name(o.model), o.snr, static_cast<unsigned long long>(o.seed),
                args.flag("8bit") ? 8 : 16);
    return otf::cli::exit_ok;
}

}  // namespace

int main(int argc, char** argv) {
    // libtiff's and OpenCV's own log lines would interleave with the tool's messages, which
    // already say what failed.
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    return otf::cli::run("otf-vision", [&]() -> int {
        const std::vector<std::string> words(argv + 1, argv + argc);
        if (words.empty()) throw UsageError("no command given");
        const std::string& name = words[0];
        const std::vector<std::string> rest(words.begin() + 1, words.end());
        for (const std::string& w : words)
            if (w == "--help" || w == "-h") {
                std::fputs(usage_text, stdout);
                return otf::cli::exit_ok;
            }
        if (name == "--version") {
            std::printf("otf-vision (otforce) %s\n", otf_version_string());
            return otf::cli::exit_ok;
        }
        if (name == "detect") return detect_command(rest);
        if (name == "track") return track_command(rest);
        if (name == "render") return render_command(rest);
        throw UsageError("unknown command '" + name + "'");
    });
}

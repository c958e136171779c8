// 3D Systems OpenHaptics HD API (Phantom Omni, Touch), loaded at run time with dlopen so
// nothing proprietary is needed to build (physics.md section 10). The calls, their order
// and the enum values follow docs/protocols/openhaptics.md (the row IDs below are that
// page's), from 3D Systems' own HD examples and headers and CHAI3D's Phantom driver.
#include <dlfcn.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <mutex>

#include "core/error.hpp"
#include "haptic/backend.hpp"
#include "uri/uri.hpp"

namespace otf::drivers {

namespace {

using HHD = unsigned int;
using HDenum = unsigned int;
using HDCallbackCode = unsigned int;
using HDSchedulerHandle = unsigned long;
struct HDErrorInfo {
    unsigned int errorCode;
    int internalErrorCode;
    HHD hHD;
};
using HDSchedulerCallback = HDCallbackCode (*)(void*);

// hdDefines.h and hdScheduler.h of OpenHaptics 3.0 (the same in 3.30).
constexpr HHD hd_invalid_handle = 0xFFFFFFFF;
constexpr HDCallbackCode hd_callback_continue = 1;
constexpr unsigned short hd_default_scheduler_priority = 0x7fff;
constexpr HDenum hd_current_buttons = 0x2000;
constexpr HDenum hd_current_position = 0x2050;  // mm
constexpr HDenum hd_current_velocity = 0x2051;  // mm/s
constexpr HDenum hd_device_model_type = 0x2501;
constexpr HDenum hd_calibration_style = 0x2555;
constexpr HDenum hd_nominal_max_stiffness = 0x2602;  // N/mm
constexpr HDenum hd_nominal_max_force = 0x2603;      // N
constexpr HDenum hd_nominal_max_damping = 0x2609;    // N s/mm
constexpr HDenum hd_current_force = 0x2700;          // N
constexpr HDenum hd_force_output = 0x4000;
constexpr HDenum hd_calibration_ok = 0x5000;
constexpr HDenum hd_calibration_needs_update = 0x5001;
constexpr HDenum hd_calibration_needs_manual_input = 0x5002;
constexpr int hd_calibration_encoder_reset = 1, hd_calibration_auto = 2, hd_calibration_inkwell = 4;

using Clock = std::chrono::steady_clock;

// O5: auto calibration over the inkwell over an encoder reset, as 3D Systems' example prefers.
HDenum preferred_calibration(int supported) {
    if (supported & hd_calibration_auto) return hd_calibration_auto;
    if (supported & hd_calibration_inkwell) return hd_calibration_inkwell;
    if (supported & hd_calibration_encoder_reset) return hd_calibration_encoder_reset;
    return 0;
}

const char* calibration_text(HDenum status) {
    switch (status) {
        case hd_calibration_ok: return "ok";
        case hd_calibration_needs_update: return "needs update";
        case hd_calibration_needs_manual_input: return "needs manual input";
    }
    return "unknown";
}

class OpenHaptics : public HapticBackend {
public:
    OpenHaptics(const std::string& library, const std::string& device, double timeout_s)
        : timeout_s_(timeout_s) {
        library_ = dlopen(library.c_str(), RTLD_NOW | RTLD_LOCAL);  // O1
        if (library_ == nullptr)
            throw Error(OTF_E_IO, "openhaptics: cannot load " + library + " (" + dlerror() +
                                      "); install OpenHaptics, or name the library with lib=");
        try {
            bind();
            start(device);
        } catch (...) {
            dlclose(library_);
            throw;
        }
    }

    ~OpenHaptics() override {
        stop();
        dlclose(library_);
    }

    HapticLimits limits() const override { return limits_; }

    HapticSample read() override {
        std::unique_lock<std::mutex> lock(mutex_);
        // O13: a servo loop that has not ticked for timeout_s has stalled.
        const auto stale = std::chrono::duration<double>(timeout_s_);
        if (Clock::now() - last_tick_ > stale) {
            const unsigned long seen = ticks_;
            ticked_.wait_for(lock, stale, [&] { return ticks_ != seen || servo_error_.errorCode; });
            if (ticks_ == seen && servo_error_.errorCode == 0)
                throw Error(OTF_E_STALLED, "openhaptics: the servo loop has not run for " +
                                               std::to_string(timeout_s_) + " s");
        }
        if (servo_error_.errorCode != 0)  // O11
            throw Error(OTF_E_DEVICE, "openhaptics: the servo loop reported " + hd_error_text(servo_error_) +
                                          "; force output stopped");
        if (calibration_ == hd_calibration_needs_manual_input)  // O10
            throw Error(OTF_E_DEVICE, "openhaptics: the device needs calibrating: put the stylus in its "
                                      "inkwell (HD_CALIBRATION_NEEDS_MANUAL_INPUT)");
        return sample_;
    }

    void set_force(const Xyz& force_N) override {
        std::lock_guard<std::mutex> lock(mutex_);
        force_N_ = force_N;
    }

    DeviceInfo device_info() const override { return info_; }

private:
    template <class F>
    void symbol(F& f, const char* name) {
        f = reinterpret_cast<F>(dlsym(library_, name));
        if (f == nullptr) throw Error(OTF_E_IO, std::string("openhaptics: libHD has no ") + name);
    }

    void bind() {
        symbol(hd_init_device_, "hdInitDevice");
        symbol(hd_disable_device_, "hdDisableDevice");
        symbol(hd_get_error_, "hdGetError");
        symbol(hd_get_error_string_, "hdGetErrorString");
        symbol(hd_get_string_, "hdGetString");
        symbol(hd_enable_, "hdEnable");
        symbol(hd_start_scheduler_, "hdStartScheduler");
        symbol(hd_stop_scheduler_, "hdStopScheduler");
        symbol(hd_schedule_asynchronous_, "hdScheduleAsynchronous");
        symbol(hd_unschedule_, "hdUnschedule");
        symbol(hd_begin_frame_, "hdBeginFrame");
        symbol(hd_end_frame_, "hdEndFrame");
        symbol(hd_get_doublev_, "hdGetDoublev");
        symbol(hd_get_integerv_, "hdGetIntegerv");
        symbol(hd_set_doublev_, "hdSetDoublev");
        symbol(hd_check_calibration_, "hdCheckCalibration");
        symbol(hd_update_calibration_, "hdUpdateCalibration");
    }

    // O12: the code, its name from hdGetErrorString, and the device's internal code.
    std::string hd_error_text(const HDErrorInfo& e) const {
        const char* name = hd_get_error_string_(e.errorCode);
        char text[160];
        std::snprintf(text, sizeof text, "HD error 0x%04x (%s, internal %d)", e.errorCode,
                      name != nullptr ? name : "unnamed", e.internalErrorCode);
        return text;
    }

    void check(const std::string& what) {
        const HDErrorInfo e = hd_get_error_();
        if (e.errorCode != 0) throw Error(OTF_E_IO, "openhaptics: " + what + ": " + hd_error_text(e));
    }

    void start(const std::string& device) {
        device_ = hd_init_device_(device.empty() ? nullptr : device.c_str());  // O2
        const HDErrorInfo e = hd_get_error_();
        const std::string shown = device.empty() ? std::string("default device") : device;
        if (device_ == hd_invalid_handle || e.errorCode != 0)
            throw Error(OTF_E_IO, "openhaptics: hdInitDevice('" + shown + "') failed: " + hd_error_text(e));
        HDenum calibration = hd_calibration_ok;
        try {
            const char* model = hd_get_string_(hd_device_model_type);  // O3
            info_.push_back({"device_name", shown});
            info_.push_back({"model", model != nullptr ? model : ""});
            hd_get_doublev_(hd_nominal_max_force, &limits_.max_force_N);  // O4
            hd_get_doublev_(hd_nominal_max_damping, &limits_.damping_N_s_per_mm);
            hd_get_doublev_(hd_nominal_max_stiffness, &limits_.stiffness_N_per_mm);
            check("reading the nominal limits");
            if (!(limits_.max_force_N > 0) || !(limits_.damping_N_s_per_mm >= 0) ||
                !(limits_.stiffness_N_per_mm >= 0))
                throw Error(OTF_E_DEVICE, "openhaptics: the device reports no usable nominal limits");
            int styles = 0;
            hd_get_integerv_(hd_calibration_style, &styles);  // O5
            check("reading the calibration style");
            calibration_style_ = preferred_calibration(styles);
            hd_enable_(hd_force_output);  // O6
            check("hdEnable(HD_FORCE_OUTPUT)");
            last_tick_ = Clock::now();
            scheduled_ = hd_schedule_asynchronous_(&OpenHaptics::servo, this,  // O7
                                                   hd_default_scheduler_priority);
            check("hdScheduleAsynchronous");
            hd_start_scheduler_();  // O8
            running_ = true;
            check("hdStartScheduler");
            calibration = wait_for_calibration();
        } catch (...) {
            stop();
            throw;
        }
        info_.push_back({"nominal_max_force_N", std::to_string(limits_.max_force_N)});
        info_.push_back({"nominal_max_damping_N_s_per_mm", std::to_string(limits_.damping_N_s_per_mm)});
        info_.push_back({"nominal_max_stiffness_N_per_mm", std::to_string(limits_.stiffness_N_per_mm)});
        info_.push_back({"calibration_style", std::to_string(calibration_style_)});
        info_.push_back({"calibration", calibration_text(calibration)});
    }

    // O10: open waits for the servo loop's first calibration status, and returns it (read
    // under the lock: the servo thread writes it every tick).
    HDenum wait_for_calibration() {
        std::unique_lock<std::mutex> lock(mutex_);
        if (!ticked_.wait_for(lock, std::chrono::duration<double>(timeout_s_), [&] { return ticks_ > 0; }))
            throw Error(OTF_E_STALLED, "openhaptics: the servo loop did not run within " +
                                           std::to_string(timeout_s_) + " s of starting");
        if (calibration_ == hd_calibration_needs_manual_input)
            throw Error(OTF_E_DEVICE, "openhaptics: the device needs calibrating: put the stylus in "
                                      "its inkwell and open it again (HD_CALIBRATION_NEEDS_MANUAL_INPUT)");
        return calibration_;
    }

    // O14: zero force, two ticks for the servo to take it (bounded), then shut down.
    void stop() {
        if (running_) {
            std::unique_lock<std::mutex> lock(mutex_);
            force_N_ = Xyz{};
            const unsigned long seen = ticks_;
            ticked_.wait_for(lock, std::chrono::duration<double>(timeout_s_),
                             [&] { return ticks_ >= seen + 2; });
        }
        if (running_) hd_stop_scheduler_();
        running_ = false;
        if (scheduled_ != 0) hd_unschedule_(scheduled_);
        scheduled_ = 0;
        hd_disable_device_(device_);
    }

    // O9: the 1 kHz servo callback: read the device, write the newest force (zero once the
    // servo has seen an error, O11), record any HD error for the next read(); then O10.
    static HDCallbackCode servo(void* self_pointer) {
        OpenHaptics& self = *static_cast<OpenHaptics*>(self_pointer);
        HapticSample sample;
        int buttons = 0;
        Xyz force{};
        HDenum style;
        {
            std::lock_guard<std::mutex> lock(self.mutex_);
            if (self.servo_error_.errorCode == 0) force = self.force_N_;
            style = self.calibration_style_;
        }
        self.hd_begin_frame_(self.device_);
        self.hd_get_doublev_(hd_current_position, sample.position_mm.data());
        self.hd_get_doublev_(hd_current_velocity, sample.velocity_mm_s.data());
        self.hd_get_integerv_(hd_current_buttons, &buttons);
        self.hd_set_doublev_(hd_current_force, force.data());
        const HDenum calibration = self.hd_check_calibration_();
        self.hd_end_frame_(self.device_);
        if (calibration == hd_calibration_needs_update && style != 0) self.hd_update_calibration_(style);
        const HDErrorInfo e = self.hd_get_error_();
        sample.buttons = buttons;
        {
            std::lock_guard<std::mutex> lock(self.mutex_);
            if (e.errorCode != 0 && self.servo_error_.errorCode == 0) self.servo_error_ = e;
            if (e.errorCode == 0) self.sample_ = sample;
            self.calibration_ = calibration;
            ++self.ticks_;
            self.last_tick_ = Clock::now();
        }
        self.ticked_.notify_all();
        return hd_callback_continue;
    }

    double timeout_s_;
    void* library_ = nullptr;
    HHD device_ = hd_invalid_handle;
    HDSchedulerHandle scheduled_ = 0;
    bool running_ = false;
    HapticLimits limits_{};
    DeviceInfo info_;

    std::mutex mutex_;  // shared with the servo thread
    std::condition_variable ticked_;
    HapticSample sample_;
    Xyz force_N_{};
    HDErrorInfo servo_error_{0, 0, 0};
    HDenum calibration_style_ = 0;
    HDenum calibration_ = hd_calibration_ok;
    unsigned long ticks_ = 0;
    Clock::time_point last_tick_;

    HHD (*hd_init_device_)(const char*) = nullptr;
    void (*hd_disable_device_)(HHD) = nullptr;
    HDErrorInfo (*hd_get_error_)() = nullptr;
    const char* (*hd_get_error_string_)(unsigned int) = nullptr;
    const char* (*hd_get_string_)(HDenum) = nullptr;
    void (*hd_enable_)(HDenum) = nullptr;
    void (*hd_start_scheduler_)() = nullptr;
    void (*hd_stop_scheduler_)() = nullptr;
    HDSchedulerHandle (*hd_schedule_asynchronous_)(HDSchedulerCallback, void*, unsigned short) = nullptr;
    void (*hd_unschedule_)(HDSchedulerHandle) = nullptr;
    void (*hd_begin_frame_)(HHD) = nullptr;
    void (*hd_end_frame_)(HHD) = nullptr;
    void (*hd_get_doublev_)(HDenum, double*) = nullptr;
    void (*hd_get_integerv_)(HDenum, int*) = nullptr;
    void (*hd_set_doublev_)(HDenum, const double*) = nullptr;
    HDenum (*hd_check_calibration_)() = nullptr;
    void (*hd_update_calibration_)(HDenum) = nullptr;
};

}  // namespace

std::unique_ptr<HapticBackend> open_openhaptics(const Uri& uri, double timeout_s) {
    uri.allow_keys({"lib"});
    return std::make_unique<OpenHaptics>(uri.text("lib", "libHD.so"), uri.path(), timeout_s);
}

}  // namespace otf::drivers

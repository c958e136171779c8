#include "serial/serial_link.hpp"

#include <fcntl.h>
#include <libserialport.h>
#include <poll.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.hpp"
#include "serial/termios_speed.hpp"

namespace otf::drivers {

namespace {

// Unix98 pseudo-terminal slaves (/dev/pts/N) have majors 136-143 on Linux.
bool is_pseudo_terminal(const std::string& path) {
    struct stat st {};
    return stat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode) && major(st.st_rdev) >= 136 &&
           major(st.st_rdev) <= 143;
}


}  // namespace

unsigned Deadline::remaining_ms() const {
    const auto left = end_ - std::chrono::steady_clock::now();
    if (left <= std::chrono::steady_clock::duration::zero()) return 0;
    return static_cast<unsigned>(std::chrono::ceil<std::chrono::milliseconds>(left).count());
}

int serial_baud(double requested, const char* backend) {
    static const int standard[] = {1200,  2400,   4800,   9600,   19200, 38400,
                                   57600, 115200, 230400, 460800, 921600};
    for (int b : standard)
        if (requested == b) return b;
    throw Error(OTF_E_INVALID_ARG, std::string(backend) + ": baud " + std::to_string(requested) +
                                       " is not a standard rate (1200 ... 921600)");
}

[[noreturn]] void SerialLink::fail(const char* what, int error_number) const {
    const std::string message = "serial port " + path_ + ": " + what + ": " +
                                std::strerror(error_number);
    // A USB adapter pulled out, or a pseudo-terminal whose other end closed.
    if (error_number == EIO || error_number == ENXIO || error_number == ENODEV)
        throw Error(OTF_E_DISCONNECTED, message + " (device disconnected)");
    throw Error(OTF_E_IO, message);
}

SerialLink::SerialLink(const std::string& path, int baud) : path_(path), baud_(baud) {
    if (is_pseudo_terminal(path))
        open_pseudo_terminal();
    else
        open_serial_port();
}

void SerialLink::open_serial_port() {
    auto refuse = [&](const char* what) {
        char* text = sp_last_error_message();
        const std::string message = "serial port " + path_ + ": " + what + ": " +
                                    (text != nullptr ? text : "unknown error");
        sp_free_error_message(text);
        if (port_ != nullptr) {
            sp_close(port_);
            sp_free_port(port_);
            port_ = nullptr;
        }
        throw Error(OTF_E_IO, message);
    };
    if (sp_get_port_by_name(path_.c_str(), &port_) != SP_OK) {
        port_ = nullptr;
        refuse("no such serial port");
    }
    if (sp_open(port_, SP_MODE_READ_WRITE) != SP_OK) {
        sp_free_port(port_);
        port_ = nullptr;
        refuse("cannot open it");
    }
    if (sp_set_baudrate(port_, baud_) != SP_OK || sp_set_bits(port_, 8) != SP_OK ||
        sp_set_parity(port_, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(port_, 1) != SP_OK ||
        sp_set_flowcontrol(port_, SP_FLOWCONTROL_NONE) != SP_OK)
        refuse("cannot set 8N1 without flow control at the baud rate");
    if (sp_get_port_handle(port_, &fd_) != SP_OK) refuse("no descriptor");
    sp_flush(port_, SP_BUF_BOTH);
}

void SerialLink::open_pseudo_terminal() {
    fd_ = open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) fail("cannot open it", errno);
    termios t{};
    if (tcgetattr(fd_, &t) != 0) {
        const int e = errno;
        close(fd_);
        fd_ = -1;
        fail("not a terminal", e);
    }
    cfmakeraw(&t);  // 8 data bits, no parity, no echo, no IXON/IXOFF
    t.c_cflag &= ~(CSTOPB | CRTSCTS);
    t.c_cflag |= CLOCAL | CREAD;
    cfsetispeed(&t, termios_speed(baud_));
    cfsetospeed(&t, termios_speed(baud_));
    if (tcsetattr(fd_, TCSANOW, &t) != 0) {
        const int e = errno;
        close(fd_);
        fd_ = -1;
        fail("cannot configure it", e);
    }
    tcflush(fd_, TCIOFLUSH);
}

SerialLink::~SerialLink() {
    if (port_ != nullptr) {
        sp_close(port_);
        sp_free_port(port_);
    } else if (fd_ >= 0) {
        close(fd_);
    }
}

void SerialLink::write(const std::string& bytes, const Deadline& deadline) {
    std::size_t done = 0;
    while (done < bytes.size()) {
        pollfd p{fd_, POLLOUT, 0};
        const int ready = poll(&p, 1, static_cast<int>(deadline.remaining_ms()));
        if (ready < 0 && errno == EINTR) continue;
        if (ready < 0) fail("poll failed", errno);
        if (p.revents & (POLLHUP | POLLERR)) fail("write failed", EIO);
        if (ready == 0)
            throw Error(OTF_E_TIMEOUT, "serial port " + path_ + ": the device took no data in time");
        const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (n < 0) fail("write failed", errno);
        done += static_cast<std::size_t>(n);
    }
}

std::size_t SerialLink::read_some(std::string& into, const Deadline& deadline) {
    for (;;) {
        const unsigned ms = deadline.remaining_ms();
        if (ms == 0) return 0;
        pollfd p{fd_, POLLIN, 0};
        const int ready = poll(&p, 1, static_cast<int>(ms));
        if (ready < 0 && errno == EINTR) continue;
        if (ready < 0) fail("poll failed", errno);
        if (ready == 0) return 0;
        char buffer[256];
        const ssize_t n = ::read(fd_, buffer, sizeof buffer);
        if (n < 0 && (errno == EAGAIN || errno == EINTR)) continue;
        if (n < 0) fail("read failed", errno);
        if (n == 0) fail("read failed", EIO);  // end of file on a terminal: hung up
        into.append(buffer, static_cast<std::size_t>(n));
        return static_cast<std::size_t>(n);
    }
}

}  // namespace otf::drivers

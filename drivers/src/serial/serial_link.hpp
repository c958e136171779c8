// One serial port through libserialport, with every wait bounded and every failure an
// otf::Error with the status of common.h (EIO and friends: OTF_E_DISCONNECTED).
#pragma once

#include <string>

#include "serial/byte_link.hpp"

struct sp_port;

namespace otf::drivers {

class SerialLink : public ByteLink {
public:
    // Opens path at baud, 8N1, no flow control in the port: the drivers see XON/XOFF
    // bytes themselves (the NV 40/3 marks the end of each command with one).
    // A serial port is opened and configured by libserialport. libserialport 0.1.1
    // refuses pseudo-terminals (no sysfs entry, no modem lines), so a pseudo-terminal -
    // otf-emu, or socat - is opened with termios instead; all reading and writing goes
    // through the one poll-based path below either way.
    SerialLink(const std::string& path, int baud);
    ~SerialLink() override;
    SerialLink(const SerialLink&) = delete;
    SerialLink& operator=(const SerialLink&) = delete;

    void write(const std::string& bytes, const Deadline& deadline) override;
    std::size_t read_some(std::string& into, const Deadline& deadline) override;
    const std::string& path() const override { return path_; }

private:
    [[noreturn]] void fail(const char* what, int error_number) const;
    void open_serial_port();
    void open_pseudo_terminal();
    std::string path_;
    int baud_;
    sp_port* port_ = nullptr;  // libserialport's handle, for a serial port
    int fd_ = -1;              // the descriptor all I/O goes through
};

// A baud rate the serial drivers accept, from a URI's baud= (fallback when absent).
int serial_baud(double requested, const char* backend);

}  // namespace otf::drivers

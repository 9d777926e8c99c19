#pragma once
// TCP for the robot links: a listening socket and the non-blocking byte
// streams it accepts. Moves bytes only; the protocol lives in src/protocol.

#include <cstdint>
#include <string>

#include "drivers/net/spare_descriptor.hpp"
#include "hal/robot_link.hpp"

namespace binlight::drivers {

class TcpStream final : public hal::ByteStream {
public:
    TcpStream() = default;
    explicit TcpStream(int fd) : fd_(fd) {}
    ~TcpStream() override;
    TcpStream(TcpStream&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
    TcpStream& operator=(TcpStream&& other) noexcept;
    TcpStream(const TcpStream&) = delete;
    TcpStream& operator=(const TcpStream&) = delete;

    hal::Result<std::size_t> read(std::span<std::byte> out) override;
    hal::Result<std::size_t> write(std::span<const std::byte> in) override;
    int poll_fd() const override { return fd_; }
    void close() override;

private:
    int fd_ = -1;
};

struct Accepted {
    int fd = -1;
    std::string peer;  // the client's address, numeric
    // fd -1 and true: a client was waiting but the process had no descriptor
    // left for it (EMFILE, ENFILE); it was accepted on the spare one and
    // closed at once.
    bool out_of_descriptors = false;
};

class TcpListener {
public:
    TcpListener() = default;
    ~TcpListener();
    TcpListener(const TcpListener&) = delete;
    TcpListener& operator=(const TcpListener&) = delete;

    // Binds and listens (IPv4 or IPv6 numeric address); the error text says
    // why not. Port 0 picks a free port (tests), port() tells which.
    bool open(const std::string& address, int port, std::string& error);
    int fd() const { return fd_; }
    int port() const { return port_; }
    // The next waiting client as a non-blocking socket with TCP_NODELAY, or
    // fd -1 when none waits (or it was refused, out_of_descriptors).
    Accepted accept();

private:
    int fd_ = -1;
    int port_ = 0;
    SpareDescriptor spare_;
};

}  // namespace binlight::drivers

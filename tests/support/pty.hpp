#pragma once
// A pseudo-terminal pair for the serial and Modbus RTU tests: the test
// holds the master side (the robot), the code under test opens the slave
// side by its path as it would a UART.

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstdlib>
#include <string>
#include <string_view>

namespace binlight::test {

class Pty {
public:
    Pty() {
        master_ = ::posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
        if (master_ >= 0 && ::grantpt(master_) == 0 && ::unlockpt(master_) == 0) {
            path_ = ::ptsname(master_);
        }
    }
    ~Pty() { close_master(); }
    Pty(const Pty&) = delete;
    Pty& operator=(const Pty&) = delete;

    int master() const { return master_; }
    const std::string& slave_path() const { return path_; }
    void close_master() {
        if (master_ >= 0) {
            ::close(master_);
            master_ = -1;
        }
    }

    void send(std::string_view text) const {
        ASSERT_EQ(::write(master_, text.data(), text.size()), static_cast<ssize_t>(text.size()));
    }
    // What the driver wrote, as far as it arrives within a second.
    std::string receive(std::size_t count) const {
        std::string got;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(1);
        while (got.size() < count && std::chrono::steady_clock::now() < deadline) {
            pollfd p{master_, POLLIN, 0};
            if (::poll(&p, 1, 50) == 1) {
                std::array<char, 256> buffer{};
                const ssize_t n = ::read(master_, buffer.data(), buffer.size());
                if (n > 0) {
                    got.append(buffer.data(), static_cast<std::size_t>(n));
                }
            }
        }
        return got;
    }

    // One line the driver wrote, without its LF; "" at the timeout.
    std::string read_line(std::chrono::milliseconds timeout) const {
        std::string line;
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        while (std::chrono::steady_clock::now() < deadline) {
            pollfd p{master_, POLLIN, 0};
            char c = 0;
            if (::poll(&p, 1, 20) == 1 && ::read(master_, &c, 1) == 1) {
                if (c == '\n') {
                    return line;
                }
                line += c;
            }
        }
        return "";
    }

    // What has arrived, without waiting.
    std::string available() const {
        std::array<char, 256> buffer{};
        pollfd p{master_, POLLIN, 0};
        if (::poll(&p, 1, 0) != 1) {
            return {};
        }
        const ssize_t n = ::read(master_, buffer.data(), buffer.size());
        return n > 0 ? std::string(buffer.data(), static_cast<std::size_t>(n)) : std::string();
    }

private:
    int master_ = -1;
    std::string path_;
};

}  // namespace binlight::test

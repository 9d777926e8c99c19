#pragma once
// A robot's PLC on the Modbus register map of ROBOT-PROTOCOL.md, through
// libmodbus's own TCP client: writes command, counter and argument in one
// request, then polls until the response counter matches.

#include <modbus/modbus.h>

#include <chrono>
#include <cstdint>
#include <thread>
#include <vector>

namespace binlight::testing {

class ModbusClient {
public:
    explicit ModbusClient(int port) : context_(modbus_new_tcp("127.0.0.1", port)) {
        modbus_set_response_timeout(context_, 2, 0);
        connected_ = modbus_connect(context_) == 0;
    }
    ~ModbusClient() {
        modbus_close(context_);
        modbus_free(context_);
    }
    ModbusClient(const ModbusClient&) = delete;
    ModbusClient& operator=(const ModbusClient&) = delete;

    bool connected() const { return connected_; }
    // Writes registers 0..2 in one request and waits for register 10 to
    // equal the counter; the response registers 10..40, or empty.
    std::vector<std::uint16_t> request(std::uint16_t command, std::uint16_t argument,
                                       std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
        const std::uint16_t words[3] = {command, ++counter_, argument};
        if (modbus_write_registers(context_, 0, 3, words) != 3) {
            return {};
        }
        const auto deadline = std::chrono::steady_clock::now() + timeout;
        std::vector<std::uint16_t> response(31);
        while (std::chrono::steady_clock::now() < deadline) {
            if (modbus_read_registers(context_, 10, 31, response.data()) == 31 && response[0] == counter_) {
                return response;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        return {};
    }
    std::uint16_t counter() const { return counter_; }
    modbus_t* context() { return context_; }

private:
    modbus_t* context_;
    bool connected_ = false;
    std::uint16_t counter_ = 0;
};

}  // namespace binlight::testing

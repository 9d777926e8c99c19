// binlight-latency: request latency of a running binlightd, measured the
// way a robot sees it (request written to answer read), while one more
// client keeps the cell scanning back to back (SCAN, NEXT until the picks,
// SCAN again). N text clients over TCP send PING / STATUS / NEXT 0 in
// turn, each at most one request per --interval-us as a robot polls, and
// optionally a Modbus TCP client polls the register map. With --fifo the
// measuring threads run at that SCHED_FIFO priority: on this one machine
// they stand in for a robot controller, which has CPUs of its own, so the
// cell's computing does not delay the robot's side of each request.
//
//   binlight-latency --port P [--modbus-port Q] [--clients 4] [--requests 100000]
//                    [--interval-us 1000] [--fifo 0] [--json]

#include <arpa/inet.h>
#include <modbus/modbus.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <sched.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

namespace {

using Clock = std::chrono::steady_clock;

class LineClient {
public:
    explicit LineClient(int port) {
        sockaddr_in address{};
        address.sin_family = AF_INET;
        address.sin_port = htons(static_cast<std::uint16_t>(port));
        address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
        // The cell may still be starting (building its world): retry.
        const Clock::time_point give_up = Clock::now() + std::chrono::seconds(60);
        while (true) {
            fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
            if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
                break;
            }
            ::close(fd_);
            fd_ = -1;
            if (Clock::now() > give_up) {
                return;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
        const int one = 1;
        ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    }
    ~LineClient() {
        if (fd_ >= 0) {
            ::close(fd_);
        }
    }
    bool ok() const { return fd_ >= 0; }
    // "" when the connection is gone.
    std::string ask(const std::string& request) {
        const std::string line = request + "\n";
        if (::send(fd_, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
            return "";
        }
        while (true) {
            const std::size_t end = pending_.find('\n');
            if (end != std::string::npos) {
                std::string answer = pending_.substr(0, end);
                pending_.erase(0, end + 1);
                return answer;
            }
            char buffer[512];
            const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
            if (n <= 0) {
                return "";
            }
            pending_.append(buffer, static_cast<std::size_t>(n));
        }
    }

private:
    int fd_ = -1;
    std::string pending_;
};

struct Summary {
    std::size_t count = 0;
    double p50 = 0, p99 = 0, p999 = 0, max = 0;  // microseconds
};

Summary summarise(std::vector<double>& us) {
    Summary s;
    s.count = us.size();
    if (us.empty()) {
        return s;
    }
    std::sort(us.begin(), us.end());
    const auto at = [&](double q) {
        return us[std::min(us.size() - 1, static_cast<std::size_t>(q * static_cast<double>(us.size())))];
    };
    s.p50 = at(0.5);
    s.p99 = at(0.99);
    s.p999 = at(0.999);
    s.max = us.back();
    return s;
}

// The calling thread at SCHED_FIFO `priority` (0: left as it is).
void run_at_fifo(int priority) {
    if (priority <= 0) {
        return;
    }
    sched_param param{};
    param.sched_priority = priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) != 0) {
        std::fprintf(stderr, "binlight-latency: SCHED_FIFO %d refused (CAP_SYS_NICE needed); measuring without\n",
                     priority);
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"binlight-latency: robot request latency of a running binlightd while it scans"};
    int port = 50200;
    int modbus_port = 0;
    int clients = 4;
    long requests = 100000;
    bool json = false;
    int interval_us = 1000;
    int fifo = 0;
    app.add_option("--port", port, "the text link's TCP port")->check(CLI::Range(1, 65535));
    app.add_option("--modbus-port", modbus_port, "also poll a Modbus TCP link on this port")
        ->check(CLI::Range(0, 65535));
    app.add_option("--clients", clients, "text clients sending requests")->check(CLI::Range(1, 64));
    app.add_option("--requests", requests, "requests in all, over the text clients")->check(CLI::Range(1L, 100000000L));
    app.add_option("--interval-us", interval_us, "each client's time from one request to the next, at least")
        ->check(CLI::Range(0, 1000000));
    app.add_option("--fifo", fifo, "SCHED_FIFO priority of the measuring threads; 0: normal scheduling")
        ->check(CLI::Range(0, 99));
    app.add_flag("--json", json, "print the figures as JSON");
    CLI11_PARSE(app, argc, argv);

    std::atomic<bool> running{true};
    std::atomic<long> scans{0};
    // The cell scans back to back: every answer below is given while
    // acquisition and processing run.
    std::thread scanner([&] {
        LineClient robot(port);
        while (robot.ok() && running.load()) {
            robot.ask("SCAN");
            std::string answer;
            do {
                answer = robot.ask("NEXT 30000");
            } while (answer.rfind("BUSY", 0) == 0 && running.load());
            scans.fetch_add(1);
        }
    });

    std::vector<std::vector<double>> text(static_cast<std::size_t>(clients));
    std::vector<std::thread> threads;
    const long per_client = requests / clients;
    const char* kinds[] = {"PING", "STATUS", "NEXT 0"};
    bool failed = false;
    for (int c = 0; c < clients; ++c) {
        threads.emplace_back([&, c] {
            run_at_fifo(fifo);
            LineClient client(port);
            std::vector<double>& out = text[static_cast<std::size_t>(c)];
            out.reserve(static_cast<std::size_t>(per_client));
            Clock::time_point start = Clock::now();
            for (long k = 0; k < per_client && client.ok(); ++k) {
                std::this_thread::sleep_until(start + std::chrono::microseconds(interval_us));
                start = Clock::now();
                if (client.ask(kinds[k % 3]).empty()) {
                    failed = true;
                    return;
                }
                out.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
            }
        });
    }
    std::vector<double> modbus;
    std::thread plc;
    std::atomic<bool> text_done{false};
    if (modbus_port > 0) {
        plc = std::thread([&] {
            run_at_fifo(fifo);
            modbus_t* context = modbus_new_tcp("127.0.0.1", modbus_port);
            const Clock::time_point give_up = Clock::now() + std::chrono::seconds(60);
            while (modbus_connect(context) != 0 && Clock::now() < give_up) {
                std::this_thread::sleep_for(std::chrono::milliseconds(100));
            }
            if (Clock::now() >= give_up) {
                failed = true;
                modbus_free(context);
                return;
            }
            std::uint16_t counter = 0;
            std::uint16_t response[24];
            Clock::time_point start = Clock::now();
            while (!text_done.load()) {
                // NEXT, then poll register 10 until it holds the counter.
                std::this_thread::sleep_until(start + std::chrono::microseconds(interval_us));
                const std::uint16_t words[3] = {2, ++counter, 0};
                start = Clock::now();
                if (modbus_write_registers(context, 0, 3, words) != 3) {
                    failed = true;
                    break;
                }
                while (modbus_read_registers(context, 10, 24, response) == 24 && response[0] != counter) {
                }
                modbus.push_back(std::chrono::duration<double, std::micro>(Clock::now() - start).count());
            }
            modbus_close(context);
            modbus_free(context);
        });
    }
    for (std::thread& t : threads) {
        t.join();
    }
    text_done = true;
    if (plc.joinable()) {
        plc.join();
    }
    running = false;
    scanner.join();

    std::vector<double> all;
    for (const auto& v : text) {
        all.insert(all.end(), v.begin(), v.end());
    }
    const Summary t = summarise(all);
    const Summary m = summarise(modbus);
    if (json) {
        std::printf(
            "{\"tcp\": {\"requests\": %zu, \"p50_us\": %.1f, \"p99_us\": %.1f, \"p999_us\": %.1f, "
            "\"max_us\": %.1f}, \"modbus\": {\"requests\": %zu, \"p50_us\": %.1f, \"p99_us\": %.1f, "
            "\"p999_us\": %.1f, \"max_us\": %.1f}, \"scans\": %ld}\n",
            t.count, t.p50, t.p99, t.p999, t.max, m.count, m.p50, m.p99, m.p999, m.max, scans.load());
    } else {
        std::printf("tcp:    %zu requests from %d clients: p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us\n",
                    t.count, clients, t.p50, t.p99, t.p999, t.max);
        if (modbus_port > 0) {
            std::printf("modbus: %zu requests: p50 %.0f us, p99 %.0f us, p99.9 %.0f us, max %.0f us\n", m.count, m.p50,
                        m.p99, m.p999, m.max);
        }
        std::printf("while the cell scanned back to back: %ld scans; each client at most one request per %d us%s\n",
                    scans.load(), interval_us, fifo > 0 ? ", measuring threads at SCHED_FIFO" : "");
    }
    return failed ? 1 : 0;
}

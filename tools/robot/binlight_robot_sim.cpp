// binlight-robot-sim: a robot controller as the cell sees one, speaking the
// robot protocol's text dialect over TCP (ROBOT-PROTOCOL.md): SCAN, then
// NEXT with a wait until the picks arrive, DONE <pick> OK for each pick
// (the simulated world removes the part and the pile settles), SCAN again
// when the picks of a scan are used up, until the cell answers EMPTY.
// Prints every pick and, at the end, the cycle times. With --calibrate it
// first shows the cell the calibration ball on its tool at twelve flange
// poses over the bin (CAL ADD) and solves the hand-eye calibration (CAL
// SOLVE), as docs/calibration.md describes.
//
//   binlight-robot-sim [--host 127.0.0.1] [--port 50200] [--max-scans N] [--wait-ms MS]
//                      [--calibrate] [--bin-centre X Y Z] [--ball-offset X Y Z]

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Geometry>

namespace {

class Connection {
public:
    ~Connection() {
        if (fd_ >= 0) {
            ::close(fd_);
        }
    }

    // Retries for `patience` while the cell starts up.
    bool connect(const std::string& host, int port, std::chrono::milliseconds patience) {
        const auto give_up = std::chrono::steady_clock::now() + patience;
        sockaddr_in address{};
        address.sin_family = AF_INET;
        address.sin_port = htons(static_cast<std::uint16_t>(port));
        if (::inet_pton(AF_INET, host.c_str(), &address.sin_addr) != 1) {
            std::fprintf(stderr, "binlight-robot-sim: %s is not an IPv4 address\n", host.c_str());
            return false;
        }
        while (true) {
            fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
            if (::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) == 0) {
                const int one = 1;
                ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
                return true;
            }
            ::close(fd_);
            fd_ = -1;
            if (std::chrono::steady_clock::now() > give_up) {
                return false;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
    }

    // One request line out, one response line back (without its LF).
    std::string ask(const std::string& request) {
        const std::string line = request + "\n";
        if (::send(fd_, line.data(), line.size(), MSG_NOSIGNAL) != static_cast<ssize_t>(line.size())) {
            throw std::runtime_error("the cell closed the connection");
        }
        while (true) {
            const std::size_t end = pending_.find('\n');
            if (end != std::string::npos) {
                std::string response = pending_.substr(0, end);
                pending_.erase(0, end + 1);
                return response;
            }
            char buffer[512];
            const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
            if (n <= 0) {
                throw std::runtime_error("the cell closed the connection");
            }
            pending_.append(buffer, static_cast<std::size_t>(n));
        }
    }

private:
    int fd_ = -1;
    std::string pending_;
};

std::vector<std::string> tokens(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string t; in >> t;) {
        out.push_back(t);
    }
    return out;
}

double median(std::vector<double> values) {
    if (values.empty()) {
        return 0.0;
    }
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

// A calibration pose: the ball over the bin at (dx, dy) from its centre and
// dz above its floor, the tool down, tilted about x and y and turned.
struct CalibrationPose {
    double dx, dy, dz, tilt_x, tilt_y, turn;
};

// Spread over the camera's view at picking heights, tilted up to 15
// degrees about both axes and turned about the tool.
constexpr CalibrationPose kCalibrationPoses[] = {
    {0, 0, 210, 0, 0, 0},         {-120, 80, 150, 12, -8, 30},  {120, -80, 270, -10, 12, -40},
    {-100, -90, 130, 8, 10, 60},  {110, 90, 250, -12, -6, -70}, {0, 60, 300, 15, 0, 90},
    {-130, -10, 270, 0, 15, -90}, {130, 10, 160, -15, -10, 15}, {20, -100, 200, 10, -12, -20},
    {-40, 100, 240, -8, 14, 45},  {60, 30, 140, 14, 8, -60},    {-60, -50, 290, -14, -12, 75},
};

// CAL ADD with the flange pose that puts the ball there, in mm and zyx_deg
// (the link's defaults): R = Rz(A) Ry(B) Rx(C).
std::string cal_add(const CalibrationPose& p, const Eigen::Vector3d& bin_centre, const Eigen::Vector3d& ball_offset) {
    constexpr double d = 3.14159265358979323846 / 180.0;
    const double c = p.tilt_x + 180.0 > 180.0 ? p.tilt_x - 180.0 : p.tilt_x + 180.0;  // tool down: C in (-180, 180]
    const Eigen::Matrix3d r =
        (Eigen::AngleAxisd(p.turn * d, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(p.tilt_y * d, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(c * d, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
    const Eigen::Vector3d ball = bin_centre + Eigen::Vector3d(p.dx, p.dy, p.dz);
    const Eigen::Vector3d flange = ball - r * ball_offset;
    char line[128];
    std::snprintf(line, sizeof line, "CAL ADD %.2f %.2f %.2f %.3f %.3f %.3f", flange.x(), flange.y(), flange.z(),
                  p.turn, p.tilt_y, c);
    return line;
}

// False when the cell refused the calibration.
bool calibrate(Connection& cell, const Eigen::Vector3d& bin_centre, const Eigen::Vector3d& ball_offset) {
    std::printf("robot: CAL RESET: %s\n", cell.ask("CAL RESET").c_str());
    int kept = 0;
    for (const CalibrationPose& pose : kCalibrationPoses) {
        const std::string request = cal_add(pose, bin_centre, ball_offset);
        const std::string answer = cell.ask(request);
        std::printf("robot: %s: %s\n", request.c_str(), answer.c_str());
        kept += answer.rfind("OK CAL ", 0) == 0 ? 1 : 0;
    }
    const std::string solved = cell.ask("CAL SOLVE");
    std::printf("robot: CAL SOLVE (%d samples): %s\n", kept, solved.c_str());
    return solved.rfind("OK CAL ", 0) == 0;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"binlight-robot-sim: a simulated robot that empties the bin through the robot protocol"};
    std::string host = "127.0.0.1";
    int port = 50200;
    int max_scans = 100;
    int wait_ms = 30000;
    app.add_option("--host", host, "the cell's address");
    app.add_option("--port", port, "the cell's robot link port")->check(CLI::Range(1, 65535));
    app.add_option("--max-scans", max_scans, "give up after this many scans")->check(CLI::Range(1, 100000));
    app.add_option("--wait-ms", wait_ms, "NEXT's wait for a running scan")->check(CLI::Range(0, 600000));
    bool calibrate_first = false;
    std::vector<double> bin_centre = {600.0, 0.0, 50.0};
    std::vector<double> ball_offset = {0.0, 80.0, 120.0};
    app.add_flag("--calibrate", calibrate_first, "first calibrate the camera with the ball on the tool (CAL)");
    app.add_option("--bin-centre", bin_centre, "the bin floor's centre in the base frame, mm (for --calibrate)")
        ->expected(3);
    app.add_option("--ball-offset", ball_offset, "the ball's centre on the flange, mm (for --calibrate)")->expected(3);
    CLI11_PARSE(app, argc, argv);

    try {
        Connection cell;
        if (!cell.connect(host, port, std::chrono::seconds(60))) {
            std::fprintf(stderr, "binlight-robot-sim: no cell answers on %s:%d\n", host.c_str(), port);
            return 1;
        }
        std::printf("robot: connected to %s:%d, %s\n", host.c_str(), port, cell.ask("PING").c_str());
        if (calibrate_first && !calibrate(cell, {bin_centre[0], bin_centre[1], bin_centre[2]},
                                          {ball_offset[0], ball_offset[1], ball_offset[2]})) {
            std::fprintf(stderr, "binlight-robot-sim: the calibration failed\n");
            return 1;
        }
        std::vector<double> cycles;
        int picks = 0;
        int scans = 0;
        bool empty = false;
        int scans_without_pick = 0;
        while (scans < max_scans && !empty) {
            const std::vector<std::string> started = tokens(cell.ask("SCAN"));
            if (started.size() != 3 || started[0] != "OK") {
                std::fprintf(stderr, "binlight-robot-sim: SCAN answered: %s\n",
                             started.empty() ? "" : started[0].c_str());
                return 1;
            }
            ++scans;
            int picked_this_scan = 0;
            while (true) {
                const std::string answer = cell.ask("NEXT " + std::to_string(wait_ms));
                const std::vector<std::string> t = tokens(answer);
                if (t.empty()) {
                    throw std::runtime_error("an empty answer to NEXT");
                }
                if (t[0] == "BUSY") {
                    continue;
                }
                if (picked_this_scan == 0) {
                    const std::vector<std::string> status = tokens(cell.ask("STATUS"));
                    // OK <state> <scan> <left> <cycle_ms> <fault>
                    if (status.size() == 6) {
                        cycles.push_back(std::stod(status[4]));
                    }
                }
                if (t[0] == "PICK" && t.size() >= 12) {
                    ++picks;
                    ++picked_this_scan;
                    std::printf(
                        "robot: pick %d: scan %s pick %s part %s at x %s y %s z %s a %s b %s c %s score %s "
                        "(%s left), cycle %.0f ms\n",
                        picks, t[1].c_str(), t[2].c_str(), t[3].c_str(), t[4].c_str(), t[5].c_str(), t[6].c_str(),
                        t[7].c_str(), t[8].c_str(), t[9].c_str(), t[10].c_str(), t.back().c_str(),
                        cycles.empty() ? 0.0 : cycles.back());
                    const std::string done = cell.ask("DONE " + t[2] + " OK");
                    if (done.rfind("OK DONE", 0) != 0) {
                        std::fprintf(stderr, "binlight-robot-sim: DONE answered %s\n", done.c_str());
                        return 1;
                    }
                    continue;
                }
                if (t[0] == "EMPTY") {
                    empty = true;
                    std::printf("robot: scan %s: the bin is empty\n", t.size() > 1 ? t[1].c_str() : "?");
                } else if (t[0] == "NONE") {
                    std::printf("robot: scan %s: no pick (%s)\n", t.size() > 1 ? t[1].c_str() : "?",
                                t.size() > 2 ? t[2].c_str() : "?");
                } else {
                    std::printf("robot: NEXT answered %s\n", answer.c_str());
                }
                break;
            }
            scans_without_pick = picked_this_scan > 0 ? 0 : scans_without_pick + 1;
            if (scans_without_pick >= 3) {
                std::printf("robot: three scans without a pick, stopping\n");
                break;
            }
        }
        std::printf("robot: %d picks in %d scans, median cycle %.0f ms%s\n", picks, scans, median(cycles),
                    empty ? ", bin empty" : "");
        return empty ? 0 : 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "binlight-robot-sim: %s\n", e.what());
        return 1;
    }
}

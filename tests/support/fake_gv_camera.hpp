#pragma once
// Aravis's own fake GigE Vision camera (arv-fake-gv-camera-0.8, Debian's
// aravis-tools) as a child process serving on the loopback interface. It
// answers on the fixed GVCP port 3956: tests using it run serially.

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

namespace binlight::test {

inline constexpr const char* kFakeGvCamera = "/usr/bin/arv-fake-gv-camera-0.8";

class FakeGvCamera {
public:
    // `serial` names the camera: its Aravis device id is "Aravis-Fake-<serial>".
    // `lost_per_thousand`: GVSP packets the camera drops on purpose.
    FakeGvCamera(const std::string& serial, int lost_per_thousand = 0) : device_id_("Aravis-Fake-" + serial) {
        if (!std::filesystem::exists(kFakeGvCamera)) {
            return;
        }
        std::vector<std::string> args = {kFakeGvCamera, "-i", "127.0.0.1", "-s", serial};
        if (lost_per_thousand > 0) {
            args.push_back("-r");
            args.push_back(std::to_string(lost_per_thousand));
        }
        pid_ = fork();
        if (pid_ == 0) {
            std::vector<char*> argv;
            for (std::string& arg : args) {
                argv.push_back(arg.data());
            }
            argv.push_back(nullptr);
            // Its chatter stays out of the test's output.
            if (freopen("/dev/null", "w", stdout) == nullptr || freopen("/dev/null", "w", stderr) == nullptr) {
                _exit(126);
            }
            execv(argv[0], argv.data());
            _exit(127);
        }
    }
    ~FakeGvCamera() {
        if (pid_ > 0) {
            kill(pid_, SIGTERM);
            int status = 0;
            waitpid(pid_, &status, 0);
        }
    }
    FakeGvCamera(const FakeGvCamera&) = delete;
    FakeGvCamera& operator=(const FakeGvCamera&) = delete;

    static bool installed() { return std::filesystem::exists(kFakeGvCamera); }
    bool running() const { return pid_ > 0; }
    const std::string& device_id() const { return device_id_; }

private:
    std::string device_id_;
    pid_t pid_ = -1;
};

}  // namespace binlight::test

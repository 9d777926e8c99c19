#include "drivers/net/spare_descriptor.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

namespace binlight::drivers {

namespace {

int open_spare() {
    return ::open("/dev/null", O_RDONLY | O_CLOEXEC);
}

}  // namespace

SpareDescriptor::SpareDescriptor() : fd_(open_spare()) {}

SpareDescriptor::~SpareDescriptor() {
    if (fd_ >= 0) {
        ::close(fd_);
    }
}

int SpareDescriptor::accept(int listener, sockaddr* peer, socklen_t* length, int flags, bool& refused) {
    refused = false;
    if (fd_ < 0) {
        fd_ = open_spare();  // given back since the last refusal
    }
    const socklen_t room = length != nullptr ? *length : 0;
    const int fd = ::accept4(listener, peer, length, flags);
    if (fd >= 0 || (errno != EMFILE && errno != ENFILE) || fd_ < 0) {
        return fd;
    }
    ::close(fd_);
    fd_ = -1;
    if (length != nullptr) {
        *length = room;
    }
    const int waiting = ::accept4(listener, peer, length, SOCK_CLOEXEC);
    if (waiting >= 0) {
        ::close(waiting);
        refused = true;
    }
    fd_ = open_spare();
    return -1;
}

}  // namespace binlight::drivers

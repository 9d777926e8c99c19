#pragma once
// accept4 for a listener on a level-triggered loop, with one descriptor
// held in reserve for the moment the process has none left (EMFILE,
// ENFILE): a client that cannot be accepted stays in the backlog and keeps
// the listener readable, so the loop would wake for it without end. The
// spare is closed to accept that client and close it again, so it is told
// at once and the backlog empties.

#include <sys/socket.h>

namespace binlight::drivers {

class SpareDescriptor {
public:
    SpareDescriptor();
    ~SpareDescriptor();
    SpareDescriptor(const SpareDescriptor&) = delete;
    SpareDescriptor& operator=(const SpareDescriptor&) = delete;

    // accept4(listener, peer, length, flags). When the process is out of
    // descriptors the waiting client is refused as above: -1 with `refused`
    // set (and `peer` filled in). Otherwise -1 with errno as accept4 left it.
    int accept(int listener, sockaddr* peer, socklen_t* length, int flags, bool& refused);

private:
    int fd_ = -1;
};

}  // namespace binlight::drivers

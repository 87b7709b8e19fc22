#include "drivers/transport/pty.hpp"

#include <fcntl.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/common/error.hpp"

namespace omni::drivers {

PseudoTerminal::PseudoTerminal() {
  termios tio{};
  ::cfmakeraw(&tio);
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  char name[256] = {0};
  if (::openpty(&master_, &slave_, name, &tio, nullptr) != 0) {
    throw DeviceError(std::string("openpty failed: ") + std::strerror(errno));
  }
  slave_path_ = name;
  for (int fd : {master_, slave_}) {
    ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    ::fcntl(fd, F_SETFD, FD_CLOEXEC);
  }
}

PseudoTerminal::~PseudoTerminal() {
  if (master_ >= 0) ::close(master_);
  if (slave_ >= 0) ::close(slave_);
}

void PseudoTerminal::flush() {
  ::tcflush(slave_, TCIOFLUSH);
  char sink[4096];
  while (::read(master_, sink, sizeof sink) > 0) {
  }
}

}  // namespace omni::drivers

#include "drivers/transport/serial_transport.hpp"

#include <fcntl.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/common/error.hpp"

namespace omni::drivers {
namespace {

speed_t baud_constant(int baud) {
  switch (baud) {
    case 1200:
      return B1200;
    case 2400:
      return B2400;
    case 4800:
      return B4800;
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    default:
      throw InvalidArgument("serial baud rate " + std::to_string(baud) +
                            " is not one of 1200 2400 4800 9600 19200 38400 57600 115200 230400");
  }
}

}  // namespace

SerialTransport::SerialTransport(std::string path, int baud) : path_(std::move(path)), baud_(baud) {
  baud_constant(baud_);
  open(deadline_in(std::chrono::seconds(1)));
}

std::string SerialTransport::describe() const {
  return "serial " + path_ + " @" + std::to_string(baud_);
}

int SerialTransport::open_fd(Deadline) {
  const int fd = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw DeviceError(describe() + ": cannot open: " + std::strerror(errno));
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw DeviceError(describe() + ": not a terminal: " + why);
  }
  ::cfmakeraw(&tio);  // raw: no echo, no line editing, no CR/LF translation, 8 data bits
  tio.c_cflag &= ~static_cast<tcflag_t>(PARENB | CSTOPB | CSIZE | CRTSCTS);  // 8N1, no flow ctl
  tio.c_cflag |= CS8 | CLOCAL | CREAD;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  const speed_t speed = baud_constant(baud_);
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd, TCSANOW, &tio) != 0) {
    const std::string why = std::strerror(errno);
    ::close(fd);
    throw DeviceError(describe() + ": cannot configure: " + why);
  }
  ::tcflush(fd, TCIOFLUSH);
  return fd;
}

}  // namespace omni::drivers

#include "panservo/serial/posix_serial.hpp"

#include <fcntl.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <utility>

namespace panservo::serial {

namespace {

// How long write() waits for room in the output queue before dropping the rest.
constexpr int kWriteWaitMs = 20;

speed_t speed_of(long baud) {
  switch (baud) {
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
    case 460800:
      return B460800;
    case 500000:
      return B500000;
    case 576000:
      return B576000;
    case 921600:
      return B921600;
    case 1000000:
      return B1000000;
    case 1152000:
      return B1152000;
    case 1500000:
      return B1500000;
    case 2000000:
      return B2000000;
    case 2500000:
      return B2500000;
    case 3000000:
      return B3000000;
    case 3500000:
      return B3500000;
    case 4000000:
      return B4000000;
    default:
      return B0;
  }
}

}  // namespace

bool baud_supported(long baud) {
  return speed_of(baud) != B0;
}

PosixSerial::PosixSerial(std::string path, long baud) : path_(std::move(path)), baud_(baud) {
  make_wake_pipe();
}

PosixSerial::PosixSerial(int fd, std::string name, long baud)
    : path_(std::move(name)), baud_(baud), fd_(fd), owns_path_(false) {
  make_wake_pipe();
  const int fl = fcntl(fd_, F_GETFL);
  if (fl >= 0) fcntl(fd_, F_SETFL, fl | O_NONBLOCK);
  if (!configure()) fd_ = -1;
}

PosixSerial::~PosixSerial() {
  close();
  for (int fd : wake_)
    if (fd >= 0) ::close(fd);
}

void PosixSerial::make_wake_pipe() {
  if (::pipe2(wake_, O_NONBLOCK | O_CLOEXEC) != 0) wake_[0] = wake_[1] = -1;
}

void PosixSerial::wake() {
  if (wake_[1] >= 0) (void)!::write(wake_[1], "w", 1);  // full: a wake is pending anyway
}

void PosixSerial::fail(const char* what) {
  error_ = path_ + ": " + what + ": " + std::strerror(errno);
}

bool PosixSerial::configure() {
  if (!baud_supported(baud_)) {
    error_ = path_ + ": unsupported baud rate " + std::to_string(baud_);
    return false;
  }
  termios tio{};
  if (tcgetattr(fd_, &tio) != 0) {
    fail("not a terminal device");
    return false;
  }
  cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | CRTSCTS);
  tio.c_iflag &= ~static_cast<tcflag_t>(IXON | IXOFF | IXANY);
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  if (cfsetispeed(&tio, speed_of(baud_)) != 0 || cfsetospeed(&tio, speed_of(baud_)) != 0 ||
      tcsetattr(fd_, TCSANOW, &tio) != 0) {
    fail("cannot set raw mode and baud");
    return false;
  }
  tcflush(fd_, TCIOFLUSH);
  return true;
}

bool PosixSerial::open() {
  close();
  if (!owns_path_) {
    error_ = path_ + ": cannot be reopened";
    return false;
  }
  if (!baud_supported(baud_)) {
    error_ = path_ + ": unsupported baud rate " + std::to_string(baud_);
    return false;
  }
  fd_ = ::open(path_.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd_ < 0) {
    fail("cannot open");
    return false;
  }
  if (!configure()) {
    ::close(fd_);
    fd_ = -1;
    return false;
  }
  error_.clear();
  return true;
}

void PosixSerial::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

long PosixSerial::read(std::uint8_t* buf, std::size_t n, int timeout_ms) {
  return read_us(buf, n, timeout_ms < 0 ? -1 : static_cast<long>(timeout_ms) * 1000);
}

long PosixSerial::read_us(std::uint8_t* buf, std::size_t n, long timeout_us) {
  if (fd_ < 0) return -1;
  pollfd p[2] = {{fd_, POLLIN, 0}, {wake_[0], POLLIN, 0}};
  const nfds_t np = wake_[0] >= 0 ? 2 : 1;
  timespec ts{};
  if (timeout_us > 0) {
    ts.tv_sec = timeout_us / 1'000'000;
    ts.tv_nsec = (timeout_us % 1'000'000) * 1000;
  }
  int r;
  do r = ::ppoll(p, np, timeout_us < 0 ? nullptr : &ts, nullptr);
  while (r < 0 && errno == EINTR);
  if (r < 0) {
    fail("poll");
    close();
    return -1;
  }
  if (r == 0) return 0;
  if (np == 2 && (p[1].revents & POLLIN)) {
    char b[64];
    while (::read(wake_[0], b, sizeof b) > 0) {
    }
  }
  if (p[0].revents & POLLIN) {
    const ssize_t got = ::read(fd_, buf, n);
    if (got > 0) return got;
    if (got < 0 && (errno == EAGAIN || errno == EINTR)) return 0;
    if (got < 0)
      fail("read");
    else
      error_ = path_ + ": end of file";
    close();
    return -1;
  }
  if (p[0].revents & (POLLERR | POLLHUP | POLLNVAL)) {
    error_ = path_ + ": the device hung up";
    close();
    return -1;
  }
  return 0;  // woken
}

long PosixSerial::write(const std::uint8_t* buf, std::size_t n) {
  if (fd_ < 0) return -1;
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::write(fd_, buf + done, n - done);
    if (w > 0) {
      done += static_cast<std::size_t>(w);
      continue;
    }
    if (w < 0 && errno == EINTR) continue;
    if (w < 0 && errno != EAGAIN) {
      fail("write");
      close();
      return -1;
    }
    pollfd p{fd_, POLLOUT, 0};
    if (::poll(&p, 1, kWriteWaitMs) <= 0) break;  // the other end does not drain: drop
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
      error_ = path_ + ": the device hung up";
      close();
      return -1;
    }
  }
  return static_cast<long>(done);
}

std::string PosixSerial::describe() const {
  return path_ + "@" + std::to_string(baud_);
}

}  // namespace panservo::serial

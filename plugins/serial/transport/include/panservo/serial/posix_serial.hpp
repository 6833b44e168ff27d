// A serial device through POSIX termios: raw mode (cfmakeraw), 8N1, no flow control, any
// standard baud. Works with /dev/ttyUSB*, /dev/ttyACM* and pseudo-terminals (/dev/pts/N).
#pragma once

#include <string>

#include "panservo/serial/transport.hpp"

namespace panservo::serial {

// True when `baud` is one termios can set (9600 ... 4000000).
bool baud_supported(long baud);

class PosixSerial final : public Transport {
 public:
  // Does not open yet; see open().
  PosixSerial(std::string path, long baud);
  // Takes an open descriptor (e.g. a pseudo-terminal master) and puts it in raw mode.
  PosixSerial(int fd, std::string name, long baud);
  ~PosixSerial() override;
  PosixSerial(const PosixSerial&) = delete;
  PosixSerial& operator=(const PosixSerial&) = delete;

  // Opens (or reopens) the device, sets raw mode and the baud, drops stale input. On failure
  // returns false and error() says why.
  bool open() override;
  const std::string& error() const override { return error_; }

  long read(std::uint8_t* buf, std::size_t n, int timeout_ms) override;
  // read() with a wait in microseconds (ppoll), for loops whose period is a millisecond or two
  // (an emulator at 500 Hz): a millisecond timeout would round each wait up by up to 1 ms.
  long read_us(std::uint8_t* buf, std::size_t n, long timeout_us);
  long write(const std::uint8_t* buf, std::size_t n) override;
  bool is_open() const override { return fd_ >= 0; }
  void close() override;
  std::string describe() const override;

  int fd() const { return fd_; }
  // A self-pipe in read()'s poll: another thread interrupts a wait (an e-stop request).
  void wake() override;

 private:
  bool configure();
  void fail(const char* what);
  void make_wake_pipe();

  std::string path_;
  long baud_;
  int fd_ = -1;
  bool owns_path_ = true;
  int wake_[2] = {-1, -1};  // self-pipe, read end polled; lives across open() and close()
  std::string error_;
};

}  // namespace panservo::serial

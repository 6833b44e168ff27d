// The byte pipe under the codec. The link code talks to this interface only, so the same
// code runs over a serial device, a pseudo-terminal in a test, or anything else that moves
// bytes (PlotJuggler's lesson: keep N protocols apart from M transports).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace panservo::serial {

class Transport {
 public:
  virtual ~Transport() = default;

  // Opens (or reopens) the port. On failure returns false and error() says why. By default a
  // transport cannot be reopened: true only while it is open.
  virtual bool open() { return is_open(); }
  // Reads up to n bytes, waiting at most timeout_ms for the first one (0: do not wait).
  // Returns the count read, 0 when none came in time or wake() was called, or -1 when the port
  // failed (unplugged, closed); the transport is then closed.
  virtual long read(std::uint8_t* buf, std::size_t n, int timeout_ms) = 0;
  // Writes n bytes, waiting a little for room. Returns the count written (less than n when the
  // other end does not drain the line: the rest is dropped, and the peer's parser discards the
  // cut frame), or -1 when the port failed; the transport is then closed.
  virtual long write(const std::uint8_t* buf, std::size_t n) = 0;
  virtual bool is_open() const = 0;
  virtual void close() = 0;
  // For messages: the device and its settings.
  virtual std::string describe() const = 0;
  // Why the last open(), read() or write() failed; empty when the transport does not say.
  virtual const std::string& error() const {
    static const std::string none;
    return none;
  }
  // Any thread: makes a read() that waits, or the next one, return 0 at once. By default
  // nothing (for transports whose reads do not wait long).
  virtual void wake() {}
};

}  // namespace panservo::serial

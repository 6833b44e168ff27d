// The Transport interface's defaults and PosixSerial's wake hook (a self-pipe in its poll).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "panservo/serial/posix_serial.hpp"
#include "pty_cable.hpp"

using namespace panservo::serial;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A transport that implements only what it must.
struct Minimal final : Transport {
  bool open_ = true;
  long read(std::uint8_t*, std::size_t, int) override { return 0; }
  long write(const std::uint8_t*, std::size_t n) override { return static_cast<long>(n); }
  bool is_open() const override { return open_; }
  void close() override { open_ = false; }
  std::string describe() const override { return "minimal"; }
};

}  // namespace

TEST(Transport, Defaults) {
  Minimal m;
  Transport& t = m;
  EXPECT_TRUE(t.open());  // open: nothing to do
  EXPECT_TRUE(t.error().empty());
  t.wake();  // nothing
  t.close();
  EXPECT_FALSE(t.open());  // cannot be reopened
}

TEST(Transport, WakeInterruptsAWaitingRead) {
  panservo::test::Pty p = panservo::test::open_pty();
  PosixSerial port(p.path, 115200);
  ASSERT_TRUE(port.open()) << port.error();
  Transport& t = port;
  std::uint8_t buf[16];
  // From another thread, during a 5 s wait.
  auto t0 = Clock::now();
  std::thread other([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    t.wake();
  });
  EXPECT_EQ(t.read(buf, sizeof buf, 5000), 0);
  other.join();
  EXPECT_LT(since(t0), 1.0);
  EXPECT_TRUE(t.is_open());
  // A wake before the read: that read returns at once, the next one waits again.
  t.wake();
  t.wake();
  t0 = Clock::now();
  EXPECT_EQ(t.read(buf, sizeof buf, 5000), 0);
  EXPECT_LT(since(t0), 0.5);
  t0 = Clock::now();
  EXPECT_EQ(t.read(buf, sizeof buf, 50), 0);
  EXPECT_GE(since(t0), 0.04);
  // Bytes still come through after a wake.
  ASSERT_EQ(::write(p.master, "ab", 2), 2);
  EXPECT_EQ(t.read(buf, sizeof buf, 1000), 2);
  // The wake survives a reopen.
  ASSERT_TRUE(t.open()) << t.error();
  t0 = Clock::now();
  std::thread again([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    t.wake();
  });
  EXPECT_EQ(t.read(buf, sizeof buf, 5000), 0);
  again.join();
  EXPECT_LT(since(t0), 1.0);
  panservo::test::close_pty(p);
}

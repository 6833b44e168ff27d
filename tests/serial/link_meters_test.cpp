// LinkMeters: rates from running totals, the recent p99 and the whole-run histogram.
#include <gtest/gtest.h>

#include "panservo/serial/link_meters.hpp"

using panservo::serial::LinkCounts;
using panservo::serial::LinkMeters;

TEST(LinkMeters, RatesEveryHalfSecond) {
  LinkMeters m;
  EXPECT_FALSE(m.update(0.2, {10, 10, 12}));  // not yet: the window starts at 0
  EXPECT_EQ(m.meas_rate_hz(), 0);
  ASSERT_TRUE(m.update(0.5, {100, 90, 120}));
  EXPECT_DOUBLE_EQ(m.meas_rate_hz(), 200);
  EXPECT_DOUBLE_EQ(m.cmd_rate_hz(), 180);
  EXPECT_DOUBLE_EQ(m.rx_rate_hz(), 240);
  EXPECT_FALSE(m.update(0.9, {180, 170, 200}));
  ASSERT_TRUE(m.update(1.5, {300, 290, 320}));  // over the 1 s since the last
  EXPECT_DOUBLE_EQ(m.meas_rate_hz(), 200);
  // Clearing the latencies leaves the rates alone.
  m.clear_latency();
  EXPECT_DOUBLE_EQ(m.meas_rate_hz(), 200);
}

TEST(LinkMeters, RecentP99OverTheLastThousand) {
  LinkMeters m;
  m.update(0.5, {});
  EXPECT_EQ(m.recent_p99_us(), 0);  // none yet
  // 2000 commands: the first 1000 slow, the last 1000 at 1..1000 us.
  for (int i = 0; i < 1000; ++i) m.command(5000);
  for (int i = 1; i <= 1000; ++i) m.command(static_cast<float>(i));
  EXPECT_EQ(m.recent_p99_us(), 0);  // as of the last update
  ASSERT_TRUE(m.update(1.0, {}));
  EXPECT_EQ(m.recent_p99_us(), 991);  // element 990 of 1..1000: only the last 1000 count
  m.command(9000);                    // overwrites the oldest (1 us)
  ASSERT_TRUE(m.update(1.5, {}));
  EXPECT_EQ(m.recent_p99_us(), 992);
}

TEST(LinkMeters, WholeRunHistogram) {
  LinkMeters m;
  EXPECT_EQ(m.timed(), 0u);
  EXPECT_EQ(m.quantile_us(0.5), 0);
  for (int i = 0; i < 980; ++i) m.command(20.4f);  // bin 20: upper edge 21 us
  for (int i = 0; i < 15; ++i) m.command(150.0f);
  for (int i = 0; i < 5; ++i) m.command(1e9f);  // beyond 20 ms: the last bin, which is open
  EXPECT_EQ(m.timed(), 1000u);
  EXPECT_EQ(m.quantile_us(0.50), 21);
  EXPECT_EQ(m.quantile_us(0.99), 151);
  EXPECT_EQ(m.quantile_us(1.0), static_cast<double>(LinkMeters::kBins));
  EXPECT_EQ(m.max_us(), 1e9f);
  m.command(-3.0f);  // clamped into the first bin
  EXPECT_EQ(m.quantile_us(0.0005), 1);
  m.clear_latency();
  EXPECT_EQ(m.timed(), 0u);
  EXPECT_EQ(m.max_us(), 0);
  EXPECT_EQ(m.quantile_us(0.99), 0);
  ASSERT_TRUE(m.update(0.5, {}));
  EXPECT_EQ(m.recent_p99_us(), 0);
}

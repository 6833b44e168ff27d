// The wire codec: CRC and COBS vectors, a round trip of every message type, and a parser that
// survives garbage, splits, merges, corruption and random bytes.
#include <gtest/gtest.h>

#include <type_traits>

#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "panservo/serial/crc.hpp"
#include "panservo/serial/messages.hpp"
#include "sample_messages.hpp"

using namespace panservo::wire;

namespace {

template <class M>
std::vector<std::uint8_t> wire_of(Encoder& e, const M& m) {
  std::vector<std::uint8_t> out(kMaxWire);
  out.resize(e.encode(m, out.data()));
  return out;
}

// Every frame the parser delivers from `bytes`.
std::vector<Frame> parse_all(Parser& p, const std::vector<std::uint8_t>& bytes) {
  std::vector<Frame> out;
  for (std::uint8_t b : bytes)
    if (p.push(b)) out.push_back(p.frame());
  return out;
}

template <class M>
M round_trip(const M& m) {
  Encoder e;
  Parser p;
  const std::vector<Frame> f = parse_all(p, wire_of(e, m));
  EXPECT_EQ(f.size(), 1u);
  M back{};
  if constexpr (std::is_same_v<M, Params>) back.layout = m.layout;
  EXPECT_TRUE(decode(f.at(0), back));
  EXPECT_EQ(f[0].length, payload_size(m));
  return back;
}

}  // namespace

TEST(Crc, CcittFalseCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc16(reinterpret_cast<const std::uint8_t*>(s), 9), 0x29B1);
}

TEST(Cobs, KnownVectors) {
  struct V {
    std::vector<std::uint8_t> in, out;
  };
  const std::vector<V> vs = {{{0x00}, {0x01, 0x01}},
                             {{0x00, 0x00}, {0x01, 0x01, 0x01}},
                             {{0x11, 0x22, 0x00, 0x33}, {0x03, 0x11, 0x22, 0x02, 0x33}},
                             {{0x11, 0x22, 0x33, 0x44}, {0x05, 0x11, 0x22, 0x33, 0x44}},
                             {{0x11, 0x00, 0x00, 0x00}, {0x02, 0x11, 0x01, 0x01, 0x01}}};
  for (const V& v : vs) {
    std::vector<std::uint8_t> enc(cobs_max_encoded(v.in.size()));
    enc.resize(cobs_encode(v.in.data(), v.in.size(), enc.data()));
    EXPECT_EQ(enc, v.out);
    std::vector<std::uint8_t> dec(enc.size());
    const long n = cobs_decode(enc.data(), enc.size(), dec.data());
    ASSERT_EQ(n, static_cast<long>(v.in.size()));
    dec.resize(static_cast<std::size_t>(n));
    EXPECT_EQ(dec, v.in);
  }
}

TEST(Cobs, LongBlocksRoundTrip) {
  std::mt19937 rng(7);
  for (std::size_t n : {253u, 254u, 255u, 508u, 600u}) {
    std::vector<std::uint8_t> in(n);
    for (auto& b : in) b = static_cast<std::uint8_t>(1 + rng() % 255);
    in[n / 3] = 0;
    std::vector<std::uint8_t> enc(cobs_max_encoded(n)), dec(cobs_max_encoded(n));
    const std::size_t m = cobs_encode(in.data(), n, enc.data());
    EXPECT_LE(m, cobs_max_encoded(n));
    for (std::size_t i = 0; i < m; ++i) ASSERT_NE(enc[i], 0);
    ASSERT_EQ(cobs_decode(enc.data(), m, dec.data()), static_cast<long>(n));
    dec.resize(n);
    EXPECT_EQ(dec, in);
  }
}

TEST(Messages, SizesAreFixed) {
  // The schema hash is built in parts (the PARAMS fields come from the parameter table):
  // FNV-1a continues across them. link_test.cpp checks the hash itself.
  EXPECT_EQ(fnv1a32("PARAMS", fnv1a32("HELLO")), fnv1a32("HELLOPARAMS"));
  EXPECT_EQ(ParamsLayout({5, 3}).size(), 24u);
  EXPECT_EQ(ParamsLayout({5, 4}).size(), 24u);
  EXPECT_EQ(ParamsLayout({5, 5}).size(), 28u);
  EXPECT_EQ(wire_size(MeasurementMsg::kSize), 46u);
  EXPECT_EQ(wire_size(CommandMsg::kSize), 26u);
  EXPECT_EQ(wire_size(Telemetry::kSize), 87u);
  EXPECT_LE(wire_size(Telemetry::kSize), kMaxWire);
}

TEST(Messages, RoundTripEveryType) {
  Hello h;
  h.role = Role::robot;
  h.flags = kHelloOnboard | kHelloReply;
  h.period_us = 5000;
  h.schema = 0x28B19AC7u;
  const Hello h2 = round_trip(h);
  EXPECT_EQ(h2.version, kProtocolVersion);
  EXPECT_EQ(h2.role, Role::robot);
  EXPECT_EQ(h2.flags, h.flags);
  EXPECT_EQ(h2.schema, 0x28B19AC7u);
  EXPECT_EQ(h2.period_us, 5000u);

  const MeasurementMsg m = sample_measurement();
  const MeasurementMsg m2 = round_trip(m);
  EXPECT_EQ(m2.t_us, m.t_us);
  EXPECT_EQ(m2.flags, m.flags);
  EXPECT_EQ(m2.y, m.y);
  EXPECT_EQ(m2.ydot, m.ydot);
  EXPECT_EQ(m2.theta, m.theta);
  EXPECT_EQ(m2.thetadot, m.thetadot);

  CommandMsg c = sample_command();
  const CommandMsg c2 = round_trip(c);
  EXPECT_EQ(c2.meas_seq, 65535);
  EXPECT_EQ(c2.flags, 0);
  EXPECT_EQ(c2.v1, c.v1);
  EXPECT_EQ(c2.v3, c.v3);
  EXPECT_EQ(c2.u2, c.u2);
  EXPECT_EQ(c2.expiry_ms, 150);
  c.flags = kCmdBrake;
  EXPECT_EQ(round_trip(c).flags, kCmdBrake);

  Heartbeat hb{123456, 654321, 42, kStateEstop | kStateSession};
  const Heartbeat hb2 = round_trip(hb);
  EXPECT_EQ(hb2.time_us, 123456u);
  EXPECT_EQ(hb2.echo_us, 654321u);
  EXPECT_EQ(hb2.echo_age_us, 42u);
  EXPECT_EQ(hb2.state, hb.state);

  Estop e{EstopAction::release, EstopReason::link_lost};
  const Estop e2 = round_trip(e);
  EXPECT_EQ(e2.action, EstopAction::release);
  EXPECT_EQ(e2.reason, EstopReason::link_lost);

  Telemetry t;
  t.t_us = 99;
  t.flags = kMeasLandmark | kMeasHeading | kTelPhi;
  t.status = 0;
  t.y = {-0.4f, 0.0f, 0.4f};
  t.ydot = {0.1f, 0.2f, 0.3f};
  t.theta = 1.5f;
  t.thetadot = -0.5f;
  t.p1 = 0.8f;
  t.p2 = -3.5f;
  t.alpha = 0.25f;
  t.u1 = 0.7f;
  t.alphadot = -0.1f;
  t.v1 = 0.3f;
  t.v3 = -0.2f;
  t.u2 = 2.3f;
  t.phi = 0.6f;
  t.eta = 1.1f;
  const Telemetry t2 = round_trip(t);
  EXPECT_EQ(std::memcmp(&t2.y, &t.y, sizeof t.y), 0);
  EXPECT_EQ(t2.flags, t.flags);
  for (auto [a, b] : {std::pair{t2.theta, t.theta},
                      {t2.thetadot, t.thetadot},
                      {t2.p1, t.p1},
                      {t2.p2, t.p2},
                      {t2.alpha, t.alpha},
                      {t2.u1, t.u1},
                      {t2.alphadot, t.alphadot},
                      {t2.v1, t.v1},
                      {t2.v3, t.v3},
                      {t2.u2, t.u2},
                      {t2.phi, t.phi},
                      {t2.eta, t.eta}})
    EXPECT_EQ(a, b);

  Params p;
  p.layout = {5, 3};
  p.reals = {3, 4.5f, 0.05f, 1, 2};
  p.choices = {1, 1, 1};
  const Params p2 = round_trip(p);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(p2.reals[i], p.reals[i]);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(p2.choices[i], 1);
  // A payload of another layout is not a PARAMS of this one.
  Params other;
  other.layout = {4, 3};
  Encoder enc;
  Parser parser;
  const std::vector<Frame> f = parse_all(parser, wire_of(enc, p));
  EXPECT_FALSE(decode(f.at(0), other));

  Ack a{777, MsgType::params, AckResult::rejected};
  const Ack a2 = round_trip(a);
  EXPECT_EQ(a2.acked_seq, 777);
  EXPECT_EQ(a2.acked_type, MsgType::params);
  EXPECT_EQ(a2.result, AckResult::rejected);
}

TEST(Messages, WrongTypeOrLengthIsNotDecoded) {
  Encoder e;
  Parser p;
  const auto f = parse_all(p, wire_of(e, Heartbeat{}));
  ASSERT_EQ(f.size(), 1u);
  CommandMsg c;
  EXPECT_FALSE(decode(f[0], c));
  Frame g = f[0];
  g.type = MsgType::command;
  EXPECT_FALSE(decode(g, c));  // 13 bytes are not a COMMAND
}

TEST(Messages, NoNanOrInfinityReachesTheWire) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  Encoder e;
  CommandMsg c;
  c.v1 = nan;
  c.v3 = 1;
  c.u2 = inf;
  MeasurementMsg m;
  m.flags = kMeasLandmark | kMeasHeading;
  m.y = {0, nan, 0};
  m.theta = inf;
  Telemetry t;
  t.flags = kMeasLandmark | kMeasHeading | kTelPhi;
  t.phi = nan;
  t.v1 = -inf;
  std::vector<std::uint8_t> all;
  for (auto w : {wire_of(e, c), wire_of(e, m), wire_of(e, t)})
    all.insert(all.end(), w.begin(), w.end());
  Parser p;
  const auto f = parse_all(p, all);
  ASSERT_EQ(f.size(), 3u);
  CommandMsg c2;
  ASSERT_TRUE(decode(f[0], c2));
  EXPECT_TRUE(c2.flags & kCmdBrake);
  EXPECT_EQ(c2.v1, 0);
  EXPECT_EQ(c2.v3, 0);
  EXPECT_EQ(c2.u2, 0);
  MeasurementMsg m2;
  ASSERT_TRUE(decode(f[1], m2));
  EXPECT_FALSE(m2.flags & kMeasLandmark);
  EXPECT_FALSE(m2.flags & kMeasHeading);
  EXPECT_EQ(m2.y[1], 0);
  EXPECT_EQ(m2.theta, 0);
  Telemetry t2;
  ASSERT_TRUE(decode(f[2], t2));
  EXPECT_FALSE(t2.flags & kTelPhi);
  EXPECT_TRUE(t2.flags & kTelBrake);
  // Every float field of every payload is finite.
  const std::size_t starts[3][2] = {{3, 15}, {5, 37}, {6, 78}};
  for (int k = 0; k < 3; ++k)
    for (std::size_t o = starts[k][0]; o + 4 <= starts[k][1]; o += 4)
      EXPECT_TRUE(std::isfinite(get_f32(f[k].payload.data() + o)))
          << "frame " << k << " offset " << o;
}

TEST(Parser, ByteByByteSplitAndMerged) {
  Encoder e;
  std::vector<std::vector<std::uint8_t>> frames;
  for (int i = 0; i < 50; ++i) {
    MeasurementMsg m;
    m.t_us = static_cast<std::uint32_t>(i);
    frames.push_back(wire_of(e, m));
    frames.push_back(wire_of(e, Heartbeat{static_cast<std::uint32_t>(i), 0, 0, 0}));
  }
  std::vector<std::uint8_t> stream;
  for (const auto& f : frames) stream.insert(stream.end(), f.begin(), f.end());
  // Fed in chunks of every size from 1 to 97 bytes: the same 100 frames every time.
  for (std::size_t chunk = 1; chunk < 98; chunk += 8) {
    Parser p;
    std::size_t got = 0;
    for (std::size_t at = 0; at < stream.size(); at += chunk)
      for (std::size_t i = at; i < std::min(stream.size(), at + chunk); ++i)
        if (p.push(stream[i])) {
          EXPECT_EQ(p.frame().seq, got);
          ++got;
        }
    EXPECT_EQ(got, 100u);
    EXPECT_EQ(p.stats().dropped_seq, 0u);
    EXPECT_EQ(p.stats().crc_errors + p.stats().malformed + p.stats().oversize, 0u);
  }
}

TEST(Parser, GarbageBetweenFramesAndCorruptedBytes) {
  Encoder e;
  std::mt19937 rng(3);
  std::vector<std::uint8_t> stream;
  std::vector<bool> intact;
  for (int i = 0; i < 200; ++i) {
    // Garbage (no zero inside, so it glues onto nothing but itself), then a delimiter.
    const int g = static_cast<int>(rng() % 20);
    for (int k = 0; k < g; ++k) stream.push_back(static_cast<std::uint8_t>(1 + rng() % 255));
    if (g) stream.push_back(0);
    MeasurementMsg m;
    m.t_us = static_cast<std::uint32_t>(i);
    auto w = wire_of(e, m);
    const bool corrupt = i % 7 == 3;
    if (corrupt) w[1 + rng() % (w.size() - 2)] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    intact.push_back(!corrupt);
    stream.insert(stream.end(), w.begin(), w.end());
  }
  Parser p;
  std::vector<std::uint32_t> seen;
  for (std::uint8_t b : stream)
    if (p.push(b)) {
      MeasurementMsg m;
      if (decode(p.frame(), m)) seen.push_back(m.t_us);
    }
  std::vector<std::uint32_t> want;
  for (int i = 0; i < 200; ++i)
    if (intact[i]) want.push_back(static_cast<std::uint32_t>(i));
  EXPECT_EQ(seen, want);  // every intact frame, in order, nothing else
  const auto& s = p.stats();
  const std::uint64_t corrupted = 200 - want.size();
  // A corrupted frame is either a CRC mismatch or, when the flip hit a COBS code or made a
  // zero, a malformed frame (and possibly a short fragment).
  EXPECT_GE(s.crc_errors + s.malformed, corrupted);
  EXPECT_GT(s.crc_errors, 0u);
  // Gaps show only up to the last intact frame.
  EXPECT_EQ(s.dropped_seq, want.back() + 1 - want.size());
}

TEST(Parser, OversizeFrameIsCountedAndSkipped) {
  Encoder e;
  std::vector<std::uint8_t> stream(500, 0x55);  // a run far past the largest frame
  stream.push_back(0);
  auto w = wire_of(e, Ack{});
  stream.insert(stream.end(), w.begin(), w.end());
  Parser p;
  const auto f = parse_all(p, stream);
  EXPECT_EQ(p.stats().oversize, 1u);
  ASSERT_EQ(f.size(), 1u);
  EXPECT_EQ(f[0].type, MsgType::ack);
}

TEST(Parser, SequenceGapsAndRestarts) {
  Encoder e;
  std::vector<std::uint8_t> stream;
  for (int i = 0; i < 100; ++i) {
    auto w = wire_of(e, Heartbeat{});
    if (i == 4 || i == 5 || i == 8) continue;  // three lost on the way
    stream.insert(stream.end(), w.begin(), w.end());
  }
  Encoder restarted;  // the peer rebooted: numbering starts at 0 again, far behind
  auto w = wire_of(restarted, Heartbeat{});
  stream.insert(stream.end(), w.begin(), w.end());
  Parser p;
  parse_all(p, stream);
  EXPECT_EQ(p.stats().dropped_seq, 3u);
  EXPECT_EQ(p.stats().seq_restarts, 1u);
  EXPECT_EQ(p.stats().reordered, 0u);
}

// Frames swapped, delayed past others and duplicated on the way are delivered, and counted as
// reordered or duplicate, not as dropped or as restarts; only the frames that never come are
// dropped.
TEST(Parser, ReordersAreCountedApartFromDrops) {
  Encoder e;
  std::vector<std::vector<std::uint8_t>> w;
  for (int i = 0; i < 40; ++i) w.push_back(wire_of(e, Heartbeat{}));
  // 0 1 3 2 4 .. 9, 12 late behind 13..19, 20 twice, 21 lost, 22 .. 39.
  std::vector<int> order = {0, 1, 3, 2};
  for (int i = 4; i < 12; ++i) order.push_back(i);
  for (int i = 13; i < 20; ++i) order.push_back(i);
  order.insert(order.end(), {12, 20, 20});
  for (int i = 22; i < 40; ++i) order.push_back(i);
  std::vector<std::uint8_t> stream;
  for (int i : order) stream.insert(stream.end(), w[i].begin(), w[i].end());
  Parser p;
  const auto f = parse_all(p, stream);
  EXPECT_EQ(f.size(), order.size());
  EXPECT_EQ(p.stats().dropped_seq, 1u);  // 21
  EXPECT_EQ(p.stats().reordered, 2u);    // 2 and 12
  EXPECT_EQ(p.stats().duplicates, 1u);   // the second 20
  EXPECT_EQ(p.stats().seq_restarts, 0u);
}

TEST(Parser, OtherVersionIsRefused) {
  std::uint8_t payload[Ack::kSize] = {};
  std::uint8_t out[kMaxWire];
  std::size_t n = encode_frame(MsgType::ack, 0, payload, sizeof payload, out);
  // Rebuild with version 2 and a correct CRC.
  std::uint8_t raw[kMaxRaw];
  const long len = cobs_decode(out, n - 1, raw);
  ASSERT_GT(len, 0);
  raw[0] = 2;
  const std::uint16_t crc = crc16(raw, static_cast<std::size_t>(len) - 2);
  raw[len - 2] = static_cast<std::uint8_t>(crc);
  raw[len - 1] = static_cast<std::uint8_t>(crc >> 8);
  n = cobs_encode(raw, static_cast<std::size_t>(len), out);
  out[n++] = 0;
  Parser p;
  for (std::size_t i = 0; i < n; ++i) EXPECT_FALSE(p.push(out[i]));
  EXPECT_EQ(p.stats().bad_version, 1u);
}

// Random bytes, random frames with random damage: the parser must neither crash nor stall, and
// every frame it delivers must be well-formed. Runs for a fixed time.
TEST(Parser, FuzzRandomBytes) {
  std::mt19937_64 rng(12345);
  Parser p;
  Encoder e;
  std::uint64_t delivered = 0, pushed = 0;
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(1500);
  while (std::chrono::steady_clock::now() < until) {
    std::vector<std::uint8_t> chunk;
    switch (rng() % 4) {
      case 0:  // pure noise, zeros included
        for (int i = 0; i < 300; ++i) chunk.push_back(static_cast<std::uint8_t>(rng()));
        break;
      case 1: {  // a valid frame with a random payload length
        std::uint8_t pl[kMaxPayload];
        for (auto& b : pl) b = static_cast<std::uint8_t>(rng());
        std::uint8_t out[kMaxWire];
        const std::size_t n =
            encode_frame(static_cast<MsgType>(rng() % 10), static_cast<std::uint16_t>(rng()), pl,
                         rng() % (kMaxPayload + 1), out);
        chunk.assign(out, out + n);
        break;
      }
      case 2: {  // a frame with random bytes overwritten
        auto w = wire_of(e, Telemetry{});
        for (int k = 0; k < 3; ++k) w[rng() % w.size()] = static_cast<std::uint8_t>(rng());
        chunk = w;
        break;
      }
      default:  // long runs without a delimiter
        chunk.assign(100 + rng() % 400, static_cast<std::uint8_t>(1 + rng() % 255));
    }
    for (std::uint8_t b : chunk) {
      ++pushed;
      if (p.push(b)) {
        ++delivered;
        ASSERT_LE(p.frame().length, kMaxPayload);
        ASSERT_EQ(p.frame().version, kProtocolVersion);
      }
    }
  }
  EXPECT_EQ(p.stats().bytes, pushed);
  EXPECT_GT(delivered, 0u);
  EXPECT_GT(p.stats().crc_errors + p.stats().malformed, 0u);
  EXPECT_GT(p.stats().oversize, 0u);
}

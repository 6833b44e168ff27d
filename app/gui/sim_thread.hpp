// The GUI's simulation thread (docs/gui.md, "Threads"): it owns the sessions (one per
// compared configuration) and steps them at the real-time factor; the UI thread never waits
// for it except to copy the newest samples under a mutex, and sends it requests through a
// queue. A pause keeps the views drawing (dt = 0, not a frozen frame).
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "panservo/app/session.hpp"
#include "panservo/scene/trace.hpp"
#include "requests.hpp"

namespace panservo::gui {

// Appends every sample to a vector (a lane's pending rows, the predicted trajectory).
class CollectSink final : public SampleSink {
 public:
  explicit CollectSink(std::vector<Sample>& v) : v_(v) {}
  void on_sample(const Sample& s) override { v_.push_back(s); }

 private:
  std::vector<Sample>& v_;
};

// Where something a tuner must see happened on a run: the command hit a limit of the robot,
// the landmark was lost, or eta rose (Proposition 1's decrease broken).
struct RunEvent {
  enum Kind { saturation, landmark_lost, eta_rise };
  Kind kind = saturation;
  double t = 0;
  Vec2 p = Vec2::Zero();
};

// One configuration being simulated (sim-thread side).
struct Lane {
  Scene scene;  // its parameters now
  std::unique_ptr<Session> session;
  std::vector<Sample> pending;               // samples not yet published
  int generation = 0;                        // bumped on every reset: the UI drops its old trace
  std::unique_ptr<CsvTraceWriter> recorder;  // the trace being recorded (CsvTraceWriter), if any
  std::vector<const ParamInfo*> live;        // the back-end's live parameters, found once
  // Ticks of this run on which the command hit each of the back-end's limits
  // (RobotBackend::saturation_kinds order), cleared with the run.
  std::vector<std::int64_t> sat_ticks;
  std::vector<RunEvent> events;  // not yet published
  RunEvent last_event[3];        // the last of each kind, to space them out
  bool had_event[3] = {false, false, false};
  double eta_prev = 0;  // eta's lowest value since the last rise flagged
  bool valid_prev = false;
  // Intervals in which the command hit a limit: closed ones not yet published, the open one.
  std::vector<std::pair<double, double>> spans;
  double sat_since = -1, sat_last = 0;
};

// What the UI reads of a lane.
struct LaneState {
  std::vector<Sample> fresh;                           // samples since the last drain, oldest first
  std::vector<RunEvent> fresh_events;                  // events since the last drain
  std::vector<std::pair<double, double>> fresh_spans;  // saturated intervals since then
  double sat_since = -1;  // an interval still open since then (-1: none)
  Sample current;         // the newest tick, sampled or not
  std::vector<Vec3> slab_poses, slab_starts;
  std::string saturated;  // the limit the last command hit, empty if none
  RunStats stats;
  // The back-end's limits and, this run, on how many ticks the command hit each.
  std::vector<std::string> sat_kinds;
  std::vector<std::int64_t> sat_ticks;
  CommandLimits limits;  // now, in the commands' units
  bool ended = false;    // a recording played to its end
  int generation = 0;
  // The back-end's live parameters (table entries it takes) and their values now.
  std::vector<std::pair<const ParamInfo*, double>> params;
};

class SimThread {
 public:
  // Throws what Session throws (a bad scene or back-end).
  SimThread(const std::vector<Scene>& lanes, const std::string& robot_spec);
  ~SimThread();
  SimThread(const SimThread&) = delete;
  SimThread& operator=(const SimThread&) = delete;

  // Free-running: the thread paces itself against the wall clock.
  void start();
  // Lockstep (deterministic tests and headless frames): advance `sim_seconds` and wait.
  void advance_blocking(double sim_seconds);

  // Applies a request on the simulation thread between ticks (in the order sent).
  void send(Request r);
  // Runs fn on the simulation thread and waits for it: for reading the lanes only.
  void run_sync(const std::function<void(std::vector<Lane>&)>& fn);
  // Moves the newest samples of lane i into `out` (under the mutex).
  void drain(int i, LaneState& out);
  int lane_count() const { return n_lanes_; }

  std::atomic<bool> paused{false};
  std::atomic<double> rtf{1.0};
  std::atomic<int> step_requests{0};
  std::atomic<double> measured_rtf{0.0};

 private:
  void loop();
  bool run_requests();  // true when there were any
  void apply(Request& r);
  void tick_all();
  static void step(Lane& l);       // one tick, counting the limits it hit and its events
  static void clear_run(Lane& l);  // after a reset: counts, events, the UI's trace
  void publish();

  std::vector<Lane> lanes_;  // owned by the simulation thread once it runs
  std::vector<std::unique_ptr<CollectSink>> sinks_;
  int n_lanes_;
  std::thread thread_;
  std::atomic<bool> stop_{false};

  std::mutex mutex_;  // guards requests_, shared_, lockstep fields
  std::condition_variable cv_;
  std::vector<Request> requests_;
  std::vector<std::function<void(std::vector<Lane>&)>> reads_;
  std::vector<LaneState> shared_;
  bool lockstep_ = false;
  double lockstep_todo_ = 0;  // sim seconds still to run in lockstep
  bool lockstep_done_ = true;
};

}  // namespace panservo::gui

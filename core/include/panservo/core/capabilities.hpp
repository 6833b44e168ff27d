// What a back-end offers beyond stepping, reached from RobotBackend (timeline(), live_link()),
// so that front ends never cast to a back-end's class. Each GUI panel is registered per
// capability (app/gui/panels/).
#pragma once

#include <cstddef>
#include <string>

#include "panservo/core/runner.hpp"

namespace panservo {

// A recorded run that can be scrubbed (the replay back-end).
class Timeline {
 public:
  virtual double start_time() const = 0;
  virtual double end_time() const = 0;
  virtual bool at_end() const = 0;
  virtual void seek(double t) = 0;
  virtual std::size_t rows() const = 0;
  // The last row at or before t.
  virtual std::size_t index_at(double t) const = 0;
  // Row i as a trace sample, with the recorded commands, phi and eta as the controller output.
  virtual Sample recorded(std::size_t i) const = 0;
  // Where the recording came from (a file name).
  virtual const std::string& source() const = 0;

 protected:
  ~Timeline() = default;
};

}  // namespace panservo

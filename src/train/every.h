// Every(n): how many times a periodic action is due at a step counter (the reference's
// tools.Every): the first call returns 1 and anchors the schedule; later calls return the number
// of whole periods elapsed since the anchor moved, so fractional periods (e.g. one gradient
// step per 2.5 policy steps) accumulate exactly.
#pragma once

#include <cstdint>

namespace hrssm::train {

class Every {
 public:
  explicit Every(double period = 0.0) : period_(period) {}
  int64_t operator()(int64_t step) {
    if (period_ <= 0.0) return 0;
    if (!anchored_) {
      anchored_ = true;
      last_ = static_cast<double>(step);
      return 1;
    }
    const int64_t count = static_cast<int64_t>((static_cast<double>(step) - last_) / period_);
    last_ += period_ * static_cast<double>(count);
    return count;
  }
  // State for checkpoints.
  bool anchored() const { return anchored_; }
  double last() const { return last_; }
  void restore(bool anchored, double last) {
    anchored_ = anchored;
    last_ = last;
  }

 private:
  double period_;
  bool anchored_ = false;
  double last_ = 0.0;
};

}  // namespace hrssm::train

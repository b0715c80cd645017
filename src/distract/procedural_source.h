// The built-in background source: moving striped shapes over a drifting colour field, generated
// on the fly, so that every distraction mode works with no files at all (the default source).
//
// Source strings "procedural" and "procedural:K" select content family K (default 0); families
// differ, so a run can train on procedural:0 and evaluate on procedural:1. The content depends
// only on (K, clip index, frame index) and the requested size, never on the run seed: like a
// folder of videos, it is fixed data, and the run seed decides which clip plays when.
#pragma once

#include <cstdint>
#include <string>

#include "distract/frame_source.h"

namespace hrssm::distract {

class ProceduralSource : public ClipSource {
 public:
  explicit ProceduralSource(uint64_t variant, int num_clips = 16, int frames_per_clip = 250);

  int size() const override { return num_clips_; }
  std::string name(int i) const override;
  ClipPtr load(int i, const FrameFormat& fmt) const override;
  std::string key() const override;

  // True for "procedural" / "procedural:K"; sets variant. UsageError for "procedural:junk".
  static bool parse(const std::string& source, uint64_t& variant);

 private:
  uint64_t variant_;
  int num_clips_;
  int frames_per_clip_;
};

}  // namespace hrssm::distract

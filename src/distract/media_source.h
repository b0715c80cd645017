// Clip sources from files: a video, an image, or a folder of them (decoded by src/io).
//
// Opening lists and probes every entry (opens it and decodes its first frame), so a bad source
// fails at construction, not in the middle of training:
//  - a missing path, an empty folder, a single bad file: UsageError naming the path;
//  - a folder with some bad files: a warning per bad file on stderr, the rest are used;
//  - a folder where nothing decodes: UsageError naming the folder and listing the bad files.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "distract/frame_source.h"

namespace hrssm::distract {

// Clips: each video file is a clip, the images directly in a folder are one clip, each sub-folder
// of images is one clip. Stills: every image (and the first frame of every video) is a clip.
enum class ClipLayout { Clips, Stills };

class MediaSource : public ClipSource {
 public:
  MediaSource(const std::string& path, ClipLayout layout);

  int size() const override { return static_cast<int>(entries_.size()); }
  std::string name(int i) const override { return entries_[i].name; }
  ClipPtr load(int i, const FrameFormat& fmt) const override;
  std::string key() const override;

 private:
  struct Entry {
    std::string name;                // for messages
    std::vector<std::string> files;  // one video, or the image files of one clip
    bool video = false;
  };
  std::string path_;
  ClipLayout layout_;
  std::vector<Entry> entries_;
};

// "procedural[:K]" -> ProceduralSource, anything else -> MediaSource(path).
std::shared_ptr<const ClipSource> open_source(const std::string& source, ClipLayout layout);

}  // namespace hrssm::distract

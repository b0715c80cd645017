#include "distract/media_source.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>

#include "common/error.h"
#include "distract/procedural_source.h"
#include "io/video_reader.h"

namespace hrssm::distract {

namespace fs = std::filesystem;

namespace {

bool is_image_file(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

std::vector<std::string> images_of(const std::vector<std::string>& files) {
  std::vector<std::string> out;
  for (const auto& f : files)
    if (is_image_file(f)) out.push_back(f);
  return out;
}

std::vector<std::string> sorted_subfolders(const std::string& dir) {
  std::vector<std::string> dirs;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.is_directory(ec)) dirs.push_back(e.path().string());
  std::sort(dirs.begin(), dirs.end());
  return dirs;
}

io::VideoReadOptions read_options(const FrameFormat& fmt) {
  io::VideoReadOptions o;
  o.width = fmt.width;
  o.height = fmt.height;
  o.grayscale = fmt.gray;
  o.rounding = fmt.truncate ? io::Rounding::Truncate : io::Rounding::Nearest;
  return o;
}

// Opens the file and decodes its first frame; the io layer's message names the file.
std::string probe(const std::string& file) {
  try {
    io::VideoReader reader(file);
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

}  // namespace

MediaSource::MediaSource(const std::string& path, ClipLayout layout) : path_(path), layout_(layout) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw UsageError("distraction source not found: " + path);
  if (!fs::is_directory(path, ec)) {
    if (std::string err = probe(path); !err.empty()) throw UsageError("distraction source: " + err);
    entries_.push_back({path, {path}, !is_image_file(path)});
    return;
  }
  const std::vector<std::string> top = io::list_media(path);
  std::vector<Entry> found;
  for (const auto& f : top)
    if (!is_image_file(f)) found.push_back({f, {f}, true});
  auto add_images = [&](const std::string& where, const std::vector<std::string>& imgs) {
    if (imgs.empty()) return;
    if (layout_ == ClipLayout::Stills)
      for (const auto& f : imgs) found.push_back({f, {f}, false});
    else
      found.push_back({where + " (" + std::to_string(imgs.size()) + " images)", imgs, false});
  };
  add_images(path, images_of(top));
  for (const auto& sub : sorted_subfolders(path)) add_images(sub, images_of(io::list_media(sub)));
  if (found.empty())
    throw UsageError("distraction source folder '" + path +
                     "' has no media files (mp4 mkv avi webm mov png jpg jpeg)");
  std::string bad;
  for (auto& e : found) {
    if (std::string err = probe(e.files.front()); !err.empty()) {
      std::fprintf(stderr, "warning: distraction source: skipping %s\n", err.c_str());
      bad += "\n  " + err;
    } else {
      entries_.push_back(std::move(e));
    }
  }
  if (entries_.empty()) throw UsageError("distraction source folder '" + path + "': no file decodes:" + bad);
}

std::string MediaSource::key() const {
  std::error_code ec;
  const fs::path abs = fs::absolute(path_, ec);
  return (layout_ == ClipLayout::Stills ? "stills:" : "clips:") + (ec ? path_ : abs.lexically_normal().string());
}

ClipPtr MediaSource::load(int i, const FrameFormat& fmt) const {
  const Entry& e = entries_[i];
  const io::VideoReadOptions opt = read_options(fmt);
  const int64_t limit = fmt.max_frames > 0 ? fmt.max_frames : -1;
  std::vector<io::Image> frames;
  if (e.video) {
    frames = io::read_video(e.files.front(), opt, limit);
  } else {
    for (const auto& f : e.files) {
      if (limit > 0 && static_cast<int64_t>(frames.size()) >= limit) break;
      try {
        auto one = io::read_video(f, opt, 1);
        if (!one.empty()) frames.push_back(std::move(one.front()));
      } catch (const std::exception& err) {
        std::fprintf(stderr, "warning: distraction source: skipping image %s\n", err.what());
      }
    }
  }
  if (frames.empty()) return nullptr;
  auto clip = std::make_shared<Clip>();
  clip->width = frames.front().width;
  clip->height = frames.front().height;
  clip->channels = frames.front().channels;
  clip->frames.reserve(frames.size());
  for (auto& f : frames) clip->frames.push_back(std::move(f.data));
  return clip;
}

std::shared_ptr<const ClipSource> open_source(const std::string& source, ClipLayout layout) {
  uint64_t variant = 0;
  if (ProceduralSource::parse(source, variant))  // stills: 100 images, one frame each
    return layout == ClipLayout::Stills ? std::make_shared<ProceduralSource>(variant, 100, 1)
                                        : std::make_shared<ProceduralSource>(variant);
  // Environments of one run open the same folder many times: list and probe it once while any
  // of them holds it.
  static std::mutex mu;
  static std::map<std::pair<std::string, ClipLayout>, std::weak_ptr<const MediaSource>> opened;
  std::lock_guard<std::mutex> lock(mu);
  auto& slot = opened[{source, layout}];
  if (auto s = slot.lock()) return s;
  auto s = std::make_shared<const MediaSource>(source, layout);
  slot = s;
  return s;
}

}  // namespace hrssm::distract

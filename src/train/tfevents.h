// TensorBoard event files, written and read by hand (no protobuf or TensorFlow dependency).
//
// A file is a sequence of TFRecords: uint64 length, masked CRC32C of the length bytes, the data,
// masked CRC32C of the data (all little-endian). Each record's data is a protobuf
//   Event   { double wall_time = 1; int64 step = 2; string file_version = 3 | Summary summary = 5; }
//   Summary { repeated Value value = 1; }
//   Value   { string tag = 1; float simple_value = 2; }
// which is all TensorBoard needs for scalar plots. Torch-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace hrssm::train {

struct TfEvent {
  double wall_time = 0.0;
  int64_t step = 0;
  std::string file_version;                             // set in the first event of a file only
  std::vector<std::pair<std::string, float>> scalars;  // Summary values
};

// Protobuf bytes of an Event (exposed for tests).
std::string encode_event(const TfEvent& event);
// Parses Event bytes; unknown fields are skipped. Throws std::runtime_error on malformed input.
TfEvent decode_event(const std::string& bytes);

class TfEventWriter {
 public:
  // Creates <dir>/events.out.tfevents.<unix time>.<hostname> and writes the version event.
  explicit TfEventWriter(const std::string& dir);
  ~TfEventWriter();
  TfEventWriter(const TfEventWriter&) = delete;
  TfEventWriter& operator=(const TfEventWriter&) = delete;

  void write_scalars(int64_t step, const std::vector<std::pair<std::string, float>>& scalars);
  void flush();
  const std::string& path() const { return path_; }

 private:
  void write_record(const std::string& data);
  std::string path_;
  FILE* file_ = nullptr;
};

// Reads every record of an event file, checking both CRCs of each (std::runtime_error when a
// CRC or the framing is wrong).
std::vector<TfEvent> read_tfevents(const std::string& path);

}  // namespace hrssm::train

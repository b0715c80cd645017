// TensorBoard event files, written and read by hand (no protobuf or TensorFlow dependency).
//
// A file is a sequence of TFRecords: uint64 length, masked CRC32C of the length bytes, the data,
// masked CRC32C of the data (all little-endian). Each record's data is a protobuf
//   Event   { double wall_time = 1; int64 step = 2; string file_version = 3 | Summary summary = 5; }
//   Summary { repeated Value value = 1; }
//   Value   { string tag = 1; float simple_value = 2 | Image image = 4 | TensorProto tensor = 8;
//             SummaryMetadata metadata = 9; }
//   Image   { int32 height = 1; int32 width = 2; int32 colorspace = 3; bytes encoded_image_string = 4; }
//   SummaryMetadata { PluginData plugin_data = 1 { string plugin_name = 1; bytes content = 2; } }
//   TensorProto { DataType dtype = 1; TensorShapeProto tensor_shape = 2; repeated float float_val = 5;
//                 repeated bytes string_val = 8; }
// (field numbers of TensorBoard's summary.proto and tensor.proto): scalars, images (a GIF is
// shown animated), text (the "text" plugin) and hparams (the "hparams" plugin's
// HParamsPluginData { SessionStartInfo session_start_info = 3 }). Torch-free.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <utility>
#include <vector>

namespace hrssm::train {

// An image summary value: encoded bytes (PNG, GIF, ...) and their size.
struct TfImage {
  std::string tag;
  int height = 0, width = 0, colorspace = 3;  // 3 = RGB
  std::string encoded;
};

// A tensor summary value with its plugin's metadata (text, hparams).
struct TfTensor {
  std::string tag;
  std::string plugin_name;
  std::string plugin_content;  // the plugin's serialised data
  int dtype = 0;               // TensorFlow DataType: 1 = DT_FLOAT, 7 = DT_STRING
  std::vector<float> float_val;
  std::vector<std::string> string_val;
};

struct TfEvent {
  double wall_time = 0.0;
  int64_t step = 0;
  std::string file_version;                             // set in the first event of a file only
  std::vector<std::pair<std::string, float>> scalars;  // Summary values
  std::vector<TfImage> images;
  std::vector<TfTensor> tensors;
};

// A hyperparameter's value for TensorBoard's hparams plugin: a number, a string or a bool.
struct HParamValue {
  enum Kind { kNumber, kString, kBool } kind = kNumber;
  double number = 0.0;
  std::string text;
  bool flag = false;
};

// Serialised HParamsPluginData holding a SessionStartInfo with these hparams (version 0).
std::string hparams_session_start(const std::vector<std::pair<std::string, HParamValue>>& hparams,
                                  double start_time_seconds);
inline constexpr const char* kHParamsSessionStartTag = "_hparams_/session_start_info";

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
  // An image summary of already encoded bytes (a GIF: TensorBoard plays it).
  void write_image(int64_t step, const TfImage& image);
  // A text summary (the text plugin renders it as Markdown).
  void write_text(int64_t step, const std::string& tag, const std::string& markdown);
  // The run's hyperparameters: one hparams-plugin session start.
  void write_hparams(const std::vector<std::pair<std::string, HParamValue>>& hparams);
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

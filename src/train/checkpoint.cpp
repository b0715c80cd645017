#include "train/checkpoint.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"
#include "common/atomic_file.h"
#include "common/checkpoint_frame.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

// Module::load replaces tensors without comparing shapes, so a checkpoint of another network
// size would load silently; compare every parameter and buffer first.
void check_shapes(const torch::nn::Module& module, torch::serialize::InputArchive& archive, const std::string& where) {
  const auto check = [&](const std::string& name, const torch::Tensor& expected) {
    torch::Tensor stored;
    if (!archive.try_read(name, stored)) throw UsageError("'" + where + name + "' is missing");
    if (stored.sizes() != expected.sizes() || stored.scalar_type() != expected.scalar_type()) {
      std::ostringstream msg;
      msg << "'" << where << name << "' has shape " << stored.sizes() << ", the model expects " << expected.sizes();
      throw UsageError(msg.str());
    }
  };
  for (const auto& p : module.named_parameters(/*recurse=*/false)) check(p.key(), p.value());
  for (const auto& b : module.named_buffers(/*recurse=*/false)) check(b.key(), b.value());
  for (const auto& child : module.named_children()) {
    torch::serialize::InputArchive sub;
    if (!archive.try_read(child.key(), sub)) throw UsageError("'" + where + child.key() + "' is missing");
    check_shapes(*child.value(), sub, where + child.key() + ".");
  }
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("cannot read checkpoint '" + path + "'");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return bytes.str();
}

// The torch archive inside a checkpoint file, after checking its frame (common/checkpoint_frame.h).
// Empty for a format-1 file (a bare zip archive), which the caller loads from the path.
std::string checked_payload(const std::string& path, bool& legacy) {
  return checkpoint_frame_payload(read_file_bytes(path), path, legacy);
}

}  // namespace

void save_checkpoint(const std::string& path, const CheckpointParts& parts, const nlohmann::json& meta) {
  // Build the whole archive first: a failure while collecting state writes nothing.
  torch::serialize::OutputArchive archive;
  for (const auto& [name, module] : parts.modules) {
    torch::serialize::OutputArchive sub;
    module->save(sub);
    archive.write("module/" + name, sub);
  }
  for (const auto& [name, optimizer] : parts.optimizers) {
    torch::serialize::OutputArchive sub;
    optimizer->save(sub);
    archive.write("optimizer/" + name, sub);
  }
  archive.write("meta", c10::IValue(meta.dump()));
  std::ostringstream payload_stream;
  archive.save_to(payload_stream);
  const std::string payload = payload_stream.str();
  const std::string header = checkpoint_frame_header(payload);
  atomic_write(path, [&](std::ostream& out) {
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
  });
}

nlohmann::json load_checkpoint(const std::string& path, const CheckpointParts& parts, const torch::Device& device) {
  if (!fs::exists(path)) throw UsageError("checkpoint '" + path + "' does not exist");
  bool legacy = false;
  const std::string payload = checked_payload(path, legacy);
  try {
    torch::serialize::InputArchive archive;
    if (legacy) {
      archive.load_from(path, device);
    } else {
      std::istringstream in(payload);
      archive.load_from(in, device);
    }
    for (const auto& [name, module] : parts.modules) {
      torch::serialize::InputArchive sub;
      if (!archive.try_read("module/" + name, sub)) throw UsageError("module '" + name + "' is missing");
      check_shapes(*module, sub, name + ".");
      module->load(sub);
    }
    for (const auto& [name, optimizer] : parts.optimizers) {
      torch::serialize::InputArchive sub;
      archive.read("optimizer/" + name, sub);
      optimizer->load(sub);
    }
    c10::IValue meta;
    archive.read("meta", meta);
    return nlohmann::json::parse(meta.toStringRef());
  } catch (const UsageError& e) {
    throw UsageError("checkpoint '" + path + "' does not match the model: " + e.what());
  } catch (const c10::Error& e) {
    throw UsageError("checkpoint '" + path + "' does not match the model: " + e.what_without_backtrace());
  } catch (const nlohmann::json::exception& e) {
    throw UsageError("checkpoint '" + path + "' has a broken meta record: " + e.what());
  }
}

}  // namespace hrssm::train

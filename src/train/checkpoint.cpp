#include "train/checkpoint.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/error.h"

namespace hrssm::train {
namespace {

namespace fs = std::filesystem;

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags);
  if (fd < 0) throw std::runtime_error("cannot open '" + path + "' to sync: " + std::strerror(errno));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw std::runtime_error("fsync of '" + path + "' failed: " + std::strerror(errno));
}

std::string temp_name_for(const fs::path& target) {
  return (target.parent_path() / ("." + target.filename().string() + ".tmp." + std::to_string(::getpid()))).string();
}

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

}  // namespace

void atomic_write(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const fs::path target = fs::absolute(path);
  fs::create_directories(target.parent_path());
  const std::string tmp = temp_name_for(target);
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw UsageError("cannot write '" + tmp + "'");
      write(out);
      out.flush();
      if (!out) throw UsageError("writing '" + tmp + "' failed (disk full?)");
    }
    fsync_path(tmp, O_RDONLY);
    if (std::rename(tmp.c_str(), target.c_str()) != 0)
      throw UsageError("cannot rename '" + tmp + "' to '" + target.string() + "': " + std::strerror(errno));
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  // Makes the rename itself durable.
  fsync_path(target.parent_path().string(), O_RDONLY | O_DIRECTORY);
}

void atomic_write_text(const std::string& path, const std::string& content) {
  atomic_write(path, [&](std::ostream& out) { out << content; });
}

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
  atomic_write(path, [&](std::ostream& out) { archive.save_to(out); });
}

nlohmann::json load_checkpoint(const std::string& path, const CheckpointParts& parts, const torch::Device& device) {
  if (!fs::exists(path)) throw UsageError("checkpoint '" + path + "' does not exist");
  try {
    torch::serialize::InputArchive archive;
    archive.load_from(path, device);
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

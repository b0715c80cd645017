// Command-line flags that are sugar for config overrides: `--task T` is `--set task=T`,
// `--distraction-source P` is `--set distraction.source=P`. Each command adds the flag groups it
// takes; the flags given become "key=value" overrides applied after the presets and --set, so
// the resolved config.yaml records every setting of a run whichever way it was given.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "common/config.h"

namespace hrssm::cli {

// Per canonical key whose value an override changed: {key, {old value, new value}} (YAML text).
using ConfigChanges = std::vector<std::pair<std::string, std::pair<std::string, std::string>>>;
// Applies "key=value" overrides in order and reports what changed.
ConfigChanges apply_overrides(Config& config, const std::vector<std::string>& overrides);

class ConfigFlags {
 public:
  // --flag VALUE -> key=convert(VALUE). The help text names the key and its default.
  void add(CLI::App& sub, const std::string& flag, const std::string& key, const std::string& help,
           std::function<std::string(const std::string&)> convert = {});
  // --flag (no value) -> key=value.
  void add_switch(CLI::App& sub, const std::string& flag, const std::string& key, const std::string& value,
                  const std::string& help);

  // The overrides given, in command-line order ("task=cartpole_swingup").
  const std::vector<std::string>& overrides() const { return overrides_; }
  // Applies them (apply_overrides).
  ConfigChanges apply(Config& config) const { return apply_overrides(config, overrides_); }

 private:
  std::vector<std::string> overrides_;
};

// --agent --task --steps --seed
void add_run_flags(CLI::App& sub, ConfigFlags& flags);
// --device --threads --gl
void add_device_flags(CLI::App& sub, ConfigFlags& flags);
// --camera --quality --no-shadows (env block)
void add_render_flags(CLI::App& sub, ConfigFlags& flags);
// The distraction block: --distraction --distraction-source --distraction-color --distraction-key
// --distraction-playback --difficulty --distraction-frames --dcs-videos --dcs-sky-size
// --distraction-cache-mb, and with `eval_flags` --eval-distraction --eval-distraction-source.
// `for_evaluation` (eval, probe): --distraction and --distraction-source set what the run is
// evaluated on (distraction.eval_mode / eval_source), synonyms of the --eval-* flags.
void add_distraction_flags(CLI::App& sub, ConfigFlags& flags, bool eval_flags = true, bool for_evaluation = false);

}  // namespace hrssm::cli

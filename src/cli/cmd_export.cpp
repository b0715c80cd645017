// `hrssm export`: a trained run's acting networks (encoder, RSSM, actor) and the config they
// need in one checked file that hrssm::load_policy reads (include/hrssm/policy.h); --check reads
// such a file back and prints what it holds.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "api/acting_run.h"
#include "cli/command.h"
#include "cli/run_setup.h"
#include "common/error.h"
#include "hrssm/policy.h"

namespace hrssm::cli {
namespace {

struct ExportOptions {
  std::string logdir, out, check;
  CheckpointChoice checkpoint;
};

int run(const ExportOptions& o) {
  if (!o.check.empty()) {
    if (!o.logdir.empty() || !o.out.empty() || o.checkpoint.chosen())
      throw UsageError("--check takes no --logdir, --out, --checkpoint or --at");
    const Policy policy = load_policy(o.check);
    std::printf("%s\n", policy.info_json().c_str());
    return 0;
  }
  if (o.logdir.empty() || o.out.empty()) throw UsageError("export needs --logdir and --out (or --check FILE)");
  if (!o.checkpoint.chosen()) {
    std::printf("%s\n", api::export_policy(o.logdir, o.out).dump().c_str());
    return 0;
  }
  if (!std::filesystem::is_directory(o.logdir)) throw UsageError("--logdir '" + o.logdir + "' is not a directory");
  const std::string checkpoint = checkpoint_file(o.logdir, o.checkpoint);
  try {
    std::printf("%s\n", api::export_policy(o.logdir, o.out, checkpoint).dump().c_str());
  } catch (const UsageError& e) {
    throw with_kept_checkpoints(e, o.logdir);
  }
  return 0;
}

CommandRegistration reg("export", "Write a trained run's policy to one self-contained file for load_policy",
                        [](CLI::App& sub) {
                          auto o = std::make_shared<ExportOptions>();
                          sub.footer(
                              "The file holds the encoder, RSSM and actor weights, the run's config, a format "
                              "version and a CRC-32C; a newer format or a damaged file is refused (exit 2).");
                          sub.add_option("--logdir", o->logdir, "Run directory written by `hrssm train`");
                          sub.add_option("--out", o->out, "Policy file to write (e.g. policy.hrssm)");
                          add_checkpoint_flags(sub, o->checkpoint);
                          sub.add_option("--check", o->check, "Read a policy file back and print its meta (JSON)");
                          return [o] { return run(*o); };
                        });

}  // namespace
}  // namespace hrssm::cli

// Where a `hrssm train` process stands in a data-parallel run (README "Scaling out"), and the
// one-machine launcher of `--nproc N`.
//
// A cluster launcher (torchrun, SLURM srun with a wrapper, Kubernetes) starts one process per
// rank with torchrun's environment: RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT;
// the flags --rank, --world-size and --master HOST:PORT say the same and win over it.
// `--nproc N` without a rank is this program launching N ranks of itself on 127.0.0.1.
#pragma once

#include <string>

namespace hrssm::cli {

struct RankPlace {
  int rank = -1;        // -1: not started as a rank (no RANK, no --rank)
  int world_size = -1;  // -1: not given
  int local_rank = 0;   // the rank on its machine (the CUDA device with several GPUs)
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;  // torchrun's default
};

// torchrun's variables, then the flags given (rank < 0, world_size < 0, master empty = not
// given). UsageError for values that are not numbers or out of range.
RankPlace rank_place(int rank_flag, int world_size_flag, const std::string& master_flag);

// Starts `nproc` copies of this program (/proc/self/exe) with this process's arguments, rank i
// with RANK=i LOCAL_RANK=i WORLD_SIZE=nproc MASTER_ADDR=127.0.0.1 MASTER_PORT=<free port>, and
// supervises them: rank 0's stderr is passed through, the others' are prefixed "[rank i] ".
// When one exits with a failure, the others get SIGTERM (SIGKILL after grace_seconds), and the
// launcher prints that rank, its exit status and the last lines it wrote, and returns its exit
// code (128 + signal for a signal). SIGINT/SIGTERM to the launcher reach every rank (each saves
// and stops with 130). Returns 0 when every rank finished with 0.
int launch_local(int nproc, double grace_seconds = 15.0);

}  // namespace hrssm::cli

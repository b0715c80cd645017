// What a world model sees and predicts, as videos for TensorBoard (run.video_pred_every).
//
// open_loop_video is dreamerv3-torch's video_pred: the first `rows` sequences of a training
// batch, `context` steps filtered by the posterior, the rest imagined from the batch's actions
// alone, each step decoded; rows truth / model / error stacked vertically. masked_input_video
// shows HRSSM's input: raw over cube-masked frames. Both use the mode of every latent and a copy
// of the mask stream, so they draw no random numbers and a run is the same with or without them.
#pragma once

#include <torch/torch.h>

#include "world/types.h"

namespace hrssm::world {

class WorldModel;

// uint8 (T, 3H, rows*W, 3) on the CPU: for each step, truth over the decoded prediction over the
// error (model - truth + 1) / 2 in [0, 1] (dreamerv3-torch's colour scale); sequences side by
// side. Steps 0..context-1 decode the posterior, the rest the open-loop prior. Needs a decoder.
torch::Tensor open_loop_video(WorldModel& model, const Batch& batch, int64_t rows = 6, int64_t context = 5);

// uint8 (T, 2H, rows*W, 3) on the CPU: each sequence's frames over the same frames with a cube
// mask drawn from a copy of the model's mask stream (the stream itself does not move). Needs
// masking.
torch::Tensor masked_input_video(WorldModel& model, const Batch& batch, int64_t rows = 6);

}  // namespace hrssm::world

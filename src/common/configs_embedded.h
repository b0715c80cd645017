// The text of configs/configs.yaml, compiled into the program (regenerate with configs/embed.sh).
#pragma once

namespace hrssm {

const char* embedded_configs_yaml();

}  // namespace hrssm

// A free TCP port for a rendezvous on one machine (`hrssm train --nproc N`, the tests).
#pragma once

namespace hrssm::dist {

// A TCP port on 127.0.0.1 that was free a moment ago (the kernel's choice of an ephemeral port;
// another process could take it before rank 0 binds it, which rank 0 then reports clearly).
int free_loopback_port();

}  // namespace hrssm::dist

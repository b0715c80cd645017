#include "distract/still_images.h"

namespace hrssm::distract {

void StillImagesHook::start_episode() {
  index_ = cache_->first_good_from(next_random_clip());
  clip_ = cache_->get(index_);
}

}  // namespace hrssm::distract

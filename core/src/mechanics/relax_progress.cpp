#include "knitsim/mechanics/relax_progress.hpp"

#include <utility>

namespace knitsim {

namespace {
thread_local const ScopedRelaxProgress* innermost = nullptr;
}  // namespace

ScopedRelaxProgress::ScopedRelaxProgress(RelaxProgressCallback callback)
    : callback_(std::move(callback)), outer_(innermost) {
  innermost = this;
}

ScopedRelaxProgress::~ScopedRelaxProgress() { innermost = outer_; }

void reportRelaxProgress(const RelaxProgress& progress) {
  if (innermost != nullptr && innermost->callback_) innermost->callback_(progress);
}

}  // namespace knitsim

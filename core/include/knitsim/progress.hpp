#pragma once
// Progress of a long job (an export, a render), reported to whoever asked: the library never
// prints. The CLI turns it into a line on a terminal (apps/knitsim/progress.hpp).

#include <functional>

namespace knitsim {

//! Called with the fraction done, in [0, 1], never decreasing, from the thread that started the
//! job. May be empty: then nothing is reported.
using ProgressCallback = std::function<void(double fraction)>;

}  // namespace knitsim

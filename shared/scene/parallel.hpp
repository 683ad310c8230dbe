#pragma once
// The renderers' name for the project's row-parallel loop (shared/core/parallel.hpp).

#include "shared/core/parallel.hpp"

namespace holo::scene {

using holo::parallel_rows;
using holo::resolve_threads;

}  // namespace holo::scene

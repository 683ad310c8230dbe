#include "shared/params/params.hpp"
// Implementation in progress.

// Error, Result and Status in the renderer: sim's (dextwin/sim/error.h), which render depends on
// for its mesh and height-field types anyway.
#pragma once

#include "dextwin/sim/core/error.h"

namespace dextwin::render {

using Error = sim::Error;
template <typename T>
using Result = sim::Result<T>;
using Status = sim::Status;

}  // namespace dextwin::render

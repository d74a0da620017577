// Fixture for arch.ModuleGraphRejectsAnUpwardInclude: core may include nothing above it.
#include "vtolpilot/core/time.hpp"
#include "vtolpilot/loop/loop.hpp"

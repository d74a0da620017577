// Fixture: a downward include, which the check accepts.
#include "vtolpilot/core/time.hpp"

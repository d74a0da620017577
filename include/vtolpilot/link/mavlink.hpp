// MAVLink v2 codec: the umbrella header. Framing and the CRC (mavlink_frame.hpp), the stream
// parser (mavlink_parser.hpp) and the messages with their table (mavlink_messages.hpp).
#pragma once

#include "vtolpilot/link/mavlink_frame.hpp"
#include "vtolpilot/link/mavlink_messages.hpp"
#include "vtolpilot/link/mavlink_parser.hpp"

<?xml version="1.0"?>
<flight format_version="1" epoch_offset_us="-1700000000000000" producer="vtolpilot 0.1.0 &amp; co" source="sim"/>

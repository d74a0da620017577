<flight format_version="1" epoch_offset_us="0" producer="vtolpilot 0.1.0 a0319bcc4d95-dirty" source="record"/>

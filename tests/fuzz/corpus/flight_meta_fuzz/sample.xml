<flight format_version="1" epoch_offset_us="0" producer="vtolpilot 0.1.0 a4f82ad2d58b-dirty" source="record"/>

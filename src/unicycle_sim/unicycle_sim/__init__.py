"""In-process runs of the unicycle robot (no DDS): run, redrive, rerun, sweep."""

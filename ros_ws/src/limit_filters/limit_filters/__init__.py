"""limit_filters: joint-limit scaling and velocity limiting, offline and streaming."""

"""limit_filters: Joint-limit scaling and the forward/backward velocity limiter, offline and streaming with a lookahead buffer."""

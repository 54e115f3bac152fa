"""The 3-D corner-first pipeline's planning: the start search, the pose-feedback rules, the
pivot / re-aim / free-push strategy and the corner path the graph search finds under them."""

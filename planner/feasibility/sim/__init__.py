"""``chamferless simulate``: MuJoCo trials of a strategy and two baselines from perturbed starts."""

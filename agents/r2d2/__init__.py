"""R2D2 agents: configuration, network, sequence replay, exploration, self-play actor and training."""

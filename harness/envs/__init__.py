"""Gymnasium and PettingZoo adapters of the engine, with pool partners."""
